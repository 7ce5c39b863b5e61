"""The board's scene: the field to scale, robots, ball, and the analysis drawn over them.

Everything that moves is drawn by a few scene nodes whose *geometry* changes (batched meshes for
robots and the ball, line segments for role lines, rings, headings and text, point clouds for
task markers). viser applies a node's pose in the browser frame that receives it but a
geometry change one frame later, after React commits it; so a board that moved robots by pose
and lines by geometry drew every playback frame with the lines one frame behind the robots.
Here nothing moves by pose: a frame is one batch of geometry updates, and the page draws it all
at once. Text (role names, robot numbers) is drawn as line segments too (:mod:`.strokefont`),
which also lets a role's label carry the role's colour.

Colours are exact: the scene is lit by one ambient light that returns a material's own colour,
and per-vertex and per-instance colours, which three.js reads as linear values, are sent
linearised (:func:`linear_rgb`), so ``#d62728`` renders as ``#d62728``, not as pale pink.

Adding a layer (zones, violations, velocity arrows) means one more node made in ``__init__`` and
one more update in :meth:`FieldScene.update`, which the app calls inside ``server.atomic()``.
"""

from __future__ import annotations

import itertools
import math
import time
from collections import deque
from collections.abc import Awaitable, Callable, Coroutine, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
import viser

from ...rules import FieldGeometry, FrameResult, Vec, World
from ...rules.world import BALL_RADIUS, ROBOT_RADIUS
from ..board.session import TEAMS, Entity, Frame, TeamName, team_of
from ..board.velocity import velocity_arrows
from ..board.world_edits import is_placement
from .camera import CAMERA_FOV, TopDownCamera, top_down_camera
from .ghosts import GhostLayer
from .labels import DIRECTIONS, Box, place_boxes
from .strokefont import text_segments, text_width

RGB = tuple[int, int, int]
TEAM_RGB: dict[str, RGB] = {"yellow": (250, 210, 20), "blue": (35, 100, 235)}
IDLE_RGB: RGB = (150, 150, 150)
LINE_RGB: RGB = (235, 240, 235)
"""Field markings."""
GROUND_RGB: RGB = (34, 102, 58)
"""Grass: a darker, quieter green than a real field, so role colours stand out on it."""
GOAL_RGB: RGB = (25, 25, 25)
BALL_RGB: RGB = (255, 120, 0)
HALO_RGB: RGB = (150, 118, 40)
"""The ball's grab halo: orange over the grass, opaque."""
CASING_RGB: RGB = (18, 28, 22)
"""Dark edge under role lines: keeps every role colour readable on the grass."""
OUT_RGB: RGB = (120, 128, 124)
PLATE_RGB: dict[str, RGB] = {"us": (255, 255, 255), "them": (34, 38, 44)}
"""Label plates: white for ours, dark (with a light edge) for theirs, told apart at a glance."""
PLATE_EDGE_RGB: RGB = (205, 210, 214)
"""The edge round the opponents' dark plates."""
PLATE_EDGE = 0.024
"""How much wider and taller than the plate its edge is drawn (metres)."""
LABEL_CONTRAST = 5.5
"""Text-to-plate contrast the labels are drawn at (WCAG AA asks 4.5:1; the margin covers
anti-aliasing of the thin strokes)."""
ID_RGB: RGB = (255, 255, 255)
"""Robot numbers: white over a dark casing, readable on either team colour and on grass."""
ID_CASING_RGB: RGB = (10, 12, 14)
AMBIENT_INTENSITY = math.pi
"""With no other light, a standard material then shows exactly its own colour."""

ROBOT_HEIGHT = 0.15
DISC_RADIUS = ROBOT_RADIUS + 0.055
"""The role disc under a robot: a ring of the role's colour around it."""
HALO_RADIUS = 0.13
PLACEMENT_RADIUS = 0.15
"""The ball-placement target's disc (drag it to move the target)."""
PLACEMENT_RGB: RGB = (255, 240, 215)
Z_LINES = 0.002
Z_RINGS = 0.008
Z_CASING = 0.014
Z_ANALYSIS = 0.02
Z_MARKERS = 0.026
Z_ARROWS = 0.03
Z_TOP = ROBOT_HEIGHT + 0.005
Z_LEADERS = ROBOT_HEIGHT + 0.012
Z_PLATES = ROBOT_HEIGHT + 0.02
Z_TEXT = ROBOT_HEIGHT + 0.03
Z_IDS = ROBOT_HEIGHT + 0.018
"""Robot numbers: over the robots' rings, leaders and arrows (under the label plates)."""
PANEL_WIDTH = 430.0
"""Width of the side panel in CSS pixels, docked right: 1280 px windows keep 2/3 for the field."""
HIDDEN_Z = -10.0
"""Empty layers hold one segment here, under the grass: nothing is ever drawn stale."""

OURS_WIDTH, OURS_CASING = 0.035, 0.065
THEIRS_WIDTH, THEIRS_CASING = 0.03, 0.055
DASH, DASH_GAP = 0.14, 0.09
"""The opponents' role lines are dashed (metres)."""
ID_HEIGHT = 0.2
"""Robot numbers, metres: 13 px at 1280×800 in Division A at the default zoom."""
ID_SQUEEZE = 0.8
ID_STROKE = 0.03
ID_CASING = 0.062

Pose = tuple[tuple[float, float, float], tuple[float, float, float]]
"""A camera's position and look-at."""
DragHandler = Callable[[Entity, Any], Awaitable[None]]
Segment = tuple[Vec, Vec]
Stroke = tuple[tuple[float, float], tuple[float, float]]
"""A segment as plain pairs (text strokes; a :class:`Vec` pair is one too)."""


# -- colours ----------------------------------------------------------------------------------


_RECENT = 8
"""How many of the last layouts, text blocks and colour runs the scene keeps (each keyed on
what a frame shows: robots, roles, texts, dash counts). A frame nearly always shows what the
one before did, and the roles a match switches through are many: a larger cache would only
grow (a text block is 16-25 kB) while playback goes on."""


@lru_cache(maxsize=1024)
def hex_to_rgb(color: str) -> RGB:
    """``"#rrggbb"`` (or ``"#rgb"``) to an RGB tuple; grey for anything else."""
    c = color.lstrip("#")
    if len(c) == 3:
        c = "".join(ch * 2 for ch in c)
    try:
        if len(c) != 6:
            raise ValueError(c)
        return (int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16))
    except ValueError:
        return IDLE_RGB


