"""The evaluator's fast paths give what the general closures give: values and error messages.

Some closures read their operands in line (dist(it, ball.pos), a name, a constant) or compute
two numbers themselves (+ - * / < ==, min/max of two values). Each expression here is
evaluated as written and with its operands wrapped in first([...]), a call that no fast path
recognises; both must give the same value, or fail with the same message.
"""

from __future__ import annotations

from typing import Any

import pytest
from rolecall.rules.errors import EvalError, Location
from rolecall.rules.expr import compile_expr
from rolecall.rules.expr.budget import Budget
from rolecall.rules.expr.scopes import BudgetScope
from rolecall.rules.geometry import Vec
from rolecall.rules.world import DIVISION_B, Ball, Robot, Team

LOC = Location("rules.yaml", 1, 1)
ROBOTS = [Robot(i, Vec(0.5 * i, -0.25 * i)) for i in range(4)]
BASE: dict[str, Any] = {
    "robots": ROBOTS,
    "ball": Ball(Vec(1.0, 2.0)),
    "g": Vec(-4.5, 0.0),
    "x": 1.5,
    "k": 3,
    "field": DIVISION_B,
    "s": "ab",
}


def _run(text: str, scope: dict[str, Any]) -> tuple[str, Any]:
    names = set(BASE) | set(scope)
    expr = compile_expr(text, location=LOC, names=names)
    try:
        return "value", expr(BudgetScope({**BASE, **scope}, Budget()))
    except EvalError as e:
        return "error", e.message


FAST_SLOW = [
    ("map(robots, to=dist(it, ball.pos))", "map(robots, to=dist(first([it]), first([ball.pos])))"),
    ("map(robots, to=dist(it, g))", "map(robots, to=dist(first([it]), first([g])))"),
    ("map(robots, to=dist(it, ball))", "map(robots, to=dist(first([it]), first([ball])))"),
    ("map(robots, to=0.5 * dist(it, g))", "map(robots, to=first([0.5]) * dist(it, g))"),
    ("0.5 * x", "first([0.5]) * first([x])"),
    ("x * 2", "first([x]) * first([2])"),
    ("x - 0.25", "first([x]) - first([0.25])"),
    ("0.4 - x", "first([0.4]) - first([x])"),
    ("x / 2", "first([x]) / first([2])"),
    ("2 / x", "first([2]) / first([x])"),
    ("k + 1", "first([k]) + first([1])"),
    ("4 + k", "first([4]) + first([k])"),
    ("x + 1.5", "first([x]) + first([1.5])"),
    ("robots + 1", "first([robots]) + first([1])"),
    ("s + 2", "first([s]) + first([2])"),
    ("[k, x]", "[first([k]), first([x])]"),
    ("max(0, x)", "max(first([0]), first([x]))"),
    ("min(x, 0.25)", "min(first([x]), first([0.25]))"),
    ("x < 2", "first([x]) < first([2])"),
    ("s == 'ab'", "first([s]) == first(['ab'])"),
    ("s in ['ab', 'c']", "first([s]) in first([['ab', 'c']])"),
    ("robots[1:]", "first([robots])[first([1]):]"),
    ("robots[2]", "first([robots])[first([2])]"),
    ("robots[k - 1]", "first([robots])[first([k - 1])]"),
    ("robots[x]", "first([robots])[first([x])]"),
]
SCOPES: list[dict[str, Any]] = [
    {},
    {"ball": Team("blue")},  # no pos
    {"ball": None},
    {"g": None},
    {"g": "text"},
    {"robots": [1, 2]},  # items that are not points
    {"robots": []},
    {"x": 0.0},  # division by zero
    {"x": 0},
    {"x": 1e308},  # overflow
    {"x": Vec(1.0, 2.0)},  # a Vec where a number is expected
    {"x": True},  # a bool is not a number
    {"x": "t"},
    {"k": 2**1023},  # beyond any float once added or multiplied
    {"s": None},
    {"s": 5},
]


