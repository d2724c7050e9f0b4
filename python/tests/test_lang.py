"""parse, ground, ground_str, Task, the diagnostics and the exception tree."""

from __future__ import annotations

from pathlib import Path

import pytest

import epicycle
from conftest import GOALKEEPER

MOVE_DOMAIN = """(define (domain d)
  (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (oneof (and (not (at ?a)) (at ?b)) (and))))
"""
MOVE_PROBLEM = """(define (problem p) (:domain d) (:objects l1 l2)
  (:init (at l1) (road l1 l2)) (:goal (at l2)))"""


def test_ground_reads_the_goalkeeper_task(goalkeeper: epicycle.Task) -> None:
    assert goalkeeper.name == "robot2-becomes-goalkeeper"
    assert goalkeeper.fluents == ["(area-free)", "(near-area r2)", "(in-area r2)", "(at-goal-pos r2)"]
    assert "(sense-free-area r2)" in goalkeeper.actions
    assert goalkeeper.sensing_actions == ["(sense-free-area r2)"]
    assert goalkeeper.observations == [("(sense-free-area r2)", ["(area-free)"])]
    assert "(area-free)" in goalkeeper.non_inertial
    assert "(area-free)" in goalkeeper.initial_unknown
    assert "(near-area r2)" in goalkeeper.initial_false
    assert goalkeeper.warnings == []
    stats = goalkeeper.stats
    assert stats["actions"] == 4 and stats["sensing_actions"] == 1 and stats["fluents"] == 4
    assert "4 fluents, 4 actions" in repr(goalkeeper)


def test_ground_accepts_str_and_pathlike() -> None:
    as_str = epicycle.ground(str(GOALKEEPER / "domain.pddl"), str(GOALKEEPER / "problem.pddl"))
    as_path = epicycle.ground(GOALKEEPER / "domain.pddl", GOALKEEPER / "problem.pddl")
    assert as_str.actions == as_path.actions


def test_ground_str_grounds_text_and_compiles_statics_away() -> None:
    task = epicycle.ground_str(MOVE_DOMAIN, MOVE_PROBLEM)
    assert task.actions == ["(move l1 l2)"]
    assert "(at l2)" in task.fluents
    assert "(road l1 l2)" not in task.fluents  # static


def test_ground_error_carries_located_diagnostics() -> None:
    domain = MOVE_DOMAIN.replace("(at ?b)) (and)", "(holding ?b)) (and)")
    with pytest.raises(epicycle.GroundError) as caught:
        epicycle.ground_str(domain, MOVE_PROBLEM, domain_name="move.pddl")
    error = caught.value
    assert isinstance(error, epicycle.InputError) and isinstance(error, epicycle.EpicycleError)
    [d] = error.errors
    assert (d.code, d.name, d.severity) == ("E0203", "unknown-predicate", "error")
    assert (d.file, d.line, d.column) == ("move.pddl", 6, 40)
    assert (d.end_line, d.end_column) == (6, 47)
    assert "holding" in d.message
    # Rendered like the CLI: the code, the place, the source line and a caret.
    text = str(error)
    assert text.startswith("error[E0203]: unknown predicate `holding`")
    assert "--> move.pddl:6:40" in text
    assert "^^^^^^^" in text
    assert str(d) == d.rendered and "E0203" in repr(d)


def test_every_error_is_reported_not_only_the_first() -> None:
    domain = MOVE_DOMAIN.replace("(at ?a) (road ?a ?b)", "(at ?a ?a) (rood ?a ?b)")
    with pytest.raises(epicycle.GroundError) as caught:
        epicycle.ground_str(domain, MOVE_PROBLEM)
    codes = sorted(d.code for d in caught.value.errors)
    assert codes == ["E0203", "E0204"]


def test_syntax_errors_raise_parse_error_with_line_and_column() -> None:
    problem = "(define (problem p) (:domain d)\n  (:objects l1 l2)\n  (:init (at l1) (:goal (at l2)))"
    with pytest.raises(epicycle.ParseError) as caught:
        epicycle.ground_str(MOVE_DOMAIN, problem, problem_name="broken.pddl")
    first = caught.value.errors[0]
    assert first.code == "E0001" and first.file == "broken.pddl"
    assert (first.line, first.column) == (1, 1)


def test_parse_checks_text_and_files(tmp_path: Path) -> None:
    assert epicycle.parse(GOALKEEPER / "domain.pddl") == []
    assert epicycle.parse(str(GOALKEEPER / "problem.pddl")) == []
    assert epicycle.parse(MOVE_DOMAIN) == []
    with pytest.raises(epicycle.ParseError) as caught:
        epicycle.parse("(define (domain d)\n  (:predicates (at ?l)", name="cut.pddl")
    [d] = caught.value.diagnostics
    assert (d.code, d.file, d.line, d.column) == ("E0001", "cut.pddl", 2, 3)
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain d) (:action))\n")
    with pytest.raises(epicycle.ParseError) as caught:
        epicycle.parse(bad)
    assert caught.value.diagnostics[0].file == str(bad)


def test_parse_of_a_missing_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(epicycle.ParseError) as caught:
        epicycle.parse(tmp_path / "missing.pddl")
    assert caught.value.diagnostics[0].code == "E0007"


def test_warnings_do_not_raise() -> None:
    problem = MOVE_PROBLEM.replace("(:domain d)", "(:domain other)")
    task = epicycle.ground_str(MOVE_DOMAIN, problem)
    assert [w.code for w in task.warnings] == ["W0003"]
    assert task.warnings[0].severity == "warning"
