"""Why each robot got its task: per-robot costs in analyze and the Analysis read-out (issue 19,
item 7)."""

from __future__ import annotations

import json

from rolecall.app.panel.readout import team_markdown
from rolecall.rules import Planner, load_playbook, load_scenario
from rolecall.rules.motion import MotionLimits, speed_profile

from tests.conftest import ROOT
from tests.support import rolecall as run

MOVING = ROOT / "static" / "scenarios" / "counter_press_moving.yaml"
FIG3 = ROOT / "static" / "scenarios" / "fig3_free_kick.yaml"


def test_analyze_lists_each_robots_arrival_and_profile_under_cost_time() -> None:
    lines = run("analyze", str(MOVING)).stdout.splitlines()
    assert lines[3] == (
        "  robot  2: ball_handler -> (0.85, 0.88)  arrives in 1.17 s (1.95 m; moving at "
        "2.5 m/s toward it: up to 3.0 m/s, brake)"
    )
    assert lines[6] == (
        "  robot  5: marker [marker:3] -> (-1.28, -1.16)  arrives in 1.75 s (2.30 m; from "
        "rest: up to 2.6 m/s, brake) · bottleneck"
    )
    assert sum("bottleneck" in ln for ln in lines[1:]) == 1


def test_analyze_json_costs_match_the_bottleneck_and_total() -> None:
    data = json.loads(run("analyze", "--json", str(MOVING)).stdout)
    costs = data["costs"]
    assert [c["robot"] for c in costs] == [1, 2, 3, 4, 5]
    assert round(sum(c["cost"] for c in costs), 5) == round(data["total"], 5)
    (top,) = [c for c in costs if c["bottleneck"]]
    assert top["cost"] == round(data["bottleneck"], 6) and top["key"] == "marker:3"
    assert top["arrival"] == top["cost"] and top["unit"] == "s"
    assert top["profile"] == "from rest: up to 2.6 m/s, brake"


def test_analyze_under_cost_distance_gives_metres_and_no_profile() -> None:
    lines = run("analyze", str(FIG3)).stdout.splitlines()
    assert "  robot  2: attacker -> (2.90, 0.62)  cost 1.11 m · bottleneck" in lines
    data = json.loads(run("analyze", "--json", str(FIG3)).stdout)
    assert all(c["arrival"] is None and c["profile"] is None for c in data["costs"])


def test_the_analysis_readout_marks_the_bottleneck_pair_with_its_profile() -> None:
    sc = load_scenario(MOVING)
    pb = load_playbook(str(sc.rules_path))
    result = Planner(pb).step(sc.world)
    text = team_markdown("us", result, {}, sc.world, pb.motion["us"])
    assert "| robot | role | task | cost (s) |" in text
    assert (
        "| marker:3 | **arrives in 1.75 s (2.30 m; from rest: up to 2.6 m/s, brake) "
        "◀ bottleneck** |"
    ) in text
    assert text.count("◀ bottleneck") == 1


def test_speed_profiles_in_words() -> None:
    lim = MotionLimits(3.0, 3.0)
    assert speed_profile((0, 0), (-1, 0), (2, 0), lim) == (
        "brakes first (moving away at 1.0 m/s), comes back, up to 2.5 m/s, brake"
    )
    assert speed_profile((0, 0), (0, 2), (4, 0), lim) == (
        "up to 3.0 m/s, cruise 1.00 m, brake, cancels 2.0 m/s sideways"
    )
