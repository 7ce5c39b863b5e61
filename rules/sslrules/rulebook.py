"""The SSL rules that decide where our robots may stand, as zones, checks and legal points.

Pure and headless. For a world (from our point of view: we defend negative x) and the play
state (which referee command's rules hold, see :mod:`rules.sslrules.inplay`), :func:`zones` lists
the
regions our robots' centres must keep out of, and :func:`check` tests a set of target points
against them. Distances are measured from the robot's edge as the rules do: a robot is a disc
of radius 0.09 m, so "0.5 m from the ball" forbids robot centres within 0.59 m of it.

Each :class:`Zone` names its rule, which robots it binds (``keeper``, ``kicker`` - the one
robot a set piece lets approach the ball, the target nearest it - or other ``field`` players),
the region forbidden to robot centres (``shape``) and the rule's own region as the rulebook
draws it (``area``, e.g. the 0.5 m circle itself). Shapes come from :mod:`rules.shapes`
(signed distances, outlines to draw, the exact nearest legal point).

The rules, by command, until the ball is in play (``../shared/SSL-RULES.md``):

========================  ============================================================
halt                      nobody moves (``halt``)
stop, their free kick     ``ball_distance`` 0.5 m, ``their_defense_area`` 0.2 m
our free kick             ``their_defense_area`` 0.2 m
kick-off (either)         ``kickoff_half``, ``centre_circle`` (our kicker may be inside
                          the circle at our kick-off), ``ball_distance`` at theirs,
                          ``ball_contact`` before our normal start
penalty (either)          ``penalty_line`` 1 m behind the ball; ``keeper_on_line`` at
                          theirs; our kicker may approach (``ball_contact`` before start)
their ball placement      ``placement_corridor`` 0.5 m from the ball-to-spot segment
our ball placement        the placer (nearest the ball) may enter our defence area
always (not at timeout)   ``our_defense_area`` for field players, ``field_margin``, and
                          ``goal`` (not a rule: the goals' frames are in the way; our
                          keeper may stand in our goal mouth)
========================  ============================================================

Targets closer than two robot radii (``robot_overlap``) are also reported, and targets closer
than :data:`OPPONENT_DISTANCE` to an opponent robot are reported apart (``opponent_clear``: not a
rule, but the robot would have to push the opponent; :func:`blocked`). :func:`standing` lists
the robots that stand in a zone now (they must leave). Not checked here:
speeds (1.5 m/s at stop), touching the ball partly inside their defence area, the
opponents' obligations.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from ..errors import PointSource
from ..geometry import Vec
from ..shapes import (
    Both,
    Box,
    Capsule,
    Disc,
    HalfPlane,
    Outline,
    Outside,
    Preference,
    Shape,
    defense_area,
    nearest_outside,
    place,
    screen,
)
from ..world import BALL_RADIUS, ROBOT_RADIUS, FieldGeometry, World
from .inplay import PlayState

BALL_CLEARANCE = 0.5
"""Metres from the ball at stop and the opponents' free kick and kick-off."""
THEIR_AREA_CLEARANCE = 0.2
"""Metres from the opponents' defence area at stop and free kicks."""
PENALTY_BEHIND = 1.0
"""Metres behind the ball at a penalty, along x."""
PLACEMENT_CLEARANCE = 0.5
"""Metres from the segment between the ball and the placement point."""
HALT_TOLERANCE = 0.01
"""At halt a target may differ from the robot's place by this much (metres)."""
SPACING = 2 * ROBOT_RADIUS
"""Least distance between two of our targets (centre to centre): two robot radii."""
LEGAL_MARGIN = 0.001
"""Room (metres) a moved point keeps beyond the boundary it was moved to."""
OPPONENT_CLEARANCE = 0.02
"""Room (metres) a target keeps beyond two robot radii from an opponent robot's centre: about
what vision noise and a robot's braking add, so a robot sent there does not touch the opponent
(pushing is sanctioned; a path planner would stop short somewhere the coach never chose)."""
OPPONENT_DISTANCE = SPACING + OPPONENT_CLEARANCE
"""Least distance from a target to an opponent robot's centre (0.20 m)."""
BALL_NEAR = 1.0
"""A moved point may leave the field of play (stand partly outside the lines) only within this
distance (metres) of the ball, or where the coach's point already did."""

