"""Assignment methods side by side (``rolecall compare``): minimax against what teams run.

Every frame is planned once (the analyzer's tasks, the dropped tasks, the cost matrix: what the
board shows); then each method of :mod:`assign.methods` solves that frame's cost matrix, so every
method covers the same tasks. Three sources of frames:

* :func:`compare_log`: a stretch of a recorded match at a rate (hysteresis and the decisions'
  memory carry from frame to frame, as in ``rolecall analyze --log``);
* :func:`compare_scenarios`: each keyframe of scenario files (a sequence runs through one
  planner; a single world is one frame);
* :func:`compare_worlds`: random legal worlds of every referee command in both divisions, as
  ``rolecall audit`` samples them (each world planned fresh, so no switches are counted).

The result is one JSON-ready dict (``rolecall compare --json``)::

    {"methods": [NAME, ...], "unit": "m" | "s", "frames": [{"t": seconds or None,
     "source": "file or world id", "situation": ..., "methods": {NAME: {"bottleneck": x,
     "total": x, "formation_time": seconds, "pairs": [[robot_id, "task_key", cost], ...]}}}],
     "summary": {NAME: {"bottleneck_mean", "bottleneck_p95", "bottleneck_max", "total_mean",
     "formation_time_mean", "formation_time_max", "switches_per_minute",
     "switches_per_minute_no_hysteresis", "differs_from_minimax"}}, "minutes": ...}

Every pair's cost is the cost matrix's entry, in the playbook's cost unit (metres under
``cost: distance``, seconds under ``cost: time``), so each bottleneck (the largest pair cost)
and total (their sum, :func:`math.fsum`) can be recomputed from the pairs.

Metrics:

* **formation time**: seconds until the last assigned robot stops on its task point under the
  motion model (:func:`rules.motion.time_to_reach`, the team's declared limits), whatever the
  playbook's cost: with ``cost: time`` it is the bottleneck;
* **switches**: a robot leaving a task that is still there for another (a task that vanished
  forces every method alike and is not counted), per minute of the frames' time: "with
  hysteresis" runs the playbook's margin over each method's answers (:class:`assign.Hysteresis`
  with that method), "no hysteresis" counts the method's raw answers frame to frame. None for
  random worlds (no time between them);
* **differs from minimax**: the fraction of frames whose pairs differ from ``minimax``'s.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ...assign import Hysteresis
from ...assign.methods import METHODS, solve
from ..geometry import Vec
from ..motion import time_to_reach
from ..planner import FrameResult, Planner
from ..playbook import Playbook
from ..scenario import Scenario
from ..sources.match import MatchLog
from ..world import World
from .commands import ProgressBar
from .logs import analyze_log

__all__ = [
    "METHODS",
    "ComparedFrame",
    "MethodAnswer",
    "compare_frames",
    "compare_log",
    "compare_scenarios",
    "compare_worlds",
    "format_table",
    "method_answer",
    "run_compare",
    "summarize",
]

_PLANNERS_METHOD = {
    "sum": "minimax",
    "sum_squares": "minimax_sum_squares",
    "lexicographic": "minimax_lexicographic",
}
"""The method the planner runs under each tie-break of the playbook (its optimum, and with
its hysteresis the executed assignment: reused, not solved again)."""

Progress = Callable[[int, int], None]
"""Called with (frames done, frames in all, or 0 when not known)."""


@dataclass(frozen=True)
class ComparedFrame:
    """One planned frame, before the methods solve it.

    Attributes:
        t: Seconds (match or sequence time), or None for a random world.
        source: The file, or the random world's id (``seed:division:case:index``).
        result: The planner's frame (tasks, agents, cost matrix).
        seen: The world as the analysed team saw it (that team is ``us`` in it).
        points: The kept tasks' points in ``seen``'s coordinates, in the cost's column order.
    """

    t: float | None
    source: str
    result: FrameResult
    seen: World
    points: tuple[Vec, ...]


def _frame(t: float | None, source: str, result: FrameResult, seen: World) -> ComparedFrame:
    mirror = result.team == "them"  # results come back in our frame; ``seen`` is theirs
    points = tuple(tk.point.mirrored() if mirror else tk.point for tk in result.tasks)
    return ComparedFrame(t, source, result, seen, points)


def _times(frame: ComparedFrame, playbook: Playbook, team: str) -> np.ndarray:
    """Seconds each assigned robot needs to stop on each task point (robots × tasks)."""
    r = frame.result
    if r.cost is not None and r.cost_unit == "s":
        return np.asarray(r.cost)
    by_id = {rb.id: rb for rb in frame.seen.us.all_robots}
    robots = [by_id[i] for i in r.agents]
    if not robots or not frame.points:
        return np.zeros((len(robots), len(frame.points)))
    return time_to_reach(
        [(rb.pos.x, rb.pos.y) for rb in robots],
        [(rb.vel.x, rb.vel.y) for rb in robots],
        [(p.x, p.y) for p in frame.points],
        playbook.motion[team],
    )


def _score(values: list[float]) -> tuple[float, float]:
    return (float(max(values)), math.fsum(values)) if values else (0.0, 0.0)


class _Switches:
    """Counts robots leaving a still-present task for another, frame to frame."""

    def __init__(self) -> None:
        self.count = 0
        self._last: dict[int, str] = {}

    def update(self, assignment: dict[int, str], keys: set[str]) -> None:
        for robot, key in assignment.items():
            before = self._last.get(robot)
            if before is not None and before != key and before in keys:
                self.count += 1
        self._last = assignment

    def reset(self) -> None:
        """A new sequence: the next frame is compared with nothing."""
        self._last = {}


@dataclass(frozen=True)
class MethodAnswer:
    """One method's assignment of one planned frame.

    Attributes:
        method: The method's name.
        assignment: Robot id -> task key.
        bottleneck: Largest pair cost, in the frame's cost unit.
        total: Sum of the pair costs (:func:`math.fsum`).
    """

    method: str
    assignment: dict[int, str]
    bottleneck: float
    total: float


def method_answer(result: FrameResult, method: str) -> MethodAnswer:
    """What ``method`` assigns on ``result``'s tasks and cost matrix (the board's ghosts).

    Raises:
        ValueError: An unknown method.
    """
    keys = [tk.key for tk in result.tasks]
    cost = result.cost
    if cost is None or not np.size(cost):
        solve(method, np.zeros((0, 0)))  # validates the name
        return MethodAnswer(method, {}, 0.0, 0.0)
    rows, cols = solve(method, cost)
    cl = np.asarray(cost).tolist()
    pairs = list(zip(rows.tolist(), cols.tolist(), strict=True))
    b, tot = _score([cl[i][j] for i, j in pairs])
    return MethodAnswer(method, {result.agents[i]: keys[j] for i, j in pairs}, b, tot)


def compare_frames(
    frames: Iterable[ComparedFrame],
    playbook: Playbook,
    *,
    team: str = "us",
    sequence: bool = True,
    methods: Sequence[str] = METHODS,
    progress: Progress | None = None,
    total: int = 0,
    minutes: float | None = None,
) -> dict[str, Any]:
    """Solves every frame by every method; the ``--json`` dict (see the module docstring).

    Args:
        frames: The planned frames, in time order.
        playbook: The rules (its hysteresis margin, cost unit and motion limits).
        team: Whose analyzer planned the frames (its motion limits time the formation).
        sequence: The frames follow each other in time (count switches); False for worlds.
        methods: Which methods; ``minimax`` is always solved (the others are compared to it).
        progress: Called now and then with (frames done, ``total``).
        total: Frames expected, for ``progress`` (0 = unknown).
        minutes: The time the frames span, for the switch rates (default: first to last
            frame time plus one frame's step). A new ``source`` starts a new sequence.
    """
    names = list(dict.fromkeys(["minimax", *methods]))
    own = _PLANNERS_METHOD.get(playbook.tiebreak)  # what the planner itself ran
    held = {m: Hysteresis(margin=playbook.margin, method=m) for m in names} if sequence else {}
    with_h = {m: _Switches() for m in names}
    without_h = {m: _Switches() for m in names}
    out_frames: list[dict[str, Any]] = []
    first_t: float | None = None
    last_t: float | None = None
    last_source: str | None = None
    for n, frame in enumerate(frames):
        if progress is not None and n % 50 == 0:
            progress(n, total)
        if sequence and frame.source != last_source:  # a new sequence: nothing is held
            for m in names:
                held[m].reset()
                with_h[m].reset()
                without_h[m].reset()
            last_source = frame.source
        r = frame.result
        cost = np.zeros((len(r.agents), len(r.tasks))) if r.cost is None else np.asarray(r.cost)
        keys = [tk.key for tk in r.tasks]
        key_set = set(keys)
        agents = list(r.agents)
        times = _times(frame, playbook, team)
        per: dict[str, dict[str, Any]] = {}
        cl = cost.tolist()  # Python floats: what the pairs hold, read at once
        tl = times.tolist()
        agent_row = {a: i for i, a in enumerate(agents)}
        key_col = {k: j for j, k in enumerate(keys)}
        for m in names:
            if m == own:  # the planner solved this one already, and ran its hysteresis
                pairs_ij = sorted(
                    (agent_row[a], key_col[k]) for a, k in r.optimal_assignment.items()
                )
            elif cost.size:
                rows, cols = solve(m, cost)
                pairs_ij = list(zip(rows.tolist(), cols.tolist(), strict=True))
            else:
                pairs_ij = []
            values = [cl[i][j] for i, j in pairs_ij]
            b, tot = _score(values)
            formation = max((tl[i][j] for i, j in pairs_ij), default=0.0)
            pairs = [[agents[i], keys[j], v] for (i, j), v in zip(pairs_ij, values, strict=True)]
            per[m] = {"bottleneck": b, "total": tot, "formation_time": formation, "pairs": pairs}
            if sequence:
                without_h[m].update({agents[i]: keys[j] for i, j in pairs_ij}, key_set)
                if m == own:
                    executed = r.assignment
                else:
                    optimum = ([i for i, _ in pairs_ij], [j for _, j in pairs_ij])
                    step = held[m].update(agents, keys, cost, optimum=optimum)
                    executed = {int(a): str(k) for a, k in step.assignment.items()}
                with_h[m].update(executed, key_set)
        if frame.t is not None:
            first_t = frame.t if first_t is None else first_t
            last_t = frame.t
        out_frames.append(
            {
                "t": frame.t,
                "source": frame.source,
                "situation": r.situation,
                "methods": per,
            }
        )
    if progress is not None:
        progress(len(out_frames), total or len(out_frames))
    if not sequence:
        minutes = None
    elif minutes is None:
        minutes = _minutes(out_frames, first_t, last_t)
    data: dict[str, Any] = {
        "methods": names,
        "unit": playbook.cost_unit,
        "team": team,
        "frames": out_frames,
        "minutes": minutes,
    }
    data["summary"] = summarize(data, with_h, without_h)
    return data


def _minutes(frames: list[dict[str, Any]], first: float | None, last: float | None) -> float:
    """Minutes the frames span: first to last time plus one frame's step (None times: 0)."""
    if first is None or last is None or len(frames) < 2:
        return 0.0
    step = (last - first) / (len(frames) - 1)
    return (last - first + step) / 60.0


def _p95(values: list[float]) -> float:
    return float(np.percentile(values, 95)) if values else 0.0


def summarize(
    data: dict[str, Any],
    with_h: dict[str, Any] | None = None,
    without_h: dict[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    """The per-method summary of a compare result (switch counters from :func:`compare_frames`)."""
    frames = data["frames"]
    minutes = data.get("minutes")
    out: dict[str, dict[str, Any]] = {}
    base = [sorted(map(tuple, f["methods"]["minimax"]["pairs"])) for f in frames]
    for m in data["methods"]:
        rows = [f["methods"][m] for f in frames]
        b = [x["bottleneck"] for x in rows]
        tot = [x["total"] for x in rows]
        ft = [x["formation_time"] for x in rows]
        differs = sum(
            sorted(map(tuple, x["pairs"])) != mm for x, mm in zip(rows, base, strict=True)
        )
        count = len(rows)

        def rate(counters: dict[str, Any] | None, m: str = m) -> float | None:
            if counters is None or not minutes:
                return None
            return counters[m].count / minutes

        out[m] = {
            "bottleneck_mean": float(np.mean(b)) if b else 0.0,
            "bottleneck_p95": _p95(b),
            "bottleneck_max": max(b, default=0.0),
            "total_mean": float(np.mean(tot)) if tot else 0.0,
            "formation_time_mean": float(np.mean(ft)) if ft else 0.0,
            "formation_time_max": max(ft, default=0.0),
            "switches_per_minute": rate(with_h),
            "switches_per_minute_no_hysteresis": rate(without_h),
            "differs_from_minimax": differs / count if count else 0.0,
        }
    return out


# ---------------------------------------------------------------------------------------------
# The three sources of frames


def compare_log(
    playbook: Playbook,
    log: MatchLog | str | os.PathLike[str],
    *,
    us: str,
    team: str = "us",
    start: float | None = None,
    end: float | None = None,
    rate: float = 10.0,
    tracker: str | None = None,
    source: str = "auto",
    methods: Sequence[str] = METHODS,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Every method on every frame of a stretch of a match.

    Args:
        playbook: The rules.
        log: An open :class:`MatchLog`, or a path to open (closed again afterwards).
        us: Our colour or team name.
        team: Whose analyzer: ``us`` or ``them``.
        start: First frame, seconds from the log's start (default 0).
        end: Last frame at most (default: the end).
        rate: Frames per second.
        tracker: With a path: which tracker's positions (source name or uuid); with an open
            log it must be the one the log was opened with.
        source: With a path: ``auto``, ``vision`` or ``tracker``.
        methods: Which methods (``minimax`` always).
        progress: Called now and then with (frames done, frames expected).

    Returns:
        The compare dict, with ``"log"``, ``"us"`` and ``"rate"`` added.

    Raises:
        ValueError: A bad rate or team, an unknown team name, or a tracker the open log does
            not use.
    """
    if not isinstance(log, MatchLog):
        with MatchLog.open(log, source=source, tracker=tracker) as opened:
            return compare_log(
                playbook,
                opened,
                us=us,
                team=team,
                start=start,
                end=end,
                rate=rate,
                methods=methods,
                progress=progress,
            )
    if (
        tracker is not None
        and log.tracker is not None
        and tracker not in (log.tracker.name, log.tracker.uuid)
    ):
        raise ValueError(
            f"the log was opened with tracker {log.tracker.name or log.tracker.uuid!r}, "
            f"not {tracker!r}"
        )
    color = log.resolve_us(us)
    first = 0.0 if start is None else start
    last = log.duration if end is None else min(end, log.duration)
    expected = max(0, int((last - first) * rate) + 1)
    name = str(log.path)
    frames = (
        _frame(frame.t, name, result, frame.world)
        for frame, result in analyze_log(
            log, playbook, us=color, team=team, start=first, end=end, rate=rate
        )
    )
    data = compare_frames(
        frames, playbook, team=team, methods=methods, progress=progress, total=expected
    )
    data.update(log=name, us=color, rate=rate)
    return data


def _scenario_frames(
    scenarios: Iterable[Scenario], playbook: Playbook, team: str
) -> Iterator[ComparedFrame]:
    from ..testing.check import run_timeline

    for sc in scenarios:
        worlds = [kf.world for kf in sc.keyframes] or [sc.world]
        for t, index, result in run_timeline(sc, playbook, team):
            assert index is not None  # keyframes only (no step)
            seen = worlds[index].for_team(team)
            yield _frame(t if sc.keyframes else None, sc.path, result, seen)


def compare_scenarios(
    scenarios: Sequence[Scenario],
    playbook: Playbook,
    *,
    team: str = "us",
    methods: Sequence[str] = METHODS,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Every method on each keyframe of the scenarios (a single world is one frame).

    Switches are counted within each sequence (they run through one planner, as the board
    plays them), per minute of the sequences' keyframe times.
    """
    frames = list(_scenario_frames(scenarios, playbook, team))
    sequence = any(sc.keyframes for sc in scenarios)
    data = compare_frames(
        frames,
        playbook,
        team=team,
        sequence=sequence,
        methods=methods,
        progress=progress,
        total=len(frames),
        minutes=sum(sc.keyframes[-1].t - sc.keyframes[0].t for sc in scenarios if sc.keyframes)
        / 60.0,
    )
    data["scenarios"] = [sc.path for sc in scenarios]
    return data


def compare_worlds(
    playbook: Playbook,
    worlds: int,
    *,
    seed: int = 0,
    team: str = "us",
    methods: Sequence[str] = METHODS,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Every method on ``worlds`` random legal worlds (:mod:`rules.testing.sampling`).

    The worlds are those ``rolecall audit --seed S`` samples: every case (referee command,
    and the set pieces already taken) in both divisions, taken round-robin so that any
    ``worlds`` covers every case as evenly as it can. Each world is planned fresh.
    """
    if worlds < 1:
        raise ValueError(f"worlds must be at least 1, got {worlds}")
    from ..testing.sampling import DIVISIONS, cases, sample_frames

    kinds = len(cases()) * len(DIVISIONS)
    per = -(-worlds // kinds)
    samples = sample_frames(seed, per)  # division by division, case by case, index last
    order = sorted(range(len(samples)), key=lambda k: (k % per, k // per))[:worlds]

    def frames() -> Iterator[ComparedFrame]:
        for k in order:
            s = samples[k]
            result = Planner(playbook, team=team).step(s.world, play=s.play)
            wid = f"{seed}:{s.division}:{s.case}:{k % per}"
            yield _frame(None, wid, result, s.world.for_team(team))

    data = compare_frames(
        frames(),
        playbook,
        team=team,
        sequence=False,
        methods=methods,
        progress=progress,
        total=len(order),
    )
    data.update(seed=seed, worlds=len(order))
    return data


# ---------------------------------------------------------------------------------------------
# The text table


def format_table(data: dict[str, Any]) -> str:
    """The summary as a plain-text table, one row per method, with its units."""
    unit = data["unit"]
    head = [
        "method",
        f"bottleneck mean ({unit})",
        "p95",
        "max",
        f"total mean ({unit})",
        "formation (s)",
        "switches/min",
        "no hysteresis",
        "differs",
    ]
    body = []
    for m in data["methods"]:
        s = data["summary"][m]

        def num(x: float | None, fmt: str = ".3f") -> str:
            return "-" if x is None else format(x, fmt)

        body.append(
            [
                m,
                num(s["bottleneck_mean"]),
                num(s["bottleneck_p95"]),
                num(s["bottleneck_max"]),
                num(s["total_mean"]),
                num(s["formation_time_mean"]),
                num(s["switches_per_minute"], ".1f"),
                num(s["switches_per_minute_no_hysteresis"], ".1f"),
                f"{s['differs_from_minimax']:.1%}",
            ]
        )
    widths = [max(len(row[i]) for row in [head, *body]) for i in range(len(head))]
    lines = [
        "  ".join(
            h.ljust(w) if i == 0 else h.rjust(w)
            for i, (h, w) in enumerate(zip(head, widths, strict=True))
        )
    ]
    lines.append("  ".join("-" * w for w in widths))
    for row in body:
        lines.append(
            "  ".join(
                c.ljust(w) if i == 0 else c.rjust(w)
                for i, (c, w) in enumerate(zip(row, widths, strict=True))
            )
        )
    n = len(data["frames"])
    lines.append("")
    lines.append(
        f"{n} frame{'' if n == 1 else 's'}; bottleneck = longest trip, total = summed trips, "
        f"in {unit}; formation = seconds until the last robot stops on its point; "
        "switches = robots leaving a task still there, per minute (with the playbook's "
        "hysteresis, and without); differs = frames whose pairs differ from minimax's."
    )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# ``rolecall compare`` (the CLI parses, this runs)


class FrameProgress(ProgressBar):
    """``compare`` progress in frames on a terminal (``\r``-updated); silent elsewhere."""

    def __call__(self, done: int, total: int) -> None:
        if not self.due(done, total):
            return
        of = f"/{total}" if total else ""
        self.stream.write(f"\r{self.label}: {done}{of} frames")
        self.stream.flush()

    def finish(self) -> None:
        """Clears the line."""
        if self.tty:
            self.stream.write("\r\x1b[K")
            self.stream.flush()


def run_compare(
    playbook: Playbook,
    *,
    scenarios: Sequence[str] = (),
    log: str | None = None,
    worlds: int | None = None,
    seed: int = 0,
    team: str = "us",
    us: str = "yellow",
    start: float | None = None,
    end: float | None = None,
    rate: float = 10.0,
    tracker: str | None = None,
    source: str = "auto",
    as_json: bool = False,
    quiet: bool = False,
    out: TextIO | None = None,
) -> int:
    """``rolecall compare``: the table (or ``--json``) on scenarios, a log or random worlds.

    Exactly one of ``scenarios``, ``log`` and ``worlds``. Returns the exit status: 0, 1 for a
    file that cannot be read (one ``error:`` line on stderr), 2 for a bad combination.
    """
    from ..scenario import load_scenario
    from ..sources.records import LogFormatError
    from .commands import report_problems

    stdout = out if out is not None else sys.stdout
    given = [bool(scenarios), log is not None, worlds is not None]
    if sum(given) != 1:
        print("error: compare needs SCENARIO files, --log FILE or --worlds N", file=sys.stderr)
        return 2
    if log is None and (start is not None or end is not None or tracker is not None):
        print("error: --from, --to and --tracker need --log", file=sys.stderr)
        return 2
    if not (rate > 0 and math.isfinite(rate)):
        print(
            f"error: --rate must be a positive number of frames per second, not {rate}",
            file=sys.stderr,
        )
        return 2
    progress = FrameProgress("compare", sys.stderr) if not quiet else None
    t0 = time.perf_counter()
    if worlds is not None:
        if worlds < 1:
            print("error: --worlds must be at least 1", file=sys.stderr)
            return 2
        data = compare_worlds(playbook, worlds, seed=seed, team=team, progress=progress)
    elif log is not None:
        bar = ProgressBar(f"indexing {Path(log).name}")
        try:
            match = MatchLog.open(
                log, progress=None if quiet else bar, source=source, tracker=tracker
            )
        except (LogFormatError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        with match:
            if not quiet:
                bar.done(match)
            try:
                data = compare_log(
                    playbook,
                    match,
                    us=us,
                    team=team,
                    start=start,
                    end=end,
                    rate=rate,
                    progress=progress,
                )
            except ValueError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 1
            report_problems(match)
    else:
        loaded = [load_scenario(path) for path in scenarios]  # RuleError: main() reports it
        data = compare_scenarios(loaded, playbook, team=team, progress=progress)
    if progress is not None:
        progress.finish()
    elapsed = time.perf_counter() - t0
    if as_json:
        json.dump(data, stdout, separators=(",", ":"))
        stdout.write("\n")
    else:
        print(format_table(data), file=stdout)
    if not quiet:
        n = len(data["frames"])
        print(f"{n} frames compared in {elapsed:.1f} s", file=sys.stderr)
    return 0
