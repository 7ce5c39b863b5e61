"""What ``rolecall analyze --log`` and ``rolecall cut`` do (the CLI parses, this runs).

Both open the log with a progress bar on stderr while it is indexed, report what was read past
(with byte offsets) on stderr, and exit 1 with a one-line message for a file that is no log.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TextIO

from ..errors import RuleError
from ..files import atomic_write
from ..playbook import Playbook
from ..sources.match import MatchLog
from ..sources.records import LogFormatError
from ..sources.trackers import tracker_line
from .cut import cut_scenario
from .logs import analyze_log, format_time, summarize, write_json


class ProgressBar:
    """Indexing progress on a terminal (``\\r``-updated); silent when not a terminal.

    ``unit`` and ``scale`` say what is counted: bytes shown as MB by default, or, for
    example, seconds of match (``unit="s", scale=1``).
    """

    def __init__(
        self, label: str, stream: TextIO | None = None, *, unit: str = "MB", scale: float = 1e6
    ) -> None:
        self.label = label
        self.unit = unit
        self.scale = scale
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self._last = -1.0
        self.t0 = time.perf_counter()

    def due(self, done: int, total: int) -> bool:
        """Whether to draw now: on a terminal, at most ten times a second and at the end."""
        if not self.tty:
            return False
        now = time.perf_counter()
        if now - self._last < 0.1 and done < total:
            return False
        self._last = now
        return True

    def __call__(self, done: int, total: int) -> None:
        if not self.due(done, total):
            return
        frac = done / total if total else 1.0
        bar = "#" * int(frac * 30)
        self.stream.write(
            f"\r{self.label} [{bar:<30}] {frac:4.0%}  "
            f"{done / self.scale:.0f}/{total / self.scale:.0f} {self.unit}"
        )
        self.stream.flush()

    def clear(self) -> None:
        """Takes the bar off the terminal's line."""
        if self.tty:
            self.stream.write("\r\x1b[K")
            self.stream.flush()

    def done(self, log: MatchLog) -> None:
        if self.tty:
            self.stream.write("\r\x1b[K")
        n = sum(log.index.counts.values())
        how = " with its index record" if log.index.used_index_record else ""
        self.stream.write(
            f"{log.path.name}: {n} records{how} in {time.perf_counter() - self.t0:.1f} s, "
            f"{format_time(log.duration)} long, positions from {log.source}"
            + (f" ({tracker_line(log.tracker, log.index.trackers)})" if log.tracker else "")
            + "\n"
        )


def open_with_progress(
    path: str, *, source: str = "auto", quiet: bool = False, tracker: str | None = None
) -> MatchLog:
    """Opens a log with a progress bar and a one-line summary on stderr."""
    bar = ProgressBar(f"indexing {Path(path).name}")
    log = MatchLog.open(path, progress=None if quiet else bar, source=source, tracker=tracker)
    if not quiet:
        bar.done(log)
    return log


def report_problems(log: MatchLog, stream: TextIO | None = None) -> None:
    """Lists what was read past, with byte offsets."""
    out = stream if stream is not None else sys.stderr
    for p in log.problems:
        out.write(f"{log.path.name}: {p}\n")
    if log.index.more_problems:
        out.write(f"{log.path.name}: ... and {log.index.more_problems} more problems\n")


def run_analyze(
    path: str,
    playbook: Playbook,
    *,
    us: str,
    team: str,
    start: float,
    end: float | None,
    rate: float,
    source: str,
    as_json: bool,
    out: TextIO | None = None,
    tracker: str | None = None,
) -> int:
    """``rolecall analyze --log``: JSON per frame, or a summary per referee command."""
    stdout = out if out is not None else sys.stdout
    try:
        log = open_with_progress(path, source=source, tracker=tracker)
    except (LogFormatError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    with log:
        try:
            color = log.resolve_us(us)
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        results = analyze_log(log, playbook, us=color, team=team, start=start, end=end, rate=rate)
        t0 = time.perf_counter()
        if as_json:
            head = {
                "log": str(log.path),
                "us": color,
                "team": team,
                "teams": log.team_names(),
                "source": log.source,
                "tracker": (
                    {"uuid": log.tracker.uuid, "name": log.tracker.name} if log.tracker else None
                ),
                "field": log.field.name,
                "rate": rate,
                "from": start,
                "to": min(end, log.duration) if end is not None else log.duration,
            }
            n = write_json(stdout, log, results, head=head)
        else:
            n = 0
            for stretch in summarize(results):
                print(stretch.line(), file=stdout)
                n += stretch.frames
        elapsed = time.perf_counter() - t0
        report_problems(log)
        if n:
            print(
                f"{n} frames analysed in {elapsed:.1f} s "
                f"({n / rate / max(elapsed, 1e-9):.0f}x real time)",
                file=sys.stderr,
            )
    return 0


def run_cut(
    path: str,
    output: str,
    playbook: Playbook | None,
    *,
    us: str,
    team: str,
    at: float,
    to: float | None,
    every: float,
    source: str,
    tracker: str | None = None,
) -> int:
    """``rolecall cut``: write a moment or a stretch as a scenario file (a test with rules)."""
    try:
        log = open_with_progress(path, source=source, tracker=tracker)
    except (LogFormatError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    with log:
        try:
            text = cut_scenario(log, at=at, to=to, every=every, us=us, playbook=playbook, team=team)
        except (ValueError, RuleError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        report_problems(log)
    try:
        atomic_write(output, text)
    except OSError as exc:
        print(f"error: cannot write {output}: {exc.strerror}", file=sys.stderr)
        return 1
    what = "moment" if to is None else "stretch"
    test = " with its expect: (rolecall check passes it)" if playbook is not None else ""
    print(f"wrote the {what} to {output}{test}", file=sys.stderr)
    return 0
