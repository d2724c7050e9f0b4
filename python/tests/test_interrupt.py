"""Ctrl-C stops a long grounding within a second, in `epicycle.ground` and `epicycle.ground_str`.

Grounding runs on a thread of its own while the calling thread runs Python's signal handlers;
on `KeyboardInterrupt` the grounding's budget is cancelled (it stops at its next check inside
the operator loops). Before, the call held the thread in native code until grounding ended,
here minutes: Ctrl-C did nothing. The task: an action with six free parameters over 30
objects, 729 million bindings, every one reachable.
"""

from __future__ import annotations

import sys
import textwrap

import pytest

if sys.platform == "win32":
    pytest.skip("SIGINT to a child process is POSIX", allow_module_level=True)

from test_up_cancel import interrupt_after_search_started

SLOW = textwrap.dedent(
    """
    import os, signal, sys, tempfile
    import epicycle

    signal.signal(signal.SIGINT, signal.default_int_handler)  # as a terminal delivers it
    domain = '''(define (domain slow) (:requirements :strips)
      (:predicates (done ?a ?b ?c ?d ?e ?f))
      (:action mark :parameters (?a ?b ?c ?d ?e ?f) :precondition (and)
        :effect (done ?a ?b ?c ?d ?e ?f)))'''
    objects = " ".join(f"o{i}" for i in range(1, 31))
    problem = f"(define (problem p) (:domain slow) (:objects {objects}) (:init) (:goal (done o1 o2 o3 o4 o5 o6)))"
    if sys.argv[1] == "files":
        folder = tempfile.mkdtemp()
        paths = [os.path.join(folder, n) for n in ("domain.pddl", "problem.pddl")]
        for path, text in zip(paths, (domain, problem)):
            with open(path, "w") as f:
                f.write(text)
        ground = lambda: epicycle.ground(*paths)
    else:
        ground = lambda: epicycle.ground_str(domain, problem)
    print("grounding", flush=True)
    try:
        ground()
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("finished", flush=True)
    """
)


@pytest.mark.parametrize("source", ["files", "text"])
def test_ctrl_c_stops_a_long_grounding_within_a_second(source: str) -> None:
    script = SLOW.replace("sys.argv[1]", repr(source))
    assert interrupt_after_search_started(script, started="grounding") < 1.0
