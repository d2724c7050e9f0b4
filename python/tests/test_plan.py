"""solve, the Plan graph and its formats, verify."""

from __future__ import annotations

import json
import shutil
import threading
import time

import pytest

import epicycle
from conftest import BENCHMARKS

UNSOLVABLE_DOMAIN = """(define (domain locked)
  (:predicates (have-key) (open))
  (:action open-door :parameters () :precondition (have-key) :effect (open)))"""
UNSOLVABLE_PROBLEM = """(define (problem p) (:domain locked) (:init) (:goal (open)))"""

NONDET_DOMAIN = """(define (domain d)
  (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (oneof (and (not (at ?a)) (at ?b)) (and))))"""
NONDET_PROBLEM = """(define (problem p) (:domain d) (:objects l1 l2)
  (:init (at l1) (road l1 l2)) (:goal (at l2)))"""


def test_goalkeeper_plan_is_strong_cyclic_and_branches_on_sensing(
    goalkeeper_plan: epicycle.Plan,
) -> None:
    plan = goalkeeper_plan
    assert plan.guarantee == "strong-cyclic"
    assert not plan.is_acyclic()
    assert len(plan) == len(plan.nodes) == 5 and plan.step_count == 4
    assert [n.id for n in plan.nodes] == list(range(5))
    start = plan.nodes[plan.initial]
    assert start.actions == ["(go-near-area r2)"]
    assert "(near-area r2)" in start.known_false
    [sensing] = [n for n in plan.nodes if n.is_sensing]
    assert sensing.actions == ["(sense-free-area r2)"]
    assert "(near-area r2)" in sensing.known_true
    branches = {tuple(e.observed): e.target for e in sensing.edges}
    assert set(branches) == {("(area-free)",), ("(not (area-free))",)}
    # Not free: sense again (the loop); free: enter the area.
    assert branches[("(not (area-free))",)] == sensing.id
    enter = plan.nodes[branches[("(area-free)",)]]
    assert enter.actions == ["(enter-area r2)"] and "(area-free)" in enter.known_true
    goals = [n for n in plan.nodes if n.is_goal]
    assert len(goals) == 1 and goals[0].actions == [] and goals[0].edges == []
    assert "(at-goal-pos r2)" in goals[0].known_true


def test_edges_mirror_the_json_format(goalkeeper_plan: epicycle.Plan) -> None:
    data = json.loads(goalkeeper_plan.to_json())
    assert data["format"] == "epicycle-plan/1"
    assert data["guarantee"] == "strong-cyclic" and data["initial"] == goalkeeper_plan.initial
    from_json = sorted(
        (n["id"], e["to"], tuple(e["observed"])) for n in data["nodes"] for e in n["edges"]
    )
    from_edges = sorted((e.source, e.target, tuple(e.observed)) for e in goalkeeper_plan.edges)
    assert from_json == from_edges
    for e in goalkeeper_plan.edges:
        node = goalkeeper_plan.nodes[e.source]
        assert e.action == " ".join(node.actions)
        assert e.observation == e.observed and e.outcome == e.outcomes == []
        assert e.label == " ".join(e.observed)
    for n, j in zip(goalkeeper_plan.nodes, data["nodes"]):
        assert n.known == j["known"] and n.actions == j["actions"] and n.is_goal == j["goal"]


def test_text_and_dot(goalkeeper_plan: epicycle.Plan) -> None:
    text = goalkeeper_plan.to_text()
    assert text.startswith("; strong-cyclic plan, 4 steps, 5 nodes")
    assert "if (area-free) goto 2" in text and "else goto 1" in text
    dot = goalkeeper_plan.to_dot()
    assert dot.startswith("digraph") and "sense-free-area" in dot


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")
def test_svg_via_graphviz(goalkeeper_plan: epicycle.Plan) -> None:
    svg = goalkeeper_plan._repr_svg_()
    assert "<svg" in svg and "sense&#45;free&#45;area" in svg
    assert goalkeeper_plan.to_svg() == svg


