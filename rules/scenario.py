"""Scenario files: one world (or a sequence of keyframes) plus optional expectations.

See ``rules/README.md`` for the format. Every error names the file, line and column.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from .errors import Location, RuleError, read_source
from .geometry import ZERO, Vec
from .sslrules.inplay import BallInPlay, PlayState
from .world import (
    FIELD_PRESETS,
    MAX_BALL_SPEED,
    MAX_ROBOT_ID,
    MAX_ROBOT_SPEED,
    REFEREE_COMMANDS,
    TEAM_COLORS,
    TEAMS,
    WORLD_NAMES,
    Ball,
    FieldGeometry,
    Robot,
    Team,
    World,
)
from .yamlsrc import (
    SANE,
    YMap,
    YNode,
    YScalar,
    YSeq,
    expect_map,
    expect_number,
    expect_seq,
    expect_str,
    parse_yaml,
    suggest,
)

WORLD_KEYS = frozenset(WORLD_NAMES)  # a scenario's world keys are the names rules read
SCENARIO_KEYS = WORLD_KEYS | {
    "name",
    "description",
    "expect",
    "frames",
    "rules",
    "ball_in_play",
    "rate",
}
FRAME_KEYS = (WORLD_KEYS - {"field"}) | {"t", "expect", "note", "ball_in_play"}
TEAM_KEYS = frozenset({"color", "keeper", "robots"})
ROBOT_KEYS = frozenset({"pos", "vel", "available", "orientation"})
EXPECT_KEYS = frozenset(
    {
        "team",
        "situation",
        "tasks",
        "roles",
        "dropped",
        "idle",
        "points",
        "tolerance",
        "held",
        "switched",
        "legal",
        "standing_clear",
    }
)
SEQUENCE_ONLY_KEYS = ("held", "switched")
DEFAULT_TOLERANCE = 0.05
"""Metres a robot's target may be from an ``expect: points:`` entry."""
PLAYBOOK_ONLY_KEYS = ("roles", "situations", "define", "idle", "keeper", "assignment")
"""Top-level keys of a rules file that a scenario never has: they tell a misplaced playbook."""
FIELD_KEYS = frozenset({"base", *(f.name for f in fields(FieldGeometry))} - {"name"})


@dataclass(frozen=True)
class Expectation:
    """What a coach expects the analyzer to decide for one world.

    Attributes:
        team: Whose analyzer: ``us`` or ``them``.
        situation: Expected situation name, or None to not check.
        tasks: Expected number of (kept) tasks per role.
        roles: Expected role or task key per robot id of the analysed team (``marker`` or
            ``marker:1``, the task marking opponent 1).
        dropped: Expected number of dropped tasks, or None.
        idle: Robot ids expected to be idle, or None.
        loc: Where the ``expect`` block starts.
        key_locs: Where each checked key is, for failure messages.
        points: Expected target point per robot id, or None.
        tolerance: How far (metres) a target may be from its expected point; None for the
            default, :data:`DEFAULT_TOLERANCE`.
        held: In a sequence, whether hysteresis held the previous roles against a better
            optimum this frame (None: not checked).
        switched: In a sequence, whether the roles changed to the optimum this frame, giving
            up held pairs (None: not checked).
        legal: ``True``/None: the coach's points must break no SSL rule (judged before
            legalisation); ``False``: the scenario means to show an illegal frame.
        standing_clear: ``True``: no robot of the analysed team stands in a zone of the
            command now (:func:`rules.planner.standing_robots`); ``False``: one does (it must
            leave); None: not checked.
    """

    team: str
    situation: str | None
    tasks: dict[str, int] | None
    roles: dict[int, str] | None
    dropped: int | None
    idle: tuple[int, ...] | None
    loc: Location
    key_locs: dict[str, Location] = field(default_factory=dict)
    points: dict[int, Vec] | None = None
    tolerance: float | None = None
    held: bool | None = None
    switched: bool | None = None
    legal: bool | None = None
    standing_clear: bool | None = None

    @property
    def point_tolerance(self) -> float:
        """The tolerance ``points:`` are checked with, in metres."""
        return DEFAULT_TOLERANCE if self.tolerance is None else self.tolerance

    def as_dict(self) -> dict[str, Any]:
        """The expectation as plain data, in the form :func:`dump_scenario` writes."""
        out: dict[str, Any] = {}
        if self.team != "us":
            out["team"] = self.team
        for name in ("situation", "tasks", "roles", "dropped"):
            value = getattr(self, name)
            if value is not None:
                out[name] = value
        if self.idle is not None:
            out["idle"] = list(self.idle)
        if self.points is not None:
            out["points"] = {rid: [p.x, p.y] for rid, p in self.points.items()}
        for name in ("tolerance", "held", "switched"):
            value = getattr(self, name)
            if value is not None:
                out[name] = value
        if self.legal is not None:
            out["legal"] = self.legal
        if self.standing_clear is not None:
            out["standing_clear"] = self.standing_clear
        return out


