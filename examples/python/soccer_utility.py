"""Role assignment with utility functions written in Python: in the soccer simulator, and in
a team of coordinators.

    python examples/python/soccer_utility.py [OUT_DIR]      (default: ./out)

1. The goalkeeper exchange of the paper in the simulator, with a Python utility function on
   every robot (its attacker utility looks further for the ball than the built-in one). Robot 2 still becomes goalkeeper and enters the area only after sensing
   it free. Writes the replay viewer (OUT_DIR/exchange.html).
2. A team of three on a lossy bus whose utilities come from a tiny Python "field" (a ball
   rolling across, robots at fixed spots); robot 1 is killed half way and its role is taken over.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, Dict, List, Tuple

from epicycle import coord, sim


def closeness(a: Tuple[float, float], b: Tuple[float, float], scale: float) -> float:
    return max(0.0, 1.0 - math.dist(a, b) / scale)


def soccer_utility(p: Dict[str, Any]) -> Dict[str, float]:
    """Attacker: how close the ball will stop (within 3 m, where the built-in one looks within
    2 m) and facing it; goalkeeper and defender: how close the robot is to its position."""
    diagonal = math.hypot(*p["field"])
    ball = p["ball_rest"]
    if ball is None:
        attacker = 0.05
    else:
        x, y = p["position"]
        bearing = math.atan2(ball[1] - y, ball[0] - x) - p["heading"]
        facing = 1.0 - abs(math.atan2(math.sin(bearing), math.cos(bearing))) / math.pi
        attacker = 0.85 * closeness(p["position"], ball, 3.0) + 0.15 * facing
    return {
        "attacker": attacker,
        "goalkeeper": closeness(p["position"], p["goal_position"], diagonal),
        "defender": 0.9 * closeness(p["position"], p["defence_position"], diagonal),
    }


SPOTS = {1: (-1.8, 0.0), 2: (-0.8, 0.6), 3: (0.5, -0.4)}  # where each robot stands
OWN_GOAL = (-2.1, 0.0)


def team_utility(robot: int, now: float) -> List[float]:
    """[goalkeeper, defender, attacker] from the robot's spot and a ball rolling up the field."""
    ball = (-2.0 + 0.15 * now, 0.8 * math.sin(now / 3.0))
    here = SPOTS[robot]
    return [
        closeness(here, OWN_GOAL, 4.0),
        0.8 * closeness(here, (-1.0, 0.0), 4.0),
        closeness(here, ball, 3.0),
    ]


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)

    # 1. The simulator, with the Python utility on every robot.
    html = out / "exchange.html"
    report = sim.run_scenario("exchange", seed=1, utility=soccer_utility, html=html)
    print(report["text"])
    print(f"wrote {html} (open it in a browser)")
    assert report["completed"] and report["violations"] == 0, report["text"]
    builtin = sim.run_scenario("exchange", seed=1)
    print(f"exchange time: {report['exchange_time_s']:.2f} s with the Python utility, "
          f"{builtin['exchange_time_s']:.2f} s with the built-in one")

    # 2. A team of coordinators with utilities from a Python model of the field.
    team = coord.run_team(robots=3, utility=team_utility, duration=30.0, loss=0.1, seed=2,
                          kills=[(1, 15.0)])
    print("\nrole timeline:")
    for change in team["timeline"]:
        print(f"  {change['time']:6.2f} s  robot {change['robot']}: {change['from']} -> {change['to']}")
    for kill in team["kills"]:
        print(f"  robot {kill['robot']} killed at {kill['time']} s as {kill['role']}: "
              f"taken over by robot {kill['taken_over_by']} after {kill['latency_s']} s")
    print(f"final roles: {team['final_roles']}; duplicate-role time {team['duplicate_role_s']:.2f} s")
    assert team["unrecovered_kills"] == 0


if __name__ == "__main__":
    main()
