"""Legal targets by construction: the planner's use of the rulebook, one frame at a time.

After the analyzer computes the task points, :class:`Legalizer` moves each one (in priority
order, the keeper's first) to the nearest point that breaks no rule, keeps two robot radii
from the points before it and :data:`~rules.sslrules.rulebook.OPPONENT_DISTANCE` (two robot
radii and 0.02 m) from every opponent robot; a moved field player's point stays in the field of
play where it can (the robot wholly inside the lines, unless the ball or the coach's point is
outside them; never behind our goal line unless the coach's point is), and the move says when
it could not (``Move.left_field``). The assignment is then computed on those legal points. After the
assignment it applies the robot-specific rules (at halt a robot's target is its place), gives
every robot without a task a legal holding spot (its place when legal), and judges the coach's
own points (before legalisation) so that the coach learns when the rules relied on the net.

Everything here works in the analysed team's frame (it defends negative x); :meth:`finish`
returns the results in the world's frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .analyzer import Analysis, TaskInfo
from .geometry import Vec
from .sslrules.inplay import PlayState
from .sslrules.rulebook import (
    FIELD,
    KEEPER,
    KICKER,
    Target,
    Violation,
    Zone,
    blocked,
    check,
    has_kicker,
    legal_point,
    no_rules,
    place_targets,
    zones,
)
from .world import World


@dataclass(frozen=True, init=False)
class Move:
    """Where the rulebook sent one point: the coach's point and the legal one.

    Attributes:
        key: The task key (the keeper's task key for the keeper; the idle role for a robot
            without a task).
        coach: The point the rules file computed (for a robot without a task: where it stands).
        point: Where the robot is sent: ``coach`` when that was legal or legalisation is off.
        rules: The rules the coach's point broke (the reasons it moved; empty: it did not).
        robot: The robot sent there, once assigned (None for a task no robot took).
        found: False when no legal point was found nearby (``point`` is then ``coach``).
        left_field: The point moved and no legal point was found in the field of play: it
            stands partly outside the lines, or behind our goal line.
    """

    key: str
    coach: Vec
    point: Vec
    rules: tuple[str, ...] = ()
    robot: int | None = None
    found: bool = True
    left_field: bool = False

    def __init__(
        self,
        key: str,
        coach: Vec,
        point: Vec,
        rules: tuple[str, ...] = (),
        robot: int | None = None,
        found: bool = True,
        left_field: bool = False,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["key"] = key
        d["coach"] = coach
        d["point"] = point
        d["rules"] = rules
        d["robot"] = robot
        d["found"] = found
        d["left_field"] = left_field

    @property
    def moved(self) -> bool:
        """Whether the robot is sent somewhere else than the coach's point."""
        return self.point != self.coach

    def mirrored(self) -> Move:
        return replace(self, coach=self.coach.mirrored(), point=self.point.mirrored())

    def describe(self) -> dict[str, object]:
        """JSON-ready data."""
        return {
            "key": self.key,
            "robot": self.robot,
            "coach_point": [round(self.coach.x, 4), round(self.coach.y, 4)],
            "point": [round(self.point.x, 4), round(self.point.y, 4)],
            "rules": list(self.rules),
            "found": self.found,
            "left_field": self.left_field,
        }


@dataclass
class LegalFrame:
    """What the rulebook did to one frame, in the world's frame (see :class:`FrameResult`)."""

    moves: dict[str, Move] = field(default_factory=dict)
    holding: dict[int, Move] = field(default_factory=dict)
    violations: list[Violation] = field(default_factory=list)
    unresolved: list[Violation] = field(default_factory=list)
    zones: tuple[Zone, ...] = ()
    targets: dict[int, Vec] = field(default_factory=dict)
    blocked: list[Violation] = field(default_factory=list)


