"""A small, safe expression language for the coach's YAML rules.

Expressions are a subset of Python's expression syntax. :func:`compile_expr` uses
:func:`ast.parse` purely as a parser, checks every node against a whitelist and compiles the tree
into nested closures; nothing is ever passed to ``eval``/``exec``, and an expression can reach
only the values in its scope, the attributes whitelisted by ``EXPR_ATTRS`` on the world types
(plus ``x``/``y`` on :class:`Vec`) and the functions in :data:`rules.library.FUNCTIONS`.

Values: numbers (bool is a separate type), strings, ``true``/``false``/``none``, :class:`Vec`,
lists and world objects. ``(a, b)`` with two numbers is a Vec. Work is bounded: lists and
strings at most 10,000 items, text at most 5,000 characters, nesting at most 100 levels, ``**``
exponents at most 64, and the special forms (``by=``, ``where=``, ``to=``) share a budget of
item evaluations per top-level call.
"""

from __future__ import annotations

import ast
import bisect
import difflib
import math
import operator
import re
import warnings
from collections.abc import Callable, Collection, Iterator, Mapping
from typing import Any

from .errors import EvalError, Location, RuleError
from .geometry import Vec
from .library import (
    FUNCTIONS,
    MAX_LIST,
    MAX_STRING,
    Function,
    FunctionError,
    is_number,
    new_vec,
    show,
    truth,
    type_name,
)
from .world import EXPOSED_TYPES, FieldGeometry

__all__ = [
    "MAX_DEPTH",
    "MAX_TEXT",
    "WORK_LIMIT",
    "Expr",
    "bind_it",
    "compile_expr",
    "frame_budget",
    "is_constant",
]

MAX_TEXT = 5000
"""Longest expression text, in characters."""
MAX_DEPTH = 100
"""Deepest allowed nesting of the syntax tree."""
WORK_LIMIT = 200_000
"""Item evaluations (and list items built) allowed inside one top-level special form."""
MAX_EXPONENT = 64
"""Largest absolute exponent of ``**``."""
_BIG = 2**1024
"""Integers beyond this (beyond any float) are an overflow."""

Fn = Callable[[Mapping[str, Any]], Any]
_NUMT = frozenset({int, float})
_LISTT = frozenset({list, tuple})
_ATTRS: dict[type, frozenset[str]] = {t: t.EXPR_ATTRS for t in EXPOSED_TYPES}  # type: ignore[attr-defined]
_CONSTANT_NAMES: dict[str, Any] = {"true": True, "false": False, "none": None}


class _ItScope(Mapping[str, Any]):
    """The scope inside a special form: ``it`` is the item, everything else comes from outside."""

    __slots__ = ("budget", "item", "parent")

    def __init__(self, parent: Mapping[str, Any], item: Any, budget: list[int]) -> None:
        self.parent = parent
        self.item = item
        self.budget = budget

    def __getitem__(self, key: str) -> Any:
        if key == "it":
            return self.item
        return self.parent[key]

    def __iter__(self) -> Iterator[str]:
        yield "it"
        yield from (k for k in self.parent if k != "it")

    def __len__(self) -> int:
        return sum(1 for _ in self)


def frame_budget(scope: Mapping[str, Any]) -> list[int]:
    """The work budget a top-level scope carries for its whole frame (its ``budget``
    attribute, e.g. the analyzer's scope), or a fresh one of :data:`WORK_LIMIT` items."""
    budget = getattr(scope, "budget", None)
    return budget if type(budget) is list else [WORK_LIMIT]


def bind_it(scope: Mapping[str, Any], item: Any) -> Mapping[str, Any]:
    """``scope`` with ``it`` bound to ``item``, charged one unit of the frame's work budget.

    Raises:
        EvalError: When the frame's budget is spent.
    """
    budget = scope.budget if type(scope) is _ItScope else frame_budget(scope)
    budget[0] -= 1
    if budget[0] < 0:
        raise EvalError(f"too much work this frame (more than {WORK_LIMIT:,} items)")
    return _ItScope(scope, item, budget)


def _charge(scope: Mapping[str, Any], n: int) -> None:
    """Charges ``n`` units of work to the special-form budget, if inside one."""
    if type(scope) is _ItScope:
        budget = scope.budget
        budget[0] -= n
        if budget[0] < 0:
            raise FunctionError(f"too much work (more than {WORK_LIMIT:,} items in by=/where=/to=)")


# --- operators --------------------------------------------------------------------------------


def _fin(r: Any) -> Any:
    """Checks that an arithmetic result is finite (and an int not absurdly large)."""
    t = type(r)
    if t is float:
        if r - r != 0.0:
            raise FunctionError("the result is not a finite number (overflow)")
    elif t is int:
        if not -_BIG <= r <= _BIG:
            raise FunctionError("the result is too large")
    elif t is Vec and (r.x - r.x != 0.0 or r.y - r.y != 0.0):
        raise FunctionError("the result is not a finite vector (overflow)")
    return r