def _linear_table() -> np.ndarray:
    c = np.arange(256, dtype=np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    out = np.asarray(np.round(lin * 255.0), dtype=np.uint8)
    out.setflags(write=False)
    return out


_LINEAR = _linear_table()
"""sRGB byte → linear-light byte, for every byte (what :func:`linear_rgb` looks up)."""


def linear_rgb(colors: np.ndarray | Sequence[RGB]) -> np.ndarray:
    """sRGB bytes to linear-light bytes, for colours three.js reads as linear.

    viser hands per-vertex line colours and per-instance mesh colours to three.js as they are
    (point-cloud colours it converts itself);
    three.js takes them as linear and converts to sRGB on output, which lightens every colour
    (``#d62728`` became ``#ec7473``). Sending them linearised makes the output the colour asked
    for. Uniform colours (a node's single ``color``) are converted by three.js itself and must
    not go through this.
    """
    return _LINEAR[np.asarray(colors, dtype=np.uint8)]


def darker(rgb: RGB, k: float = 0.7) -> RGB:
    """``rgb`` with its brightness scaled by ``k`` (in sRGB)."""
    return (int(rgb[0] * k), int(rgb[1] * k), int(rgb[2] * k))


def text_rgb_on(rgb: RGB) -> RGB:
    """Dark or white text, whichever reads on a ``rgb`` background."""
    luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]
    return (20, 20, 20) if luma > 140 else (255, 255, 255)


def luminance(rgb: RGB) -> float:
    """WCAG 2 relative luminance of an sRGB colour (0 black … 1 white)."""
    c = np.asarray(rgb, dtype=np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2])


def contrast(a: RGB, b: RGB) -> float:
    """WCAG 2 contrast ratio of two sRGB colours (1 … 21)."""
    la, lb = luminance(a), luminance(b)
    return (max(la, lb) + 0.05) / (min(la, lb) + 0.05)


@lru_cache(maxsize=512)
def readable_on(rgb: RGB, background: RGB, target: float = LABEL_CONTRAST) -> RGB:
    """``rgb``'s hue at the lightness that reads on ``background`` at ``target`` contrast.

    On a light background the colour is darkened (its channels scaled down together), on a
    dark one mixed towards white; both keep the hue (and the order of the channels), and go
    only as far as ``target`` needs, so a colour that already reads stays as it is.
    """
    if contrast(rgb, background) >= target:
        return rgb
    light = luminance(background) > 0.18

    def at(k: float) -> RGB:
        if light:
            return (int(rgb[0] * k), int(rgb[1] * k), int(rgb[2] * k))
        return tuple(round(v + (255 - v) * k) for v in rgb)  # type: ignore[return-value]

    lo, hi = (0.0, 1.0)  # light: k=1 is the colour, k=0 black; dark: k=0 colour, k=1 white
    for _ in range(24):
        mid = (lo + hi) / 2
        ok = contrast(at(mid), background) >= target
        if light:
            lo, hi = (mid, hi) if ok else (lo, mid)
        else:
            lo, hi = (lo, mid) if ok else (mid, hi)
    return at(lo if light else hi)


def label_colors(rgb: RGB, team: TeamName) -> tuple[RGB, RGB]:
    """(text, plate) colours of a label in role colour ``rgb``: ours on white, theirs on dark."""
    plate = PLATE_RGB[team]
    return readable_on(rgb, plate), plate


# -- pure geometry ----------------------------------------------------------------------------


def _circle(center: Vec, radius: float, n: int = 48) -> list[Segment]:
    pts = [
        Vec(
            center.x + radius * math.cos(2 * math.pi * k / n),
            center.y + radius * math.sin(2 * math.pi * k / n),
        )
        for k in range(n + 1)
    ]
    return list(itertools.pairwise(pts))


def _polyline(points: Sequence[Vec]) -> list[Segment]:
    return list(itertools.pairwise(points))


def field_segments(field: FieldGeometry) -> list[Segment]:
    """The field markings as 2-D segments: outline, halfway line, centre circle, defence areas."""
    hl, hw = field.half_length, field.half_width
    segs: list[Segment] = []
    segs += _polyline([Vec(-hl, -hw), Vec(hl, -hw), Vec(hl, hw), Vec(-hl, hw), Vec(-hl, -hw)])
    segs.append((Vec(0.0, -hw), Vec(0.0, hw)))
    segs += _circle(Vec(0.0, 0.0), field.center_radius)
    dd, dw = field.defense_depth, field.defense_width / 2
    for s in (-1.0, 1.0):
        x0 = s * hl
        x1 = s * (hl - dd)
        segs += _polyline([Vec(x0, -dw), Vec(x1, -dw), Vec(x1, dw), Vec(x0, dw)])
    return segs


def goal_segments(field: FieldGeometry) -> list[Segment]:
    """Both goals (posts and back) as 2-D segments."""
    hl, gw, gd = field.half_length, field.goal_width / 2, field.goal_depth
    segs: list[Segment] = []
    for s in (-1.0, 1.0):
        x0, x1 = s * hl, s * (hl + gd)
        segs += _polyline([Vec(x0, -gw), Vec(x1, -gw), Vec(x1, gw), Vec(x0, gw)])
    return segs


def dashed(segments: Iterable[Segment], dash: float = DASH, gap: float = DASH_GAP) -> list[Segment]:
    """Each segment cut into dashes ``dash`` long with ``gap`` between them (from its start)."""
    out: list[Segment] = []
    new = tuple.__new__  # Vec(x, y) without the named tuple's Python-level __new__
    hypot = math.hypot
    for a, b in segments:
        ax, ay = a
        dx, dy = b[0] - ax, b[1] - ay  # b - a, then its length and direction: Vec's own sums
        length = hypot(dx, dy)
        if length < 1e-9:
            continue
        ux, uy = dx / length, dy / length
        s = 0.0
        while s < length:
            e = min(s + dash, length)
            out.append((new(Vec, (ax + ux * s, ay + uy * s)), new(Vec, (ax + ux * e, ay + uy * e))))
            s = e + gap
    return out


def to_points(segments: np.ndarray | Sequence[Segment] | Sequence[Stroke], z: float) -> np.ndarray:
    """2-D segments to viser's ``(N, 2, 3)`` float32 array at height ``z``.

    No segments gives one hidden segment under the grass (viser needs at least one).
    """
    if not len(segments):
        arr = np.zeros((1, 2, 3), dtype=np.float32)
        arr[0, :, 2] = HIDDEN_Z
        return arr
    n = len(segments)
    arr = np.empty((n, 2, 3), dtype=np.float32)
    if type(segments) is list:  # pairs of points: flattened in one pass, then cast as numpy would
        try:
            flat = np.fromiter(
                itertools.chain.from_iterable(itertools.chain.from_iterable(segments)),
                dtype=np.float64,
                count=4 * n,
            )
        except (TypeError, ValueError):
            arr[:, :, :2] = segments
        else:
            arr[:, :, :2] = flat.reshape(n, 2, 2)
    else:
        arr[:, :, :2] = segments
    arr[:, :, 2] = z
    return arr


def segment_colors(colors: np.ndarray | Sequence[RGB]) -> np.ndarray:
    """One colour per segment to viser's ``(N, 2, 3)`` uint8 array, linearised."""
    arr = np.zeros((max(len(colors), 1), 2, 3), dtype=np.uint8)
    if len(colors):
        arr[:] = linear_rgb(colors)[:, None, :]
    return arr


# -- what to draw -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Overlay:
    """What to draw for one analysed team (pure: built from a frame, tested headlessly)."""

    lines: list[Segment]
    line_colors: list[RGB]
    task_points: list[Vec]
    task_colors: list[RGB]
    roles: dict[int, str]
    idle: list[int]


