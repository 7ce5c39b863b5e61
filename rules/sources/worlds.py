"""From what vision and the referee say to a rolecall :class:`World` for one team.

rolecall's worlds are seen from our team: we defend negative x, referee commands say ``us`` and
``them``. A log or a live game names teams by colour and says which half each defends, so the
world is mirrored (half a turn about the centre spot) when our team defends positive x.

What a world holds, from a snapshot and a referee state:

- robots of both colours with positions, velocities and orientations; a robot further than
  0.1 m beyond the field boundary is being carried and is left out, one inside that is clamped
  onto the boundary, and the ball is clamped onto the boundary;
- keepers: the ids the referee names (``goalkeeper``);
- yellow and red cards: a team showing more robots than it may field (``max_allowed_bots``,
  or the division's maximum less running yellow cards and red cards) has the extra ones
  marked out (``available: false``): those nearest to where a robot leaves the field, the
  halfway line at a touch line (the keeper is never marked out);
- at most the division's number of robots per team (the most confident views);
- the referee command for our team, and the placement point during ball placement.
"""

from __future__ import annotations

import math
from dataclasses import fields, replace
from typing import NamedTuple

from ..geometry import ZERO, Vec
from ..world import DIVISION_A, DIVISION_B, FIELD_PRESETS, Ball, FieldGeometry, Robot, Team, World
from .referee import RefereeState, command_for, defends_positive, other
from .ssl_log_pb2 import SSL_GeometryFieldSize
from .vision import Seen, VisionSnapshot

CARRIED = 0.1
"""Metres beyond the field boundary past which a robot is taken as off the field."""


def field_from_geometry(size: SSL_GeometryFieldSize) -> FieldGeometry:
    """SSL-Vision's field size (mm) as a :class:`FieldGeometry` (m).

    A field of 10.5 m or longer is Division A (11 robots), a shorter one Division B (6).
    Sizes the message leaves out (older vision: the defence area, the centre circle) come from
    that division. A field equal to a preset is the preset itself (so scenario files name it).
    """
    length = size.field_length / 1000.0
    base = DIVISION_A if length >= 10.5 else DIVISION_B

    def mm(name: str, default: float) -> float:
        value = getattr(size, name)
        return value / 1000.0 if size.HasField(name) and value > 0 else default

    geometry = FieldGeometry(
        name="custom",
        length=length,
        width=mm("field_width", base.width),
        defense_depth=mm("penalty_area_depth", base.defense_depth),
        defense_width=mm("penalty_area_width", base.defense_width),
        goal_width=mm("goal_width", base.goal_width),
        goal_depth=mm("goal_depth", base.goal_depth),
        boundary=mm("boundary_width", base.boundary),
        center_radius=mm("center_circle_radius", base.center_radius),
        max_robots=base.max_robots,
    )
    for preset in FIELD_PRESETS.values():
        if _same(preset, geometry):
            return preset
    return geometry


def _same(a: FieldGeometry, b: FieldGeometry) -> bool:
    names = [f.name for f in fields(FieldGeometry) if f.name != "name"]
    return all(math.isclose(getattr(a, n), getattr(b, n), abs_tol=1e-9) for n in names)


def _robots(
    seen: dict[int, Seen], bounds: _Bounds, flip: bool, keeper: int | None, allowed: int
) -> tuple[Robot, ...]:
    hx, hy, lim_x, lim_y, half_width, max_robots = bounds
    low_x, low_y = -hx, -hy
    robots: list[Robot] = []
    append = robots.append
    for rid, (x, y, vx, vy, o, _c) in seen.items():  # sorted by id
        if flip:
            x, y, vx, vy = 0.0 - x, 0.0 - y, 0.0 - vx, 0.0 - vy
            if o is not None:
                o = math.remainder(o + math.pi, math.tau)
        if not (low_x <= x <= hx and low_y <= y <= hy):  # off the field, maybe carried
            if x > lim_x or x < -lim_x or y > lim_y or y < -lim_y:
                continue
            if x > hx or x < -hx:
                x = hx if x > 0 else -hx
            if y > hy or y < -hy:
                y = hy if y > 0 else -hy
        append(Robot(rid, _new(Vec, (x, y)), _new(Vec, (vx, vy)), True, o))
    if len(robots) > max_robots:
        ranked = sorted(robots, key=lambda r: (r.id != keeper, -seen[r.id].confidence, r.id))
        keep = {r.id for r in ranked[:max_robots]}
        robots = [r for r in robots if r.id in keep]
    if len(robots) > allowed:
        # Extra robots leave at the halfway line over a touch line: the nearest ones are out.
        candidates = sorted(
            (r for r in robots if r.id != keeper),
            key=lambda r: (math.hypot(r.pos.x, abs(r.pos.y) - half_width), r.id),
        )
        out = {r.id for r in candidates[: len(robots) - allowed]}
        robots = [replace(r, available=False) if r.id in out else r for r in robots]
    return tuple(robots)


