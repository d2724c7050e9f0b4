#!/usr/bin/env python3
"""Same-run comparison of two `epicycle` binaries: per-instance answers of two benchmark CSVs
(written by benchmarks/run in the same run), and every example under several requests.

  benchmarks/results/engines-vs-base.py BASE_BIN NEW_BIN BASE.csv NEW.csv [BASE2.csv NEW2.csv ...]

Per instance of the CSVs: outcome, guarantee, plan nodes and verification, the medians and
their ratio. (States expanded are listed but differ from run to run of one binary: under
`auto`, a cyclic policy is followed by a strong-plan attempt bounded by time.) Then every
instance of the CSVs again with `--guarantee strong-cyclic --time-limit 10`, which has no
time-dependent step, alternating the binaries: the summaries (outcome, guarantee, plan nodes,
expansions, states) and the plan files must be equal byte for byte. Then every example under
several requests, compared the same way. Prints a Markdown report.
"""
import csv, json, statistics, subprocess, sys, tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
REQUESTS = [[], ["--guarantee", "strong"], ["--guarantee", "strong-cyclic"],
            ["--guarantee", "weak"], ["--full-states"], ["--optimal"]]


def load(path):
    with open(path) as f:
        return {(r["domain"], r["problem"]): r for r in csv.DictReader(f)}


def solved(r):
    return r["outcome"] == "solved" and r["verified"] == "yes"


def compare_csv(a_path, b_path):
    a, b = load(a_path), load(b_path)
    keys = sorted(set(a) | set(b))
    out = [f"### `{Path(a_path).name}` vs `{Path(b_path).name}`", "",
           "| domain | instances | solved base | solved new | median s base | median s new | ratio new/base |",
           "|---|---|---|---|---|---|---|"]
    diffs = []
    ratios_all = []
    for d in sorted({k[0] for k in keys}):
        ks = [k for k in keys if k[0] == d]
        both = [k for k in ks if k in a and k in b and solved(a[k]) and solved(b[k])]
        ta = [float(a[k]["seconds"]) for k in both]
        tb = [float(b[k]["seconds"]) for k in both]
        ratios = [max(y, 1e-3) / max(x, 1e-3) for x, y in zip(ta, tb)]
        ratios_all += ratios
        med = lambda xs: f"{statistics.median(xs):.3f}" if xs else "-"
        out.append(f"| {d} | {len(ks)} | {sum(solved(a[k]) for k in ks if k in a)} | "
                   f"{sum(solved(b[k]) for k in ks if k in b)} | {med(ta)} | {med(tb)} | "
                   f"{statistics.median(ratios):.2f} |" if ratios else
                   f"| {d} | {len(ks)} | {sum(solved(a[k]) for k in ks if k in a)} | "
                   f"{sum(solved(b[k]) for k in ks if k in b)} | - | - | - |")
        for k in ks:
            ra, rb = a.get(k), b.get(k)
            fields = ["outcome", "guarantee", "plan_nodes", "verified"]
            if ra is None or rb is None or any(ra[f] != rb[f] for f in fields):
                diffs.append((k, {f: ra and ra[f] for f in fields}, {f: rb and rb[f] for f in fields}))
    sa = sum(solved(r) for r in a.values())
    sb = sum(solved(r) for r in b.values())
    out.append(f"| **total** | {len(keys)} | {sa} | {sb} | | | "
               f"{statistics.median(ratios_all):.2f} |" if ratios_all else "")
    out.append("")
    if diffs:
        out.append(f"{len(diffs)} instances differ in outcome, guarantee, plan nodes or verification:")
        out.append("")
        for k, x, y in diffs:
            out.append(f"- {k[0]} {k[1]}: base {x}, new {y}")
    else:
        out.append(f"All {len(keys)} instances: the same outcome, guarantee, plan nodes and "
                   "verification.")
    out.append("")
    return out


