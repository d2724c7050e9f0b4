"""The coordination module: run_team (drifting or Python utilities), Coordinator and MemoryBus."""

from __future__ import annotations

from typing import Dict, List, Tuple

import pytest

import epicycle
from epicycle import coord


def test_run_team_with_drifting_utilities_recovers_a_killed_robot() -> None:
    report = coord.run_team(robots=3, duration=20.0, seed=4, kills=[(1, 8.0)])
    assert report["unrecovered_kills"] == 0
    [kill] = report["kills"]
    assert kill["robot"] == 1 and kill["time"] == 8.0
    roles = dict((r, role) for r, role in report["final_roles"])
    assert roles[1] is None
    assert report["messages_sent"] > 0 and report["bytes_per_message"] > 0
    assert coord.run_team(robots=3, duration=20.0, seed=4, kills=[(1, 8.0)]) == report


def test_run_team_with_a_python_utility_function() -> None:
    calls: List[Tuple[int, float]] = []

    # Robot 3 is the natural goalkeeper, robot 1 the attacker; robot 2 defends.
    def utility(robot: int, now: float) -> Dict[str, float]:
        calls.append((robot, now))
        best = {3: "goalkeeper", 2: "defender", 1: "attacker"}[robot]
        return {role: (0.9 if role == best else 0.2) for role in ("goalkeeper", "defender", "attacker")}

    report = coord.run_team(robots=3, utility=utility, duration=5.0)
    assert dict((r, role) for r, role in report["final_roles"]) == {
        1: "attacker",
        2: "defender",
        3: "goalkeeper",
    }
    assert report["duplicate_role_s"] < 0.5
    assert {r for r, _ in calls} == {1, 2, 3}
    assert len(calls) == 3 * 100  # every robot, every 0.05 s tick


def test_utility_changes_move_the_role() -> None:
    # Robot 1 is the better attacker until 5 s, then robot 2 is.
    def utility(robot: int, now: float) -> List[float]:
        good = (robot == 1) == (now < 5.0)
        return [0.9 if good else 0.1]

    report = coord.run_team(robots=2, roles=["attacker"], utility=utility, duration=10.0)
    holders = [(c["time"], c["robot"]) for c in report["timeline"] if c["to"] == "attacker"]
    assert holders[-1][1] == 2 and 5.0 <= holders[-1][0] < 7.0
    assert dict((r, role) for r, role in report["final_roles"])[2] == "attacker"


def test_utility_errors_propagate() -> None:
    def broken(robot: int, now: float) -> List[float]:
        raise ZeroDivisionError("no ball")

    with pytest.raises(ZeroDivisionError):
        coord.run_team(utility=broken, duration=1.0)
    with pytest.raises(ValueError, match="3 roles"):
        coord.run_team(utility=lambda r, t: [0.5], duration=1.0)
    with pytest.raises(KeyError):
        coord.run_team(utility=lambda r, t: {"striker": 0.5}, duration=1.0)


def test_bad_team_settings_raise_config_error() -> None:
    with pytest.raises(epicycle.ConfigError, match="robot"):
        coord.run_team(robots=0)
    with pytest.raises(epicycle.ConfigError, match="loss"):
        coord.run_team(loss=1.5)
    with pytest.raises(ValueError, match="distinct"):
        coord.run_team(roles=["a", "a"])


def test_coordinators_stepped_from_python_agree() -> None:
    roles = ["attacker", "defender"]
    bus = coord.MemoryBus(delay=0.02, seed=1)
    team = [(coord.Coordinator(i, roles), bus.endpoint(i)) for i in (1, 2)]
    utilities = {1: [0.9, 0.4], 2: [0.6, 0.7]}

    def step(now: float) -> None:
        bus.set_now(now)
        for c, endpoint in team:
            for message in endpoint.receive():
                c.receive(message, now)
            out = c.tick(now, utilities[c.robot])
            if out is not None:
                assert isinstance(out, bytes) and len(out) < 16
                endpoint.send(out)

    for i in range(40):
        step(i * 0.05)
    (c1, _), (c2, _) = team
    assert c1.role == "attacker" and c2.role == "defender"
    assert c1.assignment == c2.assignment == [(1, "attacker"), (2, "defender")]
    assert c1.teammates == [2] and c1.roles == roles
    # Robot 1 fails as attacker: robot 2 takes over.
    c1.report_failure("attacker", 2.0)
    for i in range(40, 80):
        step(i * 0.05)
    assert c2.role == "attacker" and c1.role != "attacker"
    assert c1.receive(b"\xff", 4.0) is False
    with pytest.raises(KeyError):
        c1.report_failure("striker", 4.0)


def test_disconnected_robot_cannot_send() -> None:
    bus = coord.MemoryBus()
    a, b = bus.endpoint(1), bus.endpoint(2)
    a.send(b"hello")
    assert b.receive() == [b"hello"]
    bus.disconnect(1)
    with pytest.raises(epicycle.EpicycleError):
        a.send(b"again")
