"""Tests for the rule expression language (rules.expr)."""

from __future__ import annotations

import math
import operator
from collections.abc import Iterator, Mapping
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rolecall.rules.errors import EvalError, Location, RuleError
from rolecall.rules.expr import MAX_TEXT, Expr, compile_expr, is_constant
from rolecall.rules.expr.budget import (
    WORK_LIMIT,
    Budget,
    WorkLimitError,
    char_steps,
    copy_steps,
    sort_steps,
)
from rolecall.rules.geometry import Vec
from rolecall.rules.world import DIVISION_B, Ball, Robot, Team, World

LOC = Location("rules.yaml", 5, 9)


def make_world() -> World:
    us = Team("yellow", 0, tuple(Robot(i, Vec(-1.0 * i, 0.5 * i)) for i in range(6)))
    them = Team(
        "blue", 1, (Robot(1, Vec(3.0, 0.0)), Robot(2, Vec(1.0, 1.0)), Robot(3, Vec(2.0, -2.0)))
    )
    return World(field=DIVISION_B, us=us, them=them, ball=Ball(Vec(1.0, 2.0)))


def world_scope(world: World | None = None) -> dict[str, Any]:
    w = world or make_world()
    return {
        "field": w.field,
        "us": w.us,
        "them": w.them,
        "ball": w.ball,
        "referee": w.referee,
        "placement": w.placement,
    }


SCOPE = world_scope()
NAMES = frozenset([*SCOPE, "xs", "n", "s"])


def comp(text: str, names: frozenset[str] | set[str] = NAMES) -> Expr:
    return compile_expr(text, location=LOC, names=names)


def ev(text: str, **extra: Any) -> Any:
    scope = {**SCOPE, "xs": [3, 1, 2], "n": 4, "s": "hello", **extra}
    return comp(text, NAMES | set(extra))(scope)


def compile_error(text: str, names: frozenset[str] | set[str] = NAMES) -> RuleError:
    with pytest.raises(RuleError) as info:
        comp(text, names)
    assert not isinstance(info.value, EvalError)
    return info.value


def eval_error(text: str, **extra: Any) -> EvalError:
    with pytest.raises(EvalError) as info:
        ev(text, **extra)
    return info.value


def col(offset: int) -> Location:
    """Location of the 0-based character ``offset`` on the expression's first line."""
    return Location(LOC.file, LOC.line, LOC.column + offset)


# --- values and arithmetic --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("1 + 2 * 3", 7),
        ("(1 + 2) * 3", 9),
        ("2 ** 3 ** 2", 512),
        ("-2 ** 2", -4),
        ("7 // 2", 3),
        ("-7 // 2", -4),
        ("7 % 3", 1),
        ("-7 % 3", 2),
        ("7 / 2", 3.5),
        ("1 - 2 - 3", -4),
        ("2 * 3 + 4 * 5", 26),
        ("+3", 3),
        ("1.5e3", 1500.0),
        ("true", True),
        ("false", False),
        ("none", None),
        ("True", True),
        ("None", None),
        ("'it''s'", "its"),
        ("\"a\" + 'b'", "ab"),
        ("[1, 2] + [3]", [1, 2, 3]),
        ("[]", []),
        ("1 if true else 2", 1),
        ("1 if 0 else 2", 2),
        ("not 0", True),
        ("not [1]", False),
    ],
)
def test_arithmetic_and_literals(text: str, expected: Any) -> None:
    result = ev(text)
    assert result == expected
    assert type(result) is type(expected)


