#!/usr/bin/env python3
"""Generates clog-like problems (CLG's logistics with sensing, the domain of cloghuge):
N cities, each with an airport, M-1 locations and a truck, one package per city at one of M
places (its airport or a location, `oneof`), one airplane. Package i must reach location 1 of
city i+1 (mod N), and truck i+1 stands there at the start, where it can sense package i:
a sensing step for a fluent the state knows false, the case `heuristics/sensing.rs` is about.

    generate.py N M > clog-NxM.pddl
"""
import sys


def problem(n: int, m: int) -> str:
    cities = [f"c{i}" for i in range(n)]
    airports = [f"l{i}0" for i in range(n)]
    locations = [f"l{i}{j}" for i in range(n) for j in range(1, m)]
    init = []
    for i in range(n):
        init.append(f"(in_city_a l{i}0 c{i})")
        init += [f"(in_city_l l{i}{j} c{i})" for j in range(1, m)]
        init.append(f"(in_city_t t{i} c{i})")
        init.append(f"(at_tl t{i} l{i}1)" if m > 1 else f"(at_ta t{i} l{i}0)")
    init.append("(at_aa a0 l00)")
    goal = []
    for i in range(n):
        # Package i is somewhere in city i, but never at location 1 (its truck's place).
        places = [f"(at_oa p{i} l{i}0)"] + [f"(at_ol p{i} l{i}{j})" for j in range(2, m)]
        init += [f"(unknown {p})" for p in places]
        init.append("(oneof " + " ".join(places) + ")")
        goal.append(f"(at_ol p{i} l{(i + 1) % n}1)")
    return f"""(define (problem clog-{n}x{m})
(:domain logistics_cont)
(:objects a0 - AIRPLANE {' '.join(cities)} - CITY {' '.join(f't{i}' for i in range(n))} - TRUCK
  {' '.join(locations)} - LOCATION {' '.join(airports)} - AIRPORT
  {' '.join(f'p{i}' for i in range(n))} - OBJ)
(:init
{chr(10).join(init)}
)
(:goal (and {' '.join(goal)})))
"""


if __name__ == "__main__":
    print(problem(int(sys.argv[1]), int(sys.argv[2])), end="")
