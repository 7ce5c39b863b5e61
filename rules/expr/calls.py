"""Calls to library functions: arguments bound at compile time, closures that run the call.

:func:`bind_arguments` matches a call's arguments to the function's declared parameters (so a
wrong call is a load error); :func:`call_closure` builds the closure that evaluates the
arguments, calls the implementation and turns its failures into located errors.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ..errors import EvalError, Location, RuleError, hint
from ..geometry import Vec
from ..world import Ball, FieldGeometry, Robot
from .budget import ITEM_STEPS, Budget, char_steps, copy_steps
from .library import Function, FunctionError, show
from .operators import finite
from .scopes import ItScope

__all__ = ["Fn", "bind_arguments", "call_closure", "lazy_thunk", "list_thunk", "sizes"]

Fn = Callable[[Mapping[str, Any]], Any]
"""A compiled expression: reads names from a scope, returns a value."""
ErrorAt = Callable[[str, ast.AST], RuleError]

"""Makes the compile error for a message at a node."""


def bind_arguments(f: Function, node: ast.Call, error: ErrorAt) -> dict[str, Any]:
    """Matches the call's arguments to the function's parameters (compile-time checks).

    Returns:
        Parameter name -> argument node (a list of nodes for a varargs parameter).

    Raises:
        RuleError: Too many, missing, unknown or repeated arguments, located at the culprit.
    """
    given: dict[str, Any] = {}
    if f.varargs:
        if not node.args:
            raise error(f"{f.name}() needs at least one value: {f.signature}", node)
        given[f.params[0].name] = list(node.args)
    else:
        positional = f.positional
        if len(node.args) > len(positional):
            n = len(positional)
            raise error(
                f"{f.name}() takes {n} positional argument{'s' * (n != 1)}, got "
                f"{len(node.args)}: {f.signature}",
                node.args[n],
            )
        for p, a in zip(positional, node.args, strict=False):
            given[p.name] = a
    keywords = f.keywords
    for k in node.keywords:
        if k.arg is None:
            raise error("'**' unpacking is not allowed", k)
        if k.arg not in keywords:
            extra = hint(k.arg, keywords, label="takes")
            if not keywords:
                extra = " (it takes no keyword arguments)"
            raise error(f"{f.name}() has no keyword argument '{k.arg}'{extra}", k)
        if k.arg in given:
            raise error(f"{f.name}() got '{k.arg}' twice", k)
        given[k.arg] = k.value
    for p in f.params:
        if p.required and p.name not in given:
            what = f"the keyword argument {p.name}=..." if p.lazy else f"'{p.name}'"
            raise error(f"{f.name}() needs {what}: {f.signature}", node)
    return given


def list_thunk(fns: list[Fn]) -> Fn:
    """The closure giving the list of the values of ``fns`` (a varargs parameter); its
    ``elements`` attribute holds ``fns``, for :func:`call_closure`'s own closures."""

    def values(scope: Mapping[str, Any]) -> list[Any]:
        return [f(scope) for f in fns]

    values.elements = tuple(fns)  # type: ignore[attr-defined]
    return values


def lazy_thunk(sub: Fn, steps: int, loc: Location) -> Fn:
    """Turns a compiled special-form argument into a maker of ``key(item)`` callables.

    Each ``key(item)`` spends ``steps`` (the sub-expression's size) plus :data:`ITEM_STEPS`
    from the frame's budget, then evaluates ``sub`` with ``it`` bound to the item. One
    :class:`ItScope` serves all the items of one call, its ``item`` rebound each time: a
    ``key`` runs one item at a time (nothing in the language can call it from inside its own
    sub-expression) and no value keeps a scope, so this is the scope a fresh one would be.
    """
    steps += ITEM_STEPS

    def make(scope: Mapping[str, Any]) -> Callable[[Any], Any]:
        budget = scope.budget  # type: ignore[attr-defined]
        if type(budget) is not Budget:
            spend = budget.spend

            def key_any(item: Any) -> Any:
                spend(steps, loc)
                return sub(ItScope(scope, item, budget))

            return key_any

        inner = ItScope(scope, None, budget)  # one scope for every item, rebound per item

        def key(item: Any) -> Any:
            budget.left -= steps  # Budget.spend, inline
            if budget.left < 0:
                raise budget.error(loc)
            inner.item = item
            return sub(inner)

        return key

    make.sub = sub  # type: ignore[attr-defined]  # for call_closure's own map(...) closures
    make.steps = steps  # type: ignore[attr-defined]
    return make


