"""A world model and behaviours written in Python drive epicycle's executor.

    python examples/python/world_model.py

The "robot" here is a point on a line walking to the goal area; a teammate leaves the area at
a random time. The world model turns the numbers (positions) into the plan's fluents, and one
behaviour per action schema moves the robot. The executor runs the goalkeeper plan tick by
tick: it senses the area until it is free (the loop of the strong cyclic plan), then enters.
"""

from __future__ import annotations

import random
from pathlib import Path
from typing import Callable, Dict, Optional

import epicycle
from epicycle.protocols import Behaviour, BehaviourStatus

EXAMPLE = Path(__file__).resolve().parents[1] / "goalkeeper"
AREA_EDGE = 1.0  # metres from the goal line
GOAL_POSITION = 0.3


class Field:
    """The numeric world: robot 2's distance to the goal line, and whether robot 1 is inside."""

    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)
        self.robot = 3.0
        self.teammate_inside = True
        self.camera_says_free: Optional[bool] = None  # what the last look at the area saw

    def step(self, now: float) -> None:
        """The world moves on: robot 1 leaves the area at some point."""
        if self.teammate_inside and self.rng.random() < 0.015:
            self.teammate_inside = False
            print(f"  {now:5.1f} s  robot 1 leaves the area")

    # The world model: fluents from numbers. None means "cannot tell".
    def truth(self, fluent: str) -> Optional[bool]:
        if fluent == "(near-area r2)":
            return AREA_EDGE < self.robot <= AREA_EDGE + 0.2
        if fluent == "(in-area r2)":
            return self.robot <= AREA_EDGE
        if fluent == "(at-goal-pos r2)":
            return abs(self.robot - GOAL_POSITION) < 0.05
        if fluent == "(area-free)":
            return self.camera_says_free
        return None


class WalkTo:
    """Walks robot 2 towards `target` at 0.5 m/s."""

    def __init__(self, target: float) -> None:
        self.target = target

    def start(self, world: Field, now: float) -> None:
        self.last = now

    def tick(self, world: Field, now: float) -> BehaviourStatus:
        step = 0.5 * (now - self.last)
        self.last = now
        gap = self.target - world.robot
        world.robot = self.target if abs(gap) <= step else world.robot + step * (1 if gap > 0 else -1)
        return "success" if world.robot == self.target else "running"

    def halt(self, world: Field, now: float) -> None:
        pass


class LookAtArea:
    """Looks at the area for 0.3 s and records whether it is free."""

    def start(self, world: Field, now: float) -> None:
        self.until = now + 0.3

    def tick(self, world: Field, now: float) -> BehaviourStatus:
        if now < self.until:
            return "running"
        world.camera_says_free = not world.teammate_inside
        return "success"

    def halt(self, world: Field, now: float) -> None:
        pass


def main() -> None:
    task = epicycle.ground(EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl")
    result = epicycle.solve(task)
    assert result.plan is not None, result.status
    plan = result.plan

    behaviours: Dict[str, Callable[[str], Behaviour]] = {
        "go-near-area": lambda action: WalkTo(AREA_EDGE + 0.1),
        "sense-free-area": lambda action: LookAtArea(),
        "enter-area": lambda action: WalkTo(AREA_EDGE - 0.1),
        "go-to-goal-pos": lambda action: WalkTo(GOAL_POSITION),
    }
    field = Field(seed=2)
    executor = epicycle.Executor(task, plan, behaviours, max_loop_iterations=200)
    dt, now, status = 0.1, 0.0, "idle"
    node = -1
    while status not in ("succeeded", "failed", "halted") and now < 120.0:
        status = executor.tick(field, now)
        if executor.current_node != node:
            node = executor.current_node
            doing = " ".join(plan.nodes[node].actions) or "goal"
            print(f"  {now:5.1f} s  node {node}: {doing}  (robot at {field.robot:.2f} m)")
        field.step(now)
        now += dt

    counters = executor.counters
    print(f"{status} after {now:.1f} s: {counters['steps_succeeded']} steps, "
          f"{counters['loop_iterations']} sensing loops, {counters['recoveries']} recoveries")
    assert status == "succeeded", executor.failure
    assert field.truth("(at-goal-pos r2)")
    assert counters["loop_iterations"] > 0, "robot 2 should have waited for the area to be free"

    # The same plan in the seeded symbolic world, with faults, 200 times.
    report = epicycle.run_episodes(task, plan, episodes=200, seed=1, fail_prob=0.1, event_prob=0.2)
    summary = report["summary"]
    print(f"symbolic world: goal reached in {summary['goal_reached']}/{summary['episodes']} episodes, "
          f"{summary['recoveries']} recoveries, failures {summary['failure_reports']}")


if __name__ == "__main__":
    main()
