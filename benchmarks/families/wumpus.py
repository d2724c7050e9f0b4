#!/usr/bin/env python3
"""Generates the `wumpus` family: CLG's contingent Wumpus world with hazards on the diagonal.

An N×N grid; the agent starts at p1-1 and must grab the gold at pN-N alive. On each pair of
cells next to the diagonal, (pI-(I+1), p(I+1)-I) for I = 2 … N-1, exactly one cell is unsafe,
holding a wumpus or a pit (unknown which, and where). Moving into an unsafe cell kills. A
wumpus is smelled and a pit felt as a breeze in the cells next to it; the agent senses both
where it stands. Each hazard therefore shows only through clauses over neighbouring cells
(`or` in `:init`), so what one observation tells depends on what earlier ones told about the
cells around: a plan's partial states must keep knowledge that lies several clauses away from
the fluents their steps read.

The structure (the domain with its `:observe` actions, `oneof` over each pair's safety, the
`or` clauses linking safety, hazards, stenches and breezes) follows the published CLG
benchmark problem wumpus-contingent-7-4-1 (Albore, Palacios & Geffner); the files are
generated here, not copied, and the adjacency is the full grid's.

  benchmarks/families/wumpus.py OUT_DIR [--sizes 4,5,6,7,8,10]

Writes OUT_DIR/dN.pddl (the domain declares the grid's cells as constants) and OUT_DIR/pN.pddl.
Every instance has a strong plan: walk along the cells off the diagonal, sensing next to each
pair before stepping into it.
"""
import argparse
from pathlib import Path

DOMAIN = """(define (domain wumpus-contingent)
  (:requirements :strips :typing)
  (:types pos)
  (:predicates (adj ?i ?j - pos) (at ?i - pos) (safe ?i - pos)
               (wumpus-at ?x - pos) (alive) (stench ?i - pos) (gold-at ?i - pos)
               (got-the-treasure) (breeze ?i - pos) (pit-at ?p - pos))
  (:constants {cells} - pos)
  (:action smell-wumpus
    :parameters (?pos - pos)
    :precondition (and (alive) (at ?pos))
    :observe (stench ?pos))
  (:action feel-breeze
    :parameters (?pos - pos)
    :precondition (and (alive) (at ?pos))
    :observe (breeze ?pos))
  (:action grab
    :parameters (?i - pos)
    :precondition (and (at ?i) (gold-at ?i) (alive))
    :effect (and (got-the-treasure) (not (gold-at ?i))))
  (:action move
    :parameters (?i - pos ?j - pos)
    :precondition (and (adj ?i ?j) (at ?i) (alive))
    :effect (and (not (at ?i)) (at ?j) (when (not (safe ?j)) (not (alive))))))
"""


def cell(i, j):
    return f"p{i}-{j}"


def problem(n):
    pairs = [(cell(i, i + 1), cell(i + 1, i)) for i in range(2, n)]
    hazards = {c for pair in pairs for c in pair}
    init = ["(at p1-1)", "(alive)", f"(gold-at {cell(n, n)})"]
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            for a, b in ((i + 1, j), (i, j + 1)):
                if a <= n and b <= n:
                    init += [f"(adj {cell(i, j)} {cell(a, b)})", f"(adj {cell(a, b)} {cell(i, j)})"]
            if cell(i, j) not in hazards:
                init.append(f"(safe {cell(i, j)})")
    for a, b in pairs:
        init.append(f"(oneof (safe {a}) (safe {b}))")
    for c in sorted(hazards):
        init += [f"(or (not (safe {c})) (not (wumpus-at {c})))",
                 f"(or (not (safe {c})) (not (pit-at {c})))",
                 f"(or (safe {c}) (wumpus-at {c}) (pit-at {c}))"]
    for sense, hazard in (("stench", "wumpus-at"), ("breeze", "pit-at")):
        for i in range(1, n + 1):
            for j in range(1, n + 1):
                here = cell(i, j)
                near = [cell(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
                        if cell(a, b) in hazards and here not in hazards]
                if not near:
                    continue
                init.append(f"(or (not ({sense} {here})) " + " ".join(f"({hazard} {c})" for c in near) + ")")
                init += [f"(or ({sense} {here}) (not ({hazard} {c})))" for c in near]
    body = "\n    ".join(init)
    return (f"(define (problem wumpus-contingent-{n})\n  (:domain wumpus-contingent)\n"
            f"  (:init\n    {body})\n  (:goal (and (got-the-treasure) (alive))))\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--sizes", default="4,5,6,7,8,10")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    for n in (int(s) for s in a.sizes.split(",")):
        cells = " ".join(cell(i, j) for i in range(1, n + 1) for j in range(1, n + 1))
        (a.out / f"d{n}.pddl").write_text(DOMAIN.format(cells=cells))
        (a.out / f"p{n}.pddl").write_text(problem(n))


if __name__ == "__main__":
    main()
