"""Solves the goalkeeper exchange, verifies the plan, and writes it as JSON and SVG.

    python examples/python/solve_and_draw.py [OUT_DIR]      (default: ./out)

Robot 2 may enter the goal area only after sensing that it is free; the plan loops on the
sensing action (a strong cyclic plan). The SVG needs Graphviz `dot`; without it the DOT file
is written instead.
"""

from __future__ import annotations

import sys
from pathlib import Path

import epicycle

EXAMPLE = Path(__file__).resolve().parents[1] / "goalkeeper"


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)

    task = epicycle.ground(EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl")
    print(f"{task.name}: {len(task.fluents)} fluents, {len(task.actions)} actions")
    result = epicycle.solve(task)  # guarantee="auto": strong if possible, else strong cyclic
    if result.plan is None:
        sys.exit(f"no plan: {result.status}")
    plan = result.plan
    print(plan.to_text())

    verdict = epicycle.verify(task, plan)
    print(f"verified: {verdict.ok} ({verdict.guarantee}, {verdict.reachable_nodes} nodes)")
    for node in plan.nodes:
        for edge in node.edges:
            if edge.observed:
                print(f"  node {node.id} senses {edge.observed} -> node {edge.target}")

    (out / "goalkeeper-plan.json").write_text(plan.to_json())
    try:
        (out / "goalkeeper-plan.svg").write_text(plan.to_svg())
        print(f"wrote {out / 'goalkeeper-plan.json'} and {out / 'goalkeeper-plan.svg'}")
    except epicycle.UnsupportedError as error:
        (out / "goalkeeper-plan.dot").write_text(plan.to_dot())
        print(f"{error}\nwrote {out / 'goalkeeper-plan.json'} and the DOT file instead")


if __name__ == "__main__":
    main()
