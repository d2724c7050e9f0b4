"""The Coordination Module: distributed role assignment by utility functions.

`run_team` simulates a whole team (optionally with a Python utility function); `Coordinator`
and `MemoryBus` let a Python program step each robot itself.
"""

from __future__ import annotations

from ._native import Coordinator, Endpoint, MemoryBus, run_team

__all__ = ["Coordinator", "Endpoint", "MemoryBus", "run_team"]
