"""The fixed library of functions that rule expressions may call.

Every function is registered in :data:`FUNCTIONS` with a one-line signature and meaning, which
:func:`describe` renders as a markdown table for the docs. The expression compiler
(:mod:`rules.expr`) binds arguments at compile time using each function's declared parameters.

Calling convention (for :mod:`rules.expr`): ``impl(*args)`` with one value per declared
parameter, in order (defaults filled in). A function registered with ``field=True`` gets the
scope's ``field`` (a :class:`FieldGeometry`) as an extra first argument. A "varargs" function
gets its positional arguments as one list. A *lazy* parameter (a special form such as ``by=``,
``where=`` or ``to=``) gets a callable ``key(item)`` that evaluates the coach's sub-expression
with ``it`` bound to ``item`` (or None when the argument was not given).

Implementations raise :class:`FunctionError` for bad input; the compiler turns it into an
:class:`rules.errors.EvalError` that points at the call (or the offending argument).
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from functools import lru_cache
from numbers import Real
from typing import Any

from ..geometry import Vec
from ..shapes import (
    TOL,
    Both,
    Box,
    Capsule,
    Circle,
    Disc,
    HalfPlane,
    Outside,
    Shape,
    crossings,
    defense_area,
    nearest_outside,
    place,
    screen,
)
from ..world import Ball, FieldGeometry, Robot, Team
from .budget import sort_steps

MAX_LIST = 10_000
"""Largest list any operation may create."""
MAX_STRING = 10_000
"""Longest string any operation may create."""
MAX_RANGE = 1000
"""Largest ``n`` for ``range(n)``."""

_tuple_new = tuple.__new__


def new_vec(x: float, y: float) -> Vec:
    """``Vec(x, y)``, made as the named tuple's own ``__new__`` makes it (``tuple.__new__``) without
    that Python-level ``__new__``'s call: the commonest constructor of a frame, some 40 % faster."""
    return _tuple_new(Vec, (x, y))


Key = Callable[[Any], Any]
"""A compiled special-form argument: evaluates the sub-expression with ``it`` bound to an item."""
Work = Callable[[Sequence[Any]], int]
"""Steps of work a call costs, given its arguments (in declared order, defaults filled in).

Charged to the frame's budget before the call; lists and strings the call returns are charged
after it, one step per item. A special-form argument's items are charged as they are evaluated.
"""