def _both_numbers(a: Any, b: Any) -> bool:
    return is_number(a) and is_number(b)


def _add(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in _NUMT and tb in _NUMT:
        return _fin(a + b)
    if ta is Vec and tb is Vec:
        return _fin(new_vec(a.x + b.x, a.y + b.y))
    if ta in _LISTT and tb in _LISTT:
        if len(a) + len(b) > MAX_LIST:
            raise FunctionError(f"the list would have more than {MAX_LIST:,} items")
        return [*a, *b]
    if ta is str and tb is str:
        if len(a) + len(b) > MAX_STRING:
            raise FunctionError(f"the string would be longer than {MAX_STRING:,} characters")
        return a + b
    if _both_numbers(a, b):
        return _fin(float(a) + float(b))
    raise FunctionError(f"cannot add {type_name(a)} and {type_name(b)}")


def _sub(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in _NUMT and tb in _NUMT:
        return _fin(a - b)
    if ta is Vec and tb is Vec:
        return _fin(new_vec(a.x - b.x, a.y - b.y))
    if _both_numbers(a, b):
        return _fin(float(a) - float(b))
    raise FunctionError(f"cannot subtract {type_name(b)} from {type_name(a)}")


def _mul(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if ta in _NUMT and tb in _NUMT:
        return _fin(a * b)
    if ta is Vec and (tb in _NUMT or is_number(b)):
        return _fin(new_vec(a.x * b, a.y * b))
    if tb is Vec and (ta in _NUMT or is_number(a)):
        return _fin(new_vec(b.x * a, b.y * a))
    if _both_numbers(a, b):
        return _fin(float(a) * float(b))
    if ta is Vec and tb is Vec:
        raise FunctionError(
            "expected a number after '*', got Vec (for two vectors use dot(a, b) or cross(a, b))"
        )
    if is_number(a):
        raise FunctionError(f"expected a number or vector after '*', got {show(b)}")
    if ta is Vec:
        raise FunctionError(f"expected a number after '*', got {show(b)}")
    raise FunctionError(f"expected a number or vector before '*', got {show(a)}")


def _div(a: Any, b: Any) -> Any:
    ta, tb = type(a), type(b)
    if (ta in _NUMT or ta is Vec or is_number(a)) and (tb in _NUMT or is_number(b)):
        if b == 0:
            raise FunctionError("division by zero")
        if ta is Vec:
            return _fin(new_vec(a.x / b, a.y / b))
        return _fin(a / b)
    if ta is Vec or is_number(a):
        raise FunctionError(f"expected a number after '/', got {show(b)}")
    raise FunctionError(f"expected a number or vector before '/', got {show(a)}")


def _numbers_for(op: str, a: Any, b: Any) -> None:
    if not is_number(a):
        raise FunctionError(f"expected a number before '{op}', got {show(a)}")
    if not is_number(b):
        raise FunctionError(f"expected a number after '{op}', got {show(b)}")


def _floordiv(a: Any, b: Any) -> Any:
    if not (type(a) in _NUMT and type(b) in _NUMT):
        _numbers_for("//", a, b)
    if b == 0:
        raise FunctionError("division by zero")
    return _fin(a // b)


def _mod(a: Any, b: Any) -> Any:
    if not (type(a) in _NUMT and type(b) in _NUMT):
        _numbers_for("%", a, b)
    if b == 0:
        raise FunctionError("modulo by zero")
    return _fin(a % b)


def _pow(a: Any, b: Any) -> Any:
    if not (type(a) in _NUMT and type(b) in _NUMT):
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
        return _fin(a**b)
    except OverflowError:
        raise FunctionError("the result is too large") from None


def _neg(a: Any) -> Any:
    t = type(a)
    if t in _NUMT or is_number(a):
        return -a
    if t is Vec:
        return new_vec(-a.x, -a.y)
    raise FunctionError(f"expected a number or vector after '-', got {show(a)}")


def _pos(a: Any) -> Any:
    if type(a) in _NUMT or type(a) is Vec or is_number(a):
        return a
    raise FunctionError(f"expected a number or vector after '+', got {show(a)}")


def _not(a: Any) -> bool:
    return not truth(a)


def _eq(a: Any, b: Any) -> bool:
    if (type(a) is bool) is not (type(b) is bool):
        return False
    return bool(a == b)


def _ne(a: Any, b: Any) -> bool:
    return not _eq(a, b)


def _ordered(symbol: str) -> Callable[[Any, Any], bool]:
    op = {
        "<": operator.lt,
        "<=": operator.le,
        ">": operator.gt,
        ">=": operator.ge,
    }[symbol]

    def compare(a: Any, b: Any) -> bool:
        ta, tb = type(a), type(b)
        if (ta in _NUMT and tb in _NUMT) or (ta is str and tb is str) or _both_numbers(a, b):
            return bool(op(a, b))
        raise FunctionError(f"cannot compare {type_name(a)} and {type_name(b)} with '{symbol}'")

    return compare


def _in(a: Any, b: Any) -> bool:
    tb = type(b)
    if tb in _LISTT:
        return any(_eq(a, x) for x in b)
    if tb is str:
        if not isinstance(a, str):
            raise FunctionError(f"'in' a string needs a string on the left, got {show(a)}")
        return a in b
    raise FunctionError(f"'in' needs a list or string on the right, got {show(b)}")


def _not_in(a: Any, b: Any) -> bool:
    return not _in(a, b)


def _as_index(i: Any, what: str = "index") -> int:
    if type(i) is int:
        return i
    if is_number(i) and float(i).is_integer():
        return int(i)
    raise FunctionError(f"{what} must be a whole number, got {show(i)}", "index")


def _item(xs: Any, i: Any) -> Any:
    t = type(xs)
    if t in _LISTT or t is Vec:
        k = _as_index(i)
        n = len(xs)
        if -n <= k < n:
            return xs[k]
        what = "a Vec (use 0 or 1)" if t is Vec else f"a list of {n} item" + "s" * (n != 1)
        raise FunctionError(f"index {k} is out of range for {what}", "index")
    raise FunctionError(f"cannot index {show(xs)} (only lists and Vecs have items)", "value")


_BINOPS: dict[type, tuple[str, Callable[[Any, Any], Any]]] = {
    ast.Add: ("+", _add),
    ast.Sub: ("-", _sub),
    ast.Mult: ("*", _mul),
    ast.Div: ("/", _div),
    ast.FloorDiv: ("//", _floordiv),
    ast.Mod: ("%", _mod),
    ast.Pow: ("**", _pow),
}
_BAD_BINOPS: dict[type, str] = {
    ast.BitAnd: "'&' is not supported (use 'and')",
    ast.BitOr: "'|' is not supported (use 'or')",
    ast.BitXor: "'^' is not supported (use '**' for powers)",
    ast.LShift: "'<<' is not supported",
    ast.RShift: "'>>' is not supported",
    ast.MatMult: "'@' is not supported (use dot(a, b))",
}
_CMPOPS: dict[type, tuple[str, Callable[[Any, Any], bool]]] = {
    ast.Eq: ("==", _eq),
    ast.NotEq: ("!=", _ne),
    ast.Lt: ("<", _ordered("<")),
    ast.LtE: ("<=", _ordered("<=")),
    ast.Gt: (">", _ordered(">")),
    ast.GtE: (">=", _ordered(">=")),
    ast.In: ("in", _in),
    ast.NotIn: ("not in", _not_in),
}
_NO_COMPREHENSIONS = "comprehensions are not allowed; use map(xs, to=...) or filter(xs, where=...)"
_DISALLOWED: dict[type, str] = {
    ast.Lambda: "lambda is not allowed; use by=, where= or to= with 'it' instead",
    ast.ListComp: _NO_COMPREHENSIONS,
    ast.SetComp: _NO_COMPREHENSIONS,
    ast.DictComp: _NO_COMPREHENSIONS,
    ast.GeneratorExp: _NO_COMPREHENSIONS,
    ast.NamedExpr: "':=' is not allowed; put the value in a named definition instead",
    ast.Starred: "'*' unpacking is not allowed",
    ast.JoinedStr: "f-strings are not allowed",
    ast.Dict: "dictionaries ({...}) are not allowed; use a list [...]",
    ast.Set: "sets ({...}) are not allowed; use a list [...]",
    ast.Await: "'await' is not allowed",
    ast.Yield: "'yield' is not allowed",
    ast.YieldFrom: "'yield' is not allowed",
}
_STATEMENT = re.compile(
    r"\s*(import|from|def|class|return|del|global|nonlocal|assert|raise|try|while|for|with|pass|"
    r"break|continue)\b"
)
_LINE_BREAK = re.compile(r"\r\n|\r|\n")


# --- compiler ---------------------------------------------------------------------------------


class _C:
    """A compiled node: its closure, and its value when it is a compile-time constant."""

    __slots__ = ("const", "fn", "value")

    def __init__(self, fn: Fn, const: bool = False, value: Any = None) -> None:
        self.fn = fn
        self.const = const
        self.value = value


def _constant(value: Any) -> _C:
    def const(scope: Mapping[str, Any]) -> Any:
        return value

    return _C(const, True, value)


class _Compiler:
    def __init__(self, text: str, location: Location, names: frozenset[str]) -> None:
        self.text = text
        self.location = location
        self.names = names
        self.free: set[str] = set()
        self.lines = _LINE_BREAK.split(text)
        self.starts = [0]
        for m in _LINE_BREAK.finditer(text):
            self.starts.append(m.end())

    # locations

    def _char_col(self, lineno: int, byte_col: int) -> int:
        line = self.lines[lineno - 1] if 0 < lineno <= len(self.lines) else ""
        if line.isascii():
            return byte_col
        return len(line.encode("utf-8")[:byte_col].decode("utf-8", "ignore"))

    def at(self, lineno: int, col0: int) -> Location:
        """Location of 0-based character column ``col0`` on 1-based expression line ``lineno``."""
        return self.location.shifted(lineno - 1, col0 + 1)

    def loc(self, node: ast.AST) -> Location:
        lineno: int = getattr(node, "lineno", 1)
        return self.at(lineno, self._char_col(lineno, getattr(node, "col_offset", 0)))

    def _offset(self, lineno: int, byte_col: int) -> int:
        return self.starts[lineno - 1] + self._char_col(lineno, byte_col)

    def _at_offset(self, offset: int) -> Location:
        i = bisect.bisect_right(self.starts, offset) - 1
        return self.at(i + 1, offset - self.starts[i])

    def end_loc(self, node: ast.AST, back: int) -> Location:
        """Location ``back`` characters before the end of ``node``."""
        end = self._offset(node.end_lineno or 1, node.end_col_offset or 0)  # type: ignore[attr-defined]
        return self._at_offset(max(end - back, 0))

    def op_loc(self, left: ast.AST, right: ast.AST, symbol: str) -> Location:
        """Location of the operator token ``symbol`` between two operands."""
        start = self._offset(left.end_lineno or 1, left.end_col_offset or 0)  # type: ignore[attr-defined]
        stop = self._offset(right.lineno, right.col_offset)  # type: ignore[attr-defined]
        pattern = r"not\s+in" if symbol == "not in" else re.escape(symbol)
        m = re.compile(pattern).search(self.text, start, stop)
        return self._at_offset(m.start()) if m else self.loc(left)

    def error(self, message: str, where: ast.AST | Location) -> RuleError:
        return RuleError(message, where if isinstance(where, Location) else self.loc(where))

    # nodes

    def compile(self, node: ast.AST, depth: int, bound: bool) -> _C:
        if depth > MAX_DEPTH:
            raise self.error(
                f"the expression nests too deeply (more than {MAX_DEPTH} levels)", node
            )
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            message = _DISALLOWED.get(type(node), f"{type(node).__name__} is not allowed here")
            raise self.error(message, node)
        result: _C = method(node, depth + 1, bound)
        return result

    def _fold(self, fn: Fn, parts: list[_C]) -> _C:
        """Folds ``fn`` to a constant when all its parts are constants and it evaluates cleanly."""
        if all(p.const for p in parts):
            try:
                return _constant(fn({}))
            except (EvalError, FunctionError):
                pass
        return _C(fn)

    def _Constant(self, node: ast.Constant, depth: int, bound: bool) -> _C:
        v = node.value
        if isinstance(v, bool) or v is None:
            return _constant(v)
        if isinstance(v, int):
            if not -_BIG <= v <= _BIG:
                raise self.error("this number is too large", node)
            return _constant(v)
        if isinstance(v, float):
            if not math.isfinite(v):
                raise self.error("this number is too large", node)
            return _constant(v)
        if isinstance(v, str):
            if len(v) > MAX_STRING:
                raise self.error(f"strings may have at most {MAX_STRING:,} characters", node)
            return _constant(v)
        if isinstance(v, complex):
            raise self.error("complex numbers are not supported", node)
        raise self.error(f"{type(v).__name__} literals are not supported", node)

    def _Name(self, node: ast.Name, depth: int, bound: bool) -> _C:
        name = node.id
        if name in _CONSTANT_NAMES:
            return _constant(_CONSTANT_NAMES[name])
        if name.startswith("_"):
            raise self.error(f"names starting with '_' are not allowed ('{name}')", node)
        if not (bound and name == "it"):
            if name not in self.names:
                raise self.error(self._unknown_name(name, bound), node)
            self.free.add(name)
        loc = self.loc(node)

        def lookup(scope: Mapping[str, Any]) -> Any:
            try:
                return scope[name]
            except KeyError:
                raise EvalError(f"'{name}' has no value here", loc) from None

        return _C(lookup)

    def _unknown_name(self, name: str, bound: bool) -> str:
        if name in FUNCTIONS:
            return f"'{name}' is a function; call it like {FUNCTIONS[name].signature}"
        known = set(self.names) | ({"it"} if bound else set())
        if name == "it":
            return "'it' is only defined inside by=, where= and to= arguments"
        return f"unknown name '{name}'" + _suggest(name, known)

    def _Attribute(self, node: ast.Attribute, depth: int, bound: bool) -> _C:
        attr = node.attr
        loc = self.end_loc(node, len(attr))
        if attr.startswith("_"):
            raise self.error(f"attributes starting with '_' are not allowed ('{attr}')", loc)
        value = self.compile(node.value, depth, bound)
        vfn = value.fn
        if attr in ("x", "y"):
            index = 0 if attr == "x" else 1

            def vec_part(scope: Mapping[str, Any]) -> Any:
                obj = vfn(scope)
                if type(obj) is Vec:
                    return obj[index]
                raise EvalError(_attr_message(obj, attr), loc)

            return self._fold(vec_part, [value])
        # The types whose EXPR_ATTRS whitelist this name; nothing else is ever read.
        owners = frozenset(t for t, allowed in _ATTRS.items() if attr in allowed)
        read = operator.attrgetter(attr)

        def get(scope: Mapping[str, Any]) -> Any:
            obj = vfn(scope)
            if type(obj) in owners:
                r = read(obj)
                return list(r) if type(r) is tuple else r
            raise EvalError(_attr_message(obj, attr), loc)

        return self._fold(get, [value])

    def _Subscript(self, node: ast.Subscript, depth: int, bound: bool) -> _C:
        value = self.compile(node.value, depth, bound)
        vfn = value.fn
        vloc = self.loc(node.value)
        if isinstance(node.slice, ast.Slice):
            return self._slice(node.slice, value, vloc, depth, bound)
        sl = node.slice
        if isinstance(sl, ast.Constant) and isinstance(sl.value, str):
            if sl.value.startswith("_"):
                raise self.error("names starting with '_' are not allowed", sl)
            raise self.error(f"expected a number as index, got string {sl.value!r}", sl)
        index = self.compile(sl, depth, bound)
        ifn = index.fn
        iloc = self.loc(sl)

        def item(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            i = ifn(scope)
            try:
                return _item(xs, i)
            except FunctionError as e:
                raise EvalError(e.message, iloc if e.arg == "index" else vloc) from None

        return self._fold(item, [value, index])

    def _slice(self, sl: ast.Slice, value: _C, vloc: Location, depth: int, bound: bool) -> _C:
        vfn = value.fn
        parts = []
        for part in (sl.lower, sl.upper, sl.step):
            parts.append(_constant(None) if part is None else self.compile(part, depth, bound))
        lo, hi, st = (p.fn for p in parts)
        locs = [vloc if p is None else self.loc(p) for p in (sl.lower, sl.upper, sl.step)]

        def bound_of(v: Any, k: int) -> int | None:
            if v is None:
                return None
            try:
                return _as_index(v, "a slice bound")
            except FunctionError as e:
                raise EvalError(e.message, locs[k]) from None

        def slice_(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            a, b, c = bound_of(lo(scope), 0), bound_of(hi(scope), 1), bound_of(st(scope), 2)
            if type(xs) not in _LISTT:
                raise EvalError(f"cannot slice {show(xs)} (only lists can be sliced)", vloc)
            if c == 0:
                raise EvalError("the slice step cannot be zero", locs[2])
            r = list(xs[a:b:c])
            try:
                _charge(scope, len(r))
            except FunctionError as e:
                raise EvalError(e.message, vloc) from None
            return r

        return _C(slice_)

    def _BinOp(self, node: ast.BinOp, depth: int, bound: bool) -> _C:
        entry = _BINOPS.get(type(node.op))
        if entry is None:
            message = _BAD_BINOPS.get(type(node.op), "this operator is not supported")
            symbol = message.split("'")[1] if "'" in message else ""
            raise self.error(message, self.op_loc(node.left, node.right, symbol))
        symbol, op = entry
        left = self.compile(node.left, depth, bound)
        right = self.compile(node.right, depth, bound)
        lfn, rfn = left.fn, right.fn
        loc = self.op_loc(node.left, node.right, symbol)
        counts = op is _add

        def binop(scope: Mapping[str, Any]) -> Any:
            try:
                r = op(lfn(scope), rfn(scope))
                if counts and type(r) is list:
                    _charge(scope, len(r))
                return r
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            except ZeroDivisionError:
                raise EvalError("division by zero", loc) from None
            except ArithmeticError:
                raise EvalError("the result is too large", loc) from None

        return self._fold(binop, [left, right])

    def _UnaryOp(self, node: ast.UnaryOp, depth: int, bound: bool) -> _C:
        ops: dict[type, Callable[[Any], Any]] = {ast.USub: _neg, ast.UAdd: _pos, ast.Not: _not}
        op = ops.get(type(node.op))
        if op is None:
            raise self.error("'~' is not supported (use 'not' or '-')", node)
        operand = self.compile(node.operand, depth, bound)
        ofn = operand.fn
        loc = self.loc(node)

        def unary(scope: Mapping[str, Any]) -> Any:
            try:
                return op(ofn(scope))
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        return self._fold(unary, [operand])

    def _BoolOp(self, node: ast.BoolOp, depth: int, bound: bool) -> _C:
        values = [self.compile(v, depth, bound) for v in node.values]
        items = [(v.fn, self.loc(n)) for v, n in zip(values, node.values, strict=True)]
        is_and = isinstance(node.op, ast.And)

        def test(value: Any, loc: Location) -> bool:
            if value is True or value is False:
                return value
            try:
                return truth(value)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        if is_and:

            def and_(scope: Mapping[str, Any]) -> bool:
                return all(test(fn(scope), loc) for fn, loc in items)

            return self._fold(and_, values)

        def or_(scope: Mapping[str, Any]) -> bool:
            return any(test(fn(scope), loc) for fn, loc in items)

        return self._fold(or_, values)

    def _Compare(self, node: ast.Compare, depth: int, bound: bool) -> _C:
        first = self.compile(node.left, depth, bound)
        parts = [first]
        chain: list[tuple[Callable[[Any, Any], bool], Fn, Location]] = []
        prev: ast.AST = node.left
        for cmp, right_node in zip(node.ops, node.comparators, strict=True):
            entry = _CMPOPS.get(type(cmp))
            if entry is None:
                symbol = "is not" if isinstance(cmp, ast.IsNot) else "is"
                better = "!=" if symbol == "is not" else "=="
                raise self.error(
                    f"'{symbol}' is not supported (use '{better}')",
                    self.op_loc(prev, right_node, symbol),
                )
            symbol, op = entry
            right = self.compile(right_node, depth, bound)
            parts.append(right)
            chain.append((op, right.fn, self.op_loc(prev, right_node, symbol)))
            prev = right_node
        ffn = first.fn

        if len(chain) == 1:
            op, rfn, loc = chain[0]

            def compare1(scope: Mapping[str, Any]) -> bool:
                try:
                    return op(ffn(scope), rfn(scope))
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return self._fold(compare1, parts)

        def compare(scope: Mapping[str, Any]) -> bool:
            left = ffn(scope)
            for op, rfn, loc in chain:
                right = rfn(scope)
                try:
                    if not op(left, right):
                        return False
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None
                left = right
            return True

        return self._fold(compare, parts)

    def _IfExp(self, node: ast.IfExp, depth: int, bound: bool) -> _C:
        test = self.compile(node.test, depth, bound)
        body = self.compile(node.body, depth, bound)
        orelse = self.compile(node.orelse, depth, bound)
        tfn, bfn, efn = test.fn, body.fn, orelse.fn
        loc = self.loc(node.test)

        def ifexp(scope: Mapping[str, Any]) -> Any:
            c = tfn(scope)
            if c is not True and c is not False:
                try:
                    c = truth(c)
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None
            return bfn(scope) if c else efn(scope)

        return self._fold(ifexp, [test, body, orelse])

    def _Tuple(self, node: ast.Tuple, depth: int, bound: bool) -> _C:
        if len(node.elts) != 2 or any(isinstance(e, ast.Starred) for e in node.elts):
            raise self.error(
                f"(a, b) makes a point from two numbers; a tuple of {len(node.elts)} is not "
                "allowed (use [...] for a list)",
                node,
            )
        xs = self.compile(node.elts[0], depth, bound)
        ys = self.compile(node.elts[1], depth, bound)
        xfn, yfn = xs.fn, ys.fn
        xloc, yloc = self.loc(node.elts[0]), self.loc(node.elts[1])

        def point(scope: Mapping[str, Any]) -> Vec:
            x, y = xfn(scope), yfn(scope)
            if not is_number(x):
                raise EvalError(f"a point (x, y) needs a number for x, got {show(x)}", xloc)
            if not is_number(y):
                raise EvalError(f"a point (x, y) needs a number for y, got {show(y)}", yloc)
            return new_vec(float(x), float(y))

        return self._fold(point, [xs, ys])

    def _List(self, node: ast.List, depth: int, bound: bool) -> _C:
        elts = [self.compile(e, depth, bound).fn for e in node.elts]

        def list_(scope: Mapping[str, Any]) -> list[Any]:
            return [e(scope) for e in elts]

        return _C(list_)

    def _Call(self, node: ast.Call, depth: int, bound: bool) -> _C:
        if not isinstance(node.func, ast.Name):
            raise self.error(
                "only library functions can be called, like norm(v) (not methods or values)",
                node,
            )
        name = node.func.id
        if name.startswith("_"):
            raise self.error(f"names starting with '_' are not allowed ('{name}')", node.func)
        f = FUNCTIONS.get(name)
        if f is None:
            if name in self.names or name in _CONSTANT_NAMES or (bound and name == "it"):
                raise self.error(f"'{name}' is not a function", node.func)
            raise self.error(f"unknown function '{name}'" + _suggest(name, FUNCTIONS), node.func)
        for a in node.args:
            if isinstance(a, ast.Starred):
                raise self.error("'*' unpacking is not allowed", a)
        for k in node.keywords:
            if k.arg is None:
                raise self.error("'**' unpacking is not allowed", k)
        given = self._bind(f, node)
        loc = self.loc(node)
        arg_locs: dict[str | None, Location] = {None: loc}
        thunks: list[Fn] = []
        parts: list[_C] = []
        lazy = False
        for i, p in enumerate(f.params):
            arg = given.get(p.name)
            if f.varargs and i == 0:
                assert isinstance(arg, list)
                elts = [self.compile(a, depth, bound) for a in arg]
                parts.extend(elts)
                thunks.append(_list_thunk([e.fn for e in elts]))
                continue
            if arg is None:
                thunks.append(_constant(p.default).fn)
                continue
            assert isinstance(arg, ast.AST)
            arg_locs[p.name] = self.loc(arg)
            if p.lazy:
                lazy = True
                thunks.append(_lazy_thunk(self.compile(arg, depth, True).fn))
            else:
                c = self.compile(arg, depth, bound)
                parts.append(c)
                thunks.append(c.fn)
        if f.needs_field and "field" in self.names:
            self.free.add("field")
        fn = _call_closure(f, thunks, loc, arg_locs)
        if f.pure and not lazy:
            return self._fold(fn, parts)
        return _C(fn)

    def _bind(self, f: Function, node: ast.Call) -> dict[str, Any]:
        """Matches the call's arguments to the function's parameters (compile-time checks)."""
        given: dict[str, Any] = {}
        params = list(f.params)
        if f.varargs:
            if not node.args:
                raise self.error(f"{f.name}() needs at least one value: {f.signature}", node)
            given[params[0].name] = list(node.args)
        else:
            positional = f.positional
            if len(node.args) > len(positional):
                n = len(positional)
                raise self.error(
                    f"{f.name}() takes {n} positional argument{'s' * (n != 1)}, got "
                    f"{len(node.args)}: {f.signature}",
                    node.args[n],
                )
            for p, a in zip(positional, node.args, strict=False):
                given[p.name] = a
        keywords = f.keywords
        for k in node.keywords:
            if k.arg is None:
                raise self.error("'**' unpacking is not allowed", k)
            if k.arg not in keywords:
                hint = _suggest(k.arg, keywords, known_label="takes")
                if not keywords:
                    hint = " (it takes no keyword arguments)"
                raise self.error(f"{f.name}() has no keyword argument '{k.arg}'{hint}", k)
            if k.arg in given:
                raise self.error(f"{f.name}() got '{k.arg}' twice", k)
            given[k.arg] = k.value
        for p in params:
            if p.required and p.name not in given:
                what = f"the keyword argument {p.name}=..." if p.lazy else f"'{p.name}'"
                raise self.error(f"{f.name}() needs {what}: {f.signature}", node)
        return given


def _list_thunk(fns: list[Fn]) -> Fn:
    def values(scope: Mapping[str, Any]) -> list[Any]:
        return [f(scope) for f in fns]

    return values


def _lazy_thunk(sub: Fn) -> Fn:
    """Turns a compiled special-form argument into a maker of ``key(item)`` callables."""

    def make(scope: Mapping[str, Any]) -> Callable[[Any], Any]:
        budget = scope.budget if type(scope) is _ItScope else frame_budget(scope)

        def key(item: Any) -> Any:
            budget[0] -= 1
            if budget[0] < 0:
                raise FunctionError(
                    f"too much work (more than {WORK_LIMIT:,} items in by=/where=/to=)"
                )
            return sub(_ItScope(scope, item, budget))

        return key

    return make


def _field_of(scope: Mapping[str, Any]) -> FieldGeometry:
    try:
        f = scope["field"]
    except KeyError:
        raise FunctionError("the field geometry ('field') is not available here") from None
    if type(f) is not FieldGeometry:
        raise FunctionError(f"'field' must be the field geometry, got {show(f)}")
    return f


def _convert(
    e: Exception, name: str, loc: Location, arg_locs: dict[str | None, Location]
) -> Exception:
    """The EvalError to raise for an exception from a library call (EvalError passes through)."""
    if isinstance(e, EvalError | RecursionError):
        return e
    if isinstance(e, FunctionError):
        return EvalError(f"{name}(): {e.message}", arg_locs.get(e.arg, loc))
    if isinstance(e, RuleError):
        return EvalError(e.message, e.location or loc)
    return EvalError(f"{name}(): {e}", loc)


def _check_result(scope: Mapping[str, Any], args: tuple[Any, ...] | list[Any], r: Any) -> None:
    """Rejects non-finite results and charges list work inside special forms."""
    tr = type(r)
    if tr is float or tr is Vec:
        _fin(r)
    if type(scope) is _ItScope:
        n = len(r) if tr is list else 0
        for a in args:
            if type(a) in _LISTT:
                n += len(a)
        if n:
            _charge(scope, n)


def _call_closure(
    f: Function, thunks: list[Fn], loc: Location, arg_locs: dict[str | None, Location]
) -> Fn:
    impl = f.impl
    name = f.name

    if not f.needs_field and len(thunks) == 1:
        (t0,) = thunks

        def call1(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            try:
                r = impl(a)
                tr = type(r)
                if type(scope) is not _ItScope and (
                    (tr is float and r - r == 0.0) or (tr is not float and tr is not Vec)
                ):
                    return r
                _check_result(scope, (a,), r)
                return r
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None

        return call1

    if not f.needs_field and len(thunks) == 2:
        t0, t1 = thunks

        def call2(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            b = t1(scope)
            try:
                r = impl(a, b)
                tr = type(r)
                if type(scope) is not _ItScope and (
                    (tr is float and r - r == 0.0) or (tr is not float and tr is not Vec)
                ):
                    return r
                _check_result(scope, (a, b), r)
                return r
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None

        return call2

    needs_field = f.needs_field

    def call(scope: Mapping[str, Any]) -> Any:
        args = [t(scope) for t in thunks]
        try:
            r = impl(_field_of(scope), *args) if needs_field else impl(*args)
            _check_result(scope, args, r)
            return r
        except Exception as e:
            raise _convert(e, name, loc, arg_locs) from None

    return call


def _attr_message(obj: Any, attr: str) -> str:
    t = type(obj)
    if t is Vec:
        return f"Vec has no attribute '{attr}' (has: x, y)"
    allowed = _ATTRS.get(t)
    if allowed is not None:
        return f"{t.__name__} has no attribute '{attr}' (has: {', '.join(sorted(allowed))})"
    return f"{type_name(obj)} has no attribute '{attr}' ({show(obj)} has no attributes)"


def _suggest(name: str, known: Collection[str], known_label: str = "known") -> str:
    """A " (did you mean 'x'?)" hint, or the list of known names when it is short."""
    candidates = list(known) if isinstance(known, tuple) else sorted(known)
    close = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    if close:
        return f" (did you mean '{close[0]}'?)"
    if candidates and len(candidates) <= 12:
        return f" ({known_label}: {', '.join(candidates)})"
    return ""


# --- public API -------------------------------------------------------------------------------


class Expr:
    """A compiled rule expression; call it with a scope to evaluate it.

    Attributes:
        text: The expression as written.
        location: Where the text starts in the rules file.
        names: Free names the expression reads from its scope (not function names, not an ``it``
            bound by a special form; ``field`` when a field function is used and ``field`` was
            among the allowed names).
        constant: True when the value was computed at compile time (no names referenced).
        value: That value when ``constant``, else None.
    """

    __slots__ = ("_fn", "constant", "location", "names", "text", "value")

    def __init__(self, text: str, location: Location, names: frozenset[str], compiled: _C) -> None:
        self.text = text
        self.location = location
        self.names = names
        self._fn = compiled.fn
        self.constant = compiled.const
        self.value = compiled.value if compiled.const else None

    def __call__(self, scope: Mapping[str, Any]) -> Any:
        """Evaluates the expression; ``scope[name]`` is read for each name used.

        Raises:
            EvalError: On any failure, located at the failing node.
        """
        try:
            return self._fn(scope)
        except EvalError:
            raise
        except RuleError as e:
            raise EvalError(e.message, e.location or self.location) from None
        except FunctionError as e:
            raise EvalError(e.message, self.location) from None
        except RecursionError:
            raise EvalError("the expression nests too deeply to evaluate", self.location) from None
        except Exception as e:
            raise EvalError(
                f"internal error while evaluating: {type(e).__name__}: {e}", self.location
            ) from e

    def __repr__(self) -> str:
        return f"Expr({self.text!r} at {self.location})"


def is_constant(expr: Expr) -> bool:
    """Whether ``expr`` was folded to a constant at compile time (see :attr:`Expr.value`)."""
    return expr.constant


def compile_expr(text: str, *, location: Location, names: Collection[str]) -> Expr:
    """Parses and compiles a rule expression.

    Args:
        text: The expression as written in the rules file.
        location: Where ``text`` starts in the file.
        names: Names the expression may read (world names, definitions, ``it`` where bound).

    Returns:
        The compiled expression.

    Raises:
        RuleError: For syntax errors, disallowed syntax, unknown names or functions and bad
            arguments, located at the offending token.
    """
    if not isinstance(text, str):
        raise RuleError(f"expected an expression (text), got {type_name(text)}", location)
    if len(text) > MAX_TEXT:
        raise RuleError(
            f"the expression is too long ({len(text):,} characters; at most {MAX_TEXT:,})",
            location,
        )
    known = frozenset(names)
    compiler = _Compiler(text, location, known)
    if not text.strip():
        raise RuleError("expected an expression, got nothing", location)
    m = _STATEMENT.match(text)
    if m:
        raise compiler.error(
            f"'{m.group(1)}' statements are not allowed; write an expression",
            compiler.at(1, m.start(1)),
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tree = ast.parse(text, mode="eval")
    except SyntaxError as e:
        msg = (e.msg or "invalid syntax").replace(" or ':='", "")
        lineno = e.lineno or 1
        col = max((e.offset or 1) - 1, 0)
        raise RuleError(f"syntax error: {msg}", compiler.at(lineno, col)) from None
    except (ValueError, RecursionError, MemoryError) as e:
        raise RuleError(f"cannot parse the expression: {e}", location) from None
    compiled = compiler.compile(tree.body, 1, False)
    return Expr(text, location, frozenset(compiler.free), compiled)
