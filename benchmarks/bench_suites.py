"""The benchmark suites vendored in benchmarks/suites/ and the instances of each named suite.

Two roots with the same layout (`fond/<domain>/…`, `contingent/<domain>/<variant>/…`):

  benchmarks/suites/ref/       the instances of REFERENCE.md, plain files in git
  benchmarks/suites/unpacked/  the whole collection, unpacked on first use from fond.tar.xz and
                               contingent.tar.xz (git-ignored; re-unpacked when an archive changes)

Used by the benchmark scripts beside this file (they import it: a script's own folder is on
sys.path) and by benchmarks/suites/vendor, which builds both from a copy of the collection.
"""
import csv, os, re, shutil, sys, tarfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SUITES = ROOT / "benchmarks" / "suites"
REF = SUITES / "ref"
UNPACKED = SUITES / "unpacked"
REFERENCE = SUITES / "REFERENCE.md"
ARCHIVES = ("fond", "contingent")
NAMES = ("fond-ref", "contingent-ref", "fond-all", "contingent-all")


def stamp(archive):
    """Size and FNV-1a 64 of an archive's bytes (the Rust tests compute the same)."""
    data = Path(archive).read_bytes()
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{len(data)} {h:016x}"


_checked = False


def unpacked(quiet=False):
    """The whole collection, unpacking an archive whose folder is missing or stale (checked once
    per process)."""
    global _checked
    if _checked:
        return UNPACKED
    UNPACKED.mkdir(parents=True, exist_ok=True)
    for name in ARCHIVES:
        archive = SUITES / f"{name}.tar.xz"
        want = stamp(archive)
        stamp_file = UNPACKED / f"{name}.stamp"
        if (UNPACKED / name).is_dir() and stamp_file.exists() and stamp_file.read_text().strip() == want:
            continue
        if not quiet:
            print(f"unpacking {archive.relative_to(ROOT)} into {UNPACKED.relative_to(ROOT)}/ (once)",
                  file=sys.stderr)
        # Unpack beside the target and rename it into place, so a concurrent reader (another
        # script, a test) sees either no folder or a complete one.
        tmp = UNPACKED / f".tmp-{name}-{os.getpid()}"
        shutil.rmtree(tmp, ignore_errors=True)
        with tarfile.open(archive, "r:xz") as tar:
            if hasattr(tarfile, "data_filter"):
                tar.extractall(tmp, filter="data")
            else:
                tar.extractall(tmp)
        shutil.rmtree(UNPACKED / name, ignore_errors=True)
        try:
            (tmp / name).rename(UNPACKED / name)
        except OSError:
            pass  # another process put a complete copy there first
        shutil.rmtree(tmp, ignore_errors=True)
        stamp_file.write_text(want + "\n")
    _checked = True
    return UNPACKED


def root_for(suite):
    """The root a named suite's files live under (unpacking the archives for the `-all` ones)."""
    return REF if suite.endswith("-ref") else unpacked()


def reference_md(bench):
    """REFERENCE.md of a root given with --bench, else the vendored one."""
    own = Path(bench) / "REFERENCE.md"
    return own if own.exists() else REFERENCE


def reference_rows(reference, section):
    """(domain, problem) pairs of a per-instance table in REFERENCE.md."""
    text = Path(reference).read_text()
    part = text.split(section, 1)[1]
    rows = []
    for line in part.splitlines()[1:]:
        if line.startswith("## "):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 2 and cells[0] not in ("domain", "---") and not cells[0].startswith("-"):
            rows.append((cells[0], cells[1]))
    return rows


def fond_manifest(bench):
    rows = []
    with open(Path(bench) / "fond" / "manifest.tsv") as f:
        for r in csv.DictReader(f, delimiter="\t"):
            rows.append((r["domain"], Path(r["problem_file"]).stem,
                         Path(bench) / "fond" / r["domain_file"], Path(bench) / "fond" / r["problem_file"]))
    return rows


def contingent_all(bench):
    rows = []
    base = Path(bench) / "contingent"
    for dom in sorted(p for p in base.iterdir() if p.is_dir()):
        clg = dom / "clg-kreplanner"
        if clg.is_dir():
            for inst in sorted(p for p in clg.iterdir() if p.is_dir()):
                if (inst / "d.pddl").exists() and (inst / "p.pddl").exists():
                    rows.append((dom.name, inst.name, inst / "d.pddl", inst / "p.pddl"))
                elif (inst / "domain.pddl").exists():
                    for prob in sorted(inst.glob("pfile*")):
                        rows.append((dom.name, inst.name, inst / "domain.pddl", prob))
        mynd = dom / "mynd"
        if mynd.is_dir():
            domain = next((p for p in (mynd / "domain.pddl", mynd / "domain_POND.ppddl") if p.exists()), None)
            if domain:
                for prob in sorted(mynd.iterdir()):
                    if prob != domain and prob.suffix in (".pddl", ".ppddl"):
                        rows.append((dom.name, prob.stem, domain, prob))
    return rows


def natural(s):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def instances(bench, suite, domains=(), reference=None):
    """(domain, problem, domain_file, problem_file) rows of a named suite under `bench`."""
    reference = reference or reference_md(bench)
    if suite == "fond-all":
        rows = fond_manifest(bench)
    elif suite == "contingent-all":
        rows = contingent_all(bench)
    elif suite == "fond-ref":
        man = {(d, p): (d, p, df, pf) for d, p, df, pf in fond_manifest(bench)}
        rows = [man[k] for k in reference_rows(reference, "## FOND per-instance times") if k in man]
    elif suite == "contingent-ref":
        allc = {(d, p): (d, p, df, pf) for d, p, df, pf in contingent_all(bench)}
        rows = [allc[k] for k in reference_rows(reference, "## Contingent (sensing") if k in allc]
    else:
        sys.exit(f"unknown suite {suite} (one of {', '.join(NAMES)})")
    if domains:
        rows = [r for r in rows if r[0] in domains]
    return rows


def split_halves():
    """{(suite, domain): half} from benchmarks/split.tsv (suite is `fond` or `contingent`)."""
    halves = {}
    for line in (ROOT / "benchmarks" / "split.tsv").read_text().splitlines():
        if line.startswith("#") or line.startswith("suite\t") or not line.strip():
            continue
        suite, domain, _family, half = line.split("\t")
        halves[(suite, domain)] = half
    return halves


def in_half(suite, rows, half):
    """The rows of `suite` (a suite name such as fond-ref) whose domain is in `half`."""
    kind = "fond" if suite.startswith("fond") else "contingent"
    halves = split_halves()
    return [r for r in rows if halves.get((kind, r[0])) == half]


def resolve(path):
    """A file named in a results CSV (relative to the repository), unpacking the archives if it
    lives there."""
    p = str(path)
    if p.startswith("benchmarks/suites/unpacked/"):
        unpacked(quiet=True)
    return ROOT / p
