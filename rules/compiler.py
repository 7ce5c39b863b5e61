"""The expression compiler: a whitelisted Python syntax tree in, nested closures out.

One handler per allowed node type (``_Name``, ``_Call``, ...); any other node is refused with
a message saying what to write instead. Sub-trees whose parts are all constants are folded at
compile time. Locations come from :class:`rules.sourcemap.SourceMap`, call arguments are bound
by :mod:`rules.calls`, operators live in :mod:`rules.operators`.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Mapping
from typing import Any

from .budget import Budget, copy_steps
from .calls import Fn, bind_arguments, call_closure, lazy_thunk, list_thunk
from .errors import EvalError, Location, RuleError, hint
from .geometry import Vec
from .library import (
    FUNCTIONS,
    MAX_STRING,
    FunctionError,
    is_number,
    new_vec,
    show,
    truth,
    type_name,
)
from .operators import (
    BAD_BINOPS,
    BIG,
    BINOPS,
    CMPOPS,
    LISTS,
    UNARYOPS,
    Comparison,
    add,
    as_index,
    item,
    sum_steps,
)
from .scopes import BudgetScope
from .sourcemap import SourceMap
from .vocabulary import ATTRIBUTE_WORDS, Vocabulary, string_literals
from .world import EXPOSED_TYPES

__all__ = ["MAX_DEPTH", "Compiled", "Compiler"]

MAX_DEPTH = 100
"""Deepest allowed nesting of the syntax tree."""

ATTRS: dict[type, frozenset[str]] = {t: t.EXPR_ATTRS for t in EXPOSED_TYPES}  # type: ignore[attr-defined]
"""The attributes expressions may read, per world type (plus ``x``/``y`` on Vec)."""
CONSTANT_NAMES: dict[str, Any] = {"true": True, "false": False, "none": None}

_NO_COMPREHENSIONS = "comprehensions are not allowed; use map(xs, to=...) or filter(xs, where=...)"
DISALLOWED: dict[type, str] = {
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
"""Syntax the language refuses, with what to write instead."""


class Compiled:
    """A compiled node: its closure, its value when it is a compile-time constant, and the
    strings it can give when they are known (a :class:`Vocabulary`)."""

    __slots__ = ("const", "fn", "value", "vocab")

    def __init__(
        self, fn: Fn, const: bool = False, value: Any = None, vocab: Vocabulary | None = None
    ) -> None:
        self.fn = fn
        self.const = const
        self.value = value
        self.vocab = vocab


def constant(value: Any) -> Compiled:
    """A compiled constant."""

    def const(scope: Mapping[str, Any]) -> Any:
        return value

    return Compiled(const, True, value)


def attr_message(obj: Any, attr: str) -> str:
    """Why ``obj`` has no attribute ``attr``, listing those it has."""
    t = type(obj)
    if t is Vec:
        return f"Vec has no attribute '{attr}' (has: x, y)"
    allowed = ATTRS.get(t)
    if allowed is not None:
        return f"{t.__name__} has no attribute '{attr}' (has: {', '.join(sorted(allowed))})"
    return f"{type_name(obj)} has no attribute '{attr}' ({show(obj)} has no attributes)"


class Compiler:
    """Compiles one expression's syntax tree.

    Args:
        source: Positions of the expression's text in the file.
        names: Names the expression may read.
        fold_budget: What constant folding may spend (shared by a file's expressions, so
            loading is bounded too); past it, constants are computed at run time instead.
        vocabularies: Name -> the strings its value can take (``referee``, a decision), so
            that comparing it with an unknown string literal is a load error.

    Attributes:
        free: The names the compiled expression reads (filled in while compiling).
        size: Nodes compiled that run at run time (folded constants cost nothing): the steps
            one evaluation costs.
    """

    def __init__(
        self,
        source: SourceMap,
        names: frozenset[str],
        fold_budget: Budget | None = None,
        vocabularies: Mapping[str, Vocabulary] | None = None,
    ) -> None:
        self.source = source
        self.names = names
        self.vocabularies = vocabularies or {}
        self.free: set[str] = set()
        self.size = 0
        self._fold_scope = BudgetScope({}, fold_budget or Budget())

    def loc(self, node: ast.AST) -> Location:
        return self.source.loc(node)

    def error(self, message: str, where: ast.AST | Location) -> RuleError:
        return RuleError(message, where if isinstance(where, Location) else self.loc(where))

    def compile(self, node: ast.AST, depth: int, bound: bool) -> Compiled:
        """Compiles ``node``; ``bound`` tells whether ``it`` is defined here."""
        if depth > MAX_DEPTH:
            raise self.error(
                f"the expression nests too deeply (more than {MAX_DEPTH} levels)", node
            )
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            message = DISALLOWED.get(type(node), f"{type(node).__name__} is not allowed here")
            raise self.error(message, node)
        result: Compiled = method(node, depth + 1, bound)
        if not result.const:
            self.size += 1
        return result

    def _fold(self, fn: Fn, parts: list[Compiled]) -> Compiled:
        """Folds ``fn`` to a constant when all its parts are constants and it evaluates cleanly."""
        if all(p.const for p in parts):
            try:
                return constant(fn(self._fold_scope))
            except (EvalError, FunctionError):
                pass
        return Compiled(fn)

    # --- leaves -------------------------------------------------------------------------------

    def _Constant(self, node: ast.Constant, depth: int, bound: bool) -> Compiled:
        v = node.value
        if isinstance(v, bool) or v is None:
            return constant(v)
        if isinstance(v, int):
            if not -BIG <= v <= BIG:
                raise self.error("this number is too large", node)
            return constant(v)
        if isinstance(v, float):
            if not math.isfinite(v):
                raise self.error("this number is too large", node)
            return constant(v)
        if isinstance(v, str):
            if len(v) > MAX_STRING:
                raise self.error(f"strings may have at most {MAX_STRING:,} characters", node)
            return constant(v)
        if isinstance(v, complex):
            raise self.error("complex numbers are not supported", node)
        raise self.error(f"{type(v).__name__} literals are not supported", node)

    def _Name(self, node: ast.Name, depth: int, bound: bool) -> Compiled:
        name = node.id
        if name in CONSTANT_NAMES:
            return constant(CONSTANT_NAMES[name])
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

        return Compiled(
            lookup, vocab=None if bound and name == "it" else self.vocabularies.get(name)
        )

    def _unknown_name(self, name: str, bound: bool) -> str:
        if name in FUNCTIONS:
            return f"'{name}' is a function; call it like {FUNCTIONS[name].signature}"
        known = set(self.names) | ({"it"} if bound else set())
        if name == "it":
            return (
                "'it' is only defined where there is an item: in a for_each task's at:, when: "
                "and key:, in a rank's by:, and inside by=, where= and to= arguments"
            )
        return f"unknown name '{name}'" + hint(name, known)

    # --- reading values -----------------------------------------------------------------------

    def _Attribute(self, node: ast.Attribute, depth: int, bound: bool) -> Compiled:
        attr = node.attr
        loc = self.source.end_loc(node, len(attr))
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
                raise EvalError(attr_message(obj, attr), loc)

            return self._fold(vec_part, [value])
        # The types whose EXPR_ATTRS whitelist this name; nothing else is ever read.
        owners = frozenset(t for t, allowed in ATTRS.items() if attr in allowed)
        read = operator.attrgetter(attr)

        def get(scope: Mapping[str, Any]) -> Any:
            obj = vfn(scope)
            if type(obj) in owners:
                r = read(obj)
                return list(r) if type(r) is tuple else r
            raise EvalError(attr_message(obj, attr), loc)

        result = self._fold(get, [value])
        result.vocab = ATTRIBUTE_WORDS.get(attr)
        return result

    def _Subscript(self, node: ast.Subscript, depth: int, bound: bool) -> Compiled:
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

        def item_(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            i = ifn(scope)
            try:
                return item(xs, i)
            except FunctionError as e:
                raise EvalError(e.message, iloc if e.arg == "index" else vloc) from None

        return self._fold(item_, [value, index])

    def _slice(
        self, sl: ast.Slice, value: Compiled, vloc: Location, depth: int, bound: bool
    ) -> Compiled:
        vfn = value.fn
        parts = []
        for part in (sl.lower, sl.upper, sl.step):
            parts.append(constant(None) if part is None else self.compile(part, depth, bound))
        lo, hi, st = (p.fn for p in parts)
        locs = [vloc if p is None else self.loc(p) for p in (sl.lower, sl.upper, sl.step)]

        def bound_of(v: Any, k: int) -> int | None:
            if v is None:
                return None
            try:
                return as_index(v, "a slice bound")
            except FunctionError as e:
                raise EvalError(e.message, locs[k]) from None

        def slice_(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            a, b, c = bound_of(lo(scope), 0), bound_of(hi(scope), 1), bound_of(st(scope), 2)
            if type(xs) not in LISTS:
                raise EvalError(f"cannot slice {show(xs)} (only lists can be sliced)", vloc)
            if c == 0:
                raise EvalError("the slice step cannot be zero", locs[2])
            r = list(xs[a:b:c])
            scope.budget.spend(copy_steps(len(r)), vloc)  # type: ignore[attr-defined]
            return r

        return Compiled(slice_)

    # --- operators ----------------------------------------------------------------------------

    def _BinOp(self, node: ast.BinOp, depth: int, bound: bool) -> Compiled:
        entry = BINOPS.get(type(node.op))
        if entry is None:
            message = BAD_BINOPS.get(type(node.op), "this operator is not supported")
            symbol = message.split("'")[1] if "'" in message else ""
            raise self.error(message, self.source.op_loc(node.left, node.right, symbol))
        symbol, op = entry
        left = self.compile(node.left, depth, bound)
        right = self.compile(node.right, depth, bound)
        lfn, rfn = left.fn, right.fn
        loc = self.source.op_loc(node.left, node.right, symbol)

        if op is add:

            def plus(scope: Mapping[str, Any]) -> Any:
                a, b = lfn(scope), rfn(scope)
                ta = type(a)
                if ta is list or ta is tuple or ta is str:  # joining lists or strings: pay
                    scope.budget.spend(sum_steps(a, b), loc)  # type: ignore[attr-defined]
                try:
                    return add(a, b)
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return self._fold(plus, [left, right])

        def binop(scope: Mapping[str, Any]) -> Any:
            try:
                return op(lfn(scope), rfn(scope))
            except FunctionError as e:
                raise EvalError(e.message, loc) from None
            except ZeroDivisionError:
                raise EvalError("division by zero", loc) from None
            except ArithmeticError:
                raise EvalError("the result is too large", loc) from None

        return self._fold(binop, [left, right])

    def _UnaryOp(self, node: ast.UnaryOp, depth: int, bound: bool) -> Compiled:
        op = UNARYOPS.get(type(node.op))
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

    def _BoolOp(self, node: ast.BoolOp, depth: int, bound: bool) -> Compiled:
        values = [self.compile(v, depth, bound) for v in node.values]
        items = [(v.fn, self.loc(n)) for v, n in zip(values, node.values, strict=True)]

        def test(value: Any, loc: Location) -> bool:
            if value is True or value is False:
                return value
            try:
                return truth(value)
            except FunctionError as e:
                raise EvalError(e.message, loc) from None

        if isinstance(node.op, ast.And):

            def and_(scope: Mapping[str, Any]) -> bool:
                return all(test(fn(scope), loc) for fn, loc in items)

            return self._fold(and_, values)

        def or_(scope: Mapping[str, Any]) -> bool:
            return any(test(fn(scope), loc) for fn, loc in items)

        return self._fold(or_, values)

    def _Compare(self, node: ast.Compare, depth: int, bound: bool) -> Compiled:
        first = self.compile(node.left, depth, bound)
        parts = [first]
        chain: list[tuple[Comparison, Fn, Location]] = []
        prev: ast.AST = node.left
        for cmp, right_node in zip(node.ops, node.comparators, strict=True):
            entry = CMPOPS.get(type(cmp))
            if entry is None:
                symbol = "is not" if isinstance(cmp, ast.IsNot) else "is"
                better = "!=" if symbol == "is not" else "=="
                raise self.error(
                    f"'{symbol}' is not supported (use '{better}')",
                    self.source.op_loc(prev, right_node, symbol),
                )
            symbol, op = entry
            right = self.compile(right_node, depth, bound)
            self._check_words(parts[-1], prev, type(cmp), right, right_node)
            parts.append(right)
            chain.append((op, right.fn, self.source.op_loc(prev, right_node, symbol)))
            prev = right_node
        ffn = first.fn

        if len(chain) == 1:
            op, rfn, loc = chain[0]

            def compare1(scope: Mapping[str, Any]) -> bool:
                a, b = ffn(scope), rfn(scope)
                try:
                    return op(a, b, scope.budget, loc)  # type: ignore[attr-defined]
                except FunctionError as e:
                    raise EvalError(e.message, loc) from None

            return self._fold(compare1, parts)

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

        return self._fold(compare, parts)

    def _check_words(
        self, left: Compiled, left_node: ast.AST, op: type, right: Compiled, right_node: ast.AST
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
                    vocab.check(word, self.loc(at))

    def _IfExp(self, node: ast.IfExp, depth: int, bound: bool) -> Compiled:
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

    # --- building values ----------------------------------------------------------------------

    def _Tuple(self, node: ast.Tuple, depth: int, bound: bool) -> Compiled:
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

    def _List(self, node: ast.List, depth: int, bound: bool) -> Compiled:
        elts = [self.compile(e, depth, bound).fn for e in node.elts]

        def list_(scope: Mapping[str, Any]) -> list[Any]:
            return [e(scope) for e in elts]

        return Compiled(list_)

    def _Call(self, node: ast.Call, depth: int, bound: bool) -> Compiled:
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
            if name in self.names or name in CONSTANT_NAMES or (bound and name == "it"):
                raise self.error(f"'{name}' is not a function", node.func)
            raise self.error(f"unknown function '{name}'" + hint(name, FUNCTIONS), node.func)
        for a in node.args:
            if isinstance(a, ast.Starred):
                raise self.error("'*' unpacking is not allowed", a)
        for k in node.keywords:
            if k.arg is None:
                raise self.error("'**' unpacking is not allowed", k)
        given = bind_arguments(f, node, self.error)
        loc = self.loc(node)
        arg_locs: dict[str | None, Location] = {None: loc}
        thunks: list[Fn] = []
        parts: list[Compiled] = []
        lazy = False
        for i, p in enumerate(f.params):
            arg = given.get(p.name)
            if f.varargs and i == 0:
                assert isinstance(arg, list)
                elts = [self.compile(a, depth, bound) for a in arg]
                parts.extend(elts)
                thunks.append(list_thunk([e.fn for e in elts]))
                continue
            if arg is None:
                thunks.append(constant(p.default).fn)
                continue
            assert isinstance(arg, ast.AST)
            arg_locs[p.name] = self.loc(arg)
            choices = f.choices.get(p.name)
            if choices is not None:
                words = Vocabulary(f"a value of {f.name}()'s {p.name}", choices)
                for word, at in string_literals(arg):
                    words.check(word, self.loc(at))
            if p.lazy:
                lazy = True
                before = self.size
                sub = self.compile(arg, depth, True)
                thunks.append(lazy_thunk(sub.fn, max(self.size - before, 1), loc))
            else:
                c = self.compile(arg, depth, bound)
                parts.append(c)
                thunks.append(c.fn)
        if f.needs_field and "field" in self.names:
            self.free.add("field")
        fn = call_closure(f, thunks, loc, arg_locs)
        result = self._fold(fn, parts) if f.pure and not lazy else Compiled(fn)
        if f.returns is not None:
            result.vocab = Vocabulary(f"what {f.name}() gives", f.returns)
        return result