def test_svg_without_graphviz_is_a_clear_error(
    goalkeeper_plan: epicycle.Plan, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(epicycle.UnsupportedError, match="Graphviz"):
        goalkeeper_plan._repr_svg_()


def test_verify_accepts_the_plan(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    v = epicycle.verify(goalkeeper, goalkeeper_plan)
    assert v.ok and bool(v) and v.errors == []
    assert v.guarantee == "strong-cyclic" and v.strongest == "strong-cyclic"
    assert v.reachable_nodes == 5


def test_verify_rejects_a_plan_claiming_strong(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    data = json.loads(goalkeeper_plan.to_json())
    data["guarantee"] = "strong"
    forged = epicycle.Plan.from_json(goalkeeper, json.dumps(data))
    v = epicycle.verify(goalkeeper, forged)
    assert not v.ok and not v
    assert v.guarantee == "strong" and len(v.errors) == 1 and "cycle" in v.errors[0]


def test_verify_rejects_a_missing_sensing_branch(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    data = json.loads(goalkeeper_plan.to_json())
    for node in data["nodes"]:
        node["edges"] = [e for e in node["edges"] if e["observed"] != ["(not (area-free))"]]
    v = epicycle.verify(goalkeeper, epicycle.Plan.from_json(goalkeeper, json.dumps(data)))
    assert not v.ok and "has no edge" in v.errors[0]


def test_verify_worlds_runs_the_plan_in_every_initial_world(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    from conftest import GOALKEEPER

    v = epicycle.verify(goalkeeper, goalkeeper_plan, worlds=True)
    assert v.ok and v.errors == [] and v.worlds_failing == 0
    assert v.worlds_checked is not None and v.worlds_checked >= 1 and v.exhaustive
    # The same from the files.
    files = (GOALKEEPER / "domain.pddl", GOALKEEPER / "problem.pddl")
    assert epicycle.verify(files, goalkeeper_plan, worlds=True).ok
    # The knowledge-level verifier leaves the world fields empty.
    assert epicycle.verify(goalkeeper, goalkeeper_plan).worlds_checked is None


def test_verify_worlds_rejects_a_missing_sensing_branch(
    goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan
) -> None:
    data = json.loads(goalkeeper_plan.to_json())
    for node in data["nodes"]:
        node["edges"] = [e for e in node["edges"] if e["observed"] != ["(not (area-free))"]]
    forged = epicycle.Plan.from_json(goalkeeper, json.dumps(data))
    v = epicycle.verify(goalkeeper, forged, worlds=True)
    assert not v.ok and v.worlds_failing and "no edge fits" in v.errors[0]


def test_verify_worlds_says_what_it_cannot_interpret() -> None:
    domain = """(define (domain u) (:predicates (p) (obs) (done))
      (:action look :parameters () :sensing-model (when (p) (obs)))
      (:action finish :parameters () :effect (done)))"""
    problem = "(define (problem u1) (:domain u) (:init (unknown (p))) (:goal (done)))"
    task = epicycle.ground_str(domain, problem)
    result = epicycle.solve(task)
    assert result.plan is not None
    with pytest.raises(epicycle.UnsupportedError, match="sensing model"):
        epicycle.verify(task, result.plan, worlds=True)


def test_plan_round_trips_through_json(goalkeeper: epicycle.Task, goalkeeper_plan: epicycle.Plan) -> None:
    again = epicycle.Plan.from_json(goalkeeper, goalkeeper_plan.to_json())
    assert again.to_json() == goalkeeper_plan.to_json()
    assert epicycle.verify(goalkeeper, again).ok


def test_verify_reads_a_plan_of_another_task_object_by_name(goalkeeper_plan: epicycle.Plan) -> None:
    from conftest import GOALKEEPER

    other = epicycle.ground(GOALKEEPER / "domain.pddl", GOALKEEPER / "problem.pddl")
    assert epicycle.verify(other, goalkeeper_plan).ok


def test_plan_from_bad_json_raises(goalkeeper: epicycle.Task) -> None:
    with pytest.raises(epicycle.PlanFormatError, match="not a plan"):
        epicycle.Plan.from_json(goalkeeper, "{}")
    with pytest.raises(epicycle.PlanFormatError, match="unknown action"):
        epicycle.Plan.from_json(
            goalkeeper,
            json.dumps({"format": "epicycle-plan/1", "guarantee": "weak", "initial": 0,
                        "nodes": [{"id": 0, "known": [], "actions": ["(fly r2)"], "goal": False, "edges": []}]}),
        )


def test_guarantees_on_a_nondeterministic_task() -> None:
    task = epicycle.ground_str(NONDET_DOMAIN, NONDET_PROBLEM)
    cyclic = epicycle.solve(task)
    assert cyclic.status == "solved" and cyclic.plan is not None
    assert cyclic.plan.guarantee == "strong-cyclic"
    [step] = [n for n in cyclic.plan.nodes if not n.is_goal]
    assert sorted(e.outcomes for e in step.edges) == [[0], [1]]
    assert sorted(e.label for e in step.edges) == ["outcome 1", "outcome 2"]
    assert epicycle.verify(task, cyclic.plan).ok
    # No strong plan: the move may fail forever.
    strong = epicycle.solve(task, "strong")
    assert strong.status == "unsolvable" and strong.plan is None and not strong
    weak = epicycle.solve(task, guarantee="weak")
    assert weak.plan is not None and weak.plan.guarantee == "weak"
    assert epicycle.verify(task, weak.plan).ok
    optimal = epicycle.solve(task, optimal=True)
    assert optimal.plan is not None and epicycle.verify(task, optimal.plan).ok


def test_no_plan_is_a_status_not_an_exception() -> None:
    task = epicycle.ground_str(UNSOLVABLE_DOMAIN, UNSOLVABLE_PROBLEM)
    result = epicycle.solve(task)
    assert result.status == "unsolvable" and result.plan is None and not result.solved
    assert "unsolvable" in repr(result)
    assert result.stats["plan_nodes"] == 0 and result.stats["guarantee"] is None


def test_bad_arguments_raise_value_error(goalkeeper: epicycle.Task) -> None:
    with pytest.raises(ValueError, match="guarantee"):
        epicycle.solve(goalkeeper, "partial")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="time_limit"):
        epicycle.solve(goalkeeper, time_limit=-1.0)
    with pytest.raises(ValueError, match="max_parallel"):
        epicycle.solve(goalkeeper, max_parallel=0)


def test_stats_count_the_search(goalkeeper: epicycle.Task) -> None:
    stats = epicycle.solve(goalkeeper).stats
    assert stats["guarantee"] == "strong-cyclic" and stats["plan_nodes"] == 5
    assert stats["expanded"] >= 4 and stats["states"] >= stats["expanded"]
    assert stats["seconds"] >= 0.0 and stats["strong_impossible"] is True
    # The engine that answered, named as the CLI's summary line names it (`engine policy`).
    assert stats["engine"] == "policy"


MID = BENCHMARKS / "fond" / "doors"


def test_limits_stop_the_search_with_a_status() -> None:
    task = epicycle.ground(MID / "domain.pddl", MID / "p11.pddl")
    assert epicycle.solve(task, time_limit=0.0).status == "timeout"
    out_of_memory = epicycle.solve(task, memory_limit_mb=0).status
    assert out_of_memory is epicycle.Outcome.OUT_OF_MEMORY
    # The word before 0.1, still accepted in comparisons.
    assert out_of_memory == "memory-limit"


# A search that takes a few tenths of a second (doors p11 now takes milliseconds).
SLOW = BENCHMARKS / "fond" / "triangle-tireworld"


def test_the_gil_is_released_during_search() -> None:
    task = epicycle.ground(SLOW / "domain.pddl", SLOW / "p21.pddl")
    results: list = []
    worker = threading.Thread(target=lambda: results.append(epicycle.solve(task)))
    spins = 0
    started = time.perf_counter()
    worker.start()
    while worker.is_alive():
        spins += 1  # Python bytecode runs only while the search does not hold the GIL
    elapsed = time.perf_counter() - started
    worker.join()
    assert results[0].status == "solved"
    assert elapsed > 0.05, "the search was too short to tell"
    assert spins > 10_000, f"the main thread ran {spins} loops in {elapsed:.2f} s"


def test_nodes_and_edges_are_built_once(goalkeeper_plan: epicycle.Plan) -> None:
    # plan.nodes[i] in a loop must not rebuild the graph: the objects are made once and shared.
    assert goalkeeper_plan.nodes[1] is goalkeeper_plan.nodes[1]
    edges = goalkeeper_plan.edges
    assert [e for n in goalkeeper_plan.nodes for e in n.edges] == edges
    assert all(a is b for a, b in zip((e for n in goalkeeper_plan.nodes for e in n.edges), edges))


def test_partial_states_can_be_turned_off() -> None:
    # Triangle-tireworld p1: regressed nodes serve many states (8 nodes); over full knowledge
    # states the plan has one node per state it reaches (38).
    task = epicycle.ground(SLOW / "domain.pddl", SLOW / "p1.pddl")
    partial = epicycle.solve(task)
    full = epicycle.solve(task, partial_states=False)
    assert partial.plan is not None and full.plan is not None
    assert epicycle.verify(task, partial.plan).ok and epicycle.verify(task, full.plan).ok
    assert len(partial.plan.nodes) < len(full.plan.nodes)