_Bounds = tuple[float, float, float, float, float, int]
"""A field's ``(hx, hy, lim_x, lim_y, half_width, max_robots)``: the boundary's half sizes, those
grown by :data:`CARRIED`, the playing area's half width and the robots a team fields."""
_new = tuple.__new__  # a Vec made without its Python-level __new__


class _Setting(NamedTuple):
    """What a world takes from the referee state, the field and our colour (not from vision)."""

    flip: bool
    bounds: _Bounds
    us: tuple[str, int | None, int]  # colour, keeper, robots allowed
    them: tuple[str, int | None, int]
    command: str
    placement: Vec | None


_last_setting: tuple[RefereeState | None, FieldGeometry, str, _Setting] | None = None


def _setting(referee: RefereeState | None, field: FieldGeometry, us: str) -> _Setting:
    """The :class:`_Setting` of a world: the last one again while they are the same objects (a
    log's frames share their referee state between its messages)."""
    global _last_setting
    last = _last_setting  # one read: a live feed's thread may build worlds meanwhile
    if last is not None and last[0] is referee and last[1] is field and last[2] == us:
        return last[3]
    flip = defends_positive(us, referee)
    hx = field.half_length + field.boundary
    hy = field.half_width + field.boundary
    bounds = (hx, hy, hx + CARRIED, hy + CARRIED, field.half_width, field.max_robots)

    def team(color: str) -> tuple[str, int | None, int]:
        if referee is None:
            return color, None, field.max_robots
        info = referee.team(color)
        return color, info.goalkeeper, info.allowed_robots(field.max_robots)

    command = "normal_start" if referee is None else command_for(referee.command, us)
    placement = None
    if (
        referee is not None
        and command.startswith("ball_placement")
        and referee.designated_position is not None
    ):
        px, py = referee.designated_position
        placement = Vec(0.0 - px, 0.0 - py) if flip else Vec(px, py)
    setting = _Setting(flip, bounds, team(us), team(other(us)), command, placement)
    _last_setting = (referee, field, us, setting)
    return setting


def build_world(
    snapshot: VisionSnapshot,
    referee: RefereeState | None,
    field: FieldGeometry,
    *,
    us: str,
) -> World:
    """The world seen by the team of colour ``us`` (``yellow`` or ``blue``).

    Args:
        snapshot: What vision (or the tracker) sees, vision coordinates.
        referee: The referee state at that moment, or None before any referee message (the
            command is then ``normal_start`` and yellow defends negative x).
        field: The field.
        us: Our colour.
    """
    flip, bounds, ours, theirs, command, placement = _setting(referee, field, us)
    teams = []
    for color, keeper, allowed in (ours, theirs):
        seen = snapshot.yellow if color == "yellow" else snapshot.blue
        teams.append(Team(color, keeper, _robots(seen, bounds, flip, keeper, allowed)))
    b = snapshot.ball
    if b is None:
        ball = Ball(ZERO)
    else:
        hx, hy = bounds[0], bounds[1]
        x, y, vx, vy = (0.0 - b.x, 0.0 - b.y, 0.0 - b.vx, 0.0 - b.vy) if flip else b[:4]
        ball = Ball(_new(Vec, (min(max(x, -hx), hx), min(max(y, -hy), hy))), _new(Vec, (vx, vy)))
    return World(
        field=field, referee=command, us=teams[0], them=teams[1], ball=ball, placement=placement
    )