@dataclass(frozen=True)
class Keyframe:
    """One keyframe of a sequence: a time in seconds, its world, and optional expectations.

    ``ball_in_play`` is what the keyframe states (None: tracked from the frames before it).
    """

    t: float
    world: World
    expect: tuple[Expectation, ...] = ()
    loc: Location | None = None
    ball_in_play: bool | None = None


@dataclass(frozen=True)
class Scenario:
    """A scenario file.

    Attributes:
        world: The world (the first keyframe's, for a sequence).
        expectations: Expectations on ``world`` (single-world files).
        keyframes: The keyframes of a sequence; empty for a single world.
        path: File name as given.
        name: Optional title.
        description: Optional text.
        rules: The rules file the scenario names (``rules:``), as written, or None.
        rules_loc: Where that ``rules:`` value is.
        ball_in_play: What a single-world file states (``ball_in_play:``), or None: a set
            piece's rules hold, normal and force start are in play.
        rate: For a sequence, the frames per second its expectations were decided at
            (``rate:``, as ``rolecall cut`` writes it): ``rolecall check`` replays the worlds
            between keyframes at that rate unless ``--step`` says otherwise. None: keyframes.
    """

    world: World
    expectations: tuple[Expectation, ...] = ()
    keyframes: tuple[Keyframe, ...] = ()
    path: str = "<scenario>"
    name: str | None = None
    description: str | None = None
    rules: str | None = None
    rules_loc: Location | None = None
    ball_in_play: bool | None = None
    rate: float | None = None

    @property
    def rules_path(self) -> Path | None:
        """The named rules file, relative to the scenario file's folder (None if not named)."""
        if self.rules is None:
            return None
        p = Path(self.rules).expanduser()
        if p.is_absolute() or self.path.startswith("<"):
            return p
        return Path(self.path).parent / p

    @property
    def expect(self) -> dict[str, Any] | None:
        """The first expectation as plain data, or None."""
        return self.expectations[0].as_dict() if self.expectations else None

    @property
    def is_sequence(self) -> bool:
        return bool(self.keyframes)

    @property
    def duration(self) -> float:
        """Time of the last keyframe, in seconds (0 for a single world)."""
        return self.keyframes[-1].t if self.keyframes else 0.0

    def world_at(self, t: float) -> World:
        """The world at time ``t``: positions interpolated linearly between keyframes.

        Robots in both neighbouring keyframes glide; everything discrete (referee command,
        availability, robots appearing) follows the earlier keyframe.
        """
        frames = self.keyframes
        if not frames:
            return self.world
        if t <= frames[0].t:
            return frames[0].world
        if t >= frames[-1].t:
            return frames[-1].world
        lo = 0
        hi = len(frames) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if frames[mid].t <= t:
                lo = mid
            else:
                hi = mid
        a, b = frames[lo], frames[hi]
        span = b.t - a.t
        u = 0.0 if span <= 0 else (t - a.t) / span
        return interpolate(a.world, b.world, u)


def _lerp(a: Vec, b: Vec, u: float) -> Vec:
    return Vec(a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u)


def _lerp_team(a: Team, b: Team, u: float) -> Team:
    robots = []
    for r in a.all_robots:
        other = b.robot(r.id)
        if other is None:
            robots.append(r)
        else:
            robots.append(
                replace(r, pos=_lerp(r.pos, other.pos, u), vel=_lerp(r.vel, other.vel, u))
            )
    return replace(a, all_robots=tuple(robots))


def interpolate(a: World, b: World, u: float) -> World:
    """The world a fraction ``u`` of the way from ``a`` to ``b`` (discrete state from ``a``)."""
    return replace(
        a,
        us=_lerp_team(a.us, b.us, u),
        them=_lerp_team(a.them, b.them, u),
        ball=Ball(_lerp(a.ball.pos, b.ball.pos, u), _lerp(a.ball.vel, b.ball.vel, u)),
    )


# ---------------------------------------------------------------------------------------------
# Parsing


def _vec(node: YNode | None, what: str, where: Location) -> Vec:
    if isinstance(node, YSeq) and len(node) == 2:
        return Vec(
            expect_number(node.items[0], f"{what} x", where, limit=SANE),
            expect_number(node.items[1], f"{what} y", where, limit=SANE),
        )
    got = "nothing" if node is None else node.kind()
    if isinstance(node, YSeq):
        got = f"a list of {len(node)}"
    raise RuleError(f"{what} must be [x, y] in metres, got {got}", node.loc if node else where)