def overlay_for(
    world: World,
    team: TeamName,
    result: FrameResult,
    role_colors: Mapping[str, str],
) -> Overlay:
    """Lines from each assigned robot to its task point, task markers, roles and idle robots."""
    robots = {r.id: r for r in team_of(world, team).all_robots}
    roles = {int(k): str(v) for k, v in result.roles.items()}
    lines: list[Segment] = []
    line_colors: list[RGB] = []
    targets = result.targets
    for rid, target in sorted(targets.items()):
        robot = robots.get(rid)
        if robot is None:
            continue
        lines.append((robot.pos, target))
        line_colors.append(hex_to_rgb(role_colors.get(roles.get(rid, ""), "#999999")))
    tasks = list(result.tasks)
    if result.keeper_task is not None:
        tasks.append(result.keeper_task)
    pts = [t.point for t in tasks]
    cols = [hex_to_rgb(role_colors.get(t.role, "#999999")) for t in tasks]
    idle = [rid for rid in roles if rid not in targets]
    return Overlay(lines, line_colors, pts, cols, roles, sorted(idle))


def role_text(role: str) -> str:
    """A role's name as the board writes it by the robot."""
    return role.replace("_", " ")


@dataclass(frozen=True)
class TextStyle:
    """Sizes of the board's text for one field (metres; bigger fields, bigger text)."""

    height: float
    stroke: float
    pad: float
    gap: float
    squeeze: float = 0.86

    @property
    def plate_height(self) -> float:
        return self.height + 2 * self.pad

    @staticmethod
    def for_field(field: FieldGeometry) -> TextStyle:
        k = max(1.0, (field.length + 2 * field.boundary) / 9.6)
        return TextStyle(
            height=0.13 * k, stroke=0.028 * k, pad=0.035 * k, gap=DISC_RADIUS + 0.03 * k
        )


_NO_SEGS: np.ndarray = np.zeros((0, 2, 2))
_NO_SEGS.setflags(write=False)
_NO_RGB: np.ndarray = np.zeros((0, 3), np.uint8)
_NO_RGB.setflags(write=False)
_NO_XY: np.ndarray = np.zeros((0, 2))
_NO_XY.setflags(write=False)
_NO_BOXES: np.ndarray = np.zeros((0, 4))
_NO_BOXES.setflags(write=False)


@dataclass
class Drawing:
    """One frame's geometry, layer by layer (pure data; :class:`FieldScene` sends it).

    Segment layers are numpy arrays of shape ``(N, 2, 2)`` (segments of 2-D points) with their
    colours as ``(N, 3)`` sRGB bytes, so a frame is built and sent without a Python object per
    segment; :attr:`lines` gives the role lines as :class:`Vec` pairs for readers.
    """

    piece_entities: tuple[Entity, ...] = ()
    """The entity of every disc (pieces): role discs, the placement target, bodies, halo, ball."""
    piece_xy: np.ndarray = field(default_factory=lambda: _NO_XY)
    """``(N, 2)`` centre of every disc."""
    piece_looks: tuple[tuple[float, float, RGB], ...] = ()
    """(radius, height, colour) of every disc."""
    plate_boxes: np.ndarray = field(default_factory=lambda: _NO_BOXES)
    """``(N, 4)`` each label's plate, ``x0 y0 x1 y1``."""
    plate_rgbs: tuple[RGB, ...] = ()
    plate_fills: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    """Each plate as one segment along its middle, drawn as wide as the plate is tall (a line
    is drawn in its exact colour, unlit, where a lit mesh came out 11 % darker)."""
    plate_colors: np.ndarray = field(default_factory=lambda: _NO_RGB)
    plate_edges: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    """The opponents' plates again, under theirs and a little wider: their light edge (theirs
    read apart from ours at a glance)."""
    text: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    text_colors: np.ndarray = field(default_factory=lambda: _NO_RGB)
    label_colors: dict[Entity, tuple[RGB, RGB]] = field(default_factory=dict)
    """(text, plate) colour of each label, as drawn."""
    ids: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    id_colors: np.ndarray = field(default_factory=lambda: _NO_RGB)
    leaders: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    leader_colors: np.ndarray = field(default_factory=lambda: _NO_RGB)
    headings: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    keepers: np.ndarray = field(default_factory=lambda: _NO_SEGS)
    line_points: dict[TeamName, np.ndarray] = field(default_factory=dict)
    line_colors: dict[TeamName, np.ndarray] = field(default_factory=dict)
    idle_rings: dict[TeamName, np.ndarray] = field(default_factory=dict)
    markers: dict[TeamName, tuple[list[Vec], list[RGB]]] = field(default_factory=dict)
    labels: dict[Entity, str] = field(default_factory=dict)
    """The role text shown by each robot."""
    choices: dict[Hashable, int] = field(default_factory=dict)
    arrows: list[Segment] = field(default_factory=list)
    """Velocity arrows (:mod:`.velocity`), coloured by team (the ball's orange)."""
    arrow_colors: list[RGB] = field(default_factory=list)

    @property
    def instances(self) -> list[tuple[Entity, Vec, float, float, RGB]]:
        """(entity, centre, radius, height, colour) of every disc: role discs, bodies, halo,
        ball."""
        return [
            (e, Vec(x, y), r, h, rgb)
            for e, (x, y), (r, h, rgb) in zip(
                self.piece_entities, self.piece_xy.tolist(), self.piece_looks, strict=True
            )
        ]

    @property
    def plates(self) -> list[tuple[Box, RGB]]:
        """Each label's plate and its colour."""
        return [
            (Box(*row), rgb)
            for row, rgb in zip(self.plate_boxes.tolist(), self.plate_rgbs, strict=True)
        ]

    @property
    def lines(self) -> dict[TeamName, list[Segment]]:
        """Each drawn team's role lines (dashes for theirs) as :class:`Vec` pairs."""
        return {
            team: [(Vec(float(a[0]), float(a[1])), Vec(float(b[0]), float(b[1]))) for a, b in pts]
            for team, pts in self.line_points.items()
        }


@lru_cache(maxsize=2048)
def text_array(text: str, height: float, squeeze: float = 1.0) -> np.ndarray:
    """``text``'s strokes centred on the origin as an ``(N, 2, 2)`` array (cached, read-only)."""
    segs = text_segments(text, (0.0, 0.0), height, anchor="center", squeeze=squeeze)
    arr = np.asarray(segs, dtype=np.float64).reshape(-1, 2, 2)
    arr.setflags(write=False)
    return arr


@lru_cache(maxsize=2048)
def _text_width(text: str, height: float, squeeze: float) -> float:
    return text_width(text, height, squeeze=squeeze)


