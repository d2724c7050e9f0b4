"""The protocols Python code implements for epicycle, for type checkers.

A world model answers `truth(fluent)`; a behaviour has `start`, `tick` and `halt`; a utility
function returns one value per role. None of these need to inherit from the classes here.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

from typing import Literal, Protocol

__all__ = [
    "Behaviour",
    "BehaviourMaker",
    "BehaviourStatus",
    "StrPath",
    "UtilityFunction",
    "Utilities",
    "WorldModel",
]

StrPath = Union[str, "os.PathLike[str]"]
BehaviourStatus = Union[Literal["running", "success", "failure"], bool, None]
Utilities = Union[Sequence[float], Mapping[str, float]]


class WorldModel(Protocol):
    """What the executor reads: the truth of a ground fluent now.

    `truth("(area-free)")` returns True, False, or None when the robot cannot tell (an unknown
    value never contradicts the plan).
    """

    def truth(self, fluent: str, /) -> Optional[bool]: ...


class Behaviour(Protocol):
    """Carries out one ground action for the executor.

    IMPORTANT: `tick` must return quickly: return "running" and look again at the next tick
    rather than wait. It returns "running", "success" or "failure" (or None, True, False).
    """

    def start(self, world: Any, now: float, /) -> object: ...

    def tick(self, world: Any, now: float, /) -> BehaviourStatus: ...

    def halt(self, world: Any, now: float, /) -> object: ...


BehaviourMaker = Callable[[str], Optional[Behaviour]]
UtilityFunction = Callable[[int, float], Utilities]
