"""The operators of rule expressions: arithmetic, comparisons, membership and indexing.

Each takes plain values and returns a value or raises :class:`rules.expr.library.FunctionError`
(which the compiler locates at the operator). Results are checked: no NaN or infinity, no
integer beyond any float, no list or string beyond the library's caps.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Callable
from typing import Any

from ..errors import Location
from ..geometry import Vec
from .budget import Budget, char_steps, copy_steps
from .library import MAX_LIST, MAX_STRING, FunctionError, is_number, new_vec, show, truth, type_name

__all__ = [
    "BAD_BINOPS",
    "BIG",
    "BINOPS",
    "CMPOPS",
    "LISTS",
    "MAX_EXPONENT",
    "NUMBERS",
    "add",
    "as_index",
    "equal",
    "finite",
    "item",
    "neg",
    "not_",
    "pos",
    "sum_steps",
]

MAX_EXPONENT = 64
"""Largest absolute exponent of ``**``."""
BIG = 2**1024
"""Integers beyond this (beyond any float) are an overflow."""
Comparison = Callable[[Any, Any, Budget, Location], bool]
"""A comparison operator: two values, and the budget and place that pay for list items."""
NUMBERS = frozenset({int, float})
LISTS = frozenset({list, tuple})


def finite(r: Any) -> Any:
    """Checks that an arithmetic result is finite (and an int not absurdly large)."""
    t = type(r)
    if t is float:
        if r - r != 0.0:
            raise FunctionError("the result is not a finite number (overflow)")
    elif t is int:
        if not -BIG <= r <= BIG:
            raise FunctionError("the result is too large")
    elif t is Vec and (r.x - r.x != 0.0 or r.y - r.y != 0.0):
        raise FunctionError("the result is not a finite vector (overflow)")
    return r


def _both_numbers(a: Any, b: Any) -> bool:
    return is_number(a) and is_number(b)


def add(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in NUMBERS and tb in NUMBERS:
        return finite(a + b)
    if ta is Vec and tb is Vec:
        return finite(new_vec(a.x + b.x, a.y + b.y))
    if ta in LISTS and tb in LISTS:
        if len(a) + len(b) > MAX_LIST:
            raise FunctionError(f"the list would have more than {MAX_LIST:,} items")
        return [*a, *b]
    if ta is str and tb is str:
        if len(a) + len(b) > MAX_STRING:
            raise FunctionError(f"the string would be longer than {MAX_STRING:,} characters")
        return a + b
    if _both_numbers(a, b):
        return finite(float(a) + float(b))
    raise FunctionError(f"cannot add {type_name(a)} and {type_name(b)}")


def sub(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in NUMBERS and tb in NUMBERS:
        return finite(a - b)
    if ta is Vec and tb is Vec:
        return finite(new_vec(a.x - b.x, a.y - b.y))
    if _both_numbers(a, b):
        return finite(float(a) - float(b))
    raise FunctionError(f"cannot subtract {type_name(b)} from {type_name(a)}")


def mul(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in NUMBERS and tb in NUMBERS:
        return finite(a * b)
    if ta is Vec and (tb in NUMBERS or is_number(b)):
        return finite(new_vec(a.x * b, a.y * b))
    if tb is Vec and (ta in NUMBERS or is_number(a)):
        return finite(new_vec(b.x * a, b.y * a))
    if _both_numbers(a, b):
        return finite(float(a) * float(b))
    if ta is Vec and tb is Vec:
        raise FunctionError(
            "expected a number after '*', got Vec (for two vectors use dot(a, b) or cross(a, b))"
        )
    if is_number(a):
        raise FunctionError(f"expected a number or vector after '*', got {show(b)}")
    if ta is Vec:
        raise FunctionError(f"expected a number after '*', got {show(b)}")
    raise FunctionError(f"expected a number or vector before '*', got {show(a)}")


def div(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if (ta in NUMBERS or ta is Vec or is_number(a)) and (tb in NUMBERS or is_number(b)):
        if b == 0:
            raise FunctionError("division by zero")
        if ta is Vec:
            return finite(new_vec(a.x / b, a.y / b))
        return finite(a / b)
    if ta is Vec or is_number(a):
        raise FunctionError(f"expected a number after '/', got {show(b)}")
    raise FunctionError(f"expected a number or vector before '/', got {show(a)}")


def _numbers_for(op: str, a: Any, b: Any) -> None:
    if not is_number(a):
        raise FunctionError(f"expected a number before '{op}', got {show(a)}")
    if not is_number(b):
        raise FunctionError(f"expected a number after '{op}', got {show(b)}")


def floordiv(a: Any, b: Any) -> Any:
    if not (type(a) in NUMBERS and type(b) in NUMBERS):
        _numbers_for("//", a, b)
    if b == 0:
        raise FunctionError("division by zero")
    return finite(a // b)


def mod(a: Any, b: Any) -> Any:
    if not (type(a) in NUMBERS and type(b) in NUMBERS):
        _numbers_for("%", a, b)
    if b == 0:
        raise FunctionError("modulo by zero")
    return finite(a % b)


def power(a: Any, b: Any) -> Any:
    if not (type(a) in NUMBERS and type(b) in NUMBERS):
        _numbers_for("**", a, b)
    if not -MAX_EXPONENT <= b <= MAX_EXPONENT:
        raise FunctionError(
            f"the exponent must be between -{MAX_EXPONENT} and {MAX_EXPONENT}, got {b!r}"
        )
    if a == 0 and b < 0:
        raise FunctionError("zero cannot be raised to a negative power")
    if a < 0 and not float(b).is_integer():
        raise FunctionError("a negative number cannot be raised to a fractional power")
    try:
        return finite(a**b)
    except OverflowError:
        raise FunctionError("the result is too large") from None


def neg(a: Any) -> Any:
    t = type(a)
    if t in NUMBERS or is_number(a):
        return -a
    if t is Vec:
        return new_vec(-a.x, -a.y)
    raise FunctionError(f"expected a number or vector after '-', got {show(a)}")


def pos(a: Any) -> Any:
    if type(a) in NUMBERS or type(a) is Vec or is_number(a):
        return a
    raise FunctionError(f"expected a number or vector after '+', got {show(a)}")


def not_(a: Any) -> bool:
    return not truth(a)


def eq(a: Any, b: Any) -> bool:
    """``a == b`` for values that are not lists (a bool never equals a number)."""
    if (type(a) is bool) is not (type(b) is bool):
        return False
    return bool(a == b)


def equal(a: Any, b: Any, budget: Budget, loc: Location) -> bool:
    """``a == b``; lists compare item by item, one step of ``budget`` per item."""
    ta, tb = type(a), type(b)
    if ta is tb and (ta is str or ta is float or ta is int):  # the common case
        return bool(a == b)
    if ta in LISTS and tb in LISTS:
        if a is b:
            return True
        if len(a) != len(b):
            return False
        budget.spend(len(a), loc)
        return all(equal(x, y, budget, loc) for x, y in zip(a, b, strict=True))
    if ta in LISTS or tb in LISTS:
        return False
    return eq(a, b)


def not_equal(a: Any, b: Any, budget: Budget, loc: Location) -> bool:
    return not equal(a, b, budget, loc)


def _ordered(symbol: str) -> Comparison:
    op = {
        "<": operator.lt,
        "<=": operator.le,
        ">": operator.gt,
        ">=": operator.ge,
    }[symbol]

    def compare(a: Any, b: Any, budget: Budget, loc: Location) -> bool:
        ta, tb = type(a), type(b)
        if (ta in NUMBERS and tb in NUMBERS) or (ta is str and tb is str) or _both_numbers(a, b):
            return bool(op(a, b))
        raise FunctionError(f"cannot compare {type_name(a)} and {type_name(b)} with '{symbol}'")

    return compare


def in_(a: Any, b: Any, budget: Budget, loc: Location) -> bool:
    """``a in b`` for a list or string ``b``, one step of ``budget`` per item or character."""
    tb = type(b)
    if tb in LISTS:
        ta = type(a)
        if ta is str:  # text equals only text: Python's own search is exact (and fast)
            budget.spend(copy_steps(len(b)), loc)
            return a in b
        budget.spend(len(b), loc)
        if ta in LISTS:
            return any(equal(a, x, budget, loc) for x in b)
        return any(eq(a, x) for x in b if type(x) not in LISTS)
    if tb is str:
        if not isinstance(a, str):
            raise FunctionError(f"'in' a string needs a string on the left, got {show(a)}")
        budget.spend(char_steps(len(b)), loc)
        return a in b
    raise FunctionError(f"'in' needs a list or string on the right, got {show(b)}")


def not_in(a: Any, b: Any, budget: Budget, loc: Location) -> bool:
    return not in_(a, b, budget, loc)


def sum_steps(a: Any, b: Any) -> int:
    """The steps ``a + b`` costs: building the list (or the string) it makes."""
    ta, tb = type(a), type(b)
    if ta in LISTS and tb in LISTS:
        return copy_steps(len(a) + len(b))
    if ta is str and tb is str:
        return char_steps(len(a) + len(b))
    return 0


def as_index(i: Any, what: str = "index") -> int:
    if type(i) is int:
        return i
    if is_number(i) and float(i).is_integer():
        return int(i)
    raise FunctionError(f"{what} must be a whole number, got {show(i)}", "index")


def item(xs: Any, i: Any) -> Any:
    t = type(xs)
    if t in LISTS or t is Vec:
        k = as_index(i)
        n = len(xs)
        if -n <= k < n:
            return xs[k]
        what = "a Vec (use 0 or 1)" if t is Vec else f"a list of {n} item" + "s" * (n != 1)
        raise FunctionError(f"index {k} is out of range for {what}", "index")
    raise FunctionError(f"cannot index {show(xs)} (only lists and Vecs have items)", "value")


BINOPS: dict[type, tuple[str, Callable[[Any, Any], Any]]] = {
    ast.Add: ("+", add),
    ast.Sub: ("-", sub),
    ast.Mult: ("*", mul),
    ast.Div: ("/", div),
    ast.FloorDiv: ("//", floordiv),
    ast.Mod: ("%", mod),
    ast.Pow: ("**", power),
}
BAD_BINOPS: dict[type, str] = {
    ast.BitAnd: "'&' is not supported (use 'and')",
    ast.BitOr: "'|' is not supported (use 'or')",
    ast.BitXor: "'^' is not supported (use '**' for powers)",
    ast.LShift: "'<<' is not supported",
    ast.RShift: "'>>' is not supported",
    ast.MatMult: "'@' is not supported (use dot(a, b))",
}
CMPOPS: dict[type, tuple[str, Comparison]] = {
    ast.Eq: ("==", equal),
    ast.NotEq: ("!=", not_equal),
    ast.Lt: ("<", _ordered("<")),
    ast.LtE: ("<=", _ordered("<=")),
    ast.Gt: (">", _ordered(">")),
    ast.GtE: (">=", _ordered(">=")),
    ast.In: ("in", in_),
    ast.NotIn: ("not in", not_in),
}
UNARYOPS: dict[type, Callable[[Any], Any]] = {ast.USub: neg, ast.UAdd: pos, ast.Not: not_}