@lru_cache(maxsize=_RECENT)
def text_block(
    texts: tuple[str, ...], height: float, squeeze: float = 1.0
) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Several texts' strokes (:func:`text_array`) one after the other: their ``4N``
    coordinates (``x0 y0 x1 y1`` per stroke), per coordinate the index of its text's matching
    coordinate in a ``(texts, 2)`` array of positions, flattened, and each text's number of
    strokes (cached, read-only: adding each text's position to its strokes places them all at
    once, ``(coords + at.ravel()[owner]).reshape(-1, 2, 2)``, one run of numbers)."""
    parts = [text_array(t, height, squeeze) for t in texts]
    counts = tuple(len(x) for x in parts)
    points = np.concatenate(parts).ravel() if parts else _NO_SEGS.ravel()
    owner = np.repeat(np.arange(len(texts)) * 2, [4 * c for c in counts]) + np.tile(
        [0, 1], 2 * sum(counts)
    )
    for arr in (points, owner):
        arr.setflags(write=False)
    return points, owner, counts


@lru_cache(maxsize=_RECENT)
def _repeated(colors: tuple[RGB, ...], counts: tuple[int, ...]) -> np.ndarray:
    """``colors[i]`` ``counts[i]`` times each, as ``(sum(counts), 3)`` bytes (cached, read-only)."""
    out = np.repeat(np.array(colors, np.uint8).reshape(-1, 3), counts, axis=0)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _robot(team: TeamName, robot_id: int) -> Entity:
    return Entity.robot(team, robot_id)


@lru_cache(maxsize=8)
def _style(f: FieldGeometry) -> TextStyle:
    return TextStyle.for_field(f)


@lru_cache(maxsize=64)
def _obstacle_radii(robots: int) -> np.ndarray:
    """The ball's halo, then a role disc per robot: what labels keep clear of (read-only)."""
    out = np.array([HALO_RADIUS] + [DISC_RADIUS] * robots, dtype=float)
    out.setflags(write=False)
    return out


def _unit_circle(n: int) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    pts = np.column_stack([np.cos(a), np.sin(a)])
    return np.stack([pts[:-1], pts[1:]], axis=1)


CIRCLE20 = _unit_circle(20)


def circles(centers: np.ndarray, radius: float) -> np.ndarray:
    """20-segment circles of ``radius`` round each of ``centers`` (``(M, 2)``) as segments."""
    if len(centers) == 0:
        return _NO_SEGS
    return (centers[:, None, None, :] + radius * CIRCLE20[None]).reshape(-1, 2, 2)


def dashed_array(
    starts: np.ndarray, ends: np.ndarray, dash: float = DASH, gap: float = DASH_GAP
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`dashed` for many segments at once: the dashes and, per dash, its segment's index.

    A trip too short for a dash and a gap (under ``dash + gap``) is drawn as one dash from
    its start to its end, so a short opponent's line never vanishes between two gaps.
    """
    d = ends - starts
    length = np.hypot(d[:, 0], d[:, 1])
    period = dash + gap
    counts = tuple(math.ceil(x / period) if x > 1e-9 else 0 for x in length.tolist())
    seg, s = _dash_starts(counts, period)
    if len(seg) == 0:
        return _NO_SEGS, seg
    ls = length[seg]
    e = np.where(ls < period, ls, np.minimum(s + dash, ls))
    out = np.empty((len(seg), 2, 2))
    for axis in (0, 1):  # x, then y: each a plain run of numbers (no axis of 2 to loop over)
        u = d[:, axis][seg] / ls
        a = starts[:, axis][seg]
        out[:, 0, axis] = a + u * s
        out[:, 1, axis] = a + u * e
    return out, seg


@lru_cache(maxsize=_RECENT)
def _dash_starts(counts: tuple[int, ...], period: float) -> tuple[np.ndarray, np.ndarray]:
    """Per dash of segments cut into ``counts`` dashes each: its segment, and where it starts
    along it (cached, read-only: the counts change only as a trip crosses a whole number of
    periods)."""
    seg = np.repeat(np.arange(len(counts)), counts)
    k = np.array([i for c in counts for i in range(c)], dtype=int)
    s = k * period
    for arr in (seg, s):
        arr.setflags(write=False)
    return seg, s


@dataclass(frozen=True)
class _Layout:
    """What a frame's pieces, numbers and labels are, apart from where they are: the same for
    every frame with the same robots, roles, colours and view (cached, see :func:`_layout`).

    Rows index the frame's points: every robot in order (ours, then theirs), then the
    placement target, then the ball.
    """

    rows: np.ndarray
    """Per piece, the row of its centre."""
    entities: tuple[Entity, ...]
    looks: tuple[tuple[float, float, RGB], ...]
    numbers: tuple[str, ...]
    keeper_rows: np.ndarray
    labels: dict[Entity, str]
    label_keys: tuple[Entity, ...]
    label_rows: np.ndarray
    label_rgbs: tuple[RGB, ...]
    """Each label's role colour (its leader line's)."""
    texts: tuple[str, ...]
    widths: np.ndarray
    label_colors: dict[Entity, tuple[RGB, RGB]]
    inks: tuple[RGB, ...]
    plates: tuple[RGB, ...]
    theirs: np.ndarray
    """The labels on the opponents' dark plates (they get an edge)."""


TeamShape = tuple[TeamName, str, int | None, tuple[tuple[int, bool], ...], bool, tuple[Any, ...]]
"""(team, colour, keeper id, (id, available) of every robot, analysis shown, roles)."""


@lru_cache(maxsize=_RECENT)
def _layout(teams: tuple[TeamShape, ...], placing: bool, style: TextStyle) -> _Layout:
    """The layout of frames whose teams look like ``teams`` (see :class:`_Layout`)."""
    n = sum(len(t[3]) for t in teams)
    discs: list[tuple[int, Entity, tuple[float, float, RGB]]] = []
    bodies: list[tuple[int, Entity, tuple[float, float, RGB]]] = []
    numbers: list[str] = []
    keepers: list[int] = []
    labels: dict[Entity, str] = {}
    keys: list[Entity] = []
    label_rows: list[int] = []
    label_rgbs: list[RGB] = []
    texts: list[str] = []
    widths: list[float] = []
    label_cols: dict[Entity, tuple[RGB, RGB]] = {}
    theirs: list[int] = []
    row = 0
    for team, color, keeper_id, robots, shown_team, roles in teams:
        role_of = dict(roles)
        team_rgb = TEAM_RGB.get(color, IDLE_RGB)
        for rid, available in robots:
            e = _robot(team, rid)
            bodies.append(
                (row, e, (ROBOT_RADIUS, ROBOT_HEIGHT, team_rgb if available else OUT_RGB))
            )
            numbers.append(str(rid))
            if rid == keeper_id:
                keepers.append(row)
            shown = role_of.get(rid)
            if shown is None and not available and shown_team:
                shown = ("out", OUT_RGB)
            if shown is not None:
                role, rgb = shown
                discs.append((row, e, (DISC_RADIUS, 0.012, rgb)))
                text = role_text(role)
                labels[e] = text
                if team == "them":
                    theirs.append(len(keys))
                keys.append(e)
                label_rows.append(row)
                label_rgbs.append(rgb)
                texts.append(text)
                widths.append(_text_width(text, style.height, style.squeeze) + 2 * style.pad)
                label_cols[e] = label_colors(rgb, team)
            row += 1
    pieces = list(discs)
    if placing:  # the ball-placement target, a piece to drag: a flat ring round a light disc
        pieces.append((n, Entity.placement(), (PLACEMENT_RADIUS, 0.006, BALL_RGB)))
        pieces.append((n, Entity.placement(), (PLACEMENT_RADIUS * 0.7, 0.008, PLACEMENT_RGB)))
    pieces += bodies
    pieces.append((n + 1, Entity.ball(), (HALO_RADIUS, 0.008, HALO_RGB)))
    pieces.append((n + 1, Entity.ball(), (BALL_RADIUS * 1.4, 0.045, BALL_RGB)))
    arrays = [
        np.array([r for r, _, _ in pieces], dtype=int),
        np.array(keepers, dtype=int),
        np.array(label_rows, dtype=int),
        np.array(widths, dtype=float),
        np.array(theirs, dtype=int),
    ]
    for arr in arrays:
        arr.setflags(write=False)
    return _Layout(
        rows=arrays[0],
        entities=tuple(e for _, e, _ in pieces),
        looks=tuple(look for _, _, look in pieces),
        numbers=tuple(numbers),
        keeper_rows=arrays[1],
        labels=labels,
        label_keys=tuple(keys),
        label_rows=arrays[2],
        label_rgbs=tuple(label_rgbs),
        texts=tuple(texts),
        widths=arrays[3],
        label_colors=label_cols,
        inks=tuple(ink for ink, _ in label_cols.values()),
        plates=tuple(plate for _, plate in label_cols.values()),
        theirs=arrays[4],
    )