def test_vector_semantics() -> None:
    assert ev("(1, 2)") == Vec(1.0, 2.0)
    assert type(ev("(1, 2)")) is Vec
    assert ev("(1, 2) + (3, 4)") == Vec(4, 6)
    assert ev("(1, 2) - (3, 5)") == Vec(-2, -3)
    assert ev("(1, 2) * 2") == Vec(2, 4)
    assert ev("2 * (1, 2)") == Vec(2, 4)
    assert ev("(1, 2) / 2") == Vec(0.5, 1)
    assert ev("-(1, 2)") == Vec(-1, -2)
    assert ev("+(1, 2)") == Vec(1, 2)
    assert ev("(ball.pos + field.our_goal) / 2") == Vec((1 - 4.5) / 2, 1.0)
    assert ev("(1, 2).x + (1, 2).y") == 3.0
    assert ev("(1, 2)[0]") == 1.0
    assert ev("(1, 2)[-1]") == 2.0
    assert ev("(n, n * 2)") == Vec(4, 8)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("(1, 2) + 1", "cannot add Vec and number"),
        ("1 + (1, 2)", "cannot add number and Vec"),
        ("'a' + 1", "cannot add string and number"),
        ("true + 1", "cannot add bool and number"),
        ("(1, 2) - 1", "cannot subtract number from Vec"),
        ("'ab' * 2", "expected a number or vector before '*', got string 'ab'"),
        ("2 * 'ab'", "expected a number or vector after '*', got string 'ab'"),
        ("[1] * 2", "expected a number or vector before '*', got list of 1 item"),
        ("(1, 2) * (1, 2)", "for two vectors use dot(a, b) or cross(a, b)"),
        ("2 / (1, 2)", "expected a number after '/', got Vec(1, 2)"),
        ("(1, 2) // 2", "expected a number before '//', got Vec(1, 2)"),
        ("-'a'", "expected a number or vector after '-', got string 'a'"),
        ("(1, 'a')", "a point (x, y) needs a number for y, got string 'a'"),
        ("(1, 2) < (3, 4)", "cannot compare Vec and Vec with '<'"),
        ("1 < 'a'", "cannot compare number and string with '<'"),
        ("1 in 3", "'in' needs a list or string on the right, got number 3"),
        ("1 in 'abc'", "'in' a string needs a string on the left, got number 1"),
        ("(1, 2) and true", "expected a condition (true/false), got Vec(1, 2)"),
        ("1 if (0, 0) else 2", "expected a condition (true/false), got Vec(0, 0)"),
        ("not (0, 0)", "expected a condition (true/false), got Vec(0, 0)"),
    ],
)
def test_type_errors(text: str, message: str) -> None:
    err = eval_error(text)
    assert message in err.message
    assert err.location is not None


def test_bool_is_not_a_number() -> None:
    assert ev("true == 1") is False
    assert ev("false != 0") is True
    assert ev("1 == 1.0") is True
    assert ev("1 in [true]") is False
    assert ev("true in [1, true]") is True


def test_chained_comparisons() -> None:
    assert ev("1 < 2 < 3") is True
    assert ev("1 < 3 < 2") is False
    assert ev("3 > 2 >= 2 == 2 != 1") is True
    assert ev("0 <= ball.pos.x <= 4.5") is True
    assert ev("'a' < 'b'") is True
    assert ev("2 in [1, 2] and 3 not in [1, 2]") is True
    assert ev("'ell' in s") is True
    assert ev("(1, 2) == (1, 2)") is True
    assert ev("(1, 2) != (1, 3)") is True
    assert ev("none == none") is True


def test_chained_comparison_evaluates_each_operand_once_and_short_circuits() -> None:
    # The third operand would fail; the chain stops at the first false link.
    assert ev("2 < 1 < 1 / 0") is False
    assert ev("1 < 2 < 3 < 2 < 1 / 0") is False


def test_boolean_operators_short_circuit_and_return_bools() -> None:
    assert ev("false and 1 / 0 > 0") is False
    assert ev("true or unit((0, 0)) == (1, 0)") is True
    assert ev("1 and 2") is True
    assert ev("0 or []") is False
    assert ev("[] or 's'") is True
    assert ev("true and false or true") is True
    assert ev("not true or true") is True
    assert ev("1 if true else 1 / 0") == 1
    assert ev("1 / 0 if false else 2") == 2


def test_referee_condition() -> None:
    text = "referee == 'direct_free_them' and ball.pos.x < 0"
    e = comp(text)
    assert e.names == {"referee", "ball"}
    assert e({**SCOPE, "referee": "direct_free_them", "ball": Ball(Vec(-1, 0))}) is True
    assert e({**SCOPE, "referee": "direct_free_them", "ball": Ball(Vec(1, 0))}) is False
    assert e({**SCOPE, "referee": "stop", "ball": Ball(Vec(-1, 0))}) is False


# --- indexing, slicing, attributes ------------------------------------------------------------


def test_indexing_and_slicing() -> None:
    assert ev("xs[0]") == 3
    assert ev("xs[-1]") == 2
    assert ev("xs[1.0]") == 1
    assert ev("xs[1:]") == [1, 2]
    assert ev("xs[:-1]") == [3, 1]
    assert ev("xs[::-1]") == [2, 1, 3]
    assert ev("xs[::2]") == [3, 2]
    assert ev("xs[5:10]") == []
    assert ev("xs[n - 3:n]") == [1, 2]
    assert ev("them.robots[0].id") == 1
    assert ev("them.robots[1:][0].pos") == Vec(1.0, 1.0)
    assert ev("field.our_goal_posts[1].y") == 0.5
    assert ev("us.all_robots[-1].id") == 5


