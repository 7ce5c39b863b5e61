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
from collections import deque
from collections.abc import Awaitable, Callable, Coroutine, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser

from ...rules import FieldGeometry, FrameResult, Vec, World
from ...rules.world import BALL_RADIUS, ROBOT_RADIUS
from ..board.session import TEAMS, Entity, Frame, TeamName, team_of
from ..board.velocity import velocity_arrows
from .camera import CAMERA_FOV, TopDownCamera, top_down_camera
from .ghosts import GhostLayer
from .labels import Box, LabelRequest, place_labels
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
PLATE_RGB = {"us": (255, 255, 255), "them": (222, 226, 230)}
"""Label plates: white for ours, light grey for theirs."""
AMBIENT_INTENSITY = math.pi
"""With no other light, a standard material then shows exactly its own colour."""

ROBOT_HEIGHT = 0.15
DISC_RADIUS = ROBOT_RADIUS + 0.055
"""The role disc under a robot: a ring of the role's colour around it."""
HALO_RADIUS = 0.13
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
PANEL_WIDTH = 430.0
"""Width of the side panel in CSS pixels, docked right: 1280 px windows keep 2/3 for the field."""
HIDDEN_Z = -10.0
"""Empty layers hold one segment here, under the grass: nothing is ever drawn stale."""

OURS_WIDTH, OURS_CASING = 0.035, 0.065
THEIRS_WIDTH, THEIRS_CASING = 0.03, 0.055
DASH, DASH_GAP = 0.14, 0.09
"""The opponents' role lines are dashed (metres)."""
ID_HEIGHT = 0.085
ID_STROKE = 0.017

Pose = tuple[tuple[float, float, float], tuple[float, float, float]]
"""A camera's position and look-at."""
DragHandler = Callable[[Entity, Any], Awaitable[None]]
Segment = tuple[Vec, Vec]
Stroke = tuple[tuple[float, float], tuple[float, float]]
"""A segment as plain pairs (text strokes; a :class:`Vec` pair is one too)."""


# -- colours ----------------------------------------------------------------------------------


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


def linear_rgb(colors: np.ndarray | Sequence[RGB]) -> np.ndarray:
    """sRGB bytes to linear-light bytes, for colours three.js reads as linear.

    viser hands per-vertex line colours and per-instance mesh colours to three.js as they are
    (point-cloud colours it converts itself);
    three.js takes them as linear and converts to sRGB on output, which lightens every colour
    (``#d62728`` became ``#ec7473``). Sending them linearised makes the output the colour asked
    for. Uniform colours (a node's single ``color``) are converted by three.js itself and must
    not go through this.
    """
    c = np.asarray(colors, dtype=np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.asarray(np.round(lin * 255.0), dtype=np.uint8)


def darker(rgb: RGB, k: float = 0.7) -> RGB:
    """``rgb`` with its brightness scaled by ``k`` (in sRGB)."""
    return (int(rgb[0] * k), int(rgb[1] * k), int(rgb[2] * k))


def text_rgb_on(rgb: RGB) -> RGB:
    """Dark or white text, whichever reads on a ``rgb`` background."""
    luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]
    return (20, 20, 20) if luma > 140 else (255, 255, 255)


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
    for a, b in segments:
        d = b - a
        length = d.norm
        if length < 1e-9:
            continue
        u = d / length
        s = 0.0
        while s < length:
            e = min(s + dash, length)
            out.append((a + u * s, a + u * e))
            s = e + gap
    return out


def to_points(segments: Sequence[Segment] | Sequence[Stroke], z: float) -> np.ndarray:
    """2-D segments to viser's ``(N, 2, 3)`` float32 array at height ``z``.

    No segments gives one hidden segment under the grass (viser needs at least one).
    """
    arr = np.zeros((max(len(segments), 1), 2, 3), dtype=np.float32)
    if segments:
        xy = np.asarray(segments, dtype=np.float32)
        arr[:, :, :2] = xy
        arr[:, :, 2] = z
    else:
        arr[0, :, 2] = HIDDEN_Z
    return arr


