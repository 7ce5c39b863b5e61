"""Headless rule tests: run scenario files' expectations, report what differed.

A scenario's ``expect:`` block is one test. In a sequence, every keyframe with an ``expect:``
is one test, and the keyframes run in order through one planner per team, so hysteresis
carries from frame to frame exactly as it does in the app. With ``step`` the planner also runs
on the worlds between keyframes, interpolated as the app plays them back.

A scenario may name its rules (``rules: ../corner.yaml``, relative to the scenario file); a
playbook given by the caller overrides that. Names in ``expect:`` that the rules do not know
(a situation, role or task) are errors with a suggestion, not mismatches.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..costs import robot_costs
from ..errors import EvalError, Location, RuleError, hint
from ..motion import MotionLimits
from ..planner import FrameResult, Planner, standing_robots
from ..playbook import Playbook, load_playbook
from ..scenario import Expectation, NotAScenario, Scenario, load_scenario
from ..sslrules.inplay import BallInPlay, PlayState
from ..world import World
from ..yamlsrc import suggest

DEFAULT_RULES = "the shipped playbook"
"""The label of the default rules in results grouped by rules file."""


@dataclass(frozen=True)
class Failure:
    """One difference between what a coach expected and what the rules decided.

    Attributes:
        location: Where to look: the expectation's key, or the rule that failed.
        message: What differed (or what is wrong).
        kind: ``mismatch`` (the rules decided otherwise) or ``error`` (a rule error at run time,
            a name the rules do not know, a broken file).
    """

    location: Location | None
    message: str
    kind: str = "mismatch"

    def __str__(self) -> str:
        if self.location is None:
            return self.message
        return f"{self.location}: {self.message}"


@dataclass
class CaseResult:
    """The outcome of one expectation.

    Attributes:
        name: The test's name, e.g. ``fig6_sequence.yaml[t=1.5 s]`` (a keyframe by its time).
        location: Where its ``expect:`` block starts.
        failures: What differed; empty when it passed.
        rules: Which rules file it ran against (a path, or :data:`DEFAULT_RULES`).
    """

    name: str
    location: Location | None
    failures: list[Failure] = field(default_factory=list)
    rules: str = DEFAULT_RULES

    @property
    def passed(self) -> bool:
        return not self.failures


# ---------------------------------------------------------------------------------------------
# Names in expect: checked against the rules


def task_names(playbook: Playbook) -> tuple[frozenset[str], frozenset[str]]:
    """The task keys a playbook can give: plain keys, and the bases of ``for_each`` keys.

    Returns:
        ``(plain, each)``: plain keys such as ``defender`` or ``defender.2`` (and the keeper's),
        and bases such as ``marker`` whose tasks are keyed ``marker:<item>``.
    """
    plain: set[str] = set()
    each: set[str] = set()
    specs = [t for s in playbook.situations for t in s.tasks]
    if playbook.keeper_task is not None:
        specs.append(playbook.keeper_task)
    for spec in specs:
        (each if spec.for_each is not None else plain).add(spec.name)
    return frozenset(plain), frozenset(each)


def _known_task(value: str, plain: frozenset[str], each: frozenset[str]) -> bool:
    base = re.sub(r"#\d+$", "", value)  # a clash at run time gets #2
    if base in plain:
        return True
    head, colon, item = base.partition(":")
    return bool(colon) and bool(item) and head in each


def validate_expectations(scenario: Scenario, playbook: Playbook) -> list[RuleError]:
    """The names in ``scenario``'s expectations that ``playbook`` does not know.

    A situation must be one of the playbook's, ``tasks:`` must count roles, and ``roles:``
    must give a role or a task key (``marker:1``, ``defender.2``). Each error is located at
    the name and suggests the closest known one.
    """
    errors: list[RuleError] = []
    situations = [s.name for s in playbook.situations]
    roles = list(playbook.roles)
    plain, each = task_names(playbook)
    exps = list(scenario.expectations) + [e for kf in scenario.keyframes for e in kf.expect]
    for exp in exps:
        locs = exp.key_locs
        if exp.situation is not None and exp.situation not in situations:
            errors.append(
                RuleError(
                    f"expect: unknown situation {exp.situation!r}"
                    f"{suggest(exp.situation, situations)}; the rules' situations are: "
                    + ", ".join(situations),
                    locs.get("situation=", exp.loc),
                )
            )
        for role in exp.tasks or {}:
            if role not in playbook.roles:
                errors.append(
                    RuleError(
                        f"expect.tasks: unknown role {role!r}{suggest(role, roles)}; "
                        "roles are: " + ", ".join(roles),
                        locs.get(f"tasks.{role}", exp.loc),
                    )
                )
        for rid, value in (exp.roles or {}).items():
            if value in playbook.roles or _known_task(value, plain, each):
                continue
            keys = sorted(plain) + [f"{b}:<item>" for b in sorted(each)]
            errors.append(
                RuleError(
                    f"expect.roles: robot {rid}: unknown role or task {value!r}"
                    f"{suggest(value, [*roles, *plain, *each])}; roles are: {', '.join(roles)}; "
                    f"task keys are: {', '.join(keys)}",
                    locs.get(f"roles.{rid}=", exp.loc),
                )
            )
    return errors


# ---------------------------------------------------------------------------------------------
# Comparing one frame with one expectation


def _task_key(frame: FrameResult, rid: int) -> str | None:
    """The key of the task robot ``rid`` carries out this frame (the keeper's too)."""
    key = frame.assignment.get(rid)
    if key is None and frame.keeper_task is not None and rid in frame.targets:
        return frame.keeper_task.key
    return key


def compare(
    frame: FrameResult,
    exp: Expectation,
    playbook: Playbook | None = None,
    *,
    world: World | None = None,
) -> list[Failure]:
    """The differences between ``frame`` and the expectation ``exp`` (empty if it holds).

    Args:
        frame: What the planner decided.
        exp: What the coach expected.
        playbook: The rules the frame came from; it tells a role in ``roles:`` from a task key.
            Without it a ``roles:`` entry holds if it names the robot's role or its task key.
        world: The world the frame was decided on (``standing_clear:`` needs it: where the
            robots stand now).
    """
    out: list[Failure] = []
    locs = exp.key_locs

    def fail(key: str, message: str) -> None:
        out.append(Failure(locs.get(key, exp.loc), message))

    if exp.situation is not None and frame.situation != exp.situation:
        fail(
            "situation",
            f"situation: expected {exp.situation}, "
            f"got {frame.situation or 'none (no situation matched)'}",
        )
    if exp.tasks is not None:
        got = frame.role_counts()
        diffs = [
            f"{role} {exp.tasks.get(role, 0)} -> {got.get(role, 0)}"
            for role in sorted(set(exp.tasks) | set(got))
            if exp.tasks.get(role, 0) != got.get(role, 0)
        ]
        if diffs:
            fail("tasks", "tasks (expected -> got): " + ", ".join(diffs))
    for rid, want in (exp.roles or {}).items():
        got_role = frame.roles.get(rid)
        got_key = _task_key(frame, rid)
        is_role = want in playbook.roles if playbook is not None else want == got_role
        if (got_role if is_role else got_key) == want:
            continue
        if got_role is None:
            what = "nothing (no such available robot)"
        elif is_role or got_key is None or got_key == got_role:
            what = got_role
        else:
            what = f"{got_key} (a {got_role})"
        fail(f"roles.{rid}", f"roles: robot {rid} expected {want}, got {what}")
    if exp.dropped is not None and len(frame.dropped) != exp.dropped:
        keys = ", ".join(t.key for t in frame.dropped) or "none"
        fail("dropped", f"dropped: expected {exp.dropped} tasks, got {len(frame.dropped)} ({keys})")
    if exp.idle is not None:
        idle = sorted(rid for rid, role in frame.roles.items() if rid not in frame.targets)
        if sorted(exp.idle) != idle:
            fail("idle", f"idle robots: expected {sorted(exp.idle)}, got {idle}")
    tol = exp.point_tolerance
    for rid, want_p in (exp.points or {}).items():
        target = frame.targets.get(rid)
        if target is None:
            what = "is not on the field" if rid not in frame.roles else "has no task point (idle)"
            fail(f"points.{rid}", f"points: robot {rid} {what}; expected ({_m(want_p)})")
            continue
        off = math.hypot(target.x - want_p.x, target.y - want_p.y)
        if off > tol:
            fail(
                f"points.{rid}",
                f"points: robot {rid} is sent to ({_m(target)}), expected ({_m(want_p)}) "
                f"within {tol:g} m; {off:.3f} m off",
            )
    state = "switched" if frame.switched else ("held" if frame.held else "steady")
    if exp.held is not None and frame.held != exp.held:
        why = (
            "hysteresis held the roles against a better optimum"
            if frame.held
            else f"the roles were {state}, not held"
        )
        fail("held", f"held: expected {str(exp.held).lower()}, but {why}")
    if exp.switched is not None and frame.switched != exp.switched:
        why = (
            "the roles switched to the optimum"
            if frame.switched
            else f"the roles were {state}, not switched"
        )
        fail("switched", f"switched: expected {str(exp.switched).lower()}, but {why}")
    for err in frame.errors:
        out.append(Failure(err.location, _error_text(err), "error"))
    out += _legality(frame, exp)
    if exp.standing_clear is not None and world is not None:
        out += _standing(world, frame, exp)
    return out


def _standing(world: World, frame: FrameResult, exp: Expectation) -> list[Failure]:
    """``standing_clear:``: whether a robot stands in a zone of the command now."""
    loc = exp.key_locs.get("standing_clear", exp.loc)
    stand = standing_robots(world, frame)
    if exp.standing_clear is False:
        if stand:
            return []
        return [
            Failure(
                loc,
                "standing_clear: expected a robot standing in a zone (standing_clear: false), "
                "but every robot stands clear",
            )
        ]
    out = [Failure(loc, f"standing_clear: {v.message}") for v in stand[:MAX_VIOLATIONS]]
    if len(stand) > MAX_VIOLATIONS:
        out.append(Failure(loc, f"... and {len(stand) - MAX_VIOLATIONS} more robots in a zone"))
    return out


MAX_VIOLATIONS = 8
"""Illegal targets listed per expectation; the rest are counted."""


def _legality(frame: FrameResult, exp: Expectation) -> list[Failure]:
    """``legal:`` (true unless stated): the coach's points, before legalisation, break no rule."""
    loc = exp.key_locs.get("legal", exp.loc)
    vs = frame.violations
    if exp.legal is False:
        if vs:
            return []
        return [
            Failure(
                loc, "legal: expected an illegal frame (legal: false), but no point breaks a rule"
            )
        ]
    out = [
        Failure(loc, f"illegal target (before legalisation): {v.text}") for v in vs[:MAX_VIOLATIONS]
    ]
    if len(vs) > MAX_VIOLATIONS:
        rules = sorted({v.rule for v in vs[MAX_VIOLATIONS:]})
        out.append(
            Failure(
                loc, f"... and {len(vs) - MAX_VIOLATIONS} more illegal targets ({', '.join(rules)})"
            )
        )
    return out


def play_states(scenario: Scenario) -> list[PlayState]:
    """Whose rules hold in each frame of ``scenario``: its keyframes tracked in order by
    :class:`BallInPlay`, or its single world (with its ``ball_in_play:``)."""
    if not scenario.keyframes:
        return [PlayState.of(scenario.world.referee, ball_in_play=scenario.ball_in_play)]
    tracker = BallInPlay()
    return [
        tracker.update(kf.world, kf.t, ball_in_play=kf.ball_in_play) for kf in scenario.keyframes
    ]


def _m(p: Any) -> str:
    return f"{p.x:.3f}, {p.y:.3f}"


def _error_text(err: RuleError) -> str:
    text = f"rule error: {err.message}"
    context = getattr(err, "context", None)
    return f"{text} (in {context})" if context else text


# ---------------------------------------------------------------------------------------------
# Running scenarios


def between_times(scenario: Scenario, index: int, step: float | None) -> list[float]:
    """The times check runs between keyframe ``index - 1`` and keyframe ``index`` of
    ``scenario`` (every ``step`` seconds, the keyframes themselves left out; none when
    ``step`` is None or ``index`` is 0): the one schedule :func:`run_timeline` and ``cut``
    share."""
    if step is None or index == 0:
        return []
    prev = scenario.keyframes[index - 1].t
    n = math.ceil((scenario.keyframes[index].t - prev) / step - 1e-9)
    return [prev + k * step for k in range(1, n)]


def run_timeline(
    scenario: Scenario, playbook: Playbook, team: str = "us", *, step: float | None = None
) -> Iterator[tuple[float, int | None, FrameResult]]:
    """Runs ``scenario`` through one planner: ``(time, keyframe index or None, frame)``.

    Args:
        scenario: A single world (one frame at time 0) or a sequence.
        playbook: The rules.
        team: Whose analyzer.
        step: Seconds between frames: the planner also runs on the worlds between keyframes,
            interpolated as the app plays them back (keyframes themselves always run). None
            runs the keyframes only.
    """
    if step is not None and not (math.isfinite(step) and step > 0):
        raise ValueError(f"step must be a positive number of seconds, got {step!r}")
    planner = Planner(playbook, team=team)
    if not scenario.keyframes:
        yield 0.0, 0, planner.step(scenario.world, play=play_states(scenario)[0])
        return
    frames = scenario.keyframes
    tracker = BallInPlay()  # the frames between keyframes move the ball too
    for i, kf in enumerate(frames):
        for t in between_times(scenario, i, step):
            w = scenario.world_at(t)
            yield t, None, planner.step(w, play=tracker.update(w, t))
        play = tracker.update(kf.world, kf.t, ball_in_play=kf.ball_in_play)
        yield kf.t, i, planner.step(kf.world, play=play)


def run_frames(
    scenario: Scenario, playbook: Playbook, team: str = "us", *, step: float | None = None
) -> Iterator[tuple[int, FrameResult]]:
    """Runs ``scenario`` (its keyframes in order) through one planner: ``(index, frame)``.

    With ``step`` the worlds between keyframes run too (see :func:`run_timeline`), so
    hysteresis sees what the app sees; only the keyframes' frames are yielded.
    """
    for _, index, frame in run_timeline(scenario, playbook, team, step=step):
        if index is not None:
            yield index, frame


def _between_errors(errors: list[tuple[float, RuleError]]) -> list[Failure]:
    """Rule errors of the frames between two keyframes, once each, with the first time."""
    seen: dict[tuple[Location | None, str], Failure] = {}
    for t, err in errors:
        key = (err.location, err.message)
        if key not in seen:
            seen[key] = Failure(err.location, f"{_error_text(err)} at t={t:.2f} s", "error")
    return list(seen.values())


def run_scenario(
    scenario: Scenario,
    playbook: Playbook,
    *,
    step: float | None = None,
    rules: str = DEFAULT_RULES,
) -> list[CaseResult]:
    """Checks every expectation of ``scenario`` against ``playbook``.

    Args:
        scenario: The scenario.
        playbook: The rules to check it with.
        step: For a sequence, also run the interpolated worlds every ``step`` seconds (see
            :func:`run_timeline`); their rule errors fail the next keyframe's test. None: at
            the file's ``rate:`` when it names one, else the keyframes only.
        rules: A label for the rules, kept in each result.

    Returns:
        One result per expectation. If ``expect:`` names a situation, role or task the rules
        do not know, every expectation of the file fails with those errors.
    """
    name = Path(scenario.path).name
    exps = [(None, e) for e in scenario.expectations] + [
        (i, e) for i, kf in enumerate(scenario.keyframes) for e in kf.expect
    ]

    def label(index: int | None, exp: Expectation) -> str:
        if index is None:
            return name if len(scenario.expectations) == 1 else f"{name}[{exp.team}]"
        t = scenario.keyframes[index].t
        return f"{name}[t={t:g} s{'' if exp.team == 'us' else ', them'}]"

    if step is None and scenario.rate is not None:
        step = 1.0 / scenario.rate
    unknown = validate_expectations(scenario, playbook)
    if unknown:
        fails = [Failure(e.location, e.message, "error") for e in unknown]
        return [CaseResult(label(i, e), e.loc, list(fails), rules) for i, e in exps]
    results = []
    if not scenario.keyframes:
        play = play_states(scenario)[0]
        for _, exp in exps:
            frame = Planner(playbook, team=exp.team).step(scenario.world, play=play)
            failures = compare(frame, exp, playbook, world=scenario.world)
            results.append(CaseResult(label(None, exp), exp.loc, failures, rules))
        return results
    teams = sorted({e.team for _, e in exps})
    frames: dict[str, dict[int, FrameResult]] = {}
    between: dict[str, dict[int, list[Failure]]] = {}
    events: dict[str, dict[int, list[tuple[float, str]]]] = {}
    for team in teams:
        frames[team], between[team], events[team] = {}, {}, {}
        pending: list[tuple[float, RuleError]] = []
        seen: list[tuple[float, str]] = []  # switches and holds between two keyframes
        for t, index, frame in run_timeline(scenario, playbook, team, step=step):
            if index is None:
                pending += [(t, e) for e in frame.errors]
                if frame.switched or frame.held:
                    seen.append((t, "switched" if frame.switched else "held"))
                continue
            frames[team][index] = frame
            between[team][index] = _between_errors(pending)
            events[team][index] = seen
            pending, seen = [], []
    for index, exp in exps:
        assert index is not None
        world = scenario.keyframes[index].world
        found = compare(frames[exp.team][index], exp, playbook, world=world)
        failures = between[exp.team][index] + _with_events(found, events[exp.team][index])
        results.append(CaseResult(label(index, exp), exp.loc, failures, rules))
    return results


def _with_events(failures: list[Failure], seen: list[tuple[float, str]]) -> list[Failure]:
    """``failures``, a ``switched:`` or ``held:`` one saying when the roles switched or were
    held in the frames between the keyframes (``check --step``), if they were."""
    if not seen:
        return failures
    parts = []
    for what in ("switched", "held"):
        ts = [round(t, 6) for t, e in seen if e == what]
        if ts:
            when = ", ".join(f"{t:g}" for t in ts) if len(ts) <= 3 else f"{ts[0]:g} to {ts[-1]:g}"
            parts.append(f"{'switched' if what == 'switched' else 'were held'} at t={when} s")
    note = f" (between the keyframes the roles {' and '.join(parts)})"
    return [
        Failure(f.location, f.message + note, f.kind)
        if f.message.startswith(("switched:", "held:"))
        else f
        for f in failures
    ]


def has_expectations(scenario: Scenario) -> bool:
    return bool(scenario.expectations) or any(kf.expect for kf in scenario.keyframes)


def scenario_files(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The scenario files named by ``paths``: files as given, folders searched for ``*.yaml``."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            files += sorted(
                q for q in p.rglob("*") if q.suffix in (".yaml", ".yml") and q.is_file()
            )
        else:
            files.append(p)
    return files


class RulesCache:
    """Loads each rules file once; remembers load errors too.

    Args:
        override: A playbook that every scenario uses, whatever its ``rules:`` says.
        override_label: How results name the override (its file).
    """

    def __init__(self, override: Playbook | None = None, override_label: str = "") -> None:
        self.override = override
        self.override_label = override_label or (override.filename if override else "")
        self._cache: dict[str, Playbook | RuleError] = {}

    def load(self, path: Path | None) -> Playbook | RuleError:
        """The playbook at ``path`` (the shipped one for None), or the error loading it."""
        key = "" if path is None else os.path.normpath(str(path))
        cached = self._cache.get(key)
        if cached is None:
            try:
                cached = load_playbook(None if path is None else key)
            except RuleError as exc:
                cached = exc
            self._cache[key] = cached
        return cached

    def for_scenario(self, scenario: Scenario) -> tuple[str, Playbook | RuleError]:
        """The rules ``scenario`` is checked with: ``(label, playbook or load error)``.

        The override wins; else the scenario's ``rules:`` (a load error is located at that key
        when the file cannot be read); else the shipped playbook.
        """
        if self.override is not None:
            return self.override_label, self.override
        path = scenario.rules_path
        if path is None:
            return DEFAULT_RULES, self.load(None)
        label = os.path.normpath(str(path))
        got = self.load(path)
        if isinstance(got, RuleError) and not path.is_file():
            # Cannot read it at all: point at the scenario's rules: key.
            return label, RuleError(
                f"rules: {scenario.rules!r} ({label}): {got.message}{rules_hint(path)}",
                scenario.rules_loc or got.location,
            )
        return label, got


def rules_hint(path: Path) -> str:
    """`` (did you mean 'base_rules.yaml'?)`` for a rules file that is not there: the closest
    YAML file in its folder, or the list of them when there are few; empty when none."""
    folder = path.parent
    try:
        names = sorted(p.name for p in folder.iterdir() if p.suffix in (".yaml", ".yml"))
    except OSError:
        return ""
    return hint(path.name, tuple(names), "YAML files there")


def missing_rules(scenario: Scenario) -> RuleError | None:
    """The error for a scenario whose ``rules:`` names no file, located at that key (with a
    did-you-mean among the folder's YAML files); None when it names one, or none at all."""
    path = scenario.rules_path
    if path is None or path.exists():
        return None
    return RuleError(
        f"rules: {scenario.rules!r} ({os.path.normpath(str(path))}): no such file"
        f"{rules_hint(path)}",
        scenario.rules_loc or Location(str(scenario.path), 1, 1),
    )


def check_scenario(
    scenario: Scenario, cache: RulesCache, *, step: float | None = None
) -> list[CaseResult]:
    """Checks one scenario with the rules ``cache`` gives it (:meth:`RulesCache.for_scenario`)."""
    label, playbook = cache.for_scenario(scenario)
    if isinstance(playbook, RuleError):
        fail = Failure(playbook.location, f"broken rules: {playbook.message}", "error")
        exps = list(scenario.expectations) + [e for kf in scenario.keyframes for e in kf.expect]
        name = Path(scenario.path).name
        return [CaseResult(name, exps[0].loc if exps else None, [fail], label)]
    return run_scenario(scenario, playbook, step=step, rules=label)


def check_paths(
    paths: Iterable[str | os.PathLike[str]],
    playbook: Playbook | None = None,
    *,
    step: float | None = None,
    rules_label: str = "",
    playbooks: list[RuleError] | None = None,
) -> tuple[list[CaseResult], list[str]]:
    """Runs every expectation found under ``paths``.

    Args:
        paths: Scenario files and folders.
        playbook: Rules for every scenario (``--rules``); None lets each scenario name its
            own (``rules:``), else the shipped playbook. Each rules file is loaded once.
        step: See :func:`run_timeline`.
        rules_label: How results name ``playbook`` (default: its file name).
        playbooks: Filled with why each rules file given by name was skipped (when given; a
            list, or None: such a file is a failing result saying to give it with ``--rules``).

    Returns:
        The results (each knows its rules file, :attr:`CaseResult.rules`), and the files that
        were skipped: they hold no ``expect:``, or they are rules files found in a folder, or
        given by name (a shell glob) when ``playbooks`` is a list.
    """
    cache = RulesCache(playbook, rules_label)
    results: list[CaseResult] = []
    skipped: list[str] = []
    for given in map(Path, paths):
        for path in scenario_files([given]):
            if str(path) in skipped:
                continue  # named twice (a glob and its folder): skipped once
            try:
                _check_file(path, given.is_dir() or playbooks is not None, cache, step, results)
            except _Skipped as exc:
                skipped.append(str(path))
                if playbooks is not None and not given.is_dir() and exc.error is not None:
                    playbooks.append(exc.error)
    return results, skipped


class _Skipped(Exception):
    """A file that is no test: no ``expect:``, or a rules file (``error`` says so)."""

    def __init__(self, error: RuleError | None = None) -> None:
        super().__init__()
        self.error = error


def _check_file(
    path: Path,
    found_in_folder: bool,
    cache: RulesCache,
    step: float | None,
    results: list[CaseResult],
) -> None:
    """Checks one file into ``results``.

    Raises:
        _Skipped: The file is no test.
    """
    try:
        scenario = load_scenario(path)
    except NotAScenario as exc:
        if found_in_folder:  # a rules file beside the scenarios that name it: not a test
            raise _Skipped(exc) from None
        error: RuleError = exc
    except RuleError as exc:
        error = exc
    else:
        if not has_expectations(scenario):
            raise _Skipped()
        results.extend(check_scenario(scenario, cache, step=step))
        return
    loc = error.location or Location(str(path), 1, 1)
    results.append(
        CaseResult(path.name, loc, [Failure(loc, f"broken scenario: {error.message}", "error")], "")
    )


# ---------------------------------------------------------------------------------------------
# rolecall analyze

_TASK_CONTEXT = re.compile(
    r"^situation '(?P<situation>[^']+)', task (?P<task>\d+) \((?P<role>[^)]+)\)"
    r"(?:, item (?P<item>\d+))?$"
)


def failed_tasks(frame: FrameResult) -> list[dict[str, Any]]:
    """The task lines that failed this frame (their tasks are missing from the frame).

    Each entry: ``situation``, ``task`` (its 1-based place in the situation), ``role``,
    ``item`` (1-based, for a ``for_each`` item, else None), ``error`` (file:line:column:
    message). The keeper's task is ``{"situation": None, "task": "keeper", ...}``. Errors in a
    situation's ``when:`` or in a decision are not tasks; they are in ``frame.errors``.
    """
    out: list[dict[str, Any]] = []
    for err in frame.errors:
        context = err.context if isinstance(err, EvalError) else None
        if context is None:
            continue
        error = f"{err.location}: {err.message}" if err.location else err.message
        if context == "keeper":
            role = frame.keeper_task.role if frame.keeper_task else None
            out.append(
                {"situation": None, "task": "keeper", "role": role, "item": None, "error": error}
            )
            continue
        m = _TASK_CONTEXT.match(context)
        if m is None:
            continue
        out.append(
            {
                "situation": m["situation"],
                "task": int(m["task"]),
                "role": m["role"],
                "item": None if m["item"] is None else int(m["item"]),
                "error": error,
            }
        )
    return out


def frame_record(
    frame: FrameResult,
    *,
    t: float | None = None,
    world: World | None = None,
    limits: MotionLimits | None = None,
) -> dict[str, Any]:
    """One frame as JSON-ready data (``rolecall analyze --json``).

    ``world`` (the one the frame was decided on) and ``limits`` (the team's motion limits)
    give each robot's distance and, under ``cost: time``, its speed profile in ``costs``;
    ``world`` also gives the robots standing in a zone now (``standing``).
    """
    record: dict[str, Any] = {}
    if t is not None:
        record["t"] = t
    record.update(
        team=frame.team,
        situation=frame.situation,
        decisions=frame.decisions,
        tasks=[_task(t) for t in frame.tasks],
        dropped=[_task(t) for t in frame.dropped],
        failed=failed_tasks(frame),
        keeper_task=None if frame.keeper_task is None else _task(frame.keeper_task),
        stand_in_keeper=frame.stand_in_keeper,
        assignment={str(k): v for k, v in sorted(frame.assignment.items())},
        optimal_assignment={str(k): v for k, v in sorted(frame.optimal_assignment.items())},
        roles={str(k): v for k, v in frame.roles.items()},
        bottleneck=round(frame.bottleneck, 6),
        total=round(frame.total, 6),
        optimal_bottleneck=round(frame.optimal_bottleneck, 6),
        optimal_total=round(frame.optimal_total, 6),
        cost_unit=frame.cost_unit,
        hysteresis="switched" if frame.switched else ("held" if frame.held else "steady"),
        errors=[str(e) for e in frame.errors],
        costs=[c.describe() for c in robot_costs(frame, world, limits)],
    )
    record.update(_rulebook_record(frame))
    if world is not None:
        record["standing"] = [v.describe() for v in standing_robots(world, frame)]
    return record


def _rulebook_record(frame: FrameResult) -> dict[str, Any]:
    """The rulebook's part of a frame record: play state, moved points, violations."""
    play = frame.play
    return {
        "ball_in_play": None if play is None else play.in_play,
        "rules_for": None if play is None else play.rules_for,
        "legal": frame.legal,
        "violations": [v.describe() for v in frame.violations],
        "moved": [m.describe() for m in frame.moves.values() if m.moved],
        "holding": {str(r): m.describe() for r, m in sorted(frame.holding.items())},
        "unresolved": [v.describe() for v in frame.unresolved],
        "blocked": [v.describe() for v in frame.blocked],
    }


def _task(t: Any) -> dict[str, Any]:
    return {
        "key": t.key,
        "role": t.role,
        "point": [round(t.point.x, 4), round(t.point.y, 4)],
        "priority": t.priority,
    }


def analyze_records(
    scenario: Scenario, playbook: Playbook, *, team: str = "us"
) -> list[tuple[FrameResult, dict[str, Any]]]:
    """Every keyframe of ``scenario`` (or its one world) with its JSON record."""
    timed = bool(scenario.keyframes)
    limits = playbook.motion[team]
    out = []
    for t, i, f in run_timeline(scenario, playbook, team):
        world = scenario.keyframes[i].world if timed and i is not None else scenario.world
        out.append((f, frame_record(f, t=t if timed else None, world=world, limits=limits)))
    return out


def analyze_json(scenario: Scenario, playbook: Playbook, *, team: str = "us") -> str:
    """``rolecall analyze --json``: one record for a world, a list of records for a sequence."""
    records = [rec for _, rec in analyze_records(scenario, playbook, team=team)]
    return json.dumps(records if scenario.keyframes else records[0], indent=2)
