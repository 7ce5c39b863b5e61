"""Advice a robot can follow: targets clear of opponents, marks at marking distance, moved points
in the field of play, robots standing in a zone flagged, and the audit's counts of odd points."""

from __future__ import annotations

import json
import math
import random

import pytest
import rolecall.rules as rules
from rolecall.rules import Planner, Vec, parse_scenario
from rolecall.rules.errors import Location
from rolecall.rules.expr import compile_expr
from rolecall.rules.expr.library import FUNCTIONS
from rolecall.rules.planner import standing_robots
from rolecall.rules.scenario import load_scenario
from rolecall.rules.shapes import Disc, Outside, place
from rolecall.rules.sslrules.rulebook import OPPONENT_DISTANCE, SPACING
from rolecall.rules.testing.audit import audit, format_report
from rolecall.rules.testing.check import analyze_json, run_scenario
from rolecall.rules.testing.oddities import oddities
from rolecall.rules.world import ROBOT_RADIUS

RULES = """
name: one point
roles:
  keeper: {color: "#7f7f7f", description: Guards the goal.}
  marker: {color: "#9467bd", description: Covers an opponent.}
  idle: {color: "#bcbd22", description: No task.}
idle: idle
keeper:
  role: keeper
  at: (field.our_goal.x + 0.15, 0)
situations:
  - name: anything
    tasks:
      - role: marker
        at: {at}
"""


def playbook(at: str) -> rules.Playbook:
    return rules.parse_playbook(RULES.replace("{at}", at), filename="one.yaml")


def world(text: str) -> rules.World:
    return parse_scenario(text).world


B = "field: division_b\nus: {color: yellow, keeper: 0, robots: {0: [-4.3, 0], 1: [-2, 2]}}\n"


# -- 1. clear of opponents -----------------------------------------------------------------------


def test_a_point_on_an_opponent_moves_the_least_distance_clear_of_it() -> None:
    w = world(B + "referee: normal_start\nthem: {color: blue, robots: {4: [1, 1]}}\nball: [2, -1]")
    frame = Planner(playbook("them.robots[0].pos + (0.05, 0)")).step(w)
    m = frame.moves["marker"]
    assert m.rules == ("opponent_clear",)
    opponent = Vec(1.0, 1.0)
    assert m.point.dist(opponent) == pytest.approx(OPPONENT_DISTANCE + 0.001, abs=1e-9)
    # The least move: straight away from the opponent's centre, along the same line.
    assert m.point.y == pytest.approx(1.0) and m.point.x > m.coach.x
    assert frame.targets[1] == m.point
    # Not a rule of the rulebook: reported apart, the frame stays legal.
    assert frame.legal and frame.violations == []
    (b,) = frame.blocked
    assert (b.rule, b.robot, b.key, b.other) == ("opponent_clear", 1, "marker", "4")
    assert b.distance == pytest.approx(OPPONENT_DISTANCE - 0.05)
    assert "is 0.05 m from opponent 4" in b.message


def test_a_point_clear_of_opponents_stays_and_reports_nothing() -> None:
    w = world(B + "referee: normal_start\nthem: {color: blue, robots: {4: [1, 1]}}\nball: [2, -1]")
    frame = Planner(playbook("them.robots[0].pos + (0.25, 0)")).step(w)
    assert not frame.moves["marker"].moved and frame.blocked == []


def test_them_analyzer_keeps_clear_of_our_robots_too() -> None:
    w = world(
        B + "referee: normal_start\nthem: {color: blue, keeper: ~, robots: {4: [1, 1]}}\n"
        "ball: [2, -1]"
    )
    frame = Planner(playbook("them.robots[0].pos"), team="them").step(w)
    target = frame.targets[4]
    assert min(target.dist(r.pos) for r in w.us.robots) >= OPPONENT_DISTANCE


def test_a_target_between_two_opponents_clears_both() -> None:
    w = world(
        B + "referee: normal_start\nthem: {color: blue, robots: {4: [1, 1], 5: [1.3, 1]}}\n"
        "ball: [2, -1]"
    )
    frame = Planner(playbook("(1.15, 1)")).step(w)
    p = frame.targets[1]
    assert p.dist(Vec(1, 1)) >= OPPONENT_DISTANCE and p.dist(Vec(1.3, 1)) >= OPPONENT_DISTANCE


# -- 2. points a coach would pick ------------------------------------------------------------------


