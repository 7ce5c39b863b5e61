"""The coach's keep-clear functions: shapes, the nearest point outside them, spread, the line."""

from __future__ import annotations

import itertools
import math
from typing import Any

import pytest
from rolecall.rules.errors import EvalError, Location
from rolecall.rules.expr import compile_expr
from rolecall.rules.geometry import Vec
from rolecall.rules.shapes import Box
from rolecall.rules.world import DIVISION_A, DIVISION_B, Ball, FieldGeometry, Robot, Team

LOC = Location("rules.yaml", 1, 1)


def ev(text: str, field: FieldGeometry = DIVISION_B, **extra: Any) -> Any:
    scope = {
        "field": field,
        "ball": Ball(Vec(1.0, 2.0)),
        "them": Team("blue", 0, (Robot(0, Vec(4.0, 0.0)), Robot(3, Vec(1.0, 1.5)))),
        **extra,
    }
    return compile_expr(text, location=LOC, names=scope.keys())(scope)


def err(text: str) -> str:
    with pytest.raises(EvalError) as info:
        ev(text)
    return info.value.message


def near(a: Vec, b: tuple[float, float], tol: float = 1e-9) -> bool:
    return abs(a.x - b[0]) <= tol and abs(a.y - b[1]) <= tol


def test_a_point_pushed_out_of_a_circle_a_corridor_and_a_defence_area() -> None:
    assert near(ev("outside((0.2, 0), circle((0, 0), 1))"), (1.0, 0.0))
    assert near(ev("outside((2, 0), circle((0, 0), 1))"), (2.0, 0.0))  # already outside
    q = ev("outside((1, 0.1), corridor((0, 0), (2, 0), 0.5))")
    assert near(q, (1.0, 0.5))
    # the ball at (1, 2): 0.5 m from it plus the robot's radius
    q = ev("outside(ball.pos + (0.1, 0), circle(ball.pos, 0.5 + field.robot_radius))")
    assert near(q, (1.59, 2.0))
    # our defence area (Division B: 1 m deep, 2 m wide), grown by 0.1 m
    q = ev("outside((-3.8, 0.2), defense_area(margin=0.1))")
    assert near(q, (-3.4, 0.2))
    q = ev("outside((-4.62, 0.45), goal(margin=0.09))")  # Division B's goal: 1 m wide
    assert near(q, (-4.62, 0.59))
    q = ev("outside((3.7, -0.5), defense_area('theirs', 0.2))")
    assert near(q, (3.3, -0.5))


def test_the_nearest_point_outside_several_shapes_at_once() -> None:
    # the ball just in front of our area: neither pushed back into the area nor into the circle
    q = ev("outside((-3.3, 0.0), [circle((-3.2, 0), 0.6), defense_area(margin=0.1)])")
    assert math.hypot(q.x + 3.2, q.y) >= 0.6 - 1e-9
    assert Box(-4.5, -3.5, -1, 1, 0.1).distance(q.x, q.y) >= -1e-9
    assert q.x > -3.4 - 1e-9 and abs(q.y) == pytest.approx(math.sqrt(0.6**2 - 0.2**2))


def test_half_plane_and_off_field() -> None:
    assert near(ev("outside((0.5, 1), half_plane((-0.13, 0), (1, 0)))"), (-0.13, 1.0))
    assert near(ev("outside((-2, 1), half_plane((-0.13, 0), (1, 0)))"), (-2.0, 1.0))
    assert near(ev("outside((5, 4), off_field(0.2))"), (4.7, 3.2))
    assert near(ev("outside((7, 0), off_field(0.2))", DIVISION_A), (6.2, 0.0))


