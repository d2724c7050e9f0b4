"""The words epicycle answers with: outcomes, guarantees, limits and exit codes.

They are defined once, in Rust (``epicycle_plan::vocab``); these enums mirror them for typing,
and ``python/tests/test_vocab.py`` checks them against the native module's table
(``epicycle._native.vocabulary()``). Each word enum is a ``str``, so it compares equal to the
word the CLI prints::

    >>> from epicycle import Outcome
    >>> Outcome("out-of-memory") is Outcome.OUT_OF_MEMORY
    True
    >>> Outcome.SOLVED == "solved", f"{Outcome.TIMEOUT}"
    (True, 'timeout')

Before 0.1 Python said ``memory-limit`` where the CLI says ``out-of-memory``; the old word is
still read (``Outcome("memory-limit")``) and still compares equal to ``Outcome.OUT_OF_MEMORY``,
but ``str()`` gives the one word, ``out-of-memory``.
"""

from __future__ import annotations

import enum

__all__ = ["ExitCode", "Guarantee", "Limit", "Outcome"]

# Old spellings still read as input, per enum: the alias, and the word it stands for.
_ALIASES = {"Outcome": {"memory-limit": "out-of-memory"}}


class _Word(str, enum.Enum):
    """A word of the vocabulary: a ``str`` whose ``str()`` and ``format()`` are the word."""

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, str) and not isinstance(other, enum.Enum):
            aliases = _ALIASES.get(type(self).__name__, {})
            return str(self.value) == aliases.get(other, other)
        return self is other

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)

    def __hash__(self) -> int:
        return hash(str(self.value))

    @classmethod
    def _missing_(cls, value: object) -> _Word | None:
        aliases = _ALIASES.get(cls.__name__, {})
        if isinstance(value, str) and value in aliases:
            return cls(aliases[value])
        return None


class ExitCode(enum.IntEnum):
    """The exit codes of every ``epicycle`` command (docs/exit-codes.md)."""

    OK = 0
    INVALID_PLAN = 1
    UNSOLVABLE = 10
    INCOMPLETE = 11
    TIMEOUT = 20
    OUT_OF_MEMORY = 21
    INPUT_ERROR = 30
    UNSUPPORTED = 31
    INTERNAL_ERROR = 32
    INTERRUPTED = 130
    BROKEN_PIPE = 141


class Outcome(_Word):
    """How a search ended (``SolveResult.status``; the CLI's summary word)."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    INCOMPLETE = "incomplete"
    TIMEOUT = "timeout"
    OUT_OF_MEMORY = "out-of-memory"
    CANCELLED = "cancelled"

    @property
    def exit_code(self) -> ExitCode:
        """The exit code ``epicycle solve`` ends with for this outcome."""
        return _OUTCOME_EXIT[self]


_OUTCOME_EXIT = {
    Outcome.SOLVED: ExitCode.OK,
    Outcome.UNSOLVABLE: ExitCode.UNSOLVABLE,
    Outcome.INCOMPLETE: ExitCode.INCOMPLETE,
    Outcome.TIMEOUT: ExitCode.TIMEOUT,
    Outcome.OUT_OF_MEMORY: ExitCode.OUT_OF_MEMORY,
    Outcome.CANCELLED: ExitCode.INTERRUPTED,
}


class Guarantee(_Word):
    """What a plan guarantees (``Plan.guarantee``; ``epicycle solve --guarantee``)."""

    STRONG = "strong"
    STRONG_CYCLIC = "strong-cyclic"
    WEAK = "weak"


class Limit(_Word):
    """A resource limit on a run (the CLI flag without its dashes)."""

    TIME_LIMIT = "time-limit"
    MEMORY_LIMIT = "memory-limit"
