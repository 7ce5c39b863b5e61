"""Where a frame's time goes: the expression evaluator, the library functions, the rest.

Run with ``rolecall bench`` (after the full-frame tables) or ``python -m rolecall.app.bench.floor``.

An analysis runs the playbook's expressions (the evaluator: :mod:`rules.expr`'s closures) and
the library functions they call (``spread``, ``mark``, ``circle``, ``outside``, ...: plain
Python on numbers and shapes, :mod:`rules.expr.library`). To split the two, a second copy of
the playbook is compiled with the library functions wrapped to record their arguments; that
copy analyses the same worlds, and the calls it made are replayed alone, timed without the
evaluator around them. The frame and the analysis are timed on the usual playbook, as the
full-frame and log-analysis tables time them, in passes of their own.

The split is what no faster evaluator can change: ``floor`` = library + rest is the frame an
evaluator that cost nothing would leave. It errs low, in the goals' favour: the functions that
take a special-form argument (``map``, ``filter``, ``min``, ``max``, ``sorted``, ``count``,
``any``, ``all``: they run the evaluator per item) are not wrapped and count as the
evaluator's, their own work included, as do the calls the evaluator computes in line (``dist``
of two points, ``min``/``max`` of two numbers); the replay runs warm, each frame's calls one
after the other (its loop adds well under a microsecond a frame).

Two tables: the full-frame table's random worlds (:func:`measure`), and a synthetic match read
from its log as ``rolecall analyze --log`` reads it, for each team (:func:`measure_log`), where
the reader counts too.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import statistics
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from ...rules.analyzer import DecisionState, analyze
from ...rules.expr.library import FUNCTIONS
from ...rules.planner import Planner
from ...rules.playbook import Playbook, load_playbook
from ...rules.review.ball_in_play import LogPlay
from ...rules.review.logs import analyze_log, team_frames
from ...rules.sources.match import MatchLog
from ...rules.sources.synth import Synth, write_log
from ...rules.sslrules.inplay import PlayState
from ...rules.world import World
from .frame import LSA_BATCH, REFEREES, lsa_sample, situation
from .logs import ANALYSES, GOAL_REAL_TIME, RATE
from .table import Cell, Table, print_tables, render
from .timing import timed

__all__ = [
    "Call",
    "main",
    "measure",
    "measure_log",
    "reach_verdict",
    "recording",
    "replay",
    "tables",
]

LOG_RATE = RATE
"""Frames per second of the match's analysis (the log-analysis table's)."""

Call = tuple[Callable[..., Any], tuple[Any, ...], Any]
"""One recorded library call: the function's own implementation, its arguments, its result."""

WARMUP = 10
"""Frames of each situation run untimed first (the field's static definitions, caches)."""


@contextlib.contextmanager
def recording(sink: list[list[Call]]) -> Iterator[None]:
    """Within the block, playbooks compiled call library functions that record themselves.

    Every library function without special-form arguments is replaced by a wrapper that calls
    the implementation and appends ``(impl, args, result)`` to ``sink[-1]`` (when ``sink`` is
    not empty: the caller appends a list per frame); the registry is restored when the block
    ends, however it ends. Playbooks compiled inside keep their wrappers (the compiled closures
    hold them); every other playbook is untouched. The registry is shared by the process: no
    other thread may compile a playbook meanwhile (the bench runs on one).
    """
    saved = dict(FUNCTIONS)

    def wrap(impl: Callable[..., Any]) -> Callable[..., Any]:
        def recorded(*args: Any) -> Any:
            result = impl(*args)
            if sink:
                sink[-1].append((impl, args, result))
            return result

        return recorded

    try:
        for name, f in saved.items():
            if not any(p.lazy for p in f.params):
                FUNCTIONS[name] = dataclasses.replace(f, impl=wrap(f.impl))
        yield
    finally:
        FUNCTIONS.clear()
        FUNCTIONS.update(saved)


def replay(calls: list[Call]) -> float:
    """Seconds to make ``calls`` again, one after the other (their results are dropped)."""
    t0 = time.perf_counter()
    for impl, args, _ in calls:
        impl(*args)
    return time.perf_counter() - t0


def record(
    recorder: Planner, sink: list[list[Call]], worlds: Iterable[tuple[World, PlayState | None]]
) -> list[list[Call]]:
    """The library calls ``recorder`` (a planner on a playbook compiled in :func:`recording`
    with ``sink``) makes analysing each world, a list per world."""
    out: list[list[Call]] = []
    for world, play in worlds:
        sink.append([])
        try:
            recorder.analyze(world, play=play)
        finally:
            out.append(sink.pop())
    return out