@pytest.mark.parametrize(
    ("text", "message", "offset"),
    [
        ("xs[3]", "index 3 is out of range for a list of 3 items", 3),
        ("xs[-4]", "index -4 is out of range for a list of 3 items", 3),
        ("(1, 2)[2]", "index 2 is out of range for a Vec (use 0 or 1)", 7),
        ("xs[0.5]", "index must be a whole number, got number 0.5", 3),
        ("xs[true]", "index must be a whole number, got true", 3),
        ("n[0]", "cannot index number 4 (only lists and Vecs have items)", 0),
        ("s[0]", "cannot index string 'hello' (only lists and Vecs have items)", 0),
        ("xs[::0]", "the slice step cannot be zero", 5),
        ("xs[0.5:]", "a slice bound must be a whole number, got number 0.5", 3),
        ("(1, 2)[0:1]", "cannot slice Vec(1, 2) (only lists can be sliced)", 0),
    ],
)
def test_index_errors(text: str, message: str, offset: int) -> None:
    err = eval_error(text)
    assert err.message == message
    assert err.location == col(offset)


def test_attributes() -> None:
    assert ev("ball.pos") == Vec(1.0, 2.0)
    assert ev("ball.pos.x") == 1.0
    assert ev("field.half_length") == 4.5
    assert ev("field.their_goal") == Vec(4.5, 0.0)
    assert ev("us.keeper.id") == 0
    assert ev("them.keeper.pos") == Vec(3.0, 0.0)
    assert ev("len(us.field_players)") == 5
    assert ev("us.count") == 6
    assert ev("us.robots[2].available") is True


def test_unknown_attribute_is_a_runtime_error_listing_what_exists() -> None:
    err = eval_error("us.robots[0].posx")
    assert err.message == (
        "Robot has no attribute 'posx' (has: available, id, orientation, pos, vel)"
    )
    assert err.location == col(13)  # at 'posx'
    assert eval_error("ball.pos.z").message == "Vec has no attribute 'z' (has: x, y)"
    assert "string has no attribute 'upper'" in eval_error("s.upper").message
    assert "list has no attribute 'count'" in eval_error("xs.count").message
    assert "none has no attribute 'x'" in eval_error("placement.x").message


def test_team_methods_are_not_reachable() -> None:
    # Team.robot() and mirrored() exist in Python but are not in EXPR_ATTRS.
    assert "has no attribute 'robot'" in eval_error("us.robot").message
    assert "has no attribute 'mirrored'" in eval_error("ball.mirrored").message
    assert "has no attribute 'contains'" in eval_error("field.contains").message


# --- special forms ----------------------------------------------------------------------------


def test_special_forms_bind_it() -> None:
    assert ev("map(xs, to=it * 10)") == [30, 10, 20]
    assert ev("filter(xs, where=it > 1)") == [3, 2]
    assert ev("sorted(xs, by=-it)") == [3, 2, 1]
    assert ev("min(them.robots, by=dist(it, ball)).id") == 2
    assert ev("max(them.robots, by=it.pos.x).id") == 1
    assert ev("count(them.robots, where=it.pos.x > 1.5)") == 2
    assert ev("map(sorted(them.robots, by=dist(it, field.our_goal))[:2], to=it.id)") == [2, 3]


def test_nested_special_forms_shadow_it() -> None:
    assert ev("map([1, 2], to=map([10, 20], to=it))") == [[10, 20], [10, 20]]
    assert ev("map([1, 2], to=count([1, 2, 3], where=it > 1))") == [2, 2]
    assert ev("map([1, 2], to=[it, count([5, 6, 7], where=it > 5), it])") == [[1, 2, 1], [2, 2, 2]]
    assert ev("filter(us.robots, where=any(them.robots, where=dist(it, ball) < 1.5))") != []


def test_it_outside_special_forms_is_unknown() -> None:
    err = compile_error("it + 1")
    # The message says what the docs say: for_each tasks, a rank's by:, the special forms.
    assert err.message == (
        "'it' is only defined where there is an item: in a for_each task's at:, when: and "
        "key:, in a rank's by:, and inside by=, where= and to= arguments"
    )
    assert err.location == col(0)
    err = compile_error("sorted(xs, reverse=it)")
    assert "'it' is only defined where there is an item" in err.message