def run(binary, domain, problem, extra, plan, limit=60):
    p = subprocess.run([binary, "solve", str(domain), str(problem), "--format", "json", "--out",
                        str(plan), "--json-summary", "--time-limit", str(limit), *extra],
                       capture_output=True, text=True, timeout=120)
    summary = next((json.loads(l) for l in reversed(p.stderr.splitlines()) if l.startswith("{")), {})
    text = plan.read_text() if plan.exists() else None
    keep = {k: summary.get(k) for k in ["outcome", "guarantee", "plan_nodes", "expanded", "states"]}
    return p.returncode, keep, text, summary.get("engine")


def compare_deterministic(base, new, csv_path):
    rows = list(csv.DictReader(open(csv_path)))
    out = [f"### `{Path(csv_path).name}`'s instances with `--guarantee strong-cyclic --time-limit 10`", ""]
    same_plans = differ = 0
    counts = {}
    for r in rows:
        d, p = ROOT / r["domain_file"], ROOT / r["problem_file"]
        with tempfile.TemporaryDirectory() as tmp:
            extra = ["--guarantee", "strong-cyclic"]
            ca, sa, pa, _ = run(base, d, p, extra, Path(tmp) / "a.json", 10)
            cb, sb, pb, engine = run(new, d, p, extra, Path(tmp) / "b.json", 10)
        key = (sb["outcome"], engine or "none (stopped before the search)")
        counts[key] = counts.get(key, 0) + 1
        # A run stopped by the time limit stops wherever the clock says: only its outcome counts.
        timed = sa["outcome"] == "timeout" and sb["outcome"] == "timeout"
        if (ca, sa, pa) == (cb, sb, pb) or timed:
            same_plans += pa is not None and pa == pb
        else:
            differ += 1
            out.append(f"- differs: {r['domain']} {r['problem']}: base {sa}, new {sb}")
    out.append("")
    out.append(f"{len(rows)} instances; {differ} differ; {same_plans} byte-identical plans; "
               "outcomes by the new binary's engine: "
               + ", ".join(f"{o} by {e}: {n}" for (o, e), n in sorted(counts.items(), key=str)))
    out.append("")
    return out


def compare_examples(base, new):
    out = ["### Examples", "", "| example | request | outcome | guarantee | engine (new) | same summary | same plan file |",
           "|---|---|---|---|---|---|---|"]
    differ = 0
    total = 0
    for domain in sorted(ROOT.glob("examples/**/domain.pddl")):
        problem = domain.with_name("problem.pddl")
        if not problem.exists():
            continue
        for extra in REQUESTS:
            with tempfile.TemporaryDirectory() as tmp:
                ca, sa, pa, _ = run(base, domain, problem, extra, Path(tmp) / "a.json")
                cb, sb, pb, engine = run(new, domain, problem, extra, Path(tmp) / "b.json")
            same = ca == cb and sa == sb
            total += 1
            differ += not (same and pa == pb)
            name = str(domain.parent.relative_to(ROOT / "examples"))
            out.append(f"| {name} | {' '.join(extra) or 'auto'} | {sb['outcome']} | {sb['guarantee'] or ''} | "
                       f"{engine} | {'yes' if same else 'NO'} | {'yes' if pa == pb else 'NO'} |")
    out += ["", f"{total} runs, {differ} differ (exit code, summary or plan file).", ""]
    return out


def main():
    if len(sys.argv) < 5 or len(sys.argv) % 2 == 0:
        sys.exit(__doc__)
    base, new = sys.argv[1], sys.argv[2]
    out = []
    for i in range(3, len(sys.argv), 2):
        out += compare_csv(sys.argv[i], sys.argv[i + 1])
    for i in range(3, len(sys.argv), 2):
        out += compare_deterministic(base, new, sys.argv[i])
    out += compare_examples(base, new)
    print("\n".join(out))


if __name__ == "__main__":
    main()
