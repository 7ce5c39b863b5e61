"""TIGERs Mannheim's Sumatra snapshots (their AI's test inputs) as rolecall scenarios.

A snapshot is JSON: ``ball {pos: [x, y, z], vel: [...]}``, ``bots: [{id: {number, color},
obj: {pos: [x, y, orientation], vel: [vx, vy, omega]}}]``, optional ``command`` (an SSL
referee command, e.g. ``BALL_PLACEMENT_YELLOW``), ``stage`` and ``placementPos``. Positions are
SSL-Vision's global frame in millimetres, velocities in m/s (Sumatra's units).

A snapshot does not store the field, the keepers or which half each team defends:

- the field is an option (Division A by default: the 11-a-side snapshots are Division A);
- which half each team defends is read off the robots: the colours are given the two goals so
  that each goal's nearest robot of the team defending it is as close as possible (the keepers;
  Sumatra's own snapshots have yellow at positive x). It can also be given;
- each team's keeper is its robot nearest its own goal, if that one stands in its defence area
  grown by 0.5 m; else the team has none.

The world is then seen from our colour (mirrored if we defend positive x), as every rolecall
world is. :func:`import_snapshot` is ``rolecall import-snapshot``; the board's upload calls
:func:`scenario_from_snapshot` on a ``.json`` file (:func:`is_snapshot` tells one apart).
"""

from __future__ import annotations

import json
import math
import os
from collections import Counter
from pathlib import Path
from typing import Any

from ..errors import Location, RuleError, read_source
from ..geometry import Vec
from ..planner import Planner
from ..playbook import Playbook
from ..scenario import Scenario, dump_scenario, parse_scenario
from ..sources.referee import SSL_COMMANDS, command_for
from ..world import FIELD_PRESETS, Ball, FieldGeometry, Robot, Team, World

SIDES = ("auto", "negative", "positive")

_COLORS = {"YELLOW": "yellow", "BLUE": "blue"}


class _Bot:
    __slots__ = ("color", "number", "omega", "orientation", "path", "vx", "vy", "x", "y")

    def __init__(self, path: str, color: str, number: int, obj: list[float], vel: list[float]):
        self.path = path
        self.color = color
        self.number = number
        self.x, self.y = obj[0] / 1000.0, obj[1] / 1000.0
        self.orientation = obj[2] if len(obj) > 2 else None
        self.vx, self.vy = (vel[0], vel[1]) if len(vel) >= 2 else (0.0, 0.0)


def is_snapshot(text: str) -> bool:
    """Whether ``text`` looks like a Sumatra snapshot (a JSON object with ``bots`` and ``ball``)."""
    if not text.lstrip().startswith("{"):
        return False
    try:
        data = json.loads(text)
    except ValueError:
        return False
    return isinstance(data, dict) and "bots" in data and "ball" in data