def segment_colors(colors: Sequence[RGB]) -> np.ndarray:
    """One colour per segment to viser's ``(N, 2, 3)`` uint8 array, linearised."""
    arr = np.zeros((max(len(colors), 1), 2, 3), dtype=np.uint8)
    if colors:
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

    @staticmethod
    def for_field(field: FieldGeometry) -> TextStyle:
        k = max(1.0, (field.length + 2 * field.boundary) / 9.6)
        return TextStyle(
            height=0.13 * k, stroke=0.021 * k, pad=0.035 * k, gap=DISC_RADIUS + 0.03 * k
        )


@dataclass
class Drawing:
    """One frame's geometry, layer by layer (pure data; :class:`FieldScene` sends it)."""

    instances: list[tuple[Entity, Vec, float, float, RGB]] = field(default_factory=list)
    """(entity, centre, radius, height, colour) of every disc: role discs, bodies, halo, ball."""
    plates: list[tuple[Box, RGB]] = field(default_factory=list)
    text: list[Stroke] = field(default_factory=list)
    text_colors: list[RGB] = field(default_factory=list)
    ids: list[Stroke] = field(default_factory=list)
    id_colors: list[RGB] = field(default_factory=list)
    leaders: list[Segment] = field(default_factory=list)
    leader_colors: list[RGB] = field(default_factory=list)
    headings: list[Segment] = field(default_factory=list)
    keepers: list[Segment] = field(default_factory=list)
    lines: dict[TeamName, list[Segment]] = field(default_factory=dict)
    line_colors: dict[TeamName, list[RGB]] = field(default_factory=dict)
    idle_rings: dict[TeamName, list[Segment]] = field(default_factory=dict)
    markers: dict[TeamName, tuple[list[Vec], list[RGB]]] = field(default_factory=dict)
    labels: dict[Entity, str] = field(default_factory=dict)
    """The role text shown by each robot."""
    choices: dict[Hashable, int] = field(default_factory=dict)
    arrows: list[Segment] = field(default_factory=list)
    """Velocity arrows (:mod:`.velocity`), coloured by team (the ball's orange)."""
    arrow_colors: list[RGB] = field(default_factory=list)


