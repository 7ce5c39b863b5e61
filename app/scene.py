"""The 3-D scene: the field to scale, robots, ball, and the analysis drawn over them.

Field geometry is pure (:func:`field_segments`) so tests can check it; :class:`FieldScene`
creates every scene node once and afterwards only updates it in place. Nodes are created or
removed only when the number of robots changes.
"""

from __future__ import annotations

import itertools
import math
import threading
from collections.abc import Awaitable, Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from ..rules import FieldGeometry, FrameResult, Vec, World
from ..rules.world import BALL_RADIUS, ROBOT_RADIUS
from .session import TEAMS, Entity, Frame, TeamName, team_of

TEAM_RGB: dict[str, tuple[int, int, int]] = {"yellow": (245, 205, 20), "blue": (40, 110, 235)}
IDLE_RGB = (150, 150, 150)
LINE_RGB = (245, 245, 245)
GROUND_RGB = (24, 110, 52)
BALL_RGB = (255, 120, 0)
ROBOT_HEIGHT = 0.15
Z_LINES = 0.002
Z_ANALYSIS = 0.02
_UNSET = object()
DragHandler = Callable[[Entity, Any], Awaitable[None]]


def hex_to_rgb(color: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` to an RGB tuple (grey for anything else)."""
    c = color.lstrip("#")
    if len(c) == 3:
        c = "".join(ch * 2 for ch in c)
    try:
        return (int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16))
    except (ValueError, IndexError):
        return IDLE_RGB


def _circle(center: Vec, radius: float, n: int = 48) -> list[tuple[Vec, Vec]]:
    pts = [
        Vec(
            center.x + radius * math.cos(2 * math.pi * k / n),
            center.y + radius * math.sin(2 * math.pi * k / n),
        )
        for k in range(n + 1)
    ]
    return list(itertools.pairwise(pts))


def _polyline(points: Sequence[Vec]) -> list[tuple[Vec, Vec]]:
    return list(itertools.pairwise(points))


def field_segments(field: FieldGeometry) -> list[tuple[Vec, Vec]]:
    """The field markings as 2-D segments: outline, halfway line, centre circle, defence areas."""
    hl, hw = field.half_length, field.half_width
    segs: list[tuple[Vec, Vec]] = []
    segs += _polyline([Vec(-hl, -hw), Vec(hl, -hw), Vec(hl, hw), Vec(-hl, hw), Vec(-hl, -hw)])
    segs.append((Vec(0.0, -hw), Vec(0.0, hw)))
    segs += _circle(Vec(0.0, 0.0), field.center_radius)
    dd, dw = field.defense_depth, field.defense_width / 2
    for s in (-1.0, 1.0):
        x0 = s * hl
        x1 = s * (hl - dd)
        segs += _polyline([Vec(x0, -dw), Vec(x1, -dw), Vec(x1, dw), Vec(x0, dw)])
    return segs


def goal_segments(field: FieldGeometry) -> list[tuple[Vec, Vec]]:
    """Both goals (posts and back) as 2-D segments."""
    hl, gw, gd = field.half_length, field.goal_width / 2, field.goal_depth
    segs: list[tuple[Vec, Vec]] = []
    for s in (-1.0, 1.0):
        x0, x1 = s * hl, s * (hl + gd)
        segs += _polyline([Vec(x0, -gw), Vec(x1, -gw), Vec(x1, gw), Vec(x0, gw)])
    return segs


def to_points(segments: Sequence[tuple[Vec, Vec]], z: float) -> np.ndarray:
    """2-D segments to viser's ``(N, 2, 3)`` float32 array at height ``z``."""
    arr = np.zeros((max(len(segments), 1), 2, 3), dtype=np.float32)
    for i, (a, b) in enumerate(segments):
        arr[i, 0] = (a.x, a.y, z)
        arr[i, 1] = (b.x, b.y, z)
    if not segments:
        arr[0, :, 2] = -10.0  # a hidden dummy segment below the field
    return arr


def segment_colors(colors: Sequence[tuple[int, int, int]]) -> np.ndarray:
    arr = np.zeros((max(len(colors), 1), 2, 3), dtype=np.uint8)
    for i, c in enumerate(colors):
        arr[i, :] = c
    return arr


CAMERA_FOV = math.radians(30)
PANEL_WIDTH = 560.0
"""Width of the side panel in CSS pixels: wide enough for the rules editor."""
PANEL_PX = PANEL_WIDTH + 45.0
"""Canvas width the panel covers, with its gap to the edge and some air."""


def top_down_camera(
    field: FieldGeometry, *, fov: float = CAMERA_FOV, aspect: float = 1.65, share: float = 0.7
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Camera position and look-at that show the whole field (with boundary) from above.

    The field is fitted into the left ``share`` of a viewport of width/height ``aspect`` so that
    the side panel on the right does not cover it.
    """
    full_w = field.width + 2 * field.boundary + 0.4
    full_l = field.length + 2 * field.boundary + 0.6
    t = math.tan(fov / 2)
    h = max(full_w / (2 * t), full_l / (share * aspect * 2 * t))
    shift = (0.5 - share / 2) * aspect * 2 * t * h
    # A hair of tilt towards -y keeps the orbit controls' up vector well defined.
    return (shift, -0.001 * h, h), (shift, 0.0, 0.0)


@dataclass
class RobotNodes:
    body: viser.CylinderHandle
    id_label: viser.LabelHandle
    role_label: viser.LabelHandle


@dataclass(frozen=True)
class Overlay:
    """What to draw for one analysed team (pure: built from a frame, tested headlessly)."""

    lines: list[tuple[Vec, Vec]]
    line_colors: list[tuple[int, int, int]]
    task_points: list[Vec]
    task_colors: list[tuple[int, int, int]]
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
    lines: list[tuple[Vec, Vec]] = []
    line_colors: list[tuple[int, int, int]] = []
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


class FieldScene:
    """Scene nodes of the board, created once and updated in place.

    Args:
        server: The viser server.
        world: The first world (sets the field and the robots).
        on_drag: ``async`` handler called with the entity and viser's drag event.
    """

    def __init__(self, server: viser.ViserServer, world: World, *, on_drag: DragHandler) -> None:
        self.server = server
        self.scene = server.scene
        self._on_drag = on_drag
        self._field: FieldGeometry | None = None
        self.robots: dict[Entity, RobotNodes] = {}
        self._sent: dict[tuple[int, str], Any] = {}
        self.camera_for: dict[
            int, tuple[tuple[float, float, float], tuple[float, float, float]]
        ] = {}
        self.scene.set_up_direction("+z")
        self.scene.configure_default_lights(cast_shadow=False)
        self.scene.configure_environment_map(None)
        self.scene.add_light_ambient("/light/ambient", intensity=1.6)
        self.ground = self.scene.add_box(
            "/field/ground",
            color=GROUND_RGB,
            dimensions=(1.0, 1.0, 0.02),
            position=(0.0, 0.0, -0.011),
            cast_shadow=False,
            receive_shadow=False,
        )
        self.lines = self.scene.add_line_segments(
            "/field/lines", to_points([], Z_LINES), LINE_RGB, thickness=0.02
        )
        self.goals = self.scene.add_line_segments(
            "/field/goals", to_points([], Z_LINES), (20, 20, 20), thickness=0.05
        )
        self.ball = self.scene.add_icosphere(
            "/ball/body",
            radius=BALL_RADIUS * 2.0,
            color=BALL_RGB,
            position=(0.0, 0.0, BALL_RADIUS * 2.0),
            cast_shadow=False,
        )
        # The real ball is 43 mm: a translucent halo gives the coach something to grab.
        self.ball_halo = self.scene.add_cylinder(
            "/ball/halo",
            radius=0.13,
            height=0.01,
            color=BALL_RGB,
            opacity=0.35,
            position=(0.0, 0.0, 0.01),
            cast_shadow=False,
            receive_shadow=False,
        )
        for node in (self.ball, self.ball_halo):
            self._bind_drag(node, Entity.ball())
        self.on_select: Callable[[Entity], None] | None = None
        self.analysis_lines: dict[TeamName, viser.LineSegmentsHandle] = {}
        self.analysis_rings: dict[TeamName, viser.LineSegmentsHandle] = {}
        self.task_markers: dict[TeamName, viser.PointCloudHandle] = {}
        for team in TEAMS:
            self.analysis_lines[team] = self.scene.add_line_segments(
                f"/analysis/{team}/lines",
                to_points([], Z_ANALYSIS),
                IDLE_RGB,
                thickness=0.03,
                visible=False,
            )
            self.analysis_rings[team] = self.scene.add_line_segments(
                f"/analysis/{team}/idle",
                to_points([], Z_ANALYSIS),
                IDLE_RGB,
                thickness=0.025,
                visible=False,
            )
            self.task_markers[team] = self.scene.add_point_cloud(
                f"/analysis/{team}/tasks",
                np.zeros((1, 3), np.float32),
                np.array([IDLE_RGB], np.uint8),
                point_size=0.12,
                point_shape="diamond",
                precision="float32",
                visible=False,
            )
        self.headings = self.scene.add_line_segments(
            "/robots/headings",
            to_points([], ROBOT_HEIGHT + 0.005),
            (20, 20, 20),
            thickness=0.02,
            visible=False,
        )
        self.keeper_rings = self.scene.add_line_segments(
            "/robots/keepers",
            to_points([], ROBOT_HEIGHT + 0.005),
            (255, 255, 255),
            thickness=0.02,
            visible=False,
        )
        self.set_field(world.field)
        self.sync_robots(world)

    # -- nodes ------------------------------------------------------------------------------

    def _bind_drag(self, node: Any, entity: Entity) -> None:
        handler = self._on_drag

        @node.on_drag
        async def _(event: viser.SceneNodeDragEvent[Any]) -> None:
            await handler(entity, event)

    def _put(self, node: Any, attr: str, value: Any) -> None:
        """Sets a node property only when it changed (keeps the websocket quiet while dragging)."""
        key = (id(node), attr)
        if self._sent.get(key, _UNSET) == value:
            return
        setattr(node, attr, value)
        self._sent[key] = value

    def _bind_click(self, node: Any, entity: Entity) -> None:
        @node.on_click
        async def _(_: viser.SceneNodePointerEvent[Any]) -> None:
            if self.on_select is not None:
                self.on_select(entity)

    def set_field(self, field: FieldGeometry) -> None:
        """Draws the field markings for ``field`` (updates the existing nodes)."""
        if field == self._field:
            return
        self._field = field
        b = field.boundary
        self.ground.dimensions = (field.length + 2 * b + 0.4, field.width + 2 * b, 0.02)
        self.lines.points = to_points(field_segments(field), Z_LINES)
        self.lines.colors = segment_colors([LINE_RGB] * len(field_segments(field)))
        goals = goal_segments(field)
        self.goals.points = to_points(goals, Z_LINES)
        self.goals.colors = segment_colors([(20, 20, 20)] * len(goals))

    def sync_robots(self, world: World) -> None:
        """Creates nodes for new robots, removes those of robots that are gone."""
        wanted = {
            Entity.robot(team, r.id): team_of(world, team).color
            for team in TEAMS
            for r in team_of(world, team).all_robots
        }
        for entity in [e for e in self.robots if e not in wanted]:
            nodes = self.robots.pop(entity)
            for node in (nodes.body, nodes.id_label, nodes.role_label):
                for k in [k for k in self._sent if k[0] == id(node)]:
                    del self._sent[k]
            nodes.body.remove()
            nodes.id_label.remove()
            nodes.role_label.remove()
        for entity, color in wanted.items():
            if entity in self.robots:
                continue
            name = f"/robots/{entity.team}/{entity.id}"
            body = self.scene.add_cylinder(
                f"{name}/body",
                radius=ROBOT_RADIUS,
                height=ROBOT_HEIGHT,
                color=TEAM_RGB.get(color, IDLE_RGB),
                position=(0.0, 0.0, ROBOT_HEIGHT / 2),
                cast_shadow=False,
                receive_shadow=False,
            )
            id_label = self.scene.add_label(
                f"{name}/id",
                str(entity.id),
                position=(0.0, 0.0, ROBOT_HEIGHT + 0.01),
                anchor="center-center",
                font_screen_scale=0.8,
            )
            role_label = self.scene.add_label(
                f"{name}/role",
                "",
                position=(0.0, -0.12, ROBOT_HEIGHT),
                anchor="top-center",
                font_screen_scale=0.7,
                visible=False,
            )
            self._bind_drag(body, entity)
            self._bind_click(body, entity)
            self.robots[entity] = RobotNodes(body, id_label, role_label)

    # -- per frame --------------------------------------------------------------------------

    def update(
        self,
        frame: Frame,
        *,
        view: Iterable[TeamName],
        role_colors: Mapping[str, str],
    ) -> None:
        """Moves everything to ``frame``'s world and redraws the analysis (call in ``atomic()``)."""
        world = frame.world
        self.set_field(world.field)
        self.sync_robots(world)
        bp = world.ball.pos
        self._put(self.ball, "position", (bp.x, bp.y, BALL_RADIUS * 2.0))
        self._put(self.ball_halo, "position", (bp.x, bp.y, 0.01))
        view = tuple(view)
        shown_roles: dict[Entity, str] = {}
        headings: list[tuple[Vec, Vec]] = []
        keepers: list[tuple[Vec, Vec]] = []
        for team in TEAMS:
            t = team_of(world, team)
            for r in t.all_robots:
                nodes = self.robots[Entity.robot(team, r.id)]
                self._put(nodes.body, "position", (r.pos.x, r.pos.y, ROBOT_HEIGHT / 2))
                self._put(nodes.body, "opacity", None if r.available else 0.3)
                self._put(nodes.id_label, "position", (r.pos.x, r.pos.y, ROBOT_HEIGHT + 0.01))
                self._put(nodes.role_label, "position", (r.pos.x, r.pos.y - 0.12, ROBOT_HEIGHT))
                if r.orientation is not None:
                    o = r.orientation
                    headings.append((r.pos, r.pos + Vec(math.cos(o), math.sin(o)) * ROBOT_RADIUS))
                if r.id == t.keeper_id:
                    keepers += _circle(r.pos, ROBOT_RADIUS * 0.6, 16)
            text = {
                r.id: ("K" if r.id == t.keeper_id else "")
                + str(r.id)
                + ("" if r.available else " out")
                for r in t.all_robots
            }
            for rid, s in text.items():
                self._put(self.robots[Entity.robot(team, rid)].id_label, "text", s)
        self._set_segments(
            self.headings, headings, [(20, 20, 20)] * len(headings), ROBOT_HEIGHT + 0.005
        )
        self._set_segments(
            self.keeper_rings, keepers, [(255, 255, 255)] * len(keepers), ROBOT_HEIGHT + 0.005
        )
        for team in TEAMS:
            result = frame.results.get(team)
            if team not in view or result is None:
                self.analysis_lines[team].visible = False
                self.analysis_rings[team].visible = False
                self.task_markers[team].visible = False
                continue
            ov = overlay_for(world, team, result, role_colors)
            self._set_segments(self.analysis_lines[team], ov.lines, ov.line_colors)
            rings: list[tuple[Vec, Vec]] = []
            robots = {r.id: r for r in team_of(world, team).all_robots}
            for rid in ov.idle:
                if rid in robots:
                    rings += _circle(robots[rid].pos, ROBOT_RADIUS + 0.05, 20)
            self._set_segments(self.analysis_rings[team], rings, [IDLE_RGB] * len(rings))
            markers = self.task_markers[team]
            if ov.task_points:
                markers.points = np.array(
                    [(p.x, p.y, Z_ANALYSIS) for p in ov.task_points], np.float32
                )
                markers.colors = np.array(ov.task_colors, np.uint8)
                markers.visible = True
            else:
                markers.visible = False
            for rid, role in ov.roles.items():
                shown_roles[Entity.robot(team, rid)] = role + (" (idle)" if rid in ov.idle else "")
        for entity, nodes in self.robots.items():
            shown = shown_roles.get(entity)
            if shown is None:
                self._put(nodes.role_label, "visible", False)
            else:
                self._put(nodes.role_label, "text", shown)
                self._put(nodes.role_label, "visible", True)

    @staticmethod
    def _set_segments(
        node: viser.LineSegmentsHandle,
        segs: Sequence[tuple[Vec, Vec]],
        colors: Sequence[tuple[int, int, int]],
        z: float = Z_ANALYSIS,
    ) -> None:
        if not segs:
            node.visible = False
            return
        node.points = to_points(segs, z)
        node.colors = segment_colors(colors)
        node.visible = True

    def reset_camera(self, clients: Iterable[viser.ClientHandle] | None = None) -> None:
        """Top-down over the whole field, for every client (or the given ones).

        Once a client has reported its canvas size the field is fitted to it, beside the panel.
        """
        assert self._field is not None
        pos, look = top_down_camera(self._field)
        self.server.initial_camera.position = pos
        self.server.initial_camera.look_at = look
        self.server.initial_camera.fov = CAMERA_FOV
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        for client in clients if clients is not None else self.server.get_clients().values():
            cam = client.camera
            if cam.update_timestamp != 0.0 and cam.image_height > 0 and cam.image_width > 0:
                width = float(cam.image_width)
                share = min(1.0, max(0.4, (width - PANEL_PX) / width))
                pos, look = top_down_camera(
                    self._field, aspect=width / cam.image_height, share=share
                )
            with client.atomic():
                cam.fov = CAMERA_FOV
                cam.position = pos
                cam.look_at = look
            self.camera_for[client.client_id] = (pos, look)

    def fit_when_known(self, client: viser.ClientHandle) -> None:
        """Fits the camera to ``client``'s canvas as soon as the browser reports its size."""
        done = threading.Event()

        @client.camera.on_update
        def _(cam: viser.CameraHandle) -> None:
            if not done.is_set():
                done.set()
                self.reset_camera([client])
