"""Log analysis benchmark: a synthetic half read, merged and analysed frame by frame.

Run with ``rolecall bench`` (after the solver and full-frame tables) or
``python -m rolecall.app.bench.logs``. The log is synthesised in a temporary folder
(:mod:`.synth`: 11 a side, four cameras at 60 Hz, the referee at 10 Hz) and deleted after.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import resource
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ...rules.playbook import load_playbook
from ...rules.review.logs import analyze_log
from ...rules.sources.match import MatchLog
from ...rules.sources.synth import Synth, write_log
from .table import Table, as_measured_all, parse_cell, print_tables, render
from .timing import timed

HALF_FRAMES = 40_000
"""About a half at 60 Hz, stoppages included (11 min)."""
REPORT_SECONDS = 600.0
"""The match ``rolecall report`` is timed on: 10 minutes."""
FOLDER_LOGS = 4
"""Logs in the folder reported with one job and with two."""
FOLDER_SECONDS = 60.0
"""Length of each of those logs."""
RATE = 60.0
"""Frames a second of the half's analysis (``rolecall analyze --log``'s default)."""
GOAL_REAL_TIME = 40.0
"""Issue 22's goal: each team's analysis at least this many times real time, on one core."""
ANALYSES = {"analysis, our team": "us", "analysis, their team": "them"}
"""The analysis rows, by their step, and whose analyzer each times: the rows the goal is about."""


def measure(frames: int = HALF_FRAMES, *, rules: str | None = None) -> list[tuple[str, ...]]:
    """Rows ``(step, frames, wall s, cpu s, µs per frame, × real time by wall and by cpu)``."""
    rate = RATE
    playbook = load_playbook(rules)
    rows: list[tuple[str, ...]] = []
    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        path = Path(tmp) / "half.log"
        synth = Synth(duration=frames / rate, rate=rate)
        records, wall, cpu = timed(lambda: write_log(path, synth))
        size = os.path.getsize(path)
        rows.append(
            (
                f"write synthetic log ({records} records)",
                "",
                f"{wall:.1f}",
                f"{cpu:.1f}",
                "",
                "",
                "",
            )
        )
        holder: list[MatchLog] = []

        def open_it() -> int:
            holder.append(MatchLog.open(path))
            return 0

        _, wall, cpu = timed(open_it)
        rows.append((f"index ({size / 1e6:.0f} MB)", "", f"{wall:.2f}", f"{cpu:.2f}", "", "", ""))
        log = holder[0]
        try:
            real = frames / rate

            def worlds() -> int:
                return sum(1 for _ in log.frames(rate=rate))

            def analysis(team: str) -> Callable[[], int]:
                def run() -> int:
                    return sum(1 for _ in analyze_log(log, playbook, team=team, rate=rate))

                return run

            steps = {"worlds (read, merge, build)": worlds}
            steps.update({label: analysis(team) for label, team in ANALYSES.items()})
            for label, fn in steps.items():
                n, wall, cpu = timed(fn)
                rows.append(
                    (
                        label,
                        str(n),
                        f"{wall:.1f}",
                        f"{cpu:.1f}",
                        f"{wall / n * 1e6:.0f}",
                        f"{real / wall:.1f}x",
                        f"{real / cpu:.1f}x",
                    )
                )
        finally:
            log.close()
    return rows


def _report_in_child(path: str) -> tuple[float, float, float]:
    """``rolecall report`` of one log in this (fresh) process: wall s, cpu s, peak MB added."""
    from ...rules.review.report_run import run_report

    playbook = load_playbook()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    w0, c0 = time.perf_counter(), time.process_time()
    with contextlib.redirect_stderr(io.StringIO()):
        code = run_report(path, playbook, output=path + ".html", out=io.StringIO())
    if code:
        raise RuntimeError(f"rolecall report failed on {path}")
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return wall, cpu, max(peak - before, 0) / 1024.0


def _children_cpu() -> float:
    """User and system cpu seconds of this process's children that have ended."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _spin(n: int) -> int:
    """Pure-Python busy work (the floor's task): nothing shared, nothing read or written."""
    s = 0
    for i in range(n):
        s += i * i % 7
    return s


def _floor(tasks: int, seconds: float) -> dict[int, float]:
    """Wall seconds of ``tasks`` busy tasks of about ``seconds`` each, with 1 and 2 workers.

    The same process pool as ``--jobs``, with work that shares nothing: what this machine's
    cores give two processes at once (on a shared or virtual machine often well under 2x),
    the floor the folder's ``--jobs 2`` speed-up is read against.
    """
    w0 = time.perf_counter()
    _spin(200_000)
    n = max(int(200_000 * seconds / max(time.perf_counter() - w0, 1e-6)), 1)
    out = {}
    for jobs in (1, 2):
        w0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(_spin, [n] * tasks))
        out[jobs] = time.perf_counter() - w0
    return out