def draw(
    frame: Frame,
    *,
    view: Sequence[TeamName],
    role_colors: Mapping[str, str],
    previous: Mapping[Hashable, int] | None = None,
) -> Drawing:
    """Everything the board draws for ``frame`` (pure, so tests can check what a frame shows).

    Args:
        frame: The processed frame.
        view: The teams whose analysis is drawn.
        role_colors: Role name → ``#rrggbb``.
        previous: Last frame's label spots (keeps labels still while their spot stays clear).
    """
    world = frame.world
    style = TextStyle.for_field(world.field)
    d = Drawing()
    role_of: dict[Entity, tuple[str, RGB, TeamName]] = {}
    for team in TEAMS:
        result = frame.results.get(team)
        if team not in view or result is None:
            continue
        ov = overlay_for(world, team, result, role_colors)
        lines, colors = ov.lines, ov.line_colors
        if team == "them":
            cut = [dashed([seg]) for seg in lines]
            colors = [darker(c, 0.8) for c, parts in zip(colors, cut, strict=True) for _ in parts]
            lines = [p for parts in cut for p in parts]
        d.lines[team], d.line_colors[team] = lines, colors
        robots = {r.id: r for r in team_of(world, team).all_robots}
        d.idle_rings[team] = [
            s for rid in ov.idle if rid in robots for s in _circle(robots[rid].pos, DISC_RADIUS, 20)
        ]
        d.markers[team] = (ov.task_points, ov.task_colors)
        for rid, role in ov.roles.items():
            rgb = hex_to_rgb(role_colors.get(role, "#999999"))
            role_of[Entity.robot(team, rid)] = (role, rgb, team)

    # Discs: role discs first (under), then bodies, the ball's halo and the ball.
    bodies: list[tuple[Entity, Vec, float, float, RGB]] = []
    requests: list[LabelRequest] = []
    obstacles: list[tuple[Vec, float]] = [(world.ball.pos, HALO_RADIUS)]
    label_color: dict[Entity, tuple[RGB, TeamName]] = {}
    for team in TEAMS:
        t = team_of(world, team)
        team_rgb = TEAM_RGB.get(t.color, IDLE_RGB)
        for r in t.all_robots:
            e = Entity.robot(team, r.id)
            body_rgb = team_rgb if r.available else OUT_RGB
            bodies.append((e, r.pos, ROBOT_RADIUS, ROBOT_HEIGHT, body_rgb))
            obstacles.append((r.pos, DISC_RADIUS))
            d.ids += text_segments(str(r.id), (r.pos.x, r.pos.y), ID_HEIGHT)
            d.id_colors += [text_rgb_on(body_rgb)] * (len(d.ids) - len(d.id_colors))
            if r.orientation is not None:
                o = r.orientation
                d.headings.append((r.pos, r.pos + Vec(math.cos(o), math.sin(o)) * ROBOT_RADIUS))
            if r.id == t.keeper_id:
                d.keepers += _circle(r.pos, ROBOT_RADIUS * 0.75, 20)
            shown = role_of.get(e)
            if shown is None and not r.available and team in view:
                shown = ("out", OUT_RGB, team)
            if shown is None:
                continue
            role, rgb, _ = shown
            d.instances.append((e, r.pos, DISC_RADIUS, 0.012, rgb))
            text = role_text(role)
            d.labels[e] = text
            label_color[e] = (rgb, team)
            w = text_width(text, style.height, squeeze=style.squeeze) + 2 * style.pad
            requests.append(LabelRequest(e, r.pos, w, style.height + 2 * style.pad))
    d.instances += bodies
    d.arrows, d.arrow_colors = velocity_arrows(world, TEAM_RGB, BALL_RGB)
    ball = world.ball.pos
    d.instances.append((Entity.ball(), ball, HALO_RADIUS, 0.008, HALO_RGB))
    d.instances.append((Entity.ball(), ball, BALL_RADIUS * 1.4, 0.045, BALL_RGB))

    f = world.field
    bounds = Box(
        -f.half_length - f.boundary,
        -f.half_width - f.boundary,
        f.half_length + f.boundary,
        f.half_width + f.boundary,
    )
    placed = place_labels(
        requests, obstacles=obstacles, bounds=bounds, gap=style.gap, previous=previous
    )
    for req in requests:
        p = placed[req.key]
        assert isinstance(req.key, Entity)
        rgb, team = label_color[req.key]
        d.choices[req.key] = p.choice
        d.plates.append((p.box, PLATE_RGB[team]))
        c = p.box.center
        segs = text_segments(
            d.labels[req.key], (c.x, c.y), style.height, anchor="center", squeeze=style.squeeze
        )
        d.text += segs
        d.text_colors += [darker(rgb, 0.85)] * len(segs)
        if p.leader:
            near = p.box.nearest(req.anchor)
            u = near - req.anchor
            if u.norm > DISC_RADIUS:
                d.leaders.append((req.anchor + u / u.norm * DISC_RADIUS, near))
                d.leader_colors.append(rgb)
    return d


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