def test_a_point_in_our_defence_area_never_moves_behind_our_goal_line() -> None:
    # Inside our area by the goal line: the nearest legal point is behind the line, beside the
    # post; a coach would pick the edge of the area instead.
    w = world(B + "referee: normal_start\nthem: {color: blue, robots: {4: [3, 1]}}\nball: [2, -1]")
    frame = Planner(playbook("(-4.49, 0.3)")).step(w)
    m = frame.moves["marker"]
    assert "our_defense_area" in m.rules
    # In front of the line, no farther toward it than the coach's point, beside the area.
    assert m.point.x >= m.coach.x - 1e-9 > -w.field.half_length
    assert m.point.y == pytest.approx(1.0 + ROBOT_RADIUS + 0.001)
    assert not m.left_field and frame.unresolved == []
    # From the area's middle it goes to the front edge: the robot wholly in front of the line.
    m = Planner(playbook("(-4.3, 0.1)")).step(w).moves["marker"]
    assert m.point.x == pytest.approx(-3.5 + ROBOT_RADIUS + 0.001)


def test_the_nearest_point_off_the_lines_is_kept_only_where_the_ball_is() -> None:
    # At stop, the ball by the touch line: the nearest point out of its circle is off the
    # lines, and fine there (the ball is near) ...
    hw = 3.0
    them = "them: {color: blue, robots: {4: [3, 1]}}"
    w = world(B + f"referee: stop\n{them}\nball: [0, {hw - 0.05}]")
    m = Planner(playbook(f"(0.3, {hw})")).step(w).moves["marker"]
    assert m.rules == ("ball_distance",) and not m.left_field
    assert m.coach.y + ROBOT_RADIUS > hw  # the coach's point is partly outside already
    # ... a coach's point inside the lines that must move stays inside them.
    m = Planner(playbook(f"(0.35, {hw - 0.3})")).step(w).moves["marker"]
    assert m.rules == ("ball_distance",)
    assert m.point.y <= hw - ROBOT_RADIUS + 1e-9 or m.point.dist(w.ball.pos) <= 1.0


def test_place_reports_when_no_legal_point_lies_in_the_preferred_region() -> None:
    # Everything within 1 m of the origin is forbidden; the preferred region is the disc of
    # 0.5 m: no legal point in it, so the point goes just outside the forbidden disc.
    (pl,) = place(
        [Vec(0.2, 0.0)],
        [Disc(0.0, 0.0, 1.0)],
        prefer=lambda i: ((Outside(Disc(0.0, 0.0, 0.5)),), ()),
    )
    assert pl.found and pl.left
    assert pl.point.dist(Vec(0, 0)) == pytest.approx(1.0)
    (pl,) = place(
        [Vec(0.2, 0.0)],
        [Disc(0.0, 0.0, 1.0)],
        prefer=lambda i: ((Outside(Disc(0.0, 0.0, 2.0)),), ()),
    )
    assert pl.found and not pl.left


# -- mark() ------------------------------------------------------------------------------------


def ev(expr: str, w: rules.World) -> object:
    scope = {"field": w.field, "ball": w.ball, "them": w.them, "our_goal": w.field.our_goal}
    return compile_expr(expr, location=Location("t.yaml", 1, 1), names=scope.keys())(scope)


W = world(
    B + "referee: stop\nthem: {color: blue, robots: {4: [1, 1], 5: [-1, 0]}}\nball: [1.7, 1.0]"
)


def test_mark_stands_at_marking_distance_on_the_line_it_blocks() -> None:
    p = ev("mark(them.robots[0], our_goal, 0.4)", W)
    assert isinstance(p, Vec)
    assert p.dist(Vec(1, 1)) == pytest.approx(0.4)
    goal = W.field.our_goal
    # On the segment from the opponent to our goal.
    assert math.isclose(
        p.dist(Vec(1, 1)) + p.dist(goal), Vec(1, 1).dist(goal), rel_tol=0, abs_tol=1e-9
    )
    # The opponent on the point it is marked toward: toward our goal, still 0.4 m away.
    q = ev("mark(them.robots[0], them.robots[0].pos, 0.4)", W)
    assert isinstance(q, Vec) and q.dist(Vec(1, 1)) == pytest.approx(0.4) and q.x < 1.0


def test_mark_with_avoid_keeps_the_distance_and_the_rules() -> None:
    # Toward the ball 0.7 m away: the spot is inside the ball's circle; with avoid the marker
    # stands on the circle's edge, still 0.4 m from its opponent.
    p = ev("mark(them.robots[0], ball.pos, 0.4, avoid=circle(ball.pos, 0.63))", W)
    assert isinstance(p, Vec)
    assert p.dist(W.ball.pos) >= 0.63 - 1e-9 and p.dist(Vec(1, 1)) >= 0.4 - 1e-9
    plain = ev("outside(toward(them.robots[0], ball.pos, 0.4), circle(ball.pos, 0.63))", W)
    # What moving the plain spot out of the circle did: 0.07 m from the opponent, inside it.
    assert isinstance(plain, Vec) and plain.dist(Vec(1, 1)) == pytest.approx(0.07)


