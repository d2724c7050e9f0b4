"""Measures the UP path against the native path on shared contingent problems.

native: `epicycle.ground(domain, problem)` + `epicycle.solve(task)`;
UP:     `OneshotPlanner(name="epicycle").solve(problem)` on the ContingentProblem UP's reader
        made from the same files (reading is not timed: a UP user starts with the object).
Each path runs `--repeat` times; the medians are compared. Usage (from the repository root,
the package installed as scripts/test-python does):

    .venv/bin/python benchmarks/results/up-overhead.py [--repeat 3] FOLDER...

FOLDER holds d.pddl and p.pddl (CLG layout); the output is one line per problem.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import epicycle
import epicycle.up
import unified_planning.shortcuts as ups
from epicycle.up import _translate

warnings.simplefilter("ignore")
ups.get_environment().credits_stream = None
epicycle.up.register()


def timed(function):  # type: ignore[no-untyped-def]
    started = time.perf_counter()
    value = function()
    return value, time.perf_counter() - started


def measure(folder: Path, repeat: int) -> str:
    domain, problem_file = str(folder / "d.pddl"), str(folder / "p.pddl")
    native, up_total, parts = [], [], []
    for _ in range(repeat):
        task, t_ground = timed(lambda: epicycle.ground(domain, problem_file))
        result, t_solve = timed(lambda: epicycle.solve(task))
        assert result.status == "solved", result.status
        native.append(t_ground + t_solve)
    problem = epicycle.up.read_contingent(domain, problem_file)
    for _ in range(repeat):
        with ups.OneshotPlanner(name="epicycle") as planner:
            up_result, t_up = timed(lambda: planner.solve(problem))
        assert up_result.plan is not None, up_result.status
        up_total.append(t_up)
        translation, t_translate = timed(lambda: _translate.translate(problem))
        _, t_ground_str = timed(
            lambda: epicycle.ground_str(translation.domain_text, translation.problem_text)
        )
        parts.append((t_translate, t_ground_str))
    n, u = statistics.median(native), statistics.median(up_total)
    tr = statistics.median(p[0] for p in parts)
    gs = statistics.median(p[1] for p in parts)
    return (
        f"{folder.parent.parent.name}/{folder.name:<18} native {n:8.3f} s   up {u:8.3f} s   "
        f"ratio {u / n:6.2f}   (up: translate {tr:.3f} s, ground_str {gs:.3f} s, "
        f"solve + read back {u - tr - gs:.3f} s; {up_result.metrics['plan_nodes']} plan nodes)"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("folders", nargs="+", type=Path)
    args = parser.parse_args()
    for folder in args.folders:
        print(measure(folder, args.repeat), flush=True)


if __name__ == "__main__":
    sys.exit(main())
