"""The rulebook on the board: the command's zones (faint), moved points, and violations (red).

What is drawn, per analysed team in view (everything comes from the frame's
:class:`~rolecall.rules.FrameResult`, in world coordinates):

* **zones**: each rule's own region as the rulebook draws it (``Zone.area``: the 0.5 m circle
  around the ball, the kick-off half and centre circle, the penalty line, the ball-placement
  stadium, the band around their defence area, our defence area, the field margin, the
  keeper's goal line): a faint outline, and a faint fill where the region inside is the
  forbidden one. The zones of the first team in view are filled; another team's own zones
  are only outlined, dashed. Per-robot zones (halt) and the goals (not a rule) are not drawn.
  Outlines lie under the field markings: where a zone's edge is a line of the field, the white
  line stays crisp with a faint band around it.
* **moved points**: where the rulebook moved a coach's point, a faint ring at the coach's point
  joined by a faint line to the legal one (whose solid marker the scene draws with the tasks);
  a robot without a task that must leave its place gets a faint line to its holding spot and
  a solid marker there.
* **violations**: a red cross in a dashed red ring on every point that broke a rule (before
  legalisation), and on every point that still does after it: a mark on the field, never
  mistaken for a robot (a robot standing there shows through the cross and the gaps);
* **robots in a zone now**: a solid red ring around each robot that stands where the command
  forbids (it must leave): the round's answer (:func:`rolecall.app.board.standing.standing_in`),
  the one the read-out names too.

The zones' geometry is computed once per set of zones (:func:`zone_geometry`, cached: the zones
hold the command's shapes and the ball's position), and :class:`RulebookLayer` sends a layer to
the page only when it changed, so a frame whose zones are those of the frame before costs a
look-up and sends nothing.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import viser

from ...rules import FieldGeometry, FrameResult, Vec
from ...rules.shapes import Shape
from ...rules.sslrules.rulebook import Zone
from ..board.history import Frame
from ..board.session import TEAMS, TeamName, team_of
from ..board.standing import Standing, standing_in
from .field import (
    GROUND_RGB,
    HIDDEN_Z,
    IDLE_RGB,
    RGB,
    Z_ANALYSIS,
    Z_LINES,
    Z_MARKERS,
    Z_RINGS,
    Segment,
    dashed,
    hex_to_rgb,
    segment_colors,
    to_points,
)
from .rulebook_style import VIOLATION_RGB, ZONE_RGB, drawn_zones

ZONE_OPACITY = 0.13
"""How much of the zone colour a forbidden region's fill shows over the grass."""
ZONE_WIDTH = 0.035
"""Width of a zone's outline (metres): wider than the field's lines, which lie over it."""
VIOLATION_RADIUS = 0.19
"""A violation's ring: outside the robot's role disc."""
VIOLATION_WIDTH = 0.035
CROSS_ARM = 0.12
"""Half the length of each stroke of a violating point's cross (metres)."""
STANDING_RADIUS = 0.15
"""The solid red ring around a robot that stands in a zone: hugging the robot, inside a
violation's dashed ring."""
COACH_RADIUS = 0.07
"""The faint ring at a coach's point that the rulebook moved."""
MOVE_WIDTH = 0.014
FAINT = 0.45
"""How much of its own colour a faint mark keeps (the rest is grass)."""
Z_FILL = Z_LINES - 0.0014
Z_OUTLINE = Z_LINES - 0.0008
Z_VIOLATIONS = Z_ANALYSIS + 0.004


def faint(rgb: RGB, k: float = FAINT, *, ground: RGB = GROUND_RGB) -> RGB:
    """``rgb`` mixed with the grass: ``k`` of the colour, ``1 - k`` of the ground."""
    return (
        round(rgb[0] * k + ground[0] * (1 - k)),
        round(rgb[1] * k + ground[1] * (1 - k)),
        round(rgb[2] * k + ground[2] * (1 - k)),
    )


ZONE_LINE_RGB: RGB = faint(ZONE_RGB, 0.5)
"""A zone's outline: half amber, half grass."""


@lru_cache(maxsize=16)
def _unit_circle(n: int) -> tuple[tuple[float, float], ...]:
    """``(cos, sin)`` of ``2 pi k / n`` for ``k = 0 .. n`` (the ring's corners, made once)."""
    return tuple(
        (math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)) for k in range(n + 1)
    )


def ring(center: Vec, radius: float, n: int = 32) -> list[Segment]:
    """A circle around ``center`` as ``n`` segments."""
    cx, cy = center.x, center.y
    new = tuple.__new__  # Vec(x, y) without the named tuple's Python-level __new__
    pts = [new(Vec, (cx + radius * c, cy + radius * s)) for c, s in _unit_circle(n)]
    return list(itertools.pairwise(pts))