def draw(
    frame: Frame,
    *,
    view: Sequence[TeamName],
    role_colors: Mapping[str, str],
    previous: Mapping[Hashable, int] | None = None,
) -> Drawing:
    """Everything the board draws for ``frame`` (pure, so tests can check what a frame shows).

    What the pieces, numbers and labels are (entities, colours, texts, sizes) is laid out once
    per set of robots, roles and view (:func:`_layout`); a frame adds where they are: one
    array of points, the robots' numbers and role names moved with one array addition each,
    the labels placed by :func:`.labels.place_boxes`.

    Args:
        frame: The processed frame.
        view: The teams whose analysis is drawn.
        role_colors: Role name → ``#rrggbb``.
        previous: Last frame's label spots (keeps labels still while their spot stays clear).
    """
    world = frame.world
    style = _style(world.field)
    d = Drawing()
    shapes: list[TeamShape] = []
    points: list[Vec] = []
    headings: list[tuple[float, float, float, float]] = []
    for team in TEAMS:
        result = frame.results.get(team)
        roles: tuple[Any, ...] = ()
        if team in view and result is not None:
            roles = _draw_analysis(d, world, team, result, role_colors)
        t = team_of(world, team)
        robots = t.all_robots
        shapes.append(
            (team, t.color, t.keeper_id, tuple((r.id, r.available) for r in robots),
             team in view, roles)
        )  # fmt: skip
        for r in robots:
            points.append(r.pos)
            if r.orientation is not None:
                o, pos = r.orientation, r.pos
                headings.append(
                    (pos.x, pos.y, pos.x + math.cos(o) * ROBOT_RADIUS,
                     pos.y + math.sin(o) * ROBOT_RADIUS)
                )  # fmt: skip
    placing = world.placement is not None and is_placement(world.referee)
    lay = _layout(tuple(shapes), placing, style)
    ball = world.ball.pos
    points.append(world.placement if placing and world.placement is not None else ball)
    points.append(ball)
    xy = _floats(points, 2)
    at = xy[:-2]
    d.piece_entities, d.piece_xy, d.piece_looks = lay.entities, xy[lay.rows], lay.looks
    d.labels = dict(lay.labels)
    if len(at):
        ends, owner, counts = text_block(lay.numbers, ID_HEIGHT, ID_SQUEEZE)
        d.ids = (ends + at.ravel()[owner]).reshape(-1, 2, 2)
        d.id_colors = _repeated((ID_RGB,), (sum(counts),))
    if headings:
        d.headings = _floats(headings, 4).reshape(-1, 2, 2)
    d.keepers = circles(at[lay.keeper_rows], ROBOT_RADIUS * 0.75)
    d.arrows, d.arrow_colors = velocity_arrows(world, TEAM_RGB, BALL_RGB)
    if lay.label_keys:
        _draw_labels(d, world.field, style, lay, at, xy[-1:], previous)
    return d


def _draw_analysis(
    d: Drawing,
    world: World,
    team: TeamName,
    result: FrameResult,
    role_colors: Mapping[str, str],
) -> tuple[tuple[int, tuple[str, RGB]], ...]:
    """One analysed team's role lines, idle rings and task markers into ``d`` (what
    :func:`overlay_for` gives, as arrays); returns its robots' roles and their colours,
    ``(robot id, (role, colour))``."""
    robots = {r.id: r.pos for r in team_of(world, team).all_robots}
    roles = {int(k): str(v) for k, v in result.roles.items()}
    targets = result.targets
    flat: list[tuple[float, float, float, float]] = []
    hexes: list[str] = []
    for rid, target in sorted(targets.items()):
        pos = robots.get(rid)
        if pos is not None:
            flat.append((pos.x, pos.y, target.x, target.y))
            hexes.append(role_colors.get(roles.get(rid, ""), "#999999"))
    ends = _floats(flat, 4).reshape(-1, 2, 2)
    colors = _hex_rows(tuple(hexes))
    if team == "them":
        ends, which = dashed_array(ends[:, 0], ends[:, 1])
        colors = _dimmed(colors, which.tobytes())
    d.line_points[team], d.line_colors[team] = ends, colors
    idle = sorted(rid for rid in roles if rid not in targets and rid in robots)
    d.idle_rings[team] = (
        circles(np.array([robots[rid] for rid in idle], dtype=np.float64), DISC_RADIUS)
        if idle
        else _NO_SEGS
    )
    tasks = list(result.tasks)
    if result.keeper_task is not None:
        tasks.append(result.keeper_task)
    d.markers[team] = (
        [t.point for t in tasks],
        [hex_to_rgb(role_colors.get(t.role, "#999999")) for t in tasks],
    )
    return tuple(
        (rid, (role, hex_to_rgb(role_colors.get(role, "#999999")))) for rid, role in roles.items()
    )


def _floats(rows: Sequence[Sequence[float]], width: int) -> np.ndarray:
    """Rows of ``width`` floats (points as :class:`Vec`, tuples) as an ``(N, width)`` array;
    reading them as one run of floats is several times faster than ``np.array`` on tuples."""
    flat = np.fromiter(itertools.chain.from_iterable(rows), np.float64, len(rows) * width)
    return flat.reshape(-1, width)


@lru_cache(maxsize=_RECENT)
def _hex_rows(hexes: tuple[str, ...]) -> np.ndarray:
    """``(N, 3)`` bytes of ``#rrggbb`` colours (cached, read-only)."""
    out = np.array([hex_to_rgb(h) for h in hexes], dtype=np.uint8).reshape(-1, 3)
    out.setflags(write=False)
    return out


