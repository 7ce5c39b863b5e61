"""Compiling operators and conditions: arithmetic, ``not``, ``and``/``or``, comparison chains
(with the check of strings compared with known words) and ``a if c else b``.

The operations themselves, on values, are in :mod:`rules.expr.operators`.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Mapping
from typing import Any

from ..errors import EvalError, Location
from ..geometry import Vec
from .budget import COPIES_PER_STEP
from .calls import Fn
from .compiler import Compiled, Compiler, Handler
from .library import MAX_LIST, FunctionError, new_vec, truth
from .operators import (
    BAD_BINOPS,
    BIG,
    BINOPS,
    CMPOPS,
    UNARYOPS,
    Comparison,
    add,
    div,
    mul,
    neg,
    not_,
    sub,
    sum_steps,
)
from .scopes import ItScope
from .vocabulary import string_literals

__all__ = ["HANDLERS"]


def compile_bin_op(c: Compiler, node: ast.BinOp, depth: int, bound: bool) -> Compiled:
    """``a + b`` and the other arithmetic operators (bitwise ones are refused, with why)."""
    entry = BINOPS.get(type(node.op))
    if entry is None:
        message = BAD_BINOPS.get(type(node.op), "this operator is not supported")
        symbol = message.split("'")[1] if "'" in message else ""
        raise c.error(message, c.source.op_loc(node.left, node.right, symbol))
    symbol, op = entry
    left = c.compile(node.left, depth, bound)
    right = c.compile(node.right, depth, bound)
    lfn, rfn = left.fn, right.fn
    loc = c.source.op_loc(node.left, node.right, symbol)

    if op is add:

        def plus(scope: Mapping[str, Any]) -> Any:
            a, b = lfn(scope), rfn(scope)
            ta = type(a)
            if ta is float or ta is int:  # numbers: add's own result, without the calls
                tb = type(b)
                if tb is float or tb is int:
                    r = a + b
                    if type(r) is float:
                        if r - r == 0.0:
                            return r
                    elif -BIG <= r <= BIG:
                        return r
            elif ta is Vec:
                if type(b) is Vec:
                    x, y = a.x + b.x, a.y + b.y
                    if x - x == 0.0 and y - y == 0.0:
                        return new_vec(x, y)
            elif ta is list and type(b) is list:  # joining two lists: pay, then add's own
                n = len(a) + len(b)
                budget = scope.budget  # type: ignore[attr-defined]
                budget.left -= n // COPIES_PER_STEP  # Budget.spend(sum_steps(a, b)), inline
                if budget.left < 0:
                    raise budget.error(loc)
                if n <= MAX_LIST:
                    return [*a, *b]
            elif ta is list or ta is tuple or ta is str:  # joining lists or strings: pay
                scope.budget.spend(sum_steps(a, b), loc)  # type: ignore[attr-defined]
            try:
                return add(a, b)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        k = left.value if left.const else right.value
        if left.const != right.const and (type(k) is float or type(k) is int):
            return Compiled(_plus_constant(k, left.const, lfn, rfn, loc))
        return c.fold(plus, [left, right])

    if op is sub or op is mul:  # two numbers computed here; anything else (and errors) by op
        fast = operator.sub if op is sub else operator.mul

        def arithmetic(scope: Mapping[str, Any]) -> Any:
            try:
                a = lfn(scope)
                b = rfn(scope)
                ta, tb = type(a), type(b)
                if (ta is float or ta is int) and (tb is float or tb is int):
                    r = fast(a, b)
                    if type(r) is float:
                        if r - r == 0.0:
                            return r
                    elif -BIG <= r <= BIG:
                        return r
                return op(a, b)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            except ZeroDivisionError:
                raise EvalError("division by zero", loc) from None
            except ArithmeticError:
                raise EvalError("the result is too large", loc) from None

        if left.const != right.const:  # one side a number written in the file: in line
            k = left.value if left.const else right.value
            if type(k) is float or type(k) is int:
                return Compiled(_with_constant(op, fast, k, left.const, lfn, rfn, loc))
        return c.fold(arithmetic, [left, right])

    if op is div:

        def divide(scope: Mapping[str, Any]) -> Any:
            try:
                a = lfn(scope)
                b = rfn(scope)
                ta, tb = type(a), type(b)
                if (ta is float or ta is int) and (tb is float or tb is int) and b:
                    r = a / b
                    if r - r == 0.0:
                        return r
                return op(a, b)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            except ZeroDivisionError:
                raise EvalError("division by zero", loc) from None
            except ArithmeticError:
                raise EvalError("the result is too large", loc) from None

        return c.fold(divide, [left, right])

    def binop(scope: Mapping[str, Any]) -> Any:
        try:
            return op(lfn(scope), rfn(scope))
        except FunctionError as e:
            raise EvalError(e.message, loc) from None
        except ZeroDivisionError:
            raise EvalError("division by zero", loc) from None
        except ArithmeticError:
            raise EvalError("the result is too large", loc) from None

    return c.fold(binop, [left, right])


def compile_unary_op(c: Compiler, node: ast.UnaryOp, depth: int, bound: bool) -> Compiled:
    """``-a``, ``+a``, ``not a``."""
    """``a + b`` and the other arithmetic operators (bitwise ones are refused, with why)."""
    op = UNARYOPS.get(type(node.op))
    if op is None:
        raise c.error("'~' is not supported (use 'not' or '-')", node)
    operand = c.compile(node.operand, depth, bound)
    ofn = operand.fn
    loc = c.loc(node)

    if op is neg:

        def negative(scope: Mapping[str, Any]) -> Any:
            try:
                a = ofn(scope)
                ta = type(a)
                if ta is float or ta is int:  # what neg gives a number
                    return -a
                return op(a)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        return c.fold(negative, [operand])

    if op is not_:

        def negation(scope: Mapping[str, Any]) -> Any:
            try:
                a = ofn(scope)
                if a is True or a is False:  # what not_ gives a bool
                    return not a
                return op(a)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        return c.fold(negation, [operand])

    def unary(scope: Mapping[str, Any]) -> Any:
        try:
            return op(ofn(scope))
        except FunctionError as e:
            raise EvalError(e.message, loc) from None

    return c.fold(unary, [operand])


def compile_bool_op(c: Compiler, node: ast.BoolOp, depth: int, bound: bool) -> Compiled:
    """``a and b``, ``a or b`` (short-circuit; a Vec has no truth value)."""
    """``-a``, ``+a``, ``not a``."""
    values = [c.compile(v, depth, bound) for v in node.values]
    items = [(v.fn, c.loc(n)) for v, n in zip(values, node.values, strict=True)]

    def test(value: Any, loc: Location) -> bool:
        if value is True or value is False:
            return value
        try:
            return truth(value)
        except FunctionError as e:
            raise EvalError(e.message, loc) from None

    if isinstance(node.op, ast.And):

        def and_(scope: Mapping[str, Any]) -> bool:
            for fn, loc in items:  # all(...), short-circuit, without a call per bool
                value = fn(scope)
                if value is True:
                    continue
                if value is False or not test(value, loc):
                    return False
            return True

        return c.fold(and_, values)

    def or_(scope: Mapping[str, Any]) -> bool:
        for fn, loc in items:  # any(...), short-circuit, without a call per bool
            value = fn(scope)
            if value is False:
                continue
            if value is True or test(value, loc):
                return True
        return False

    return c.fold(or_, values)


def compile_compare(c: Compiler, node: ast.Compare, depth: int, bound: bool) -> Compiled:
    """A comparison chain ``a < b <= c``; strings compared with known words are checked."""
    """``a and b``, ``a or b`` (short-circuit; a Vec has no truth value)."""
    first = c.compile(node.left, depth, bound)
    parts = [first]
    chain: list[tuple[Comparison, Fn, Location]] = []
    prev: ast.AST = node.left
    for cmp, right_node in zip(node.ops, node.comparators, strict=True):
        entry = CMPOPS.get(type(cmp))
        if entry is None:
            symbol = "is not" if isinstance(cmp, ast.IsNot) else "is"
            better = "!=" if symbol == "is not" else "=="
            raise c.error(
                f"'{symbol}' is not supported (use '{better}')",
                c.source.op_loc(prev, right_node, symbol),
            )
        symbol, op = entry
        right = c.compile(right_node, depth, bound)
        _check_words(c, parts[-1], prev, type(cmp), right, right_node)
        parts.append(right)
        chain.append((op, right.fn, c.source.op_loc(prev, right_node, symbol)))
        prev = right_node
    ffn = first.fn

    if len(chain) == 1:
        op, rfn, loc = chain[0]
        symbol = CMP_SYMBOLS[type(node.ops[0])]
        ordered = _ORDERED.get(symbol)
        if ordered is not None:  # < <= > >=: two numbers compared here, the rest by op

            def order1(scope: Mapping[str, Any]) -> bool:
                a, b = ffn(scope), rfn(scope)
                ta, tb = type(a), type(b)
                if (ta is float or ta is int) and (tb is float or tb is int):
                    return ordered(a, b)
                try:
                    return op(a, b, scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return c.fold(order1, parts)

        name = first.name if first.name != "it" else None
        right = parts[1]
        if symbol in ("==", "!=") and name is not None and right.const:
            # referee == 'stop': the name read and the constant in line
            same = symbol == "=="
            k = right.value

            def equal_name(scope: Mapping[str, Any]) -> bool:
                try:
                    a = scope.root[name] if type(scope) is ItScope else scope[name]
                except KeyError:
                    a = ffn(scope)  # the name's own error
                ta = type(a)
                if ta is type(k) and (ta is str or ta is float or ta is int):
                    return (a == k) is same
                try:
                    return op(a, k, scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return Compiled(equal_name)

        items = getattr(rfn, "items", None)
        if symbol in ("in", "not in") and name is not None and items is not None:
            # rules_for in ['stop', ...]: the name read and the constant list in line (in_
            # only reads the list, so the list itself serves, not a copy)
            inside = symbol == "in"

            def in_name(scope: Mapping[str, Any]) -> bool:
                try:
                    a = scope.root[name] if type(scope) is ItScope else scope[name]
                except KeyError:
                    a = ffn(scope)  # the name's own error
                if type(a) is str:  # in_'s text-in-a-list case
                    budget = scope.budget  # type: ignore[attr-defined]
                    budget.left -= len(items) // COPIES_PER_STEP  # Budget.spend, inline
                    if budget.left < 0:
                        raise budget.error(loc)
                    return (a in items) is inside
                if a is None:  # in_ pays an item each and finds none only as none
                    budget = scope.budget  # type: ignore[attr-defined]
                    budget.left -= len(items)
                    if budget.left < 0:
                        raise budget.error(loc)
                    return (None in items) is inside
                try:
                    return op(a, list(items), scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return Compiled(in_name)

        if symbol in ("==", "!="):
            same = symbol == "=="

            def equal1(scope: Mapping[str, Any]) -> bool:
                a, b = ffn(scope), rfn(scope)
                ta = type(a)
                if ta is type(b) and (ta is str or ta is float or ta is int):  # equal's own test
                    return (a == b) is same
                try:
                    return op(a, b, scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return c.fold(equal1, parts)

        if symbol in ("in", "not in"):
            inside = symbol == "in"

            def in1(scope: Mapping[str, Any]) -> bool:
                a, b = ffn(scope), rfn(scope)
                if type(b) is list:
                    if type(a) is str:  # in_'s text-in-a-list case
                        budget = scope.budget  # type: ignore[attr-defined]
                        budget.left -= len(b) // COPIES_PER_STEP  # Budget.spend, inline
                        if budget.left < 0:
                            raise budget.error(loc)
                        return (a in b) is inside
                    if a is None:  # in_ pays an item each and finds none only as none
                        budget = scope.budget  # type: ignore[attr-defined]
                        budget.left -= len(b)
                        if budget.left < 0:
                            raise budget.error(loc)
                        return (None in b) is inside
                try:
                    return op(a, b, scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return c.fold(in1, parts)

        def compare1(scope: Mapping[str, Any]) -> bool:
            a, b = ffn(scope), rfn(scope)
            try:
                return op(a, b, scope.budget, loc)  # type: ignore[attr-defined]
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        return c.fold(compare1, parts)

    def compare(scope: Mapping[str, Any]) -> bool:
        left = ffn(scope)
        for op, rfn, loc in chain:
            right = rfn(scope)
            try:
                if not op(left, right, scope.budget, loc):  # type: ignore[attr-defined]
                    return False
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            left = right
        return True

    return c.fold(compare, parts)


def _plus_constant(k: float, left: bool, lfn: Fn, rfn: Fn, loc: Location) -> Fn:
    """``k + x`` (``left``) or ``x + k``, ``k`` a number constant: compile_bin_op's plus
    closure without the call for the constant."""
    if left:

        def plus_left(scope: Mapping[str, Any]) -> Any:
            b = rfn(scope)
            tb = type(b)
            if tb is float or tb is int:
                r = k + b
                if type(r) is float:
                    if r - r == 0.0:
                        return r
                elif -BIG <= r <= BIG:
                    return r
            try:
                return add(k, b)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        return plus_left

    def plus_right(scope: Mapping[str, Any]) -> Any:
        a = lfn(scope)
        ta = type(a)
        if ta is float or ta is int:
            r = a + k
            if type(r) is float:
                if r - r == 0.0:
                    return r
            elif -BIG <= r <= BIG:
                return r
        elif ta is list or ta is tuple or ta is str:  # plus pays for joining (nothing, here)
            scope.budget.spend(sum_steps(a, k), loc)  # type: ignore[attr-defined]
        try:
            return add(a, k)
        except FunctionError as e:
            raise EvalError(e.message, loc) from None

    return plus_right


def _with_constant(op: Any, fast: Any, k: float, left: bool, lfn: Fn, rfn: Fn, loc: Location) -> Fn:
    """The closure of ``k - x``/``k * x`` (``left``) or ``x - k``/``x * k``, ``k`` a number
    constant: compile_bin_op's arithmetic closure without the call for the constant."""
    if left:

        def constant_left(scope: Mapping[str, Any]) -> Any:
            try:
                b = rfn(scope)
                tb = type(b)
                if tb is float or tb is int:
                    r = fast(k, b)
                    if type(r) is float:
                        if r - r == 0.0:
                            return r
                    elif -BIG <= r <= BIG:
                        return r
                return op(k, b)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            except ZeroDivisionError:
                raise EvalError("division by zero", loc) from None
            except ArithmeticError:
                raise EvalError("the result is too large", loc) from None

        return constant_left

    def constant_right(scope: Mapping[str, Any]) -> Any:
        try:
            a = lfn(scope)
            ta = type(a)
            if ta is float or ta is int:
                r = fast(a, k)
                if type(r) is float:
                    if r - r == 0.0:
                        return r
                elif -BIG <= r <= BIG:
                    return r
            return op(a, k)
        except FunctionError as e:
            raise EvalError(e.message, loc) from None
        except ZeroDivisionError:
            raise EvalError("division by zero", loc) from None
        except ArithmeticError:
            raise EvalError("the result is too large", loc) from None

    return constant_right


