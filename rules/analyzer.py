"""The game analyzer: a playbook and a world in, the situation and its tasks out.

Definitions are evaluated lazily, once per frame, so a failing definition only affects the
tasks that use it. Decisions (``rank`` and ``choose`` definitions) remember last frame's
answer in a :class:`DecisionState` and change it only when beaten by their margin.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from .budget import Budget
from .errors import EvalError, Location, RuleError
from .geometry import Vec
from .playbook import Definition, Playbook, TaskSpec
from .scopes import bind_it
from .world import World


@dataclass(frozen=True)
class TaskInfo:
    """One task of a frame.

    Attributes:
        key: Stable key, e.g. ``marker:3``: the same task keeps its key across frames.
        role: Role name.
        point: Target point (in the analysed team's frame inside the analyzer).
        priority: 0 is the most important; tasks drop from the end.
    """

    key: str
    role: str
    point: Vec
    priority: int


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


class _Failed:
    __slots__ = ("error",)

    def __init__(self, error: EvalError) -> None:
        self.error = error


class Scope(Mapping[str, Any]):
    """The names an expression sees: the world's, then the playbook's definitions (lazy)."""

    __slots__ = ("_decided", "_defs", "_memo", "_names", "_state", "budget")

    def __init__(self, world: World, defs: dict[str, Definition], state: DecisionState) -> None:
        self._memo: dict[str, Any] = world.expression_names()
        self._names = tuple(self._memo)
        self._defs = defs
        self._state = state
        self._decided: dict[str, str] = {}
        # Work left this frame: for_each items, ranked items and by=/where=/to= items share it.
        self.budget = Budget()

    def __getitem__(self, name: str) -> Any:
        value = self._memo.get(name, _MISSING)
        if value is _MISSING:
            d = self._defs.get(name)
            if d is None:
                raise KeyError(name)
            try:
                value = self._evaluate(d)
            except EvalError as exc:
                value = _Failed(
                    exc.with_context(f"definition {name!r}") if exc.context is None else exc
                )
            self._memo[name] = value
        if type(value) is _Failed:
            raise value.error
        return value

    def __iter__(self) -> Iterator[str]:
        yield from self._names
        yield from self._defs

    def __len__(self) -> int:
        return len(self._names) + len(self._defs)

    def _evaluate(self, d: Definition) -> Any:
        if d.kind == "value":
            assert d.expr is not None
            return d.expr(self)
        if d.kind == "choose":
            return self._choose(d)
        return self._rank(d)

    def _number(self, value: Any, d: Definition, what: str, expr: Any) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise EvalError(f"{what} must be a finite number, got {value!r}", expr.location)
        return float(value)

    def _choose(self, d: Definition) -> str:
        scores = {
            name: self._number(e(self), d, f"score of option {name!r}", e) for name, e in d.options
        }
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
            raise EvalError(f"rank: needs a list, got {type(items).__name__}", d.expr.location)
        by = d.by
        metric = [self._number(by(bind_it(self, it)), d, "rank metric (by:)", by) for it in items]
        ids = [_identity(it, i) for i, it in enumerate(items)]
        previous = self._state.orders.get(d.name, [])
        prev_pos = {key: i for i, key in enumerate(previous)}
        # Start from last frame's order (newcomers after, by metric), then let an item move
        # ahead of another only when its metric is smaller by more than the margin.
        order = sorted(
            range(len(items)), key=lambda i: (prev_pos.get(ids[i], len(prev_pos)), metric[i])
        )
        for a in range(1, len(order)):
            j = a
            while j > 0 and metric[order[j]] < metric[order[j - 1]] - d.margin:
                order[j - 1], order[j] = order[j], order[j - 1]
                j -= 1
        self._state.orders[d.name] = [ids[i] for i in order]
        return [items[i] for i in order]


_MISSING = object()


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
    if isinstance(value, Vec):
        p = value
    elif isinstance(getattr(value, "pos", None), Vec):
        p = value.pos
    else:
        raise EvalError(
            f"at: must give a point (x, y), got {type(value).__name__}", spec.at.location
        )
    if not (math.isfinite(p.x) and math.isfinite(p.y)):
        raise EvalError(f"at: gave a point that is not finite: ({p.x}, {p.y})", spec.at.location)
    return Vec(float(p.x), float(p.y))


def _truth(value: Any, expr: Any) -> bool:
    if not isinstance(value, bool):
        raise EvalError(
            f"when: must be true or false, got {type(value).__name__} {value!r}", expr.location
        )
    return value


def _key_text(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)


def _expand(
    spec: TaskSpec, scope: Scope, where: str, errors: list[RuleError]
) -> list[tuple[str, str, Vec]]:
    """The (key, role, point) tasks one task line gives; errors are collected, not raised."""
    out: list[tuple[str, str, Vec]] = []
    try:
        if spec.for_each is None:
            if spec.when is not None and not _truth(spec.when(scope), spec.when):
                return out
            out.append((spec.name, spec.role, _point(spec.at(scope), spec)))
            return out
        items = spec.for_each(scope)
        if not isinstance(items, list):
            raise EvalError(
                f"for_each: needs a list, got {type(items).__name__}", spec.for_each.location
            )
    except EvalError as exc:
        errors.append(exc.with_context(where))
        return out
    for index, item in enumerate(items):
        try:
            bound = bind_it(scope, item)
            if spec.when is not None and not _truth(spec.when(bound), spec.when):
                continue
            if spec.key is not None:
                ident = _key_text(spec.key(bound))
            else:
                rid = getattr(item, "id", None)
                ident = str(rid) if isinstance(rid, int) else str(index)
            out.append((f"{spec.name}:{ident}", spec.role, _point(spec.at(bound), spec)))
        except EvalError as exc:
            errors.append(exc.with_context(f"{where}, item {index + 1}"))
    return out


def analyze(playbook: Playbook, world: World, *, state: DecisionState | None = None) -> Analysis:
    """Runs the game analyzer for our team (``world.us``; mirror the world for the other team).

    Situations are tried in order; the first whose ``when`` is true gives the tasks, in
    priority order. With fewer field players (available robots other than the keeper) than
    tasks, tasks drop from the end and are reported in ``dropped``.

    Args:
        playbook: The compiled rules.
        world: The world from the analysed team's point of view.
        state: Decision memory kept between frames (a fresh one if None: no hysteresis).

    Returns:
        The :class:`Analysis`. Rule errors at run time are collected in ``errors``.
    """
    if state is None:
        state = DecisionState()
    defs = {d.name: d for d in playbook.definitions}
    scope = Scope(world, defs, state)
    errors: list[RuleError] = []
    # Decisions are evaluated every frame so that their memory follows the play, used or not.
    for d in playbook.definitions:
        if d.kind != "value":
            try:
                scope[d.name]
            except EvalError as exc:
                errors.append(exc)

    situation = None
    for s in playbook.situations:
        if s.when is None:
            situation = s
            break
        try:
            if _truth(s.when(scope), s.when):
                situation = s
                break
        except EvalError as exc:
            errors.append(exc.with_context(f"situation {s.name!r}, when"))

    raw: list[tuple[str, str, Vec]] = []
    if situation is not None:
        for i, spec in enumerate(situation.tasks):
            raw += _expand(
                spec, scope, f"situation {situation.name!r}, task {i + 1} ({spec.role})", errors
            )
    seen: dict[str, int] = {}
    tasks: list[TaskInfo] = []
    for key, role, point in raw:
        n = seen.get(key, 0) + 1
        seen[key] = n
        tasks.append(TaskInfo(key if n == 1 else f"{key}#{n}", role, point, len(tasks)))

    keeper_task = None
    keeper = world.us.keeper
    if playbook.keeper_task is not None and keeper is not None:
        got = _expand(playbook.keeper_task, scope, "keeper", errors)
        if got:
            key, role, point = got[0]
            keeper_task = TaskInfo(key, role, point, -1)

    # One root cause (a failing definition used by several tasks) is reported once per frame.
    unique: dict[tuple[Location | None, str], RuleError] = {}
    for err in errors:
        unique.setdefault((err.location, err.message), err)
    n_players = len(world.us.field_players)
    return Analysis(
        situation=None if situation is None else situation.name,
        tasks=tuple(tasks[:n_players]),
        dropped=tuple(tasks[n_players:]),
        keeper_task=keeper_task,
        errors=tuple(unique.values()),
        decisions=dict(scope._decided),
    )
