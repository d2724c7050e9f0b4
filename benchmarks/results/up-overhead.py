"""Measures the UP path against the native path on shared contingent problems.

native: `epicycle.ground(domain, problem)` + `epicycle.solve(task)`;
UP:     `OneshotPlanner(name="epicycle").solve(problem)` on the ContingentProblem UP's reader
        made from the same files (reading is not timed: a UP user starts with the object).
Each path runs `--repeat` times, interleaved; the medians are compared. Usage (from the repository root,
the package installed as scripts/test-python does):

    .venv/bin/python benchmarks/results/up-overhead.py [--repeat 3] PROBLEM...

PROBLEM is a folder holding d.pddl and p.pddl (CLG layout) or DOMAIN:PROBLEM; the output is
one line per problem, then the median ratio.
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


def files(argument: str) -> tuple[str, str, str]:
    """Returns (label, domain file, problem file)."""
    if ":" in argument:
        domain, problem_file = argument.split(":", 1)
        path = Path(problem_file)
        return f"{path.parent.parent.name}/{path.stem}", domain, problem_file
    folder = Path(argument)
    label = f"{folder.parent.parent.name}/{folder.name}"
    return label, str(folder / "d.pddl"), str(folder / "p.pddl")


def measure(argument: str, repeat: int) -> tuple[str, float]:
    label, domain, problem_file = files(argument)
    native, up_total, parts = [], [], []
    problem = epicycle.up.read_contingent(domain, problem_file)
    # Interleaved, so that a change in the machine's load hits both paths alike.
    for _ in range(repeat):
        task, t_ground = timed(lambda: epicycle.ground(domain, problem_file))
        result, t_solve = timed(lambda: epicycle.solve(task))
        assert result.status == "solved", result.status
        native.append(t_ground + t_solve)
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
    line = (
        f"{label:<36} native {n:7.3f} s   up {u:7.3f} s   ratio {u / n:5.2f}   "
        f"(up: translate {tr:.3f} s, ground_str {gs:.3f} s, solve + read back "
        f"{u - tr - gs:.3f} s; {up_result.metrics['plan_nodes']} plan nodes)"
    )
    return line, u / n


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("problems", nargs="+")
    args = parser.parse_args()
    ratios = []
    for argument in args.problems:
        line, ratio = measure(argument, args.repeat)
        ratios.append(ratio)
        print(line, flush=True)
    print(f"median ratio over {len(ratios)} problems: {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    sys.exit(main())