CMP_SYMBOLS: dict[type, str] = {t: symbol for t, (symbol, _) in CMPOPS.items()}
_ORDERED: dict[str, Any] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


def _check_words(
    c: Compiler, left: Compiled, left_node: ast.AST, op: type, right: Compiled, right_node: ast.AST
) -> None:
    """Refuses a string literal compared with a value whose strings are known."""
    if op in (ast.Eq, ast.NotEq):
        pairs = [(left.vocab, right_node), (right.vocab, left_node)]
    elif op in (ast.In, ast.NotIn):
        pairs = [(left.vocab, right_node)]
    else:
        return
    for vocab, literal_node in pairs:
        if vocab is not None:
            for word, at in string_literals(literal_node):
                vocab.check(word, c.loc(at))


def compile_if_exp(c: Compiler, node: ast.IfExp, depth: int, bound: bool) -> Compiled:
    """``a if condition else b``."""
    """A comparison chain ``a < b <= c``; strings compared with known words are checked."""
    test = c.compile(node.test, depth, bound)
    body = c.compile(node.body, depth, bound)
    orelse = c.compile(node.orelse, depth, bound)
    tfn, bfn, efn = test.fn, body.fn, orelse.fn
    loc = c.loc(node.test)

    def ifexp(scope: Mapping[str, Any]) -> Any:
        cond = tfn(scope)
        if cond is not True and cond is not False:
            try:
                cond = truth(cond)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
        return bfn(scope) if cond else efn(scope)

    return c.fold(ifexp, [test, body, orelse])


# --- building values ----------------------------------------------------------------------


HANDLERS: dict[type, Handler] = {
    ast.BinOp: compile_bin_op,
    ast.UnaryOp: compile_unary_op,
    ast.BoolOp: compile_bool_op,
    ast.Compare: compile_compare,
    ast.IfExp: compile_if_exp,
}
"""The handlers of this module, by node type."""
