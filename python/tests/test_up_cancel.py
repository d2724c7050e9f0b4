"""Ctrl-C stops a long search within a second, in `epicycle.solve` and through UP.

Each test starts a child Python that runs a search taking minutes (an optimal plan over 2^20
states: it explores them all), waits until the search has run for a while, sends SIGINT and
measures, from the signal, how long the child takes to report `KeyboardInterrupt`.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import textwrap
import time

import pytest

if sys.platform == "win32":
    pytest.skip("SIGINT to a child process is POSIX", allow_module_level=True)

BITS = 20

NATIVE = textwrap.dedent(
    f"""
    import signal, sys, time
    import epicycle

    # Ctrl-C as a terminal delivers it: a shell that starts a job in the background (`cmd &`,
    # as some CI runners do) passes SIGINT on ignored, and then Python raises nothing.
    signal.signal(signal.SIGINT, signal.default_int_handler)

    n = {BITS}
    names = [f"b{{i}}" for i in range(n)]
    domain = "(define (domain bits) (:requirements :negative-preconditions) (:predicates "
    domain += " ".join(f"({{b}})" for b in names) + ")"
    for b in names:
        domain += f" (:action set-{{b}} :precondition (not ({{b}})) :effect ({{b}}))"
        domain += f" (:action clear-{{b}} :precondition ({{b}}) :effect (not ({{b}})))"
    domain += ")"
    problem = "(define (problem bits) (:domain bits) (:init) (:goal (and "
    problem += " ".join(f"({{b}})" for b in names) + ")))"
    task = epicycle.ground_str(domain, problem)
    print("searching", flush=True)
    started = time.monotonic()
    try:
        result = epicycle.solve(task, optimal=True, time_limit=300)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("finished", result.status, time.monotonic() - started, flush=True)
    """
)

def bits_problem(n: int = BITS):  # type: ignore[no-untyped-def]
    """The generated search as a UP problem: n bits to set, each can be set and cleared."""
    import unified_planning.shortcuts as ups

    problem = ups.Problem("bits")
    for i in range(n):
        bit = ups.Fluent(f"b{i}")
        problem.add_fluent(bit, default_initial_value=False)
        on = ups.InstantaneousAction(f"set{i}")
        on.add_precondition(ups.Not(bit))
        on.add_effect(bit, True)
        off = ups.InstantaneousAction(f"clear{i}")
        off.add_precondition(bit)
        off.add_effect(bit, False)
        problem.add_actions([on, off])
        problem.add_goal(bit)
    return problem


THROUGH_UP = textwrap.dedent(
    f"""
    import signal, sys, warnings
    warnings.simplefilter("ignore")
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as in NATIVE
    sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r})
    import unified_planning.shortcuts as ups
    import epicycle.up
    from test_up_cancel import bits_problem

    ups.get_environment().credits_stream = None
    epicycle.up.register()
    problem = bits_problem()
    with ups.OneshotPlanner(name="epicycle", params={{"optimal": True}}) as planner:
        print("searching", flush=True)
        try:
            result = planner.solve(problem, timeout=300)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", flush=True)
            sys.exit(0)
    print("finished", result.status, flush=True)
    """
)


def read_line(child: subprocess.Popen[str], timeout: float) -> str:
    assert child.stdout is not None
    ready, _, _ = select.select([child.stdout], [], [], timeout)
    if not ready:
        return ""
    return child.stdout.readline().strip()


def interrupt_after_search_started(script: str, started: str = "searching") -> float:
    """Returns the seconds from SIGINT to the child's `KeyboardInterrupt` line; the child
    prints `started` when the long work begins."""
    child = subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert read_line(child, 120) == started
        time.sleep(1.5)  # well into the work
        assert child.poll() is None, "the work ended before it was interrupted"
        sent = time.monotonic()
        os.kill(child.pid, signal.SIGINT)
        line = read_line(child, 10)
        elapsed = time.monotonic() - sent
        if line != "KeyboardInterrupt" and child.poll() is not None:
            assert child.stderr is not None
            line += child.stderr.read()
        assert line == "KeyboardInterrupt", line
        assert child.wait(timeout=10) == 0
        return elapsed
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def test_ctrl_c_stops_epicycle_solve_within_a_second():
    assert interrupt_after_search_started(NATIVE) < 1.0


def test_ctrl_c_stops_a_solve_through_up_within_a_second():
    pytest.importorskip("unified_planning")
    assert interrupt_after_search_started(THROUGH_UP) < 1.0


def test_ups_timeout_is_the_search_budget():
    """The same search in this process, given UP's `timeout`: it stops there."""
    pytest.importorskip("unified_planning")
    import epicycle.up
    import unified_planning.shortcuts as ups
    from unified_planning.engines import PlanGenerationResultStatus as Status

    ups.get_environment().credits_stream = None
    epicycle.up.register()
    with ups.OneshotPlanner(name="epicycle", params={"optimal": True}) as planner:
        started = time.monotonic()
        result = planner.solve(bits_problem(), timeout=0.5)
        elapsed = time.monotonic() - started
    assert result.status == Status.TIMEOUT
    assert elapsed < 3.0
