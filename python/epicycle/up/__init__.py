"""The Unified Planning engine of epicycle.

```python
import unified_planning.shortcuts as ups
import epicycle.up

epicycle.up.register()                      # once per UP environment
with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
    result = planner.solve(problem)         # a ContingentPlan for a ContingentProblem
```

`register()` is `get_environment().factory.add_engine("epicycle", "epicycle.up",
"EpicycleEngine")`; unified-planning 1.3.0 has no entry-point discovery. See
docs/unified-planning.md for the supported problem kind and what the translation handles.
"""

from __future__ import annotations

import unified_planning as up

from ._plans import PlanPolicy
from ._reader import read_contingent
from .engine import EpicycleEngine, EpicyclePlanGenerationResult

__all__ = [
    "EpicycleEngine",
    "EpicyclePlanGenerationResult",
    "PlanPolicy",
    "read_contingent",
    "register",
]


def register(environment: up.environment.Environment | None = None) -> None:
    """Adds the engine "epicycle" to the factory of `environment` (UP's global one by default).

    Calling it again is harmless.
    """
    env = environment if environment is not None else up.environment.get_environment()
    if "epicycle" not in env.factory.engines:
        env.factory.add_engine("epicycle", "epicycle.up", "EpicycleEngine")
