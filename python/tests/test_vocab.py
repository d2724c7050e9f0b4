"""The Python enums of epicycle.vocab say what the Rust vocabulary (epicycle_plan::vocab) says."""

from __future__ import annotations

import enum

import epicycle
import epicycle._native as native
from epicycle import ExitCode, Guarantee, Limit, Outcome


def _member(word: str) -> str:
    return word.upper().replace("-", "_")


def test_the_enums_match_the_rust_table() -> None:
    table = native.vocabulary()
    assert [(o.value, int(o.exit_code)) for o in Outcome] == [tuple(t) for t in table["outcomes"]]
    assert [g.value for g in Guarantee] == list(table["guarantees"])
    assert [(e.name, e.value) for e in ExitCode] == [
        (_member(name), code) for name, code in table["exit_codes"]
    ]
    assert [lim.value for lim in Limit] == [name for name, _, _ in table["limits"]]
    for name, flag, keyword in table["limits"]:
        assert flag == f"--{name}"
        assert keyword in ("time_limit", "memory_limit_mb")
    for word_enum in (Outcome, Guarantee, Limit):
        for member in word_enum:
            assert member.name == _member(member.value)


def test_a_word_is_the_string_the_cli_prints() -> None:
    assert Outcome.SOLVED == "solved" and "solved" == Outcome.SOLVED
    assert str(Outcome.OUT_OF_MEMORY) == "out-of-memory"
    assert f"{Guarantee.STRONG_CYCLIC}" == "strong-cyclic"
    assert Outcome("timeout") is Outcome.TIMEOUT
    assert Outcome.SOLVED != "unsolvable"
    assert Outcome.SOLVED != Guarantee.STRONG


def test_the_old_memory_word_is_still_read() -> None:
    assert Outcome("memory-limit") is Outcome.OUT_OF_MEMORY
    assert Outcome.OUT_OF_MEMORY == "memory-limit"
    # Only the outcome had the old word; the limit's name is its own.
    assert Limit.MEMORY_LIMIT == "memory-limit" and Limit.MEMORY_LIMIT != "out-of-memory"


def test_results_carry_the_enums() -> None:
    task = epicycle.ground_str(
        "(define (domain d) (:predicates (p)) (:action a :effect (p)))",
        "(define (problem q) (:domain d) (:init) (:goal (p)))",
    )
    result = epicycle.solve(task)
    assert result.status is Outcome.SOLVED
    assert result.plan is not None and result.plan.guarantee is Guarantee.STRONG
    check = epicycle.verify(task, result.plan)
    assert check.guarantee is Guarantee.STRONG and check.strongest is Guarantee.STRONG
    assert isinstance(result.status, enum.Enum) and isinstance(result.status, str)