def _velocity(node: YNode, what: str, top: float, where: Location) -> Vec:
    """A velocity ``[vx, vy]`` in m/s: finite, and no faster than ``top``."""
    v = _vec(node, what, where)
    speed = math.hypot(v.x, v.y)
    if speed > top:
        raise RuleError(
            f"{what} [{v.x:g}, {v.y:g}] is {speed:.3g} m/s; it must be at most {top:g} m/s",
            node.loc,
        )
    return v


def _parse_field(node: YNode) -> FieldGeometry:
    if isinstance(node, YScalar):
        name = expect_str(node, "field", node.loc)
        if name not in FIELD_PRESETS:
            raise RuleError(
                f"unknown field {name!r}{suggest(name, FIELD_PRESETS)}; expected one of "
                f"{', '.join(FIELD_PRESETS)} or a mapping of dimensions",
                node.loc,
            )
        return FIELD_PRESETS[name]
    m = expect_map(node, "field", node.loc)
    m.check_keys(FIELD_KEYS, what="field")
    base = FIELD_PRESETS["division_b"]
    base_node = m.get("base")
    if base_node is not None:
        base = _parse_field(base_node)
    values: dict[str, Any] = {}
    for key, value in m.items():
        if key == "base":
            continue
        if key == "max_robots":
            n = expect_number(value, "field.max_robots", value.loc)
            if n != int(n) or not 1 <= n <= 16:
                raise RuleError("field.max_robots must be a whole number from 1 to 16", value.loc)
            values[key] = int(n)
            continue
        v = expect_number(value, f"field.{key} (metres)", value.loc, limit=SANE)
        if v < 0 or (v == 0 and key in ("length", "width")):
            raise RuleError(f"field.{key} must be positive, got {v}", value.loc)
        values[key] = v
    geometry = replace(base, name="custom", **values)
    if geometry.defense_depth >= geometry.half_length or geometry.defense_width >= geometry.width:
        raise RuleError("field: the defence area must fit in the half field", m.loc)
    return geometry


def _parse_robot(rid: int, node: YNode, geometry: FieldGeometry, prev: Robot | None) -> Robot:
    if isinstance(node, YSeq):
        pos = _vec(node, f"robot {rid} position", node.loc)
        robot = Robot(rid, pos) if prev is None else replace(prev, pos=pos)
    else:
        m = expect_map(node, f"robot {rid}", node.loc)
        m.check_keys(ROBOT_KEYS, what=f"robot {rid}")
        pos_node = m.get("pos")
        if pos_node is None and prev is None:
            raise RuleError(f"robot {rid} needs a position: pos: [x, y]", m.loc)
        robot = prev if prev is not None else Robot(rid, ZERO)
        if pos_node is not None:
            robot = replace(robot, pos=_vec(pos_node, f"robot {rid} pos", m.loc))
        vel_node = m.get("vel")
        if vel_node is not None:
            vel = _velocity(vel_node, f"robot {rid} vel", MAX_ROBOT_SPEED, m.loc)
            robot = replace(robot, vel=vel)
        av = m.get("available")
        if av is not None:
            if not (isinstance(av, YScalar) and isinstance(av.value, bool)):
                raise RuleError(f"robot {rid} available must be true or false", av.loc)
            robot = replace(robot, available=av.value)
        o = m.get("orientation")
        if o is not None:
            robot = replace(robot, orientation=expect_number(o, f"robot {rid} orientation", o.loc))
    _check_on_field(robot.pos, geometry, f"robot {rid}", node.loc)
    return robot


def _check_on_field(p: Vec, geometry: FieldGeometry, what: str, loc: Location) -> None:
    if not geometry.contains(p, margin=geometry.boundary):
        raise RuleError(
            f"{what} at ({p.x:g}, {p.y:g}) is outside the field boundary "
            f"(|x| <= {geometry.half_length + geometry.boundary:g}, "
            f"|y| <= {geometry.half_width + geometry.boundary:g} on {geometry.name})",
            loc,
        )