def test_spread_keeps_order_and_distance_and_avoids_shapes() -> None:
    pts = ev("spread([(0, 0), (0, 0), (0.05, 0), (3, 3)], 0.22)")
    assert pts[0] == Vec(0.0, 0.0) and pts[3] == Vec(3.0, 3.0)  # legal points stay
    for a, b in itertools.combinations(pts, 2):
        assert a.dist(b) >= 0.22 - 1e-9
    pts = ev("spread([(0, 0), (0.1, 0)], 0.22, avoid=[circle((0, 0), 0.3)])")
    assert pts[0].norm == pytest.approx(0.3)
    assert pts[1].norm >= 0.3 - 1e-9 and pts[0].dist(pts[1]) >= 0.22 - 1e-9
    assert ev("spread([], 0.2)") == []
    assert ev("spread([them.robots[1]], 0.2, avoid=circle(ball.pos, 0.1))") == [Vec(1.0, 1.5)]


def test_defense_line_walks_along_the_area_at_its_margin() -> None:
    area = Box(-4.5, -3.5, -1, 1)
    for p in ["(0, 0)", "(-3, 2.5)", "(-3.4, 1.3)", "(-4.3, 3)", "(-4.6, 1)", "ball.pos"]:
        for off in (-0.3, -0.13, 0, 0.13, 0.3):
            q = ev(f"defense_line({p}, {off}, 0.2)")
            assert area.distance(q.x, q.y) == pytest.approx(0.2), (p, off)
    assert near(ev("defense_line((0, 0), 0, 0.2)"), (-3.3, 0.0))
    assert near(ev("defense_line((0, 0), 0.13, 0.2)"), (-3.3, 0.13))
    a, b = ev("defense_line((-3.4, 1.3), -0.13, 0.2)"), ev("defense_line((-3.4, 1.3), 0.13, 0.2)")
    assert a.dist(b) >= 0.22  # 0.26 m apart along a round corner, still apart
    assert near(ev("defense_line((-4, 3), 5, 0.2)"), (-4.5, 1.2))  # it ends at the goal line
    assert near(ev("defense_line((-4, -3), -5, 0.2)"), (-4.5, -1.2))


def test_index_of() -> None:
    assert ev("index_of(them.robots, them.robots[1])") == 1
    assert ev("index_of([3, 5, 7], 7)") == 2
    assert err("index_of([3, 5], 4)") == "index_of(): number 4 is not in the list"


def test_bad_shapes_are_located_errors() -> None:
    assert "expected a shape or a list of shapes for 'shapes', got number 3" in err(
        "outside((0, 0), 3)"
    )
    assert "expected shapes (circle(...)" in err("outside((0, 0), [circle((0, 0), 1), 2])")
    assert "must be a distance of 0 or more metres" in err("circle((0, 0), -1)")
    assert "the normal must be a non-zero vector" in err("half_plane((0, 0), (0, 0))")
    assert "shrinks the field to nothing" in err("off_field(-10)")


def test_each_avoid_list_is_obeyed_when_one_expression_uses_several() -> None:
    # Every mark() sees its own list's shapes, also when calls alternate between two lists and
    # between a list and a single shape (the library reuses its check of the last list only for
    # that very list).
    text = (
        "[mark((0, 0), (1, 0), 1, avoid=a), mark((0, 0), (1, 0), 1, avoid=b),"
        " mark((0, 0), (1, 0), 1, avoid=a), mark((0, 0), (1, 0), 1, avoid=b[0]),"
        " mark((0, 0), (1, 0), 1, avoid=[])]"
    )
    with_a = [circle_shape((1.0, 0.0), 0.2)]
    with_b = [circle_shape((1.0, 0.0), 0.5)]
    got = ev(text, a=with_a, b=with_b)
    for q, r in zip(got, [0.2, 0.5, 0.2, 0.5, 0.0], strict=True):
        assert math.hypot(q.x, q.y) == pytest.approx(1.0)  # still 1 m from the marked robot
        assert math.hypot(q.x - 1.0, q.y) >= r - 1e-9  # outside its own list's circle
    assert near(got[4], (1.0, 0.0))  # nothing to avoid: the spot itself
    assert got[1] != got[0]  # the larger circle moved it further


def circle_shape(center: tuple[float, float], radius: float) -> Any:
    return ev(f"circle({center}, {radius})")