def test_it_bound_by_the_loader_is_a_free_name() -> None:
    e = compile_expr("it.pos + map([1], to=it)[0] * (1, 0)", location=LOC, names={"it"})
    assert e.names == {"it"}
    assert e({"it": Robot(3, Vec(1, 1))}) == Vec(2.0, 1.0)
    inner_only = comp("map(xs, to=it + n)")
    assert inner_only.names == {"xs", "n"}


def test_special_form_sees_outer_scope() -> None:
    assert ev("map(xs, to=it + n)") == [7, 5, 6]


# --- names, constants, scope ------------------------------------------------------------------


def test_free_names_exclude_functions_and_constants() -> None:
    e = comp("toward(ball.pos, field.our_goal, 0.6) if true else none")
    assert e.names == {"ball", "field"}
    assert comp("in_field(ball.pos)").names == {"ball", "field"}
    assert comp("len(xs) + n").names == {"xs", "n"}


def test_constant_folding() -> None:
    e = comp("rad(90) * 2 + (1, 2).x")
    assert is_constant(e)
    assert e.constant
    assert e.value == pytest.approx(math.pi + 1)
    assert e({}) == pytest.approx(math.pi + 1)
    assert not is_constant(comp("n + 1"))
    assert not is_constant(comp("[1, 2]"))
    # A constant expression that fails still fails at run time, with its location.
    e = comp("1 + 1 / 0")
    assert not e.constant
    with pytest.raises(EvalError):
        e({})


def test_missing_name_in_scope_is_an_eval_error() -> None:
    e = comp("n + 1")
    with pytest.raises(EvalError) as info:
        e({})
    assert info.value.message == "'n' has no value here"
    assert info.value.location == col(0)


def test_lazy_scope_is_only_read_by_name() -> None:
    class Lazy(Mapping[str, Any]):
        def __init__(self) -> None:
            self.reads: list[str] = []

        def __getitem__(self, key: str) -> Any:
            self.reads.append(key)
            return {"n": 2, "xs": [1, 2]}[key]

        def __iter__(self) -> Iterator[str]:
            raise AssertionError("must not iterate the scope")

        def __len__(self) -> int:
            raise AssertionError("must not take the scope's length")

    scope = Lazy()
    assert comp("false and n > 0 or map(xs, to=it + n)")(scope) is True
    assert scope.reads == ["xs", "n", "n"]


def test_unexpected_exceptions_become_eval_errors() -> None:
    class Broken(Mapping[str, Any]):
        def __getitem__(self, key: str) -> Any:
            raise ValueError("boom")

        def __iter__(self) -> Iterator[str]:
            return iter(())

        def __len__(self) -> int:
            return 0

    with pytest.raises(EvalError) as info:
        comp("n + 1")(Broken())
    assert "boom" in info.value.message
    assert info.value.location == LOC


def test_rule_error_from_lazy_definition_becomes_eval_error() -> None:
    class Failing(Mapping[str, Any]):
        def __getitem__(self, key: str) -> Any:
            raise RuleError("bad definition", Location("rules.yaml", 2, 3))

        def __iter__(self) -> Iterator[str]:
            return iter(())

        def __len__(self) -> int:
            return 0

    with pytest.raises(EvalError) as info:
        comp("n")(Failing())
    assert info.value.message == "bad definition"
    assert info.value.location == Location("rules.yaml", 2, 3)


# --- compile errors ---------------------------------------------------------------------------


def test_unknown_name_suggests_the_close_one() -> None:
    err = compile_error("toward(balll.pos, field.our_goal, 0.6)")
    assert err.message == "unknown name 'balll' (did you mean 'ball'?)"
    assert err.location == Location("rules.yaml", 5, 16)
    assert str(err) == "rules.yaml:5:16: unknown name 'balll' (did you mean 'ball'?)"


def test_unknown_name_lists_known_names_when_short() -> None:
    err = compile_error("zzz + 1", {"ball", "us"})
    assert err.message == "unknown name 'zzz' (known: ball, us)"


def test_unknown_function_suggests() -> None:
    err = compile_error("1 + towards(ball, ball, 1)")
    assert err.message == "unknown function 'towards' (did you mean 'toward'?)"
    assert err.location == col(4)
    assert compile_error("open('x')").message == "unknown function 'open'"


def test_function_used_as_value_and_value_used_as_function() -> None:
    assert "'len' is a function; call it like len(list)" in compile_error("len + 1").message
    assert compile_error("ball(1)").message == "'ball' is not a function"