def loop(points: Sequence[Vec]) -> list[Segment]:
    """A closed polygon's edges, leaving out the ones of no length."""
    out: list[Segment] = []
    n = len(points)
    for k in range(n):
        a, b = points[k], points[(k + 1) % n]
        if math.hypot(b.x - a.x, b.y - a.y) > 1e-9:
            out.append((a, b))
    return out


def fan(points: Sequence[Vec]) -> list[tuple[int, int, int]]:
    """Triangles covering a convex polygon (indices into ``points``)."""
    return [(0, k, k + 1) for k in range(1, len(points) - 1)]


# -- zones --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ZoneGeometry:
    """The zones of a frame, ready to send (computed once per set of zones).

    Attributes:
        rules: The rules drawn, in order, each once.
        outline: Outline segments as viser takes them: ``(N, 2, 3)`` float32 at the outline's
            height (one segment under the grass when there is none).
        fill: Triangles of the forbidden regions filled, as ``(vertices (V, 3), faces (F, 3))``
            (vertices at the fill's height); None when nothing is filled.
    """

    rules: tuple[str, ...]
    outline: np.ndarray
    fill: tuple[np.ndarray, np.ndarray] | None

    @property
    def segments(self) -> list[Segment]:
        """The outline as 2-D segments (none for an empty outline)."""
        if self.outline[0, 0, 2] == HIDDEN_Z:
            return []
        return [
            (Vec(float(a[0]), float(a[1])), Vec(float(b[0]), float(b[1]))) for a, b in self.outline
        ]


@dataclass(frozen=True, eq=False)
class _Part:
    """One zone's share: outline segments ``(N, 2, 3)``, and fill vertices and faces."""

    outline: np.ndarray
    verts: np.ndarray
    faces: np.ndarray


@lru_cache(maxsize=256)
def _part(area: Shape, hl: float, hw: float, *, fill: bool) -> _Part | None:
    """One rule region's outline (dashed unless filled) and fill, clipped to ``hl`` × ``hw``."""
    shape = area.outline(hl, hw, segments=64)
    pts = shape.points
    if len(pts) < 2:
        return None
    edges = loop(pts)
    if not fill:
        edges = dashed(edges)
    outline = to_points(edges, Z_OUTLINE)
    if fill and shape.forbidden_inside and len(pts) >= 3:
        verts = np.array([(p.x, p.y, Z_FILL) for p in pts], np.float32)
        faces = np.array(fan(pts), np.uint32).reshape(-1, 3)
    else:
        verts, faces = np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)
    return _Part(outline, verts, faces)


NO_ZONES = ZoneGeometry((), to_points([], Z_OUTLINE), None)


@lru_cache(maxsize=64)
def zone_geometry(
    field: FieldGeometry, filled: tuple[Zone, ...], outlined: tuple[Zone, ...] = ()
) -> ZoneGeometry:
    """Outlines and fills of the zones (cached: the same zones give the same object; each
    zone's own share is cached too, so a frame whose ball moved rebuilds only the ball's).

    Args:
        field: The field (regions without bounds are clipped to it and its margin).
        filled: The zones of the first team in view: outlined, their forbidden regions filled.
        outlined: Another team's zones: those not among ``filled`` are outlined, dashed.
    """
    hl, hw = field.half_length + field.boundary, field.half_width + field.boundary
    first = drawn_zones(filled)
    mine = {(z.rule, z.area) for z in first}
    other = [z for z in drawn_zones(outlined) if (z.rule, z.area) not in mine]
    rules: list[str] = []
    parts: list[_Part] = []
    for zones, fill in ((first, True), (other, False)):
        for z in zones:
            part = _part(z.area, hl, hw, fill=fill)
            if part is None:
                continue
            parts.append(part)
            if z.rule not in rules:
                rules.append(z.rule)
    if not parts:
        return ZoneGeometry(tuple(rules), NO_ZONES.outline, None)
    outline = np.concatenate([p.outline for p in parts])
    mesh = None
    if any(len(p.faces) for p in parts):
        base = np.cumsum([0] + [len(p.verts) for p in parts[:-1]])
        verts = np.concatenate([p.verts for p in parts])
        faces = np.concatenate([p.faces + np.uint32(b) for p, b in zip(parts, base, strict=True)])
        mesh = (verts, faces.astype(np.uint32))
    return ZoneGeometry(tuple(rules), outline, mesh)


