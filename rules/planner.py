"""One frame, start to end: analyze, build the cost matrix, assign with hysteresis.

The :class:`Planner` is the state the app and the headless tools keep between frames: the
assignment's hysteresis and the decisions' memory. Everything the app draws comes from here.
"""

from __future__ import annotations

import time
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from itertools import chain

import numpy as np

from ..assign import Hysteresis, HysteresisStep
from .analyzer import Analysis, DecisionState, TaskInfo, analyze
from .errors import RuleError
from .geometry import Vec
from .legal import LegalFrame, Legalizer, Move, mirror_violation
from .motion import time_to_reach
from .playbook import Playbook
from .sslrules.inplay import PlayState
from .sslrules.rulebook import Violation, Zone, standing
from .world import TEAMS, Team, World


@dataclass(frozen=True)
class FrameResult:
    """What one frame decided, in the coordinates of the world passed to :meth:`Planner.step`.

    Attributes:
        team: Whose analyzer ran: ``us`` or ``them``.
        situation: Matched situation, or None.
        tasks: Kept tasks by priority (the keeper's task is not among them).
        dropped: Tasks dropped for lack of robots.
        assignment: Robot id -> task key, for the robots the assigner gave a task.
        roles: Robot id -> role for every available robot of the analysed team: the keeper's
            role, assigned roles, and the idle role for the rest.
        targets: Robot id -> target point, for the keeper and assigned robots.
        bottleneck: Longest trip of the executed assignment, in ``cost_unit``: metres under
            ``cost: distance``, seconds (the latest arrival) under ``cost: time``.
        total: Sum of the executed assignment's costs (total distance, or summed arrival
            times), in ``cost_unit``.
        optimal_bottleneck: Longest trip of this frame's optimum, in ``cost_unit``.
        optimal_total: Sum of this frame's optimum's costs, in ``cost_unit``.
        switched: The assignment changed to the optimum this frame.
        held: The optimum differed but the margin kept the current pairs.
        errors: Run-time rule errors this frame.
        decisions: Value of each ``choose`` decision.
        keeper_task: The keeper's task, if any.
        elapsed_ms: Time this step took.
        optimal_assignment: Robot id -> task key of this frame's optimum (equal to
            ``assignment`` unless hysteresis held the previous pairs).
        stand_in_keeper: The robot standing in as keeper because the designated keeper is out
            of play (see :meth:`Planner.step`), or None.
        cost_unit: Unit of the four scores above and of the margin: ``"m"`` or ``"s"``.
        agents: Ids of the robots the assigner saw, in the order of ``cost``'s rows.
        cost: The cost matrix assigned (robots × ``tasks``): with ``agents`` and the task
            keys it is all :meth:`Planner.replay` needs to run the hysteresis again.
        play: Whether the ball is in play and whose rules held (from our point of view).
        moves: Task key -> :class:`Move` for every kept task and the keeper's task: the
            coach's point, the legal point (what ``tasks`` and ``targets`` hold) and the rules
            that moved it.
        holding: Robot id -> :class:`Move` for every robot without a task: where it holds
            (its place when legal).
        violations: Every rule the coach's points broke, before legalisation: the keeper's
            and assigned robots' task points and the idle robots' places, with robot ids.
        unresolved: Rules the points still break after legalisation (empty unless no legal
            point was found, or legalisation is off: then the same as ``violations``).
        zones: The rulebook's zones this frame (from :func:`rules.sslrules.rulebook.zones`).
        blocked: The coach's task points (before legalisation) closer than two robot radii
            and 0.02 m to an opponent robot (``opponent_clear``; the rulebook moved them clear,
            see :func:`rules.sslrules.rulebook.blocked`): not rule violations, so not in
            ``violations`` and not what ``legal`` judges.
    """

    team: str
    situation: str | None
    tasks: list[TaskInfo]
    dropped: list[TaskInfo]
    assignment: dict[int, str]
    roles: dict[int, str]
    targets: dict[int, Vec]
    bottleneck: float
    total: float
    optimal_bottleneck: float
    optimal_total: float
    switched: bool
    held: bool
    errors: list[RuleError]
    decisions: dict[str, str] = field(default_factory=dict)
    keeper_task: TaskInfo | None = None
    elapsed_ms: float = 0.0
    optimal_assignment: dict[int, str] = field(default_factory=dict)
    stand_in_keeper: int | None = None
    cost_unit: str = "m"
    agents: tuple[int, ...] = ()
    cost: np.ndarray | None = field(default=None, compare=False, repr=False)
    play: PlayState | None = None
    moves: dict[str, Move] = field(default_factory=dict)
    holding: dict[int, Move] = field(default_factory=dict)
    violations: list[Violation] = field(default_factory=list)
    unresolved: list[Violation] = field(default_factory=list)
    zones: tuple[Zone, ...] = ()
    blocked: list[Violation] = field(default_factory=list)

    @property
    def legal(self) -> bool:
        """Whether the coach's points broke no rule (judged before legalisation)."""
        return not self.violations

    def role_counts(self) -> dict[str, int]:
        """Number of kept tasks per role."""
        counts: dict[str, int] = {}
        for t in self.tasks:
            counts[t.role] = counts.get(t.role, 0) + 1
        return counts