def test_keyword_errors() -> None:
    err = compile_error("round(1.234, digit=2)")
    assert err.message == "round() has no keyword argument 'digit' (did you mean 'digits'?)"
    assert err.location == col(13)
    err = compile_error("norm((1, 2), by=it)")
    assert err.message == "norm() has no keyword argument 'by' (takes: v)"
    err = compile_error("vec(1, 2, z=3)")
    assert err.message == "vec() has no keyword argument 'z' (takes: x, y)"
    assert ev("vec(y=2, x=1)") == Vec(1, 2)
    err = compile_error("sorted(xs, key=it)")
    assert err.message == "sorted() has no keyword argument 'key' (takes: list, by, reverse)"
    err = compile_error("round(1, 2, digits=3)")
    assert err.message == "round() got 'digits' twice"
    err = compile_error("round(1, digits=2, digits=3)")
    assert err.message == "round() got 'digits' twice"


def test_argument_count_errors() -> None:
    err = compile_error("clamp(1, 2)")
    assert err.message == "clamp() needs 'hi': clamp(x, lo, hi)"
    assert err.location == col(0)
    err = compile_error("vec(1, 2, 3)")
    assert err.message == "vec() takes 2 positional arguments, got 3: vec(x, y)"
    assert err.location == col(10)
    assert compile_error("min()").message.startswith("min() needs at least one value")
    assert (
        compile_error("map(xs)").message
        == "map() needs the keyword argument to=...: map(list, to=expr)"
    )
    # Special forms are keyword-only.
    assert "takes 1 positional argument, got 2" in compile_error("filter(xs, it > 1)").message


def test_syntax_error_location() -> None:
    err = compile_error("ball.pos.x <")
    assert err.message.startswith("syntax error")
    assert err.location is not None and err.location.line == 5
    err = compile_error("a b")
    assert err.message == "syntax error: invalid syntax"
    assert err.location == col(2)
    assert compile_error("").message == "expected an expression, got nothing"
    assert ":=" not in compile_error("x = 1").message


@pytest.mark.parametrize(
    ("text", "offset", "message"),
    [
        ("referee = 'stop'", 8, "'=' cannot be used in an expression; did you mean '=='"),
        ("n == 1 or ball.pos.x = 0", 21, "did you mean '=='"),
        ("(n = 1)", 3, "did you mean '=='"),
        ("n => 1", 2, "'=>' is not an operator; did you mean '>='?"),
        ("n =< 1", 2, "'=<' is not an operator; did you mean '<='?"),
    ],
)
def test_equals_for_comparison_says_what_was_meant(text: str, offset: int, message: str) -> None:
    err = compile_error(text)
    assert message in err.message and err.location == col(offset)


def test_keyword_arguments_are_not_mistaken_for_comparisons() -> None:
    assert ev("min(xs, by = it)") == 1
    assert "did you mean '=='" in compile_error("min(xs, by=it) = 1").message


def test_an_unclosed_quote_points_at_the_file_line_not_the_expression_line() -> None:
    # The parser said "unterminated string literal (detected at line 2)": line 2 of the
    # expression, when the coach's file has it at line 6.
    err = compile_error("min(n,\n    'abc)")
    assert err.location == Location("rules.yaml", 6, 5)
    assert "never closed" in err.message and "detected at line" not in err.message
    err = compile_error("[n, (n]")
    assert "does not match" in err.message and "line" not in err.message.split("'('")[-1]
    err = compile_error("(n,\n n]")
    assert "on line 5" in err.message, err.message  # the file's line, not the expression's


def test_multiline_expression_locations() -> None:
    # Later lines of an expression carry absolute columns (the loader folds YAML indentation).
    text = "min(\n  balll.pos.x,\n  1)"
    err = compile_error(text)
    assert err.location == Location("rules.yaml", 6, 3)
    err = eval_error("[1,\n 2][\n  5]")
    assert err.location == Location("rules.yaml", 7, 3)
    err = eval_error("(1 +\n   1 / 0)")
    assert err.location == Location("rules.yaml", 6, 6)


