"""Legal targets by construction: the planner moves illegal points and says why."""

from __future__ import annotations

import json

import pytest
from rolecall.rules import DIVISION_B, Ball, Planner, Robot, Team, Vec, World, parse_playbook
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import SPACING, Target, check
from rolecall.rules.testing.check import frame_record

ROLES = """
roles:
  keeper: {color: "#111111"}
  a: {color: "#222222"}
  b: {color: "#333333"}
  idle: {color: "#444444"}
idle: idle
"""


def playbook(tasks: str, *, keeper: str | None = None, extra: str = ""):  # type: ignore[no-untyped-def]
    text = ROLES + extra
    if keeper is not None:
        text += f"keeper: {{role: keeper, at: '{keeper}'}}\n"
    text += "situations:\n  - name: s\n    tasks:\n" + tasks
    return parse_playbook(text, filename="t.yaml")


def world(referee: str, us: dict[int, tuple[float, float]], ball=(0.0, 0.0)) -> World:  # type: ignore[no-untyped-def]
    robots = tuple(Robot(i, Vec(*p)) for i, p in sorted(us.items()))
    return World(
        field=DIVISION_B,
        referee=referee,
        us=Team("yellow", 0, robots),
        them=Team("blue", 0, (Robot(0, Vec(4.3, 0.0)),)),
        ball=Ball(Vec(*ball)),
    )


def test_an_illegal_point_moves_to_the_nearest_legal_one_and_says_why() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos + (0.1, 0)'}\n")
    w = world("stop", {0: (-4.3, 0.0), 1: (1.0, 2.0)}, ball=(1.0, 1.0))
    f = Planner(pb).step(w)
    m = f.moves["a"]
    assert m.coach == pytest.approx(Vec(1.1, 1.0))
    assert m.point.x == pytest.approx(1.0 + 0.59 + 0.001) and m.point.y == pytest.approx(1.0)
    assert m.rules == ("ball_distance",) and m.robot == 1 and m.moved
    assert f.targets[1] == m.point and f.tasks[0].point == m.point
    (v,) = f.violations
    assert (v.rule, v.robot, v.key) == ("ball_distance", 1, "a")
    assert f.unresolved == [] and not f.legal
    assert check(w, [Target(f.targets[1], 1, "a")]) == []


def test_the_assignment_is_computed_on_the_legal_points() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos + (0.1, 0)'}\n")
    # Robot 1 is nearer the coach's point, robot 2 nearer the legal one: robot 2 goes.
    w = world("stop", {0: (-4.3, 0.0), 1: (0.3, 0.0), 2: (1.8, 0.0)}, ball=(1.0, 0.0))
    f = Planner(pb).step(w)
    assert f.assignment == {2: "a"}
    assert f.bottleneck == pytest.approx(1.8 - 1.591)


def test_the_coach_can_turn_the_moving_off_and_still_hears_of_it() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos'}\n", extra="rulebook: {legalize: false}\n")
    assert not pb.legalize
    w = world("stop", {0: (-4.3, 0.0), 1: (1.0, 2.0)}, ball=(1.0, 1.0))
    f = Planner(pb).step(w)
    assert f.targets[1] == Vec(1.0, 1.0) and not f.moves["a"].moved
    assert [v.rule for v in f.violations] == ["ball_distance"]
    assert f.unresolved == f.violations


def test_targets_keep_two_robot_radii_apart_in_priority_order() -> None:
    pb = playbook("      - {role: a, at: '(1, 1)'}\n      - {role: b, at: '(1.05, 1)'}\n")
    w = world("normal_start", {0: (-4.3, 0.0), 1: (0.0, 0.0), 2: (2.0, 2.0)})
    f = Planner(pb).step(w)
    assert f.moves["a"].point == Vec(1.0, 1.0) and not f.moves["a"].moved
    b = f.moves["b"]
    assert b.rules == ("robot_overlap",)
    assert b.point.dist(Vec(1.0, 1.0)) == pytest.approx(SPACING + 0.001)
    assert [(v.rule, v.key, v.other) for v in f.violations] == [("robot_overlap", "b", "a")]