def measure_report(
    seconds: float = REPORT_SECONDS, logs: int = FOLDER_LOGS
) -> list[tuple[str, ...]]:
    """Rows ``(step, match, wall s, cpu s, peak MB, × real time by wall and by cpu, ratio)``: the
    report of one match of ``seconds`` (in a fresh process, so its peak memory is its own), then
    a folder of ``logs`` matches with ``--jobs 1`` and ``--jobs 2``, then the machine's floor:
    ``logs`` busy tasks as long as one match each, with 1 and 2 workers (:func:`_floor`)."""
    from ...rules.review.report_run import run_report

    rows: list[tuple[str, ...]] = []
    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        path = Path(tmp) / "match.log"
        write_log(path, Synth(duration=seconds))
        with ProcessPoolExecutor(max_workers=1) as pool:
            wall, cpu, peak = pool.submit(_report_in_child, str(path)).result()
        rows.append(
            (
                "report of one match (10 Hz, 6 methods)",
                f"{seconds / 60:.1f} min",
                f"{wall:.1f}",
                f"{cpu:.1f}",
                f"{peak:.0f}",
                f"{seconds / wall:.1f}x",
                f"{seconds / cpu:.1f}x",
                "",
            )
        )
        folder = Path(tmp) / "tournament"
        folder.mkdir()
        each = min(FOLDER_SECONDS, seconds)
        for i in range(logs):
            write_log(folder / f"m{i}.log", Synth(duration=each, seed=i))
        playbook = load_playbook()
        # one small report first, untimed: the first use of matplotlib's SVG backend and fonts
        # (about 0.4 s) would otherwise be paid by --jobs 1 alone (the workers of --jobs 2,
        # forked after it, inherit it warm)
        warm = Path(tmp) / "warm.log"
        write_log(warm, Synth(duration=2.0, cameras=1))
        with contextlib.redirect_stderr(io.StringIO()):
            run_report(str(warm), playbook, output=str(warm) + ".html", out=io.StringIO())
        times = {}
        for jobs in (1, 2):
            out = Path(tmp) / f"pages{jobs}"
            w0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
            with contextlib.redirect_stderr(io.StringIO()):
                code = run_report(str(folder), playbook, output=str(out), jobs=jobs)
            if code:
                raise RuntimeError(f"rolecall report failed on {folder}")
            cpu = time.process_time() - c0 + _children_cpu() - k0  # the workers', once reaped
            times[jobs] = (time.perf_counter() - w0, cpu)
        for jobs in (1, 2):
            wall, cpu = times[jobs]
            rows.append(
                (
                    f"report of a folder, --jobs {jobs}",
                    f"{logs} x {each / 60:.1f} min",
                    f"{wall:.1f}",
                    f"{cpu:.1f}",
                    "",
                    f"{logs * each / wall:.1f}x",
                    f"{logs * each / cpu:.1f}x",
                    "1.0x" if jobs == 1 else f"{times[1][0] / wall:.2f}x",
                )
            )
        spun = _floor(logs, times[1][0] / logs)
        for jobs in (1, 2):
            rows.append(
                (
                    f"floor: busy tasks, --jobs {jobs}",
                    f"{logs} x {spun[1] / logs:.1f} s",
                    f"{spun[jobs]:.1f}",
                    "",
                    "",
                    "",
                    "",
                    "1.0x" if jobs == 1 else f"{spun[1] / spun[2]:.2f}x",
                )
            )
    return rows


REPORT_NAMES = (
    "step",
    "match",
    "wall",
    "cpu",
    "peak",
    "vs real time",
    "vs real time by cpu",
    "vs --jobs 1",
)
REPORT_UNITS = ("", "", "s", "s", "MB", "x", "x", "x")
"""The report table's columns (:func:`measure_report`'s tuples, in order) and their units."""


