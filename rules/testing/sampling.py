"""Random legal worlds: the ball and the opponents where the rulebook allows them.

For every referee command and both divisions, with fixed seeds, so that lint, audit and the
property tests see the same spread of situations every run::

    from rolecall.rules.testing.sampling import sample_worlds, sample_frames

    worlds = sample_worlds(seed=1, per_command=20)        # 16 commands x 2 divisions x 20
    for s in sample_frames(seed=1, per_command=20):       # also the normal start after a
        frame = planner.step(s.world, play=s.play)        # kick-off/penalty, and free kicks
                                                          # already taken (s.case says which)

What is sampled:

* **ball**: at the centre spot for kick-offs, on the penalty mark (two thirds of the field's
  length from the goal shot at: 8 m in Division A, 6 m in B) for penalties, on a free-kick spot
  (0.2 m inside the lines, 1 m from both defence areas) for free kicks, anywhere on the field
  for open play, and anywhere within the field margin for stop, halt, timeout and ball
  placement (whose placement point is a free-kick spot, or the centre spot);
* **opponents**: a full team or one or two fewer (yellow cards), their keeper in their defence
  area (on their goal line at our penalty), their field players wherever the rulebook lets the
  opponents stand for the command (the same :func:`rules.sslrules.rulebook.zones`, seen from their
  side), their kicker next to the ball at their set pieces;
* **our robots**: a full team or one or two fewer, our keeper in our defence area, the others
  anywhere the always-rules allow (outside our defence area, inside the field margin): they are
  wherever the play left them, not yet where the command wants them;
* no two robots overlap and no robot touches the ball.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..geometry import Vec
from ..sslrules.inplay import FREE_KICKS, PREPARES, PlayState
from ..sslrules.rulebook import FIELD, KEEPER, KICKER, SPACING, Zone, zones
from ..world import (
    BALL_RADIUS,
    FIELD_PRESETS,
    REFEREE_COMMANDS,
    ROBOT_RADIUS,
    Ball,
    FieldGeometry,
    Robot,
    Team,
    World,
)

DIVISIONS = ("division_a", "division_b")


@dataclass(frozen=True)
class Case:
    """A kind of sample: a referee command and whose rules hold.

    Attributes:
        label: ``stop``, ``normal_start after prepare_kickoff_them``,
            ``direct_free_them (ball in play)``, ...
        play: The play state (its ``command`` is the world's referee command).
        positions: The command whose rules placed the ball and the opponents.
    """

    label: str
    play: PlayState
    positions: str


def cases(commands: Iterable[str] = REFEREE_COMMANDS, *, extra: bool = True) -> list[Case]:
    """The cases sampled: every command with its own rules and, with ``extra``, the normal start
    after each kick-off and penalty command and the free kicks already taken."""
    out = [Case(c, PlayState.of(c), c) for c in commands]
    if extra:
        for p in sorted(PREPARES):
            out.append(Case(f"normal_start after {p}", PlayState("normal_start", p, True), p))
        for c in sorted(FREE_KICKS):
            out.append(Case(f"{c} (ball in play)", PlayState.of(c, ball_in_play=True), c))
    return out


@dataclass(frozen=True)
class Sample:
    """One sampled world and the play state it is judged under."""

    world: World
    play: PlayState
    case: str
    division: str


def _field(division: str | FieldGeometry) -> FieldGeometry:
    if isinstance(division, FieldGeometry):
        return division
    try:
        return FIELD_PRESETS[division]
    except KeyError:
        raise ValueError(
            f"unknown division {division!r}; expected one of {', '.join(FIELD_PRESETS)}"
        ) from None


def penalty_mark(f: FieldGeometry, *, ours: bool) -> Vec:
    """The penalty mark for our penalty (``ours``: shot at their goal) or theirs."""
    d = f.length * 2 / 3  # 8 m of 12 (Division A), 6 m of 9 (Division B)
    return Vec(f.half_length - d, 0.0) if ours else Vec(d - f.half_length, 0.0)


def _free_kick_spot(rng: random.Random, f: FieldGeometry) -> Vec:
    hl, hw = f.half_length - 0.2, f.half_width - 0.2
    x_area = f.half_length - f.defense_depth - 1.0
    y_area = f.defense_width / 2 + 1.0
    for _ in range(1000):
        p = Vec(rng.uniform(-hl, hl), rng.uniform(-hw, hw))
        if abs(p.x) <= x_area or abs(p.y) >= y_area:
            return p
    return Vec(0.0, 0.0)


def _ball(rng: random.Random, f: FieldGeometry, positions: str) -> tuple[Vec, Vec | None]:
    """The ball and the placement point for a case's positions."""
    if positions.startswith("prepare_kickoff"):
        return Vec(0.0, 0.0), None
    if positions == "prepare_penalty_us":
        return penalty_mark(f, ours=True), None
    if positions == "prepare_penalty_them":
        return penalty_mark(f, ours=False), None
    if positions in FREE_KICKS:
        return _free_kick_spot(rng, f), None
    if positions in ("normal_start", "force_start"):
        return Vec(
            rng.uniform(-f.half_length, f.half_length), rng.uniform(-f.half_width, f.half_width)
        ), None
    reach = f.boundary - BALL_RADIUS
    ball = Vec(
        rng.uniform(-f.half_length - reach, f.half_length + reach),
        rng.uniform(-f.half_width - reach, f.half_width + reach),
    )
    if positions.startswith("ball_placement"):
        spot = Vec(0.0, 0.0) if rng.random() < 0.1 else _free_kick_spot(rng, f)
        return ball, spot
    return ball, None


def _count(rng: random.Random, f: FieldGeometry) -> int:
    u = rng.random()
    cards = 0 if u < 0.7 else (1 if u < 0.9 else 2)
    return max(f.max_robots - cards, 1)


class _Placer:
    """Places robots one by one where their zones allow, never overlapping."""

    def __init__(self, rng: random.Random, f: FieldGeometry, ball: Vec) -> None:
        self.rng = rng
        self.f = f
        self.ball = ball
        self.taken: list[Vec] = []

    def free(self, p: Vec, zs: Sequence[Zone], category: str) -> bool:
        if p.dist(self.ball) < ROBOT_RADIUS + BALL_RADIUS + 0.005:
            return False
        if any(p.dist(q) < SPACING + 0.005 for q in self.taken):
            return False
        return not any(category in z.who and z.robot is None and z.contains(p) for z in zs)

    def place(
        self,
        zs: Sequence[Zone],
        category: str,
        box: tuple[float, float, float, float] | None = None,
        near: tuple[Vec, float, float] | None = None,
    ) -> Vec | None:
        f = self.f
        for _ in range(2000):
            if near is not None:
                c, lo, hi = near
                a = self.rng.uniform(0, math.tau)
                d = self.rng.uniform(lo, hi)
                p = Vec(c.x + d * math.cos(a), c.y + d * math.sin(a))
            elif box is not None:
                p = Vec(self.rng.uniform(box[0], box[1]), self.rng.uniform(box[2], box[3]))
            else:
                rx = f.half_length + 0.15
                ry = f.half_width + 0.15
                p = Vec(self.rng.uniform(-rx, rx), self.rng.uniform(-ry, ry))
            if self.free(p, zs, category):
                self.taken.append(p)
                return p
        return None


def _world(rng: random.Random, f: FieldGeometry, case: Case) -> World:
    positions = case.positions
    ball, placement = _ball(rng, f, positions)
    placer = _Placer(rng, f, ball)
    colors = ("yellow", "blue") if rng.random() < 0.5 else ("blue", "yellow")
    hl, g, r = f.half_length, f.goal_width / 2, ROBOT_RADIUS

    # The opponents, placed by the rulebook seen from their side.
    base = World(field=f, referee=positions, ball=Ball(ball), placement=placement)
    their_play = PlayState.of(positions).mirrored()
    their_zones = [z.mirrored() for z in zones(base.mirrored(), their_play) if z.rule != "halt"]
    them: list[Robot] = []
    n_them = _count(rng, f)
    if positions == "prepare_penalty_us":  # their keeper on their goal line
        kp = placer.place(their_zones, KEEPER, box=(hl - r, hl + r, -g + r, g - r))
    else:
        kp = placer.place(their_zones, KEEPER, box=(hl - 0.6, hl - 0.1, -g, g))
    if kp is not None:
        them.append(Robot(0, kp))
    kicker_near = None
    if positions in ("direct_free_them", "indirect_free_them", "ball_placement_them") or (
        positions in ("prepare_kickoff_them", "prepare_penalty_them")
    ):
        kicker_near = (ball, r + BALL_RADIUS + 0.01, r + 0.25)
    for i in range(1, n_them):
        if i == 1 and kicker_near is not None:
            p = placer.place(their_zones, KICKER, near=kicker_near)
        else:
            p = placer.place(their_zones, FIELD)
        if p is not None:
            them.append(Robot(i, p))

    # Our robots: wherever the always-rules allow.
    always = zones(base, PlayState("normal_start", None, True))
    us: list[Robot] = []
    keeper = placer.place(always, KEEPER, box=(-hl + 0.05, -hl + 0.6, -g, g))
    if keeper is not None:
        us.append(Robot(0, keeper))
    for i in range(1, _count(rng, f)):
        p = placer.place(always, FIELD)
        if p is not None:
            us.append(Robot(i, p))
    return World(
        field=f,
        referee=case.play.command,
        us=Team(colors[0], 0, tuple(us)),
        them=Team(colors[1], 0, tuple(them)),
        ball=Ball(ball),
        placement=placement,
    )


def _rng(seed: int, division: str, label: str, index: int) -> random.Random:
    return random.Random(f"rolecall-sampling:{seed}:{division}:{label}:{index}")


def sample_frame(seed: int, division: str | FieldGeometry, case: Case) -> Sample:
    """One random legal world for one case (see :func:`cases`) and division."""
    f = _field(division)
    rng = random.Random(f"rolecall-sampling-one:{seed}:{f.name}:{case.label}")
    return Sample(_world(rng, f, case), case.play, case.label, f.name)


def sample_frames(
    seed: int = 0,
    per_command: int = 10,
    divisions: Iterable[str | FieldGeometry] = DIVISIONS,
    *,
    commands: Iterable[str] = REFEREE_COMMANDS,
    extra: bool = True,
) -> list[Sample]:
    """Random legal worlds with the play state each is judged under.

    Args:
        seed: The same seed gives the same worlds (each world has its own stream, so asking
            for more per command keeps the first ones).
        per_command: Worlds per case and division.
        divisions: Division names (``division_a``, ``division_b``) or field geometries.
        commands: Referee commands to sample (default: all).
        extra: Also the normal start after each kick-off and penalty command, and free kicks
            already taken (see :func:`cases`).

    Returns:
        ``per_command`` samples for every case and division, division by division.
    """
    if per_command < 0:
        raise ValueError(f"per_command must not be negative, got {per_command}")
    out: list[Sample] = []
    for division in divisions:
        f = _field(division)
        for case in cases(commands, extra=extra):
            for i in range(per_command):
                world = _world(_rng(seed, f.name, case.label, i), f, case)
                out.append(Sample(world, case.play, case.label, f.name))
    return out


def sample_worlds(
    seed: int = 0,
    per_command: int = 10,
    divisions: Iterable[str | FieldGeometry] = DIVISIONS,
    *,
    commands: Iterable[str] = REFEREE_COMMANDS,
) -> list[World]:
    """Random legal worlds: ``per_command`` for every referee command and division.

    The simple form of :func:`sample_frames` (each command with its own rules), for tools that
    need a spread of worlds, e.g. a lint that evaluates every expression on them.
    """
    return [
        s.world for s in sample_frames(seed, per_command, divisions, commands=commands, extra=False)
    ]