def clear_zone_cache() -> None:
    """Forgets every zone geometry built (the benchmark's cache misses)."""
    zone_geometry.cache_clear()
    _part.cache_clear()


# -- what to draw -------------------------------------------------------------------------------


@dataclass
class RulebookDrawing:
    """One frame's rulebook layers (pure data; :class:`RulebookLayer` sends it)."""

    zones: ZoneGeometry = NO_ZONES
    moves: list[Segment] = field(default_factory=list)
    """Faint: a ring at each coach's point that moved, and the line to its legal point."""
    move_colors: list[RGB] = field(default_factory=list)
    holding: list[Vec] = field(default_factory=list)
    """Solid markers: the holding spots of robots without a task that had to move."""
    violations: list[Vec] = field(default_factory=list)
    """Points that break a rule: the coach's (before legalisation) and any still illegal."""
    violation_rings: list[Segment] = field(default_factory=list)
    """Every red mark: a cross in a dashed ring per violating point, then a solid ring per
    robot standing in a zone."""
    standing: list[tuple[TeamName, int, Vec]] = field(default_factory=list)
    """Robots that stand in a zone now: team, id, where."""


def _role_of_task(result: FrameResult) -> dict[str, str]:
    roles = {t.key: t.role for t in result.tasks}
    if result.keeper_task is not None:
        roles[result.keeper_task.key] = result.keeper_task.role
    return roles


def rulebook_drawing(
    frame: Frame,
    *,
    view: Sequence[TeamName],
    role_colors: Mapping[str, str],
    zones: bool = True,
    standing: Standing | None = None,
) -> RulebookDrawing:
    """The rulebook's layers for ``frame`` (pure, so tests can check what a frame shows).

    Args:
        frame: The processed frame.
        view: The teams whose analysis is drawn.
        role_colors: Role name → ``#rrggbb``.
        zones: Draw the zones (the Board tab's *Show zones*); moves and violations always are.
        standing: The robots standing in a zone now, per team in view, as the round judged them
            once for this layer and the read-out (:func:`~..board.standing.standing_in`);
            None judges them here (a drawing made alone).
    """
    d = RulebookDrawing()
    results = frame.results
    shown = [(team, results[team]) for team in TEAMS if team in view and team in results]
    if zones and shown:
        first = shown[0][1].zones
        rest = tuple(z for _, r in shown[1:] for z in r.zones)
        d.zones = zone_geometry(frame.world.field, tuple(first), rest)
    seen: set[tuple[float, float]] = set()
    for team, result in shown:
        roles = _role_of_task(result)
        for key, m in result.moves.items():
            if not m.moved:
                continue
            rgb = faint(hex_to_rgb(role_colors.get(roles.get(key, ""), "#999999")))
            parts = [*ring(m.coach, COACH_RADIUS, 16), (m.coach, m.point)]
            d.moves += parts
            d.move_colors += [rgb] * len(parts)
        robots = {r.id: r for r in team_of(frame.world, team).all_robots}
        for rid, m in result.holding.items():
            if not m.moved or rid not in robots:
                continue
            d.moves.append((robots[rid].pos, m.point))
            d.move_colors.append(faint(IDLE_RGB, 0.7))
            d.holding.append(m.point)
    if standing is None:
        standing = standing_in(frame, view)
    stands: set[tuple[TeamName, int]] = set()
    for team, _ in shown:
        for v in standing.get(team, ()):
            if v.robot is not None and (team, v.robot) not in stands:
                stands.add((team, v.robot))
                d.standing.append((team, v.robot, v.point))
                d.violation_rings += ring(v.point, STANDING_RADIUS)
    # A robot without a task judged where it stands is that robot: its solid ring says it.
    seen.update((round(p.x, 3), round(p.y, 3)) for _, _, p in d.standing)
    for _, result in shown:
        for v in (*result.violations, *result.unresolved):
            spot = (round(v.point.x, 3), round(v.point.y, 3))
            if spot in seen:
                if v.point not in d.violations:
                    d.violations.append(v.point)
                continue
            seen.add(spot)
            d.violations.append(v.point)
            d.violation_rings += point_mark(v.point)
    return d


def point_mark(p: Vec) -> list[Segment]:
    """A violating point's mark: a cross on the point in a dashed ring (never a robot's
    outline: a solid ring is a robot in a zone)."""
    a = CROSS_ARM * math.sqrt(0.5)
    cross: list[Segment] = [
        (Vec(p.x - a, p.y - a), Vec(p.x + a, p.y + a)),
        (Vec(p.x - a, p.y + a), Vec(p.x + a, p.y - a)),
    ]
    return cross + ring(p, VIOLATION_RADIUS, 32)[::2]


