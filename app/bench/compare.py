"""Method-comparison benchmark: ``rolecall compare --log`` on a 10-minute match at 10 Hz.

Run with ``rolecall bench`` or ``python -m rolecall.app.bench.compare [--quick]``. The match is
synthesised in a temporary folder (:mod:`rules.sources.synth`: 11 a side, four cameras at
60 Hz) and deleted after. Beside the full compare (the planner's frame, then all six methods,
their formation times and the hysteresis run once per method), the same process times the
planner alone over the same frames (what ``rolecall analyze --log --rate 10`` does), so the
ratio says what the comparison adds. Goal: the full compare of 10 minutes under a minute.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from ...assign.methods import METHODS
from ...rules.playbook import load_playbook
from ...rules.review.compare import compare_log
from ...rules.review.logs import analyze_log
from ...rules.sources.match import MatchLog
from ...rules.sources.synth import Synth, write_log
from .table import Table, as_measured_all, parse_cell, print_tables, render
from .timing import timed

MATCH_SECONDS = 600.0
RATE = 10.0
GOAL_SECONDS = 60.0


def measure(seconds: float = MATCH_SECONDS, *, rules: str | None = None) -> list[tuple[str, ...]]:
    """Rows ``(step, frames, wall s, cpu s, ms per frame, × real time by wall, by cpu)``."""
    playbook = load_playbook(rules)
    rows: list[tuple[str, ...]] = []
    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        path = Path(tmp) / "match.log"
        write_log(path, Synth(duration=seconds))
        with MatchLog.open(path) as log:

            def planner() -> int:
                return sum(1 for _ in analyze_log(log, playbook, rate=RATE))

            def full() -> int:
                return len(compare_log(playbook, log, us="yellow", rate=RATE)["frames"])

            for label, fn in (
                ("planner alone (analyze --log)", planner),
                (f"compare, {len(METHODS)} methods", full),
            ):
                n, wall, cpu = timed(fn)
                rows.append(
                    (
                        label,
                        str(n),
                        f"{wall:.2f}",
                        f"{cpu:.2f}",
                        f"{wall / max(n, 1) * 1e3:.2f}",
                        f"{seconds / wall:.1f}x",
                        f"{seconds / max(cpu, 1e-9):.1f}x",
                    )
                )
    return rows


NAMES = ("step", "frames", "wall", "cpu", "per frame", "vs real time", "vs real time by cpu")
UNITS = ("", "", "s", "s", "ms", "x", "x")
"""The table's columns (:func:`measure`'s tuples, in order) and their units."""


def table(rows: list[tuple[str, ...]], seconds: float) -> Table:
    """The measured rows as a :class:`~.table.Table` (what both the text and the JSON print),
    with the ratio of the compare to the planner and the goal as its note."""
    goal = GOAL_SECONDS * seconds / MATCH_SECONDS
    out = Table(
        f"Method comparison, synthetic match of {seconds:.0f} s at {RATE:.0f} Hz "
        f"(goal: under {goal:.3g} s for {seconds / 60:.3g} min)",
        dict(zip(NAMES, UNITS, strict=True)),
    )
    for r in rows:
        out.add({n: c if n == "step" else parse_cell(c) for n, c in zip(NAMES, r, strict=True)})
    planner, full = float(rows[0][3]), float(rows[1][3])  # cpu seconds
    verdict = "within" if full < goal else "OVER"
    out.notes.append(
        f"compare / planner alone (cpu): {full / max(planner, 1e-9):.1f}x; the full compare "
        f"took {full:.2f} s of cpu ({rows[1][2]} s wall): {verdict} the goal of {goal:.3g} s. "
        "compare = the planner's frame, then every method on its cost matrix, formation times, "
        "and each method's hysteresis; cpu = this process's time, which other programs on the "
        "machine do not inflate (wall does, on a shared machine)."
    )
    return out


def format_table(rows: list[tuple[str, ...]] | Table, seconds: float = MATCH_SECONDS) -> str:
    """The table as text (from :func:`table`'s data)."""
    data = rows if isinstance(rows, Table) else table(rows, seconds)
    return render(data, as_measured_all(data.units))


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The comparison table, keyed as ``rolecall bench --json`` prints it."""
    args = _parser().parse_args(argv)
    seconds = args.seconds or (60.0 if args.quick else MATCH_SECONDS)
    return {"compare": table(measure(seconds, rules=args.rules), seconds)}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m rolecall.app.bench.compare", description=__doc__
    )
    parser.add_argument("--quick", action="store_true", help="a 1-minute match instead of 10")
    parser.add_argument("--seconds", type=float, help="the match's length (default 600)")
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    return print_tables(tables(argv), {"compare": format_table}, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
