"""The rulebook: zones per referee command, checks from the robot's edge, legal points."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rolecall.rules import DIVISION_A, DIVISION_B, Ball, Robot, Team, Vec, World
from rolecall.rules.shapes import (
    Both,
    Box,
    Capsule,
    Disc,
    HalfPlane,
    Outside,
    Shape,
    nearest_outside,
)
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import (
    RULES,
    SPACING,
    Target,
    check,
    legal_point,
    zones,
)

R = 0.09


def world(
    referee: str = "stop",
    *,
    ball: tuple[float, float] = (0.0, 0.0),
    us: dict[int, tuple[float, float]] | None = None,
    field=DIVISION_B,  # type: ignore[no-untyped-def]
    placement: tuple[float, float] | None = None,
) -> World:
    robots = tuple(Robot(i, Vec(*p)) for i, p in sorted((us or {0: (-4.3, 0.0)}).items()))
    return World(
        field=field,
        referee=referee,
        us=Team("yellow", 0, robots),
        them=Team("blue", 0, ()),
        ball=Ball(Vec(*ball)),
        placement=None if placement is None else Vec(*placement),
    )


def rules_broken(w: World, p: tuple[float, float], *, keeper: bool = False, play=None) -> set[str]:  # type: ignore[no-untyped-def]
    vs = check(w, [Target(Vec(*p), 1, "t", keeper)], play)
    return {v.rule for v in vs}


# --- which rules hold for which command ------------------------------------------------------


@pytest.mark.parametrize(
    ("referee", "expected"),
    [
        (
            "stop",
            {"ball_distance", "their_defense_area", "our_defense_area", "field_margin", "goal"},
        ),
        (
            "direct_free_them",
            {"ball_distance", "their_defense_area", "our_defense_area", "field_margin", "goal"},
        ),
        ("direct_free_us", {"their_defense_area", "our_defense_area", "field_margin", "goal"}),
        ("normal_start", {"our_defense_area", "field_margin", "goal"}),
        ("force_start", {"our_defense_area", "field_margin", "goal"}),
        (
            "prepare_kickoff_them",
            {
                "kickoff_half",
                "centre_circle",
                "ball_distance",
                "our_defense_area",
                "field_margin",
                "goal",
            },
        ),
        (
            "prepare_kickoff_us",
            {
                "kickoff_half",
                "centre_circle",
                "ball_contact",
                "our_defense_area",
                "field_margin",
                "goal",
            },
        ),
        (
            "prepare_penalty_them",
            {"penalty_line", "keeper_on_line", "our_defense_area", "field_margin", "goal"},
        ),
        (
            "prepare_penalty_us",
            {"penalty_line", "ball_contact", "our_defense_area", "field_margin", "goal"},
        ),
        ("ball_placement_them", {"placement_corridor", "our_defense_area", "field_margin", "goal"}),
        ("ball_placement_us", {"our_defense_area", "field_margin", "goal"}),
        ("timeout_us", set()),
        ("halt", {"halt"}),
    ],
)
def test_each_command_has_its_rules(referee: str, expected: set[str]) -> None:
    assert {z.rule for z in zones(world(referee))} == expected
    assert all(z.rule in RULES for z in zones(world(referee)))


def test_ball_in_play_lifts_the_set_piece_rules() -> None:
    w = world("direct_free_them", ball=(1.0, 1.0))
    assert "ball_distance" in {z.rule for z in zones(w)}
    played = PlayState.of("direct_free_them", ball_in_play=True)
    assert {z.rule for z in zones(w, played)} == {"our_defense_area", "field_margin", "goal"}
    # the normal start after their kick-off keeps the kick-off positions
    pending = PlayState("normal_start", "prepare_kickoff_them", True)
    assert "centre_circle" in {z.rule for z in zones(world("normal_start"), pending)}


# --- distances from the robot's edge ----------------------------------------------------------


def test_half_a_metre_from_the_ball_is_measured_from_the_robots_edge() -> None:
    w = world("stop", ball=(1.0, 0.0))
    assert "ball_distance" in rules_broken(w, (1.0 + 0.58, 0.0))
    assert "ball_distance" not in rules_broken(w, (1.0 + 0.60, 0.0))
    v = check(w, [Target(Vec(1.3, 0.0), 4, "marker:3")])[0]
    assert (v.rule, v.robot, v.key) == ("ball_distance", 4, "marker:3")
    assert v.distance == pytest.approx(0.59 - 0.3)
    assert "0.21 m from the ball" in v.message and "[ball_distance]" in v.message


def test_field_players_stay_fully_outside_our_defence_area_the_keeper_may_enter() -> None:
    w = world("normal_start")
    front = -4.5 + 1.0  # Division B: the area is 1 m deep
    assert "our_defense_area" in rules_broken(w, (front + 0.08, 0.0))  # its edge overlaps
    assert "our_defense_area" not in rules_broken(w, (front + 0.10, 0.0))
    assert "our_defense_area" not in rules_broken(w, (-4.2, 0.0), keeper=True)
    # the rounded corner: 0.09 m from the corner diagonally is the limit
    corner = Vec(front, 1.0)
    d = 0.085 / math.sqrt(2)
    assert "our_defense_area" in rules_broken(w, (corner.x + d, corner.y + d))
    d = 0.095 / math.sqrt(2)
    assert "our_defense_area" not in rules_broken(w, (corner.x + d, corner.y + d))


def test_their_defence_area_band_is_0_2_m_at_stop_and_free_kicks_only() -> None:
    x = 4.5 - 1.0 - 0.2 - R  # exactly 0.2 m from their area's front edge
    for referee in ("stop", "direct_free_us", "indirect_free_them"):
        w = world(referee, ball=(0.0, -2.0))
        assert "their_defense_area" in rules_broken(w, (x + 0.01, 0.0)), referee
        assert "their_defense_area" not in rules_broken(w, (x - 0.01, 0.0)), referee
    assert not rules_broken(world("normal_start"), (x + 0.01, 0.0))


def test_kick_off_them_our_half_outside_the_circle() -> None:
    w = world("prepare_kickoff_them")
    assert rules_broken(w, (-0.05, 2.0)) == {"kickoff_half"}  # the robot's edge crosses the line
    assert not rules_broken(w, (-0.10, 2.0))
    assert rules_broken(w, (-0.55, 0.0)) == {"centre_circle", "ball_distance"}
    assert not rules_broken(w, (-0.60, 0.0))


def test_kick_off_us_the_kicker_may_stand_in_the_circle_the_others_not() -> None:
    w = world("prepare_kickoff_us")
    kicker = Target(Vec(0.2, 0.0), 1, "ball_handler")
    other = Target(Vec(-0.3, 0.3), 2, "attacker")
    far_kicker = Target(Vec(0.6, 0.0), 1, "ball_handler")
    assert check(w, [kicker]) == []
    assert {v.rule for v in check(w, [kicker, other])} == {"centre_circle"}
    assert {v.robot for v in check(w, [kicker, other])} == {2}
    assert {v.rule for v in check(w, [far_kicker])} == {"kickoff_half"}
    touching = Target(Vec(0.1, 0.0), 1, "ball_handler")
    assert {v.rule for v in check(w, [touching])} == {"ball_contact"}
    started = PlayState("normal_start", "prepare_kickoff_us", True)
    assert check(world("normal_start"), [touching], started) == []


def test_their_penalty_keeper_on_the_line_others_a_metre_behind() -> None:
    ball = (-4.5 + 6.0, 0.0)  # Division B penalty mark, 6 m from our goal
    w = world("prepare_penalty_them", ball=ball)
    assert not rules_broken(w, (-4.5, 0.3), keeper=True)
    assert not rules_broken(w, (-4.5 + 0.09, 0.0), keeper=True)  # touches the line
    vs = check(w, [Target(Vec(-4.5 + 0.15, 0.0), 0, "keeper", True)])
    assert [v.rule for v in vs] == ["keeper_on_line"] and vs[0].distance == pytest.approx(0.06)
    assert rules_broken(w, (-4.5, 0.6), keeper=True) == {"keeper_on_line"}  # beside the post
    assert rules_broken(w, (ball[0] + 1.0, 1.0)) == {"penalty_line"}
    assert not rules_broken(w, (ball[0] + 1.1, 1.0))


def test_our_penalty_the_kicker_approaches_the_others_stay_behind() -> None:
    ball = (4.5 - 6.0, 0.0)
    w = world("prepare_penalty_us", ball=ball)
    kicker = Target(Vec(ball[0] - 0.15, 0.0), 1, "ball_handler")
    behind = Target(Vec(ball[0] - 1.1, 1.0), 2, "supporter")
    close = Target(Vec(ball[0] - 0.9, 1.0), 3, "supporter")
    assert check(w, [kicker, behind]) == []
    assert [(v.rule, v.robot) for v in check(w, [kicker, behind, close])] == [("penalty_line", 3)]


def test_their_ball_placement_forbids_the_stadium_around_ball_and_spot() -> None:
    w = world("ball_placement_them", ball=(0.0, 0.0), placement=(2.0, 0.0))
    assert rules_broken(w, (1.0, 0.55)) == {"placement_corridor"}
    assert not rules_broken(w, (1.0, 0.60))
    assert rules_broken(w, (2.4, 0.3)) == {"placement_corridor"}
    no_spot = world("ball_placement_them", ball=(0.0, 0.0))
    assert rules_broken(no_spot, (0.5, 0.0)) == {"placement_corridor"}
    assert not rules_broken(no_spot, (1.0, 0.0))


def test_our_ball_placement_lets_the_placer_into_our_defence_area() -> None:
    w = world("ball_placement_us", ball=(-4.2, 0.3))
    placer = Target(Vec(-4.1, 0.3), 1, "ball_handler")
    other = Target(Vec(-4.0, -0.5), 2, "defender")
    assert [(v.rule, v.robot) for v in check(w, [placer, other])] == [("our_defense_area", 2)]


def test_field_margin() -> None:
    w = world("normal_start")
    edge = 4.5 + 0.3 - R
    assert rules_broken(w, (edge + 0.01, 2.0)) == {"field_margin"}
    assert not rules_broken(w, (edge - 0.01, 2.0))


def test_nobody_stands_inside_a_goal_but_our_keeper_may_in_ours() -> None:
    w = world("normal_start")
    assert rules_broken(w, (-4.6, 0.0)) == {"goal"}  # and not our_defense_area: behind the line
    assert not rules_broken(w, (-4.6, 0.0), keeper=True)
    assert rules_broken(w, (4.6, 0.3), keeper=True) == {"goal"}
    assert not rules_broken(w, (-4.6, 0.5 + R + 0.01))  # beside the goal, behind the area
    assert rules_broken(w, (-4.55, 1.0)) == {"our_defense_area"}


def test_halt_nobody_moves() -> None:
    w = world("halt", us={0: (-4.3, 0.0), 1: (0.0, 1.0)})
    assert check(w, [Target(Vec(0.0, 1.0), 1, "idle")]) == []
    assert [v.rule for v in check(w, [Target(Vec(0.5, 1.0), 1, "marker")])] == ["halt"]


def test_overlapping_targets_are_reported_on_the_later_one() -> None:
    w = world("normal_start")
    a = Target(Vec(0.0, 0.0), 1, "defender")
    b = Target(Vec(0.13, 0.0), 2, "defender.2")
    (v,) = check(w, [a, b])
    assert (v.rule, v.robot, v.key, v.other) == ("robot_overlap", 2, "defender.2", "defender")
    assert v.distance == pytest.approx(SPACING - 0.13)
    assert check(w, [a, Target(Vec(0.18, 0.0), 2, "d")]) == []


def test_at_a_timeout_no_position_rule_holds() -> None:
    w = world("timeout_them")
    a, b = Target(Vec(0.0, 0.0), 1, "a"), Target(Vec(0.05, 0.0), 2, "b")
    assert check(w, [a, b]) == []
    assert len(check(world("normal_start"), [a, b])) == 1


def test_division_a_geometry() -> None:
    w = world("normal_start", field=DIVISION_A)
    assert rules_broken(w, (-6.0 + 1.8 + 0.05, 1.0)) == {"our_defense_area"}
    assert not rules_broken(w, (-6.0 + 1.8 + 0.1, 1.0))


# --- zones as objects -------------------------------------------------------------------------


def test_zone_distance_nearest_point_and_outline() -> None:
    w = world("stop", ball=(1.0, 1.0))
    (ball,) = [z for z in zones(w) if z.rule == "ball_distance"]
    assert ball.distance(Vec(1.3, 1.0)) == pytest.approx(-0.29)
    assert ball.contains(Vec(1.3, 1.0)) and not ball.contains(Vec(1.6, 1.0))
    q = ball.nearest_legal_point(Vec(1.3, 1.0))
    assert q.x == pytest.approx(1.59) and q.y == pytest.approx(1.0)
    rule_line = ball.outline(w)  # the 0.5 m circle the rulebook draws
    assert rule_line.forbidden_inside
    assert all(p.dist(Vec(1.0, 1.0)) == pytest.approx(0.5) for p in rule_line.points)
    centres = ball.outline(w, centres=True)
    assert all(p.dist(Vec(1.0, 1.0)) == pytest.approx(0.59) for p in centres.points)
    (margin,) = [z for z in zones(w) if z.rule == "field_margin"]
    assert not margin.outline(w).forbidden_inside  # everything outside it is forbidden
    assert ball.describe()["shape"] == {"kind": "disc", "center": [1.0, 1.0], "radius": 0.59}


def test_half_plane_outline_is_the_forbidden_part_of_the_field() -> None:
    w = world("prepare_kickoff_them")
    (half,) = [z for z in zones(w) if z.rule == "kickoff_half"]
    pts = half.outline(w).points
    assert min(p.x for p in pts) == pytest.approx(0.0)
    assert max(p.x for p in pts) == pytest.approx(4.5 + 0.3)


def test_mirrored_zones_bind_the_mirrored_points() -> None:
    rng = random.Random(3)
    for referee in ("stop", "prepare_kickoff_us", "prepare_penalty_them", "ball_placement_them"):
        w = world(referee, ball=(1.2, -0.7), placement=(-1.0, 2.0))
        for z in zones(w):
            m = z.mirrored()
            for _ in range(50):
                p = Vec(rng.uniform(-5, 5), rng.uniform(-3.5, 3.5))
                assert z.contains(p) == m.contains(p.mirrored())


# --- legal points -----------------------------------------------------------------------------


def test_legal_point_moves_out_of_every_zone_and_keeps_robots_apart() -> None:
    w = world("stop", ball=(-3.2, 0.0))  # the ball just in front of our defence area
    zs = zones(w)
    p = Vec(-3.3, 0.0)  # inside the ball circle and close to the area
    q, rules, found = legal_point(p, zs, "field")
    assert found and set(rules) == {"ball_distance"}
    assert check(w, [Target(q)], zone_list=zs) == []
    assert q.dist(p) < 0.9
    q2, _, _ = legal_point(p, zs, "field", taken=[q])
    assert q2.dist(q) >= SPACING and check(w, [Target(q), Target(q2)], zone_list=zs) == []
    legal = Vec(0.0, 2.0)
    assert legal_point(legal, zs, "field") == (legal, (), True)


def test_legal_point_for_the_keeper_at_their_penalty_is_on_the_line() -> None:
    w = world("prepare_penalty_them", ball=(1.5, 0.0))
    q, rules, _ = legal_point(Vec(-4.35, 0.2), zones(w), "keeper")
    assert rules == ("keeper_on_line",)
    assert q.x == pytest.approx(-4.5 + R - 0.001)  # touching the line, 1 mm to spare
    assert q.y == pytest.approx(0.2)


# --- the solver against brute force ------------------------------------------------------------


def _random_shape(rng: random.Random) -> Shape:
    t = rng.random()
    u = rng.uniform
    if t < 0.3:
        return Disc(u(-2, 2), u(-2, 2), u(0.2, 1.5))
    if t < 0.5:
        return Capsule(u(-2, 2), u(-2, 2), u(-2, 2), u(-2, 2), u(0.1, 0.8))
    if t < 0.7:
        x0, y0 = u(-2, 1), u(-2, 1)
        return Box(x0, x0 + u(0.1, 2), y0, y0 + u(0.1, 2), rng.choice([0.0, 0.2]))
    if t < 0.8:
        a = u(0, math.tau)
        return HalfPlane(math.cos(a), math.sin(a), u(-1, 1))
    if t < 0.9:
        return Both(HalfPlane(1.0, 0.0, u(-1, 1)), Outside(Disc(u(-1, 1), u(-1, 1), 0.8)))
    return Outside(Box(-3, 3, -3, 3))


GRID = np.linspace(-3, 3, 121)


def _grid_best(shapes: list[Shape], p: Vec) -> float:
    gx, gy = np.meshgrid(GRID, GRID)
    ok = np.ones(gx.shape, dtype=bool)
    for s in shapes:
        ok &= np.vectorize(s.distance)(gx, gy) >= 0
    if not ok.any():
        return math.inf
    return float(np.hypot(gx[ok] - p.x, gy[ok] - p.y).min())


def test_nearest_outside_is_never_beaten_by_a_fine_grid() -> None:
    rng = random.Random(11)
    for _ in range(30):
        shapes = [_random_shape(rng) for _ in range(rng.randint(1, 4))]
        shapes.append(Outside(Box(-3, 3, -3, 3)))
        p = Vec(rng.uniform(-2, 2), rng.uniform(-2, 2))
        q, found = nearest_outside(p, shapes)
        best = _grid_best(shapes, p)
        if not found:
            assert best == math.inf or best > 0  # nothing legal in reach
            continue
        assert all(s.distance(*q) >= -1e-7 for s in shapes)
        assert q.dist(p) <= best + 1e-9  # never farther than the best legal grid point


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.05, 1.2), st.floats(0.0, 2.0)),
        min_size=1,
        max_size=5,
    ),
    st.floats(-2, 2),
    st.floats(-2, 2),
    st.floats(0, 0.05),
)
def test_nearest_outside_is_outside_every_shape_with_its_margin(
    discs: list[tuple[float, float, float, float]], x: float, y: float, margin: float
) -> None:
    shapes: list[Shape] = [
        Capsule(cx, cy, cx + length, cy, r) if length > 1 else Disc(cx, cy, r)
        for cx, cy, r, length in discs
    ]
    q, found = nearest_outside(Vec(x, y), shapes, margin=margin)
    assert found
    assert all(s.distance(*q) >= margin - 1e-7 for s in shapes)
    if all(s.distance(x, y) >= margin for s in shapes):
        assert q == Vec(x, y)  # a legal point stays where it is