def test_location_counts_characters_not_bytes() -> None:
    err = compile_error("'é€' + balll")
    assert err.location == col(7)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("lambda: 1", "lambda is not allowed"),
        ("[x for x in xs]", "comprehensions are not allowed"),
        ("{x for x in xs}", "comprehensions are not allowed"),
        ("(x for x in xs)", "comprehensions are not allowed"),
        ("{1: 2}", "dictionaries"),
        ("{1, 2}", "sets"),
        ("(n := 3)", "':=' is not allowed"),
        ("[*xs]", "'*' unpacking is not allowed"),
        ("max(*xs)", "'*' unpacking is not allowed"),
        ("max(**xs)", "'**' unpacking is not allowed"),
        ("f'{n}'", "f-strings are not allowed"),
        ("1 | 2", "'|' is not supported (use 'or')"),
        ("1 & 2", "'&' is not supported (use 'and')"),
        ("~1", "'~' is not supported"),
        ("n is none", "'is' is not supported (use '==')"),
        ("n is not none", "'is not' is not supported (use '!=')"),
        ("1j", "complex numbers are not supported"),
        ("b'x'", "bytes literals are not supported"),
        ("(1, 2, 3)", "a tuple of 3 is not allowed"),
        ("()", "a tuple of 0 is not allowed"),
        ("ball.pos.norm()", "only library functions can be called"),
        ("import os", "'import' statements are not allowed"),
        ("__import__('os')", "names starting with '_' are not allowed"),
        ("_private", "names starting with '_' are not allowed"),
        ("ball._secret", "attributes starting with '_' are not allowed"),
        ("ball.__class__", "attributes starting with '_' are not allowed"),
        ("().__class__", "attributes starting with '_' are not allowed"),
        ("ball.pos.__class__.__bases__", "attributes starting with '_' are not allowed"),
        ("xs['__class__']", "names starting with '_' are not allowed"),
        ("xs['a']", "expected a number as index"),
        ("open('/etc/passwd')", "unknown function 'open'"),
        ("eval('1')", "unknown function 'eval'"),
        ("getattr(ball, 'pos')", "unknown function 'getattr'"),
        ("...", "ellipsis literals are not supported"),
    ],
)
def test_disallowed_syntax(text: str, message: str) -> None:
    err = compile_error(text)
    assert message in err.message
    assert err.location is not None


def test_disallowed_token_locations() -> None:
    assert compile_error("n + ball.__class__").location == col(9)
    assert compile_error("n + (lambda: 1)").location == col(5)
    assert compile_error("1 + 2 | 3").location == col(6)


def test_attribute_on_string_is_rejected() -> None:
    err = eval_error("'abc'.join")
    assert "string has no attribute 'join'" in err.message


