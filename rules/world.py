"""The world model: field geometry, referee command, both teams and the ball.

Positions are in metres with the origin at the centre spot. Our team always defends the goal
at negative x; :meth:`World.mirrored` gives the same situation seen by the other team.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Final, Literal

from .geometry import ZERO, Vec

ROBOT_RADIUS = 0.09
BALL_RADIUS = 0.0215
MAX_ROBOT_ID = 15
"""Largest robot id (SSL-Vision's ids are 0 to 15 per team)."""
MAX_ROBOT_SPEED = 10.0
"""Largest robot speed a world may hold, m/s (SSL robots drive at most 3-5 m/s)."""
MAX_BALL_SPEED = 20.0
"""Largest ball speed a world may hold, m/s (the rules cap kicks at 6.5 m/s)."""

TeamName = Literal["us", "them"]
"""A side an analyzer runs for."""
TEAMS: tuple[TeamName, ...] = ("us", "them")
"""The two sides an analyzer can run for: ``us`` (the world as given) or ``them`` (mirrored)."""
TEAM_COLORS: tuple[str, ...] = ("yellow", "blue")
"""The SSL team colours."""
WORLD_NAMES: tuple[str, ...] = ("ball", "us", "them", "field", "referee", "placement")
"""The names every rule expression can read (see :func:`expression_names`)."""

REFEREE_COMMANDS: tuple[str, ...] = (
    "halt",
    "stop",
    "normal_start",
    "force_start",
    "prepare_kickoff_us",
    "prepare_kickoff_them",
    "prepare_penalty_us",
    "prepare_penalty_them",
    "direct_free_us",
    "direct_free_them",
    "indirect_free_us",
    "indirect_free_them",
    "timeout_us",
    "timeout_them",
    "ball_placement_us",
    "ball_placement_them",
)


def mirror_referee(command: str) -> str:
    """The same referee command seen by the other team (``_us`` and ``_them`` swap)."""
    if command.endswith("_us"):
        return command[: -len("_us")] + "_them"
    if command.endswith("_them"):
        return command[: -len("_them")] + "_us"
    return command


@dataclass(frozen=True)
class FieldGeometry:
    """SSL field dimensions in metres (the rules' names; "defense" as in the SSL rules).

    Attributes:
        name: Preset name or ``custom``.
        length: Playing-area length along x (goal line to goal line).
        width: Playing-area width along y (touch line to touch line).
        defense_depth: Defence-area depth along x from the goal line.
        defense_width: Defence-area width along y.
        goal_width: Distance between the goal posts.
        goal_depth: Depth of the goal behind the goal line.
        boundary: Run-off area beyond the field lines.
        center_radius: Radius of the centre circle.
        max_robots: Robots per team on the field, keeper included.
    """

    EXPR_ATTRS: ClassVar[frozenset[str]] = frozenset(
        {
            "name",
            "length",
            "width",
            "half_length",
            "half_width",
            "defense_depth",
            "defense_width",
            "goal_width",
            "goal_depth",
            "boundary",
            "center_radius",
            "max_robots",
            "robot_radius",
            "ball_radius",
            "center",
            "our_goal",
            "their_goal",
            "our_goal_posts",
            "their_goal_posts",
        }
    )

    name: str = "division_b"
    length: float = 9.0
    width: float = 6.0
    defense_depth: float = 1.0
    defense_width: float = 2.0
    goal_width: float = 1.0
    goal_depth: float = 0.18
    boundary: float = 0.3
    center_radius: float = 0.5
    max_robots: int = 6

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    @property
    def robot_radius(self) -> float:
        return ROBOT_RADIUS

    @property
    def ball_radius(self) -> float:
        return BALL_RADIUS

    @property
    def center(self) -> Vec:
        return ZERO

    @property
    def our_goal(self) -> Vec:
        """Centre of our goal line (we defend negative x)."""
        return Vec(-self.half_length, 0.0)

    @property
    def their_goal(self) -> Vec:
        return Vec(self.half_length, 0.0)

    @property
    def our_goal_posts(self) -> list[Vec]:
        """Our goal posts, the one at negative y first."""
        return [
            Vec(-self.half_length, -self.goal_width / 2),
            Vec(-self.half_length, self.goal_width / 2),
        ]

    @property
    def their_goal_posts(self) -> list[Vec]:
        return [
            Vec(self.half_length, -self.goal_width / 2),
            Vec(self.half_length, self.goal_width / 2),
        ]

    def contains(self, p: Vec, *, margin: float = 0.0) -> bool:
        """Whether ``p`` lies inside the playing area grown by ``margin`` (metres)."""
        return abs(p.x) <= self.half_length + margin and abs(p.y) <= self.half_width + margin

    def clamp(self, p: Vec, *, margin: float = 0.0) -> Vec:
        """``p`` moved to the nearest point inside the playing area grown by ``margin``."""
        hx = self.half_length + margin
        hy = self.half_width + margin
        return Vec(min(max(p.x, -hx), hx), min(max(p.y, -hy), hy))


DIVISION_A = FieldGeometry(
    name="division_a",
    length=12.0,
    width=9.0,
    defense_depth=1.8,
    defense_width=3.6,
    goal_width=1.8,
    goal_depth=0.18,
    max_robots=11,
)
DIVISION_B = FieldGeometry()
FIELD_PRESETS: dict[str, FieldGeometry] = {"division_a": DIVISION_A, "division_b": DIVISION_B}


@dataclass(frozen=True, init=False)
class Robot:
    """One robot.

    Attributes:
        id: Robot id within its team (0-15 in the SSL).
        pos: Position in metres.
        vel: Velocity in m/s.
        available: False when the robot is out (yellow card, broken): it is drawn but gets no task.
        orientation: Heading in radians, if known.
    """

    EXPR_ATTRS: ClassVar[frozenset[str]] = frozenset(
        {"id", "pos", "vel", "available", "orientation"}
    )

    id: int
    pos: Vec
    vel: Vec = ZERO
    available: bool = True
    orientation: float | None = None

    def __init__(
        self,
        id: int,
        pos: Vec,
        vel: Vec = ZERO,
        available: bool = True,
        orientation: float | None = None,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (the generated __init__
        # does it with object.__setattr__; see the note above rules.shapes.Disc): a log's
        # every frame builds its robots, teams, ball and world anew, and the other team's
        # analyzer their mirror images.
        d = self.__dict__
        d["id"] = id
        d["pos"] = pos
        d["vel"] = vel
        d["available"] = available
        d["orientation"] = orientation

    def mirrored(self) -> Robot:
        o = self.orientation
        if o is not None:
            o = math.remainder(o + math.pi, math.tau)
        return Robot(self.id, self.pos.mirrored(), self.vel.mirrored(), self.available, o)


@dataclass(frozen=True, init=False)
class Team:
    """One team.

    Attributes:
        color: ``yellow`` or ``blue``.
        keeper: Id of the goalkeeper, or None.
        all_robots: Every robot of the team, available or not, sorted by id.
    """

    EXPR_ATTRS: ClassVar[frozenset[str]] = frozenset(
        {"color", "keeper_id", "keeper", "robots", "field_players", "all_robots", "count"}
    )

    color: str
    keeper_id: int | None = None
    all_robots: tuple[Robot, ...] = ()
    _available: tuple[Robot, ...] = field(init=False, repr=False, compare=False)

    def __init__(
        self, color: str, keeper_id: int | None = None, all_robots: tuple[Robot, ...] = ()
    ) -> None:
        d = self.__dict__  # frozen: set once, here (see Robot.__init__)
        d["color"] = color
        d["keeper_id"] = keeper_id
        d["all_robots"] = all_robots
        d["_available"] = tuple(r for r in all_robots if r.available)

    @property
    def robots(self) -> list[Robot]:
        """Available robots (the keeper included), sorted by id."""
        return list(self._available)

    @property
    def field_players(self) -> list[Robot]:
        """Available robots other than the keeper."""
        return [r for r in self._available if r.id != self.keeper_id]

    @property
    def keeper(self) -> Robot | None:
        """The keeper if it is on the field and available."""
        for r in self._available:
            if r.id == self.keeper_id:
                return r
        return None

    @property
    def count(self) -> int:
        return len(self._available)

    def robot(self, robot_id: int) -> Robot | None:
        """The robot with this id, available or not."""
        for r in self.all_robots:
            if r.id == robot_id:
                return r
        return None

    def mirrored(self) -> Team:
        return Team(self.color, self.keeper_id, tuple(r.mirrored() for r in self.all_robots))


@dataclass(frozen=True, init=False)
class Ball:
    """The ball. ``pos`` in metres, ``vel`` in m/s."""

    EXPR_ATTRS: ClassVar[frozenset[str]] = frozenset({"pos", "vel"})

    pos: Vec = ZERO
    vel: Vec = ZERO

    def __init__(self, pos: Vec = ZERO, vel: Vec = ZERO) -> None:
        d = self.__dict__  # frozen: set once, here (see Robot.__init__)
        d["pos"] = pos
        d["vel"] = vel

    def mirrored(self) -> Ball:
        return Ball(self.pos.mirrored(), self.vel.mirrored())


_NO_US: Final = Team("yellow")
_NO_THEM: Final = Team("blue")
_NO_BALL: Final = Ball()


@dataclass(frozen=True, init=False)
class World:
    """Everything the analyzer sees in one frame, from our team's point of view.

    Attributes:
        field: Field geometry.
        referee: Referee command, one of :data:`REFEREE_COMMANDS`, from our point of view.
        us: Our team (defends negative x).
        them: The opponents.
        ball: The ball.
        placement: Designated ball-placement point, if the referee gave one.
    """

    field: FieldGeometry = DIVISION_B
    referee: str = "normal_start"
    us: Team = Team("yellow")
    them: Team = Team("blue")
    ball: Ball = Ball()
    placement: Vec | None = None

    def __init__(
        self,
        field: FieldGeometry = DIVISION_B,
        referee: str = "normal_start",
        us: Team = _NO_US,
        them: Team = _NO_THEM,
        ball: Ball = _NO_BALL,
        placement: Vec | None = None,
    ) -> None:
        d = self.__dict__  # frozen: set once, here (see Robot.__init__)
        d["field"] = field
        d["referee"] = referee
        d["us"] = us
        d["them"] = them
        d["ball"] = ball
        d["placement"] = placement

    def mirrored(self) -> World:
        """The same situation seen by the other team, so that it defends negative x."""
        return World(
            field=self.field,
            referee=mirror_referee(self.referee),
            us=self.them.mirrored(),
            them=self.us.mirrored(),
            ball=self.ball.mirrored(),
            placement=None if self.placement is None else self.placement.mirrored(),
        )

    def expression_names(self) -> dict[str, Any]:
        """The values of :data:`WORLD_NAMES` in this world, as rule expressions see them."""
        return {
            "ball": self.ball,
            "us": self.us,
            "them": self.them,
            "field": self.field,
            "referee": self.referee,
            "placement": self.placement,
        }

    def for_team(self, team: str) -> World:
        """This world seen by ``team`` (``"us"`` or ``"them"``)."""
        if team == "us":
            return self
        if team == "them":
            return self.mirrored()
        raise ValueError(f"team must be one of {', '.join(TEAMS)}, not {team!r}")


EXPOSED_TYPES: tuple[type, ...] = (FieldGeometry, Robot, Team, Ball)
"""World types whose ``EXPR_ATTRS`` rule expressions may read (plus :class:`Vec`'s x and y)."""
