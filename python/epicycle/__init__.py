"""epicycle: planning with sensing for robots in a world that changes under them.

The pipeline is the Rust one, one function per stage::

    import epicycle
    task = epicycle.ground("examples/goalkeeper/domain.pddl", "examples/goalkeeper/problem.pddl")
    result = epicycle.solve(task)                 # the GIL is released during the search
    plan = result.plan                            # None unless result.status == "solved"
    assert epicycle.verify(task, plan).ok
    print(plan.to_text())

Also: `Executor` (Python world models and behaviours), `run_episodes` (the symbolic world),
`epicycle.coord` (role assignment with Python utility functions), `epicycle.sim` (the soccer
scenarios) and `epicycle.up` (the Unified Planning engine). See docs/python.md.
"""

from __future__ import annotations

from . import coord, protocols, sim
from ._native import (
    Diagnostic,
    Edge,
    Executor,
    Node,
    Plan,
    SolveResult,
    Task,
    Verification,
    __version__,
    ground,
    ground_str,
    parse,
    run_episodes,
    solve,
    verify,
)
from .errors import (
    ConfigError,
    EpicycleError,
    GroundError,
    InputError,
    ParseError,
    PlanFormatError,
    SimulationError,
    UnsupportedError,
)

__all__ = [
    "ConfigError",
    "Diagnostic",
    "Edge",
    "EpicycleError",
    "Executor",
    "GroundError",
    "InputError",
    "Node",
    "ParseError",
    "Plan",
    "PlanFormatError",
    "SimulationError",
    "SolveResult",
    "Task",
    "UnsupportedError",
    "Verification",
    "__version__",
    "coord",
    "ground",
    "ground_str",
    "parse",
    "protocols",
    "run_episodes",
    "sim",
    "solve",
    "verify",
]
