"""The game analyzer: a playbook and a world in, the situation and its tasks out.

Definitions are evaluated lazily, once per frame, so a failing definition only affects the
tasks that use it. Decisions (``rank`` and ``choose`` definitions) remember last frame's
answer in a :class:`DecisionState` and change it only when beaten by their margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from .errors import EvalError, Location, PointSource, RuleError
from .expr.budget import Budget, WorkLimitError, sort_steps
from .expr.library import new_vec, show
from .expr.scopes import bind_it
from .geometry import Vec
from .playbook import Definition, Playbook, Situation, TaskSpec
from .ranking import hysteresis_order
from .sslrules.inplay import PlayState
from .statics import StaticValue, need, static_values
from .world import Robot, World

_Raw = tuple[str, str, Vec, PointSource | None]
"""One task found in a frame: key, role, point, where its point comes from."""


@dataclass(frozen=True, init=False)
class TaskInfo:
    """One task of a frame.

    Attributes:
        key: Stable key, e.g. ``marker:3``: the same task keeps its key across frames.
        role: Role name.
        point: Target point (in the analysed team's frame inside the analyzer).
        priority: 0 is the most important; tasks drop from the end.
        source: Where in the playbook its point comes from (shared by every task of its line;
            None for a task made outside a playbook).
    """

    key: str
    role: str
    point: Vec
    priority: int
    source: PointSource | None = field(default=None, compare=False, repr=False)

    def __init__(
        self, key: str, role: str, point: Vec, priority: int, source: PointSource | None = None
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["key"] = key
        d["role"] = role
        d["point"] = point
        d["priority"] = priority
        d["source"] = source


@dataclass
class DecisionState:
    """What each decision chose last frame (kept by the caller between frames)."""

    choices: dict[str, str] = field(default_factory=dict)
    orders: dict[str, list[Any]] = field(default_factory=dict)

    def reset(self) -> None:
        self.choices.clear()
        self.orders.clear()


@dataclass(frozen=True)
class Analysis:
    """The analyzer's answer for one world.

    Attributes:
        situation: Name of the matched situation, or None if none matched.
        tasks: The tasks kept, by priority.
        dropped: Tasks dropped because there were fewer robots than tasks.
        keeper_task: The keeper's task, if the playbook has one and the keeper is on the field.
        errors: Run-time rule errors of this frame (the frame still has every task that worked).
        decisions: Value of each ``choose`` decision this frame.
    """

    situation: str | None
    tasks: tuple[TaskInfo, ...]
    dropped: tuple[TaskInfo, ...]
    keeper_task: TaskInfo | None
    errors: tuple[RuleError, ...]
    decisions: dict[str, str] = field(default_factory=dict)


RANK_STEPS = 4
"""What ranking one item costs beyond its metric and the sort: remembering it, re-ranking."""
MAX_TASKS = 256
"""Most tasks one frame may make (a team has at most 16 robots; the rest would only drop)."""
MAX_KEY = 64
"""Longest per-item task key, in characters: a key tells items apart, it is not a document."""
MAX_COORD = 1000.0
"""Task points must lie within this many metres of the centre spot (any field is far smaller)."""
MAX_ERRORS = 20
"""Distinct run-time errors kept per frame; the rest are counted in one last error."""


class _TooManyTasks(WorkLimitError):
    """A situation makes more tasks than a frame may hold: the frame stops."""


class Scope(dict[str, Any]):
    """The names an expression sees: the world's, then the playbook's definitions (lazy).

    A dict of the values known so far (so that reading a name is a plain dict lookup); a
    definition is evaluated on first use (``__missing__``), once per frame, and a failed one
    raises its error again wherever it is used. Iterating gives the names known so far.

    It carries the frame's :class:`Budget` (``budget``): every expression evaluated in the
    frame spends from it, and its ``owner`` names what is running, for the error.

    ``statics`` (from :func:`rules.statics.static_values`) holds the definitions of the
    field alone: one is taken from there, with the steps its evaluation would spend charged,
    whenever those fit in the budget (see :mod:`rules.statics`).
    """

    __slots__ = ("_decided", "_defs", "_failed", "_state", "_statics", "budget")

    def __init__(
        self,
        world: World,
        defs: dict[str, Definition],
        state: DecisionState,
        budget: Budget | None = None,
        play: PlayState | None = None,
        statics: dict[str, StaticValue | None] | None = None,
    ) -> None:
        super().__init__(world.expression_names())
        if play is None:
            play = PlayState.of(world.referee)
        self["ball_in_play"] = play.in_play  # see rules.sslrules.inplay: whose position rules hold
        self["rules_for"] = play.rules_for
        self._defs = defs
        self._state = state
        self._decided: dict[str, str] = {}
        self._failed: dict[str, EvalError] = {}
        self._statics = statics
        self.budget = budget if budget is not None else Budget()

    def __missing__(self, name: str) -> Any:
        failed = self._failed.get(name)
        if failed is not None:
            raise failed
        d = self._defs.get(name)
        if d is None:
            raise KeyError(name)
        statics = self._statics
        if statics is not None and name in statics:  # the field's own: charged, not evaluated
            plan: list[str] = []
            steps = need(name, statics, self, plan)
            if steps is not None and steps <= self.budget.left:  # no spend on the way fails
                self.budget.left -= steps
                for known in plan:
                    entry = statics[known]
                    assert entry is not None
                    self[known] = entry.value
                return dict.__getitem__(self, name)
        budget = self.budget
        owner, where = budget.owner, budget.where
        budget.owner, budget.where = d, d.loc  # str(d) names it in a budget error
        try:
            if d.kind == "value":  # Expr.__call__, inline: this scope carries the budget
                expr = d.expr
                assert expr is not None
                try:
                    value = expr.fn(self)
                except EvalError:
                    raise
                except Exception as e:
                    raise expr.located(e) from None
            else:
                value = self._evaluate(d)
        except WorkLimitError:
            raise  # the frame stops; nothing is remembered
        except EvalError as exc:
            error = exc.with_context(f"definition {name!r}") if exc.context is None else exc
            self._failed[name] = error
            raise error from None
        except MemoryError:
            raise WorkLimitError(f"{d} ran out of memory (it builds too much)", d.loc) from None
        finally:
            budget.owner, budget.where = owner, where
        self[name] = value
        return value

    def _evaluate(self, d: Definition) -> Any:
        if d.kind == "value":
            assert d.expr is not None
            return d.expr(self)
        if d.kind == "choose":
            return self._choose(d)
        return self._rank(d)

    def _number(self, value: Any, what: str, expr: Any) -> float:
        if type(value) is float and value - value == 0.0:  # finite float: the usual case
            return value
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise EvalError(f"{what} must be a finite number, got {show(value)}", expr.location)
        return float(value)

    def _choose(self, d: Definition) -> str:
        scores = {}
        for name, e in d.options:
            try:  # e(self): Expr.__call__, inline (this scope carries the budget)
                value = e.fn(self)
            except EvalError:
                raise
            except Exception as exc:
                raise e.located(exc) from None
            if type(value) is float and value - value == 0.0:  # what _number gives it
                scores[name] = value
            else:
                scores[name] = self._number(value, f"score of option {name!r}", e)
        best = min(scores, key=scores.__getitem__)  # first option wins exact ties
        current = self._state.choices.get(d.name)
        if current in scores and scores[current] - scores[best] <= d.margin:
            best = current
        self._state.choices[d.name] = best
        self._decided[d.name] = best
        return best

    def _rank(self, d: Definition) -> list[Any]:
        assert d.expr is not None and d.by is not None
        items = d.expr(self)
        if not isinstance(items, list):
            raise EvalError(f"rank: needs a list, got {show(items)}", d.expr.location)
        by = d.by
        metric = by.each(self, items)
        for i, m in enumerate(metric):
            if not (type(m) is float and m - m == 0.0):  # what _number gives a finite float
                metric[i] = self._number(m, "rank metric (by:)", by)
        # Remembering the order, sorting and re-ranking.
        self.budget.spend(sort_steps(len(items)) + RANK_STEPS * len(items), by.location)
        ids = []
        for i, it in enumerate(items):
            rid = it.id if type(it) is Robot else getattr(it, "id", None)
            ids.append(("id", rid) if isinstance(rid, int) else _identity(it, i))
        previous = self._state.orders.get(d.name, [])
        if previous == ids and len(set(ids)) == len(ids):  # last frame's items, in its order
            start = list(range(len(items)))
        else:
            prev_pos = {key: i for i, key in enumerate(previous)}
            newcomer = len(prev_pos)
            last = [prev_pos.get(key, newcomer) for key in ids]
            # Start from last frame's order (newcomers after, by metric), then let an item
            # move ahead of another only when its metric is smaller by more than the margin.
            start = sorted(range(len(items)), key=metric.__getitem__)
            start.sort(key=last.__getitem__)  # stable: newcomers stay in metric order
        order = hysteresis_order(start, metric, d.margin)
        self._state.orders[d.name] = [ids[i] for i in order]
        return [items[i] for i in order]


def _identity(item: Any, index: int) -> Any:
    """What a ranked item is remembered by: a robot's id, a hashable value, else its place."""
    rid = getattr(item, "id", None)
    if isinstance(rid, int):
        return ("id", rid)
    try:
        hash(item)
    except TypeError:
        return ("index", index)
    return ("value", item)


def _point(value: Any, spec: TaskSpec) -> Vec:
    if type(value) is Vec:  # the usual case: finite floats within reach are returned anew
        x, y = value
        big = MAX_COORD
        if type(x) is float and type(y) is float and -big <= x <= big and -big <= y <= big:
            return new_vec(x, y)
    if isinstance(value, Vec):
        p = value
    elif isinstance(getattr(value, "pos", None), Vec):
        p = value.pos
    else:
        raise EvalError(f"at: must give a point (x, y), got {show(value)}", spec.at.location)
    if not (math.isfinite(p.x) and math.isfinite(p.y)):
        raise EvalError(f"at: gave a point that is not finite: ({p.x}, {p.y})", spec.at.location)
    if abs(p.x) > MAX_COORD or abs(p.y) > MAX_COORD:
        raise EvalError(
            f"at: gave the point ({p.x:.6g}, {p.y:.6g}), more than {MAX_COORD:g} m from the "
            "centre spot; task points must be on or near the field",
            spec.at.location,
        )
    return Vec(float(p.x), float(p.y))


def _truth(value: Any, expr: Any) -> bool:
    if not isinstance(value, bool):
        raise EvalError(f"when: must be true or false, got {show(value)}", expr.location)
    return value


def _key_text(value: Any, spec: TaskSpec) -> str:
    """The per-item part of a task key: a number, a name or true/false, at most MAX_KEY long."""
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int | float | str):
        raise EvalError(
            f"key: must give a number or a short text that tells the items apart, got "
            f"{show(value)}",
            spec.key.location if spec.key is not None else spec.at.location,
        )
    text = value if isinstance(value, str) else repr(value)
    if len(text) > MAX_KEY:
        raise EvalError(
            f"key: gave a key of {len(text):,} characters; a task key is an id of at most "
            f"{MAX_KEY} characters",
            spec.key.location if spec.key is not None else spec.at.location,
        )
    return text