def report_table(rows: list[tuple[str, ...]]) -> Table:
    """:func:`measure_report`'s rows as a :class:`~.table.Table` (what text and JSON print)."""
    out = Table(
        "Match report (rolecall report): analysis at 10 Hz, every method compared, the page "
        "drawn (synthetic matches, 11 a side, 4 cameras)",
        dict(zip(REPORT_NAMES, REPORT_UNITS, strict=True)),
        notes=[
            "peak MB: the resident memory the report added to a fresh process (ru_maxrss); the "
            "folder rows: wall time of the whole folder (cpu: this process's and, with --jobs "
            "2, its workers' too: what --jobs 2 adds to --jobs 1's cpu is the work the pool "
            "costs, which other programs on the machine do not inflate); this machine has "
            f"{os.cpu_count()} cores. floor: the same pool running "
            "pure-Python busy tasks that share nothing, as long as the folder's logs each: what "
            "two processes at once get from this machine, the most --jobs 2 can reach here."
        ],
    )
    for r in rows:
        out.add(
            {
                n: c if n in ("step", "match") else parse_cell(c)
                for n, c in zip(REPORT_NAMES, r, strict=True)
            }
        )
    return out


def format_report_table(rows: list[tuple[str, ...]] | Table) -> str:
    """The report table as text (from :func:`report_table`'s data)."""
    data = rows if isinstance(rows, Table) else report_table(rows)
    return render(data, as_measured_all(data.units))


NAMES = ("step", "frames", "wall", "cpu", "per frame", "vs real time", "vs real time by cpu")
UNITS = ("", "", "s", "s", "µs", "x", "x")
"""The table's columns (:func:`measure`'s tuples, in order) and their units."""


def table(rows: list[tuple[str, ...]], frames: int) -> Table:
    """The measured rows as a :class:`~.table.Table` (what both the text and the JSON print)."""
    out = Table(
        f"Log analysis, synthetic match of {frames} frames at 60 Hz ({frames / 60:.0f} s of "
        f"play), 11 a side, 4 cameras merged (goal: analysis at {GOAL_REAL_TIME:g}x real time or "
        "faster)",
        dict(zip(NAMES, UNITS, strict=True)),
        notes=[
            "analysis = read + merge cameras + build the world + Planner.step (analyze, cost, "
            "minimax, hysteresis), one frame after the other; vs real time = frames / 60 Hz / "
            "wall (by cpu: / this process's cpu time, which other programs on the machine do "
            "not inflate)."
        ],
    )
    for r in rows:
        out.add({n: c if n == "step" else parse_cell(c) for n, c in zip(NAMES, r, strict=True)})
    verdict = goal_verdict(rows)
    if verdict:
        out.notes.append(verdict)
    return out


def goal_verdict(rows: list[tuple[str, ...]]) -> str:
    """One line: each analysis row's speed by cpu against :data:`GOAL_REAL_TIME`, and whether
    all of them meet it ("" when the rows hold no analysis)."""
    speeds = [(r[0], r[-1]) for r in rows if r[0] in ANALYSES]
    if not speeds:
        return ""
    # the cells as the table prints them, so that the note and the row say the same number
    parts = ", ".join(f"{step.removeprefix('analysis, ')} {cell}" for step, cell in speeds)
    speeds_x = [parse_cell(cell) for _, cell in speeds]
    met = all(isinstance(x, int | float) and x >= GOAL_REAL_TIME for x in speeds_x)
    return f"against the goal of {GOAL_REAL_TIME:g}x real time (by cpu): {parts}: " + (
        "met." if met else "NOT met."
    )


def format_table(rows: list[tuple[str, ...]] | Table, frames: int = HALF_FRAMES) -> str:
    """The table as text (from :func:`table`'s data)."""
    data = rows if isinstance(rows, Table) else table(rows, frames)
    return render(data, as_measured_all(data.units))


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The log-analysis and the report tables, keyed as ``rolecall bench --json`` prints them."""
    parser = _parser()
    args = parser.parse_args(argv)
    frames = args.frames or (1800 if args.quick else HALF_FRAMES)
    if frames < 60:
        parser.error("--frames must be at least 60")
    seconds = args.report_seconds or (60.0 if args.quick else REPORT_SECONDS)
    logs = 2 if args.quick else FOLDER_LOGS
    return {
        "logs": table(measure(frames, rules=args.rules), frames),
        "logs_report": report_table(measure_report(seconds, logs=logs)),
    }


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.logs", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=None, help=f"frames at 60 Hz (default {HALF_FRAMES})"
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="1800 frames (30 s of play); the report of a 1-minute match, a folder of 2",
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument(
        "--report-seconds",
        type=float,
        default=None,
        help=f"the reported match's length (default {REPORT_SECONDS:.0f}; --quick 60)",
    )
    parser.add_argument("--json", action="store_true", help="print the tables as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    formats = {"logs": format_table, "logs_report": format_report_table}
    return print_tables(tables(argv), formats, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
