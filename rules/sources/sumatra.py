"""TIGERs Mannheim's Sumatra snapshots (their AI's test inputs) read as rolecall worlds.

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
world is. Hostile JSON is refused before it is parsed: nesting deeper than :data:`MAX_DEPTH`
and numbers longer than :data:`MAX_NUMBER_CHARS` characters (:func:`load_json`); a robot faster
than :data:`~rolecall.rules.world.MAX_ROBOT_SPEED`, a ball faster than
:data:`~rolecall.rules.world.MAX_BALL_SPEED` or a piece beyond the field's boundary after it.
Every refusal is a :class:`SnapshotError` naming the JSON path (``bots[3].obj.vel``).

World and geometry only: the planner's part (a snapshot as a test) is
:mod:`rolecall.rules.testing.snapshots`.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter
from typing import Any

from ..geometry import Vec
from ..world import (
    FIELD_PRESETS,
    MAX_BALL_SPEED,
    MAX_ROBOT_ID,
    MAX_ROBOT_SPEED,
    Ball,
    FieldGeometry,
    Robot,
    Team,
    World,
)
from .referee import SSL_COMMANDS, command_for

SIDES = ("auto", "negative", "positive")
"""Which half yellow defends: read off the robots, or given."""
MAX_DEPTH = 16
"""Deepest nesting of arrays and objects read (a snapshot nests 4 deep)."""
MAX_NUMBER_CHARS = 40
"""Longest number read, in characters (a double's repr has at most 24)."""

_COLORS = {"YELLOW": "yellow", "BLUE": "blue"}
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{},:]|-?[0-9][0-9.eE+-]*')


class SnapshotError(ValueError):
    """A snapshot rolecall does not read; ``str`` names the JSON path and says why.

    Attributes:
        message: What is wrong, starting with the JSON path where there is one.
        line: 1-based line in the JSON text.
        column: 1-based column.
    """

    def __init__(self, message: str, line: int = 1, column: int = 1) -> None:
        super().__init__(message)
        self.message = message
        self.line = line
        self.column = column