_DIMMED: dict[tuple[int, bytes], tuple[np.ndarray, np.ndarray]] = {}


def _dimmed(colors: np.ndarray, which: bytes) -> np.ndarray:
    """The opponents' dashes' colours: each dash its line's colour (``which``: the line of
    each dash, as bytes), darker; the last few asked are kept (read-only)."""
    key = (id(colors), which)
    hit = _DIMMED.get(key)
    if hit is not None and hit[0] is colors:
        return hit[1]
    out = (colors[np.frombuffer(which, dtype=np.intp)].astype(np.float64) * 0.8).astype(np.uint8)
    out.setflags(write=False)
    if len(_DIMMED) > 64:
        _DIMMED.clear()
    _DIMMED[key] = (colors, out)
    return out


def _draw_labels(
    d: Drawing,
    f: FieldGeometry,
    style: TextStyle,
    lay: _Layout,
    at: np.ndarray,
    ball: np.ndarray,
    previous: Mapping[Hashable, int] | None,
) -> None:
    """The role labels into ``d``: placed clear of each other, the ball and every robot
    (``at``), their plates, text and leader lines."""
    bounds = Box(
        -f.half_length - f.boundary,
        -f.half_width - f.boundary,
        f.half_length + f.boundary,
        f.half_width + f.boundary,
    )
    anchors = at[lay.label_rows]
    choices, boxes = place_boxes(
        lay.label_keys,
        anchors,
        lay.widths,
        np.full(len(lay.label_keys), style.height + 2 * style.pad),
        centres=np.concatenate([ball, at]),
        radii=_obstacle_radii(len(at)),
        bounds=bounds,
        gap=style.gap,
        previous=previous,
    )
    chosen = choices.tolist()
    d.choices = dict(zip(lay.label_keys, chosen, strict=True))
    d.label_colors = dict(lay.label_colors)
    d.plate_boxes, d.plate_rgbs = boxes, lay.plates
    leaders: list[tuple[float, float, float, float]] = []
    leader_rgbs: list[RGB] = []
    nd = len(DIRECTIONS)
    for k, choice in enumerate(chosen):
        if choice >= nd:  # a leader line from the role disc's edge to the plate
            anchor = Vec(float(anchors[k, 0]), float(anchors[k, 1]))
            near = Box(*boxes[k].tolist()).nearest(anchor)
            u = near - anchor
            if u.norm > DISC_RADIUS:
                a = anchor + u / u.norm * DISC_RADIUS
                leaders.append((a.x, a.y, near.x, near.y))
                leader_rgbs.append(lay.label_rgbs[k])
    ends, owner, counts = text_block(lay.texts, style.height, style.squeeze)
    middle = (boxes[:, :2] + boxes[:, 2:]) / 2
    d.text = (ends + middle.ravel()[owner]).reshape(-1, 2, 2)
    d.text_colors = _repeated(lay.inks, counts)
    if leaders:
        d.leaders = np.array(leaders, dtype=np.float64).reshape(-1, 2, 2)
        d.leader_colors = np.array(leader_rgbs, np.uint8)
    d.plate_fills = plate_segments(boxes)
    d.plate_colors = _repeated(lay.plates, (1,) * len(lay.plates))
    if len(lay.theirs):
        d.plate_edges = d.plate_fills[lay.theirs]


def plate_segments(boxes: Sequence[Box] | np.ndarray) -> np.ndarray:
    """Each box (a :class:`Box`, or a row ``x0 y0 x1 y1``) as the segment that, drawn as thick
    as the box is tall with round ends, covers it: along its middle, half a height in from
    either end."""
    b = (
        boxes
        if isinstance(boxes, np.ndarray)
        else np.array([(x.x0, x.y0, x.x1, x.y1) for x in boxes], dtype=np.float64)
    )
    x0, y0, x1, y1 = b.T
    inset = (y1 - y0) / 2
    mid = (x0 + x1) / 2
    out = np.empty((len(b), 2, 2))
    out[:, 0, 0] = np.minimum(x0 + inset, mid)
    out[:, 1, 0] = np.maximum(x1 - inset, mid)
    out[:, :, 1] = ((y0 + y1) / 2)[:, None]
    return out


# -- the scene --------------------------------------------------------------------------------


def _cylinder_mesh(n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """A closed unit cylinder (radius 1, from z=0 to z=1) as vertices and faces."""
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    bottom = np.column_stack([ring, np.zeros(n)])
    top = np.column_stack([ring, np.ones(n)])
    verts = np.vstack([bottom, top, [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]]).astype(np.float32)
    cb, ct = 2 * n, 2 * n + 1
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [[i, j, n + j], [i, n + j, n + i], [ct, n + i, n + j], [cb, j, i]]
    return verts, np.asarray(faces, dtype=np.uint32)


def _frame_key(
    frame: Frame, view: tuple[TeamName, ...], role_colors: Mapping[str, str]
) -> tuple[Any, ...]:
    """What a frame's drawing depends on: equal keys draw equal pictures."""
    decided = tuple(
        (team, r.roles, r.targets, r.tasks, r.keeper_task)
        for team in view
        if (r := frame.results.get(team)) is not None
    )
    return (frame.world, view, tuple(role_colors.items()), decided)


_HIDDEN_POINT = np.array([[0.0, 0.0, HIDDEN_Z]], np.float32)
_HIDDEN_POINT.setflags(write=False)


@lru_cache(maxsize=64)
def _marker_colors(colors: tuple[RGB, ...]) -> np.ndarray:
    """Task markers' colours as ``(N, 3)`` bytes (cached, read-only)."""
    out = np.array(colors, np.uint8).reshape(-1, 3)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=_RECENT)
def _instance_looks(looks: tuple[tuple[float, float, RGB], ...]) -> tuple[np.ndarray, np.ndarray]:
    """Scales and linearised colours of the pieces' instances, from each one's (radius,
    height, colour) (cached, read-only: a frame whose pieces look as before reuses them)."""
    scales = np.array([(r, r, h) for r, h, _ in looks], np.float32).reshape(-1, 3)
    colors = linear_rgb(np.array([rgb for *_, rgb in looks], np.uint8).reshape(-1, 3))
    for arr in (scales, colors):
        arr.setflags(write=False)
    return scales, colors


def _identity(n: int) -> np.ndarray:
    q = np.zeros((max(n, 1), 4), np.float32)
    q[:, 0] = 1.0
    return q


