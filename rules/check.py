"""Headless rule tests: run scenario files' expectations, report what differed.

A scenario's ``expect:`` block is one test. In a sequence, every keyframe with an ``expect:``
is one test, and the keyframes run in order through one planner per team, so hysteresis
carries from frame to frame exactly as it does in the app.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import Location, RuleError
from .planner import FrameResult, Planner
from .playbook import Playbook
from .scenario import Expectation, Scenario, load_scenario


@dataclass(frozen=True)
class Failure:
    """One difference between what a coach expected and what the rules decided."""

    location: Location | None
    message: str

    def __str__(self) -> str:
        if self.location is None:
            return self.message
        return f"{self.location.file}:{self.location.line}: {self.message}"


@dataclass
class CaseResult:
    """The outcome of one expectation."""

    name: str
    location: Location | None
    failures: list[Failure] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.failures


def compare(frame: FrameResult, exp: Expectation) -> list[Failure]:
    """The differences between ``frame`` and the expectation ``exp`` (empty if it holds)."""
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
    if exp.roles is not None:
        for rid, role in exp.roles.items():
            got_role = frame.roles.get(rid)
            if got_role != role:
                what = got_role if got_role is not None else "nothing (no such available robot)"
                fail(f"roles.{rid}", f"roles: robot {rid} expected {role}, got {what}")
    if exp.dropped is not None and len(frame.dropped) != exp.dropped:
        keys = ", ".join(t.key for t in frame.dropped) or "none"
        fail("dropped", f"dropped: expected {exp.dropped} tasks, got {len(frame.dropped)} ({keys})")
    if exp.idle is not None:
        idle = sorted(rid for rid, role in frame.roles.items() if rid not in frame.targets)
        if sorted(exp.idle) != idle:
            fail("idle", f"idle robots: expected {sorted(exp.idle)}, got {idle}")
    for err in frame.errors:
        out.append(Failure(err.location, f"rule error: {err}".replace(f"{err.location}: ", "")))
    return out


def run_frames(
    scenario: Scenario, playbook: Playbook, team: str = "us"
) -> Iterator[tuple[int, FrameResult]]:
    """Runs every frame of ``scenario`` (its keyframes in order) through one planner."""
    planner = Planner(playbook, team=team)
    if scenario.keyframes:
        for i, kf in enumerate(scenario.keyframes):
            yield i, planner.step(kf.world)
    else:
        yield 0, planner.step(scenario.world)


def run_scenario(scenario: Scenario, playbook: Playbook) -> list[CaseResult]:
    """Checks every expectation of ``scenario`` against ``playbook``."""
    name = Path(scenario.path).name
    if not scenario.keyframes:
        results = []
        for exp in scenario.expectations:
            frame = Planner(playbook, team=exp.team).step(scenario.world)
            label = name if len(scenario.expectations) == 1 else f"{name}[{exp.team}]"
            results.append(CaseResult(label, exp.loc, compare(frame, exp)))
        return results
    teams = sorted({e.team for kf in scenario.keyframes for e in kf.expect})
    frames = {team: dict(run_frames(scenario, playbook, team)) for team in teams}
    results = []
    for i, kf in enumerate(scenario.keyframes):
        for exp in kf.expect:
            label = f"{name}[frame {i + 1}{'' if exp.team == 'us' else ', them'}]"
            results.append(CaseResult(label, exp.loc, compare(frames[exp.team][i], exp)))
    return results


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


def check_paths(
    paths: Iterable[str | os.PathLike[str]], playbook: Playbook
) -> tuple[list[CaseResult], list[str]]:
    """Runs every expectation found under ``paths``.

    Returns:
        The results, and the files that were skipped because they hold no ``expect:``.
    """
    results: list[CaseResult] = []
    skipped: list[str] = []
    for path in scenario_files(paths):
        try:
            scenario = load_scenario(path)
        except RuleError as exc:
            loc = exc.location or Location(str(path), 1, 1)
            results.append(
                CaseResult(path.name, loc, [Failure(loc, f"broken scenario: {exc.message}")])
            )
            continue
        if not has_expectations(scenario):
            skipped.append(str(path))
            continue
        results += run_scenario(scenario, playbook)
    return results, skipped


def frame_record(frame: FrameResult, *, t: float | None = None) -> dict[str, Any]:
    """One frame as JSON-ready data (``rolecall analyze --json``)."""
    record: dict[str, Any] = {}
    if t is not None:
        record["t"] = t
    record.update(
        team=frame.team,
        situation=frame.situation,
        decisions=frame.decisions,
        tasks=[_task(t) for t in frame.tasks],
        dropped=[_task(t) for t in frame.dropped],
        keeper_task=None if frame.keeper_task is None else _task(frame.keeper_task),
        assignment={str(k): v for k, v in sorted(frame.assignment.items())},
        roles={str(k): v for k, v in frame.roles.items()},
        bottleneck=round(frame.bottleneck, 6),
        total=round(frame.total, 6),
        optimal_bottleneck=round(frame.optimal_bottleneck, 6),
        optimal_total=round(frame.optimal_total, 6),
        hysteresis="switched" if frame.switched else ("held" if frame.held else "steady"),
        errors=[str(e) for e in frame.errors],
    )
    return record


def _task(t: Any) -> dict[str, Any]:
    return {
        "key": t.key,
        "role": t.role,
        "point": [round(t.point.x, 4), round(t.point.y, 4)],
        "priority": t.priority,
    }


def analyze_json(scenario: Scenario, playbook: Playbook, *, team: str = "us") -> str:
    """``rolecall analyze --json``: one record for a world, a list of records for a sequence."""
    if not scenario.keyframes:
        frame = Planner(playbook, team=team).step(scenario.world)
        return json.dumps(frame_record(frame), indent=2)
    records = [
        frame_record(f, t=scenario.keyframes[i].t) for i, f in run_frames(scenario, playbook, team)
    ]
    return json.dumps(records, indent=2)
