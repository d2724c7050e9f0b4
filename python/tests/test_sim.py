"""The soccer simulator's scenarios."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from epicycle import sim


def test_scenarios_are_listed_and_described() -> None:
    assert sim.SCENARIOS == ["exchange", "exchange-no-sensing", "pass-back", "stuck", "removal"]
    assert "sensing" in sim.describe("exchange")
    with pytest.raises(ValueError, match="unknown scenario"):
        sim.describe("penalty-shootout")


def test_exchange_senses_before_entering_and_writes_the_viewer(tmp_path: Path) -> None:
    html, record = tmp_path / "exchange.html", tmp_path / "exchange.jsonl"
    report = sim.run_scenario("exchange", seed=1, html=html, record=record)
    assert report["scenario"] == "exchange" and report["seed"] == 1
    assert report["completed"] is True
    assert report["violations"] == 0  # robot 2 sensed the area free before entering
    assert report["sensing_loops"] > 0  # ... after waiting for robot 1 to leave
    assert report["text"].startswith("scenario exchange (seed 1): completed")
    page = html.read_text()
    assert page.lstrip().lower().startswith("<!doctype html") and len(page) > 10_000
    lines = record.read_text().splitlines()
    assert len(lines) > 100 and isinstance(json.loads(lines[0]), dict)


def test_the_baseline_without_sensing_violates_the_rule() -> None:
    report = sim.run_scenario("exchange-no-sensing", seed=1)
    assert report["violations"] > 0


def test_runs_are_seeded() -> None:
    a = sim.run_scenario("pass-back", seed=3, duration=10.0)
    b = sim.run_scenario("pass-back", seed=3, duration=10.0)
    a.pop("wall_seconds"), b.pop("wall_seconds")
    a.pop("text"), b.pop("text")
    assert a == b and a["sim_seconds"] == pytest.approx(10.0, abs=0.05)


def test_loss_noise_and_a_config_file_reach_the_run(tmp_path: Path) -> None:
    report = sim.run_scenario("exchange", seed=2, loss=0.3, noise=0.05, duration=10.0)
    assert report["loss"] == 0.3 and report["noise"] == 0.05
    assert report["messages_lost"] > 0
    config = tmp_path / "lossy.toml"
    config.write_text("[world]\nmessage_loss = 0.2\n")
    assert sim.run_scenario("exchange", seed=2, config=config, duration=5.0)["loss"] == 0.2
    # An argument overrides the file, as the command line's flags do.
    assert sim.run_scenario("exchange", seed=2, config=config, loss=0.1, duration=5.0)["loss"] == 0.1
    config.write_text("[world]\nmessage_los = 0.2\n")
    with pytest.raises(Exception, match="lossy.toml:2:1"):
        sim.run_scenario("exchange", config=config)


def test_unknown_scenario_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="known: exchange"):
        sim.run_scenario("penalty-shootout")


def _without_timing(report: dict) -> dict:
    return {k: v for k, v in report.items() if k not in ("wall_seconds", "text")}


def test_a_python_utility_function_drives_the_robots() -> None:
    seen: list = []

    def same_as_builtin(p: dict) -> list:
        seen.append(p)
        return p["default"]

    with_hook = sim.run_scenario("exchange", seed=2, utility=same_as_builtin)
    assert _without_timing(with_hook) == _without_timing(sim.run_scenario("exchange", seed=2))
    assert {p["robot"] for p in seen} == {1, 2}
    first = seen[0]
    assert set(first) >= {"robot", "time", "position", "heading", "ball", "ball_rest", "teammates",
                          "goal_position", "defence_position", "field", "default"}
    assert len(first["default"]) == 3

    # Nobody is keen to attack: the exchange does not happen (roles are still all held).
    def keepers_only(p: dict) -> dict:
        return {"attacker": 0.0, "goalkeeper": p["default"][1], "defender": p["default"][2]}

    report = sim.run_scenario("exchange", seed=2, utility=keepers_only)
    assert not report["completed"] and report["violations"] == 0


def test_utility_errors_propagate_from_the_simulator() -> None:
    def broken(p: dict) -> list:
        raise RuntimeError("no perception")

    with pytest.raises(RuntimeError, match="no perception"):
        sim.run_scenario("exchange", utility=broken)
    with pytest.raises(ValueError, match="3 values"):
        sim.run_scenario("exchange", utility=lambda p: [0.5])
    with pytest.raises(KeyError, match="striker"):
        sim.run_scenario("exchange", utility=lambda p: {"striker": 1.0})
