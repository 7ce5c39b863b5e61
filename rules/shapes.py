"""Keep-out shapes: signed distances, outlines to draw, and the nearest point outside them.

A shape is a region of the plane a robot's centre must not be in (the rulebook's zones, already
grown by the robot's radius, and the regions a coach names with ``circle(...)``,
``corridor(...)``, ``defense_area(...)`` in a rules file). Every shape gives

* ``distance(x, y)``: signed, in metres: negative inside (forbidden), positive outside, and
  1-Lipschitz (moving a point by d changes it by at most d); for discs, corridors, boxes and
  half-planes it is the exact Euclidean distance to the boundary;
* ``curves()``: the lines and circles its boundary is made of (for the solver);
* ``grown(d)``: the shape grown (or, for negative ``d``, shrunk) by ``d`` metres;
* ``mirrored()``: the shape seen by the other team (half a turn about the centre spot);
* ``outline(half_length, half_width)``: a polygon to draw, clipped to that rectangle;
* ``describe()``: JSON-ready data (``kind`` and parameters).

:func:`nearest_outside` finds the point nearest to a given one that lies outside every shape of
a list: exactly, from the boundary curves (the optimum is the projection onto one boundary curve
or a crossing of two), not by sampling.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

from .geometry import Vec

if TYPE_CHECKING:
    from .world import FieldGeometry

TOL = 1e-9
"""A point this close to a boundary (metres) counts as outside: boundaries are legal."""

_SQRT_HALF = math.sqrt(0.5)


# --- boundary curves ----------------------------------------------------------------------------


class Line:
    """An infinite line through (px, py) with unit direction (dx, dy)."""

    __slots__ = ("dx", "dy", "px", "py")

    def __init__(self, px: float, py: float, dx: float, dy: float) -> None:
        self.px, self.py, self.dx, self.dy = px, py, dx, dy

    def gap(self, x: float, y: float) -> float:
        """Unsigned distance from (x, y) to the line."""
        return abs((x - self.px) * self.dy - (y - self.py) * self.dx)

    def feet(self, x: float, y: float) -> list[tuple[float, float]]:
        t = (x - self.px) * self.dx + (y - self.py) * self.dy
        return [(self.px + self.dx * t, self.py + self.dy * t)]


class Circle:
    """A circle of centre (cx, cy) and radius r."""

    __slots__ = ("cx", "cy", "r")

    def __init__(self, cx: float, cy: float, r: float) -> None:
        self.cx, self.cy, self.r = cx, cy, r

    def gap(self, x: float, y: float) -> float:
        return abs(math.hypot(x - self.cx, y - self.cy) - self.r)

    def feet(self, x: float, y: float) -> list[tuple[float, float]]:
        dx, dy = x - self.cx, y - self.cy
        n = math.hypot(dx, dy)
        r, cx, cy = self.r, self.cx, self.cy
        if n < 1e-12:  # at the centre every point is as near: try the eight compass points
            return [
                (cx + r * ux, cy + r * uy)
                for ux, uy in (
                    (-1.0, 0.0),
                    (1.0, 0.0),
                    (0.0, 1.0),
                    (0.0, -1.0),
                    (-_SQRT_HALF, _SQRT_HALF),
                    (-_SQRT_HALF, -_SQRT_HALF),
                    (_SQRT_HALF, _SQRT_HALF),
                    (_SQRT_HALF, -_SQRT_HALF),
                )
            ]
        ux, uy = dx / n, dy / n
        return [(cx + r * ux, cy + r * uy), (cx - r * ux, cy - r * uy)]


Curve = Line | Circle


def crossings(a: Curve, b: Curve) -> list[tuple[float, float]]:
    """Where two curves cross (empty when parallel, apart or the same)."""
    if isinstance(a, Line) and isinstance(b, Line):
        den = a.dx * b.dy - a.dy * b.dx
        if abs(den) < 1e-12:
            return []
        t = ((b.px - a.px) * b.dy - (b.py - a.py) * b.dx) / den
        return [(a.px + a.dx * t, a.py + a.dy * t)]
    if isinstance(a, Circle) and isinstance(b, Line):
        a, b = b, a
    if isinstance(a, Line) and isinstance(b, Circle):
        # foot of the centre on the line, then +- along it
        t = (b.cx - a.px) * a.dx + (b.cy - a.py) * a.dy
        fx, fy = a.px + a.dx * t, a.py + a.dy * t
        h2 = b.r * b.r - ((fx - b.cx) ** 2 + (fy - b.cy) ** 2)
        if h2 < 0:
            return []
        h = math.sqrt(h2)
        return [(fx + a.dx * h, fy + a.dy * h), (fx - a.dx * h, fy - a.dy * h)]
    assert isinstance(a, Circle) and isinstance(b, Circle)
    dx, dy = b.cx - a.cx, b.cy - a.cy
    d = math.hypot(dx, dy)
    if d < 1e-12 or d > a.r + b.r or d < abs(a.r - b.r):
        return []
    m = (d * d + a.r * a.r - b.r * b.r) / (2 * d)
    h = math.sqrt(max(a.r * a.r - m * m, 0.0))
    mx, my = a.cx + dx * m / d, a.cy + dy * m / d
    return [(mx - dy * h / d, my + dx * h / d), (mx + dy * h / d, my - dx * h / d)]


# --- shapes -------------------------------------------------------------------------------------


def _circle_points(cx: float, cy: float, r: float, a0: float, a1: float, n: int) -> list[Vec]:
    return [
        Vec(cx + r * math.cos(a0 + (a1 - a0) * i / n), cy + r * math.sin(a0 + (a1 - a0) * i / n))
        for i in range(n + 1)
    ]


@dataclass(frozen=True)
class Outline:
    """A polygon to draw a shape with.

    Attributes:
        points: The polygon's corners, in order (not repeated at the end).
        forbidden_inside: True when the region inside the polygon is the forbidden one; False
            when everything outside it is (the field margin, the keeper's goal line).
    """

    points: tuple[Vec, ...]
    forbidden_inside: bool = True


class Shape:
    """Base class of keep-out shapes (see the module docstring)."""

    kind = "shape"

    def distance(self, x: float, y: float) -> float:
        raise NotImplementedError

    def curves(self) -> tuple[Curve, ...]:
        """The boundary's lines and circles (computed once per shape)."""
        cached: tuple[Curve, ...] | None = self.__dict__.get("_curves_cache")
        if cached is None:
            cached = self._curves()
            self.__dict__["_curves_cache"] = cached  # frozen fields stay untouched
        return cached

    def _curves(self) -> tuple[Curve, ...]:
        raise NotImplementedError

    def grown(self, d: float) -> Shape:
        raise NotImplementedError

    def mirrored(self) -> Shape:
        raise NotImplementedError

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        raise NotImplementedError

    def contains(self, p: Vec) -> bool:
        """Whether ``p`` is inside (forbidden); the boundary itself is outside."""
        return self.distance(p[0], p[1]) < -TOL

    def bounds(self) -> tuple[float, float, float, float] | None:
        """A box (x0, x1, y0, y1) holding the whole forbidden region, or None if unbounded."""
        return None

    def core(self) -> tuple[float, float, float, float] | None:
        """A box (x0, x1, y0, y1) wholly outside the forbidden region, or None."""
        return None


# The frozen records a frame makes by the dozen (here, rules.legal.Move, rules.analyzer.TaskInfo,
# rules.sslrules.rulebook's Zone/Target/Violation, rules.sslrules.inplay.PlayState and
# assign.hysteresis.HysteresisStep) write their fields in a hand-written __init__, checked
# against their fields by tests/test_records.py. Measured against @dataclass(frozen=True)'s
# generated __init__ (which sets each field through object.__setattr__; slots=True does the
# same), both swapped in one process and interleaved on `python -m rolecall.app.bench.frame`'s
# worlds (3 rounds x 7 situations x 150 frames, 2-core shared machine): the generated ones
# made the full frame 5.9 % slower (sum of the medians 6,191 µs against 5,846 µs; slower in 6
# of 7 situations), the records' constructors alone 2.2-4.6x slower each (timeit), and a frame
# builds about 50 of them (22 Move, 14 TaskInfo, 10 Disc). Not within noise: they stay.
@dataclass(frozen=True, eq=True, init=False)
class Disc(Shape):
    """The points closer than ``radius`` to ``(cx, cy)``."""

    cx: float
    cy: float
    radius: float
    kind = "disc"

    def __init__(self, cx: float, cy: float, radius: float) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["cx"] = cx
        d["cy"] = cy
        d["radius"] = radius

    def distance(self, x: float, y: float) -> float:
        return math.hypot(x - self.cx, y - self.cy) - self.radius

    def _curves(self) -> tuple[Curve, ...]:
        return (Circle(self.cx, self.cy, self.radius),)

    def bounds(self) -> tuple[float, float, float, float] | None:
        r = self.radius
        return (self.cx - r, self.cx + r, self.cy - r, self.cy + r)

    def grown(self, d: float) -> Disc:
        return Disc(self.cx, self.cy, max(self.radius + d, 0.0))

    def mirrored(self) -> Disc:
        return Disc(0.0 - self.cx, 0.0 - self.cy, self.radius)

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        pts = _circle_points(self.cx, self.cy, self.radius, 0.0, math.tau, segments)[:-1]
        return Outline(tuple(pts))

    def describe(self) -> dict[str, Any]:
        return {"kind": "disc", "center": [self.cx, self.cy], "radius": self.radius}


@dataclass(frozen=True, eq=True, init=False)
class Capsule(Shape):
    """The points closer than ``radius`` to the segment (ax, ay)-(bx, by): a stadium."""

    ax: float
    ay: float
    bx: float
    by: float
    radius: float
    kind = "capsule"

    def __init__(self, ax: float, ay: float, bx: float, by: float, radius: float) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["ax"] = ax
        d["ay"] = ay
        d["bx"] = bx
        d["by"] = by
        d["radius"] = radius

    def _seg(self, x: float, y: float) -> float:
        dx, dy = self.bx - self.ax, self.by - self.ay
        n2 = dx * dx + dy * dy
        t = 0.0 if n2 == 0 else min(max(((x - self.ax) * dx + (y - self.ay) * dy) / n2, 0.0), 1.0)
        return math.hypot(x - self.ax - dx * t, y - self.ay - dy * t)

    def distance(self, x: float, y: float) -> float:
        return self._seg(x, y) - self.radius

    def _curves(self) -> tuple[Curve, ...]:
        r = self.radius
        out: list[Curve] = [Circle(self.ax, self.ay, r)]
        dx, dy = self.bx - self.ax, self.by - self.ay
        n = math.hypot(dx, dy)
        if n > 1e-12:
            ux, uy = dx / n, dy / n
            out.append(Circle(self.bx, self.by, r))
            out.append(Line(self.ax - uy * r, self.ay + ux * r, ux, uy))
            out.append(Line(self.ax + uy * r, self.ay - ux * r, ux, uy))
        return tuple(out)

    def bounds(self) -> tuple[float, float, float, float] | None:
        r = self.radius
        return (
            min(self.ax, self.bx) - r,
            max(self.ax, self.bx) + r,
            min(self.ay, self.by) - r,
            max(self.ay, self.by) + r,
        )

    def grown(self, d: float) -> Capsule:
        return Capsule(self.ax, self.ay, self.bx, self.by, max(self.radius + d, 0.0))

    def mirrored(self) -> Capsule:
        return Capsule(0.0 - self.ax, 0.0 - self.ay, 0.0 - self.bx, 0.0 - self.by, self.radius)

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        a = math.atan2(self.by - self.ay, self.bx - self.ax)
        n = max(segments // 2, 2)
        pts = _circle_points(self.bx, self.by, self.radius, a - math.pi / 2, a + math.pi / 2, n)
        pts += _circle_points(self.ax, self.ay, self.radius, a + math.pi / 2, a + 1.5 * math.pi, n)
        return Outline(tuple(pts))

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "capsule",
            "a": [self.ax, self.ay],
            "b": [self.bx, self.by],
            "radius": self.radius,
        }


@dataclass(frozen=True, eq=True, init=False)
class Box(Shape):
    """The points closer than ``radius`` to the rectangle [x0, x1] x [y0, y1] (or inside it).

    With ``radius`` 0 it is the rectangle itself; with a positive radius its corners are round
    (every boundary point is exactly ``radius`` from the rectangle).
    """

    x0: float
    x1: float
    y0: float
    y1: float
    radius: float = 0.0
    kind = "box"
    half: tuple[float, float, float, float] = field(init=False, repr=False, compare=False)
    """The centre and half sizes ``(cx, cy, hx, hy)``, computed once (distance's own terms)."""

    def __init__(self, x0: float, x1: float, y0: float, y1: float, radius: float = 0.0) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["x0"] = x0
        d["x1"] = x1
        d["y0"] = y0
        d["y1"] = y1
        d["radius"] = radius
        d["half"] = ((x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2)

    def distance(self, x: float, y: float) -> float:
        cx, cy, hx, hy = self.half
        qx = abs(x - cx) - hx
        qy = abs(y - cy) - hy
        if qx > 0 or qy > 0:
            return math.hypot(max(qx, 0.0), max(qy, 0.0)) - self.radius
        return max(qx, qy) - self.radius

    def _curves(self) -> tuple[Curve, ...]:
        r = self.radius
        x0, x1, y0, y1 = self.x0, self.x1, self.y0, self.y1
        out: list[Curve] = [
            Line(x0 - r, y0, 0.0, 1.0),
            Line(x1 + r, y0, 0.0, 1.0),
            Line(x0, y0 - r, 1.0, 0.0),
            Line(x0, y1 + r, 1.0, 0.0),
        ]
        if r > 0:
            out += [Circle(x0, y0, r), Circle(x0, y1, r), Circle(x1, y0, r), Circle(x1, y1, r)]
        return tuple(out)

    def bounds(self) -> tuple[float, float, float, float] | None:
        r = self.radius
        return (self.x0 - r, self.x1 + r, self.y0 - r, self.y1 + r)

    def grown(self, d: float) -> Box:
        if d >= 0 or self.radius + d >= 0:
            return Box(self.x0, self.x1, self.y0, self.y1, self.radius + d)
        s = -(self.radius + d)  # shrink the rectangle itself by what the radius cannot give
        cx, cy = (self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2
        return Box(
            min(self.x0 + s, cx), max(self.x1 - s, cx), min(self.y0 + s, cy), max(self.y1 - s, cy)
        )

    def mirrored(self) -> Box:
        return Box(0.0 - self.x1, 0.0 - self.x0, 0.0 - self.y1, 0.0 - self.y0, self.radius)

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        r = self.radius
        x0, x1, y0, y1 = self.x0, self.x1, self.y0, self.y1
        if r <= 0:
            return Outline((Vec(x0, y0), Vec(x1, y0), Vec(x1, y1), Vec(x0, y1)))
        n = max(segments // 4, 1)
        h = math.pi / 2
        pts = _circle_points(x1, y0, r, -h, 0.0, n) + _circle_points(x1, y1, r, 0.0, h, n)
        pts += _circle_points(x0, y1, r, h, 2 * h, n) + _circle_points(x0, y0, r, 2 * h, 3 * h, n)
        return Outline(tuple(pts))

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "box",
            "x": [self.x0, self.x1],
            "y": [self.y0, self.y1],
            "radius": self.radius,
        }


@dataclass(frozen=True, eq=True, init=False)
class HalfPlane(Shape):
    """The points p with ``nx * p.x + ny * p.y > offset`` (``(nx, ny)`` a unit normal)."""

    nx: float
    ny: float
    offset: float
    kind = "half_plane"

    def __init__(self, nx: float, ny: float, offset: float) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["nx"] = nx
        d["ny"] = ny
        d["offset"] = offset

    def distance(self, x: float, y: float) -> float:
        return self.offset - (self.nx * x + self.ny * y)

    def _curves(self) -> tuple[Curve, ...]:
        return (Line(self.nx * self.offset, self.ny * self.offset, -self.ny, self.nx),)

    def grown(self, d: float) -> HalfPlane:
        return HalfPlane(self.nx, self.ny, self.offset - d)

    def mirrored(self) -> HalfPlane:
        return HalfPlane(0.0 - self.nx, 0.0 - self.ny, self.offset)

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        rect = [
            Vec(-half_length, -half_width),
            Vec(half_length, -half_width),
            Vec(half_length, half_width),
            Vec(-half_length, half_width),
        ]
        out: list[Vec] = []
        for i, a in enumerate(rect):  # Sutherland-Hodgman: keep the forbidden side
            b = rect[(i + 1) % 4]
            da, db = self.distance(a.x, a.y), self.distance(b.x, b.y)
            if da <= 0:
                out.append(a)
            if (da < 0) != (db < 0) and da != db:
                t = da / (da - db)
                out.append(Vec(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t))
        return Outline(tuple(out))

    def describe(self) -> dict[str, Any]:
        return {"kind": "half_plane", "normal": [self.nx, self.ny], "offset": self.offset}


@dataclass(frozen=True, eq=True, init=False)
class Outside(Shape):
    """Everything outside ``inner``: a keep-in region (the field margin, the keeper's line)."""

    inner: Shape
    kind = "outside"

    def __init__(self, inner: Shape) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["inner"] = inner

    def distance(self, x: float, y: float) -> float:
        return -self.inner.distance(x, y)

    def _curves(self) -> tuple[Curve, ...]:
        return self.inner.curves()

    def core(self) -> tuple[float, float, float, float] | None:
        inner = self.inner
        if isinstance(inner, Box):  # the rectangle itself is inside the box, so legal here
            return (inner.x0, inner.x1, inner.y0, inner.y1)
        return None

    def grown(self, d: float) -> Outside:
        return Outside(self.inner.grown(-d))

    def mirrored(self) -> Outside:
        return Outside(self.inner.mirrored())

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        inner = self.inner.outline(half_length, half_width, segments=segments)
        return Outline(inner.points, not inner.forbidden_inside)

    def describe(self) -> dict[str, Any]:
        return {"kind": "outside", "of": self.inner.describe()}


@dataclass(frozen=True, eq=True, init=False)
class Both(Shape):
    """The points inside both ``a`` and ``b`` (drawn as ``a``'s outline)."""

    a: Shape
    b: Shape
    kind = "both"

    def __init__(self, a: Shape, b: Shape) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["a"] = a
        d["b"] = b

    def distance(self, x: float, y: float) -> float:
        return max(self.a.distance(x, y), self.b.distance(x, y))

    def _curves(self) -> tuple[Curve, ...]:
        return self.a.curves() + self.b.curves()

    def bounds(self) -> tuple[float, float, float, float] | None:
        return self.a.bounds() or self.b.bounds()

    def core(self) -> tuple[float, float, float, float] | None:
        return self.a.core() or self.b.core()  # outside either one: outside both

    def grown(self, d: float) -> Both:
        return Both(self.a.grown(d), self.b.grown(d))

    def mirrored(self) -> Both:
        return Both(self.a.mirrored(), self.b.mirrored())

    def outline(self, half_length: float, half_width: float, *, segments: int = 48) -> Outline:
        return self.a.outline(half_length, half_width, segments=segments)

    def describe(self) -> dict[str, Any]:
        return {"kind": "both", "a": self.a.describe(), "b": self.b.describe()}


# --- the solver ---------------------------------------------------------------------------------

MAX_SEARCH = 64.0
"""The solver gives up beyond this distance (metres): larger than any SSL field."""


def defense_area(f: FieldGeometry, sign: float, grow: float = 0.0) -> Box:
    """The defence area on the side of ``sign`` (negative: ours, at negative x; positive:
    theirs) grown by ``grow`` metres (corners rounded), as a :class:`Box`: the one definition
    the expression library and the rulebook share."""
    hl, half = f.half_length, f.defense_width / 2
    if sign < 0:
        return Box(-hl, -hl + f.defense_depth, -half, half, grow)
    return Box(hl - f.defense_depth, hl, -half, half, grow)


def nearest_outside(p: Vec, shapes: Sequence[Shape], *, margin: float = 0.0) -> tuple[Vec, bool]:
    """The point nearest to ``p`` that is outside every shape (each grown by ``margin``).

    Exact up to rounding: the nearest legal point is ``p`` itself, the nearest point of one
    boundary curve, or a crossing of two boundary curves, and every such candidate within the
    search radius is tried, nearest first.

    Args:
        p: The point.
        shapes: The keep-out shapes.
        margin: Extra room in metres beyond every shape's boundary.

    Returns:
        ``(point, found)``; ``found`` is False (and ``point`` is ``p``) when no point outside
        every shape lies within :data:`MAX_SEARCH` metres.
    """
    x, y = float(p[0]), float(p[1])
    gs = [s.grown(margin) for s in shapes] if margin else list(shapes)
    hypot = math.hypot
    ds = [  # Disc.distance inline: place() hands over a disc per point already placed
        hypot(x - s.cx, y - s.cy) - s.radius if type(s) is Disc else s.distance(x, y) for s in gs
    ]
    if not gs:
        return p, True
    deep, low = 0, ds[0]  # the deepest shape (the first of the least distance) and its depth
    for i, d in enumerate(ds):
        if d < low:
            deep, low = i, d
    if low >= -TOL:
        return p, True
    lower = -low  # every legal point is at least this far
    legal = _legal

    # The usual case: the way out of the deepest shape is free, and no legal point is nearer.
    deepest = gs[deep]
    close = 2.0 * lower + 1e-9
    close_by = [s for s, d in zip(gs, ds, strict=True) if d < close]
    for c in deepest.curves():
        for qx, qy in c.feet(x, y):
            if abs(math.hypot(qx - x, qy - y) - lower) <= 1e-9 and legal(qx, qy, close_by):
                return Vec(qx, qy), True

    radius = max(2.0 * lower, lower + 0.1)
    order = sorted(range(len(gs)), key=ds.__getitem__)
    while radius <= MAX_SEARCH:
        # Deepest first: a candidate near p is most likely inside the shapes p is deepest in,
        # so legal() rejects it after a call or two.
        relevant = [gs[k] for k in order if ds[k] < radius]
        curves = [c for s in relevant for c in s.curves() if c.gap(x, y) <= radius]
        # 1. the nearest points of single curves
        singles = sorted(
            ((qx - x) ** 2 + (qy - y) ** 2, qx, qy) for c in curves for qx, qy in c.feet(x, y)
        )
        best: tuple[float, float, float] | None = None
        for d2, qx, qy in singles:
            if d2 > radius * radius:
                break
            if legal(qx, qy, relevant):
                best = (d2, qx, qy)
                break
        if best is not None and math.sqrt(best[0]) <= lower + 1e-12:
            return Vec(best[1], best[2]), True  # as near as any legal point can be
        # 2. crossings of two curves, only those nearer than the best so far
        reach = math.sqrt(best[0]) if best is not None else radius
        near = [c for c in curves if c.gap(x, y) <= reach + 1e-12]
        crossed: list[tuple[float, float, float]] = []
        for i, a in enumerate(near):
            for b in near[i + 1 :]:
                for qx, qy in crossings(a, b):
                    d2 = (qx - x) ** 2 + (qy - y) ** 2
                    if d2 <= reach * reach + 1e-12:
                        crossed.append((d2, qx, qy))
        crossed.sort()
        for d2, qx, qy in crossed:
            if best is not None and d2 >= best[0]:
                break
            if legal(qx, qy, relevant):
                best = (d2, qx, qy)
                break
        if best is not None:
            return Vec(best[1], best[2]), True
        radius *= 2.0
    return p, False


def _legal(qx: float, qy: float, relevant: list[Shape]) -> bool:
    """Whether (qx, qy) is outside every shape of ``relevant`` (the solver's inner loop)."""
    for s in relevant:  # noqa: SIM110 (a plain loop: this is the solver's inner loop)
        if s.distance(qx, qy) < -TOL:
            return False
    return True


class Placed(NamedTuple):
    """One point of :func:`place`: where it went and why (a named tuple: cheap to make).

    Attributes:
        point: The point it was moved to (the given point when nothing moved it).
        broken: Indices (into ``shapes``) of the shapes the given point was inside.
        overlap: The given point was closer than ``gap`` to a point before it (or a fixed one).
        found: False when no point outside every shape was found nearby.
        blocked: The given point was closer than ``clear`` to an obstacle.
        left: The point moved, and no legal point was found inside its preferred region (see
            ``prefer`` of :func:`place`): it went outside that region.
    """

    point: Vec
    broken: tuple[int, ...] = ()
    overlap: bool = False
    found: bool = True
    blocked: bool = False
    left: bool = False

    @property
    def moved(self) -> bool:
        return bool(self.broken) or self.overlap or self.blocked


def screen(shape: Shape) -> Callable[[float, float], bool]:
    """A fast test of whether a point is inside ``shape``: a bounding-box check first, the
    exact signed distance only for points it cannot rule out."""
    dist = shape.distance
    box = shape.bounds()
    if box is not None:
        x0, x1, y0, y1 = box

        def inside_bounded(x: float, y: float) -> bool:
            if x < x0 or x > x1 or y < y0 or y > y1:
                return False
            return dist(x, y) < -TOL

        return inside_bounded
    core = shape.core()
    if core is not None:
        c0, c1, c2, c3 = core

        def inside_around(x: float, y: float) -> bool:
            if c0 <= x <= c1 and c2 <= y <= c3:
                return False
            return dist(x, y) < -TOL

        return inside_around
    return lambda x, y: dist(x, y) < -TOL


def _inside_pairs(
    xy: list[tuple[float, float]],
    shapes: Sequence[Shape],
    applies: Sequence[Sequence[bool]] | None,
) -> dict[int, list[int]]:
    """Point index -> indices of the shapes it is inside (only points inside any)."""
    bad: dict[int, list[int]] = {}
    for k, sh in enumerate(shapes):
        row = None if applies is None else applies[k]
        dist = sh.distance
        box = sh.bounds()
        if box is not None:
            x0, x1, y0, y1 = box
            for i, (x, y) in enumerate(xy):
                if x < x0 or x > x1 or y < y0 or y > y1:
                    continue
                if (row is None or row[i]) and dist(x, y) < -TOL:
                    bad.setdefault(i, []).append(k)
            continue
        core = sh.core()
        for i, (x, y) in enumerate(xy):
            if core is not None and core[0] <= x <= core[1] and core[2] <= y <= core[3]:
                continue
            if (row is None or row[i]) and dist(x, y) < -TOL:
                bad.setdefault(i, []).append(k)
    return bad


def _any_close(xy: list[tuple[float, float]], fixed: list[tuple[float, float]], g2: float) -> bool:
    """Whether two points (or a point and a fixed one) are closer than sqrt(g2)."""
    everything = sorted([*fixed, *xy])
    g = math.sqrt(g2)
    for i, (x, y) in enumerate(everything):  # sweep along x: only near neighbours compare
        for qx, qy in everything[i + 1 :]:
            if qx - x >= g:
                break
            if (qx - x) ** 2 + (qy - y) ** 2 < g2:
                return True
    return False


def _near_obstacles(
    xy: list[tuple[float, float]], obstacles: Sequence[tuple[float, float]], clear: float
) -> set[int]:
    """Indices of the points closer than ``clear`` to an obstacle.

    A plain loop with a cheap test on x first: for a frame's 11 points and 11 opponents it
    measured 2.5 times faster than one numpy pass (building the arrays costs more than the
    121 pairs).
    """
    lim = clear - TOL
    lim2 = lim * lim
    out: set[int] = set()
    for i, (x, y) in enumerate(xy):
        for ox, oy in obstacles:
            dx = x - ox
            if -lim < dx < lim:
                dy = y - oy
                if dx * dx + dy * dy < lim2:
                    out.add(i)
                    break
    return out


Preference = tuple[tuple["Shape", ...], tuple["Shape", ...]]
"""A point's preferred region for :func:`place`: ``(preferred, required)`` extra keep-out
shapes. A moved point goes to the nearest point outside the shapes and both lists; when there is
none, outside the shapes and ``required``; when there is none either, outside the shapes."""


def place(
    points: Sequence[Vec],
    shapes: Sequence[Shape],
    *,
    gap: float = 0.0,
    applies: Sequence[Sequence[bool]] | None = None,
    fixed: Sequence[Vec] = (),
    margin: float = 0.0,
    obstacles: Sequence[tuple[float, float]] = (),
    clear: float = 0.0,
    prefer: Callable[[int], Preference | None] | None = None,
) -> list[Placed]:
    """Places points in order: each outside the shapes and ``gap`` from the points before it.

    A point that is already outside every shape (that applies to it), at least ``gap`` from
    every point placed before it and from every ``fixed`` point, and at least ``clear`` from
    every obstacle stays where it is; any other moves to the nearest point that is
    (:func:`nearest_outside`, with ``margin`` to spare), inside its preferred region when it
    has one (``prefer``). Earlier points come first: they keep their places and later ones make
    way.

    Args:
        points: The points, in priority order.
        shapes: Keep-out shapes.
        gap: Least distance between two placed points (and from a fixed one).
        applies: Optional rows (one per shape) of one bool per point: which shapes bind which
            point (default: all bind all).
        fixed: Points already taken.
        margin: Room beyond a boundary a moved point keeps.
        obstacles: Centres every point keeps ``clear`` from (the opponents' robots).
        clear: Least distance from an obstacle.
        prefer: Called with a moved point's index: None or a :data:`Preference`, where that
            point should go (only the search for a moved point uses it; it never moves a point
            by itself).

    Returns:
        One :class:`Placed` per point, in order.
    """
    xy = [(float(p[0]), float(p[1])) for p in points]
    bad = _inside_pairs(xy, shapes, applies)
    near = _near_obstacles(xy, obstacles, clear) if clear > 0 else set()
    g2 = (gap - TOL) ** 2 if gap > 0 else 0.0
    fx = [(float(q[0]), float(q[1])) for q in fixed] if gap > 0 else []
    new = tuple.__new__  # Placed(p): the named tuple made without its Python __new__
    if not bad and not near and (gap <= 0 or not _any_close(xy, fx, g2)):
        return [new(Placed, (p, (), False, True, False, False)) for p in points]  # usual case
    grown: list[Shape] | None = None
    walls: list[Shape] = []  # Disc(obstacle, clear + margin), made once when needed
    out: list[Placed] = []
    taken = list(fx)
    discs: list[Shape] = []  # Disc(qx, qy, gap + margin) of taken[k], made once when needed
    for i, p in enumerate(points):
        x, y = xy[i]
        broken = tuple(bad.get(i, ()))
        blocked = i in near
        overlap = False
        if gap > 0:
            for qx, qy in taken:
                if (qx - x) ** 2 + (qy - y) ** 2 < g2:
                    overlap = True
                    break
        if not broken and not overlap and not blocked:
            out.append(new(Placed, (p, (), False, True, False, False)))
            taken.append((x, y))
            continue
        if grown is None:
            grown = [sh.grown(margin) for sh in shapes] if margin else list(shapes)
            if clear > 0:
                walls = [Disc(ox, oy, clear + margin) for ox, oy in obstacles]
        mine = [sh for k, sh in enumerate(grown) if applies is None or applies[k][i]]
        mine += walls
        if gap > 0:
            discs += [Disc(qx, qy, gap + margin) for qx, qy in taken[len(discs) :]]
            mine += discs
        pref = None if prefer is None else prefer(i)
        left = False
        if pref is None:
            q, found = nearest_outside(p, mine)
        else:
            q, (found, inside) = _preferred(p, mine, pref, margin)
            left = not inside
        out.append(Placed(q, broken, overlap, found, blocked, left))
        taken.append((float(q[0]), float(q[1])))
    return out


def _preferred(
    p: Vec, mine: list[Shape], pref: Preference, margin: float
) -> tuple[Vec, tuple[bool, bool]]:
    """:func:`place`'s search for a point with a preferred region: ``(point, (found, inside
    the preferred region))``."""
    preferred, required = pref
    extra = [*preferred, *required]
    if margin:
        extra = [sh.grown(margin) for sh in extra]
    q, found = nearest_outside(p, mine + extra)
    if found:
        return q, (True, True)
    if required:
        hard = [sh.grown(margin) for sh in required] if margin else list(required)
        q, found = nearest_outside(p, mine + hard)
        if found:
            return q, (True, False)
    q, found = nearest_outside(p, mine)
    return q, (found, False)