class FieldScene:
    """Scene nodes of the board, created once and updated in place.

    Args:
        server: The viser server.
        world: The first world (sets the field and the robots).
        on_drag: ``async`` handler called with the entity and viser's drag event.
        on_velocity_drag: ``async`` handler of shift-drags (they set velocities), if any.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        world: World,
        *,
        on_drag: DragHandler,
        on_velocity_drag: DragHandler | None = None,
    ) -> None:
        self.server = server
        self.scene = sc = server.scene
        self._on_drag = on_drag
        self._on_velocity_drag = on_velocity_drag
        self._aiming: dict[int, Entity] = {}
        self._field: FieldGeometry | None = None
        self.on_select: Callable[[Entity], None] | None = None
        self.robots: dict[Entity, int] = {}
        """Robot → index of its body among the draggable instances (what the board shows)."""
        self.last: Drawing | None = None
        self.drawn: deque[Drawing] = deque(maxlen=1)
        """The last frame drawn; a browser test that matches what the page drew against the
        frames gives it a longer memory (``scene.drawn = deque(maxlen=300)``)."""
        self._entities: list[Entity] = []
        self._piece_source: tuple[Entity, ...] | None = None
        self._dragging: dict[int, Entity] = {}
        self._choices: dict[Hashable, int] = {}
        self.camera = TopDownCamera(server)
        sc.set_up_direction("+z")
        sc.configure_default_lights(enabled=False, cast_shadow=False)
        sc.configure_environment_map(None)
        sc.add_light_ambient("/light/ambient", intensity=AMBIENT_INTENSITY)
        self.ground = sc.add_box(
            "/field/ground",
            color=GROUND_RGB,
            dimensions=(1.0, 1.0, 0.02),
            position=(0.0, 0.0, -0.011),
            cast_shadow=False,
            receive_shadow=False,
        )
        empty = to_points([], 0.0)
        self.lines = sc.add_line_segments("/field/lines", empty, LINE_RGB, thickness=0.02)
        self.goals = sc.add_line_segments("/field/goals", empty, GOAL_RGB, thickness=0.05)
        cyl_v, cyl_f = _cylinder_mesh()
        self.pieces = sc.add_batched_meshes_simple(
            "/pieces",
            cyl_v,
            cyl_f,
            batched_wxyzs=_identity(1),
            batched_positions=np.array([[0.0, 0.0, HIDDEN_Z]], np.float32),
            batched_scales=np.ones((1, 3), np.float32),
            batched_colors=linear_rgb([IDLE_RGB]),
            lod="off",
            cast_shadow=False,
            receive_shadow=False,
        )
        self.analysis_lines: dict[TeamName, viser.LineSegmentsHandle] = {}
        self.casings: dict[TeamName, viser.LineSegmentsHandle] = {}
        self.analysis_rings: dict[TeamName, viser.LineSegmentsHandle] = {}
        self.task_markers: dict[TeamName, viser.PointCloudHandle] = {}
        for team in TEAMS:
            ours = team == "us"
            self.casings[team] = sc.add_line_segments(
                f"/analysis/{team}/casing",
                empty,
                CASING_RGB,
                thickness=OURS_CASING if ours else THEIRS_CASING,
                visible=False,
            )
            self.analysis_lines[team] = sc.add_line_segments(
                f"/analysis/{team}/lines",
                empty,
                segment_colors([]),
                thickness=OURS_WIDTH if ours else THEIRS_WIDTH,
                visible=False,
            )
            self.analysis_rings[team] = sc.add_line_segments(
                f"/analysis/{team}/idle", empty, IDLE_RGB, thickness=0.025, visible=False
            )
            self.task_markers[team] = sc.add_point_cloud(
                f"/analysis/{team}/tasks",
                np.array([[0.0, 0.0, HIDDEN_Z]], np.float32),
                np.array([IDLE_RGB], np.uint8),
                point_size=0.14 if ours else 0.11,
                point_shape="diamond" if ours else "circle",
                precision="float32",
                visible=False,
            )
        self.headings = sc.add_line_segments("/robots/headings", empty, GOAL_RGB, thickness=0.02)
        self.keeper_rings = sc.add_line_segments(
            "/robots/keepers", empty, (255, 255, 255), thickness=0.018
        )
        self.arrows = sc.add_line_segments(
            "/robots/velocities", empty, segment_colors([]), thickness=0.028
        )
        self.leaders = sc.add_line_segments(
            "/labels/leaders", empty, segment_colors([]), thickness=0.015
        )
        # Numbers over everything on the robots (arrows, leaders, rings): a dark casing under
        # white strokes reads on yellow, blue and the grass alike.
        self.id_casing = sc.add_line_segments(
            "/robots/ids_casing", empty, ID_CASING_RGB, thickness=ID_CASING
        )
        self.ghosts = GhostLayer(sc)  # another method's answer, faint (Compare with)
        self.ids = sc.add_line_segments(
            "/robots/ids", empty, segment_colors([]), thickness=ID_STROKE
        )
        plate = TextStyle.for_field(world.field).plate_height
        self.plate_edges = sc.add_line_segments(
            "/labels/plate_edges", empty, PLATE_EDGE_RGB, thickness=plate + PLATE_EDGE
        )
        self.plates = sc.add_line_segments(
            "/labels/plates", empty, segment_colors([]), thickness=plate
        )
        self.text = sc.add_line_segments("/labels/text", empty, segment_colors([]), thickness=0.02)
        self._sent: dict[tuple[str, str], np.ndarray] = {}
        self._source: dict[tuple[str, str], tuple[Any, float]] = {}
        """Per node and property, the drawing's array (and height) it was last built from
        (held, so never another's): the same array again needs neither building nor
        comparing."""
        self._key: tuple[Any, ...] | None = None
        self.skipped = 0
        """Frames whose drawing was the last one's (nothing sent)."""
        self.sends = 0
        """Property assignments made so far (each queues one message to the page)."""
        self.draw_seconds = 0.0
        """How long the last drawn frame's :func:`draw` took (the rest of an update sends)."""
        self._bind()
        self.set_field(world.field)

    # -- input ------------------------------------------------------------------------------

    def _piece_drag(
        self, held: dict[Any, Entity], handler: Callable[[Entity, Any], Awaitable[None]]
    ) -> Callable[[viser.SceneNodeDragEvent[Any]], Coroutine[Any, Any, None]]:
        """A drag callback of the pieces: the piece grabbed at ``start`` (kept per client in
        ``held``) goes to ``handler`` with every event of that drag, ``end`` included."""

        async def on_event(event: viser.SceneNodeDragEvent[Any]) -> None:
            key = event.client_id
            if event.phase == "start":
                i = event.instance_index
                if i is None or not 0 <= i < len(self._entities):
                    return
                held[key] = self._entities[i]
            entity = held.get(key)
            if event.phase == "end":
                held.pop(key, None)
            if entity is not None:
                await handler(entity, event)

        return on_event

    def _bind(self) -> None:
        self.pieces.on_drag(self._piece_drag(self._dragging, self._on_drag))
        aim = self._on_velocity_drag
        if aim is not None:
            on_drag: Any = self.pieces.on_drag  # mypy cannot merge viser's overloads here
            on_drag(modifier="shift")(self._piece_drag(self._aiming, aim))

        @self.pieces.on_click
        async def _(event: viser.SceneNodePointerEvent[Any]) -> None:
            i = event.instance_index
            if self.on_select is not None and i is not None and 0 <= i < len(self._entities):
                self.on_select(self._entities[i])

    # -- field ------------------------------------------------------------------------------

    def set_field(self, field: FieldGeometry) -> None:
        """Draws the field markings for ``field`` (updates the existing nodes)."""
        if field == self._field:
            return
        self._field = field
        self.camera.field = field
        b = field.boundary
        self.ground.dimensions = (field.length + 2 * b + 0.4, field.width + 2 * b, 0.02)
        self.lines.points = to_points(field_segments(field), Z_LINES)
        self.goals.points = to_points(goal_segments(field), Z_LINES)
        style = TextStyle.for_field(field)
        self.text.thickness = style.stroke
        self.plates.thickness = style.plate_height
        self.plate_edges.thickness = style.plate_height + PLATE_EDGE

    # -- per frame --------------------------------------------------------------------------

    def update(
        self,
        frame: Frame,
        *,
        view: Iterable[TeamName],
        role_colors: Mapping[str, str],
    ) -> Drawing:
        """Draws ``frame`` (call inside ``server.atomic()``: the page then draws it at once).

        Costs what changed: a frame that draws as the last one did (same world, same decisions,
        same view and colours) sends nothing, and each layer is sent only when its geometry or
        colours differ from what the page already has.
        """
        view = tuple(view)
        key = (_frame_key(frame, view, role_colors), self.ghosts.method)
        if self.last is not None and key == self._key:
            self.skipped += 1
            self.drawn.append(self.last)
            return self.last
        self._key = key
        self.set_field(frame.world.field)
        t0 = time.perf_counter()
        d = draw(frame, view=view, role_colors=role_colors, previous=self._choices)
        self.draw_seconds = time.perf_counter() - t0
        self._choices = d.choices
        self._set_instances(d)
        self._segments(self.plates, d.plate_fills, Z_PLATES, d.plate_colors)
        self._segments(self.text, d.text, Z_TEXT, d.text_colors)
        self._segments(self.plate_edges, d.plate_edges, Z_PLATES - 0.004)
        self._segments(self.id_casing, d.ids, Z_IDS - 0.002)
        self._segments(self.ids, d.ids, Z_IDS, d.id_colors)
        self._segments(self.leaders, d.leaders, Z_LEADERS, d.leader_colors)
        self._segments(self.headings, d.headings, Z_TOP)
        self._segments(self.keeper_rings, d.keepers, Z_TOP)
        self._segments(self.arrows, d.arrows, Z_ARROWS, d.arrow_colors)
        for team in TEAMS:
            shown = team in d.line_points
            lines = d.line_points.get(team, _NO_SEGS)
            self._segments(self.casings[team], lines, Z_CASING)
            self._segments(self.analysis_lines[team], lines, Z_ANALYSIS, d.line_colors.get(team))
            self._segments(self.analysis_rings[team], d.idle_rings.get(team, _NO_SEGS), Z_RINGS)
            pts, cols = d.markers.get(team, ([], []))
            markers = self.task_markers[team]
            if pts:
                xyz = np.empty((len(pts), 3), np.float32)
                xyz[:, :2] = _floats(pts, 2)
                xyz[:, 2] = Z_MARKERS
                self._send(markers, "points", xyz)
                self._send(markers, "colors", _marker_colors(tuple(cols)))  # point clouds: sRGB
            else:
                self._send(markers, "points", _HIDDEN_POINT)
                self._send(markers, "colors", _marker_colors((IDLE_RGB,)))
            for node in (
                self.casings[team],
                self.analysis_lines[team],
                self.analysis_rings[team],
                markers,
            ):
                if node.visible != shown:
                    node.visible = shown
        self.ghosts.update(frame, view)
        self.last = d
        self.drawn.append(d)
        return d

    def forget_sent(self) -> None:
        """Forgets what the page has: the next frame is sent whole (a benchmark's baseline)."""
        self._sent.clear()
        self._source.clear()
        self._key = None

    def _send(self, node: Any, prop: str, value: np.ndarray) -> None:
        """Sets ``node.prop`` to ``value`` unless the page already has exactly that."""
        k = (node.name, prop)
        sent = self._sent.get(k)
        if sent is value:
            return
        if (  # the same bytes: what was sent was built like this, same shape and type
            sent is not None
            and sent.shape == value.shape
            and sent.dtype == value.dtype
            and sent.tobytes() == value.tobytes()
        ):
            return
        self._sent[k] = value
        self.sends += 1
        setattr(node, prop, value)

    def _set_instances(self, d: Drawing) -> None:
        n = len(d.piece_entities)
        pos = np.zeros((n, 3), np.float32)
        pos[:, :2] = d.piece_xy
        scales, colors = _instance_looks(d.piece_looks)
        if d.piece_entities is not self._piece_source:  # a new layout: who is where
            self._piece_source = d.piece_entities
            self._entities = list(d.piece_entities)
            self.robots = {
                e: i
                for i, (e, (r, _, _)) in enumerate(
                    zip(d.piece_entities, d.piece_looks, strict=True)
                )
                if e.kind == "robot" and r < DISC_RADIUS
            }
        node = self.pieces
        if len(node.batched_positions) != n:
            node.batched_wxyzs = _identity(n)
        self._send(node, "batched_positions", pos)
        self._send(node, "batched_scales", scales)
        self._send(node, "batched_colors", colors)

    def _segments(
        self,
        node: viser.LineSegmentsHandle,
        segs: np.ndarray | Sequence[Segment] | Sequence[Stroke],
        z: float,
        colors: np.ndarray | Sequence[RGB] | None = None,
    ) -> None:
        """Sets a line layer's segments (and per-segment colours) where they changed; empty
        stays hidden. The very array (or list) the last frame sent needs no look."""
        if not self._same_source(node.name, "points", segs, z):
            self._send(node, "points", to_points(segs, z))
        if colors is not None and not self._same_source(node.name, "colors", colors, len(segs)):
            self._send(node, "colors", segment_colors(colors if len(segs) else []))

    def _same_source(self, name: str, prop: str, source: Any, extra: float) -> bool:
        """Whether ``name.prop`` was last built from this very ``source`` object (with the same
        ``extra``: a height, a count), and the page has it; remembers it otherwise."""
        key = (name, prop)
        last = self._source.get(key)
        if last is not None and last[0] is source and last[1] == extra and key in self._sent:
            return True
        self._source[key] = (source, extra)
        return False

    # -- camera -----------------------------------------------------------------------------

    @property
    def camera_for(self) -> dict[int, Pose]:
        """Client id → the top-down pose its camera was last fitted to."""
        return self.camera.fitted

    def reset_camera(self, clients: Iterable[viser.ClientHandle] | None = None) -> None:
        """Top-down over the whole field, for every client (or the given ones)."""
        self.camera.fit(clients)

    def fit_when_known(self, client: viser.ClientHandle) -> None:
        """Fits ``client``'s camera to its canvas once known, and keeps it top-down."""
        self.camera.attach(client)


__all__ = [
    "CAMERA_FOV",
    "Drawing",
    "FieldScene",
    "Overlay",
    "draw",
    "field_segments",
    "goal_segments",
    "hex_to_rgb",
    "linear_rgb",
    "overlay_for",
    "to_points",
    "top_down_camera",
]