def _parse_team(node: YNode, name: str, geometry: FieldGeometry, prev: Team | None) -> Team:
    m = expect_map(node, name, node.loc)
    m.check_keys(TEAM_KEYS, what=name)
    color = prev.color if prev else ("yellow" if name == "us" else "blue")
    keeper = prev.keeper_id if prev else None
    robots: dict[int, Robot] = {r.id: r for r in prev.all_robots} if prev else {}
    cnode = m.get("color")
    if cnode is not None:
        color = expect_str(cnode, f"{name}.color", cnode.loc)
        if color not in TEAM_COLORS:
            raise RuleError(
                f"{name}.color must be {' or '.join(TEAM_COLORS)}, got {color!r}", cnode.loc
            )
    knode = m.get("keeper")
    if knode is not None:
        if isinstance(knode, YScalar) and knode.value is None:
            keeper = None
        else:
            keeper = _robot_id(knode, f"{name}.keeper")
    rnode = m.get("robots")
    if rnode is not None:
        rm = expect_map(rnode, f"{name}.robots (id: [x, y])", rnode.loc)
        extra: tuple[int, Location] | None = None  # the robot one too many, at its own line
        for kn, value in rm.entries.values():
            rid = _robot_id(kn, f"{name} robot id")
            if isinstance(value, YScalar) and value.value is None:
                robots.pop(rid, None)  # "3: ~" removes a robot in a later keyframe
                continue
            new = rid not in robots
            robots[rid] = _parse_robot(rid, value, geometry, robots.get(rid))
            if new and len(robots) == geometry.max_robots + 1:
                extra = (rid, kn.loc)
        if len(robots) > geometry.max_robots:
            which, loc = "", rnode.loc
            if extra is not None:
                which, loc = f" (robot {extra[0]} is one too many)", extra[1]
            raise RuleError(
                f"{name} has {len(robots)} robots; "
                f"{geometry.name} allows at most {geometry.max_robots}{which}",
                loc,
            )
    return Team(color, keeper, tuple(sorted(robots.values(), key=lambda r: r.id)))


def _robot_id(node: YNode, what: str) -> int:
    if (
        isinstance(node, YScalar)
        and isinstance(node.value, int)
        and not isinstance(node.value, bool)
    ):
        if 0 <= node.value <= MAX_ROBOT_ID:
            return node.value
        raise RuleError(f"{what} must be from 0 to {MAX_ROBOT_ID}, got {node.value}", node.loc)
    raise RuleError(f"{what} must be a whole number, got {node.kind()}", node.loc)


def _parse_ball(node: YNode, geometry: FieldGeometry, prev: Ball | None) -> Ball:
    if isinstance(node, YSeq):
        ball = Ball(_vec(node, "ball", node.loc), prev.vel if prev else ZERO)
    else:
        m = expect_map(node, "ball ([x, y] or {pos, vel})", node.loc)
        m.check_keys(frozenset({"pos", "vel"}), what="ball")
        base = prev or Ball()
        pos_node, vel_node = m.get("pos"), m.get("vel")
        ball = Ball(
            _vec(pos_node, "ball pos", m.loc) if pos_node is not None else base.pos,
            _velocity(vel_node, "ball vel", MAX_BALL_SPEED, m.loc)
            if vel_node is not None
            else base.vel,
        )
    _check_on_field(ball.pos, geometry, "the ball", node.loc)
    return ball


def _parse_referee(node: YNode) -> str:
    cmd = expect_str(node, "referee", node.loc)
    if cmd not in REFEREE_COMMANDS:
        raise RuleError(
            f"unknown referee command {cmd!r}{suggest(cmd, REFEREE_COMMANDS)}; expected one of: "
            + ", ".join(REFEREE_COMMANDS),
            node.loc,
        )
    return cmd


def _parse_world(m: YMap, prev: World | None) -> World:
    geometry = prev.field if prev else FIELD_PRESETS["division_b"]
    fnode = m.get("field")
    if fnode is not None:
        geometry = _parse_field(fnode)
    world = prev or World(field=geometry)
    rnode = m.get("referee")
    referee = _parse_referee(rnode) if rnode is not None else world.referee
    us = (
        _parse_team(m.at("us"), "us", geometry, prev.us if prev else None)
        if "us" in m
        else world.us
    )
    them = (
        _parse_team(m.at("them"), "them", geometry, prev.them if prev else None)
        if "them" in m
        else world.them
    )
    if us.color == them.color:
        raise RuleError(f"both teams are {us.color}; one must be yellow and the other blue", m.loc)
    bnode = m.get("ball")
    ball = (
        _parse_ball(bnode, geometry, prev.ball if prev else None)
        if bnode is not None
        else world.ball
    )
    pnode = m.get("placement")
    placement = world.placement
    if pnode is not None:
        placement = (
            None
            if isinstance(pnode, YScalar) and pnode.value is None
            else _vec(pnode, "placement", pnode.loc)
        )
    return World(field=geometry, referee=referee, us=us, them=them, ball=ball, placement=placement)