def _expand(
    spec: TaskSpec, scope: Scope, where: str, errors: list[RuleError], room: int = MAX_TASKS
) -> list[_Raw]:
    """The (key, role, point, source) tasks one task line gives; errors are collected, not raised.

    Raises:
        WorkLimitError: The frame's budget ran out (the frame stops).
        EvalError: The line would make more than ``room`` tasks (the frame stops).
    """
    out: list[_Raw] = []
    budget = scope.budget
    budget.owner, budget.where = (where, spec.loc), spec.loc
    try:
        if spec.for_each is None:
            if spec.when is not None and not _truth(spec.when(scope), spec.when):
                return out
            at = spec.at
            try:  # at(scope): Expr.__call__, inline (this scope carries the budget)
                point = at.fn(scope)
            except EvalError:
                raise
            except Exception as e:
                raise at.located(e) from None
            out.append((spec.name, spec.role, _point(point, spec), spec.source))
            return out
        items = spec.for_each(scope)
        if not isinstance(items, list):
            raise EvalError(f"for_each: needs a list, got {show(items)}", spec.for_each.location)
        budget.spend(len(items) * spec.item_steps, spec.for_each.location)
    except WorkLimitError:
        raise
    except EvalError as exc:
        errors.append(exc.with_context(where))
        return out
    # One scope for every item, its ``it`` rebound (what bind_it gives, without a new scope
    # per item: the item's expressions run one at a time and no value keeps the scope).
    bound = bind_it(scope, None)
    at = spec.at
    for index, item in enumerate(items):
        try:
            bound.item = item
            if spec.when is not None and not _truth(spec.when(bound), spec.when):
                continue
            if spec.key is not None:
                ident = _key_text(spec.key(bound), spec)
            else:
                rid = getattr(item, "id", None)
                ident = str(rid) if isinstance(rid, int) else str(index)
            try:  # at(bound): Expr.__call__, inline (the scope carries the budget)
                point = at.fn(bound)
            except EvalError:
                raise
            except Exception as e:
                raise at.located(e) from None
            out.append((f"{spec.name}:{ident}", spec.role, _point(point, spec), spec.source))
            if len(out) > room:
                raise _TooManyTasks(
                    f"{where} made more than {MAX_TASKS:,} tasks this frame; a team has at most "
                    "16 robots, so all but the first few would be dropped",
                    spec.for_each.location,
                )
        except WorkLimitError:
            raise
        except EvalError as exc:
            errors.append(exc.with_context(f"{where}, item {index + 1}"))
    return out