KEEPER, KICKER, FIELD = "keeper", "kicker", "field"
ALL = frozenset({KEEPER, KICKER, FIELD})
PLAYERS = frozenset({KICKER, FIELD})


@dataclass(frozen=True)
class Rule:
    """One rule of the rulebook.

    Attributes:
        name: Identifier used in violations, tables and scenario files (e.g. ``ball_distance``).
        title: A few words (``0.5 m from the ball``).
        text: What the rulebook says, in one sentence.
    """

    name: str
    title: str
    text: str


RULES: dict[str, Rule] = {
    r.name: r
    for r in (
        Rule("halt", "nobody moves", "At halt no robot may move."),
        Rule(
            "ball_distance",
            "0.5 m from the ball",
            "At stop and the opponents' free kick and kick-off, every robot keeps 0.5 m from "
            "the ball.",
        ),
        Rule(
            "their_defense_area",
            "0.2 m from their defence area",
            "At stop and free kicks, every robot keeps 0.2 m from the opponents' defence area.",
        ),
        Rule(
            "our_defense_area",
            "outside our defence area",
            "Field players stay fully outside their own defence area; only the keeper may be "
            "in it.",
        ),
        Rule(
            "goal",
            "not inside a goal",
            "A robot cannot stand inside a goal, behind the goal line between the posts (not a "
            "rule of the rulebook: the goal's frame is in the way).",
        ),
        Rule(
            "field_margin",
            "inside the field margin",
            "Robots stay inside the field margin beyond the lines.",
        ),
        Rule(
            "kickoff_half",
            "in our own half",
            "At a kick-off every robot stays in its own half (the attacking kicker may be in "
            "the centre circle).",
        ),
        Rule(
            "centre_circle",
            "outside the centre circle",
            "At a kick-off every robot stays outside the centre circle, except the attacking "
            "team's kicker.",
        ),
        Rule(
            "ball_contact",
            "not touching the ball",
            "Before the kick-off or penalty is started nobody touches the ball.",
        ),
        Rule(
            "penalty_line",
            "1 m behind the ball",
            "At a penalty every robot but the kicker and the defending keeper stays 1 m behind "
            "the ball (away from the goal shot at).",
        ),
        Rule(
            "keeper_on_line",
            "keeper on the goal line",
            "At the opponents' penalty our keeper touches our goal line between the posts.",
        ),
        Rule(
            "placement_corridor",
            "0.5 m from the placement corridor",
            "At the opponents' ball placement every robot keeps 0.5 m from the segment between "
            "the ball and the placement point.",
        ),
        Rule(
            "opponent_clear",
            "clear of opponents",
            "A target keeps two robot radii and 0.02 m from every opponent robot's centre (not a "
            "rule of the rulebook: a robot sent closer would have to push the opponent, which the "
            "rules sanction).",
        ),
        Rule(
            "robot_overlap",
            "two robot radii apart",
            "Two robots cannot stand closer than two robot radii (0.18 m): targets that close "
            "overlap.",
        ),
    )
}