class Planner:
    """Runs frames for one team and keeps the state that makes roles steady.

    Args:
        playbook: The compiled rules.
        team: ``us`` (the world's ``us``) or ``them`` (the world is mirrored for them).
        rulebook: Judge and legalise every point by the SSL rules (:mod:`rules.sslrules.rulebook`);
            False skips the rulebook altogether (the playbook's ``rulebook: {legalize: false}``
            keeps the judging and only stops the moving).

    Example:
        >>> from rolecall.rules import Planner, load_playbook, parse_scenario
        >>> world = parse_scenario(
        ...     "referee: normal_start\\n"
        ...     "us: {color: yellow, keeper: 0, robots: {0: [-4.2, 0], 3: [0.5, 0.5]}}\\n"
        ...     "them: {color: blue, robots: {1: [3, 0]}}\\n"
        ...     "ball: [1, 0.5]\\n"
        ... ).world
        >>> planner = Planner(load_playbook())
        >>> frame = planner.step(world)
        >>> frame.roles[3]
        'ball_handler'
    """

    def __init__(self, playbook: Playbook, *, team: str = "us", rulebook: bool = True) -> None:
        if team not in TEAMS:
            raise ValueError(f"team must be one of {', '.join(TEAMS)}, not {team!r}")
        self._team = team
        self._playbook = playbook
        self._decisions = DecisionState()
        self._hysteresis = Hysteresis(margin=playbook.margin, tiebreak=playbook.tiebreak)
        self._margin_override: float | None = None
        self._stand_in: int | None = None
        self._rulebook = rulebook

    @property
    def team(self) -> str:
        return self._team

    @property
    def playbook(self) -> Playbook:
        return self._playbook

    @playbook.setter
    def playbook(self, playbook: Playbook) -> None:
        """Swaps the rules; the held assignment carries over where task keys still match."""
        self._playbook = playbook
        self._hysteresis.tiebreak = playbook.tiebreak
        if self._margin_override is None:
            self._hysteresis.margin = playbook.margin

    @property
    def margin(self) -> float:
        """Assignment hysteresis margin in the cost's unit, metres or seconds (the playbook's
        unless set here)."""
        return self._hysteresis.margin

    @margin.setter
    def margin(self, value: float) -> None:
        self._hysteresis.margin = value
        self._margin_override = self._hysteresis.margin

    @property
    def margin_override(self) -> float | None:
        """The margin set here over the playbook's, or None to follow the playbook's.

        The planner is the one owner of the margin: setting None makes it follow the
        playbook, now and when new rules arrive.
        """
        return self._margin_override

    @margin_override.setter
    def margin_override(self, value: float | None) -> None:
        if value is None:
            self._margin_override = None
            self._hysteresis.margin = self._playbook.margin
        else:
            self.margin = value

    @property
    def hysteresis(self) -> bool:
        """Whether hysteresis is on; off, every frame takes the optimum (flicker shows)."""
        return self._hysteresis.enabled

    @hysteresis.setter
    def hysteresis(self, on: bool) -> None:
        self._hysteresis.enabled = bool(on)

    def reset(self) -> None:
        """Forgets the held assignment and the decisions' memory."""
        self._hysteresis.reset()
        self._decisions.reset()
        self._stand_in = None

    def replay(
        self, frames: Iterable[tuple[Sequence[int], Sequence[Hashable], np.ndarray]]
    ) -> list[HysteresisStep]:
        """Runs the assignment hysteresis again over recorded frames, with today's settings.

        Each frame is ``(agents, task keys, cost)`` as a :class:`FrameResult` records them
        (any hashable task identities will do). The held assignment is forgotten first, and
        afterwards the planner holds what the last frame held: the next :meth:`step` continues
        from the replay. The decisions' memory is not touched.
        """
        self._hysteresis.reset()
        return [self._hysteresis.update(list(a), list(k), c) for a, k, c in frames]

    def analyze(self, world: World, *, play: PlayState | None = None) -> Analysis:
        """The analyzer alone, for this planner's team (points in the analysed team's frame)."""
        seen, _ = self._keeper_rule(world.for_team(self._team))
        seen_play = None if play is None else self._seen_play(play)
        return analyze(self._playbook, seen, state=self._decisions, play=seen_play)

    def _seen_play(self, play: PlayState) -> PlayState:
        return play.mirrored() if self._team == "them" else play

    def _keeper_rule(self, seen: World) -> tuple[World, int | None]:
        """The world with a stand-in keeper when the designated one is out of play.

        When the team names a keeper (``keeper_id``) but that robot is missing or not
        available (yellow card, broken) and the playbook has a keeper task, the available robot
        nearest our goal centre becomes the keeper (lowest id on ties), as a team asks the
        referee to name a new goalkeeper: it takes the keeper task, leaves the assignment, and
        is ``us.keeper`` in expressions. The stand-in keeps the job while it stays available
        (no flicker between two robots equally near the goal), until the keeper comes back.
        A team without a designated keeper (``keeper: ~``) plays without one.
        """
        team = seen.us
        if (
            self._playbook.keeper_task is None
            or team.keeper_id is None
            or team.keeper is not None
            or not team.robots
        ):
            self._stand_in = None
            return seen, None
        available = {r.id: r for r in team.robots}
        if self._stand_in not in available:
            goal = seen.field.our_goal
            self._stand_in = min(team.robots, key=lambda r: (r.pos.dist(goal), r.id)).id
        stand_in = self._stand_in
        assert stand_in is not None
        return replace(seen, us=Team(team.color, stand_in, team.all_robots)), stand_in

    def step(self, world: World, *, play: PlayState | None = None) -> FrameResult:
        """Analyzes ``world``, assigns tasks to robots with hysteresis, and returns the frame.

        If our designated keeper is out of play, a field player stands in (see
        :meth:`_keeper_rule`; reported in :attr:`FrameResult.stand_in_keeper`).

        Args:
            world: The world.
            play: Whether the ball is in play and whose rules hold, from our point of view
                (a :class:`rules.sslrules.inplay.BallInPlay` tracks it through a sequence); default:
                the world's referee command seen alone (:meth:`PlayState.of`).
        """
        t0 = time.perf_counter()
        seen, stand_in = self._keeper_rule(world.for_team(self._team))
        if play is None:
            play = PlayState.of(world.referee)
        seen_play = self._seen_play(play)
        a = analyze(self._playbook, seen, state=self._decisions, play=seen_play)
        legal = Legalizer(seen, seen_play, self._playbook.legalize) if self._rulebook else None
        if legal is not None:
            a = legal.tasks(a)
        players = seen.us.field_players
        ids = [r.id for r in players]
        keys = [t.key for t in a.tasks]
        if players and a.tasks:
            rp = _xy([r.pos for r in players])
            tp = _xy([t.point for t in a.tasks])
            if self._playbook.cost == "time":  # seconds to stop on the task point
                rv = _xy([r.vel for r in players])
                cost = time_to_reach(rp, rv, tp, self._playbook.motion[self._team])
            else:
                cost = np.hypot(rp[:, None, 0] - tp[None, :, 0], rp[:, None, 1] - tp[None, :, 1])
        else:
            cost = np.zeros((len(ids), len(keys)))
        h = self._hysteresis.update(ids, keys, cost)
        assignment: dict[int, str] = {int(r): str(k) for r, k in h.assignment.items()}

        mirror = self._team == "them"
        tasks = [_restore(t, mirror) for t in a.tasks] if mirror else list(a.tasks)
        by_key = {t.key: t for t in tasks}
        roles: dict[int, str] = {}
        targets: dict[int, Vec] = {}
        keeper_task = None if a.keeper_task is None else _restore(a.keeper_task, mirror)
        keeper = seen.us.keeper
        if keeper is not None:
            roles[keeper.id] = keeper_task.role if keeper_task else self._playbook.idle_role
            if keeper_task is not None:
                targets[keeper.id] = keeper_task.point
        for rid in ids:
            key = assignment.get(rid)
            if key is None:
                roles[rid] = self._playbook.idle_role
            else:
                roles[rid] = by_key[key].role
                targets[rid] = by_key[key].point
        lf = LegalFrame()
        if legal is not None:  # robot-specific rules, holding spots, the coach's violations
            lf = legal.finish(seen, assignment, self._playbook.idle_role, mirror)
            targets.update(lf.targets)
            tasks = [_at(t, lf.moves[t.key].point) if t.key in lf.moves else t for t in tasks]
        return FrameResult(
            team=self._team,
            situation=a.situation,
            tasks=tasks,
            dropped=[_restore(t, mirror) for t in a.dropped],
            assignment=assignment,
            roles=dict(sorted(roles.items())),
            targets=targets,
            bottleneck=h.bottleneck,
            total=h.total,
            optimal_bottleneck=h.optimal_bottleneck,
            optimal_total=h.optimal_total,
            switched=h.switched,
            held=h.held,
            errors=list(a.errors),
            decisions=a.decisions,
            keeper_task=keeper_task,
            elapsed_ms=(time.perf_counter() - t0) * 1000.0,
            optimal_assignment={int(r): str(k) for r, k in h.optimal.items()},
            stand_in_keeper=stand_in,
            cost_unit=self._playbook.cost_unit,
            agents=tuple(map(int, ids)),
            cost=cost,
            play=play,
            moves=lf.moves,
            holding=lf.holding,
            violations=lf.violations,
            unresolved=lf.unresolved,
            zones=lf.zones,
            blocked=lf.blocked,
        )