def _field_of(scope: Mapping[str, Any]) -> FieldGeometry:
    try:
        f = scope.root["field"] if type(scope) is ItScope else scope["field"]
    except KeyError:
        raise FunctionError("the field geometry ('field') is not available here") from None
    if type(f) is not FieldGeometry:
        raise FunctionError(f"'field' must be the field geometry, got {show(f)}")
    return f


def _convert(
    e: Exception, name: str, loc: Location, arg_locs: dict[str | None, Location]
) -> Exception:
    """The EvalError to raise for an exception from a library call (EvalError passes through)."""
    if isinstance(e, EvalError | RecursionError | MemoryError):
        return e
    if isinstance(e, FunctionError):
        return EvalError(f"{name}(): {e.message}", arg_locs.get(e.arg, loc))
    if isinstance(e, RuleError):
        return EvalError(e.message, e.location or loc)
    return EvalError(f"{name}(): {e}", loc)


def sizes(args: Sequence[Any], varargs: bool = False) -> int:
    """What a call that visits its arguments' items costs: a step per item of its list
    arguments (and, for varargs, of the lists among its values), ``char_steps`` for text."""
    n = 0
    for a in args:
        t = type(a)
        if t is list or t is tuple:
            n += len(a)
        elif t is str:
            n += char_steps(len(a))
    if varargs and args:
        for v in args[0]:
            t = type(v)
            if t is list or t is tuple:
                n += len(v)
            elif t is str:
                n += char_steps(len(v))
    return n


def _checked(r: Any, args: Sequence[Any], budget: Any, loc: Location, name: str) -> Any:
    """``r`` after checking it is finite and paying for a list or string the call built."""
    tr = type(r)
    if tr is Vec:
        if r.x - r.x == 0.0 and r.y - r.y == 0.0:  # finite (NaN and inf give NaN)
            return r
    elif tr is list or tr is str:
        for a in args:  # a list it was given is not a list it built
            if r is a:
                return r
        budget.spend(copy_steps(len(r)) if tr is list else char_steps(len(r)), loc)
        return r
    elif tr is not float:
        return r
    try:
        finite(r)
    except FunctionError as e:
        raise EvalError(f"{name}(): {e.message}", loc) from None
    return r


_SIZED = frozenset({list, tuple, str})
"""Types whose size a call pays for."""