class Legalizer:
    """One frame's legalisation (see the module docstring).

    Args:
        world: The world seen by the analysed team.
        play: Whose rules hold, seen by the analysed team.
        move: Move illegal points (the playbook's ``rulebook: {legalize: ...}``); when False,
            points stay where the coach put them and are only judged.
    """

    def __init__(self, world: World, play: PlayState, move: bool = True) -> None:
        self.world = world
        self.play = play
        self.move = move
        self.zones = zones(world, play)
        self.moves: dict[str, Move] = {}
        self.keeper_key: str | None = None
        self.clean = False
        self.analysis: Analysis | None = None  # the tasks, for where their points come from
        # At halt nobody moves: a target is the robot's own place, wherever the opponents are.
        halt = play.rules_for == "halt"
        self.opponents = [] if halt else [r.pos for r in world.them.robots]
        self.blocked_keys: list[str] = []

    def tasks(self, a: Analysis) -> Analysis:
        """``a`` with every kept task's point (and the keeper's) moved to a legal point."""
        keeper_task = a.keeper_task
        self.analysis = a
        keys: list[str] = []
        points: list[Vec] = []
        cats: list[str] = []
        if keeper_task is not None:
            self.keeper_key = keeper_task.key
            keys.append(keeper_task.key)
            points.append(keeper_task.point)
            cats.append(KEEPER)
        kicker = None
        if has_kicker(self.play) and a.tasks:
            ball = self.world.ball.pos
            kicker = min(a.tasks, key=lambda t: t.point.dist(ball)).key
        for t in a.tasks:
            keys.append(t.key)
            points.append(t.point)
            cats.append(KICKER if t.key == kicker else FIELD)
        world = self.world
        placed = place_targets(
            points,
            cats,
            self.zones,
            spacing=not no_rules(self.play),
            opponents=self.opponents,
            field=world.field,
            ball=world.ball.pos,
        )
        # With nothing to move, the coach's task points break no rule (judged again, with
        # the idle robots, in finish() only when there are any).
        self.clean = True
        for pl in placed:
            if pl[1]:
                self.clean = False
                break
        legal: dict[str, Vec] = {}
        moves = self.moves
        move = self.move
        for key, p, (q, rules, found, left) in zip(keys, points, placed, strict=True):
            if "opponent_clear" in rules:
                self.blocked_keys.append(key)
            if not move:
                q, rules, found, left = p, (), True, False
            moves[key] = Move(key, p, q, rules, None, found, left)
            legal[key] = q
        if not move:
            return a
        for m in moves.values():
            if m.point is not m.coach:
                break
        else:
            return a  # nothing moved
        if keeper_task is not None:
            keeper_task = _at(keeper_task, legal[keeper_task.key])
        tasks = tuple(_at(t, legal[t.key]) for t in a.tasks)
        return replace(a, tasks=tasks, keeper_task=keeper_task)

    def finish(
        self, world: World, assignment: dict[int, str], idle_role: str, mirror: bool
    ) -> LegalFrame:
        """After the assignment: robot-specific rules, holding spots, and the judgement.

        Args:
            world: The world seen by the analysed team (as given to the constructor).
            assignment: Robot id -> task key.
            idle_role: The role of robots without a task (the key of their holding spots).
            mirror: Return everything mirrored (the analysed team is ``them``).
        """
        us = world.us
        keeper = us.keeper
        robot_zones = any(z.robot is not None for z in self.zones)
        # The keeper's and assigned robots' points, robot-specific rules applied (halt).
        targets: dict[int, Vec] = {}
        order: list[tuple[int, str, str]] = []  # robot, key, category (priority order)
        if keeper is not None and self.keeper_key is not None:
            order.append((keeper.id, self.keeper_key, KEEPER))
        by_key = {k: r for r, k in assignment.items()}
        kicker = None
        if has_kicker(self.play):
            ball = world.ball.pos
            assigned = [k for k in self.moves if k in by_key]
            if assigned:
                kicker = min(assigned, key=lambda k: self.moves[k].coach.dist(ball))
        for key in self.moves:
            if key in by_key:
                order.append((by_key[key], key, KICKER if key == kicker else FIELD))
        for rid, key, cat in order:
            m = self.moves[key]
            m = Move(m.key, m.coach, m.point, m.rules, rid, m.found, m.left_field)
            if robot_zones and self.move:
                q, rules, found = legal_point(m.point, self.zones, cat, robot=rid)
                if "halt" in rules:  # nobody moves: the target is the robot's own place
                    robot = us.robot(rid)
                    q = q if robot is None else robot.pos
                if rules:
                    m = replace(m, point=q, rules=m.rules + rules, found=m.found and found)
            self.moves[key] = m
            targets[rid] = m.point
        # Robots without a task hold a legal spot: their place when it is legal.
        holding: dict[int, Move] = {}
        idle = [r for r in us.robots if r.id not in targets]
        if idle:
            cats = [KEEPER if keeper is not None and r.id == keeper.id else FIELD for r in idle]
            spots: list[tuple[Vec, tuple[str, ...], bool]]
            if not self.move:
                spots = [(r.pos, (), True) for r in idle]
            elif robot_zones:  # halt: each robot holds its own place
                spots = [
                    legal_point(r.pos, self.zones, c, robot=r.id)
                    for r, c in zip(idle, cats, strict=True)
                ]
            else:
                spots = [
                    pl[:3]
                    for pl in place_targets(
                        [r.pos for r in idle],
                        cats,
                        self.zones,
                        fixed=list(targets.values()),
                        spacing=not no_rules(self.play),
                        opponents=self.opponents,
                        field=world.field,
                        ball=world.ball.pos,
                        soft_opponents=True,
                    )
                ]
            for r, (q, rules, found) in zip(idle, spots, strict=True):
                holding[r.id] = Move(idle_role, r.pos, q, rules, r.id, found)
        # The judgement: the coach's points, before legalisation.
        blocked_points: list[Violation] = []
        if self.blocked_keys:
            by_robot = {key: rid for rid, key, _ in order}
            blocked_points = blocked(
                [
                    Target(self.moves[k].coach, by_robot.get(k), k, k == self.keeper_key)
                    for k in self.blocked_keys
                ],
                [(r.id, r.pos) for r in world.them.robots],
            )
        if self.clean and not holding and not robot_zones:
            out = LegalFrame(dict(self.moves), holding, [], [], tuple(self.zones), targets)
            return _mirrored(out) if mirror else out
        before = [Target(self.moves[key].coach, rid, key, cat == KEEPER) for rid, key, cat in order]
        before += [
            Target(m.coach, rid, idle_role, us.keeper_id == rid) for rid, m in holding.items()
        ]
        violations = check(world, before, self.play, zone_list=self.zones)
        if violations:
            violations = self._located(violations)
        moved = any(m.moved for m in self.moves.values()) or any(m.moved for m in holding.values())
        unresolved: list[Violation] = []
        if violations or moved:
            after = [
                Target(self.moves[key].point, rid, key, cat == KEEPER) for rid, key, cat in order
            ]
            after += [
                Target(m.point, rid, idle_role, us.keeper_id == rid) for rid, m in holding.items()
            ]
            unresolved = check(world, after, self.play, zone_list=self.zones)
            if unresolved:
                unresolved = self._located(unresolved)
        out = LegalFrame(
            dict(self.moves),
            holding,
            violations,
            unresolved,
            tuple(self.zones),
            targets,
            blocked_points,
        )
        return _mirrored(out) if mirror else out

    def _located(self, violations: list[Violation]) -> list[Violation]:
        """``violations``, each with where in the playbook its task's point comes from."""
        a = self.analysis
        if a is None:
            return violations
        sources = {t.key: t.source for t in a.tasks}
        if a.keeper_task is not None:
            sources[a.keeper_task.key] = a.keeper_task.source
        return [replace(v, at=sources[v.key]) if v.key in sources else v for v in violations]


def _at(t: TaskInfo, point: Vec) -> TaskInfo:
    return t if t.point == point else TaskInfo(t.key, t.role, point, t.priority, t.source)


def mirror_violation(v: Violation) -> Violation:
    return replace(v, point=v.point.mirrored())


def _mirrored(f: LegalFrame) -> LegalFrame:
    return LegalFrame(
        {k: m.mirrored() for k, m in f.moves.items()},
        {r: m.mirrored() for r, m in f.holding.items()},
        [mirror_violation(v) for v in f.violations],
        [mirror_violation(v) for v in f.unresolved],
        tuple(z.mirrored() for z in f.zones),
        {r: p.mirrored() for r, p in f.targets.items()},
        [mirror_violation(v) for v in f.blocked],
    )
