#!/usr/bin/env python3
"""Per instance of an A/B pair of CSVs (benchmarks/contingent-ab): outcome, CPU seconds,
expanded states and plan nodes of both, and whether the search was the same (same outcome,
expanded and plan nodes). Usage: same-search.py OUT-base.csv OUT-new.csv"""
import csv, statistics, sys

base = {(r["domain"], r["problem"]): r for r in csv.DictReader(open(sys.argv[1]))}
new = {(r["domain"], r["problem"]): r for r in csv.DictReader(open(sys.argv[2]))}
same = differ = 0
ratios = []
print("| instance | base: outcome, CPU s, expanded, plan nodes | new: outcome, CPU s, expanded, plan nodes | same search |")
print("|---|---|---|---|")
for k in base:
    b, n = base[k], new[k]
    solved = b["outcome"] == n["outcome"] == "solved"
    eq = solved and b["expanded"] == n["expanded"] and b["plan_nodes"] == n["plan_nodes"]
    if solved:
        same += eq
        differ += not eq
        if float(b["cpu_seconds"]) > 0:
            ratios.append(float(n["cpu_seconds"]) / float(b["cpu_seconds"]))
    cell = lambda r: f"{r['outcome']} {r['verified'] or '-'}, {r['cpu_seconds']}, {r['expanded']}, {r['plan_nodes']}"
    print(f"| {k[0]}/{k[1]} | {cell(b)} | {cell(n)} | {'yes' if eq else ('-' if not solved else 'NO')} |")
print(f"\nsolved by both: {same + differ}, same search: {same}, different: {differ}; "
      f"median CPU ratio new/base {statistics.median(ratios):.2f}" if ratios else "")
