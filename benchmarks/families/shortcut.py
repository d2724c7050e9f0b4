#!/usr/bin/env python3
"""Generates the `shortcut` family: a cheap action with a dead-end `oneof` outcome beside a long safe route.

The robot stands at the start of a corridor of N cells; the goal is the last cell. From every
corridor cell it may swim to the goal: it arrives, or it drowns (`alive` becomes false, after
which nothing applies: a dead end). The safe route walks the corridor, but K crates stand in it;
each must be pushed into its side cell first, and a push may fail (the crate stays), so the safe
plan is strong cyclic. An all-outcomes determinisation sees the swim as a one-step plan from
every cell, so a heuristic built on it keeps pointing at the shortcut (issue #16, item 1).

  benchmarks/families/shortcut.py OUT_DIR [--sizes 4,8,16,32,64] [--crates-every 3]
  benchmarks/families/shortcut.py OUT_DIR --vanish --gulls 3     # the islands variant

With --vanish a drowned robot is nowhere (the outcome also deletes `robot-at`) and the goal does
not mention `alive`, as in the published islands domain: then "the robot is at no cell" also
explains the dead end, and a generalisation that keeps it instead of "not alive" forbids the
swim only where the relaxation can route around it. With --gulls K, K gulls fly between the
cells, an action with no bearing on the goal, multiplying the states of any plateau (islands'
monkeys play that part).

Writes OUT_DIR/domain.pddl and OUT_DIR/pNN.pddl (NN = corridor length). Every instance has a
strong cyclic plan (walk, and push each crate until it moves) and no strong plan (a push may
fail forever) — stated by construction, checked by `epicycle verify --worlds` in the results.
"""
import argparse
from pathlib import Path

DOMAIN = """(define (domain shortcut)
  (:requirements :typing :non-deterministic :negative-preconditions)
  (:types cell crate gull)
  (:predicates (robot-at ?c - cell) (next ?a ?b - cell) (crate-at ?k - crate ?c - cell)
               (free ?c - cell) (side ?c ?s - cell) (water ?a ?b - cell) (alive)
               (switch-at ?c - cell) (on ?c - cell) (gull-at ?g - gull ?c - cell))
  (:action fly
    :parameters (?g - gull ?from ?to - cell)
    :precondition (and (gull-at ?g ?from) (next ?from ?to))
    :effect (and (not (gull-at ?g ?from)) (gull-at ?g ?to)))
  (:action press
    :parameters (?c - cell)
    :precondition (and (alive) (robot-at ?c) (switch-at ?c))
    :effect (on ?c))
  (:action walk
    :parameters (?from ?to - cell)
    :precondition (and (alive) (robot-at ?from) (next ?from ?to) (free ?to))
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action push-aside
    :parameters (?k - crate ?from ?c ?s - cell)
    :precondition (and (alive) (robot-at ?from) (next ?from ?c) (crate-at ?k ?c) (side ?c ?s) (free ?s))
    :effect (oneof (and (not (crate-at ?k ?c)) (crate-at ?k ?s) (free ?c) (not (free ?s)))
                   (and)))
  (:action swim
    :parameters (?from ?to - cell)
    :precondition (and (alive) (robot-at ?from) (water ?from ?to))
    :effect (oneof (and (not (robot-at ?from)) (robot-at ?to))
                   (and DROWN))))
"""


def domain(vanish):
    return DOMAIN.replace("DROWN", "(not (alive)) (not (robot-at ?from))" if vanish else "(not (alive))")


def problem(n, crates_every, switches_every, water_all, vanish=False, gulls=0):
    cells = [f"c{i}" for i in range(n)]
    crate_cells = [i for i in range(1, n - 1) if i % crates_every == 0]
    sides = {i: f"s{i}" for i in crate_cells}
    crates = {i: f"k{i}" for i in crate_cells}
    init = ["(alive)", "(robot-at c0)"]
    for a, b in zip(cells, cells[1:]):
        init += [f"(next {a} {b})", f"(next {b} {a})"]
    for i, c in enumerate(cells):
        if i in crates:
            init += [f"(crate-at {crates[i]} {c})", f"(side {c} {sides[i]})", f"(free {sides[i]})"]
        else:
            init.append(f"(free {c})")
        if switches_every and i % switches_every == switches_every - 1:
            init.append(f"(switch-at {c})")
        targets = cells[i + 2:] if water_all else cells[-1:]
        init += [f"(water {c} {t})" for t in targets if t != c]
    init += [f"(gull-at g{g} {cells[(g * 7) % n]})" for g in range(gulls)]
    objects = " ".join(cells + list(sides.values())) + " - cell " + " ".join(crates.values()) + " - crate"
    if gulls:
        objects += " " + " ".join(f"g{g}" for g in range(gulls)) + " - gull"
    body = "\n    ".join(init)
    goal_on = " ".join(f"(on {c})" for i, c in enumerate(cells)
                       if switches_every and i % switches_every == switches_every - 1)
    return (f"(define (problem shortcut-{n})\n  (:domain shortcut)\n  (:objects {objects})\n"
            f"  (:init\n    {body})\n  (:goal (and (robot-at {cells[-1]}) {'' if vanish else '(alive) '}{goal_on})))\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--sizes", default="4,8,16,32,64")
    ap.add_argument("--crates-every", type=int, default=3)
    ap.add_argument("--switches-every", type=int, default=0, help="a switch every S cells, all must be on")
    ap.add_argument("--water-all", action="store_true", help="swim from any cell to any cell two or more ahead")
    ap.add_argument("--vanish", action="store_true", help="a drowned robot is nowhere; the goal omits `alive`")
    ap.add_argument("--gulls", type=int, default=0, help="gulls flying between cells, irrelevant to the goal")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "domain.pddl").write_text(domain(a.vanish))
    for n in map(int, a.sizes.split(",")):
        (out / f"p{n:02d}.pddl").write_text(problem(n, a.crates_every, a.switches_every, a.water_all,
                                                             a.vanish, a.gulls))


if __name__ == "__main__":
    main()