def test_text_and_depth_caps() -> None:
    err = compile_error("1" + " + 1" * (MAX_TEXT // 4))
    assert "too long" in err.message
    err = compile_error("[" * 101 + "]" * 101)
    assert "nests too deeply" in err.message
    assert ev("[" * 50 + "]" * 50) == ev("[" * 50 + "]" * 50)
    assert "nests too deeply" in compile_error("-" * 150 + "1").message
    # Deep nesting the Python parser itself refuses is still a clean RuleError.
    compile_error("(" * 300 + "1" + ")" * 300)


# --- runtime errors ---------------------------------------------------------------------------


def test_division_by_zero_points_at_the_operator() -> None:
    err = eval_error("ball.pos.x + n / (n - 4)")
    assert err.message == "division by zero"
    assert err.location == col(15)
    assert str(err) == "rules.yaml:5:24: division by zero"
    assert eval_error("n // 0").location == col(2)
    assert eval_error("n % 0").message == "modulo by zero"
    assert eval_error("(1, 2) / 0").message == "division by zero"
    assert eval_error("1.5 % 0.0").message == "modulo by zero"


def test_power_caps() -> None:
    assert ev("2 ** 64") == 2**64
    assert ev("2 ** -2") == 0.25
    assert ev("(-8) ** 2") == 64
    err = eval_error("2 ** 65")
    assert err.message == "the exponent must be between -64 and 64, got 65"
    assert err.location == col(2)
    assert "exponent" in eval_error("n ** (n * 100)").message
    assert "too large" in eval_error("(10 ** 64) ** 64 ** 1 * 10 ** 64").message
    assert "not a finite number" in eval_error("10.0 ** 64 ** 1 * 1e300").message
    assert "not a finite number" in eval_error("1e300 * 1e300").message
    assert "negative power" in eval_error("0 ** -1").message
    assert "fractional power" in eval_error("(-8) ** 0.5").message
    assert (
        "exponent" in eval_error("2 ** 'a'").message
        or "expected a number" in eval_error("2 ** 'a'").message
    )


def test_overflow_of_huge_ints_is_an_eval_error() -> None:
    err = eval_error("(2 ** 64) ** 16 * 2 ** 64 / 1")
    assert "too large" in err.message


def test_list_and_string_caps() -> None:
    assert len(ev("range(1000) + range(1000)")) == 2000
    big = " + ".join(["range(1000)"] * 11)
    err = eval_error(big)
    assert "more than 10,000 items" in err.message
    assert len(ev("s + s", s="x" * 5000)) == 10_000
    err = eval_error("s + s + 'x'", s="x" * 5000)
    assert err.message == "the string would be longer than 10,000 characters"
    assert err.location == col(6)


def test_work_budget_stops_runaway_special_forms() -> None:
    err = eval_error("map(range(1000), to=map(range(1000), to=it))")
    assert "steps of work this frame" in err.message and isinstance(err, WorkLimitError)
    err = eval_error("map(range(1000), to=map(range(it), to=it))")
    assert "steps of work this frame" in err.message
    # A single pass over a big list is fine.
    assert len(ev("map(range(1000), to=it * 2)")) == 1000


def test_unit_of_zero_vector_is_located_at_the_argument() -> None:
    err = eval_error("n + norm(unit(ball.pos - ball.pos))")
    assert err.message == "unit(): the zero vector has no direction"
    assert err.location == col(14)


def test_error_inside_special_form_keeps_its_own_location() -> None:
    err = eval_error("map(xs, to=1 / (it - 1))")
    assert err.message == "division by zero"
    assert err.location == col(13)


def test_error_has_no_other_exception_type() -> None:
    for text in ["sqrt(-1)", "xs[10]", "unit((0,0))", "nearest([], ball)", "ball.q", "1/0"]:
        with pytest.raises(EvalError):
            ev(text)


def test_eval_error_context() -> None:
    err = eval_error("1 / 0").with_context("situation 'kickoff', task 2")
    assert str(err) == "rules.yaml:5:11: division by zero (in situation 'kickoff', task 2)"


# --- property: arithmetic agrees with Python ----------------------------------------------------

_OPS = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "/": operator.truediv,
    "//": operator.floordiv,
    "%": operator.mod,
    "**": operator.pow,
}

numbers = st.one_of(
    st.integers(min_value=-1000, max_value=1000),
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False),
)


def trees(depth: int = 3) -> st.SearchStrategy[Any]:
    return st.recursive(
        numbers,
        lambda children: st.one_of(
            st.tuples(st.sampled_from(sorted(_OPS)), children, children),
            st.tuples(st.just("neg"), children),
        ),
        max_leaves=8,
    )


class Invalid(Exception):
    pass


def render(tree: Any) -> str:
    if isinstance(tree, tuple):
        if tree[0] == "neg":
            return f"(-{render(tree[1])})"
        return f"({render(tree[1])} {tree[0]} {render(tree[2])})"
    return f"({tree!r})"


def reference(tree: Any) -> Any:
    """Python's own result, or Invalid where the language must refuse."""
    if not isinstance(tree, tuple):
        return tree
    if tree[0] == "neg":
        return -reference(tree[1])
    a, b = reference(tree[1]), reference(tree[2])
    if tree[0] == "**" and not -64 <= b <= 64:
        raise Invalid
    try:
        r = _OPS[tree[0]](a, b)
    except (ZeroDivisionError, OverflowError) as e:
        raise Invalid from e
    if isinstance(r, complex) or (isinstance(r, float) and not math.isfinite(r)):
        raise Invalid
    if isinstance(r, int) and abs(r) > 2**1024:
        raise Invalid
    return r


@settings(max_examples=400, deadline=None)
@given(trees())
def test_arithmetic_agrees_with_python(tree: Any) -> None:
    text = render(tree)
    try:
        expected = reference(tree)
    except Invalid:
        with pytest.raises(EvalError):
            comp(text)({})
        return
    result = comp(text)({})
    assert result == expected
    assert type(result) is type(expected)


# --- the work budget: every kind of work is paid for ------------------------------------------

BIG = list(range(10_000))


def spent(text: str, **extra: Any) -> int:
    """Steps one evaluation spends from a budget of its own (beyond the expression's size)."""
    budget = Budget()
    scope = {**SCOPE, "xs": [3, 1, 2], "n": 4, "s": "hello", **extra}
    from rolecall.rules.expr.scopes import BudgetScope

    comp(text, NAMES | set(extra))(BudgetScope(scope, budget))
    return budget.used


