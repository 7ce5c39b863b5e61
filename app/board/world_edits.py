"""World edits: the things a coach can drag, and pure functions that return an edited world.

Nothing here keeps state: :class:`~rolecall.app.board.session.Session` owns the one current world
and
calls these under its lock. Every function returns a new :class:`~rolecall.rules.World`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import Literal

from ...rules import FIELD_PRESETS, REFEREE_COMMANDS, Ball, Robot, Team, Vec, World
from ...rules.testing.sampling import penalty_mark
from ...rules.world import MAX_ROBOT_ID, TEAMS, TeamName
from .formations import Bench, change_field

VIEW_MODES: dict[str, tuple[TeamName, ...]] = {
    "ours": ("us",),
    "theirs": ("them",),
    "both": ("us", "them"),
}
"""Which team's analyzer is drawn (Fig. 3 of the paper shows both)."""

"""Largest robot id the SSL allows."""


@dataclass(frozen=True)
class Entity:
    """Something the coach can drag: the ball, one robot, or the ball-placement target.

    Attributes:
        kind: ``"ball"``, ``"robot"`` or ``"placement"`` (the point a ball placement takes
            the ball to, shown while a ball placement is the referee command).
        team: ``"us"`` or ``"them"`` for robots; None otherwise.
        id: Robot id; None otherwise.
    """

    kind: Literal["ball", "robot", "placement"]
    team: TeamName | None = None
    id: int | None = None

    @staticmethod
    def ball() -> Entity:
        return Entity("ball")

    @staticmethod
    def robot(team: TeamName, robot_id: int) -> Entity:
        return Entity("robot", team, robot_id)

    @staticmethod
    def placement() -> Entity:
        return Entity("placement")

    @property
    def title(self) -> str:
        """How a notice names it: ``the ball``, ``us 3``, ``the placement target``."""
        if self.kind == "placement":
            return "the placement target"
        return "the ball" if self.kind == "ball" else self.label

    @property
    def label(self) -> str:
        if self.kind in ("ball", "placement"):
            return self.kind
        return f"{self.team} {self.id}"

    @staticmethod
    def parse(label: str) -> Entity:
        """Inverse of :attr:`label` (``"ball"``, ``"placement"``, ``"us 3"``, ``"them 0"``)."""
        if label == "ball":
            return Entity.ball()
        if label == "placement":
            return Entity.placement()
        team, _, rid = label.partition(" ")
        if team not in TEAMS or not rid.isdigit():
            raise ValueError(f"not a robot or the ball: {label!r}")
        return Entity.robot("us" if team == "us" else "them", int(rid))


def team_of(world: World, team: TeamName) -> Team:
    return world.us if team == "us" else world.them


def with_team(world: World, team: TeamName, new: Team) -> World:
    return replace(world, us=new) if team == "us" else replace(world, them=new)


def position_of(world: World, entity: Entity) -> Vec | None:
    """Where ``entity`` is in ``world`` (None if that robot or placement target does not exist)."""
    if entity.kind == "ball":
        return world.ball.pos
    if entity.kind == "placement":
        return world.placement
    assert entity.team is not None and entity.id is not None
    robot = team_of(world, entity.team).robot(entity.id)
    return None if robot is None else robot.pos


def finite(p: Vec) -> bool:
    return math.isfinite(p.x) and math.isfinite(p.y)


def clamp_to_field(world: World, p: Vec) -> Vec:
    """``p`` kept inside the playing area plus its boundary (run-off area)."""
    return world.field.clamp(p, margin=world.field.boundary)


def moved(world: World, entity: Entity, pos: Vec) -> World:
    """``world`` with ``entity`` at ``pos`` (clamped to the field; NaN leaves it unchanged)."""
    if not finite(pos):
        return world
    pos = clamp_to_field(world, pos)
    if entity.kind == "ball":
        return replace(world, ball=replace(world.ball, pos=pos))
    if entity.kind == "placement":
        return replace(world, placement=world.field.clamp(pos))
    assert entity.team is not None
    team = team_of(world, entity.team)
    robots = tuple(replace(r, pos=pos) if r.id == entity.id else r for r in team.all_robots)
    return with_team(world, entity.team, replace(team, all_robots=robots))


