"""The executor driven by Python world models and behaviours; run_episodes."""

from __future__ import annotations

from typing import Dict, List, Optional

import pytest

import epicycle


class Goalkeeper:
    """A world for the goalkeeper exchange: the area becomes free after `free_after` sensings."""

    def __init__(self, free_after: int = 3) -> None:
        self.facts: Dict[str, Optional[bool]] = {
            "(area-free)": False,
            "(near-area r2)": False,
            "(in-area r2)": False,
            "(at-goal-pos r2)": False,
        }
        self.free_after = free_after
        self.sensed = 0
        self.log: List[str] = []

    def truth(self, fluent: str) -> Optional[bool]:
        return self.facts.get(fluent)


class Step:
    """Takes `ticks` ticks, then applies the action to the world."""

    def __init__(self, action: str, ticks: int = 2, fail: bool = False) -> None:
        self.action, self.left, self.fail = action, ticks, fail

    def start(self, world: Goalkeeper, now: float) -> None:
        world.log.append(f"start {self.action}")

    def tick(self, world: Goalkeeper, now: float) -> str:
        self.left -= 1
        if self.left > 0:
            return "running"
        if self.fail:
            return "failure"
        f = world.facts
        if self.action == "(go-near-area r2)":
            f["(near-area r2)"] = True
        elif self.action == "(sense-free-area r2)":
            world.sensed += 1
            f["(area-free)"] = world.sensed >= world.free_after
        elif self.action == "(enter-area r2)":
            f["(in-area r2)"], f["(near-area r2)"] = True, False
        elif self.action == "(go-to-goal-pos r2)":
            f["(at-goal-pos r2)"] = True
        return "success"

    def halt(self, world: Goalkeeper, now: float) -> None:
        world.log.append(f"halt {self.action}")


def test_executor_reaches_the_goal_after_looping_on_sensing(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    world = Goalkeeper(free_after=3)
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, Step)
    assert executor.status == "idle"
    status = executor.run(world, dt=0.1, max_ticks=200)
    assert status == "succeeded" == executor.status
    assert world.sensed == 3
    assert world.facts["(at-goal-pos r2)"] is True
    assert goalkeeper_plan.nodes[executor.current_node].is_goal
    counters = executor.counters
    assert counters["steps_succeeded"] == 6  # go-near, sense x3, enter, go-to-goal
    assert counters["loop_iterations"] == 2 and counters["inconsistent_continuations"] == 0
    assert executor.failure is None
    events = executor.take_events()
    kinds = [e["event"] for e in events]
    assert kinds[0] == "started" and kinds[-1] == "succeeded"
    assert executor.take_events() == []  # drained


def test_tick_by_tick_with_a_mapping_of_behaviours(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    world = Goalkeeper(free_after=1)
    made: List[str] = []

    def by_schema(action: str) -> Step:
        made.append(action)
        return Step(action, ticks=1)

    behaviours = {"(go-near-area r2)": by_schema, "sense-free-area": by_schema, "*": by_schema}
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, behaviours)
    statuses = []
    for tick in range(50):
        statuses.append(executor.tick(world, tick * 0.1))
        if statuses[-1] != "running":
            break
    assert statuses[-1] == "succeeded"
    assert made == [
        "(go-near-area r2)",
        "(sense-free-area r2)",
        "(enter-area r2)",
        "(go-to-goal-pos r2)",
    ]
    assert executor.running_actions == []


def test_running_actions_and_halt(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    world = Goalkeeper()
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, lambda a: Step(a, ticks=100))
    assert executor.tick(world, 0.0) == "running"
    assert executor.running_actions == ["(go-near-area r2)"]
    executor.halt(world, 0.1)
    assert executor.status == "halted"
    assert world.log == ["start (go-near-area r2)", "halt (go-near-area r2)"]