class _Frame:
    """One frame's analysis in progress: what it found so far, and its errors."""

    def __init__(
        self,
        playbook: Playbook,
        world: World,
        state: DecisionState,
        play: PlayState | None = None,
    ) -> None:
        self.playbook = playbook
        self.world = world
        statics = static_values(playbook, world.field) if playbook.static_definitions else None
        self.scope = Scope(world, playbook.definition_index, state, play=play, statics=statics)
        self.errors: list[RuleError] = []
        self.situation: Situation | None = None
        self.raw: list[_Raw] = []
        self.keeper: _Raw | None = None

    def run(self) -> None:
        """Decisions, then the situation, then its tasks and the keeper's.

        Raises:
            WorkLimitError: The frame's budget ran out.
        """
        scope = self.scope
        # Every expression once (what a frame evaluates at most, but per item), up front.
        scope.budget.spend(self.playbook.size, Location(self.playbook.filename, 1, 1))
        # Decisions are evaluated every frame so that their memory follows the play, used or not.
        for d in self.playbook.decisions:
            try:
                scope[d.name]
            except WorkLimitError:
                raise
            except EvalError as exc:
                self.errors.append(exc)
        for s in self.playbook.situations:
            if s.when is None:
                self.situation = s
                break
            scope.budget.owner, scope.budget.where = s, s.loc  # str(s) names it
            when = s.when
            try:
                try:  # when(scope): Expr.__call__, inline (this scope carries the budget)
                    value = when.fn(scope)
                except EvalError:
                    raise
                except Exception as e:
                    raise when.located(e) from None
                if value is True or (value is not False and _truth(value, when)):
                    self.situation = s
                    break
            except WorkLimitError:
                raise
            except EvalError as exc:
                self.errors.append(exc.with_context(f"situation {s.name!r}, when"))
        if self.situation is not None:
            name = self.situation.name
            for i, spec in enumerate(self.situation.tasks):
                where = f"situation {name!r}, task {i + 1} ({spec.role})"
                self.raw += _expand(spec, scope, where, self.errors, MAX_TASKS - len(self.raw))
        if self.playbook.keeper_task is not None and self.world.us.keeper is not None:
            got = _expand(self.playbook.keeper_task, scope, "keeper", self.errors)
            if got:
                self.keeper = got[0]


