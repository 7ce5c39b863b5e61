"""Compiling the nodes that read or build values: constants, names, attributes, items,
slices, points ``(x, y)`` and lists.

Each ``compile_*`` function is the handler of one node type (see :data:`HANDLERS`); it checks
the node at compile time and returns the closure that evaluates it.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from typing import Any

from ..errors import EvalError, Location, hint
from ..geometry import Vec
from .budget import COPIES_PER_STEP, copy_steps
from .calls import Fn
from .compiler import ATTRS, CONSTANT_NAMES, Compiled, Compiler, Handler, attr_message, constant
from .library import FUNCTIONS, MAX_STRING, FunctionError, is_number, new_vec, show
from .operators import BIG, LISTS, as_index, item
from .scopes import ItScope
from .vocabulary import ATTRIBUTE_WORDS

__all__ = ["HANDLERS"]


def compile_constant(c: Compiler, node: ast.Constant, depth: int, bound: bool) -> Compiled:
    """A literal: numbers within any float, strings within the cap; no bytes, no complex."""
    v = node.value
    if isinstance(v, bool) or v is None:
        return constant(v)
    if isinstance(v, int):
        if not -BIG <= v <= BIG:
            raise c.error("this number is too large", node)
        return constant(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise c.error("this number is too large", node)
        return constant(v)
    if isinstance(v, str):
        if len(v) > MAX_STRING:
            raise c.error(f"strings may have at most {MAX_STRING:,} characters", node)
        return constant(v)
    if isinstance(v, complex):
        raise c.error("complex numbers are not supported", node)
    raise c.error(f"{type(v).__name__} literals are not supported", node)


def compile_name(c: Compiler, node: ast.Name, depth: int, bound: bool) -> Compiled:
    """A name the expression may read (``true``/``false``/``none``, ``it`` where bound)."""
    """A literal: numbers within any float, strings within the cap; no bytes, no complex."""
    name = node.id
    if name in CONSTANT_NAMES:
        return constant(CONSTANT_NAMES[name])
    if name.startswith("_"):
        raise c.error(f"names starting with '_' are not allowed ('{name}')", node)
    if not (bound and name == "it"):
        if name not in c.names:
            raise c.error(_unknown_name(c, name, bound), node)
        c.free.add(name)
    loc = c.loc(node)
    vocab = None if bound and name == "it" else c.vocabularies.get(name)
    # Inside a special form or a for_each the scope is an ItScope: ``it`` is its item and every
    # other name comes from its root (what ItScope.__getitem__ would find, without the calls).
    if name == "it":

        def lookup_it(scope: Mapping[str, Any]) -> Any:
            if type(scope) is ItScope:
                return scope.item
            try:
                return scope[name]
            except KeyError:
                raise EvalError(f"'{name}' has no value here", loc) from None

        lookup_it.reads_it = True  # type: ignore[attr-defined]  # calls may read it in line
        return Compiled(lookup_it, vocab=vocab, name=name)

    def lookup(scope: Mapping[str, Any]) -> Any:
        try:
            if type(scope) is ItScope:
                return scope.root[name]
            return scope[name]
        except KeyError:
            raise EvalError(f"'{name}' has no value here", loc) from None

    lookup.reads_name = name  # type: ignore[attr-defined]  # calls may read it in line
    return Compiled(lookup, vocab=vocab, name=name)


def _unknown_name(c: Compiler, name: str, bound: bool) -> str:
    if name in FUNCTIONS:
        return f"'{name}' is a function; call it like {FUNCTIONS[name].signature}"
    known = set(c.names) | ({"it"} if bound else set())
    if name == "it":
        return (
            "'it' is only defined where there is an item: in a for_each task's at:, when: "
            "and key:, in a rank's by:, and inside by=, where= and to= arguments"
        )
    return f"unknown name '{name}'" + hint(name, known)


def compile_attribute(c: Compiler, node: ast.Attribute, depth: int, bound: bool) -> Compiled:
    """``obj.attr``: ``x``/``y`` of a Vec, or an attribute a world type whitelists."""
    attr = node.attr
    loc = c.source.end_loc(node, len(attr))
    if attr.startswith("_"):
        raise c.error(f"attributes starting with '_' are not allowed ('{attr}')", loc)
    value = c.compile(node.value, depth, bound)
    vfn = value.fn
    index = _XY.get(attr)
    # The types whose EXPR_ATTRS whitelist this name; nothing else is ever read.
    owners = frozenset(t for t, allowed in ATTRS.items() if attr in allowed)
    read = operator.attrgetter(attr)
    step: _Step = (attr, loc, index, owners, read)
    base = value.path if value.path is not None else None
    if base is None and value.name is not None:
        base = (value.name, c.loc(node.value), ())
    if base is not None:  # a chain name.a.b...: one closure reads it all
        name, nloc, steps = base
        result = Compiled(_chain(name, nloc, (*steps, step)))
        result.path = (name, nloc, (*steps, step))
        if index is None:
            result.vocab = ATTRIBUTE_WORDS.get(attr)
        return result
    if index is not None:

        def vec_part(scope: Mapping[str, Any]) -> Any:
            obj = vfn(scope)
            if type(obj) is Vec:
                return obj[index]
            raise EvalError(attr_message(obj, attr), loc)

        return c.fold(vec_part, [value])

    def get(scope: Mapping[str, Any]) -> Any:
        obj = vfn(scope)
        if type(obj) in owners:
            r = read(obj)
            return list(r) if type(r) is tuple else r
        raise EvalError(attr_message(obj, attr), loc)

    result = c.fold(get, [value])
    result.vocab = ATTRIBUTE_WORDS.get(attr)
    return result


_XY = {"x": 0, "y": 1}
_Step = tuple[str, Location, "int | None", frozenset[type], Callable[[Any], Any]]
"""One attribute of a chain: its name, where it is, 0/1 for a Vec's x/y (else None), the
types that whitelist it and its reader."""


def _chain(name: str, nloc: Location, steps: tuple[_Step, ...]) -> Fn:
    """The closure of ``name.a.b...``: the name's lookup and each attribute's, in one call.

    Exactly what the nested closures do (the same values, the same errors in the same order),
    without a call per node: the name as :func:`compile_name` reads it, then each attribute as
    :func:`compile_attribute` does.
    """
    it = name == "it"

    if len(steps) == 1 and steps[0][2] is None:  # name.attr: ball.pos, it.pos, field.width
        attr, loc, _, owners, read = steps[0]

        def name_attr(scope: Mapping[str, Any]) -> Any:
            try:
                if type(scope) is ItScope:
                    obj = scope.item if it else scope.root[name]
                else:
                    obj = scope[name]
            except KeyError:
                raise EvalError(f"'{name}' has no value here", nloc) from None
            if type(obj) in owners:
                r = read(obj)
                return list(r) if type(r) is tuple else r
            raise EvalError(attr_message(obj, attr), loc)

        # calls may read it in line: (the name, whether it is 'it', its owners, the reader)
        name_attr.reads_attr = (name, it, owners, read)  # type: ignore[attr-defined]
        return name_attr

    def chain(scope: Mapping[str, Any]) -> Any:
        try:
            if type(scope) is ItScope:
                obj = scope.item if it else scope.root[name]
            else:
                obj = scope[name]
        except KeyError:
            raise EvalError(f"'{name}' has no value here", nloc) from None
        for attr, loc, index, owners, read in steps:
            if index is not None:
                if type(obj) is not Vec:
                    raise EvalError(attr_message(obj, attr), loc)
                obj = obj[index]
            elif type(obj) in owners:
                obj = read(obj)
                if type(obj) is tuple:
                    obj = list(obj)
            else:
                raise EvalError(attr_message(obj, attr), loc)
        return obj

    return chain


def compile_subscript(c: Compiler, node: ast.Subscript, depth: int, bound: bool) -> Compiled:
    """``xs[i]`` (a list item or a Vec part) or ``xs[a:b:c]``."""
    """``obj.attr``: ``x``/``y`` of a Vec, or an attribute a world type whitelists."""
    value = c.compile(node.value, depth, bound)
    vfn = value.fn
    vloc = c.loc(node.value)
    if isinstance(node.slice, ast.Slice):
        return _slice(c, node.slice, value, vloc, depth, bound)
    sl = node.slice
    if isinstance(sl, ast.Constant) and isinstance(sl.value, str):
        if sl.value.startswith("_"):
            raise c.error("names starting with '_' are not allowed", sl)
        raise c.error(f"expected a number as index, got string {sl.value!r}", sl)
    index = c.compile(sl, depth, bound)
    ifn = index.fn
    iloc = c.loc(sl)

    name = value.name if value.name != "it" else None
    if name is not None and not index.const:  # spots[2 + index_of(threats, it)]

        def name_item(scope: Mapping[str, Any]) -> Any:
            try:
                xs = scope.root[name] if type(scope) is ItScope else scope[name]
            except KeyError:
                xs = vfn(scope)  # the name's own error
            i = ifn(scope)
            if type(xs) is list and type(i) is int and -len(xs) <= i < len(xs):
                return xs[i]
            try:
                return item(xs, i)
            except FunctionError as e:
                raise EvalError(e.message, iloc if e.arg == "index" else vloc) from None

        return Compiled(name_item)

    if index.const and type(index.value) is int and not value.const:  # xs[2]: a list item
        k = index.value

        def item_at(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            if type(xs) is list and -len(xs) <= k < len(xs):  # item's own answer
                return xs[k]
            try:
                return item(xs, k)
            except FunctionError as e:
                raise EvalError(e.message, iloc if e.arg == "index" else vloc) from None

        return Compiled(item_at)

    def item_(scope: Mapping[str, Any]) -> Any:
        xs = vfn(scope)
        i = ifn(scope)
        if type(xs) is list and type(i) is int and -len(xs) <= i < len(xs):  # item's own answer
            return xs[i]
        try:
            return item(xs, i)
        except FunctionError as e:
            raise EvalError(e.message, iloc if e.arg == "index" else vloc) from None

    return c.fold(item_, [value, index])


def _slice(
    c: Compiler, sl: ast.Slice, value: Compiled, vloc: Location, depth: int, bound: bool
) -> Compiled:
    """``xs[i]`` (a list item or a Vec part) or ``xs[a:b:c]``."""
    vfn = value.fn
    parts = []
    for part in (sl.lower, sl.upper, sl.step):
        parts.append(constant(None) if part is None else c.compile(part, depth, bound))
    lo, hi, st = (p.fn for p in parts)
    locs = [vloc if p is None else c.loc(p) for p in (sl.lower, sl.upper, sl.step)]

    def bound_of(v: Any, k: int) -> int | None:
        if v is None:
            return None
        try:
            return as_index(v, "a slice bound")
        except FunctionError as e:
            raise EvalError(e.message, locs[k]) from None

    def slice_(scope: Mapping[str, Any]) -> Any:
        xs = vfn(scope)
        a, b, step = bound_of(lo(scope), 0), bound_of(hi(scope), 1), bound_of(st(scope), 2)
        if type(xs) not in LISTS:
            raise EvalError(f"cannot slice {show(xs)} (only lists can be sliced)", vloc)
        if step == 0:
            raise EvalError("the slice step cannot be zero", locs[2])
        r = list(xs[a:b:step])
        scope.budget.spend(copy_steps(len(r)), vloc)  # type: ignore[attr-defined]
        return r

    if all(p.const for p in parts):  # xs[2:], xs[:2]: the bounds known now
        try:
            ca, cb, cs = (bound_of(p.value, k) for k, p in enumerate(parts))
        except EvalError:
            return Compiled(slice_)  # a bad bound: the error at run time, in its place
        if cs == 0:
            return Compiled(slice_)

        def const_slice(scope: Mapping[str, Any]) -> Any:
            xs = vfn(scope)
            if type(xs) not in LISTS:
                raise EvalError(f"cannot slice {show(xs)} (only lists can be sliced)", vloc)
            r = list(xs[ca:cb:cs])
            budget = scope.budget  # type: ignore[attr-defined]
            budget.left -= len(r) // COPIES_PER_STEP  # Budget.spend(copy_steps(...)), inline
            if budget.left < 0:
                raise budget.error(vloc)
            return r

        return Compiled(const_slice)

    return Compiled(slice_)


# --- operators ----------------------------------------------------------------------------


def compile_tuple(c: Compiler, node: ast.Tuple, depth: int, bound: bool) -> Compiled:
    """``(x, y)``: a point from two numbers (no other tuples)."""
    if len(node.elts) != 2 or any(isinstance(e, ast.Starred) for e in node.elts):
        raise c.error(
            f"(a, b) makes a point from two numbers; a tuple of {len(node.elts)} is not "
            "allowed (use [...] for a list)",
            node,
        )
    xs = c.compile(node.elts[0], depth, bound)
    ys = c.compile(node.elts[1], depth, bound)
    xfn, yfn = xs.fn, ys.fn
    xloc, yloc = c.loc(node.elts[0]), c.loc(node.elts[1])

    def point(scope: Mapping[str, Any]) -> Vec:
        x, y = xfn(scope), yfn(scope)
        if not is_number(x):
            raise EvalError(f"a point (x, y) needs a number for x, got {show(x)}", xloc)
        if not is_number(y):
            raise EvalError(f"a point (x, y) needs a number for y, got {show(y)}", yloc)
        return new_vec(float(x), float(y))

    return c.fold(point, [xs, ys])


def compile_list(c: Compiler, node: ast.List, depth: int, bound: bool) -> Compiled:
    """``[a, b, ...]``."""
    """``(x, y)``: a point from two numbers (no other tuples)."""
    compiled = [c.compile(e, depth, bound) for e in node.elts]
    elts = [e.fn for e in compiled]
    if all(e.const for e in compiled):  # ['stop', 'halt']: a new list of the same items
        values = [e.value for e in compiled]

        def constant_list(scope: Mapping[str, Any]) -> list[Any]:
            return list(values)

        constant_list.items = values  # type: ignore[attr-defined]  # for read-only uses
        return Compiled(constant_list)

    if len(elts) == 1:  # small lists without the comprehension's own call
        (e0,) = elts

        def list1(scope: Mapping[str, Any]) -> list[Any]:
            return [e0(scope)]

        return Compiled(list1)
    if len(elts) == 2:
        e0, e1 = elts

        def list2(scope: Mapping[str, Any]) -> list[Any]:
            return [e0(scope), e1(scope)]

        return Compiled(list2)
    if len(elts) == 3:
        e0, e1, e2 = elts

        def list3(scope: Mapping[str, Any]) -> list[Any]:
            return [e0(scope), e1(scope), e2(scope)]

        return Compiled(list3)

    def list_(scope: Mapping[str, Any]) -> list[Any]:
        return [e(scope) for e in elts]

    return Compiled(list_)


HANDLERS: dict[type, Handler] = {
    ast.Constant: compile_constant,
    ast.Name: compile_name,
    ast.Attribute: compile_attribute,
    ast.Subscript: compile_subscript,
    ast.Tuple: compile_tuple,
    ast.List: compile_list,
}
"""The handlers of this module, by node type."""