@dataclass(frozen=True, init=False)
class Zone:
    """A region some of our robots' centres must keep out of, and the rule behind it.

    Attributes:
        rule: The rule's name (a key of :data:`RULES`).
        shape: The region forbidden to robot centres (the rule's region grown by the robot's
            radius, since the rules measure from the robot's edge).
        area: The rule's own region as the rulebook draws it (the 0.5 m circle, the defence
            area, the field with its margin, ...), for the board.
        who: The robots it binds: ``keeper``, ``kicker`` and/or ``field``.
        robot: Only this robot (halt: each robot's own place), or None for every robot in
            ``who``.
    """

    rule: str
    shape: Shape
    area: Shape
    who: frozenset[str] = ALL
    robot: int | None = None

    def __init__(
        self,
        rule: str,
        shape: Shape,
        area: Shape,
        who: frozenset[str] = ALL,
        robot: int | None = None,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["rule"] = rule
        d["shape"] = shape
        d["area"] = area
        d["who"] = who
        d["robot"] = robot

    def contains(self, p: Vec) -> bool:
        """Whether a robot centred at ``p`` breaks this zone's rule."""
        return self.shape.contains(p)

    def distance(self, p: Vec) -> float:
        """Signed distance from ``p`` to the zone's boundary: negative inside (how far the
        robot's centre must move at least), positive outside (room to spare)."""
        return self.shape.distance(p[0], p[1])

    def nearest_legal_point(self, p: Vec, *, margin: float = 0.0) -> Vec:
        """The point nearest ``p`` outside this zone (``p`` itself if it is outside)."""
        return nearest_outside(p, [self.shape], margin=margin)[0]

    def outline(self, world: World, *, centres: bool = False, segments: int = 48) -> Outline:
        """A polygon to draw: the rule's region (``area``), or with ``centres`` the region
        forbidden to robot centres; unbounded regions are clipped to the field's boundary."""
        f = world.field
        shape = self.shape if centres else self.area
        return shape.outline(
            f.half_length + f.boundary, f.half_width + f.boundary, segments=segments
        )

    def mirrored(self) -> Zone:
        """The zone seen by the other team (half a turn about the centre spot)."""
        return Zone(self.rule, self.shape.mirrored(), self.area.mirrored(), self.who, self.robot)

    def applies(self, category: str, robot: int | None) -> bool:
        """Whether the zone binds a robot of this category (and id)."""
        return category in self.who and (self.robot is None or robot == self.robot)

    def describe(self) -> dict[str, Any]:
        """JSON-ready: rule, who, robot, shape and area."""
        return {
            "rule": self.rule,
            "who": sorted(self.who),
            "robot": self.robot,
            "shape": self.shape.describe(),
            "area": self.area.describe(),
        }


@dataclass(frozen=True, init=False)
class Target:
    """A point one of our robots is sent to (or holds), as :func:`check` reads it.

    Attributes:
        point: Where the robot's centre goes.
        robot: The robot's id, or None when no robot has been chosen yet.
        key: The task key (``marker:3``, ``keeper``, or the idle role for a robot without a
            task), or None.
        keeper: Whether the robot is our keeper.
    """

    point: Vec
    robot: int | None = None
    key: str | None = None
    keeper: bool = False

    def __init__(
        self,
        point: Vec,
        robot: int | None = None,
        key: str | None = None,
        keeper: bool = False,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["point"] = point
        d["robot"] = robot
        d["key"] = key
        d["keeper"] = keeper


@dataclass(frozen=True, init=False)
class Violation:
    """One target that breaks one rule.

    Attributes:
        rule: The rule's name (a key of :data:`RULES`).
        robot: The robot, or None when the target has no robot yet.
        key: The task key, or None.
        point: The target point.
        distance: How far into the forbidden region the robot's centre is, in metres (the least
            move that clears this rule; for ``robot_overlap`` how much closer than 0.18 m).
        message: One line for a coach, e.g. ``marker:3 (robot 4) is 0.07 m from the ball;
            stop needs 0.5 m``.
        other: For ``robot_overlap``, the key of the target it overlaps.
        at: Where in the playbook the task's point comes from (None for a robot without a
            task, or a target made outside a playbook).
    """

    rule: str
    robot: int | None
    key: str | None
    point: Vec
    distance: float
    message: str
    other: str | None = None
    at: PointSource | None = field(default=None, compare=False)

    def __init__(
        self,
        rule: str,
        robot: int | None,
        key: str | None,
        point: Vec,
        distance: float,
        message: str,
        other: str | None = None,
        at: PointSource | None = None,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["at"] = at
        d["rule"] = rule
        d["robot"] = robot
        d["key"] = key
        d["point"] = point
        d["distance"] = distance
        d["message"] = message
        d["other"] = other

    @property
    def text(self) -> str:
        """The message and, for a task's point, where to fix it in the playbook:
        ``marker:3 (robot 4) is 0.07 m from the ball; stop needs 0.5 m (at: rules.yaml:31:13)``."""
        return self.message if self.at is None else f"{self.message} (at: {self.at})"

    def describe(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "rule": self.rule,
            "robot": self.robot,
            "key": self.key,
            "point": [round(self.point.x, 4), round(self.point.y, 4)],
            "distance": round(self.distance, 4),
            "message": self.message,
            "at": None if self.at is None else self.at.describe(),
        }


def zones(world: World, play: PlayState | None = None) -> list[Zone]:
    """The zones that bind our robots in ``world`` (seen from our side).

    Args:
        world: The world; ``world.referee`` is the command when ``play`` is None.
        play: Which command's rules hold (default: :meth:`PlayState.of` the world's command).

    Returns:
        The zones, rule by rule (see the module docstring for the table).
    """
    if play is None:
        play = PlayState.of(world.referee)
    r = ROBOT_RADIUS
    rules = play.rules_for
    if rules in ("timeout_us", "timeout_them"):
        return []
    if rules == "halt":
        out: list[Zone] = []
        for robot in world.us.robots:
            keep = Outside(Disc(robot.pos.x, robot.pos.y, HALT_TOLERANCE))
            out.append(Zone("halt", keep, keep, ALL, robot.id))
        return out
    ball = world.ball.pos
    out = []
    if rules in ("stop", "direct_free_them", "indirect_free_them", "prepare_kickoff_them"):
        out.append(
            Zone(
                "ball_distance",
                Disc(ball.x, ball.y, BALL_CLEARANCE + r),
                Disc(ball.x, ball.y, BALL_CLEARANCE),
            )
        )
    if rules in ("prepare_kickoff_us", "prepare_penalty_us") and not play.started:
        out.append(
            Zone(
                "ball_contact",
                Disc(ball.x, ball.y, BALL_RADIUS + r),
                Disc(ball.x, ball.y, BALL_RADIUS),
                ALL if rules == "prepare_kickoff_us" else frozenset({KICKER}),
            )
        )
    if rules == "prepare_penalty_them":  # forbidden: x < ball.x + 1 m + r
        out.append(
            Zone(
                "penalty_line",
                HalfPlane(-1.0, 0.0, -(ball.x + PENALTY_BEHIND + r)),
                HalfPlane(-1.0, 0.0, -(ball.x + PENALTY_BEHIND)),
                PLAYERS,
            )
        )
    elif rules == "prepare_penalty_us":  # forbidden: x > ball.x - 1 m - r
        out.append(
            Zone(
                "penalty_line",
                HalfPlane(1.0, 0.0, ball.x - PENALTY_BEHIND - r),
                HalfPlane(1.0, 0.0, ball.x - PENALTY_BEHIND),
                frozenset({KEEPER, FIELD}),
            )
        )
    elif rules == "ball_placement_them":
        spot = world.placement if world.placement is not None else ball
        out.append(
            Zone(
                "placement_corridor",
                Capsule(ball.x, ball.y, spot.x, spot.y, PLACEMENT_CLEARANCE + r),
                Capsule(ball.x, ball.y, spot.x, spot.y, PLACEMENT_CLEARANCE),
            )
        )
    return out + list(_fixed_zones(world.field, rules))


@lru_cache(maxsize=256)
def _fixed_zones(f: FieldGeometry, rules: str | None) -> tuple[Zone, ...]:
    """The zones that depend on the field and the command only (not on the ball)."""
    r = ROBOT_RADIUS
    hl, hw, b = f.half_length, f.half_width, f.boundary
    out: list[Zone] = []
    if rules in (
        "stop",
        "direct_free_them",
        "indirect_free_them",
        "direct_free_us",
        "indirect_free_us",
    ):
        out.append(
            Zone(
                "their_defense_area",
                defense_area(f, 1, THEIR_AREA_CLEARANCE + r),
                defense_area(f, 1, THEIR_AREA_CLEARANCE),
            )
        )
    if rules in ("prepare_kickoff_them", "prepare_kickoff_us"):
        half = HalfPlane(1.0, 0.0, -r)
        half_area = HalfPlane(1.0, 0.0, 0.0)
        circle = Disc(0.0, 0.0, f.center_radius + r)
        circle_area = Disc(0.0, 0.0, f.center_radius)
        if rules == "prepare_kickoff_them":
            out += [
                Zone("kickoff_half", half, half_area),
                Zone("centre_circle", circle, circle_area),
            ]
        else:
            others = frozenset({KEEPER, FIELD})
            inside = Outside(Disc(0.0, 0.0, f.center_radius))
            out += [
                Zone("kickoff_half", half, half_area, others),
                Zone("kickoff_half", Both(half, inside), half_area, frozenset({KICKER})),
                Zone("centre_circle", circle, circle_area, others),
            ]
    if rules == "prepare_penalty_them":
        g = f.goal_width / 2
        out.append(
            Zone(
                "keeper_on_line",
                Outside(Capsule(-hl, -g, -hl, g, r)),
                Outside(Capsule(-hl, -g, -hl, g, 0.0)),
                frozenset({KEEPER}),
            )
        )
    # always (the placer may enter our defence area while placing the ball)
    out.append(
        Zone(
            "our_defense_area",
            defense_area(f, -1, r),
            defense_area(f, -1, 0.0),
            frozenset({FIELD}) if rules == "ball_placement_us" else PLAYERS,
        )
    )
    g, gd = f.goal_width / 2, f.goal_depth
    for sign in (-1.0, 1.0):  # the goals: the keeper may stand in our goal mouth
        x0, x1 = (-hl - gd, -hl) if sign < 0 else (hl, hl + gd)
        out.append(
            Zone(
                "goal",
                Box(x0, x1, -g, g, r),
                Box(x0, x1, -g, g),
                PLAYERS if sign < 0 else ALL,
            )
        )
    out.append(
        Zone(
            "field_margin",
            Outside(Box(-(hl + b) + r, hl + b - r, -(hw + b) + r, hw + b - r)),
            Outside(Box(-(hl + b), hl + b, -(hw + b), hw + b)),
        )
    )
    return tuple(out)


def no_rules(play: PlayState) -> bool:
    """Whether no position rule holds at all (a timeout: robots may be handled anywhere)."""
    return play.rules_for in ("timeout_us", "timeout_them")


def has_kicker(play: PlayState) -> bool:
    """Whether the rules of ``play`` let one of our robots (the one nearest the ball) approach
    it: our kick-off, our penalty, our ball placement."""
    return play.rules_for in ("prepare_kickoff_us", "prepare_penalty_us", "ball_placement_us")


def categories(world: World, targets: Sequence[Target], play: PlayState | None = None) -> list[str]:
    """Each target's category: ``keeper``, ``kicker`` (the non-keeper target nearest the ball,
    when the command has one) or ``field``."""
    if play is None:
        play = PlayState.of(world.referee)
    cats = [KEEPER if t.keeper else FIELD for t in targets]
    if has_kicker(play):
        ball = world.ball.pos
        best = None
        for i, t in enumerate(targets):
            if not t.keeper:
                d = t.point.dist(ball)
                if best is None or d < best[0]:
                    best = (d, i)
        if best is not None:
            cats[best[1]] = KICKER
    return cats


_WHAT = {
    "halt": "moves at halt",
    "ball_distance": "is {edge:.2f} m from the ball; {cmd} needs 0.5 m",
    "their_defense_area": "is {edge:.2f} m from their defence area; {cmd} needs 0.2 m",
    "our_defense_area": "is inside our defence area (a field player must stay fully outside)",
    "field_margin": "is beyond the field margin",
    "goal": "is inside a goal",
    "kickoff_half": "is not in our half at the kick-off",
    "centre_circle": "is inside the centre circle at the kick-off",
    "ball_contact": "touches the ball before the kick",
    "penalty_line": "is not 1 m behind the ball at the penalty",
    "keeper_on_line": "is not on the goal line between the posts at their penalty",
    "placement_corridor": "is {edge:.2f} m from the ball-placement corridor; it needs 0.5 m",
}


_SPOKEN = {
    "direct_free_them": "their free kick",
    "indirect_free_them": "their free kick",
    "direct_free_us": "our free kick",
    "indirect_free_us": "our free kick",
    "prepare_kickoff_them": "their kick-off",
    "prepare_kickoff_us": "our kick-off",
    "prepare_penalty_them": "their penalty",
    "prepare_penalty_us": "our penalty",
    "ball_placement_them": "their ball placement",
    "ball_placement_us": "our ball placement",
}


def spoken(command: str) -> str:
    """A referee command in a coach's words (``their free kick``, ``stop``, ...)."""
    return _SPOKEN.get(command, command.replace("_", " "))


def _who(t: Target) -> str:
    if t.key is not None and t.robot is not None:
        return f"{t.key} (robot {t.robot})"
    if t.key is not None:
        return t.key
    return f"robot {t.robot}" if t.robot is not None else "a target"


def _message(zone: Zone, t: Target, depth: float, play: PlayState) -> str:
    edge = 0.0
    if zone.rule == "ball_distance":
        edge = max(BALL_CLEARANCE - depth, 0.0)
    elif zone.rule == "their_defense_area":
        edge = max(THEIR_AREA_CLEARANCE - depth, 0.0)
    elif zone.rule == "placement_corridor":
        edge = max(PLACEMENT_CLEARANCE - depth, 0.0)
    cmd = spoken(play.rules_for or play.command)
    what = _WHAT[zone.rule].format(edge=edge, cmd=cmd)
    way = "out" if zone.rule == "field_margin" else "in"  # its forbidden region is outside
    return f"{_who(t)} {what} ({depth:.2f} m too far {way}) [{zone.rule}]"


_STANDS = {
    "ball_distance": ("inside the 0.5 m circle around the ball", "it must leave"),
    "their_defense_area": ("inside the 0.2 m band around their defence area", "it must leave"),
    "our_defense_area": ("inside our defence area", "it must leave"),
    "field_margin": ("beyond the field margin", "it must come back"),
    "goal": ("inside a goal", "it must leave"),
    "kickoff_half": ("in the other half", "it must go back"),
    "centre_circle": ("inside the centre circle", "it must leave"),
    "ball_contact": ("against the ball", "it must back off"),
    "penalty_line": ("in front of the line 1 m behind the ball", "it must go back"),
    "keeper_on_line": ("off the goal line", "it must go to its line"),
    "placement_corridor": ("inside the 0.5 m ball-placement corridor", "it must leave"),
}


def standing(
    world: World,
    robots: Sequence[tuple[int, Vec, bool]],
    play: PlayState,
    zone_list: Sequence[Zone],
) -> list[Violation]:
    """The robots that stand in a zone now: the command forbids where they are, so they must
    leave (their targets are judged apart, by :func:`check`).

    Args:
        world: The world, in the zones' frame (the ball decides who is the kicker).
        robots: ``(id, centre, keeper)`` of every robot of the team the zones bind.
        play: Whose rules hold, seen by that team.
        zone_list: The zones (from :func:`zones`, in the same frame).

    Returns:
        One :class:`Violation` per robot and rule (``key`` None), e.g. ``robot 5 stands 0.21 m
        inside the 0.5 m circle around the ball; it must leave [ball_distance]``.
    """
    zs = [z for z in zone_list if z.robot is None and z.rule in _STANDS]
    if not zs or not robots:
        return []
    targets = [Target(p, rid, None, keeper) for rid, p, keeper in robots]
    cats = categories(world, targets, play)
    out: list[Violation] = []
    inside = [screen(z.shape) for z in zs]  # a box test first: most robots are far from most zones
    for t, cat in zip(targets, cats, strict=True):
        x, y = float(t.point[0]), float(t.point[1])
        for z, within in zip(zs, inside, strict=True):
            if cat in z.who and within(x, y):
                depth = -z.shape.distance(x, y)
                where, must = _STANDS[z.rule]
                out.append(
                    Violation(
                        z.rule,
                        t.robot,
                        None,
                        t.point,
                        depth,
                        f"robot {t.robot} stands {depth:.2f} m {where}; {must} [{z.rule}]",
                    )
                )
    return out


def check(
    world: World,
    targets: Iterable[Target],
    play: PlayState | None = None,
    *,
    zone_list: Sequence[Zone] | None = None,
    spacing: bool = True,
) -> list[Violation]:
    """Every rule a set of targets breaks.

    Args:
        world: The world (seen from our side).
        targets: The points our robots are sent to, in priority order (the keeper first): an
            overlap is reported on the later target of the two.
        play: Which command's rules hold (default: the world's command alone).
        zone_list: The zones, if already computed by :func:`zones`.
        spacing: Also report targets closer than two robot radii (not at a timeout, when no
            position rule holds).

    Returns:
        The violations, target by target.
    """
    if play is None:
        play = PlayState.of(world.referee)
    ts = list(targets)
    if not ts:
        return []
    zs = zones(world, play) if zone_list is None else zone_list
    cats = categories(world, ts, play)
    tests = [(z, screen(z.shape)) for z in zs]
    out: list[Violation] = []
    for t, cat in zip(ts, cats, strict=True):
        x, y = float(t.point[0]), float(t.point[1])
        for z, inside in tests:
            if inside(x, y) and z.applies(cat, t.robot):
                depth = -z.shape.distance(x, y)
                out.append(
                    Violation(z.rule, t.robot, t.key, t.point, depth, _message(z, t, depth, play))
                )
    if spacing and not no_rules(play):
        limit = SPACING - 1e-9
        for j, b in enumerate(ts):
            bx, by = b.point
            for a in ts[:j]:
                gap = math.hypot(a.point[0] - bx, a.point[1] - by)
                if gap < limit:
                    out.append(
                        Violation(
                            "robot_overlap",
                            b.robot,
                            b.key,
                            b.point,
                            SPACING - gap,
                            f"{_who(b)} is {gap:.2f} m from {_who(a)}; robots need "
                            f"{SPACING:.2f} m [robot_overlap]",
                            a.key,
                        )
                    )
    return out


def place_targets(
    points: Sequence[Vec],
    categories: Sequence[str],
    zone_list: Sequence[Zone],
    *,
    fixed: Sequence[Vec] = (),
    margin: float = LEGAL_MARGIN,
    spacing: bool = True,
    opponents: Sequence[Vec] = (),
    field: FieldGeometry | None = None,
    ball: Vec | None = None,
    soft_opponents: bool = False,
) -> list[tuple[Vec, tuple[str, ...], bool, bool]]:
    """Legal points for many targets at once, in priority order, kept :data:`SPACING` apart.

    Robot-specific zones (halt) are left out: use :func:`legal_point` with the robot's id.

    Args:
        points: The coach's points, in priority order.
        categories: Each point's category (``keeper``, ``kicker``, ``field``).
        zone_list: The zones (from :func:`zones`).
        fixed: Points already taken, which every point keeps :data:`SPACING` from.
        margin: Room kept beyond a boundary a point is moved to.
        spacing: Keep the points :data:`SPACING` apart (False: only the zones).
        opponents: The opponent robots' centres: every point keeps :data:`OPPONENT_DISTANCE`
            from each (a point closer moves, for ``opponent_clear``).
        field: The field: with it a moved field player prefers the field of play
            (:func:`field_preference`, around ``ball``).
        ball: The ball's position (with ``field``).
        soft_opponents: Keep a point clear of the opponents only when it moves for another
            reason (holding spots: a robot's own place stays where it is).

    Returns:
        Per point ``(point, rules, found, left)``: ``point``, ``rules`` and ``found`` as
        :func:`legal_point` gives them; ``left`` is True when the point moved and no legal
        point was found in the field of play (it stands partly outside the lines, or behind
        our goal line).
    """
    zs = [z for z in zone_list if z.robot is None]
    rows: dict[frozenset[str], list[bool]] = {}  # zones binding the same robots share a row
    applies = []
    for z in zs:
        row = rows.get(z.who)
        if row is None:
            row = rows[z.who] = [c in z.who for c in categories]
        applies.append(row)
    prefer = None
    walls: tuple[Shape, ...] = ()
    if soft_opponents:
        walls = tuple(Disc(float(q[0]), float(q[1]), OPPONENT_DISTANCE) for q in opponents)
        opponents = ()
    if (field is not None and ball is not None) or walls:

        def prefer(i: int) -> Preference | None:
            pref = None
            if field is not None and ball is not None:
                pref = field_preference(field, ball, points[i], categories[i])
            if not walls:
                return pref
            return ((), walls) if pref is None else (pref[0], pref[1] + walls)

    placed = place(
        points,
        [z.shape for z in zs],
        gap=SPACING if spacing else 0.0,
        applies=applies,
        fixed=fixed,
        margin=margin,
        obstacles=[(float(q[0]), float(q[1])) for q in opponents],
        clear=OPPONENT_DISTANCE if opponents else 0.0,
        prefer=prefer,
    )
    out = []
    for pl in placed:
        rules: list[str] = []
        for k in pl.broken:
            if zs[k].rule not in rules:
                rules.append(zs[k].rule)
        if pl.overlap:
            rules.append("robot_overlap")
        if pl.blocked:
            rules.append("opponent_clear")
        out.append((pl.point, tuple(rules), pl.found, pl.left))
    return out


def field_preference(f: FieldGeometry, ball: Vec, p: Vec, category: str) -> Preference | None:
    """Where a moved point of a robot of ``category`` should go (for :func:`place`).

    Preferred: the field of play, the robot wholly inside the lines, except within
    :data:`BALL_NEAR` of the ball (where the ball is a robot may step out) and, on a side where
    the coach's point ``p`` already stands partly outside, no farther out than ``p``. Required
    of a field player whose point is not behind our goal line: no farther toward it than that
    (the robot wholly in front of the line, or as far as ``p``). None for the keeper (its goal
    line and goal mouth are its place).
    """
    if category == KEEPER:
        return None
    r = ROBOT_RADIUS
    hl, hw = f.half_length, f.half_width
    x, y = float(p[0]), float(p[1])
    # The lines moved in by a robot radius, and out to the coach's point where it is beyond.
    box = Box(min(-hl + r, x), max(hl - r, x), min(-hw + r, y), max(hw - r, y))
    lines = Both(Outside(box), Outside(Disc(ball[0], ball[1], BALL_NEAR)))
    required: tuple[Shape, ...] = ()
    if category != KEEPER and x >= -hl:  # forbidden: x < min(-hl + r, x)
        required = (HalfPlane(-1.0, 0.0, -box.x0),)
    return ((lines,), required)


def blocked(targets: Sequence[Target], opponents: Sequence[tuple[int, Vec]]) -> list[Violation]:
    """The targets closer than :data:`OPPONENT_DISTANCE` to an opponent robot's centre
    (``opponent_clear``: not a rule of the rulebook, so apart from :func:`check`'s list).

    Args:
        targets: The points our robots are sent to.
        opponents: ``(id, centre)`` of every opponent robot on the field.
    """
    if not targets or not opponents:
        return []
    out: list[Violation] = []
    limit = OPPONENT_DISTANCE - 1e-9
    for t in targets:
        x, y = float(t.point[0]), float(t.point[1])
        for oid, q in opponents:
            gap = math.hypot(q[0] - x, q[1] - y)
            if gap < limit:
                out.append(
                    Violation(
                        "opponent_clear",
                        t.robot,
                        t.key,
                        t.point,
                        OPPONENT_DISTANCE - gap,
                        f"{_who(t)} is {gap:.2f} m from opponent {oid}; a target keeps "
                        f"{OPPONENT_DISTANCE:.2f} m [opponent_clear]",
                        str(oid),
                    )
                )
    return out


def legal_point(
    p: Vec,
    zone_list: Sequence[Zone],
    category: str,
    *,
    robot: int | None = None,
    taken: Sequence[Vec] = (),
    margin: float = LEGAL_MARGIN,
) -> tuple[Vec, tuple[str, ...], bool]:
    """The legal point nearest ``p`` for a robot of ``category``, clear of ``taken`` points.

    Args:
        p: The coach's point.
        zone_list: The zones (from :func:`zones`).
        category: ``keeper``, ``kicker`` or ``field``.
        robot: The robot's id, for robot-specific zones (halt); None skips those.
        taken: Points other robots are sent to; the result keeps :data:`SPACING` from each.
        margin: Room kept beyond a boundary the point is moved to.

    Returns:
        ``(point, rules, found)``: the legal point (``p`` itself when legal), the rules that
        moved it (empty when it did not move), and False if no legal point exists nearby (then
        the point is ``p``).
    """
    x, y = p
    shapes: list[Shape] = []
    broken: list[str] = []
    for z in zone_list:
        if z.robot is not None and z.robot != robot:
            continue
        if category in z.who:
            shapes.append(z.shape)
            if z.shape.distance(x, y) < -1e-9 and z.rule not in broken:
                broken.append(z.rule)
    for q in taken:
        if math.hypot(q[0] - x, q[1] - y) < SPACING - 1e-9:
            if "robot_overlap" not in broken:
                broken.append("robot_overlap")
            break
    if not broken:
        return p, (), True
    shapes += [Disc(q[0], q[1], SPACING) for q in taken]
    q, found = nearest_outside(p, shapes, margin=margin)
    return q, tuple(broken), found