def test_a_loop_that_never_ends_is_reported(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    world = Goalkeeper(free_after=10**9)
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, Step, max_loop_iterations=5)
    assert executor.run(world, max_ticks=1000) == "failed"
    failure = executor.failure
    assert failure is not None and failure["reason"] == "loop-bound"
    assert failure["node"] == 1 and executor.loop_iterations >= 5


def test_failing_behaviour_is_reported(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    world = Goalkeeper()
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, lambda a: Step(a, fail=True), max_step_failures=2)
    assert executor.run(world) == "failed"
    assert executor.failure is not None and executor.failure["reason"] == "behaviour-failed"
    assert executor.counters["steps_failed"] >= 2 and executor.counters["steps_succeeded"] == 0


def test_missing_behaviour_is_reported(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, {"go-near-area": Step})
    assert executor.run(Goalkeeper()) == "failed"
    assert executor.failure is not None and executor.failure["reason"] == "no-behaviour"


def test_recovery_when_the_world_jumps_ahead(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    world = Goalkeeper()
    # Someone carried the robot into the area: the executor continues from the node that fits.
    world.facts.update({"(in-area r2)": True, "(area-free)": True})
    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, Step)
    assert executor.run(world) == "succeeded"
    assert executor.counters["recoveries"] >= 1
    assert "start (go-near-area r2)" not in world.log


def test_exceptions_in_python_callbacks_propagate(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    class Broken(Goalkeeper):
        def truth(self, fluent: str) -> Optional[bool]:
            raise RuntimeError("camera unplugged")

    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, Step)
    with pytest.raises(RuntimeError, match="camera unplugged"):
        executor.tick(Broken(), 0.0)

    class BadStatus(Step):
        def tick(self, world: Goalkeeper, now: float) -> str:
            return "maybe"

    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, BadStatus)
    executor.tick(Goalkeeper(), 0.0)
    with pytest.raises(ValueError, match="running"):
        executor.tick(Goalkeeper(), 0.1)


def test_executor_rejects_a_plan_of_another_task(goalkeeper_plan: epicycle.Plan) -> None:
    from conftest import GOALKEEPER

    other = epicycle.ground(GOALKEEPER / "domain.pddl", GOALKEEPER / "problem.pddl")
    with pytest.raises(ValueError, match="not made for this task"):
        epicycle.Executor(other, goalkeeper_plan, Step)


def test_run_episodes_in_the_symbolic_world(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    report = epicycle.run_episodes(goalkeeper, goalkeeper_plan, episodes=50, seed=7, event_prob=0.2)
    summary = report["summary"]
    assert summary["episodes"] == 50 and len(report["episodes"]) == 50
    assert summary["goal_reached"] == 50 and summary["inconsistent_continuations"] == 0
    assert summary["loop_iterations"] > 0  # the area was not always free at first
    assert report["guarantee"] == "strong-cyclic"
    again = epicycle.run_episodes(goalkeeper, goalkeeper_plan, episodes=50, seed=7, event_prob=0.2)
    assert again == report  # seeded


def test_run_episodes_with_faults(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    report = epicycle.run_episodes(
        goalkeeper, goalkeeper_plan, episodes=40, seed=1, fail_prob=0.5, event_prob=0.2,
        fault="silent-no-effect", max_loops=3,
    )
    summary = report["summary"]
    assert summary["action_faults"] > 0
    assert summary["goal_reached"] + sum(summary["failure_reports"].values()) + summary["unfinished"] == 40
    with pytest.raises(ValueError, match="fault"):
        epicycle.run_episodes(goalkeeper, goalkeeper_plan, fault="explode")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="fail_prob"):
        epicycle.run_episodes(goalkeeper, goalkeeper_plan, fail_prob=2.0)


def test_an_exception_in_the_behaviour_factory_propagates(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    def factory(action: str) -> Step:
        raise LookupError(f"no driver for {action}")

    executor = epicycle.Executor(goalkeeper, goalkeeper_plan, factory)
    with pytest.raises(LookupError, match="no driver for"):
        executor.tick(Goalkeeper(), 0.0)
