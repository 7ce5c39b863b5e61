"""Calls to library functions: arguments bound at compile time, closures that run the call.

:func:`bind_arguments` matches a call's arguments to the function's declared parameters (so a
wrong call is a load error); :func:`call_closure` builds the closure that evaluates the
arguments, calls the implementation and turns its failures into located errors.
"""

from __future__ import annotations

import ast
from collections.abc import Callable, Mapping
from typing import Any

from .errors import EvalError, Location, RuleError, hint
from .geometry import Vec
from .library import Function, FunctionError, show
from .operators import LISTS, finite
from .scopes import ItScope
from .world import FieldGeometry

__all__ = ["Fn", "bind_arguments", "call_closure", "lazy_thunk", "list_thunk"]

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
    """The closure giving the list of the values of ``fns`` (a varargs parameter)."""

    def values(scope: Mapping[str, Any]) -> list[Any]:
        return [f(scope) for f in fns]

    return values


def lazy_thunk(sub: Fn, loc: Location) -> Fn:
    """Turns a compiled special-form argument into a maker of ``key(item)`` callables.

    Each ``key(item)`` spends one step of the frame's budget, then evaluates ``sub`` with
    ``it`` bound to the item.
    """

    def make(scope: Mapping[str, Any]) -> Callable[[Any], Any]:
        budget = scope.budget  # type: ignore[attr-defined]
        spend = budget.spend

        def key(item: Any) -> Any:
            spend(1, loc)
            return sub(ItScope(scope, item, budget))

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


def _check_result(
    scope: Mapping[str, Any], args: tuple[Any, ...] | list[Any], r: Any, loc: Location
) -> None:
    """Rejects non-finite results and charges list work inside special forms."""
    tr = type(r)
    if tr is float or tr is Vec:
        finite(r)
    if type(scope) is ItScope:
        n = len(r) if tr is list else 0
        for a in args:
            if type(a) in LISTS:
                n += len(a)
        if n:
            scope.budget.spend(n, loc)


def call_closure(
    f: Function, thunks: list[Fn], loc: Location, arg_locs: dict[str | None, Location]
) -> Fn:
    """The closure that evaluates the arguments' ``thunks`` and calls ``f``.

    Args:
        f: The library function.
        thunks: One closure per declared parameter, in order (defaults already filled in).
        loc: Where the call is.
        arg_locs: Where each argument is, by parameter name, so errors can point at it.
    """
    impl = f.impl
    name = f.name

    if not f.needs_field and len(thunks) == 1:
        (t0,) = thunks

        def call1(scope: Mapping[str, Any]) -> Any:
            a = t0(scope)
            try:
                r = impl(a)
                tr = type(r)
                if type(scope) is not ItScope and (
                    (tr is float and r - r == 0.0) or (tr is not float and tr is not Vec)
                ):
                    return r
                _check_result(scope, (a,), r, loc)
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
                if type(scope) is not ItScope and (
                    (tr is float and r - r == 0.0) or (tr is not float and tr is not Vec)
                ):
                    return r
                _check_result(scope, (a, b), r, loc)
                return r
            except Exception as e:
                raise _convert(e, name, loc, arg_locs) from None

        return call2

    needs_field = f.needs_field

    def call(scope: Mapping[str, Any]) -> Any:
        args = [t(scope) for t in thunks]
        try:
            r = impl(_field_of(scope), *args) if needs_field else impl(*args)
            _check_result(scope, args, r, loc)
            return r
        except Exception as e:
            raise _convert(e, name, loc, arg_locs) from None

    return call
