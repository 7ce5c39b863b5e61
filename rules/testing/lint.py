"""``rolecall lint``: run every part of a playbook on sample worlds and report what fails.

Loading a playbook checks what can be checked without a world (syntax, names, roles). What
only shows when an expression runs (a string where a number belongs, an index out of range, a
division by zero) used to surface only when a scenario reached it. The lint evaluates, on each
of a spread of sample worlds (:func:`sample_worlds`: both divisions, every referee command,
full and short-handed teams, the keeper out, the ball in every zone, on a robot, behind the goal
line), every definition, every situation's ``when:``, and every situation's tasks with the
situation *forced* whatever its ``when:`` says (the board lets a coach pick any referee command
in any world). Each run-time error is reported once, at its file:line:column, with where it
first happened.

A part that never runs on any sample world (a situation whose ``when:`` is never true, a task
line that gives no task) is a *note*, not an error: it may be a misspelt name, or a case the
samples do not reach.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from ..analyzer import DecisionState, Scope, analyze
from ..errors import EvalError, Location, RuleError
from ..expr import Expr
from ..geometry import Vec
from ..playbook import Playbook, Situation, TaskSpec
from ..world import (
    DIVISION_A,
    DIVISION_B,
    REFEREE_COMMANDS,
    Ball,
    FieldGeometry,
    Robot,
    Team,
    World,
)

__all__ = ["Finding", "SampleWorld", "lint_playbook", "sample_worlds"]


@dataclass(frozen=True)
class SampleWorld:
    """A world the lint runs the rules on, with a label a coach can recreate it from."""

    label: str
    world: World


@dataclass(frozen=True)
class Finding:
    """One problem the lint found.

    Attributes:
        location: Where in the rules file (file, line, column), if known.
        message: What went wrong.
        severity: ``error`` (a run-time rule error: the lint fails) or ``note`` (a part that
            never ran on the sample worlds).
        context: Where the analyzer was, e.g. ``situation 'stop', task 3 (marker)``.
        first_world: The label of the first sample world it happened on.
        worlds: On how many sample worlds it happened.
    """

    location: Location | None
    message: str
    severity: str = "error"
    context: str | None = None
    first_world: str | None = None
    worlds: int = 1

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def __str__(self) -> str:
        where = f"{self.location}: " if self.location is not None else ""
        kind = "" if self.is_error else "note: "
        extra = []
        if self.context:
            extra.append(f"in {self.context}")
        if self.first_world:
            more = "" if self.worlds <= 1 else f" and {self.worlds - 1} more"
            extra.append(f"on {self.first_world}{more}")
        tail = f" ({'; '.join(extra)})" if extra else ""
        return f"{where}{kind}{self.message}{tail}"


# ---------------------------------------------------------------------------------------------
# Sample worlds


def _team(
    color: str,
    keeper: int | None,
    spots: Sequence[tuple[float, float]],
    out: frozenset[int] = frozenset(),
) -> Team:
    """A team with robots 0, 1, ... at ``spots`` (to the millimetre, as scenario files keep
    them); those in ``out`` are not available."""
    robots = (
        Robot(i, Vec(round(x, 3), round(y, 3)), available=i not in out)
        for i, (x, y) in enumerate(spots)
    )
    return Team(color, keeper, tuple(robots))


def _spread(
    f: FieldGeometry, n: int, *, x0: float, x1: float, seed: int
) -> list[tuple[float, float]]:
    """``n`` spots between ``x0`` and ``x1`` across the width, deterministic, none on another."""
    spots = []
    for i in range(n):
        u = ((i * 0.618 + seed * 0.37) % 1.0) * 0.9 + 0.05
        v = ((i * 0.414 + seed * 0.21) % 1.0) * 0.9 + 0.05
        spots.append((x0 + (x1 - x0) * u, f.half_width * (2 * v - 1) * 0.9))
    return spots


def _layouts(f: FieldGeometry) -> list[tuple[str, Team, Team, Ball, Vec | None]]:
    """Situations every playbook meets, scaled to the field ``f``."""
    hl, hw, n = f.half_length, f.half_width, f.max_robots
    gk_us, gk_them = (-hl + 0.1, 0.0), (hl - 0.1, 0.0)
    us_half = _spread(f, n - 1, x0=-hl + f.defense_depth + 0.2, x1=-0.3, seed=1)
    them_half = _spread(f, n - 1, x0=0.3, x1=hl - f.defense_depth - 0.2, seed=2)
    near_our_goal = _spread(f, n - 1, x0=-hl + f.defense_depth + 0.1, x1=-hl / 3, seed=3)
    near_their_goal = _spread(f, n - 1, x0=hl / 3, x1=hl - f.defense_depth - 0.1, seed=4)
    out: list[tuple[str, Team, Team, Ball, Vec | None]] = []
    # 1. Kick-off shape: both full, ball on the centre spot.
    out.append(
        (
            "full teams, ball at the centre",
            _team("yellow", 0, [gk_us, *us_half]),
            _team("blue", 0, [gk_them, *them_half]),
            Ball(),
            None,
        )
    )
    # 2. They attack: ball inside our defence area, an opponent next to it.
    ball = Vec(-hl + 0.3, 0.2)
    attackers = [(ball.x + 0.25, ball.y + 0.1), *near_our_goal[: n - 2]]
    out.append(
        (
            "their attack, ball in our defence area",
            _team("yellow", 0, [gk_us, *near_our_goal]),
            _team("blue", 0, [gk_them, *attackers]),
            Ball(ball, Vec(-1.0, 0.2)),
            Vec(-hl + 1.0, 0.5),
        )
    )
    # 3. We attack: our robot on the ball in front of their defence area.
    ball = Vec(hl - f.defense_depth - 0.5, -0.4 * hw)
    ours = [(ball.x - 0.1, ball.y), *near_their_goal[: n - 2]]
    out.append(
        (
            "our attack, our robot on the ball in their third",
            _team("yellow", 0, [gk_us, *ours]),
            _team("blue", 0, [gk_them, *near_their_goal]),
            Ball(ball),
            None,
        )
    )
    # 4. Their corner, ball in the corner; placement point set.
    out.append(
        (
            "ball in their corner (left)",
            _team("yellow", 0, [gk_us, *them_half]),
            _team("blue", 0, [gk_them, *them_half[::-1]]),
            Ball(Vec(hl - 0.05, hw - 0.05)),
            Vec(hl - 1.0, hw - 1.0),
        )
    )
    # 5. Our corner, loose ball nobody is near.
    out.append(
        (
            "loose ball in our corner (right)",
            _team("yellow", 0, [gk_us, *us_half]),
            _team("blue", 0, [gk_them, *them_half]),
            Ball(Vec(-hl + 0.05, -hw + 0.05)),
            None,
        )
    )
    # 6. Short-handed: our keeper and one field player against one opponent.
    out.append(
        (
            "short-handed: our keeper and one field player, one opponent",
            _team("yellow", 0, [gk_us, (-1.0, 0.8)]),
            _team("blue", None, [(0.5, -0.5)]),
            Ball(Vec(-0.5, 0.3), Vec(0.5, -0.5)),
            Vec(0.0, 0.0),
        )
    )
    # 7. Our keeper and two others out (cards), they have no keeper; ball behind our goal line.
    out.append(
        (
            "our keeper and two robots out, no keeper for them, ball behind our goal line",
            _team("yellow", 0, [gk_us, *us_half], frozenset({0, 1, 2})),
            _team("blue", None, them_half),
            Ball(Vec(-hl - min(0.2, f.boundary / 2), 0.6 * f.goal_width)),
            None,
        )
    )
    # 8. Both keepers only.
    out.append(
        (
            "only the two keepers",
            _team("yellow", 0, [gk_us]),
            _team("blue", 0, [gk_them]),
            Ball(Vec(1.0, -0.5)),
            None,
        )
    )
    # 9. A crowd on the ball: robots of both teams standing exactly on it, ball on our goal.
    ball = Vec(-hl, 0.0)
    out.append(
        (
            "robots standing on the ball, ball on our goal centre",
            _team("yellow", 0, [gk_us, (ball.x, ball.y), *us_half[: n - 2]]),
            _team("blue", 0, [gk_them, (ball.x, ball.y), *them_half[: n - 2]]),
            Ball(ball),
            ball,
        )
    )
    return out


def sample_worlds(
    divisions: Iterable[FieldGeometry] = (DIVISION_A, DIVISION_B),
    referees: Iterable[str] = REFEREE_COMMANDS,
) -> list[SampleWorld]:
    """A deterministic spread of worlds: every layout, on each division, for each command.

    The layouts: full teams with the ball at the centre; their attack with the ball in our
    defence area; our attack with our robot on the ball; the ball in their corner; a loose
    ball in our corner; short-handed teams; our keeper and two robots out, the ball behind our
    goal line; only the keepers; robots standing exactly on the ball, on our goal centre.
    Some have a ball-placement point, some none (the board allows any command with either).

    Args:
        divisions: Field geometries to lay the worlds out on.
        referees: Referee commands to pair every layout with.
    """
    out = []
    referees = tuple(referees)
    for f in divisions:
        for name, us, them, ball, placement in _layouts(f):
            for ref in referees:
                world = World(
                    field=f, referee=ref, us=us, them=them, ball=ball, placement=placement
                )
                out.append(SampleWorld(f"{f.name}, {ref}, {name}", world))
    return out


# ---------------------------------------------------------------------------------------------
# The lint


class _Collector:
    """Findings keyed by (location, message): each reported once, with a count of worlds."""

    def __init__(self) -> None:
        self._found: dict[tuple[Location | None, str], Finding] = {}
        self._seen_on: dict[tuple[Location | None, str], set[str]] = {}

    def add(self, err: RuleError, label: str, fallback: Location | None) -> None:
        loc = err.location or fallback
        key = (loc, err.message)
        context = err.context if isinstance(err, EvalError) else None
        if key not in self._found:
            self._found[key] = Finding(loc, err.message, "error", context, label, 1)
            self._seen_on[key] = {label}
        elif label not in self._seen_on[key]:
            self._seen_on[key].add(label)
            self._found[key] = replace(self._found[key], worlds=len(self._seen_on[key]))

    def findings(self) -> list[Finding]:
        return list(self._found.values())


def _forced(playbook: Playbook, s: Situation) -> Playbook:
    """``playbook`` with ``s`` as its only situation, applying always."""
    only = replace(s, when=None)
    return replace(playbook, situations=(only,), _situation_index={s.name: only})


def _reads(playbook: Playbook, s: Situation) -> set[str]:
    """Every name the forced situation ``s`` may read, through definitions too."""
    defs = {d.name: d for d in playbook.definitions}
    exprs = [e for t in s.tasks for e in (t.at, t.when, t.for_each, t.key) if e is not None]
    if playbook.keeper_task is not None:
        k = playbook.keeper_task
        exprs += [e for e in (k.at, k.when) if e is not None]
    exprs += [e for d in playbook.definitions if d.kind != "value" for e in d.exprs]
    names: set[str] = set()
    todo = [n for e in exprs for n in e.names]
    while todo:
        n = todo.pop()
        if n in names:
            continue
        names.add(n)
        if n in defs:
            todo += [m for e in defs[n].exprs for m in e.names]
    return names


def _produced(spec: TaskSpec, keys: set[str]) -> bool:
    if spec.for_each is None:
        return any(k == spec.name or k.startswith(spec.name + "#") for k in keys)
    return any(k.startswith(spec.name + ":") for k in keys)


def lint_playbook(
    playbook: Playbook, *, worlds: Iterable[SampleWorld] | None = None
) -> list[Finding]:
    """Runs every part of ``playbook`` on sample worlds; returns what failed, once each.

    On each world: every definition (used or not), every situation's ``when:``, and every
    situation's tasks with the situation forced (its ``when:`` ignored), the keeper's task
    included. Errors are deduplicated by place and message; each keeps the context and the
    first world it happened on, and counts the worlds.

    Args:
        playbook: The compiled rules.
        worlds: The worlds to use (default: :func:`sample_worlds`).

    Returns:
        Errors first (by file position), then notes for situations whose ``when:`` was never
        true and task lines that never gave a task on any world.
    """
    samples = list(sample_worlds() if worlds is None else worlds)
    defs = {d.name: d for d in playbook.definitions}
    forced = {s.name: _forced(playbook, s) for s in playbook.situations}
    # A forced situation whose tasks (and the decisions, and the keeper's task) never read the
    # referee command gives the same answer for every command: run it once per layout.
    by_referee = {s.name: "referee" in _reads(playbook, s) for s in playbook.situations}
    memo: dict[tuple[str, World], tuple[tuple[RuleError, ...], set[str]]] = {}
    found = _Collector()
    when_true: set[str] = set()
    when_failed: set[str] = set()
    reached: set[tuple[str, int]] = set()
    task_when_true: set[tuple[str, int]] = set()
    chosen: set[str] = set()  # situations that applied first on some sample world
    chosen_instead: dict[str, dict[str, None]] = {}  # situation -> the earlier ones that won
    applies_here: set[str] = set()
    for sample in samples:
        world, label = sample.world, sample.label
        scope = Scope(world, defs, DecisionState())
        for d in playbook.definitions:
            try:
                scope[d.name]
            except EvalError as exc:
                found.add(exc, label, d.loc)
        for s in playbook.situations:
            if s.when is None:
                when_true.add(s.name)
                applies_here.add(s.name)
            else:
                try:
                    value = s.when(scope)
                except EvalError as exc:
                    found.add(exc.with_context(f"situation {s.name!r}, when"), label, s.loc)
                    when_failed.add(s.name)
                else:
                    if not isinstance(value, bool):
                        when_failed.add(s.name)
                        found.add(
                            EvalError(
                                f"when: must be true or false, got {type(value).__name__} "
                                f"{value!r}",
                                s.when.location,
                                f"situation {s.name!r}, when",
                            ),
                            label,
                            s.loc,
                        )
                    elif value:
                        when_true.add(s.name)
                        applies_here.add(s.name)
            key = (s.name, world if by_referee[s.name] else replace(world, referee="halt"))
            got = memo.get(key)
            if got is None:
                a = analyze(forced[s.name], world)
                got = a.errors, {t.key for t in (*a.tasks, *a.dropped)}
                memo[key] = got
            errs, keys = got
            for err in errs:
                found.add(err, label, s.loc)
            for i, spec in enumerate(s.tasks):
                if (s.name, i) not in reached and _produced(spec, keys):
                    reached.add((s.name, i))
                if spec.when is not None and spec.for_each is None:
                    try:
                        if spec.when(scope) is True:
                            task_when_true.add((s.name, i))
                    except EvalError:
                        task_when_true.add((s.name, i))  # reported as an error instead
        first = next((s.name for s in playbook.situations if s.name in applies_here), None)
        if first is not None:
            chosen.add(first)
            for name in applies_here:
                if name != first:
                    chosen_instead.setdefault(name, {})[first] = None
        applies_here.clear()
    errors = sorted(found.findings(), key=_order)
    notes: list[Finding] = []
    shadowed = _shadowed(playbook.situations)
    for s in playbook.situations:
        if s.name in shadowed:
            notes.append(shadowed[s.name])
        elif s.name in when_true and s.name not in chosen:
            first = next(iter(chosen_instead.get(s.name, ())), "?")
            notes.append(
                Finding(
                    s.when.location if s.when is not None else s.loc,
                    f"situation {s.name!r} is never chosen on the sample worlds: whenever its "
                    f"when: held, an earlier situation ({first!r}) applied first (move it "
                    "up, or narrow the earlier one)",
                    "note",
                )
            )
        if s.when is not None and s.name not in shadowed.keys() | when_true | when_failed:
            notes.append(
                Finding(
                    s.when.location,
                    f"situation {s.name!r} never applies: its when: was false on every sample "
                    "world (a misspelt name?)",
                    "note",
                )
            )
        failed_here = {f.context for f in errors if f.context}
        for i, spec in enumerate(s.tasks):
            where = f"situation {s.name!r}, task {i + 1} ({spec.role})"
            if (s.name, i) in reached or any(c.startswith(where) for c in failed_here):
                continue
            if (
                spec.when is not None
                and spec.for_each is None
                and (s.name, i) not in task_when_true
            ):
                notes.append(
                    Finding(
                        spec.loc,
                        f"{where} never gave a task on any sample world: its when: never "
                        "holds there (a misspelt name, or a condition that cannot be true?)",
                        "note",
                    )
                )
                continue
            notes.append(
                Finding(
                    spec.loc,
                    f"{where} never gave a task on any sample world "
                    "(its when: always false, or its for_each: always empty)",
                    "note",
                )
            )
    return errors + notes


def _normal(e: Expr) -> str:
    """An expression's text with its spacing, brackets and quotes made uniform (two ``when:``
    that read alike compare equal)."""
    try:
        return ast.dump(ast.parse(e.text.strip(), mode="eval"))
    except SyntaxError:
        return " ".join(e.text.split())


def _shadowed(situations: Sequence[Situation]) -> dict[str, Finding]:
    """Situations no world can reach, because an earlier one always matches first: after a
    situation without ``when:`` or with one that is always true, and after an identical
    ``when:``. Each with a note saying which earlier situation takes its worlds."""
    out: dict[str, Finding] = {}
    catch_all: Situation | None = None
    seen: dict[str, Situation] = {}
    for s in situations:
        loc = s.when.location if s.when is not None else s.loc
        if catch_all is not None:
            why = (
                "has no when:"
                if catch_all.when is None
                else f"has a when: that is always true ({catch_all.when.text.strip()})"
            )
            out[s.name] = Finding(
                loc,
                f"situation {s.name!r} can never apply: the earlier situation "
                f"{catch_all.name!r} (line {catch_all.loc.line}) {why}, so it matches every "
                "world first (situations are tried in order: move the catch-all last)",
                "note",
            )
            continue
        if s.when is None or (s.when.constant and s.when.value is True):
            catch_all = s
            continue
        text = _normal(s.when)
        if text in seen:
            twin = seen[text]
            out[s.name] = Finding(
                loc,
                f"situation {s.name!r} can never apply: the earlier situation {twin.name!r} "
                f"(line {twin.loc.line}) has the same when:, so it matches those worlds first",
                "note",
            )
            continue
        seen[text] = s
    return out


def _order(f: Finding) -> tuple[str, int, int, str]:
    loc = f.location
    return ("", 0, 0, f.message) if loc is None else (loc.file, loc.line, loc.column, f.message)