def _parse_expect(node: YNode, *, in_sequence: bool = False) -> tuple[Expectation, ...]:
    if isinstance(node, YSeq):
        return tuple(e for item in node for e in _parse_expect(item, in_sequence=in_sequence))
    m = expect_map(node, "expect", node.loc)
    m.check_keys(EXPECT_KEYS, what="expect")
    locs = {k: m.key_loc(k) for k in m.entries}
    team = "us"
    if "team" in m:
        team = expect_str(m.get("team"), "expect.team", m.loc)
        if team not in TEAMS:
            raise RuleError(f"expect.team must be {' or '.join(TEAMS)}, got {team!r}", locs["team"])
    situation = None
    if "situation" in m:
        situation = expect_str(m.get("situation"), "expect.situation", m.loc)
        locs["situation="] = m.at("situation").loc
    tasks = None
    if "tasks" in m:
        tm = expect_map(m.get("tasks"), "expect.tasks (role: count)", m.loc)
        tasks = {}
        for role, value in tm.items():
            n = expect_number(value, f"expect.tasks.{role}", value.loc)
            if n != int(n) or n < 0:
                raise RuleError(f"expect.tasks.{role} must be a whole number of tasks", value.loc)
            tasks[str(role)] = int(n)
            locs[f"tasks.{role}"] = tm.key_loc(role)
    roles = None
    if "roles" in m:
        rm = expect_map(m.get("roles"), "expect.roles (robot id: role or task key)", m.loc)
        roles = {}
        for rid, (kn, value) in rm.entries.items():
            roles[_robot_id(kn, "expect.roles robot id")] = expect_str(
                value, f"expect.roles.{rid}", value.loc
            )
            locs[f"roles.{rid}"] = kn.loc
            locs[f"roles.{rid}="] = value.loc
    dropped = None
    if "dropped" in m:
        d = expect_number(m.get("dropped"), "expect.dropped", m.loc)
        if d != int(d) or d < 0:
            raise RuleError("expect.dropped must be a whole number of tasks", m.at("dropped").loc)
        dropped = int(d)
    idle = None
    if "idle" in m:
        seq = expect_seq(m.get("idle"), "expect.idle (robot ids)", m.loc)
        idle = tuple(_robot_id(i, "expect.idle robot id") for i in seq)
    points = None
    if "points" in m:
        pm = expect_map(m.get("points"), "expect.points (robot id: [x, y])", m.loc)
        points = {}
        for rid, (kn, value) in pm.entries.items():
            points[_robot_id(kn, "expect.points robot id")] = _vec(
                value, f"expect.points.{rid}", kn.loc
            )
            locs[f"points.{rid}"] = kn.loc
    tolerance = None
    if "tolerance" in m:
        if points is None:
            raise RuleError(
                "expect.tolerance is how far a robot may be from its points: entry; "
                "add points: {robot id: [x, y]}",
                locs["tolerance"],
            )
        tolerance = expect_number(m.get("tolerance"), "expect.tolerance (metres)", m.loc)
        if tolerance <= 0:
            raise RuleError("expect.tolerance must be more than 0 metres", m.at("tolerance").loc)
    flags: dict[str, bool] = {}
    for key in SEQUENCE_ONLY_KEYS:
        if key not in m:
            continue
        if not in_sequence:
            raise RuleError(
                f"expect.{key} is about hysteresis between frames: it belongs in a keyframe "
                "of a sequence (frames:)",
                locs[key],
            )
        value = m.at(key)
        if not (isinstance(value, YScalar) and isinstance(value.value, bool)):
            raise RuleError(f"expect.{key} must be true or false", value.loc)
        flags[key] = value.value
    if flags.get("held") and flags.get("switched"):
        raise RuleError(
            "expect: a frame cannot both hold the roles and switch them; keep one of "
            "held: and switched:",
            locs["switched"],
        )
    return (
        Expectation(
            team,
            situation,
            tasks,
            roles,
            dropped,
            idle,
            m.loc,
            locs,
            points=points,
            tolerance=tolerance,
            held=flags.get("held"),
            switched=flags.get("switched"),
            legal=_bool(m.get("legal"), "expect.legal") if "legal" in m else None,
            standing_clear=(
                _bool(m.get("standing_clear"), "expect.standing_clear")
                if "standing_clear" in m
                else None
            ),
        ),
    )


class NotAScenario(RuleError):
    """The file is a rules file (a playbook), given where a scenario belongs."""


def _not_a_playbook(m: YMap, filename: str) -> None:
    """Raises :class:`NotAScenario` when a rules file is given where a scenario belongs."""
    found = [k for k in m.entries if k in PLAYBOOK_ONLY_KEYS]
    if not found or any(k in m for k in ("us", "them", "ball", "frames", "expect")):
        return
    keys = " and ".join(f"{k}:" for k in found[:2])
    raise NotAScenario(
        f"this looks like a rules file (a playbook: it has {keys}), not a scenario; "
        f"give it with --rules: rolecall check --rules {filename} SCENARIO.yaml "
        f"(or rolecall serve --rules {filename})",
        m.key_loc(found[0]),
    )


def _bool(node: YNode | None, what: str) -> bool:
    if isinstance(node, YScalar) and isinstance(node.value, bool):
        return node.value
    got = "nothing" if node is None else node.kind()
    raise RuleError(f"{what} must be true or false, got {got}", None if node is None else node.loc)


def _ball_in_play(m: YMap) -> bool | None:
    return _bool(m.get("ball_in_play"), "ball_in_play") if "ball_in_play" in m else None


