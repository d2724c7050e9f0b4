"""Where the UP classes for contingent planning live, in each layout UP has had.

unified-planning 1.3 keeps `ContingentProblem` and `SensingAction` in `unified_planning.model`
(`model/contingent_problem.py`, `model/action.py`). UP's development branch moved them into
the package `unified_planning.model.contingent` (`contingent_problem.py`,
`sensing_action.py`, beside the execution environments), which is where its own reader and
tests import them from. The engine takes both classes from here and nowhere else.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

#: Newest first: the first module that has a class is where it is taken from.
LAYOUTS = ("unified_planning.model.contingent", "unified_planning.model")


def locate(name: str, modules: list[ModuleType]) -> Any:
    """Returns the class `name` from the first of `modules` that has it."""
    for module in modules:
        found = getattr(module, name, None)
        if isinstance(found, type):
            return found
    where = ", ".join(m.__name__ for m in modules) or "no module"
    raise ImportError(f"unified_planning has no {name} (looked in {where})")


def layout_modules() -> list[ModuleType]:
    """Returns the modules of `LAYOUTS` this unified_planning has, newest first."""
    modules = []
    for name in LAYOUTS:
        try:
            modules.append(importlib.import_module(name))
        except ImportError:
            continue
    return modules


_modules = layout_modules()
ContingentProblem: Any = locate("ContingentProblem", _modules)
SensingAction: Any = locate("SensingAction", _modules)