def sanitized(world: World) -> World:
    """``world`` with every non-finite position or velocity replaced (never NaN to the planner)
    and every position kept on the field with its run-off area (:func:`clamp_to_field`).

    A world that needs none of it (every frame of a log or the live feed) is returned as it is.
    """
    if _clean(world):
        return world

    def fix(v: Vec, fallback: Vec) -> Vec:
        return v if finite(v) else fallback

    def fix_team(team: Team) -> Team:
        robots = []
        for r in team.all_robots:
            o = r.orientation
            if o is not None and not math.isfinite(o):
                o = None
            robots.append(
                replace(
                    r,
                    pos=clamp_to_field(world, fix(r.pos, Vec(0.0, 0.0))),
                    vel=fix(r.vel, Vec(0.0, 0.0)),
                    orientation=o,
                )
            )
        return replace(team, all_robots=tuple(robots))

    ball = Ball(
        clamp_to_field(world, fix(world.ball.pos, Vec(0.0, 0.0))), fix(world.ball.vel, Vec(0, 0))
    )
    return replace(world, us=fix_team(world.us), them=fix_team(world.them), ball=ball)


def _clean(world: World) -> bool:
    """Whether :func:`sanitized` would change nothing: every position finite and inside the
    field with its run-off area (what :func:`clamp_to_field` keeps), every velocity and
    orientation finite (NaN fails every comparison, so it is never clean)."""
    f = world.field
    for team in (world.us, world.them):
        for r in team.all_robots:
            o = r.orientation
            if not (f.contains(r.pos, margin=f.boundary) and finite(r.vel)):
                return False
            if o is not None and not math.isfinite(o):
                return False
    ball = world.ball
    return f.contains(ball.pos, margin=f.boundary) and finite(ball.vel)


def default_world(field_name: str = "division_b") -> World:
    """A neutral formation (tests, and worlds built from scratch)."""
    geometry = FIELD_PRESETS[field_name]
    n = geometry.max_robots
    hl = geometry.half_length

    def formation(sign: float) -> tuple[Robot, ...]:
        robots = [Robot(0, Vec(sign * (hl - 0.3), 0.0))]
        for i in range(1, n):
            row, col = divmod(i - 1, 4)
            x = sign * (hl * 0.55 - row * hl * 0.3)
            y = (col - 1.5) * geometry.width / 5
            robots.append(Robot(i, Vec(x, y)))
        return tuple(robots)

    return World(
        field=geometry,
        referee="stop",
        us=Team("yellow", 0, formation(-1.0)),
        them=Team("blue", 0, formation(1.0)),
        ball=Ball(Vec(0.0, 0.0)),
    )