# -- the layer ----------------------------------------------------------------------------------


def _hidden_mesh() -> tuple[np.ndarray, np.ndarray]:
    v = np.zeros((3, 3), np.float32)
    v[:, 2] = HIDDEN_Z
    v[1, 0] = v[2, 1] = 1e-3
    return v, np.array([[0, 1, 2]], np.uint32)


class RulebookLayer:
    """The scene nodes of the rulebook's layers, created once and updated in place.

    Call :meth:`update` inside the same ``server.atomic()`` as the scene's, so the page draws
    zones, markers and robots of one instant.

    Args:
        scene: The server's scene.
    """

    def __init__(self, scene: viser.SceneApi) -> None:
        empty = to_points([], 0.0)
        v, f = _hidden_mesh()
        self.fill = scene.add_mesh_simple(
            "/rulebook/zones/fill",
            v,
            f,
            color=ZONE_RGB,
            opacity=ZONE_OPACITY,
            side="double",
            cast_shadow=False,
            receive_shadow=False,
        )
        self.outline = scene.add_line_segments(  # one colour: three.js converts it itself
            "/rulebook/zones/outline", empty, ZONE_LINE_RGB, thickness=ZONE_WIDTH
        )
        self.moves = scene.add_line_segments(
            "/rulebook/moves", empty, segment_colors([]), thickness=MOVE_WIDTH
        )
        self.holding = scene.add_point_cloud(
            "/rulebook/holding",
            np.array([[0.0, 0.0, HIDDEN_Z]], np.float32),
            np.array([IDLE_RGB], np.uint8),
            point_size=0.1,
            point_shape="diamond",
            precision="float32",
        )
        self.violations = scene.add_line_segments(
            "/rulebook/violations", empty, VIOLATION_RGB, thickness=VIOLATION_WIDTH
        )
        self._zones: ZoneGeometry | None = None
        self._sent: dict[str, object] = {}
        self.last: RulebookDrawing | None = None
        self.sends = 0
        """Layers sent to the page so far (a frame that changes nothing sends none)."""
        self.zone_sends = 0
        """Times the zones were sent (a frame with the zones of the frame before sends none)."""

    def update(
        self,
        frame: Frame,
        *,
        view: Iterable[TeamName],
        role_colors: Mapping[str, str],
        zones: bool = True,
        standing: Standing | None = None,
    ) -> RulebookDrawing:
        """Draws ``frame``'s rulebook layers (call inside ``server.atomic()``); ``standing`` as
        for :func:`rulebook_drawing`."""
        d = rulebook_drawing(
            frame, view=tuple(view), role_colors=role_colors, zones=zones, standing=standing
        )
        self._set_zones(d.zones)
        self._set("moves", self.moves, d.moves, Z_RINGS, d.move_colors)
        self._set("violations", self.violations, d.violation_rings, Z_VIOLATIONS)
        pts = [(p.x, p.y, Z_MARKERS) for p in d.holding] or [(0.0, 0.0, HIDDEN_Z)]
        if self._sent.get("holding") != pts:
            self._sent["holding"] = pts
            self.holding.points = np.array(pts, np.float32)
            self.holding.colors = np.array([IDLE_RGB] * len(pts), np.uint8)
            self.sends += 1
        self.last = d
        return d

    def _set_zones(self, g: ZoneGeometry) -> None:
        if g is self._zones:
            return  # the same zones as the frame before: nothing to send
        self._zones = g
        if g.fill is None:
            v, f = _hidden_mesh()
        else:
            v, f = g.fill
        self.fill.vertices = v
        self.fill.faces = f
        self.outline.points = g.outline
        self.sends += 1
        self.zone_sends += 1

    def _set(
        self,
        name: str,
        node: viser.LineSegmentsHandle,
        segs: list[Segment],
        z: float,
        colors: list[RGB] | None = None,
    ) -> None:
        key = (segs, colors)
        if self._sent.get(name) == key:
            return
        self._sent[name] = key
        node.points = to_points(segs, z)
        if colors is not None:
            node.colors = segment_colors(colors if segs else [])
        self.sends += 1


__all__ = [
    "NO_ZONES",
    "ZONE_LINE_RGB",
    "ZONE_OPACITY",
    "RulebookDrawing",
    "RulebookLayer",
    "ZoneGeometry",
    "clear_zone_cache",
    "faint",
    "point_mark",
    "rulebook_drawing",
    "zone_geometry",
]