def parse_scenario(text: str, *, filename: str = "<scenario>") -> Scenario:
    """Parses a scenario file's text.

    Raises:
        RuleError: With the file, line and column of the first problem.
    """
    root = parse_yaml(text, filename=filename)
    if root is None:
        raise RuleError("the scenario file is empty", Location(filename, 1, 1))
    m = expect_map(root, "a scenario file", root.loc)
    _not_a_playbook(m, filename)
    m.check_keys(SCENARIO_KEYS, what="the scenario")
    world = _parse_world(m, None)
    name = expect_str(m.get("name"), "name", m.loc) if "name" in m else None
    description = (
        expect_str(m.get("description"), "description", m.loc) if "description" in m else None
    )
    rules = rules_loc = None
    if "rules" in m:
        rules = expect_str(m.get("rules"), "rules (the rules file for this scenario)", m.loc)
        rules_loc = m.at("rules").loc
        if not rules.strip():
            raise RuleError("rules: must name a rules file, e.g. rules: ../corner.yaml", rules_loc)
    if "expect" in m and "frames" in m:
        raise RuleError(
            "a sequence checks its keyframes: put expect: inside the frames it is about",
            m.key_loc("expect"),
        )
    expectations = _parse_expect(m.at("expect")) if "expect" in m else ()
    ball_in_play = _ball_in_play(m)
    rate = None
    if "rate" in m:
        rate = expect_number(m.get("rate"), "rate (frames per second)", m.loc)
        if not (math.isfinite(rate) and 0 < rate <= 1000):
            raise RuleError(
                f"rate must be a number of frames per second above 0 (at most 1000), got {rate:g}",
                m.at("rate").loc,
            )
        if "frames" not in m:
            raise RuleError(
                "rate: is for a sequence (the frames per second between its keyframes); "
                "a single world has none",
                m.key_loc("rate"),
            )
    keyframes: list[Keyframe] = []
    key_locs: dict[int, Location] = {}
    if "frames" in m:
        frames = expect_seq(m.get("frames"), "frames", m.loc)
        if not frames.items:
            raise RuleError("frames must list at least one keyframe", frames.loc)
        current = world
        last_t = -math.inf
        for index, fnode in enumerate(frames):
            fm = expect_map(fnode, f"frame {index + 1}", fnode.loc)
            fm.check_keys(FRAME_KEYS, what=f"frame {index + 1}")
            t = float(index)
            if "t" in fm:
                t = expect_number(fm.get("t"), f"frame {index + 1} t (seconds)", fm.loc)
            if t <= last_t:
                raise RuleError(
                    f"frame {index + 1}: t must increase (got {t:g} after {last_t:g})", fm.loc
                )
            last_t = t
            current = _parse_world(fm, current)
            exp = _parse_expect(fm.at("expect"), in_sequence=True) if "expect" in fm else ()
            keyframes.append(Keyframe(t, current, exp, fm.loc, _ball_in_play(fm)))
            if "ball_in_play" in fm:
                key_locs[index] = fm.key_loc("ball_in_play")
        world = keyframes[0].world
        if ball_in_play is not None:
            raise RuleError(
                "a sequence states ball_in_play: in the keyframes it is about",
                m.key_loc("ball_in_play"),
            )
        tracker = BallInPlay()  # a statement that contradicts its command is a load error
        for index, kf in enumerate(keyframes):
            try:
                tracker.update(kf.world, kf.t, ball_in_play=kf.ball_in_play)
            except ValueError as exc:
                raise RuleError(str(exc), key_locs.get(index, kf.loc)) from None
    elif ball_in_play is not None:
        try:
            PlayState.of(world.referee, ball_in_play=ball_in_play)
        except ValueError as exc:
            raise RuleError(str(exc), m.key_loc("ball_in_play")) from None
    return Scenario(
        world,
        expectations,
        tuple(keyframes),
        filename,
        name,
        description,
        rules=rules,
        rules_loc=rules_loc,
        ball_in_play=ball_in_play,
        rate=rate,
    )


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Reads and parses a scenario file (see :func:`parse_scenario`)."""
    return parse_scenario(read_source(path, "scenario"), filename=str(path))


# ---------------------------------------------------------------------------------------------
# Writing


def _num(v: float) -> str:
    r = round(v, 3)
    return "0" if r == 0 else f"{r:g}"


def _vec_text(v: Vec) -> str:
    return f"[{_num(v.x)}, {_num(v.y)}]"


def _team_text(name: str, team: Team, prev: Team | None = None) -> list[str]:
    """``name:`` and its team; with ``prev`` (the keyframe before) nothing is inherited:
    robots gone are written ``id: ~``, and a velocity or availability the robot had before is
    written even when it is back to the default."""
    keeper = "~" if team.keeper_id is None else str(team.keeper_id)
    lines = [f"{name}:", f"  color: {team.color}", f"  keeper: {keeper}", "  robots:"]
    before = {r.id: r for r in prev.all_robots} if prev is not None else {}
    if not team.all_robots and not before:
        lines[-1] = "  robots: {}"
    for r in team.all_robots:
        old = before.pop(r.id, None)
        extra = []
        if r.vel != ZERO or (old is not None and old.vel != ZERO):
            extra.append(f"vel: {_vec_text(r.vel)}")
        if not r.available or (old is not None and not old.available):
            extra.append(f"available: {'true' if r.available else 'false'}")
        if r.orientation is not None:
            extra.append(f"orientation: {_num(r.orientation)}")
        elif old is not None and old.orientation is not None:
            raise ValueError(
                f"{name} robot {r.id} loses its orientation between keyframes: a keyframe "
                "cannot unset it"
            )
        if extra:
            lines.append(f"    {r.id}: {{pos: {_vec_text(r.pos)}, {', '.join(extra)}}}")
        else:
            lines.append(f"    {r.id}: {_vec_text(r.pos)}")
    lines += [f"    {rid}: ~" for rid in sorted(before)]
    return lines


def _field_text(f: FieldGeometry) -> str:
    if f.name in FIELD_PRESETS and FIELD_PRESETS[f.name] == f:
        return f.name
    names = [f.name for f in fields(FieldGeometry) if f.name != "name"]
    return "{" + ", ".join(f"{n}: {_num(getattr(f, n))}" for n in names) + "}"


def dump_scenario(
    world: World,
    *,
    expect: dict[str, Any] | Iterable[dict[str, Any]] | None = None,
    name: str | None = None,
    rules: str | None = None,
    ball_in_play: bool | None = None,
) -> str:
    """The scenario file text for ``world`` (positions rounded to the millimetre).

    Args:
        world: The world to write.
        expect: One expectation (or several) as plain data: ``team``, ``situation``,
            ``tasks`` (role: count), ``roles`` (robot id: role or task key), ``dropped``,
            ``idle``, ``points`` (robot id: [x, y]), ``tolerance`` (metres).
        name: Optional title.
        rules: The rules file the scenario is checked with (``rules:``), written as given:
            relative paths are read relative to the scenario file's folder.
        ball_in_play: Write ``ball_in_play:`` with this value (None: leave it out).
    """
    lines = []
    if name:
        lines.append(f"name: {_quote(name)}")
    if rules:
        lines.append(f"rules: {_quote(rules)}")
    lines += [f"field: {_field_text(world.field)}", f"referee: {world.referee}"]
    lines += _team_text("us", world.us)
    lines += _team_text("them", world.them)
    if world.ball.vel == ZERO:
        lines.append(f"ball: {_vec_text(world.ball.pos)}")
    else:
        lines.append(
            f"ball: {{pos: {_vec_text(world.ball.pos)}, vel: {_vec_text(world.ball.vel)}}}"
        )
    if world.placement is not None:
        lines.append(f"placement: {_vec_text(world.placement)}")
    if ball_in_play is not None:
        lines.append(f"ball_in_play: {'true' if ball_in_play else 'false'}")
    if expect is not None:
        blocks = [expect] if isinstance(expect, dict) else list(expect)
        lines.append("expect:")
        for block in blocks:
            indent = "  " if len(blocks) == 1 else "    "
            body = _expect_lines(block)
            if len(blocks) > 1:
                body[0] = "  - " + body[0]
                body[1:] = [indent + b for b in body[1:]]
                lines += body
            else:
                lines += [indent + b for b in body]
    return "\n".join(lines) + "\n"


def _world_lines(world: World, prev: World | None) -> list[str]:
    """A world's keys (not the field); with ``prev``, as a keyframe that inherits nothing."""
    lines = [f"referee: {world.referee}"]
    lines += _team_text("us", world.us, prev.us if prev is not None else None)
    lines += _team_text("them", world.them, prev.them if prev is not None else None)
    if world.ball.vel == ZERO and (prev is None or prev.ball.vel == ZERO):
        lines.append(f"ball: {_vec_text(world.ball.pos)}")
    else:
        lines.append(
            f"ball: {{pos: {_vec_text(world.ball.pos)}, vel: {_vec_text(world.ball.vel)}}}"
        )
    if world.placement is not None:
        lines.append(f"placement: {_vec_text(world.placement)}")
    elif prev is not None and prev.placement is not None:
        lines.append("placement: ~")
    return lines


