"""Log analysis benchmark: a synthetic half read, merged and analysed frame by frame.

Run with ``rolecall bench`` (after the solver and full-frame tables) or
``python -m rolecall.app.bench.logs``. The log is synthesised in a temporary folder
(:mod:`.synth`: 11 a side, four cameras at 60 Hz, the referee at 10 Hz) and deleted after.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from ...rules.playbook import load_playbook
from ...rules.review.logs import analyze_log
from ...rules.sources.match import MatchLog
from ...rules.sources.synth import Synth, write_log
from .table import Table, as_measured_all, parse_cell, render, to_json

HALF_FRAMES = 40_000
"""About a half at 60 Hz, stoppages included (11 min)."""


def _timed(fn: Callable[[], int]) -> tuple[int, float, float]:
    w0, c0 = time.perf_counter(), time.process_time()
    n = fn()
    return n, time.perf_counter() - w0, time.process_time() - c0


def measure(frames: int = HALF_FRAMES, *, rules: str | None = None) -> list[tuple[str, ...]]:
    """Rows ``(step, frames, wall s, cpu s, µs per frame, × real time by wall and by cpu)``."""
    rate = 60.0
    playbook = load_playbook(rules)
    rows: list[tuple[str, ...]] = []
    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        path = Path(tmp) / "half.log"
        synth = Synth(duration=frames / rate, rate=rate)
        records, wall, cpu = _timed(lambda: write_log(path, synth))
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

        _, wall, cpu = _timed(open_it)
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

            for label, fn in (
                ("worlds (read, merge, build)", worlds),
                ("analysis, our team", analysis("us")),
                ("analysis, their team", analysis("them")),
            ):
                n, wall, cpu = _timed(fn)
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


NAMES = ("step", "frames", "wall", "cpu", "per frame", "vs real time", "vs real time by cpu")
UNITS = ("", "", "s", "s", "µs", "x", "x")
"""The table's columns (:func:`measure`'s tuples, in order) and their units."""


def table(rows: list[tuple[str, ...]], frames: int) -> Table:
    """The measured rows as a :class:`~.table.Table` (what both the text and the JSON print)."""
    out = Table(
        f"Log analysis, synthetic match of {frames} frames at 60 Hz ({frames / 60:.0f} s of "
        "play), 11 a side, 4 cameras merged (target: 20x real time)",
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
    return out


def format_table(rows: list[tuple[str, ...]] | Table, frames: int = HALF_FRAMES) -> str:
    """The table as text (from :func:`table`'s data)."""
    data = rows if isinstance(rows, Table) else table(rows, frames)
    return render(data, as_measured_all(data.units))


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The log-analysis table, keyed as ``rolecall bench --json`` prints it."""
    parser = _parser()
    args = parser.parse_args(argv)
    frames = args.frames or (1800 if args.quick else HALF_FRAMES)
    if frames < 60:
        parser.error("--frames must be at least 60")
    return {"logs": table(measure(frames, rules=args.rules), frames)}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.logs", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=None, help=f"frames at 60 Hz (default {HALF_FRAMES})"
    )
    parser.add_argument("--quick", action="store_true", help="1800 frames (30 s of play)")
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    result = tables(argv)
    print(to_json(result) if args.json else format_table(result["logs"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
