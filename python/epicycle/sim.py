"""The RoboCup soccer simulator: the scenarios of the paper's experiment, headless."""

from __future__ import annotations

from ._native import SCENARIOS, describe, run_scenario

__all__ = ["SCENARIOS", "describe", "run_scenario"]