class FunctionError(Exception):
    """Bad input to a library function (or an operator); carries no location yet.

    Attributes:
        message: What was expected and what was given.
        arg: Name of the offending parameter, if known, so the error can point at it.
    """

    def __init__(self, message: str, arg: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.arg = arg


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a parameter that must be given."""


@dataclass(frozen=True)
class Param:
    """One declared parameter of a library function.

    Attributes:
        name: Parameter name (also its keyword).
        default: Default value, or :data:`REQUIRED`.
        lazy: True for special-form parameters (keyword-only, evaluated per item with ``it``).
    """

    name: str
    default: Any = REQUIRED
    lazy: bool = False

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass(frozen=True)
class Function:
    """A registered library function.

    Attributes:
        name: Name coaches call it by.
        signature: Signature as documented, e.g. ``round(x, digits=0)``.
        summary: One-line meaning.
        impl: The Python implementation (see the module docstring for the convention).
        params: Declared parameters, in order.
        varargs: True when the first parameter collects every positional argument as a list.
        needs_field: True when ``impl`` gets the field geometry as an extra first argument.
        work: Steps of work a call costs, from its arguments (see :data:`Work`); None: the
            sizes of its list and string arguments (the call may visit every item).
        choices: Parameter name -> the strings it accepts, checked at load for literals.
        returns: The strings the function can give, if it gives one of a few (so that
            ``side(p) == 'lft'`` is a load error).
    """

    name: str
    signature: str
    summary: str
    impl: Callable[..., Any]
    params: tuple[Param, ...]
    varargs: bool = False
    needs_field: bool = False
    work: Work | None = None
    choices: Mapping[str, tuple[str, ...]] = dataclass_field(default_factory=dict)
    returns: tuple[str, ...] | None = None

    @property
    def pure(self) -> bool:
        """Whether the result depends only on the arguments (so constant calls can be folded)."""
        return not self.needs_field

    @property
    def positional(self) -> tuple[Param, ...]:
        """Parameters that may be given positionally (everything but special forms)."""
        return tuple(p for p in self.params if not p.lazy)

    @property
    def keywords(self) -> tuple[str, ...]:
        """Names accepted as keyword arguments."""
        return tuple(p.name for p in self.params if not (self.varargs and p is self.params[0]))


FUNCTIONS: dict[str, Function] = {}
"""Every library function by name, in documentation order."""

_LITERALS: dict[str, Any] = {"none": None, "true": True, "false": False}


def _parse_default(text: str) -> tuple[Any, bool]:
    """Parses a default written in a signature; returns (value, lazy)."""
    if text == "expr":
        return None, True
    if text in _LITERALS:
        return _LITERALS[text], False
    if text[0] == text[-1] == "'":
        return text[1:-1], False
    try:
        return int(text), False
    except ValueError:
        return float(text), False


def _register(
    signature: str,
    summary: str,
    *,
    field: bool = False,
    required: tuple[str, ...] = (),
    work: Work | None = None,
    choices: Mapping[str, tuple[str, ...]] | None = None,
    returns: tuple[str, ...] | None = None,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Registers a function described by ``signature`` (parameters parsed from it).

    Signature syntax: ``name(a, b=default, rest..., key=expr)``; ``rest...`` collects all
    positional arguments; ``=expr`` marks a special form (optional unless in ``required``).
    ``work``, ``choices`` and ``returns``: see :class:`Function`.
    """
    name, _, rest = signature.partition("(")
    params: list[Param] = []
    varargs = False
    for part in filter(None, (p.strip() for p in rest.rstrip(")").split(","))):
        pname, eq, default = part.partition("=")
        if pname.endswith("..."):
            varargs = True
            params.append(Param(pname[:-3]))
        elif eq:
            value, lazy = _parse_default(default)
            params.append(Param(pname, REQUIRED if pname in required else value, lazy))
        else:
            params.append(Param(pname))

    def decorate(impl: Callable[..., Any]) -> Callable[..., Any]:
        FUNCTIONS[name] = Function(
            name,
            signature,
            summary,
            impl,
            tuple(params),
            varargs=varargs,
            needs_field=field,
            work=work,
            choices=dict(choices or {}),
            returns=returns,
        )
        return impl

    return decorate


def describe() -> str:
    """Returns a markdown table of every library function: signature and meaning."""
    lines = ["| Function | Meaning |", "|---|---|"]
    for f in FUNCTIONS.values():
        summary = f.summary.replace("|", "\\|")
        lines.append(f"| `{f.signature}` | {summary} |")
    return "\n".join(lines) + "\n"


# --- value helpers (shared with rules.expr) ---------------------------------------------------


def is_number(x: object) -> bool:
    """Whether ``x`` is a number (int or float, but not bool)."""
    t = type(x)
    return t is float or t is int or (t is not bool and isinstance(x, Real))


def type_name(x: object) -> str:
    """The name coaches know a value's type by: number, bool, string, Vec, list, none, Robot..."""
    if x is None:
        return "none"
    if isinstance(x, bool):
        return "bool"
    if is_number(x):
        return "number"
    if isinstance(x, str):
        return "string"
    if isinstance(x, Vec):
        return "Vec"
    if isinstance(x, list | tuple):
        return "list"
    return type(x).__name__


def show(x: object) -> str:
    """A short description of a value for error messages, e.g. ``number 3`` or ``list of 2``."""
    if x is None:
        return "none"
    if isinstance(x, bool):
        return "true" if x else "false"
    if is_number(x):
        return f"number {x!r}"
    if isinstance(x, str):
        return f"string {x[:40]!r}" + ("..." if len(x) > 40 else "")
    if isinstance(x, Vec):
        return f"Vec({x.x:g}, {x.y:g})"
    if isinstance(x, list | tuple):
        return f"list of {len(x)} item" + ("" if len(x) == 1 else "s")
    if isinstance(x, Robot):
        return f"Robot {x.id}"
    if isinstance(x, Team):
        return f"Team {x.color}"
    return type_name(x)


def _num(x: Any, arg: str) -> Any:
    if is_number(x):
        return x
    raise FunctionError(f"expected a number for '{arg}', got {show(x)}", arg)


def _int(x: Any, arg: str) -> int:
    if is_number(x) and float(x).is_integer():
        return int(x)
    raise FunctionError(f"expected a whole number for '{arg}', got {show(x)}", arg)


def _vec(x: Any, arg: str) -> Vec:
    if type(x) is Vec:
        return x
    raise FunctionError(f"expected a Vec for '{arg}', got {show(x)}", arg)


def _point(x: Any, arg: str) -> Vec:
    """A Vec, or the position of anything that has one (Robot, Ball)."""
    t = type(x)
    if t is Vec:
        return x
    if t is Robot or t is Ball:
        return x.pos
    raise FunctionError(f"expected a point (Vec, robot or ball) for '{arg}', got {show(x)}", arg)


def _list(x: Any, arg: str) -> list[Any] | tuple[Any, ...]:
    t = type(x)
    if t is list or t is tuple:
        return x
    raise FunctionError(f"expected a list for '{arg}', got {show(x)}", arg)


def _str(x: Any, arg: str) -> str:
    if isinstance(x, str):
        return x
    raise FunctionError(f"expected a string for '{arg}', got {show(x)}", arg)


def truth(x: Any) -> bool:
    """Truth value in a condition; a Vec has none (compare its parts or its norm instead)."""
    if x is True or x is False:
        return x
    if type(x) is Vec:
        raise FunctionError(f"expected a condition (true/false), got {show(x)}")
    return bool(x)


def _order_key(k: Any) -> Any:
    """Checks that a by= value can be ordered."""
    if is_number(k) or isinstance(k, bool):
        if k != k:
            raise FunctionError("by= gave NaN, which cannot be ordered", "by")
        return k
    if isinstance(k, str):
        return k
    raise FunctionError(f"by= must give numbers or strings, got {show(k)}", "by")


def _values(values: list[Any], name: str) -> list[Any] | tuple[Any, ...]:
    if len(values) == 1:
        return _list(values[0], "values")
    return values


_PLAIN_NUMBERS = frozenset({int, float})


def _extreme(values: list[Any], by: Key | None, name: str, pick: Callable[..., Any]) -> Any:
    if by is None and len(values) == 2:  # max(0, x): two numbers, the common case
        a, b = values
        if (type(a) is float or type(a) is int) and (type(b) is float or type(b) is int):
            return pick(a, b)
    items = _values(values, name)
    if not items:
        raise FunctionError(f"{name}() of an empty list")
    if by is None:
        if {type(v) for v in items} <= _PLAIN_NUMBERS:  # all numbers, without a call each
            return pick(items)
        if all(is_number(v) for v in items) or all(isinstance(v, str) for v in items):
            return pick(items)
        bad = next(v for v in items if not is_number(v))
        raise FunctionError(f"expected numbers (or use by=...), got {show(bad)}", "values")
    keys = [_order_key(by(v)) for v in items]
    kinds = {isinstance(k, str) for k in keys}
    if len(kinds) > 1:
        raise FunctionError("by= gave both numbers and strings", "by")
    best = pick(range(len(items)), key=keys.__getitem__)
    return items[best]


# --- generic ----------------------------------------------------------------------------------


@_register("abs(x)", "Absolute value of a number (for a Vec's length use norm(v)).")
def _abs(x: Any) -> Any:
    return abs(_num(x, "x"))


@_register(
    "min(values..., by=expr)",
    "Smallest of two or more values or of one list; with by=, the item whose key is smallest "
    "(first on ties).",
)
def _min(values: list[Any], by: Key | None) -> Any:
    return _extreme(values, by, "min", min)


@_register(
    "max(values..., by=expr)",
    "Largest of two or more values or of one list; with by=, the item whose key is largest "
    "(first on ties).",
)
def _max(values: list[Any], by: Key | None) -> Any:
    return _extreme(values, by, "max", max)


@_register("sum(list)", "Sum of a list of numbers (0 if empty) or of Vecs.")
def _sum(xs: Any) -> Any:
    items = _list(xs, "list")
    if items and all(type(v) is Vec for v in items):
        return new_vec(math.fsum(v.x for v in items), math.fsum(v.y for v in items))
    for v in items:
        _num(v, "list")
    return sum(items)


def _one_step(args: Sequence[Any]) -> int:
    return 1


def _sort_work(args: Sequence[Any]) -> int:
    xs = args[0]
    return sort_steps(len(xs)) if type(xs) in (list, tuple) else 1


@_register("len(list)", "Number of items in a list (or characters in a string).", work=_one_step)
def _len(xs: Any) -> int:
    if isinstance(xs, str):
        return len(xs)
    return len(_list(xs, "list"))


@_register("sqrt(x)", "Square root; x must not be negative.")
def _sqrt(x: Any) -> float:
    if _num(x, "x") < 0:
        raise FunctionError(f"square root of a negative number ({x!r})", "x")
    return math.sqrt(x)


@_register("sign(x)", "-1, 0 or 1 according to the sign of x.")
def _sign(x: Any) -> int:
    _num(x, "x")
    return (x > 0) - (x < 0)


@_register("clamp(x, lo, hi)", "x limited to the interval [lo, hi].")
def _clamp(x: Any, lo: Any, hi: Any) -> Any:
    if type(x) is float and type(lo) is float and type(hi) is float and lo <= hi:
        return min(max(x, lo), hi)  # numbers, lo <= hi: what the checks below let through
    _num(x, "x")
    if _num(lo, "lo") > _num(hi, "hi"):
        raise FunctionError(f"lo ({lo!r}) is greater than hi ({hi!r})", "lo")
    return min(max(x, lo), hi)


@_register(
    "round(x, digits=0)",
    "x rounded to `digits` decimals (a whole number when digits is 0; halves go to even).",
)
def _round(x: Any, digits: Any) -> Any:
    _num(x, "x")
    d = _int(digits, "digits")
    if not -12 <= d <= 15:
        raise FunctionError(f"digits must be between -12 and 15, got {d}", "digits")
    if isinstance(x, float) and not math.isfinite(x):
        raise FunctionError(f"cannot round {x!r}", "x")
    return round(x) if d == 0 else round(x, d)


@_register("floor(x)", "Largest whole number ≤ x.")
def _floor(x: Any) -> int:
    if not math.isfinite(_num(x, "x")):
        raise FunctionError(f"cannot take floor of {x!r}", "x")
    return math.floor(x)


@_register("ceil(x)", "Smallest whole number ≥ x.")
def _ceil(x: Any) -> int:
    if not math.isfinite(_num(x, "x")):
        raise FunctionError(f"cannot take ceil of {x!r}", "x")
    return math.ceil(x)


@_register("sin(rad)", "Sine of an angle in radians.")
def _sin(a: Any) -> float:
    return math.sin(_num(a, "rad"))


@_register("cos(rad)", "Cosine of an angle in radians.")
def _cos(a: Any) -> float:
    return math.cos(_num(a, "rad"))


@_register("atan2(y, x)", "Angle in radians of the direction (x, y), in (-pi, pi].")
def _atan2(y: Any, x: Any) -> float:
    return math.atan2(_num(y, "y"), _num(x, "x"))


@_register("deg(rad)", "Radians converted to degrees.")
def _deg(a: Any) -> float:
    return math.degrees(_num(a, "rad"))


@_register("rad(deg)", "Degrees converted to radians.")
def _rad(a: Any) -> float:
    return math.radians(_num(a, "deg"))


@_register(
    "sorted(list, by=expr, reverse=false)",
    "The list sorted by the key by= (default: the items themselves); stable.",
    work=_sort_work,
)
def _sorted(xs: Any, by: Key | None, reverse: Any) -> list[Any]:
    items = _list(xs, "list")
    if not isinstance(reverse, bool):
        raise FunctionError(f"expected true or false for 'reverse', got {show(reverse)}", "reverse")
    keys = [_order_key(it if by is None else by(it)) for it in items]
    if len({isinstance(k, str) for k in keys}) > 1:
        raise FunctionError("cannot sort numbers and strings together", "by")
    order = sorted(range(len(items)), key=keys.__getitem__, reverse=reverse)
    return [items[i] for i in order]


@_register("filter(list, where=expr)", "The items for which where= is true, in order.")
def _filter(xs: Any, where: Key | None) -> list[Any]:
    items = _list(xs, "list")
    if where is None:
        return [it for it in items if truth(it)]
    return [it for it in items if truth(where(it))]


@_register("count(list, where=expr)", "Number of items for which where= is true (all if omitted).")
def _count(xs: Any, where: Key | None) -> int:
    items = _list(xs, "list")
    if where is None:
        return len(items)
    return sum(1 for it in items if truth(where(it)))


@_register("any(list, where=expr)", "Whether where= is true for at least one item (stops early).")
def _any(xs: Any, where: Key | None) -> bool:
    items = _list(xs, "list")
    return any(truth(it if where is None else where(it)) for it in items)


@_register("all(list, where=expr)", "Whether where= is true for every item (stops early).")
def _all(xs: Any, where: Key | None) -> bool:
    items = _list(xs, "list")
    return all(truth(it if where is None else where(it)) for it in items)


@_register("map(list, to=expr)", "The list of to= evaluated for each item.", required=("to",))
def _map(xs: Any, to: Key) -> list[Any]:
    return [to(it) for it in _list(xs, "list")]


@_register(
    "first(list, default=none)",
    "The first item of the list, or default if it is empty.",
    work=_one_step,
)
def _first(xs: Any, default: Any) -> Any:
    items = _list(xs, "list")
    return items[0] if items else default


@_register("range(n)", f"The list 0, 1, ..., n-1 (n at most {MAX_RANGE}).")
def _range(n: Any) -> list[int]:
    k = _int(n, "n")
    if not 0 <= k <= MAX_RANGE:
        raise FunctionError(f"n must be between 0 and {MAX_RANGE}, got {k}", "n")
    return list(range(k))


# --- vectors ----------------------------------------------------------------------------------


@_register("vec(x, y)", "The vector (point) with coordinates x, y; same as (x, y).")
def _vec_fn(x: Any, y: Any) -> Vec:
    return new_vec(float(_num(x, "x")), float(_num(y, "y")))


@_register("dist(a, b)", "Distance between two points (Vecs, robots or the ball).")
def _dist(a: Any, b: Any) -> float:
    ta, tb = type(a), type(b)  # _point's checks, inline (the commonest call of a frame)
    pa = a if ta is Vec else a.pos if ta is Robot or ta is Ball else _point(a, "a")
    pb = b if tb is Vec else b.pos if tb is Robot or tb is Ball else _point(b, "b")
    return math.hypot(pa.x - pb.x, pa.y - pb.y)  # Vec.dist


@_register("norm(v)", "Length of a vector.")
def _norm(v: Any) -> float:
    return _vec(v, "v").norm


@_register("unit(v)", "The vector of length 1 in the direction of v (error for the zero vector).")
def _unit(v: Any) -> Vec:
    n = _vec(v, "v").norm
    if n == 0:
        raise FunctionError("the zero vector has no direction", "v")
    return new_vec(v.x / n, v.y / n)


@_register("dot(a, b)", "Dot product of two vectors.")
def _dot(a: Any, b: Any) -> float:
    a, b = _vec(a, "a"), _vec(b, "b")
    return a.x * b.x + a.y * b.y


@_register("cross(a, b)", "2-D cross product a.x*b.y - a.y*b.x (positive if b is left of a).")
def _cross(a: Any, b: Any) -> float:
    a, b = _vec(a, "a"), _vec(b, "b")
    return a.x * b.y - a.y * b.x


@_register("angle(v)", "Direction of a vector in radians, in (-pi, pi] (0 for the zero vector).")
def _angle(v: Any) -> float:
    v = _vec(v, "v")
    return math.atan2(v.y, v.x)


@_register("rotate(v, rad)", "v rotated counter-clockwise by an angle in radians.")
def _rotate(v: Any, a: Any) -> Vec:
    v = _vec(v, "v")
    c, s = math.cos(_num(a, "rad")), math.sin(a)
    return new_vec(v.x * c - v.y * s, v.x * s + v.y * c)


@_register("lerp(a, b, t)", "a + (b - a) * t for points or numbers (t = 0 gives a, 1 gives b).")
def _lerp(a: Any, b: Any, t: Any) -> Any:
    if type(t) is not float:
        _num(t, "t")
    if type(a) is Vec and type(b) is Vec:  # the common case, without the checks' calls
        return new_vec(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)
    if is_number(a) and is_number(b):
        return a + (b - a) * t
    pa, pb = _point(a, "a"), _point(b, "b")
    return new_vec(pa.x + (pb.x - pa.x) * t, pa.y + (pb.y - pa.y) * t)


@_register(
    "toward(a, b, d)",
    "The point at distance d from a in the direction of b (a itself if a equals b; d may "
    "exceed the distance or be negative).",
)
def _toward(a: Any, b: Any, d: Any) -> Vec:
    ta, tb = type(a), type(b)  # _point's checks, inline
    pa = a if ta is Vec else a.pos if ta is Robot or ta is Ball else _point(a, "a")
    pb = b if tb is Vec else b.pos if tb is Robot or tb is Ball else _point(b, "b")
    if type(d) is not float:
        _num(d, "d")
    dx, dy = pb.x - pa.x, pb.y - pa.y
    n = math.hypot(dx, dy)
    if n == 0:
        return pa
    return new_vec(pa.x + dx / n * d, pa.y + dy / n * d)


def _mark_work(args: Sequence[Any]) -> int:
    avoid = args[3] if len(args) > 3 else None
    m = len(avoid) if isinstance(avoid, list | tuple) else 0 if avoid is None else 1
    return 1 + m + 8 * m * m  # a check per shape; the circle crossed with every boundary


@_register(
    "mark(robot, p, d, avoid=none)",
    "A marker's spot: the point at distance d from robot (an opponent, or any point) in the "
    "direction of p, on the line it blocks (toward our goal if p is on the robot); with avoid "
    "(a shape or a list of shapes) and that spot inside one, the nearest point to it that is "
    "outside them and still d from the robot (the spot itself if every such point is inside).",
    field=True,
    work=_mark_work,
)
def _mark(f: FieldGeometry, robot: Any, p: Any, d: Any, avoid: Any) -> Vec:
    o, q = _point(robot, "robot"), _point(p, "p")
    dist = _length(d, "d")
    dx, dy = q.x - o.x, q.y - o.y
    n = math.hypot(dx, dy)
    if n == 0:  # the direction of our goal (any, from the goal centre itself)
        dx, dy = -f.half_length - o.x, 0.0 - o.y
        n = math.hypot(dx, dy)
        if n == 0:
            dx, dy, n = 1.0, 0.0, 1.0
    spot = new_vec(o.x + dx / n * dist, o.y + dy / n * dist)
    if avoid is None:
        return spot
    keep = _avoid(avoid, "avoid")
    if keep.free(spot.x, spot.y):
        return spot  # free: the usual case
    cx, cy = float(o.x), float(o.y)
    on = on_circle(cx, cy, dist, spot, keep.reaching(cx, cy, dist))
    return spot if on is None else on


def on_circle(cx: float, cy: float, r: float, spot: Vec, reach: list[Shape]) -> Vec | None:
    """The point of the circle (cx, cy, r) nearest ``spot`` (a point of it) that is outside
    every shape of ``reach``, or None when the whole circle is inside them: exactly, from the
    crossings of the circle with their boundaries. ``reach`` holds the shapes that reach the
    circle (:meth:`_Avoid.reaching`); the others cannot change the answer."""
    ring = Circle(cx, cy, r)
    sx, sy = spot.x, spot.y
    found: list[tuple[float, int, float, float]] = []  # (d2, the order they came in, x, y)
    for sh in reach:
        for c in sh.curves():
            for qx, qy in crossings(ring, c):
                found.append(((qx - sx) ** 2 + (qy - sy) ** 2, len(found), qx, qy))
    # Nearest first (the first found among equals, as the first legal one of least d2 always
    # was): the first legal crossing is the answer, and every nearer one is checked only once.
    found.sort()
    for _, _, qx, qy in found:
        for o in reach:
            if o.distance(qx, qy) < -TOL:
                break
        else:
            return new_vec(qx, qy)
    return None


@_register("midpoint(a, b)", "The point halfway between a and b.")
def _midpoint(a: Any, b: Any) -> Vec:
    pa, pb = _point(a, "a"), _point(b, "b")
    return new_vec((pa.x + pb.x) / 2, (pa.y + pb.y) / 2)


def _nearest_work(args: Sequence[Any]) -> int:
    xs = args[0]
    return 3 * len(xs) if type(xs) in (list, tuple) else 1  # a distance per item


@_register(
    "nearest(items, point)",
    "The item (Vec, robot or ball) closest to point (first on ties; error if empty).",
    work=_nearest_work,
)
def _nearest(items: Any, point: Any) -> Any:
    xs = _list(items, "items")
    p = _point(point, "point")
    if not xs:
        raise FunctionError("no items to choose from (the list is empty)", "items")
    return min(xs, key=lambda it: _point(it, "items").dist(p))


@_register("pos(x)", "Position of a robot or the ball (a Vec is returned as is).")
def _pos(x: Any) -> Vec:
    return _point(x, "x")


# --- field ------------------------------------------------------------------------------------


SIDES = ("ours", "theirs")
"""The values of a ``side=`` argument: our half's or their half's."""


def _side_sign(side: Any) -> int:
    s = _str(side, "side")
    if s == "ours":
        return -1
    if s == "theirs":
        return 1
    raise FunctionError(f"side must be 'ours' or 'theirs', got {show(s)}", "side")


@_register(
    "in_field(p, margin=0)", "Whether p is inside the playing area grown by margin.", field=True
)
def _in_field(f: FieldGeometry, p: Any, margin: Any) -> bool:
    return f.contains(_point(p, "p"), margin=_num(margin, "margin"))


@_register(
    "clamp_field(p, margin=0)",
    "The nearest point to p inside the playing area grown by margin (negative: inside the lines).",
    field=True,
)
def _clamp_field(f: FieldGeometry, p: Any, margin: Any) -> Vec:
    m = _num(margin, "margin")
    if f.half_length + m < 0 or f.half_width + m < 0:
        raise FunctionError(f"margin {m!r} shrinks the field to nothing", "margin")
    return f.clamp(_point(p, "p"), margin=m)


@_register(
    "in_defense_area(p, side='ours', margin=0)",
    "Whether p is inside our (or 'theirs') defence area grown by margin.",
    field=True,
    choices={"side": SIDES},
)
def _in_defense_area(f: FieldGeometry, p: Any, side: Any, margin: Any) -> bool:
    q = _point(p, "p")
    sgn = _side_sign(side)
    m = _num(margin, "margin")
    x = q.x * -sgn  # distance towards the goal line is measured as if it were ours
    hl = f.half_length
    return bool(-hl - m <= x <= -hl + f.defense_depth + m and abs(q.y) <= f.defense_width / 2 + m)


@_register(
    "defense_edge(p, margin=0, side='ours')",
    "Where the ray from our goal centre (side='theirs': their goal centre) toward p leaves that "
    "defence area grown by margin (the classic defender spot); the middle of the front edge if "
    "p is the goal centre, the side edge at the goal line if p is behind it.",
    field=True,
    choices={"side": SIDES},
)
def _defense_edge(f: FieldGeometry, p: Any, margin: Any, side: Any) -> Vec:
    q = _point(p, "p")
    m = _num(margin, "margin")
    sgn = _side_sign(side)
    depth = f.defense_depth + m
    half = f.defense_width / 2 + m
    if depth <= 0 or half <= 0:
        raise FunctionError(f"margin {m!r} shrinks the defence area to nothing", "margin")
    # Worked out as if it were our defence area (their side is the mirror image in x).
    gx = -f.half_length
    ux, uy = q.x * -sgn - gx, q.y
    tx = depth / ux if ux > 0 else math.inf
    ty = half / abs(uy) if uy != 0 else math.inf
    t = min(tx, ty)
    if t == math.inf:  # p at the goal centre or straight behind it
        x, y = gx + depth, 0.0
    elif ux <= 0:  # behind the goal line: the side edge where it meets the goal line
        x, y = gx, math.copysign(half, uy)
    elif t == tx:  # exactly on the front edge (avoid rounding in y at the corner)
        x, y = gx + depth, uy * t
    else:
        x, y = gx + ux * t, math.copysign(half, uy)
    return new_vec(x * -sgn + 0.0, y)


@_register("project(p, a, b)", "The point of the segment a-b closest to p.")
def _project(p: Any, a: Any, b: Any) -> Vec:
    q, pa, pb = _point(p, "p"), _point(a, "a"), _point(b, "b")
    dx, dy = pb.x - pa.x, pb.y - pa.y
    n2 = dx * dx + dy * dy
    if n2 == 0:
        return pa
    t = min(max(((q.x - pa.x) * dx + (q.y - pa.y) * dy) / n2, 0.0), 1.0)
    return new_vec(pa.x + dx * t, pa.y + dy * t)


@_register("mirror_y(p)", "p mirrored across the x axis (y negated).")
def _mirror_y(p: Any) -> Vec:
    q = _point(p, "p")
    return new_vec(q.x, -q.y)


@_register(
    "side(p)",
    "'left' if p.y > 0 else 'right' (seen from our goal looking toward +x; positive y is left).",
    returns=("left", "right"),
)
def _side(p: Any) -> str:
    return "left" if _point(p, "p").y > 0 else "right"


# --- keeping clear: shapes to stay out of, and the nearest points outside them ------------------
# The SSL rules keep robots out of regions (the ball's circle, the defence areas, the placement
# corridor, the other half at kick-off); these functions let a coach name such regions and find
# the nearest point outside them, so that a playbook's points are legal by their own logic.
# The shapes are those of rules.shapes (the rulebook's zones are made of the same ones).


def _shapes(x: Any, arg: str) -> list[Shape]:
    if x is None:
        return []
    if isinstance(x, Shape):
        return [x]
    if type(x) is list or type(x) is tuple:
        for item in x:
            if not isinstance(item, Shape):
                raise FunctionError(
                    f"expected shapes (circle(...), corridor(...), defense_area(...), "
                    f"half_plane(...), off_field(...)) in '{arg}', got {show(item)}",
                    arg,
                )
        return list(x)
    raise FunctionError(f"expected a shape or a list of shapes for '{arg}', got {show(x)}", arg)


_SLACK = 1e-6
"""Metres added to a window of sorted x (a look-up, not a test): far more than rounding."""


class _Avoid:
    """A list of shapes the library was given (``avoid=``, ``shapes``), checked, with a fast test
    of whether a point is outside all of them: the discs' centres and limits unpacked, every
    other shape behind its box screen (:func:`rules.shapes.screen`).

    A frame evaluates an ``avoid=`` list once and hands the same list to every ``mark`` and
    ``spread`` that names it (ten markers' ``mark(..., avoid=clear_of_keeper)`` in the shipped
    playbook): :func:`_avoid` keeps the last one made, for the same list object. Values of the
    language are never changed once made, so the same object has the same shapes.
    """

    __slots__ = ("discs", "odd", "others", "shapes", "source", "tests", "widest", "xs")

    def __init__(self, source: Any, shapes: list[Shape]) -> None:
        self.source = source  # held: its id cannot be reused while this is the last one
        self.shapes = shapes
        # The discs as (cx, cy, radius - TOL, index, radius), sorted by their centres' x, so
        # that a point is tested only against those within reach of it along x; a disc that is
        # not finite (never from the language's own circle()) is tested for every point.
        discs: list[tuple[float, float, float, int, float]] = []
        odd: list[tuple[float, float, float, int, float]] = []
        for k, sh in enumerate(shapes):
            if type(sh) is Disc:
                d = (sh.cx, sh.cy, sh.radius - TOL, k, sh.radius)
                (discs if math.isfinite(sh.cx + sh.cy + sh.radius) else odd).append(d)
        discs.sort()
        self.discs = tuple(discs)
        self.odd = tuple(odd)
        self.xs = [d[0] for d in discs]
        self.widest = max((d[2] for d in discs), default=0.0)
        self.tests = tuple(screen(s) for s in shapes if type(s) is not Disc)
        self.others = [(k, sh) for k, sh in enumerate(shapes) if type(sh) is not Disc]

    def free(self, x: float, y: float) -> bool:
        """Whether (x, y) is outside every shape (on a boundary counts as outside)."""
        hypot = math.hypot
        w = self.widest + _SLACK
        for cx, cy, lim, _, _ in self.discs[
            bisect_left(self.xs, x - w) : bisect_right(self.xs, x + w)
        ]:
            if hypot(x - cx, y - cy) < lim:
                return False
        for cx, cy, lim, _, _ in self.odd:
            if hypot(x - cx, y - cy) < lim:
                return False
        for inside in self.tests:  # noqa: SIM110 (a plain loop: called per point)
            if inside(x, y):
                return False
        return True

    def reaching(self, cx: float, cy: float, r: float) -> list[Shape]:
        """The shapes, in their order, whose signed distance from (cx, cy) is below
        ``r + TOL`` (those a circle of radius ``r`` about it reaches)."""
        lim = r + TOL
        shapes = self.shapes
        if self.odd:  # every shape by its own distance
            return [sh for sh in shapes if sh.distance(cx, cy) < lim]
        hypot = math.hypot
        w = self.widest + TOL + lim + _SLACK  # a disc reached: |cx - its x| < its radius + lim
        near = [
            k
            for dx, dy, _, k, radius in self.discs[
                bisect_left(self.xs, cx - w) : bisect_right(self.xs, cx + w)
            ]
            if hypot(cx - dx, cy - dy) - radius < lim  # Disc.distance, inline
        ]
        near += [k for k, sh in self.others if sh.distance(cx, cy) < lim]
        near.sort()
        return [shapes[k] for k in near]


_LAST_AVOID: list[_Avoid | None] = [None]
"""The last :class:`_Avoid` made (one slot: read and replaced whole, safe across threads)."""


def _avoid(x: Any, arg: str) -> _Avoid:
    """:func:`_shapes` of ``x`` with its outside test, made once for the same list object."""
    last = _LAST_AVOID[0]
    if last is not None and last.source is x and type(x) is list:
        return last
    made = _Avoid(x, _shapes(x, arg))
    if type(x) is list:
        _LAST_AVOID[0] = made
    return made


def _length(x: Any, arg: str) -> float:
    if type(x) is float and x >= 0.0 and x - x == 0.0:  # a finite distance: the usual case
        return x
    v = _num(x, arg)
    if not math.isfinite(v) or v < 0:
        raise FunctionError(f"'{arg}' must be a distance of 0 or more metres, got {v!r}", arg)
    return float(v)


@_register(
    "circle(center, radius)",
    "The disc of points closer than radius to center: a shape to keep out of (e.g. "
    "circle(ball.pos, 0.5 + field.robot_radius)).",
)
def _circle(center: Any, radius: Any) -> Shape:
    c = _point(center, "center")
    return Disc(float(c.x), float(c.y), _length(radius, "radius"))


@_register(
    "corridor(a, b, width)",
    "The points closer than width to the segment a-b (a stadium), e.g. the ball-placement "
    "corridor corridor(ball.pos, placement, 0.6).",
)
def _corridor(a: Any, b: Any, width: Any) -> Shape:
    pa, pb = _point(a, "a"), _point(b, "b")
    return Capsule(float(pa.x), float(pa.y), float(pb.x), float(pb.y), _length(width, "width"))


@_register(
    "defense_area(side='ours', margin=0)",
    "Our (or 'theirs') defence area grown by margin (corners rounded: every point of its edge "
    "is margin from the area), as a shape.",
    field=True,
    choices={"side": SIDES},
)
def _defense_area_shape(f: FieldGeometry, side: Any, margin: Any) -> Shape:
    return _area_shape(f, _side_sign(side), _length(margin, "margin"))


@lru_cache(maxsize=64)
def _area_shape(f: FieldGeometry, sgn: int, m: float) -> Shape:
    """Cached: the shape (and its boundary curves) depends on the field and margin only."""
    return defense_area(f, sgn, m)


@_register(
    "goal(side='ours', margin=0)",
    "Our (or 'theirs') goal, from its goal line to its back, grown by margin, as a shape "
    "(robots cannot stand in it).",
    field=True,
    choices={"side": SIDES},
)
def _goal_shape(f: FieldGeometry, side: Any, margin: Any) -> Shape:
    return _goal_box(f, _side_sign(side), _length(margin, "margin"))


@lru_cache(maxsize=64)
def _goal_box(f: FieldGeometry, sgn: int, m: float) -> Shape:
    g, hl = f.goal_width / 2, f.half_length
    if sgn < 0:
        return Box(-hl - f.goal_depth, -hl, -g, g, m)
    return Box(hl, hl + f.goal_depth, -g, g, m)


@_register(
    "half_plane(point, normal)",
    "The points beyond the line through point, on the side normal points to, as a shape: "
    "half_plane((-0.13, 0), (1, 0)) is everything with x > -0.13.",
)
def _half_plane(point: Any, normal: Any) -> Shape:
    p, n = _point(point, "point"), _vec(normal, "normal")
    length = n.norm
    if length == 0 or not math.isfinite(length):
        raise FunctionError("the normal must be a non-zero vector", "normal")
    nx, ny = n.x / length, n.y / length
    return HalfPlane(nx, ny, nx * p.x + ny * p.y)


@_register(
    "off_field(margin=0, except_near=none, radius=1)",
    "Everything beyond the playing area grown by margin, as a shape: off_field(field.boundary "
    "- field.robot_radius) is where a robot's centre cannot go; off_field(-field.robot_radius) "
    "keeps robots wholly inside the lines. With except_near (a point: the ball), not within "
    "radius of it (a robot may step out where the ball is).",
    field=True,
)
def _off_field(f: FieldGeometry, margin: Any, except_near: Any, radius: Any) -> Shape:
    shape = _off_field_shape(f, float(_num(margin, "margin")))
    if except_near is None:
        return shape
    c = _point(except_near, "except_near")
    return Both(shape, Outside(Disc(float(c.x), float(c.y), _length(radius, "radius"))))


@lru_cache(maxsize=64)
def _off_field_shape(f: FieldGeometry, m: float) -> Shape:
    hx, hy = f.half_length + m, f.half_width + m
    if hx <= 0 or hy <= 0:
        raise FunctionError(f"margin {m!r} shrinks the field to nothing", "margin")
    return Outside(Box(-hx, hx, -hy, hy))


def _outside_work(args: Sequence[Any]) -> int:
    shapes = args[1]
    m = len(shapes) if type(shapes) in (list, tuple) else 1
    return 1 + 8 * m * m  # at worst every pair of the shapes' boundary curves is crossed


def _spread_work(args: Sequence[Any]) -> int:
    points, avoid = args[0], args[2]
    n = len(points) if type(points) in (list, tuple) else 1
    m = len(avoid) if type(avoid) in (list, tuple) else 1
    return 1 + n * m + n * (m + n) ** 2 // 8  # a check per point, a search per moved point


@_register(
    "outside(p, shapes)",
    "The point nearest p that is outside every shape (a shape or a list of shapes; p itself if "
    "it already is).",
    work=_outside_work,
)
def _outside(p: Any, shapes: Any) -> Vec:
    q = _point(p, "p")
    found = nearest_outside(q, _shapes(shapes, "shapes"))
    if not found[1]:
        raise FunctionError("no point outside every shape was found near p", "shapes")
    return new_vec(float(found[0][0]), float(found[0][1]))


@_register(
    "spread(points, gap, avoid=none)",
    "The points in order, each moved to the nearest place at least gap from the points before "
    "it and outside every shape of avoid (a point already there stays): earlier points keep "
    "their places.",
    work=_spread_work,
)
def _spread(points: Any, gap: Any, avoid: Any) -> list[Vec]:
    pts = [x if type(x) is Vec else _point(x, "points") for x in _list(points, "points")]
    g = _length(gap, "gap")
    placed = place(pts, _shapes(avoid, "avoid"), gap=g)
    if not all(pl.found for pl in placed):
        raise FunctionError("spread found no free place for a point", "points")
    return [pl.point if type(pl.point) is Vec else new_vec(*map(float, pl.point)) for pl in placed]


@_register(
    "defense_line(p, offset=0, margin=0)",
    "Where the ray from our goal centre toward p crosses the line margin from our defence area "
    "(round at the corners), moved offset metres along that line (positive: toward positive y; "
    "it ends at the goal line): defenders side by side without overlapping.",
    field=True,
)
def _defense_line(f: FieldGeometry, p: Any, offset: Any, margin: Any) -> Vec:
    q = p if type(p) is Vec else _point(p, "p")
    d = offset if type(offset) is float or type(offset) is int else _num(offset, "offset")
    m = _length(margin, "margin")
    hl, depth, w = f.half_length, f.defense_depth, f.defense_width / 2
    arc = math.pi / 2 * m
    total = 2 * depth + 2 * arc + 2 * w
    ux, uy = q.x + hl, q.y  # from the goal centre
    if ux <= 0 and uy == 0:
        s = total / 2
    elif ux <= 0:
        s = total if uy > 0 else 0.0
    else:
        s = _line_position(ux, uy, depth, w, m, arc)
    s = min(max(s + d, 0.0), total)
    x, y = _line_point(s, depth, w, m, arc)
    return new_vec(x - hl, y)


def _line_position(ux: float, uy: float, depth: float, w: float, m: float, arc: float) -> float:
    """Arc length (from the goal line at negative y) where the ray (ux, uy) crosses the line."""
    t = (depth + m) / ux  # the front edge
    if abs(uy * t) <= w:
        return depth + arc + (uy * t + w)
    t = (w + m) / abs(uy)  # a side edge
    if ux * t <= depth:
        return ux * t if uy < 0 else 2 * depth + 2 * arc + 2 * w - ux * t
    # a round corner: the ray leaves the circle of radius m about the area's corner
    cy = math.copysign(w, uy)
    b = ux * depth + uy * cy
    c = depth * depth + cy * cy - m * m
    n2 = ux * ux + uy * uy
    t = (b + math.sqrt(max(b * b - n2 * c, 0.0))) / n2
    a = math.atan2(uy * t - cy, ux * t - depth)
    if uy < 0:
        return depth + m * (a + math.pi / 2)
    return depth + arc + 2 * w + m * a


def _line_point(s: float, depth: float, w: float, m: float, arc: float) -> tuple[float, float]:
    """The point at arc length s along the line (x measured from the goal line)."""
    if s <= depth:
        return s, -w - m
    s -= depth
    if s <= arc and m > 0:
        a = s / m - math.pi / 2
        return depth + m * math.cos(a), -w + m * math.sin(a)
    s -= arc
    if s <= 2 * w:
        return depth + m, -w + s
    s -= 2 * w
    if s <= arc and m > 0:
        a = s / m
        return depth + m * math.cos(a), w + m * math.sin(a)
    s -= arc
    return depth - s, w + m


@_register(
    "index_of(list, item)",
    "The position of item in the list (0 for the first; error if it is not there), e.g. a "
    "for_each item's place in the list it came from.",
)
def _index_of(xs: Any, item: Any) -> int:
    items = _list(xs, "list")
    for i, x in enumerate(items):
        if x is item:
            return i
    for i, x in enumerate(items):
        if x == item:
            return i
    raise FunctionError(f"{show(item)} is not in the list", "item")