def _mark_as_first_written(
    o: Vec, p: Vec, d: float, shapes: list[rules.shapes.Shape]
) -> tuple[float, float]:
    """mark(o, p, d, avoid=shapes) as the library first computed it: the spot free of every
    shape, else the nearest crossing of the marking circle with a boundary of a shape that
    reaches it, outside them all (the first found among equally near ones)."""
    from rolecall.rules.shapes import TOL, Circle, crossings, screen

    n = math.hypot(p.x - o.x, p.y - o.y)
    sx, sy = o.x + (p.x - o.x) / n * d, o.y + (p.y - o.y) / n * d
    discs = [s for s in shapes if type(s) is Disc]
    others = [screen(s) for s in shapes if type(s) is not Disc]
    if all(math.hypot(sx - s.cx, sy - s.cy) >= s.radius - TOL for s in discs) and not any(
        inside(sx, sy) for inside in others
    ):
        return sx, sy
    ring = Circle(o.x, o.y, d)
    reach = [s for s in shapes if s.distance(o.x, o.y) < d + TOL]
    best = None
    for s in reach:
        for c in s.curves():
            for qx, qy in crossings(ring, c):
                d2 = (qx - sx) ** 2 + (qy - sy) ** 2
                if (best is None or d2 < best[0]) and all(
                    r.distance(qx, qy) >= -TOL for r in reach
                ):
                    best = (d2, qx, qy)
    return (sx, sy) if best is None else (best[1], best[2])


def test_mark_with_avoid_gives_what_its_first_version_gave_on_crowded_fields() -> None:
    # The library finds the discs near a point by their x and sorts the crossings before
    # judging them (faster, the same answers): against the version that judged every shape
    # and every crossing, on random crowds and on exactly symmetric ties.
    from rolecall.rules.expr.library import _Avoid, _mark
    from rolecall.rules.shapes import Box, HalfPlane

    rng = random.Random(3)
    f = rules.DIVISION_A
    cases = 0
    for trial in range(3000):
        shapes: list[rules.shapes.Shape] = []
        for _ in range(rng.randint(1, 24)):
            kind = rng.random()
            if kind < 0.7:
                shapes.append(Disc(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 0.8)))
            elif kind < 0.85:
                x, y = rng.uniform(-3, 3), rng.uniform(-3, 3)
                shapes.append(Box(x, x + rng.uniform(0, 1), y, y + rng.uniform(0, 1), 0.1))
            else:
                shapes.append(HalfPlane(1.0, 0.0, rng.uniform(-3, 3)))
        o = Vec(rng.uniform(-2, 2), rng.uniform(-2, 2))
        p = Vec(rng.uniform(-4, 4), rng.uniform(-4, 4))
        if trial % 5 == 0:  # a disc on the line, centred on the spot: two equally near ways
            p = Vec(o.x + 1.0, o.y)
            shapes.insert(0, Disc(o.x + 0.4, o.y, 0.15))
        want = _mark_as_first_written(o, p, 0.4, shapes)
        got = _mark(f, o, p, 0.4, shapes)
        assert (got.x, got.y) == want, trial
        keep = _Avoid(shapes, shapes)
        assert keep.reaching(o.x, o.y, 0.4) == [
            s for s in shapes if s.distance(o.x, o.y) < 0.4 + 1e-9
        ]
        cases += (got.x, got.y) != (
            o.x + (p.x - o.x) / p.dist(o) * 0.4,
            o.y + (p.y - o.y) / p.dist(o) * 0.4,
        )
    assert cases > 300, "enough spots had to move"


def test_mark_is_documented() -> None:
    assert FUNCTIONS["mark"].signature == "mark(robot, p, d, avoid=none)"


# -- 3. robots standing in a zone now ------------------------------------------------------------

STAND = (
    "field: division_b\nreferee: direct_free_them\n"
    "us: {color: yellow, keeper: 0, robots: {0: [-4.2, 0.0], 5: [0.1, 0.3], 2: [-2, 1]}}\n"
    "them: {color: blue, robots: {1: [0.5, 0.0], 3: [-1, -1]}}\nball: [0.3, 0.0]\n"
)