@pytest.mark.parametrize(("fast", "slow"), FAST_SLOW, ids=[f for f, _ in FAST_SLOW])
def test_fast_paths_answer_as_the_general_closures(fast: str, slow: str) -> None:
    for scope in SCOPES:
        assert _run(fast, scope) == _run(slow, scope), scope


def test_a_missing_name_is_reported_the_same_way() -> None:
    cases = [
        ("map(robots, to=dist(it, ball.pos))", "ball"),
        ("map(robots, to=dist(it, g))", "g"),
        ("s == 'ab'", "s"),
        ("s in ['ab', 'c']", "s"),
        ("map(robots, to=s != 'x')", "s"),
    ]
    for text, missing in cases:
        expr = compile_expr(text, location=LOC, names=set(BASE))
        scope = {k: v for k, v in BASE.items() if k != missing}
        with pytest.raises(EvalError, match=f"'{missing}' has no value here"):
            expr(BudgetScope(scope, Budget()))


VALUES: list[Any] = [1.5, -2.0, 0.0, -0.0, 3, 0, -7, 2**60, 2**1023, 1e308, -1e308, 5e-324]
VALUES += [True, None, "ab", Vec(1.0, -2.0), [1, 2]]


@pytest.mark.parametrize("symbol", ["+", "-", "*", "/", "<", "<=", ">", ">=", "==", "!="])
def test_operators_answer_as_the_operator_functions(symbol: str) -> None:
    """The closures' number fast paths against rules.expr.operators itself, on edge values."""
    from rolecall.rules.expr import operators

    binops = {s: f for s, f in operators.BINOPS.values()}
    cmps = {s: f for s, f in operators.CMPOPS.values()}
    expr = compile_expr(f"a {symbol} b", location=LOC, names={"a", "b"})
    for a in VALUES:
        for b in VALUES:
            try:
                if symbol in binops:
                    want: tuple[str, Any] = ("value", binops[symbol](a, b))
                else:
                    want = ("value", cmps[symbol](a, b, Budget(), LOC))
            except operators.FunctionError as e:
                want = ("error", e.message)
            except ZeroDivisionError:
                want = ("error", "division by zero")
            except ArithmeticError:
                want = ("error", "the result is too large")
            try:
                got: tuple[str, Any] = ("value", expr(BudgetScope({"a": a, "b": b}, Budget())))
            except EvalError as e:
                got = ("error", e.message)
            if want[0] == "value" and got[0] == "value":
                assert type(got[1]) is type(want[1]) and repr(got[1]) == repr(want[1]), (a, b)
            else:
                assert got == want, (a, b)


class _OtherBudget(Budget):
    """A budget of another type: every closure takes its general way with it."""


def _steps(text: str, scope: dict[str, Any], budget: Budget) -> int:
    names = set(BASE) | set(scope)
    start = budget.left
    compile_expr(text, location=LOC, names=names)(BudgetScope({**BASE, **scope}, budget))
    return start - budget.left


@pytest.mark.parametrize("to", ["dist(it, ball.pos)", "dist(it, g)", "dist(it, ball)"])
@pytest.mark.parametrize("n", [1, 4, 40])
def test_a_map_of_distances_pays_and_gives_what_the_general_closures_do(to: str, n: int) -> None:
    # A map of distances to one point has a closure of its own; with a budget of another type
    # it takes the general way (each item's to= evaluated and paid on its own).
    scope = {"robots": [Robot(i % 16, Vec(0.1 * i, 0.2)) for i in range(n)]}
    text = f"map(robots, to={to})"
    assert _steps(text, scope, Budget()) == _steps(text, scope, _OtherBudget()) > 0
    general = compile_expr(text, location=LOC, names=set(BASE))(
        BudgetScope({**BASE, **scope}, _OtherBudget())
    )
    assert _run(text, scope) == ("value", general)