def test_idle_robots_hold_their_place_when_legal_and_move_when_not() -> None:
    pb = playbook("      - {role: a, at: '(-1, 2)'}\n")
    w = world("stop", {0: (-4.3, 0.0), 1: (-1.0, 2.2), 2: (1.2, 1.0), 3: (2.0, -2.0)}, (1.0, 1.0))
    f = Planner(pb).step(w)
    assert f.assignment == {1: "a"}
    assert not f.holding[3].moved and f.holding[3].point == Vec(2.0, -2.0)
    assert f.holding[2].rules == ("ball_distance",)
    assert f.holding[2].point.dist(Vec(1.0, 1.0)) == pytest.approx(0.591)
    assert 2 not in f.targets  # idle robots still have no task target
    assert [(v.rule, v.robot, v.key) for v in f.violations] == [("ball_distance", 2, "idle")]


def test_at_halt_a_robot_with_a_task_stays_where_it_is() -> None:
    pb = playbook("      - {role: a, at: '(1, 1)'}\n", keeper="(-4.35, 0)")
    w = world("halt", {0: (-4.3, 0.0), 1: (0.0, 0.0)})
    f = Planner(pb).step(w)
    assert f.targets == {0: Vec(-4.3, 0.0), 1: Vec(0.0, 0.0)}
    assert f.moves["a"].rules == ("halt",) and f.moves["keeper"].rules == ("halt",)


def test_the_keeper_goes_onto_the_line_at_their_penalty() -> None:
    pb = playbook("      - {role: a, at: '(3, 0)'}\n", keeper="(-4.35, 0.1)")
    w = world("prepare_penalty_them", {0: (-4.3, 0.0), 1: (2.0, 1.0)}, ball=(1.5, 0.0))
    f = Planner(pb).step(w)
    k = f.moves["keeper"]
    assert k.rules == ("keeper_on_line",) and k.robot == 0
    assert k.point.x == pytest.approx(-4.5 + 0.089) and k.point.y == pytest.approx(0.1)


def test_our_kicker_may_stay_in_the_centre_circle_at_our_kick_off() -> None:
    pb = playbook("      - {role: a, at: '(-0.2, 0)'}\n      - {role: b, at: '(-0.3, 0.3)'}\n")
    w = world("prepare_kickoff_us", {0: (-4.3, 0.0), 1: (-1.0, 0.0), 2: (-1.0, 1.0)})
    f = Planner(pb).step(w)
    assert not f.moves["a"].moved
    assert f.moves["b"].rules == ("centre_circle",)
    assert f.moves["b"].point.norm == pytest.approx(0.591)


def test_the_other_teams_planner_moves_points_in_its_own_frame() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos'}\n")
    w = World(
        field=DIVISION_B,
        referee="stop",
        us=Team("yellow", 0, (Robot(0, Vec(-4.3, 0.0)),)),
        them=Team("blue", 0, (Robot(0, Vec(4.3, 0.0)), Robot(1, Vec(2.0, 1.0)))),
        ball=Ball(Vec(1.0, 1.0)),
    )
    f = Planner(pb, team="them").step(w)
    m = f.moves["a"]
    assert m.coach == Vec(1.0, 1.0)  # the world's coordinates
    assert m.point.dist(Vec(1.0, 1.0)) == pytest.approx(0.591)
    assert f.violations[0].point == Vec(1.0, 1.0)
    assert all(z.rule != "halt" for z in f.zones)


def test_ball_in_play_lifts_the_rules_for_the_planner() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos + (0.2, 0)'}\n")
    w = world("direct_free_them", {0: (-4.3, 0.0), 1: (1.0, 2.0)}, ball=(1.0, 1.0))
    assert Planner(pb).step(w).moves["a"].moved
    played = Planner(pb).step(w, play=PlayState.of("direct_free_them", ball_in_play=True))
    assert not played.moves["a"].moved and played.legal


def test_without_the_rulebook_nothing_is_judged() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos'}\n")
    w = world("stop", {0: (-4.3, 0.0), 1: (1.0, 2.0)}, ball=(1.0, 1.0))
    f = Planner(pb, rulebook=False).step(w)
    assert f.moves == {} and f.violations == [] and f.targets[1] == Vec(1.0, 1.0)


def test_the_json_record_carries_moves_and_violations() -> None:
    pb = playbook("      - {role: a, at: 'ball.pos'}\n")
    w = world("stop", {0: (-4.3, 0.0), 1: (1.0, 2.0)}, ball=(1.0, 1.0))
    rec = json.loads(json.dumps(frame_record(Planner(pb).step(w))))
    assert rec["legal"] is False and rec["rules_for"] == "stop" and rec["ball_in_play"] is False
    assert rec["violations"][0]["rule"] == "ball_distance"
    assert rec["moved"][0]["key"] == "a" and rec["moved"][0]["rules"] == ["ball_distance"]
    assert rec["moved"][0]["coach_point"] == [1.0, 1.0]