@pytest.mark.parametrize(
    ("text", "at_least"),
    [
        ("len(sorted(big))", sort_steps(10_000)),  # a sort: n log n
        ("s + s", char_steps(10_000)),  # a string built: its characters
        ("half + half", copy_steps(10_000)),  # a list built: its items
        ("big[::-1]", copy_steps(10_000)),  # a slice: its items
        ("-1 in big", 10_000),  # a search: the items visited
        ("'x' in s", char_steps(5000)),  # a search in text
        ("nested == copy", 100 * 1000),  # lists compared item by item, however nested
        ("sum(big)", 10_000),  # a call visiting its list
        ("count(big, where=it > 0)", 10_000 * 3),  # each item: its sub-expression, binding it
        ("nearest(robots, ball)", 3 * 1000),  # a distance per item
    ],
)
def test_every_kind_of_work_is_paid_for(text: str, at_least: int) -> None:
    row = list(range(1000))
    nested = [row] * 100  # 100,000 items behind a hundred references
    copy = [list(row) for _ in range(100)]
    robots = list(make_world().us.robots) * 167
    used = spent(
        text, big=BIG, half=BIG[:5000], s="x" * 5000, nested=nested, copy=copy, robots=robots
    )
    assert used >= at_least > 0


def test_hundreds_of_sorts_in_one_expression_hit_the_budget() -> None:
    """sorted() called hundreds of times escaped the old budget (2 s); now it is a located error."""
    err = eval_error("sum(map(range(300), to=len(sorted(big))))", big=BIG)
    assert isinstance(err, WorkLimitError)
    assert f"did more than {WORK_LIMIT:,} steps of work this frame" in err.message
    assert err.location is not None and err.location.line == LOC.line


def test_long_strings_cannot_take_the_memory() -> None:
    """map(l, to=s + 'a') over 10,000-character strings took 1 GB; now a few MB at most."""
    err = eval_error("map(big, to=s + 'a')", big=BIG, s="x" * 9_999)
    assert isinstance(err, WorkLimitError)
    assert err.location == col(14)  # the '+' that builds the strings


def test_list_equality_pays_for_shared_nested_lists() -> None:
    row = list(range(1000))
    err = eval_error("map(range(1000), to=a == b)", a=[row] * 1000, b=[list(row)] * 1000)
    assert isinstance(err, WorkLimitError)


def test_equality_and_membership_keep_bools_apart_from_numbers() -> None:
    assert ev("[1, 2] == [1, 2]") is True
    assert ev("[1] == [true]") is False
    assert ev("true in [1]") is False
    assert ev("[1] in [[1], [2]]") is True
    assert ev("[1] in [1, 2]") is False
    assert ev("1 in [[1]]") is False


def test_one_budget_is_shared_by_every_expression_of_a_scope() -> None:
    from rolecall.rules.expr.scopes import BudgetScope

    budget = Budget(40_000)
    scope = BudgetScope({**SCOPE, "big": BIG}, budget)
    e = comp("len(sorted(big))", NAMES | {"big"})
    e(scope)  # about 29,000 steps: the sort and the sorted list
    with pytest.raises(WorkLimitError):
        e(scope)
    assert budget.exhausted


def test_constant_folding_is_bounded_too() -> None:
    """A constant too costly to fold at load is computed (and paid for) at run time."""
    fold = Budget(100)
    e = compile_expr("len(range(1000) + range(1000))", location=LOC, names=NAMES, fold_budget=fold)
    assert not is_constant(e) and fold.exhausted
    assert e({}) == 2000
    assert is_constant(comp("len(range(1000) + range(1000))"))


def test_a_budget_error_names_what_ran_and_where() -> None:
    budget = Budget(10)
    budget.owner, budget.where = "definition 'threats' (line 71)", Location("r.yaml", 71, 3)
    with pytest.raises(WorkLimitError) as info:
        budget.spend(11)
    err = info.value
    assert str(err).startswith(
        "r.yaml:71:3: definition 'threats' (line 71) did more than 10 steps of work this frame"
    )


def test_out_of_memory_carries_a_message(monkeypatch: pytest.MonkeyPatch) -> None:
    from rolecall.rules.expr import library

    def hungry(x: Any) -> Any:
        raise MemoryError

    f = library.FUNCTIONS["abs"]
    monkeypatch.setitem(
        library.FUNCTIONS, "abs", library.Function(f.name, f.signature, f.summary, hungry, f.params)
    )
    err = eval_error("abs(n)")
    assert err.message and "memory" in err.message
