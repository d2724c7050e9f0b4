"""Shared helpers of the hardening campaigns: where the binary and the shared benchmarks are."""

import os
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def binary() -> str:
    """The epicycle binary: $EPICYCLE, else the newest built one (release, ci, debug)."""
    if os.environ.get("EPICYCLE"):
        return os.environ["EPICYCLE"]
    built = [ROOT / "target" / p / "epicycle" for p in ("release", "ci", "debug")]
    built = [b for b in built if b.exists()]
    if not built:
        raise SystemExit("no epicycle binary: cargo build -p epicycle-cli (or set EPICYCLE)")
    return str(max(built, key=lambda b: b.stat().st_mtime))


def shared() -> pathlib.Path | None:
    """The shared benchmarks folder ($EPICYCLE_SHARED, else ../shared beside the repository)."""
    for p in (os.environ.get("EPICYCLE_SHARED"), ROOT.parent / "shared", "/work/shared"):
        if p and (pathlib.Path(p) / "benchmarks").is_dir():
            return pathlib.Path(p)
    return None


def run(args, timeout=None, **kw):
    """Runs the binary with `args` from the repository root."""
    return subprocess.run([binary(), *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout, **kw)


def slow_grounding(dir: pathlib.Path, objects: int = 30) -> tuple[str, str]:
    """A problem whose grounding alone never ends: six free parameters over `objects` objects."""
    d, p = dir / "slow-domain.pddl", dir / "slow-problem.pddl"
    d.write_text("(define (domain slow) (:requirements :strips)\n"
                 "  (:predicates (done ?a ?b ?c ?d ?e ?f))\n"
                 "  (:action mark :parameters (?a ?b ?c ?d ?e ?f) :precondition (and)\n"
                 "    :effect (done ?a ?b ?c ?d ?e ?f)))\n")
    objs = " ".join(f"o{i}" for i in range(1, objects + 1))
    p.write_text(f"(define (problem p) (:domain slow) (:objects {objs}) (:init)\n"
                 "  (:goal (done o1 o2 o3 o4 o5 o6)))\n")
    return str(d), str(p)