def test_a_robot_standing_in_the_ball_circle_is_named_with_how_far_in() -> None:
    w = world(STAND)
    frame = Planner(rules.load_playbook()).step(w)
    (v,) = standing_robots(w, frame)
    edge = Vec(0.1, 0.3).dist(Vec(0.3, 0.0)) - ROBOT_RADIUS
    assert (v.rule, v.robot, v.key) == ("ball_distance", 5, None)
    assert v.distance == pytest.approx(0.5 - edge)
    assert v.message.startswith(
        f"robot 5 stands {0.5 - edge:.2f} m inside the 0.5 m circle around the ball; it must leave"
    )
    # Their analyzer: none of their robots stand in a zone of theirs.
    assert standing_robots(w, Planner(rules.load_playbook(), team="them").step(w)) == []


def test_standing_answers_follow_their_world_and_frame() -> None:
    """A pure function of its world and frame: asked again, the same answer; a new frame or
    world judged on its own (both teams, in turns); the list returned is the caller's own."""
    w = world(STAND)
    ours = Planner(rules.load_playbook())
    theirs = Planner(rules.load_playbook(), team="them")
    first, their_first = ours.step(w), theirs.step(w)
    (v,) = standing_robots(w, first)
    assert standing_robots(w, their_first) == []
    assert standing_robots(w, first) == [v]  # asked again: the same
    moved = world(STAND.replace("5: [0.1, 0.3]", "5: [-1, 2]"))
    assert standing_robots(moved, ours.step(moved)) == []  # a new world: judged afresh
    assert standing_robots(w, ours.step(w)) == [v]  # the robot back in: named again
    got = standing_robots(w, first)
    got.clear()  # a caller's list is its own: the next answer is whole
    assert standing_robots(w, first) == [v]


def test_standing_clear_in_check_and_analyze(tmp_path) -> None:  # type: ignore[no-untyped-def]
    f = tmp_path / "stand.yaml"
    f.write_text(STAND + "expect:\n  standing_clear: true\n")
    (res,) = run_scenario(load_scenario(f), rules.load_playbook())
    assert [x.message for x in res.failures] == [
        "standing_clear: robot 5 stands 0.23 m inside the 0.5 m circle around the ball; "
        "it must leave [ball_distance]"
    ]
    assert str(res.failures[0].location).endswith(":7:3")
    f.write_text(STAND + "expect:\n  standing_clear: false\n")
    (res,) = run_scenario(load_scenario(f), rules.load_playbook())
    assert res.failures == []
    clear = STAND.replace("5: [0.1, 0.3]", "5: [-1, 2]")
    f.write_text(clear + "expect:\n  standing_clear: false\n")
    (res,) = run_scenario(load_scenario(f), rules.load_playbook())
    assert "but every robot stands clear" in res.failures[0].message
    data = json.loads(analyze_json(parse_scenario(STAND), rules.load_playbook()))
    assert [(s["rule"], s["robot"]) for s in data["standing"]] == [("ball_distance", 5)]
    assert data["blocked"] == []


# -- 5. the audit counts blocked targets and odd points --------------------------------------------


def test_audit_counts_blocked_targets_beside_the_violations() -> None:
    report = audit(playbook("them.robots[0].pos"), per_command=1, divisions=("division_b",))
    blocked = sum(n for (kind, _), n in report.odd.items() if kind == "blocked")
    assert blocked > 0  # the rules send the marker onto an opponent in every world with one
    assert not any(kind == "inside_opponent" for kind, _ in report.odd)  # the net cleared it
    text = format_report(report, name="one.yaml")
    assert f"blocked targets and odd points (not rule violations): {blocked} blocked" in text


def test_oddities_finds_a_target_inside_an_opponent_without_the_rulebook() -> None:
    w = world(B + "referee: normal_start\nthem: {color: blue, robots: {4: [1, 1]}}\nball: [2, -1]")
    frame = Planner(playbook("them.robots[0].pos + (0.1, 0)"), rulebook=False).step(w)
    (o,) = oddities(w, frame)
    assert (o.kind, o.robot, o.other) == ("inside_opponent", 1, 4)
    assert o.distance == pytest.approx(0.1) and o.distance < SPACING


def test_at_halt_a_robot_beside_an_opponent_holds_its_place() -> None:
    w = world(
        "field: division_b\nreferee: halt\n"
        "us: {color: yellow, keeper: 0, robots: {0: [-4.3, 0], 1: [1.0, 1.0]}}\n"
        "them: {color: blue, robots: {4: [1.19, 1.0]}}\nball: [2, -1]"
    )
    frame = Planner(playbook("them.robots[0].pos")).step(w)
    assert frame.blocked == [] and frame.targets[1] == Vec(1.0, 1.0)
    assert "opponent_clear" not in frame.moves["marker"].rules
