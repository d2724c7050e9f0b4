"""The exceptions of epicycle: one tree, rooted at `EpicycleError`.

Errors in the input (PDDL) carry every diagnostic found, each with its file, line, column,
stable code and message; `str(error)` renders them as the CLI does. Planning outcomes
("no plan exists", time and memory limits) are not exceptions: `solve` returns them as
`SolveResult.status`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, List

if TYPE_CHECKING:
    from ._native import Diagnostic

__all__ = [
    "ConfigError",
    "EpicycleError",
    "GroundError",
    "InputError",
    "ParseError",
    "PlanFormatError",
    "SimulationError",
    "UnsupportedError",
]


class EpicycleError(Exception):
    """The base of every error epicycle raises on purpose."""


class InputError(EpicycleError):
    """The PDDL input has errors; `diagnostics` lists every problem found (warnings too)."""

    diagnostics: List["Diagnostic"]

    def __init__(self, message: str, diagnostics: Iterable["Diagnostic"] = ()) -> None:
        super().__init__(message)
        self.diagnostics = list(diagnostics)

    @property
    def errors(self) -> List["Diagnostic"]:
        """The diagnostics of severity `error`."""
        return [d for d in self.diagnostics if d.severity == "error"]


class ParseError(InputError):
    """The PDDL text is not well formed (codes E00xx and E01xx)."""


class GroundError(InputError):
    """The PDDL is well formed but does not make a task: unknown names, wrong types or arities,
    an inconsistent initial state, a task too large to ground (codes E02xx and E03xx)."""


class PlanFormatError(EpicycleError):
    """A plan file that cannot be read (not the JSON plan format, or names the task lacks)."""


class UnsupportedError(EpicycleError):
    """Something epicycle or this machine cannot do (e.g. drawing without Graphviz `dot`)."""


class ConfigError(EpicycleError, ValueError):
    """Settings that cannot be simulated (no robots, a negative time, a loss outside [0, 1])."""


class SimulationError(EpicycleError):
    """The simulator could not run (its soccer domains did not load, a file could not be written)."""
