#!/usr/bin/env python3
"""Generates the `hazards` family: a grid with many hidden hazards, sensing at every step (issue #16).

The robot starts in the top-left cell of an N×N grid (N odd) and must reach the bottom-right
cell. Every even row is a hazard row: each of its cells may hide a hazard (`unknown`), and an
`or` says at least one of its cells is safe; odd rows are safe. The robot may only step onto a
cell it knows is safe, and it learns about a cell only by sensing it from a neighbouring cell,
so every step down is preceded by sensing, and a blocked crossing means walking along the row
above and sensing again. With `--oneof` each hazard row instead hides exactly one hazard
(`oneof` over its cells). Hidden hazards: (N-1)/2 rows × N cells; initial worlds: (2^N − 1)
per hazard row (N per row with `--oneof`).

Solvable by construction: in every world each hazard row has a safe cell, and the safe row
above it reaches every column, so "walk to a column whose cell below is safe, cross, repeat"
reaches the goal; a strong plan is that walk, with a branch per sensing outcome. The generator
checks the construction on every instance before writing it: in 200 sampled worlds the
constraints allow, a path of safe cells reaches the goal.

  benchmarks/families/hazards.py OUT_DIR [--sizes 5,7,9,11] [--oneof]

Writes OUT_DIR/domain.pddl and OUT_DIR/pNN.pddl (NN = side).
"""
import argparse
import random
from pathlib import Path

DOMAIN = """(define (domain hazards)
  (:requirements :strips :typing :negative-preconditions)
  (:types cell)
  (:predicates (at ?c - cell) (adj ?a ?b - cell) (hazard ?c - cell))
  (:action sense
    :parameters (?from ?c - cell)
    :precondition (and (at ?from) (adj ?from ?c))
    :observe (hazard ?c))
  (:action move
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (not (hazard ?to)))
    :effect (and (not (at ?from)) (at ?to))))
"""


def cell(r, c):
    return f"c{r}-{c}"


def problem(n, oneof):
    init = [f"(at {cell(1, 1)})"]
    for r in range(1, n + 1):
        for c in range(1, n + 1):
            if r < n:
                init += [f"(adj {cell(r, c)} {cell(r + 1, c)})", f"(adj {cell(r + 1, c)} {cell(r, c)})"]
            if c < n:
                init += [f"(adj {cell(r, c)} {cell(r, c + 1)})", f"(adj {cell(r, c + 1)} {cell(r, c)})"]
    hazard_rows = [r for r in range(2, n, 2)]
    for r in hazard_rows:
        cells = [cell(r, c) for c in range(1, n + 1)]
        if oneof:
            init.append("(oneof " + " ".join(f"(hazard {x})" for x in cells) + ")")
        else:
            init += [f"(unknown (hazard {x}))" for x in cells]
            init.append("(or " + " ".join(f"(not (hazard {x}))" for x in cells) + ")")
    objects = " ".join(cell(r, c) for r in range(1, n + 1) for c in range(1, n + 1))
    text = f"""(define (problem hazards-{n:02d}{'-oneof' if oneof else ''})
  (:domain hazards)
  (:objects {objects} - cell)
  (:init (and {' '.join(init)}))
  (:goal (at {cell(n, n)})))
"""
    return text, hazard_rows


def check(n, oneof, hazard_rows, samples=200):
    """The construction, on sampled worlds the constraints allow (each hazard row: a non-empty
    set of safe cells, or all but one with --oneof): a path of safe cells reaches the goal."""
    assert n % 2 == 1 and n >= 3, "an odd side of at least 3: the first and last rows are safe"
    assert all(r % 2 == 0 and 1 < r < n for r in hazard_rows)
    rng = random.Random(n)
    for _ in range(samples):
        hazards = set()
        for r in hazard_rows:
            if oneof:
                hazards.add((r, rng.randint(1, n)))
            else:
                row = {(r, c) for c in range(1, n + 1) if rng.random() < 0.8}
                if len(row) == n:
                    row.discard((r, rng.randint(1, n)))
                hazards |= row
        seen, todo = {(1, 1)}, [(1, 1)]
        while todo:
            r, c = todo.pop()
            for x in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
                if 1 <= x[0] <= n and 1 <= x[1] <= n and x not in hazards and x not in seen:
                    seen.add(x)
                    todo.append(x)
        assert (n, n) in seen, f"a world of side {n} with no safe path"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--sizes", default="5,7,9,11")
    ap.add_argument("--oneof", action="store_true", help="one hazard per hazard row (oneof)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "domain.pddl").write_text(DOMAIN)
    for n in (int(s) for s in args.sizes.split(",")):
        text, rows = problem(n, args.oneof)
        check(n, args.oneof, rows)
        (out / f"p{n:02d}.pddl").write_text(text)
        print(f"{out / f'p{n:02d}.pddl'}: {n}x{n}, {len(rows)} hazard rows, {len(rows) * n} hidden hazards")


if __name__ == "__main__":
    main()