def _numbers(value: Any, what: str, loc: Location, *, at_least: int) -> list[float]:
    if (
        not isinstance(value, list)
        or len(value) < at_least
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise RuleError(f"{what} must be a list of at least {at_least} numbers", loc)
    out = [float(v) for v in value]
    if not all(math.isfinite(v) for v in out):
        raise RuleError(f"{what} holds a number that is not finite", loc)
    return out


def _command(command: str, us: str, loc: Location) -> str:
    if command not in SSL_COMMANDS:
        raise RuleError(
            f"unknown SSL referee command {command!r} in the snapshot; expected one of "
            + ", ".join(SSL_COMMANDS),
            loc,
        )
    return command_for(command, us)


def _yellow_defends_positive(bots: list[_Bot], field: FieldGeometry) -> bool:
    goal = field.half_length

    def nearest(color: str, gx: float) -> float:
        d = [math.hypot(b.x - gx, b.y) for b in bots if b.color == color]
        return min(d) if d else 0.0

    positive = nearest("yellow", goal) + nearest("blue", -goal)
    negative = nearest("yellow", -goal) + nearest("blue", goal)
    return positive < negative


def _keeper(bots: list[_Bot], color: str, gx: float, field: FieldGeometry) -> int | None:
    mine = [b for b in bots if b.color == color]
    if not mine:
        return None
    b = min(mine, key=lambda b: (math.hypot(b.x - gx, b.y), b.number))
    inside = (
        abs(b.x - gx) <= field.defense_depth + 0.5 and abs(b.y) <= field.defense_width / 2 + 0.5
    )
    return b.number if inside else None


def parse_snapshot(
    text: str,
    *,
    filename: str = "<snapshot>",
    us: str = "yellow",
    field: str | FieldGeometry = "division_a",
    yellow_defends: str = "auto",
) -> World:
    """The world a Sumatra snapshot describes, seen from the team of colour ``us``.

    Args:
        text: The snapshot's JSON.
        filename: For messages.
        us: Our colour, ``yellow`` or ``blue``.
        field: ``division_a``, ``division_b`` or a :class:`FieldGeometry`.
        yellow_defends: ``negative`` or ``positive`` x, or ``auto`` (read off the robots).

    Raises:
        RuleError: Not JSON, not a snapshot, or a value that is not what it should be (the
            message names the JSON path, e.g. ``bots[3].obj.pos``).
    """
    top = Location(filename, 1, 1)
    if us not in ("yellow", "blue"):
        raise RuleError(f"us must be yellow or blue, got {us!r}", top)
    if yellow_defends not in SIDES:
        raise RuleError(f"yellow_defends must be one of {', '.join(SIDES)}", top)
    geometry = FIELD_PRESETS.get(field) if isinstance(field, str) else field
    if geometry is None:
        raise RuleError(f"unknown field {field!r}; expected {', '.join(FIELD_PRESETS)}", top)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise RuleError(f"not JSON: {exc.msg}", Location(filename, exc.lineno, exc.colno)) from None
    if not isinstance(data, dict) or "bots" not in data or "ball" not in data:
        raise RuleError("not a Sumatra snapshot: expected a JSON object with bots and ball", top)
    raw_bots = data["bots"]
    if not isinstance(raw_bots, list):
        raise RuleError("bots must be a list", top)
    bots: list[_Bot] = []
    for i, raw in enumerate(raw_bots):
        path = f"bots[{i}]"
        if not isinstance(raw, dict) or not isinstance(raw.get("id"), dict):
            raise RuleError(f"{path} must have an id {{number, color}}", top)
        rid = raw["id"]
        color = _COLORS.get(str(rid.get("color")))
        if color is None:
            raise RuleError(
                f"{path}.id.color must be YELLOW or BLUE, got {rid.get('color')!r}", top
            )
        number = rid.get("number")
        if not isinstance(number, int) or isinstance(number, bool) or not 0 <= number <= 15:
            raise RuleError(f"{path}.id.number must be a robot id from 0 to 15", top)
        obj = raw.get("obj")
        if not isinstance(obj, dict):
            raise RuleError(f"{path} must have obj {{pos, vel}}", top)
        pos = _numbers(obj.get("pos"), f"{path}.obj.pos", top, at_least=2)
        vel = _numbers(obj.get("vel", [0, 0]), f"{path}.obj.vel", top, at_least=2)
        bots.append(_Bot(path, color, number, pos, vel))
    dup = [k for k, n in Counter((b.color, b.number) for b in bots).items() if n > 1]
    if dup:
        raise RuleError(f"{dup[0][0]} robot {dup[0][1]} appears twice in bots", top)
    ball = data["ball"]
    if not isinstance(ball, dict):
        raise RuleError("ball must be {pos, vel}", top)
    bpos = _numbers(ball.get("pos"), "ball.pos", top, at_least=2)
    bvel = _numbers(ball.get("vel", [0, 0]), "ball.vel", top, at_least=2)

    if yellow_defends == "auto":
        yellow_positive = _yellow_defends_positive(bots, geometry)
    else:
        yellow_positive = yellow_defends == "positive"
    flip = yellow_positive == (us == "yellow")
    hx = geometry.half_length + geometry.boundary
    hy = geometry.half_width + geometry.boundary

    def place(x: float, y: float, what: str) -> Vec:
        if abs(x) > hx + 1e-9 or abs(y) > hy + 1e-9:
            raise RuleError(
                f"{what} at ({x:.3f}, {y:.3f}) m is outside the {geometry.name} field boundary "
                f"(|x| <= {hx:g}, |y| <= {hy:g}); is it the other division?",
                top,
            )
        return Vec(0.0 - x, 0.0 - y) if flip else Vec(x, y)

    def turn(o: float | None) -> float | None:
        if o is None or not flip:
            return o
        return math.remainder(o + math.pi, math.tau)

    teams: dict[str, Team] = {}
    for color in ("yellow", "blue"):
        defends_positive = yellow_positive == (color == "yellow")
        goal_x = geometry.half_length * (1 if defends_positive else -1)
        robots = tuple(
            Robot(
                b.number,
                place(b.x, b.y, f"{b.path} ({color} {b.number})"),
                Vec(0.0 - b.vx, 0.0 - b.vy) if flip else Vec(b.vx, b.vy),
                True,
                turn(b.orientation),
            )
            for b in sorted(bots, key=lambda b: b.number)
            if b.color == color
        )
        if len(robots) > geometry.max_robots:
            raise RuleError(
                f"{color} has {len(robots)} robots; {geometry.name} allows at most "
                f"{geometry.max_robots}",
                top,
            )
        teams[color] = Team(color, _keeper(bots, color, goal_x, geometry), robots)
    referee = "normal_start"
    command = data.get("command")
    if command is not None:
        if not isinstance(command, str):
            raise RuleError("command must be an SSL referee command name", top)
        referee = _command(command, us, top)
    placement = None
    if data.get("placementPos") is not None and referee.startswith("ball_placement"):
        pp = _numbers(data["placementPos"], "placementPos", top, at_least=2)
        placement = place(pp[0] / 1000.0, pp[1] / 1000.0, "placementPos")
    them = "blue" if us == "yellow" else "yellow"
    return World(
        field=geometry,
        referee=referee,
        us=teams[us],
        them=teams[them],
        ball=Ball(
            place(bpos[0] / 1000.0, bpos[1] / 1000.0, "ball.pos"),
            Vec(0.0 - bvel[0], 0.0 - bvel[1]) if flip else Vec(bvel[0], bvel[1]),
        ),
        placement=placement,
    )


def snapshot_text(
    world: World,
    *,
    name: str,
    playbook: Playbook | None = None,
    team: str = "us",
) -> str:
    """The scenario file for a snapshot's world; with ``playbook``, an ``expect:`` that pins
    what the rules decide (computed on the file as written, positions rounded to mm)."""
    text = dump_scenario(world, name=name)
    if playbook is None:
        return text
    parsed = parse_scenario(text, filename=name)
    frame = Planner(playbook, team=team).step(parsed.world)
    expect: dict[str, Any] = {
        "situation": frame.situation,
        "tasks": dict(sorted(Counter(t.role for t in frame.tasks).items())),
        "roles": dict(sorted(frame.roles.items())),
    }
    if team != "us":
        expect["team"] = team
    if frame.violations:  # the rules' own points break an SSL rule: the test says so
        expect["legal"] = False
    return dump_scenario(parsed.world, name=name, expect=expect)


def scenario_from_snapshot(
    text: str,
    *,
    filename: str = "<snapshot>",
    us: str = "yellow",
    field: str = "division_a",
    yellow_defends: str = "auto",
) -> Scenario:
    """A snapshot as a :class:`Scenario` (what the board's upload loads), via its file text."""
    world = parse_snapshot(
        text, filename=filename, us=us, field=field, yellow_defends=yellow_defends
    )
    name = f"Sumatra snapshot {Path(filename).name}"
    return parse_scenario(snapshot_text(world, name=name), filename=filename)


def import_snapshot(
    path: str | os.PathLike[str],
    *,
    us: str = "yellow",
    field: str = "division_a",
    yellow_defends: str = "auto",
    playbook: Playbook | None = None,
    team: str = "us",
) -> str:
    """``rolecall import-snapshot``: the scenario file text for the snapshot at ``path``.

    Raises:
        RuleError: Unreadable, not a snapshot, or a bad value (file and JSON path named).
    """
    p = Path(path)
    text = read_source(path, "snapshot")
    world = parse_snapshot(
        text, filename=str(path), us=us, field=field, yellow_defends=yellow_defends
    )
    return snapshot_text(world, name=f"Sumatra snapshot {p.name}", playbook=playbook, team=team)