def _box_mesh() -> tuple[np.ndarray, np.ndarray]:
    """A unit box centred on the origin."""
    v = np.array(
        [[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], np.float32
    )
    f = np.array(
        [
            [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
            [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
        ],
        np.uint32,
    )  # fmt: skip
    return v, f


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
        box_v, box_f = _box_mesh()
        self.plates = sc.add_batched_meshes_simple(
            "/labels/plates",
            box_v,
            box_f,
            batched_wxyzs=_identity(1),
            batched_positions=np.array([[0.0, 0.0, HIDDEN_Z]], np.float32),
            batched_scales=np.ones((1, 3), np.float32),
            batched_colors=linear_rgb([PLATE_RGB["us"]]),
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
        self.ids = sc.add_line_segments(
            "/robots/ids", empty, segment_colors([]), thickness=ID_STROKE
        )
        self.leaders = sc.add_line_segments(
            "/labels/leaders", empty, segment_colors([]), thickness=0.015
        )
        self.text = sc.add_line_segments("/labels/text", empty, segment_colors([]), thickness=0.02)
        self.arrows = sc.add_line_segments(
            "/robots/velocities", empty, segment_colors([]), thickness=0.028
        )
        self.ghosts = GhostLayer(sc)  # another method's answer, faint (Compare with)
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
        self.text.thickness = TextStyle.for_field(field).stroke

    # -- per frame --------------------------------------------------------------------------

    def update(
        self,
        frame: Frame,
        *,
        view: Iterable[TeamName],
        role_colors: Mapping[str, str],
    ) -> Drawing:
        """Draws ``frame`` (call inside ``server.atomic()``: the page then draws it at once)."""
        view = tuple(view)
        self.set_field(frame.world.field)
        d = draw(frame, view=view, role_colors=role_colors, previous=self._choices)
        self._choices = d.choices
        self._set_instances(d.instances)
        self._set_plates(d.plates)
        self._segments(self.text, d.text, Z_TEXT, d.text_colors)
        self._segments(self.ids, d.ids, Z_TOP + 0.004, d.id_colors)
        self._segments(self.leaders, d.leaders, Z_LEADERS, d.leader_colors)
        self._segments(self.headings, d.headings, Z_TOP)
        self._segments(self.keeper_rings, d.keepers, Z_TOP)
        self._segments(self.arrows, d.arrows, Z_ARROWS, d.arrow_colors)
        for team in TEAMS:
            shown = team in d.lines
            lines = d.lines.get(team, [])
            self._segments(self.casings[team], lines, Z_CASING)
            self._segments(self.analysis_lines[team], lines, Z_ANALYSIS, d.line_colors.get(team))
            self._segments(self.analysis_rings[team], d.idle_rings.get(team, []), Z_RINGS)
            pts, cols = d.markers.get(team, ([], []))
            markers = self.task_markers[team]
            if pts:
                markers.points = np.array([(p.x, p.y, Z_MARKERS) for p in pts], np.float32)
                markers.colors = np.array(cols, np.uint8)  # point clouds take sRGB
            else:
                markers.points = np.array([[0.0, 0.0, HIDDEN_Z]], np.float32)
                markers.colors = np.array([IDLE_RGB], np.uint8)
            for node in (
                self.casings[team],
                self.analysis_lines[team],
                self.analysis_rings[team],
                markers,
            ):
                node.visible = shown
        self.ghosts.update(frame, view)
        self.last = d
        self.drawn.append(d)
        return d

    def _set_instances(self, items: Sequence[tuple[Entity, Vec, float, float, RGB]]) -> None:
        n = len(items)
        pos = np.array([(c.x, c.y, 0.0) for _, c, _, _, _ in items], np.float32)
        scales = np.array([(r, r, h) for _, _, r, h, _ in items], np.float32)
        colors = linear_rgb([rgb for *_, rgb in items])
        self._entities = [e for e, *_ in items]
        self.robots = {
            e: i for i, (e, _, r, _, _) in enumerate(items) if e.kind == "robot" and r < DISC_RADIUS
        }
        node = self.pieces
        if len(node.batched_positions) != n:
            node.batched_wxyzs = _identity(n)
        node.batched_positions = pos
        node.batched_scales = scales
        node.batched_colors = colors

    def _set_plates(self, plates: Sequence[tuple[Box, RGB]]) -> None:
        if not plates:
            pos = np.array([[0.0, 0.0, HIDDEN_Z]], np.float32)
            scales = np.ones((1, 3), np.float32)
            colors = linear_rgb([PLATE_RGB["us"]])
        else:
            pos = np.array([(b.center.x, b.center.y, Z_PLATES) for b, _ in plates], np.float32)
            scales = np.array([(b.x1 - b.x0, b.y1 - b.y0, 0.004) for b, _ in plates], np.float32)
            colors = linear_rgb([rgb for _, rgb in plates])
        node = self.plates
        if len(node.batched_positions) != len(pos):
            node.batched_wxyzs = _identity(len(pos))
        node.batched_positions = pos
        node.batched_scales = scales
        node.batched_colors = colors

    @staticmethod
    def _segments(
        node: viser.LineSegmentsHandle,
        segs: Sequence[Segment] | Sequence[Stroke],
        z: float,
        colors: Sequence[RGB] | None = None,
    ) -> None:
        """Sets a line layer's segments (and per-segment colours); empty stays hidden."""
        node.points = to_points(segs, z)
        if colors is not None:
            node.colors = segment_colors(list(colors) if segs else [])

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