def free_spot(world: World, team: TeamName) -> Vec:
    """A place on ``team``'s half that no robot occupies, for a robot put on the field."""
    sign = -1.0 if team == "us" else 1.0
    taken = [r.pos for t in (world.us, world.them) for r in t.all_robots]
    hw = world.field.half_width
    for k in range(40):
        x = sign * (0.6 + 0.4 * (k // 8))
        y = -hw * 0.8 + (k % 8) * hw * 1.6 / 7
        p = Vec(x, y)
        if all(p.dist(q) > 0.3 for q in taken):
            return p
    return Vec(sign * 0.6, 0.0)


PLACEMENT_STEP = 1.0
"""A new ball placement's target: this far from the ball (metres)."""


def is_placement(command: str) -> bool:
    return command.startswith("ball_placement")


def default_placement(world: World) -> Vec:
    """Where a ball placement chosen on the board first aims: ``PLACEMENT_STEP`` from the ball
    towards the centre mark (across the halfway line's middle when the ball is that near it),
    on the field: a target apart from the ball, so the corridor between them shows."""
    b = world.ball.pos
    d = b.norm
    if d > PLACEMENT_STEP:
        return world.field.clamp(b * ((d - PLACEMENT_STEP) / d))
    return world.field.clamp(b + Vec(0.0, -PLACEMENT_STEP if b.y >= 0 else PLACEMENT_STEP))


def set_piece_spot(world: World, command: str) -> tuple[str, Vec] | None:
    """The mark a kick-off or penalty under ``command`` puts the ball on, with its name."""
    if command.startswith("prepare_kickoff"):
        return "centre mark", Vec(0.0, 0.0)
    if command.startswith("prepare_penalty"):
        return "penalty mark", penalty_mark(world.field, ours=command.endswith("_us"))
    return None


def with_referee(world: World, command: str) -> World:
    """``world`` under referee ``command`` (``ValueError`` for an unknown one).

    A ball placement gets a target to drag (:func:`default_placement`) unless the world has
    one; any other command has none.
    """
    if command not in REFEREE_COMMANDS:
        raise ValueError(f"unknown referee command {command!r}")
    if is_placement(command):
        placement = world.placement if world.placement is not None else default_placement(world)
    else:
        placement = None
    return replace(world, referee=command, placement=placement)


def with_field(world: World, name: str, bench: Bench) -> tuple[World, dict[str, tuple[Robot, ...]]]:
    """``world`` on the preset field ``name``, keeping the formation's shape, and the new bench.

    Positions scale with the field; robots beyond its maximum go to ``bench`` (the keeper stays
    on) and benched ones come back when there is room again (see :mod:`.formations`).
    """
    w, benched = change_field(world, FIELD_PRESETS[name], bench)
    return sanitized(w), benched


def with_available(world: World, team: TeamName, robot_id: int, available: bool) -> World:
    """``world`` with a robot taken out (yellow card, broken) or put back."""
    t = team_of(world, team)
    robots = tuple(replace(r, available=available) if r.id == robot_id else r for r in t.all_robots)
    return with_team(world, team, replace(t, all_robots=robots))


def with_robot_added(world: World, team: TeamName) -> tuple[World, int | None]:
    """``world`` with a robot of the lowest free id on a free spot, and that id.

    Returns ``(world, None)`` unchanged when the team is full (the field's ``max_robots``).
    """
    t = team_of(world, team)
    if len(t.all_robots) >= world.field.max_robots:
        return world, None
    used = {r.id for r in t.all_robots}
    rid = next(i for i in range(MAX_ROBOT_ID + 1) if i not in used)
    robot = Robot(rid, free_spot(world, team))
    robots = tuple(sorted((*t.all_robots, robot), key=lambda r: r.id))
    return with_team(world, team, replace(t, all_robots=robots)), rid


def without_robot(world: World, team: TeamName, robot_id: int) -> World:
    """``world`` without that robot (unchanged if there is none)."""
    t = team_of(world, team)
    robots = tuple(r for r in t.all_robots if r.id != robot_id)
    return with_team(world, team, replace(t, all_robots=robots))


def robot_ids(world: World, team: TeamName) -> list[int]:
    return [r.id for r in team_of(world, team).all_robots]


def entities(world: World) -> Iterable[Entity]:
    """The ball and every robot of both teams."""
    yield Entity.ball()
    for team in TEAMS:
        for rid in robot_ids(world, team):
            yield Entity.robot(team, rid)


__all__ = [
    "TEAMS",
    "VIEW_MODES",
    "Entity",
    "TeamName",
    "clamp_to_field",
    "default_world",
    "entities",
    "finite",
    "free_spot",
    "moved",
    "position_of",
    "robot_ids",
    "sanitized",
    "team_of",
    "with_available",
    "with_field",
    "with_referee",
    "with_robot_added",
    "with_team",
    "without_robot",
]