def expect_block_lines(expect: dict[str, Any] | Iterable[dict[str, Any]]) -> list[str]:
    """``expect:`` and its block(s), indented under it."""
    blocks = [expect] if isinstance(expect, dict) else list(expect)
    lines = ["expect:"]
    for block in blocks:
        body = _expect_lines(block)
        if len(blocks) > 1:
            lines += ["  - " + body[0]] + ["    " + b for b in body[1:]]
        else:
            lines += ["  " + b for b in body]
    return lines


def dump_sequence(
    keyframes: Sequence[tuple[float, World, str | None]],
    *,
    expect: Mapping[int, dict[str, Any] | Iterable[dict[str, Any]]] | None = None,
    ball_in_play: Mapping[int, bool] | None = None,
    name: str | None = None,
    rules: str | None = None,
    rate: float | None = None,
) -> str:
    """A sequence file (``frames:``): one keyframe per ``(t, world, note)``.

    Every keyframe states the whole world (each robot, the ball, the referee command), and
    nothing is inherited from the keyframe before: robots that left are written ``id: ~``, a
    velocity or availability that changed back is written. Positions are rounded to the
    millimetre, as :func:`dump_scenario` writes them.

    Args:
        keyframes: Times in seconds (increasing), worlds (all on one field) and notes (None:
            no ``note:``).
        expect: ``expect:`` block(s) per keyframe index, as plain data (see
            :func:`dump_scenario`; ``held`` and ``switched`` too).
        ball_in_play: ``ball_in_play:`` per keyframe index, where a keyframe states it
            (elsewhere it is tracked from the keyframes before, see :mod:`.inplay`).
        name: Optional title.
        rules: The rules file the sequence is checked with (``rules:``), as in
            :func:`dump_scenario`.
        rate: The frame rate its expectations were decided at (``rate:``; ``rolecall check``
            replays the file at it), if any.

    Raises:
        ValueError: No keyframes, times that do not increase, worlds on different fields, or a
            robot whose orientation a later keyframe drops (a keyframe cannot unset one).
    """
    if not keyframes:
        raise ValueError("a sequence needs at least one keyframe")
    times = [t for t, _, _ in keyframes]
    if any(not math.isfinite(t) for t in times) or any(
        b <= a for a, b in itertools.pairwise(times)
    ):
        raise ValueError(f"keyframe times must be finite and increase, got {times}")
    geometry = keyframes[0][1].field
    if any(w.field != geometry for _, w, _ in keyframes):
        raise ValueError("every keyframe of a sequence is on the sequence's one field")
    lines = []
    if name:
        lines.append(f"name: {_quote(name)}")
    if rules:
        lines.append(f"rules: {_quote(rules)}")
    if rate is not None:
        lines.append(f"rate: {rate:g}")
    lines += [f"field: {_field_text(geometry)}", "frames:"]
    prev: World | None = None
    for i, (t, world, note) in enumerate(keyframes):
        body = [f"t: {t:.6g}"]
        if note:
            body.append(f"note: {_quote(note)}")
        body += _world_lines(world, prev)
        if ball_in_play is not None and i in ball_in_play:
            body.append(f"ball_in_play: {'true' if ball_in_play[i] else 'false'}")
        block = None if expect is None else expect.get(i)
        if block is not None:
            body += expect_block_lines(block)
        lines += ["  - " + body[0]] + ["    " + b for b in body[1:]]
        prev = world
    return "\n".join(lines) + "\n"