def _unique(errors: list[RuleError]) -> tuple[RuleError, ...]:
    """One error per place and message (a failing definition used by several tasks is one
    root cause), at most :data:`MAX_ERRORS` of them plus a count of the rest."""
    unique: dict[tuple[Location | None, str], RuleError] = {}
    for err in errors:
        unique.setdefault((err.location, err.message), err)
    kept = list(unique.values())
    if len(kept) > MAX_ERRORS:
        rest = len(kept) - MAX_ERRORS
        kept = kept[:MAX_ERRORS]
        kept.append(EvalError(f"... and {rest:,} more errors this frame", kept[-1].location))
    return tuple(kept)


def analyze(
    playbook: Playbook,
    world: World,
    *,
    state: DecisionState | None = None,
    play: PlayState | None = None,
) -> Analysis:
    """Runs the game analyzer for our team (``world.us``; mirror the world for the other team).

    Situations are tried in order; the first whose ``when`` is true gives the tasks, in
    priority order. With fewer field players (available robots other than the keeper) than
    tasks, tasks drop from the end and are reported in ``dropped``.

    One :class:`Budget` covers the frame's work. If it runs out (or memory does, or the frame
    makes more than :data:`MAX_TASKS` tasks), the frame stops: its analysis has no tasks and
    one error saying what did too much; the next frame starts afresh with the same rules.

    Args:
        playbook: The compiled rules.
        world: The world from the analysed team's point of view.
        state: Decision memory kept between frames (a fresh one if None: no hysteresis).
        play: Whether the ball is in play and whose rules hold (``ball_in_play`` and
            ``rules_for`` in expressions); default: the world's command seen alone.

    Returns:
        The :class:`Analysis`. Rule errors at run time are collected in ``errors``.
    """
    if state is None:
        state = DecisionState()
    frame = _Frame(playbook, world, state, play)
    try:
        frame.run()
    except EvalError as exc:  # the budget, or too many tasks: the frame stops here
        return _stopped(frame, exc)
    except MemoryError:
        budget = frame.scope.budget
        frame.raw.clear()
        where = budget.where or Location(playbook.filename, 1, 1)
        return _stopped(
            frame, EvalError(f"{budget.owner} ran out of memory (it builds too much)", where)
        )

    seen: dict[str, int] = {}
    tasks: list[TaskInfo] = []
    for key, role, point, source in frame.raw:
        n = seen.get(key, 0) + 1
        seen[key] = n
        tasks.append(TaskInfo(key if n == 1 else f"{key}#{n}", role, point, len(tasks), source))
    keeper_task = None
    if frame.keeper is not None:
        key, role, point, source = frame.keeper
        keeper_task = TaskInfo(key, role, point, -1, source)
    n_players = len(world.us.field_players)
    return Analysis(
        situation=None if frame.situation is None else frame.situation.name,
        tasks=tuple(tasks[:n_players]),
        dropped=tuple(tasks[n_players:]),
        keeper_task=keeper_task,
        errors=_unique(frame.errors),
        decisions=dict(frame.scope._decided),
    )


def _stopped(frame: _Frame, error: EvalError) -> Analysis:
    """The analysis of a frame that stopped on ``error``: no tasks, the error last."""
    return Analysis(
        situation=None if frame.situation is None else frame.situation.name,
        tasks=(),
        dropped=(),
        keeper_task=None,
        errors=(*_unique(frame.errors), error),
        decisions=dict(frame.scope._decided),
    )
