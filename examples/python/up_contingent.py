"""Solve a Unified Planning ContingentProblem with epicycle and print the conditional plan.

A robot in the hall must reach the street; exactly one of two doors is open and it does not
know which, so it senses a door and branches on what it sees. Then a contingent benchmark
(doors5, vendored in benchmarks/suites/ref/) read with UP's own PDDL reader.

Run: python examples/python/up_contingent.py   (needs `pip install unified-planning==1.3.0`)
"""

from __future__ import annotations

from pathlib import Path

import epicycle.up
import unified_planning.shortcuts as ups
from unified_planning.model import ContingentProblem, SensingAction


def door_problem() -> ContingentProblem:
    Door = ups.UserType("Door")
    opened = ups.Fluent("opened", ups.BoolType(), d=Door)
    outside = ups.Fluent("outside")
    problem = ContingentProblem("doors", initial_defaults={ups.BoolType(): ups.FALSE()})
    problem.add_fluent(opened)
    problem.add_fluent(outside)
    front, back = ups.Object("front", Door), ups.Object("back", Door)
    problem.add_objects([front, back])

    look = SensingAction("look", d=Door)  # observes whether a door is open
    look.add_observed_fluent(opened(look.d))
    cross = ups.InstantaneousAction("cross", d=Door)
    cross.add_precondition(opened(cross.d))
    cross.add_effect(outside, True)
    problem.add_actions([look, cross])

    problem.add_oneof_initial_constraint([opened(front), opened(back)])
    problem.add_goal(outside)
    return problem


def main() -> None:
    ups.get_environment().credits_stream = None
    epicycle.up.register()  # UP 1.3.0 has no entry points: add the engine to the factory

    problem = door_problem()
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem)
    print(f"{planner.name}: {result.status.name} ({result.metrics['guarantee']} plan)")
    print(result.plan)

    benchmark = (
        Path(__file__).resolve().parents[2]
        / "benchmarks/suites/ref/contingent/doors/clg-kreplanner/doors5"
    )
    doors5 = epicycle.up.read_contingent(
        str(benchmark / "d.pddl"), str(benchmark / "p.pddl")
    )
    with ups.OneshotPlanner(problem_kind=doors5.kind) as planner:
        result = planner.solve(doors5, timeout=60)
    print(
        f"doors5 (read with UP's PDDLReader): {result.status.name}, {result.metrics['plan_nodes']} plan nodes"
    )


if __name__ == "__main__":
    main()
