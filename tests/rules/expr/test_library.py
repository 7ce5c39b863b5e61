"""Tests for the rule function library (rules.expr.library), called through the expression
compiler."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rolecall.rules.errors import EvalError, Location, RuleError
from rolecall.rules.expr import compile_expr, library
from rolecall.rules.geometry import Vec
from rolecall.rules.world import DIVISION_A, DIVISION_B, Ball, FieldGeometry, Robot, Team

LOC = Location("rules.yaml", 1, 1)
FIELDS = [DIVISION_B, DIVISION_A]


def ev(text: str, field: FieldGeometry = DIVISION_B, **extra: Any) -> Any:
    scope = {
        "field": field,
        "ball": Ball(Vec(1.0, 2.0)),
        "robots": [Robot(1, Vec(3.0, 0.0)), Robot(2, Vec(1.0, 1.5)), Robot(3, Vec(-2.0, 0.0))],
        "us": Team("yellow", 0, (Robot(0, Vec(-4.0, 0.0)), Robot(4, Vec(0.0, 1.0)))),
        **extra,
    }
    return compile_expr(text, location=LOC, names=scope.keys())(scope)


def err(text: str, **extra: Any) -> EvalError:
    with pytest.raises(EvalError) as info:
        ev(text, **extra)
    return info.value


def close(a: Vec, b: Vec, tol: float = 1e-9) -> bool:
    return abs(a.x - b.x) <= tol and abs(a.y - b.y) <= tol


# --- registry ---------------------------------------------------------------------------------

EXPECTED = [
    "abs",
    "min",
    "max",
    "sum",
    "len",
    "sqrt",
    "sign",
    "clamp",
    "round",
    "floor",
    "ceil",
    "sin",
    "cos",
    "atan2",
    "deg",
    "rad",
    "sorted",
    "filter",
    "count",
    "any",
    "all",
    "map",
    "first",
    "range",
    "vec",
    "dist",
    "norm",
    "unit",
    "dot",
    "cross",
    "angle",
    "rotate",
    "lerp",
    "toward",
    "mark",
    "midpoint",
    "nearest",
    "pos",
    "in_field",
    "clamp_field",
    "in_defense_area",
    "defense_edge",
    "project",
    "mirror_y",
    "side",
    "circle",
    "corridor",
    "defense_area",
    "goal",
    "half_plane",
    "off_field",
    "outside",
    "spread",
    "defense_line",
    "index_of",
]


def test_registry_documents_every_function() -> None:
    assert list(library.FUNCTIONS) == EXPECTED
    for name, f in library.FUNCTIONS.items():
        assert f.name == name
        assert f.signature.startswith(name + "(") and f.signature.endswith(")")
        assert f.summary and "\n" not in f.summary


def test_describe_is_a_markdown_table() -> None:
    table = library.describe()
    lines = table.strip().splitlines()
    assert lines[0] == "| Function | Meaning |"
    assert len(lines) == 2 + len(EXPECTED)
    assert "| `toward(a, b, d)` |" in table
    assert "| `min(values..., by=expr)` |" in table


# --- generic ----------------------------------------------------------------------------------


def test_abs_sqrt_sign_clamp() -> None:
    assert ev("abs(-2.5)") == 2.5
    assert ev("sqrt(9)") == 3.0
    assert [ev("sign(-3)"), ev("sign(0)"), ev("sign(0.1)")] == [-1, 0, 1]
    assert ev("clamp(5, 0, 3)") == 3
    assert ev("clamp(-5, 0, 3)") == 0
    assert ev("clamp(1.5, 0, 3)") == 1.5
    assert err("sqrt(-1)").message == "sqrt(): square root of a negative number (-1)"
    assert err("clamp(1, 3, 0)").message == "clamp(): lo (3) is greater than hi (0)"
    assert "norm(v)" in library.FUNCTIONS["abs"].summary
    assert err("abs(ball.pos)").message == "abs(): expected a number for 'x', got Vec(1, 2)"


def test_min_max_forms() -> None:
    assert ev("min(3, 1, 2)") == 1
    assert ev("max(3, 1, 2)") == 3
    assert ev("min([4, 5])") == 4
    assert ev("max(['a', 'c', 'b'])") == "c"
    assert ev("min(robots, by=it.pos.x).id") == 3
    assert ev("max(robots, by=dist(it, ball)).id") == 3
    # First item wins ties.
    assert ev("min(robots, by=0).id") == 1
    assert ev("max(robots, by=0).id") == 1
    assert err("min([])").message == "min(): min() of an empty list"
    assert "expected numbers (or use by=...)" in err("min(robots)").message
    assert "by= must give numbers or strings" in err("min(robots, by=it.pos)").message


def test_sum_len() -> None:
    assert ev("sum([1, 2, 3.5])") == 6.5
    assert ev("sum([])") == 0
    assert ev("sum([(1, 2), (3, 4)])") == Vec(4, 6)
    assert ev("len(robots)") == 3
    assert ev("len('abc')") == 3
    assert "expected a number" in err("sum(['a'])").message


def test_rounding() -> None:
    assert ev("round(2.567, 2)") == 2.57
    assert ev("round(2.567, digits=1)") == 2.6
    assert ev("round(2.4)") == 2
    assert type(ev("round(2.4)")) is int
    assert ev("round(2.5)") == 2  # halves go to even
    assert ev("floor(-1.5)") == -2
    assert ev("ceil(-1.5)") == -1
    assert "whole number" in err("round(1, 0.5)").message


def test_trigonometry() -> None:
    assert ev("sin(rad(90))") == pytest.approx(1)
    assert ev("cos(0)") == 1
    assert ev("atan2(1, 0)") == pytest.approx(math.pi / 2)
    assert ev("deg(atan2(-1, -1))") == pytest.approx(-135)
    assert ev("rad(180)") == pytest.approx(math.pi)


def test_sorted_is_stable_and_reversible() -> None:
    pairs = "[(1, 0), (0, 1), (1, 2), (0, 3)]"
    assert ev(f"map(sorted({pairs}, by=it.x), to=it.y)") == [1, 3, 0, 2]
    assert ev(f"map(sorted({pairs}, by=it.x, reverse=true), to=it.y)") == [0, 2, 1, 3]
    assert ev("sorted([3, 1, 2])") == [1, 2, 3]
    assert ev("sorted(['b', 'a'])") == ["a", "b"]
    assert ev("map(sorted(robots, by=dist(it, (0, 0))), to=it.id)") == [2, 3, 1]
    assert "true or false" in err("sorted([1], reverse=1)").message
    assert "cannot sort numbers and strings together" in err("sorted([1, 'a'])").message


def test_filter_count_any_all_map_first() -> None:
    assert ev("map(filter(robots, where=it.pos.x > 0), to=it.id)") == [1, 2]
    assert ev("filter([0, 1, 2])") == [1, 2]
    assert ev("count(robots)") == 3
    assert ev("count(robots, where=it.pos.y > 0)") == 1
    assert ev("any(robots, where=it.id == 2)") is True
    assert ev("any([], where=1 / 0)") is False
    assert ev("all(robots, where=it.id > 0)") is True
    assert ev("all(robots, where=it.id > 1)") is False
    assert ev("any([false, true])") is True
    assert ev("map(robots, to=it.id * 2)") == [2, 4, 6]
    assert ev("first(robots).id") == 1
    assert ev("first([])") is None
    assert ev("first([], default=(0, 0))") == Vec(0, 0)
    assert ev("first(filter(robots, where=it.id > 5), default=-1)") == -1


def test_any_stops_early() -> None:
    assert ev("any([1, 0], where=1 / it > 0)") is True
    assert ev("all([0, 1], where=it > 0 and 1 / it > 0)") is False


def test_range() -> None:
    assert ev("range(3)") == [0, 1, 2]
    assert ev("range(0)") == []
    assert len(ev("range(1000)")) == 1000
    assert err("range(1001)").message == "range(): n must be between 0 and 1000, got 1001"
    assert "between 0 and 1000" in err("range(-1)").message


# --- vectors ----------------------------------------------------------------------------------


def test_vector_basics() -> None:
    assert ev("vec(1, 2)") == Vec(1.0, 2.0)
    assert ev("dist((0, 0), (3, 4))") == 5.0
    assert ev("dist(robots[0], ball)") == pytest.approx(math.hypot(2, 2))
    assert ev("norm((3, 4))") == 5.0
    assert ev("unit((3, 4))") == Vec(0.6, 0.8)
    assert ev("dot((1, 2), (3, 4))") == 11
    assert ev("cross((1, 0), (0, 1))") == 1
    assert ev("cross((0, 1), (1, 0))") == -1
    assert ev("angle((0, 1))") == pytest.approx(math.pi / 2)
    assert ev("angle((0, 0))") == 0.0
    assert close(ev("rotate((1, 0), rad(90))"), Vec(0, 1))
    assert ev("lerp((0, 0), (2, 4), 0.25)") == Vec(0.5, 1.0)
    assert ev("lerp(1, 3, 0.5)") == 2
    assert ev("midpoint((0, 0), (2, 4))") == Vec(1, 2)
    assert ev("midpoint(ball, robots[0])") == Vec(2.0, 1.0)
    assert ev("pos(ball)") == Vec(1.0, 2.0)
    assert ev("pos(robots[2])") == Vec(-2.0, 0.0)
    assert ev("pos((1, 1))") == Vec(1, 1)


def test_vector_errors() -> None:
    e = err("unit((0, 0))")
    assert e.message == "unit(): the zero vector has no direction"
    assert e.location == Location("rules.yaml", 1, 6)
    e = err("dist(ball, len(robots))")  # a literal 3 is refused at load (test_findings_types)
    assert e.message == "dist(): expected a point (Vec, robot or ball) for 'b', got number 3"
    assert e.location == Location("rules.yaml", 1, 12)
    assert "expected a Vec for 'v', got Robot 1" in err("norm(robots[0])").message
    assert "expected a point" in err("pos(us)").message


def test_toward() -> None:
    assert close(ev("toward((0, 0), (10, 0), 0.6)"), Vec(0.6, 0))
    assert close(ev("toward(ball, (1, 0), 0.5)"), Vec(1.0, 1.5))
    assert close(ev("toward((0, 0), (3, 4), 10)"), Vec(6, 8))
    assert close(ev("toward((0, 0), (3, 4), -5)"), Vec(-3, -4))
    # The same point: a itself, no error.
    assert ev("toward((1, 1), (1, 1), 0.5)") == Vec(1, 1)
    assert close(
        ev("toward(ball.pos, field.our_goal, 0.6)"),
        Vec(1.0, 2.0) + Vec(-5.5, -2.0) * (0.6 / math.hypot(5.5, 2.0)),
    )


def test_nearest() -> None:
    assert ev("nearest(robots, (2, 0)).id") == 1
    assert ev("nearest([(0, 0), (5, 5)], ball)") == Vec(0, 0)
    assert ev("nearest(robots, robots[1]).id") == 2
    e = err("nearest([], ball)")
    assert e.message == "nearest(): no items to choose from (the list is empty)"
    assert e.location == Location("rules.yaml", 1, 9)


# --- field ------------------------------------------------------------------------------------


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
def test_in_field_and_clamp_field(f: FieldGeometry) -> None:
    hl, hw = f.half_length, f.half_width
    assert ev("in_field((0, 0))", f) is True
    assert ev(f"in_field(({hl}, {hw}))", f) is True
    assert ev(f"in_field(({hl + 0.1}, 0))", f) is False
    assert ev(f"in_field(({hl + 0.1}, 0), margin=0.3)", f) is True
    assert ev(f"in_field(({hl - 0.1}, 0), margin=-0.2)", f) is False
    assert ev(f"clamp_field(({hl + 1}, {-hw - 1}))", f) == Vec(hl, -hw)
    assert ev(f"clamp_field(({hl + 1}, 0), -0.2)", f) == Vec(hl - 0.2, 0)
    assert ev(f"clamp_field(({hl + 1}, 0), margin=0.3)", f) == Vec(hl + 0.3, 0)
    assert "shrinks the field" in err("clamp_field((0, 0), -100)").message


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
def test_in_defense_area(f: FieldGeometry) -> None:
    hl, d, w = f.half_length, f.defense_depth, f.defense_width / 2
    assert ev(f"in_defense_area(({-hl + d / 2}, 0))", f) is True
    assert ev(f"in_defense_area(({-hl + d - 0.01}, {w - 0.01}))", f) is True
    assert ev(f"in_defense_area(({-hl + d + 0.05}, 0))", f) is False
    assert ev(f"in_defense_area(({-hl + d + 0.05}, 0), margin=0.1)", f) is True
    assert ev(f"in_defense_area((0, {w - 0.1}))", f) is False
    assert ev(f"in_defense_area(({hl - d / 2}, 0))", f) is False
    assert ev(f"in_defense_area(({hl - d / 2}, 0), side='theirs')", f) is True
    assert ev(f"in_defense_area(({-hl + d / 2}, 0), 'theirs')", f) is False
    # A literal side is checked when the rules load; a computed one when it runs.
    with pytest.raises(RuleError, match="'mine' is not a value of in_defense_area"):
        ev("in_defense_area((0, 0), 'mine')", f)
    assert "side must be 'ours' or 'theirs'" in err("in_defense_area((0, 0), s)", s="mine").message


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
@pytest.mark.parametrize("margin", [0.0, 0.2])
def test_defense_edge_straight_ahead_lands_on_front_edge(f: FieldGeometry, margin: float) -> None:
    p = ev(f"defense_edge((0, 0), {margin})", f)
    assert close(p, Vec(-f.half_length + f.defense_depth + margin, 0.0))
    p = ev(f"defense_edge(({f.half_length}, 0.1), margin={margin})", f)
    assert p.x == pytest.approx(-f.half_length + f.defense_depth + margin)
    assert 0 < p.y < 0.1


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
@pytest.mark.parametrize("margin", [0.0, 0.2])
def test_defense_edge_ball_at_the_side_lands_on_side_edge(f: FieldGeometry, margin: float) -> None:
    hl, w = f.half_length, f.defense_width / 2
    # A ball near our goal line, far out to the side: the ray leaves through the side edge.
    for sign in (1, -1):
        p = ev(f"defense_edge(({-hl + 0.3}, {sign * (f.half_width - 0.1)}), {margin})", f)
        assert p.y == pytest.approx(sign * (w + margin))
        assert -hl < p.x < -hl + f.defense_depth + margin


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
def test_defense_edge_special_points(f: FieldGeometry) -> None:
    front = Vec(-f.half_length + f.defense_depth, 0.0)
    assert ev("defense_edge(field.our_goal)", f) == front
    assert ev(f"defense_edge(({-f.half_length - 0.1}, 0))", f) == front
    behind = ev(f"defense_edge(({-f.half_length - 0.1}, -0.5))", f)
    assert behind == Vec(-f.half_length, -f.defense_width / 2)
    # Between goal and ball, on the edge, for a robot too.
    assert ev("defense_edge(ball) == defense_edge(ball.pos)", f) is True
    assert "shrinks the defence area" in err("defense_edge(ball, -5)").message


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(FIELDS),
    st.floats(-6, 6),
    st.floats(-4.5, 4.5),
    st.sampled_from([0.0, 0.1, 0.25]),
)
def test_defense_edge_is_on_the_grown_boundary_between_goal_and_point(
    f: FieldGeometry, x: float, y: float, margin: float
) -> None:
    g = f.our_goal
    p = Vec(x, y)
    if p.x <= g.x:
        return
    q = ev(f"defense_edge(({x!r}, {y!r}), {margin})", f)
    depth, half = f.defense_depth + margin, f.defense_width / 2 + margin
    on_front = abs(q.x - (g.x + depth)) < 1e-9 and abs(q.y) <= half + 1e-9
    on_side = abs(abs(q.y) - half) < 1e-9 and g.x <= q.x <= g.x + depth + 1e-9
    assert on_front or on_side
    u, v = p - g, q - g
    assert abs(u.x * v.y - u.y * v.x) <= 1e-9 * max(1.0, u.norm * v.norm)  # collinear
    assert u.x * v.x + u.y * v.y > 0  # same direction


def test_project_mirror_side() -> None:
    assert ev("project((1, 5), (0, 0), (4, 0))") == Vec(1, 0)
    assert ev("project((-3, 5), (0, 0), (4, 0))") == Vec(0, 0)
    assert ev("project((9, -1), (0, 0), (4, 0))") == Vec(4, 0)
    assert ev("project((1, 1), (2, 2), (2, 2))") == Vec(2, 2)
    assert close(ev("project((0, 2), (0, 0), (2, 2))"), Vec(1, 1))
    assert ev("mirror_y((1, 2))") == Vec(1, -2)
    assert ev("side((0, 0.1))") == "left"
    assert ev("side((0, -0.1))") == "right"
    assert ev("side((0, 0))") == "right"
    assert ev("side(ball)") == "left"


def test_field_functions_need_the_field() -> None:
    e = compile_expr("in_field((0, 0))", location=LOC, names=())
    with pytest.raises(EvalError) as info:
        e({})
    assert "field geometry" in info.value.message
    with pytest.raises(EvalError):
        e({"field": 3})


def test_field_functions_on_both_divisions_use_their_own_geometry() -> None:
    assert ev("defense_edge((0, 0))", DIVISION_B) == Vec(-3.5, 0.0)
    assert ev("defense_edge((0, 0))", DIVISION_A) == Vec(-4.2, 0.0)
    assert ev("field.our_goal", DIVISION_A) == Vec(-6.0, 0.0)