def measure(rules: str | None = None, *, frames: int = 400, seed: int = 7) -> Table:
    """The split of the frame in each referee situation (medians over its frames).

    Three passes over a situation's worlds: its library calls recorded (untimed); the analysis
    and the frame timed in turn on each world, with the plain LSA samples beside them, as the
    full-frame table times them; the recorded calls replayed, frame by frame.

    Args:
        rules: The rules file (None: the shipped playbook).
        frames: Frames per situation (the first :data:`WARMUP` untimed).
        seed: The worlds' seed (the full-frame table's worlds with the same one).

    Raises:
        ValueError: ``frames`` leaves none timed after the warm-up.
    """
    if frames <= WARMUP:
        raise ValueError(f"frames must be more than the {WARMUP} warm-up frames, got {frames}")
    playbook = load_playbook(rules)
    recorder, sink = recording_playbook(rules)
    table = Table(
        "Where the frame's time goes: evaluator, library functions, the rest (default playbook,"
        " Division A, 11 a side)",
        {
            "situation (referee)": "",
            "frame": "µs",
            "analyze": "µs",
            "evaluator": "µs",
            "library": "µs",
            "rest": "µs",
            "floor": "µs",
            "LSA": "µs",
            "floor x LSA": "x",
            "calls": "",
        },
        notes=[
            "frame = Planner.step with the rulebook and analyze = the analysis alone, timed in "
            "turn on the same worlds as in the full-frame table; library = the library calls "
            "that analysis made (spread, mark, circle, outside, ...), recorded by a copy of the "
            "playbook and replayed alone; evaluator = analyze - library; rest = frame - "
            "analyze (rulebook, cost matrix, assignment, hysteresis); calls = library calls a "
            "frame. Medians over each situation's frames.",
            "floor = library + rest: the frame if the expression evaluator cost nothing (it "
            "errs low: the functions with a special-form argument, map, filter, min, max, "
            "sorted, count, any, all, and the calls the evaluator makes in line count as the "
            "evaluator's); floor x LSA = floor / LSA (issue 22's goal for the frame: <= 100).",
        ],
    )
    for referee in REFEREES:
        worlds, mats = situation(referee, frames=frames, seed=seed)
        calls = record(Planner(recorder), sink, ((w, None) for w in worlds))
        planner = Planner(playbook)
        state = DecisionState()
        t_an, t_frame, t_lsa = [], [], []
        for k, w in enumerate(worlds):  # in turn: the machine's load hits them alike
            t0 = time.perf_counter()
            analyze(playbook, w, state=state)
            t1 = time.perf_counter()
            planner.step(w)
            t2 = time.perf_counter()
            t_an.append(t1 - t0)
            t_frame.append(t2 - t1)
            t_lsa.append(lsa_sample(mats[k * LSA_BATCH : (k + 1) * LSA_BATCH]))
        t_lib = [replay(c) for c in calls]
        frame, an, lib, lsa = (
            statistics.median(t[WARMUP:]) * 1e6 for t in (t_frame, t_an, t_lib, t_lsa)
        )
        floor = lib + frame - an
        table.add(
            {
                "situation (referee)": referee,
                "frame": frame,
                "analyze": an,
                "evaluator": an - lib,
                "library": lib,
                "rest": frame - an,
                "floor": floor,
                "LSA": lsa,
                "floor x LSA": floor / lsa,
                "calls": round(statistics.median(len(c) for c in calls[WARMUP:])),
            }
        )
    return table


def recording_playbook(rules: str | None) -> tuple[Playbook, list[list[Call]]]:
    """The playbook compiled with recording library functions (:func:`recording`), and the
    list its calls go to (what :func:`record` takes)."""
    sink: list[list[Call]] = []
    with recording(sink):
        playbook = load_playbook(rules)
    return playbook, sink