def _quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _expect_lines(block: dict[str, Any]) -> list[str]:
    out = []
    for key in ("team", "situation"):
        if block.get(key) is not None:
            out.append(f"{key}: {block[key]}")
    if block.get("tasks") is not None:
        items = ", ".join(f"{k}: {v}" for k, v in sorted(block["tasks"].items()))
        out.append(f"tasks: {{{items}}}")
    if block.get("roles") is not None:
        items = ", ".join(f"{k}: {_flow_text(v)}" for k, v in sorted(block["roles"].items()))
        out.append(f"roles: {{{items}}}")
    if block.get("dropped") is not None:
        out.append(f"dropped: {int(block['dropped'])}")
    if block.get("idle") is not None:
        out.append(f"idle: [{', '.join(str(i) for i in block['idle'])}]")
    if block.get("points") is not None:
        items = ", ".join(
            f"{k}: {_vec_text(Vec(float(p[0]), float(p[1])))}"
            for k, p in sorted(block["points"].items())
        )
        out.append(f"points: {{{items}}}")
    if block.get("tolerance") is not None:
        out.append(f"tolerance: {float(block['tolerance']):g}")
    for key in SEQUENCE_ONLY_KEYS:
        if block.get(key) is not None:
            out.append(f"{key}: {'true' if block[key] else 'false'}")
    if block.get("legal") is not None:
        out.append(f"legal: {'true' if block['legal'] else 'false'}")
    if block.get("standing_clear") is not None:
        out.append(f"standing_clear: {'true' if block['standing_clear'] else 'false'}")
    return out or ["{}"]


def _flow_text(value: Any) -> str:
    """A role name as is; a task key like ``marker:1`` quoted (a colon ends a YAML key)."""
    text = str(value)
    return text if re.fullmatch(r"[a-z_][a-z0-9_.]*", text) else _quote(text)