def call_closure(
    f: Function, thunks: list[Fn], loc: Location, arg_locs: dict[str | None, Location]
) -> Fn:
    """The closure that evaluates the arguments' ``thunks`` and calls ``f``.

    The call first pays for its work (``f.work``, by default the sizes of its list and
    string arguments), then for any list or string it returns; results are checked finite.
    Calls of one, two or three arguments get closures of their own (the common case, fast).

    Args:
        f: The library function.
        thunks: One closure per declared parameter, in order (defaults already filled in).
        loc: Where the call is.
        arg_locs: Where each argument is, by parameter name, so errors can point at it.
    """
    impl = f.impl
    name = f.name
    work = f.work
    varargs = f.varargs

    if not f.needs_field and not varargs and work is None and len(thunks) == 1:
        (t0,) = thunks

        def call1(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            if type(a) in _SIZED:
                scope.budget.spend(sizes((a,)), loc)  # type: ignore[attr-defined]
            try:
                r = impl(a)
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None
            tr = type(r)
            if tr is float:
                if r - r == 0.0:
                    return r
            elif tr is Vec and r.x - r.x == 0.0 and r.y - r.y == 0.0:  # _checked's own answer
                return r
            return _checked(r, (a,), scope.budget, loc, name)  # type: ignore[attr-defined]

        return call1

    if not f.needs_field and not varargs and work is None and len(thunks) == 2:
        t0, t1 = thunks
        if name == "dist":  # the commonest call of a frame: a closure of its own
            return _dist2(impl, t0, t1, loc, arg_locs)
        point_of = getattr(getattr(t1, "sub", None), "fixed_point", None)
        if name == "map" and point_of is not None:
            return _map_dist(impl, t0, t1, point_of, loc, arg_locs)

        def call2(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            b = t1(scope)
            if type(a) in _SIZED or type(b) in _SIZED:
                scope.budget.spend(sizes((a, b)), loc)  # type: ignore[attr-defined]
            try:
                r = impl(a, b)
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None
            tr = type(r)
            if tr is float:
                if r - r == 0.0:
                    return r
            elif tr is Vec and r.x - r.x == 0.0 and r.y - r.y == 0.0:  # _checked's own answer
                return r
            return _checked(r, (a, b), scope.budget, loc, name)  # type: ignore[attr-defined]

        return call2

    if not f.needs_field and not varargs and work is None and len(thunks) == 3:
        t0, t1, t2 = thunks

        def call3(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            b = t1(scope)
            c = t2(scope)
            if type(a) in _SIZED or type(b) in _SIZED or type(c) in _SIZED:
                scope.budget.spend(sizes((a, b, c)), loc)  # type: ignore[attr-defined]
            try:
                r = impl(a, b, c)
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None
            tr = type(r)
            if tr is float:
                if r - r == 0.0:
                    return r
            elif tr is Vec and r.x - r.x == 0.0 and r.y - r.y == 0.0:  # _checked's own answer
                return r
            return _checked(r, (a, b, c), scope.budget, loc, name)  # type: ignore[attr-defined]

        return call3

    if f.needs_field and not varargs and work is None and 1 <= len(thunks) <= 3:
        return _field_call(impl, name, thunks, loc, arg_locs)
    if varargs and work is None and name in _EXTREMES and len(thunks) == 2:
        fns = getattr(thunks[0], "elements", None)
        if fns is not None and len(fns) == 2 and getattr(thunks[1], "constant", False):
            by = thunks[1]({})
            if by is None:  # min(a, b) / max(a, b): the commonest varargs call
                return _extreme2(impl, name, _EXTREMES[name], fns, loc, arg_locs)

    needs_field = f.needs_field

    def call(scope: Mapping[str, Any]) -> Any:
        args = [t(scope) for t in thunks]
        budget = scope.budget  # type: ignore[attr-defined]
        steps = sizes(args, varargs) if work is None else work(args)
        if steps:
            budget.spend(steps, loc)
        try:
            r = impl(_field_of(scope), *args) if needs_field else impl(*args)
        except Exception as e:
            raise _convert(e, name, loc, arg_locs) from None
        tr = type(r)
        if tr is float and r - r == 0.0:
            return r
        if varargs and (tr is list or tr is str):
            args = [*args, *args[0]]  # a list it was given is not a list it built
        return _checked(r, args, budget, loc, name)

    return call


_EXTREMES: dict[str, Callable[..., Any]] = {"min": min, "max": max}
"""The library's min and max, by name, and what they give two numbers (library._extreme)."""


def _extreme2(
    impl: Callable[..., Any],
    name: str,
    pick: Callable[..., Any],
    fns: Sequence[Fn],
    loc: Location,
    arg_locs: dict[str | None, Location],
) -> Fn:
    """``min(a, b)`` / ``max(a, b)`` without ``by=``: what the generic closure does (the same
    steps paid, the same value, the same errors), two numbers picked without its calls."""
    f0, f1 = fns

    def extreme2(scope: Mapping[str, Any]) -> Any:
        a = f0(scope)
        b = f1(scope)
        budget = scope.budget  # type: ignore[attr-defined]
        ta, tb = type(a), type(b)
        if (ta is float or ta is int) and (tb is float or tb is int):
            budget.left -= 2  # sizes(): the two values of the varargs list
            if budget.left < 0:
                raise budget.error(loc)
            r = pick(a, b)
            if type(r) is int or r - r == 0.0:
                return r
            return _checked(r, [[a, b], None], budget, loc, name)
        args: list[Any] = [[a, b], None]
        steps = sizes(args, True)
        if steps:
            budget.spend(steps, loc)
        try:
            r = impl(*args)
        except Exception as e:
            raise _convert(e, name, loc, arg_locs) from None
        tr = type(r)
        if tr is float and r - r == 0.0:
            return r
        if tr is list or tr is str:
            args = [*args, *args[0]]  # a list it was given is not a list it built
        return _checked(r, args, budget, loc, name)

    return extreme2


def _field_call(
    impl: Callable[..., Any],
    name: str,
    thunks: list[Fn],
    loc: Location,
    arg_locs: dict[str | None, Location],
) -> Fn:
    """A field function's call of one to three arguments: the generic closure's steps,
    without its list comprehension and generic sizes."""
    if len(thunks) == 1:
        (t0,) = thunks

        def field1(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            if type(a) in _SIZED:
                steps = sizes((a,))
                if steps:
                    scope.budget.spend(steps, loc)  # type: ignore[attr-defined]
            try:
                r = impl(_field_of(scope), a)
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None
            if type(r) is float and r - r == 0.0:
                return r
            return _checked(r, [a], scope.budget, loc, name)  # type: ignore[attr-defined]

        return field1

    if len(thunks) == 2:
        t0, t1 = thunks

        def field2(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            b = t1(scope)
            if type(a) in _SIZED or type(b) in _SIZED:
                steps = sizes((a, b))
                if steps:
                    scope.budget.spend(steps, loc)  # type: ignore[attr-defined]
            try:
                r = impl(_field_of(scope), a, b)
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None
            if type(r) is float and r - r == 0.0:
                return r
            return _checked(r, [a, b], scope.budget, loc, name)  # type: ignore[attr-defined]

        return field2

    t0, t1, t2 = thunks

    def field3(scope: Mapping[str, Any]) -> Any:
        a = t0(scope)
        b = t1(scope)
        c = t2(scope)
        if type(a) in _SIZED or type(b) in _SIZED or type(c) in _SIZED:
            steps = sizes((a, b, c))
            if steps:
                scope.budget.spend(steps, loc)  # type: ignore[attr-defined]
        try:
            r = impl(_field_of(scope), a, b, c)
        except Exception as e:
            raise _convert(e, name, loc, arg_locs) from None
        if type(r) is float and r - r == 0.0:
            return r
        return _checked(r, [a, b, c], scope.budget, loc, name)  # type: ignore[attr-defined]

    return field3


_POS_OWNERS = frozenset({Robot, Ball})
"""The world types that have a ``pos`` (checked against the compiled reader's own)."""


def _dist2(
    impl: Callable[..., Any], t0: Fn, t1: Fn, loc: Location, arg_locs: dict[str | None, Location]
) -> Fn:
    """``dist(a, b)``: call2's closure, with the distance of two points (Vecs, robots, the
    ball) computed here as the library's dist does, and ``it`` read in line."""
    first_it = getattr(t0, "reads_it", False)
    hypot = math.hypot
    attr = getattr(t1, "reads_attr", None)
    if first_it and attr is not None and attr[2] == _POS_OWNERS and not attr[1]:
        # dist(it, ball.pos): both arguments read here; anything unusual by their closures
        bname = attr[0]

        def dist_it_pos(scope: Mapping[str, Any]) -> Any:
            if type(scope) is ItScope:
                a = scope.item
                root = scope.root
            else:
                a = t0(scope)
                root = scope
            try:
                obj = root[bname]
            except KeyError:
                obj = None
            b: Any
            if type(obj) is Ball or type(obj) is Robot:  # name_attr's own answer: obj.pos
                b = obj.pos
                if type(b) is tuple:
                    b = list(b)
            else:
                b = t1(scope)  # its error (or value), as the closure gives it
            pb = b if type(b) is Vec else None
            pa = a if type(a) is Vec else a.pos if type(a) is Robot or type(a) is Ball else None
            if type(pa) is Vec and type(pb) is Vec:
                r = hypot(pa.x - pb.x, pa.y - pb.y)
                if r - r == 0.0:
                    return r
            return rest(scope, a, b)

    def pos_of(root: Mapping[str, Any]) -> Vec | None:
        """The second point of dist(it, ball.pos) in ``root``, or None when unusual."""
        try:
            obj = root[bname]
        except KeyError:
            return None
        if type(obj) is Ball or type(obj) is Robot:
            b = obj.pos
            if type(b) is Vec:
                return b
        return None

    name = getattr(t1, "reads_name", None)

    def named(root: Mapping[str, Any]) -> Vec | None:
        """The second point of dist(it, our_goal) in ``root``, or None when unusual."""
        try:
            b = root[name]  # type: ignore[index]
        except KeyError:
            return None
        tb = type(b)
        pb = b if tb is Vec else b.pos if tb is Robot or tb is Ball else None
        return pb if type(pb) is Vec else None

    if first_it and name is not None and name != "it":
        # dist(it, our_goal): both arguments read here; a missing name by its closure

        def dist_it_name(scope: Mapping[str, Any]) -> Any:
            if type(scope) is ItScope:
                a = scope.item
                try:
                    b = scope.root[name]
                except KeyError:
                    b = t1(scope)  # its error, as the closure gives it
            else:
                a = t0(scope)
                b = t1(scope)
            ta, tb = type(a), type(b)
            pa = a if ta is Vec else a.pos if ta is Robot or ta is Ball else None
            pb = b if tb is Vec else b.pos if tb is Robot or tb is Ball else None
            if type(pa) is Vec and type(pb) is Vec:
                r = hypot(pa.x - pb.x, pa.y - pb.y)
                if r - r == 0.0:
                    return r
            return rest(scope, a, b)

    def rest(scope: Mapping[str, Any], a: Any, b: Any) -> Any:
        """call2 from its arguments on (what dist2 does when they are not two points)."""
        if type(a) in _SIZED or type(b) in _SIZED:
            scope.budget.spend(sizes((a, b)), loc)  # type: ignore[attr-defined]
        try:
            r = impl(a, b)
        except Exception as e:
            raise _convert(e, "dist", loc, arg_locs) from None
        if type(r) is float and r - r == 0.0:
            return r
        return _checked(r, (a, b), scope.budget, loc, "dist")  # type: ignore[attr-defined]

    if first_it and attr is not None and attr[2] == _POS_OWNERS and not attr[1]:
        dist_it_pos.fixed_point = pos_of  # type: ignore[attr-defined]  # for map(...)
        return dist_it_pos
    if first_it and name is not None and name != "it":
        dist_it_name.fixed_point = named  # type: ignore[attr-defined]
        return dist_it_name

    def dist2(scope: Mapping[str, Any]) -> Any:
        a = scope.item if first_it and type(scope) is ItScope else t0(scope)
        b = t1(scope)
        ta, tb = type(a), type(b)
        pa = a if ta is Vec else a.pos if ta is Robot or ta is Ball else None
        pb = b if tb is Vec else b.pos if tb is Robot or tb is Ball else None
        if type(pa) is Vec and type(pb) is Vec:  # library._dist's value: Vec.dist
            r = hypot(pa.x - pb.x, pa.y - pb.y)
            if r - r == 0.0:
                return r
        if ta in _SIZED or tb in _SIZED:  # call2 from here on
            scope.budget.spend(sizes((a, b)), loc)  # type: ignore[attr-defined]
        try:
            r = impl(a, b)
        except Exception as e:
            raise _convert(e, "dist", loc, arg_locs) from None
        if type(r) is float and r - r == 0.0:
            return r
        return _checked(r, (a, b), scope.budget, loc, "dist")  # type: ignore[attr-defined]

    return dist2


def _map_dist(
    impl: Callable[..., Any],
    t0: Fn,
    t1: Fn,
    point_of: Callable[[Mapping[str, Any]], Vec | None],
    loc: Location,
    arg_locs: dict[str | None, Location],
) -> Fn:
    """``map(items, to=dist(it, p))`` with ``p`` the same for every item (``ball.pos``, a
    name): call2's closure, with ``p`` read once and the distances computed here. The same
    steps are paid (the list's size, then each item's ``to=``, then the list made) and the same
    values given; anything unusual (an empty list, an item not a point, a value not finite, a
    special form's scope) goes call2's way, with nothing paid twice."""
    steps = t1.steps  # type: ignore[attr-defined]
    hypot = math.hypot

    def generic(scope: Mapping[str, Any], a: Any, paid: bool) -> Any:
        b = t1(scope)
        if not paid and type(a) in _SIZED:
            scope.budget.spend(sizes((a, b)), loc)  # type: ignore[attr-defined]
        try:
            r = impl(a, b)
        except Exception as e:
            raise _convert(e, "map", loc, arg_locs) from None
        return _checked(r, (a, b), scope.budget, loc, "map")  # type: ignore[attr-defined]

    def map_dist(scope: Mapping[str, Any]) -> Any:
        a = t0(scope)
        budget = scope.budget  # type: ignore[attr-defined]
        if type(a) is not list or not a or type(scope) is ItScope or type(budget) is not Budget:
            return generic(scope, a, False)
        n = len(a)
        budget.spend(n, loc)  # sizes((a, key)): the list's items
        pb = point_of(scope)  # where the first item's to= would read it
        if pb is None:
            return generic(scope, a, True)
        bx, by = pb
        out = []
        for item in a:
            ti = type(item)
            pa = item if ti is Vec else item.pos if ti is Robot or ti is Ball else None
            if type(pa) is not Vec:
                return generic(scope, a, True)
            r = hypot(pa.x - bx, pa.y - by)
            if r - r != 0.0:
                return generic(scope, a, True)
            out.append(r)
        budget.left -= n * steps  # each item's to= (lazy_thunk's key), at once
        if budget.left < 0:
            raise budget.error(loc)
        budget.spend(copy_steps(n), loc)  # the list it made (_checked)
        return out

    return map_dist