def _where(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _path(stack: list[list[Any]]) -> str:
    """The JSON path of the value the scan is at (``bots[3].obj.vel``; ``$`` at the top)."""
    out = ""
    for kind, key, index in stack:
        if kind == "[":
            out += f"[{index}]"
        elif key is not None:
            out += f".{key}" if out else str(key)
    return out or "$"


def scan_json(text: str) -> None:
    """Refuses JSON that nests deeper than :data:`MAX_DEPTH` or holds an over-long number.

    A scan over the tokens, without recursion and without converting numbers, so it runs
    before :func:`json.loads` could recurse 10,000 deep or convert a 5,000-digit integer.

    Raises:
        SnapshotError: At the first such place, naming its JSON path.
    """
    stack: list[list[Any]] = []  # [kind, current key, current index] per open container
    want_key = False
    for m in _TOKEN.finditer(text):
        tok = m.group()
        first = tok[0]
        if first in "[{":
            if len(stack) >= MAX_DEPTH:
                line, col = _where(text, m.start())
                raise SnapshotError(
                    f"{_path(stack)}: nested deeper than {MAX_DEPTH} arrays and objects; "
                    "a snapshot is not",
                    line,
                    col,
                )
            stack.append([first, None, 0])
            want_key = first == "{"
        elif first in "]}":
            if stack:
                stack.pop()
            want_key = False
        elif first == ",":
            if stack and stack[-1][0] == "[":
                stack[-1][2] += 1
            want_key = bool(stack) and stack[-1][0] == "{"
        elif first == ":":
            want_key = False
        elif first == '"':
            if want_key and stack:
                try:
                    stack[-1][1] = json.loads(tok)
                except ValueError:
                    stack[-1][1] = tok[1:-1]
                want_key = False
        elif len(tok) > MAX_NUMBER_CHARS:
            line, col = _where(text, m.start())
            raise SnapshotError(
                f"{_path(stack)}: a number {len(tok):,} characters long; at most "
                f"{MAX_NUMBER_CHARS} are read",
                line,
                col,
            )


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def load_json(text: str) -> Any:
    """``text`` parsed as JSON, once :func:`scan_json` has passed it (no NaN or Infinity).

    Raises:
        SnapshotError: Hostile (too deep, an over-long number) or not JSON (with line and
            column).
    """
    scan_json(text)
    try:
        return json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise SnapshotError(f"not JSON: {exc.msg}", exc.lineno, exc.colno) from None
    except (ValueError, RecursionError) as exc:  # defence in depth: the scan passed it
        raise SnapshotError(f"not JSON rolecall reads: {exc}") from None


def is_snapshot(text: str) -> bool:
    """Whether ``text`` looks like a Sumatra snapshot: a JSON object with ``bots`` and
    ``ball``, or one refused as hostile (reading it then says why)."""
    if not text.lstrip().startswith("{"):
        return False
    try:
        data = load_json(text)
    except SnapshotError as exc:
        return not exc.message.startswith("not JSON")
    return isinstance(data, dict) and "bots" in data and "ball" in data


class _Bot:
    __slots__ = ("color", "number", "omega", "orientation", "path", "vx", "vy", "x", "y")

    def __init__(self, path: str, color: str, number: int, obj: list[float], vel: list[float]):
        self.path = path
        self.color = color
        self.number = number
        self.x, self.y = obj[0] / 1000.0, obj[1] / 1000.0
        # An angle is an angle: any finite one is read, as the same turn in [-pi, pi].
        self.orientation = math.remainder(obj[2], math.tau) if len(obj) > 2 else None
        self.vx, self.vy = (vel[0], vel[1]) if len(vel) >= 2 else (0.0, 0.0)


def _numbers(value: Any, what: str, *, at_least: int) -> list[float]:
    if (
        not isinstance(value, list)
        or len(value) < at_least
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise SnapshotError(f"{what} must be a list of at least {at_least} numbers")
    try:
        out = [float(v) for v in value]
    except OverflowError:
        raise SnapshotError(f"{what} holds a number too large for a double") from None
    if not all(math.isfinite(v) for v in out):
        raise SnapshotError(f"{what} holds a number that is not finite")
    return out


def _speed(vel: list[float], what: str, top: float) -> None:
    speed = math.hypot(vel[0], vel[1])
    if speed > top:
        raise SnapshotError(
            f"{what} [{vel[0]:g}, {vel[1]:g}] is {speed:.3g} m/s; a world holds at most {top:g} m/s"
        )


def _command(command: str, us: str) -> str:
    if command not in SSL_COMMANDS:
        raise SnapshotError(
            f"command: unknown SSL referee command {command!r}; expected one of "
            + ", ".join(SSL_COMMANDS)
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


def _bots(raw_bots: Any) -> list[_Bot]:
    if not isinstance(raw_bots, list):
        raise SnapshotError("bots must be a list")
    bots: list[_Bot] = []
    for i, raw in enumerate(raw_bots):
        path = f"bots[{i}]"
        if not isinstance(raw, dict) or not isinstance(raw.get("id"), dict):
            raise SnapshotError(f"{path} must have an id {{number, color}}")
        rid = raw["id"]
        color = _COLORS.get(str(rid.get("color")))
        if color is None:
            raise SnapshotError(f"{path}.id.color must be YELLOW or BLUE, got {rid.get('color')!r}")
        number = rid.get("number")
        if (
            not isinstance(number, int)
            or isinstance(number, bool)
            or not 0 <= number <= MAX_ROBOT_ID
        ):
            raise SnapshotError(f"{path}.id.number must be a robot id from 0 to {MAX_ROBOT_ID}")
        obj = raw.get("obj")
        if not isinstance(obj, dict):
            raise SnapshotError(f"{path} must have obj {{pos, vel}}")
        pos = _numbers(obj.get("pos"), f"{path}.obj.pos", at_least=2)
        vel = _numbers(obj.get("vel", [0, 0]), f"{path}.obj.vel", at_least=2)
        _speed(vel, f"{path}.obj.vel", MAX_ROBOT_SPEED)
        bots.append(_Bot(path, color, number, pos, vel))
    dup = [k for k, n in Counter((b.color, b.number) for b in bots).items() if n > 1]
    if dup:
        raise SnapshotError(f"bots: {dup[0][0]} robot {dup[0][1]} appears twice")
    return bots


def parse_snapshot(
    text: str,
    *,
    us: str = "yellow",
    field: str | FieldGeometry = "division_a",
    yellow_defends: str = "auto",
) -> World:
    """The world a Sumatra snapshot describes, seen from the team of colour ``us``.

    Args:
        text: The snapshot's JSON.
        us: Our colour, ``yellow`` or ``blue``.
        field: ``division_a``, ``division_b`` or a :class:`FieldGeometry`.
        yellow_defends: ``negative`` or ``positive`` x, or ``auto`` (read off the robots).

    Raises:
        SnapshotError: Hostile, not JSON, not a snapshot, or a value that is not what it should
            be (the message names the JSON path, e.g. ``bots[3].obj.pos``).
        ValueError: ``us``, ``field`` or ``yellow_defends`` is not one of the choices.
    """
    if us not in ("yellow", "blue"):
        raise ValueError(f"us must be yellow or blue, got {us!r}")
    if yellow_defends not in SIDES:
        raise ValueError(f"yellow_defends must be one of {', '.join(SIDES)}")
    geometry = FIELD_PRESETS.get(field) if isinstance(field, str) else field
    if geometry is None:
        raise ValueError(f"unknown field {field!r}; expected {', '.join(FIELD_PRESETS)}")
    data = load_json(text)
    if not isinstance(data, dict) or "bots" not in data or "ball" not in data:
        raise SnapshotError("not a Sumatra snapshot: expected a JSON object with bots and ball")
    bots = _bots(data["bots"])
    ball = data["ball"]
    if not isinstance(ball, dict):
        raise SnapshotError("ball must be {pos, vel}")
    bpos = _numbers(ball.get("pos"), "ball.pos", at_least=2)
    bvel = _numbers(ball.get("vel", [0, 0]), "ball.vel", at_least=2)
    _speed(bvel, "ball.vel", MAX_BALL_SPEED)

    if yellow_defends == "auto":
        yellow_positive = _yellow_defends_positive(bots, geometry)
    else:
        yellow_positive = yellow_defends == "positive"
    flip = yellow_positive == (us == "yellow")
    hx = geometry.half_length + geometry.boundary
    hy = geometry.half_width + geometry.boundary

    def place(x: float, y: float, what: str) -> Vec:
        if abs(x) > hx + 1e-9 or abs(y) > hy + 1e-9:
            raise SnapshotError(
                f"{what} at ({x:.3f}, {y:.3f}) m is outside the {geometry.name} field boundary "
                f"(|x| <= {hx:g}, |y| <= {hy:g}); is it the other division?"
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
            raise SnapshotError(
                f"bots: {color} has {len(robots)} robots; {geometry.name} allows at most "
                f"{geometry.max_robots}"
            )
        teams[color] = Team(color, _keeper(bots, color, goal_x, geometry), robots)
    referee = "normal_start"
    command = data.get("command")
    if command is not None:
        if not isinstance(command, str):
            raise SnapshotError("command must be an SSL referee command name")
        referee = _command(command, us)
    placement = None
    if data.get("placementPos") is not None and referee.startswith("ball_placement"):
        pp = _numbers(data["placementPos"], "placementPos", at_least=2)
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


__all__ = [
    "MAX_DEPTH",
    "MAX_NUMBER_CHARS",
    "SIDES",
    "SnapshotError",
    "is_snapshot",
    "load_json",
    "parse_snapshot",
    "scan_json",
]