def _xy(points: list[Vec]) -> np.ndarray:
    """The points as a ``(k, 2)`` float array (what ``np.array(points, dtype=float)`` gives,
    from one flat iterator: several times faster for a few Vecs)."""
    flat = np.fromiter(chain.from_iterable(points), dtype=float, count=2 * len(points))
    return flat.reshape(len(points), 2)


def _at(t: TaskInfo, point: Vec) -> TaskInfo:
    """``t`` sent to ``point`` (``t`` itself when it is already there)."""
    return t if t.point == point else TaskInfo(t.key, t.role, point, t.priority, t.source)


def _restore(t: TaskInfo, mirror: bool) -> TaskInfo:
    return TaskInfo(t.key, t.role, t.point.mirrored(), t.priority, t.source) if mirror else t


def standing_robots(world: World, frame: FrameResult) -> list[Violation]:
    """The analysed team's robots that stand in a zone of ``frame``'s command now (they must
    leave), in the world's frame: see :func:`rules.sslrules.rulebook.standing`.

    A pure function, judged afresh on every call: a caller that shows the answer in several
    places computes it once (the board: :func:`rolecall.app.board.standing.standing_in`).

    Args:
        world: The world the frame was decided on (as given to :meth:`Planner.step`).
        frame: The frame (its zones and play state; none without the rulebook).
    """
    play = frame.play
    if not frame.zones or play is None:
        return []
    mirror = frame.team == "them"
    seen = world.for_team(frame.team)
    team = seen.us
    keeper = team.keeper_id if frame.stand_in_keeper is None else frame.stand_in_keeper
    robots = [(r.id, r.pos, r.id == keeper) for r in team.robots]
    zs = [z.mirrored() for z in frame.zones] if mirror else list(frame.zones)
    out = standing(seen, robots, play.mirrored() if mirror else play, zs)
    return [mirror_violation(v) for v in out] if mirror else out