def measure_log(rules: str | None = None, *, seconds: float = 30.0) -> Table:
    """The split of a log frame for each team's analysis, on a synthetic match.

    Passes over the match, each on its own as the log-analysis table times them: the whole
    analysis as ``rolecall analyze --log`` runs it (:func:`rules.review.logs.analyze_log`),
    the same frames read and analysed only (a planner's ``analyze``), read only; each the
    least of a pass before the library's and one after. The library: the match's calls,
    recorded by a copy of the playbook (untimed), replayed frame by frame.

    Args:
        rules: The rules file (None: the shipped playbook).
        seconds: Length of the match (11 a side, four cameras, 60 Hz).

    Raises:
        ValueError: A match too short for a frame.
    """
    playbook = load_playbook(rules)
    recorder, sink = recording_playbook(rules)
    table = Table(
        f"Where a log frame's time goes, synthetic match of {seconds:g} s at {LOG_RATE:g} Hz, "
        f"11 a side, 4 cameras (goal: {GOAL_REAL_TIME:g}x real time)",
        {
            "analysis": "",
            "frames": "",
            "whole": "µs",
            "read": "µs",
            "analyze": "µs",
            "evaluator": "µs",
            "library": "µs",
            "floor": "µs",
            "whole vs real time": "x",
            "floor vs real time": "x",
        },
        notes=[
            "whole = a frame of rolecall analyze --log (read, merge cameras, build the world, "
            "Planner.step); read = reading alone; analyze = a pass reading and analysing, less "
            "read; each a pass over the match, the least of one before the library's and one "
            "after; library = the library calls the analysis made, recorded by a copy of the "
            "playbook and replayed alone; evaluator = analyze - library; floor = whole - "
            "evaluator: the frame if the expression evaluator cost nothing (low, as in the "
            f"table above). µs a frame; vs real time = {LOG_RATE:g} Hz of play / the time a "
            "frame.",
        ],
    )
    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        path = Path(tmp) / "match.log"
        write_log(path, Synth(duration=seconds, rate=LOG_RATE))
        log = MatchLog.open(path)
        try:
            play = LogPlay.track(log, us=log.resolve_us("yellow"))
            for label, team in ANALYSES.items():
                passes: dict[str, Callable[[], int]] = {
                    "whole": functools.partial(_whole, log, playbook, team, play),
                    "analysis": functools.partial(_analyse, log, playbook, team, play),
                    "read": functools.partial(_read, log, team, play),
                }
                before = {k: timed(fn) for k, fn in passes.items()}
                frames = team_frames(log, team=team, rate=LOG_RATE, play=play)
                calls = record(Planner(recorder), sink, ((f.world, s) for f, s in frames))
                library = sum(replay(c) for c in calls)
                after = {k: timed(fn) for k, fn in passes.items()}
                n = before["whole"][0]
                if not n:
                    raise ValueError(f"a match of {seconds:g} s has no frame at {LOG_RATE:g} Hz")
                us = {k: min(before[k][1], after[k][1]) / n * 1e6 for k in passes}
                analyze_us = us["analysis"] - us["read"]
                evaluator = analyze_us - library / n * 1e6
                floor = us["whole"] - evaluator
                real = 1e6 / LOG_RATE  # µs of play a frame
                table.add(
                    {
                        "analysis": label.removeprefix("analysis, "),
                        "frames": n,
                        "whole": us["whole"],
                        "read": us["read"],
                        "analyze": analyze_us,
                        "evaluator": evaluator,
                        "library": library / n * 1e6,
                        "floor": floor,
                        "whole vs real time": real / us["whole"],
                        "floor vs real time": real / floor,
                    }
                )
        finally:
            log.close()
    table.notes.append(reach_verdict(table.rows))
    return table


def reach_verdict(rows: list[dict[str, Cell]]) -> str:
    """Whether the log goal is within reach of an evaluator that cost nothing: every team's
    floor at or above :data:`GOAL_REAL_TIME`, quoting the rows' own cells."""
    floors = [f"{r['analysis']} {r['floor vs real time']:.1f}x" for r in rows]
    met = all(float(r["floor vs real time"] or 0.0) >= GOAL_REAL_TIME for r in rows)
    return (
        f"against the goal of {GOAL_REAL_TIME:g}x real time, with an evaluator that cost "
        f"nothing: {', '.join(floors)}: {'within reach' if met else 'out of reach'}."
    )


def _analyse(log: MatchLog, playbook: Playbook, team: str, play: LogPlay) -> int:
    """Reads and analyses every frame as ``team``'s analyzer sees it; the number of frames."""
    planner = Planner(playbook)
    n = 0
    for frame, state in team_frames(log, team=team, rate=LOG_RATE, play=play):
        planner.analyze(frame.world, play=state)
        n += 1
    return n


def _read(log: MatchLog, team: str, play: LogPlay) -> int:
    """Reads every frame as ``team``'s analyzer sees it; the number of frames."""
    return sum(1 for _ in team_frames(log, team=team, rate=LOG_RATE, play=play))


def _whole(log: MatchLog, playbook: Playbook, team: str, play: LogPlay) -> int:
    """``rolecall analyze --log`` of the match for ``team``; the number of frames."""
    return sum(1 for _ in analyze_log(log, playbook, team=team, rate=LOG_RATE, play=play))


_FORMATS: dict[str, str] = {
    "LSA": ".1f",
    "floor x LSA": ".0f",
    "whole vs real time": ".1f",
    "floor vs real time": ".1f",
}


def format_table(table: Table) -> str:
    """The table as text."""
    return render(table, _FORMATS)


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """Both tables, keyed as ``rolecall bench --json`` has them."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.frames <= WARMUP:
        parser.error(f"--frames must be more than the {WARMUP} warm-up frames")
    if not args.seconds > 0:
        parser.error("--seconds must be more than 0")
    return {
        "frame_floor": measure(args.rules, frames=args.frames),
        "frame_floor_log": measure_log(args.rules, seconds=args.seconds),
    }


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.floor", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=400, help="frames per situation (default 400)"
    )
    parser.add_argument(
        "--seconds", type=float, default=30.0, help="length of the synthetic match (default 30)"
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the tables as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print both tables (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    formats = {"frame_floor": format_table, "frame_floor_log": format_table}
    return print_tables(tables(argv), formats, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
