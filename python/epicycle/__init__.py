"""epicycle: planning with sensing for robots in a world that changes under them.

The pipeline is the Rust one, one function per stage::

    import epicycle
    task = epicycle.ground("examples/goalkeeper/domain.pddl", "examples/goalkeeper/problem.pddl")
    result = epicycle.solve(task)                 # the GIL is released during the search
    plan = result.plan                            # None unless result.status is Outcome.SOLVED
    assert epicycle.verify(task, plan).ok
    print(plan.to_text())

Also: `Executor` (Python world models and behaviours), `run_episodes` (the symbolic world),
`epicycle.coord` (role assignment with Python utility functions), `epicycle.sim` (the soccer
scenarios) `epicycle.up` (the Unified Planning engine) and `epicycle.vocab` (the outcome, guarantee,
limit and exit-code enums, as the CLI spells them). See docs/python.md.
"""

from __future__ import annotations

from . import coord, protocols, sim, vocab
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
from .vocab import ExitCode, Guarantee, Limit, Outcome

__all__ = [
    "ConfigError",
    "Diagnostic",
    "Edge",
    "EpicycleError",
    "ExitCode",
    "Executor",
    "GroundError",
    "Guarantee",
    "InputError",
    "Limit",
    "Node",
    "Outcome",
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
    "vocab",
]
