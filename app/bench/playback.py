"""The server's round while it plays a match at 60 Hz (``serve --log``), against the 16.7 ms a
frame has at 60 Hz on one core.

Run with ``rolecall bench`` (after the log tables) or ``python -m rolecall.app.bench.playback``.
A synthetic match (:mod:`rolecall.rules.sources.synth`: 11 a side, four cameras) is written to
a temporary folder and played by the real board (:func:`rolecall.app.server.serve` with
``--log``, frames at 60 per second, both teams' analyzers shown), without its frame worker:
the bench calls :meth:`App.work` once per 1/60 s of match, as the worker does, and times each
round. No browser is connected (the browser's own cost is ``rolecall bench --browser``'s).
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import io
import statistics
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ...rules import default_playbook_text
from ...rules.sources.synth import Synth, write_log
from .table import Table, print_tables, render

if TYPE_CHECKING:
    from ..server import App

RATE = 60.0
"""Frames per second of the playback (the issue's 60 Hz)."""
BUDGET_MS = 1000.0 / RATE
"""What one frame may take at that rate on one core."""
SUMMARY_WAIT_S = 120.0
"""Longest wait for the board's match summary (a child process) before the rounds are timed."""


def match_board(log: Path, folder: Path, **match: object) -> App:
    """A board without its frame worker playing ``log`` (``serve --log``) with the shipped
    playbook saved in ``folder``, its match player ready and one round worked: what this bench
    and the tests drive round by round with :meth:`App.work`. ``match`` as ``serve(match=)``
    takes it (``rate``, ``at``, ``stream``...). The caller stops it.

    Raises:
        RuntimeError: The board did not open the match.
    """
    from ..games.match_source import MatchPlayer
    from ..server import serve

    rules = folder / "playbook.yaml"
    rules.write_text(default_playbook_text(), encoding="utf-8")
    app = serve(
        rules=rules, tests=folder / "tests", port=0, block=False, worker=False, log=log, match=match
    )
    if not isinstance(app.source, MatchPlayer) or not app.source.wait_ready():
        app.stop()
        raise RuntimeError(f"the board did not open the match {log}")
    app.work()
    return app


class Pauses:
    """The garbage collector's pauses (ms) while it is :meth:`watching`, by generation."""

    def __init__(self) -> None:
        self.by_generation: dict[int, list[float]] = {0: [], 1: [], 2: []}
        self._start = 0.0

    def _callback(self, phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            self._start = time.perf_counter()
        else:
            ms = (time.perf_counter() - self._start) * 1000.0
            self.by_generation[info["generation"]].append(ms)

    @contextlib.contextmanager
    def watching(self) -> Iterator[Pauses]:
        gc.callbacks.append(self._callback)
        try:
            yield self
        finally:
            gc.callbacks.remove(self._callback)

    def note(self) -> str:
        """One line: how many pauses, the longest, and the oldest generation's."""
        every = [ms for p in self.by_generation.values() for ms in p]
        oldest = self.by_generation[2]
        longest = f", the longest {max(every):.1f} ms" if every else ""
        old = f", the longest {max(oldest):.1f} ms" if oldest else ""
        return (
            f"garbage collector during the timed rounds (inside the parts above): {len(every)} "
            f"pauses{longest}; {len(oldest)} of the oldest generation{old}. What the board "
            "loaded is frozen first, as rolecall serve does (app.server.settle_heap)."
        )


def measure(frames: int = 600) -> tuple[list[dict[str, float | str]], Pauses]:
    """Times ``frames`` rounds of the board playing a synthetic match at 60 Hz.

    What the board loaded is first frozen out of the collector's way, as ``rolecall serve``
    does (:func:`~rolecall.app.server.settle_heap`), and let go of after the rounds.

    Returns:
        The rows, and the collector's pauses during the rounds. One row per part (``part``;
        ``median``, ``p90``, ``p99`` and ``max`` in ms; ``of budget``: the median as a
        fraction of :data:`BUDGET_MS`; ``late``: in how many of the ``rounds`` timed it alone
        took longer than the budget): the match source's part of the round (the next frame
        read, merged and built), the frame (both analyzers, the timeline, the scene, the
        rulebook layer and the panels: :attr:`App.frame_ms`, which the board measures itself),
        the rest, and the whole round. At 60 Hz a round over the budget is a frame late: the
        tail says how often the coach would see one.
    """
    from ..games.match_source import MatchPlayer  # the app only when this bench runs
    from ..server import settle_heap

    with tempfile.TemporaryDirectory(prefix="rolecall-bench-") as tmp:
        folder = Path(tmp)
        log = folder / "match.log"
        write_log(log, Synth(duration=frames / RATE + 6.0))
        quiet = io.StringIO()  # the server's banner and the match's messages
        with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
            app = match_board(log, folder, rate=RATE, at=2.0, stream=quiet)
        try:
            player = app.source
            assert isinstance(player, MatchPlayer)  # match_board's own
            deadline = time.monotonic() + SUMMARY_WAIT_S
            while player.summary_status == "running" and time.monotonic() < deadline:
                time.sleep(0.1)  # the summary's child process would share the cores
            app.set_view("both")
            player.play()
            dt = 1.0 / RATE
            for _ in range(30):  # warm: caches, the first frames' layouts
                app.work(dt=dt)
            advance = player.advance
            spent = [0.0]

            def timed_advance(step: float) -> bool:  # the round's match-source part, timed
                w = time.perf_counter()
                try:
                    return advance(step)
                finally:
                    spent[0] = (time.perf_counter() - w) * 1000.0

            player.advance = timed_advance  # type: ignore[method-assign,assignment]
            read: list[float] = []
            frame: list[float] = []
            rest: list[float] = []
            whole: list[float] = []
            settle_heap()
            pauses = Pauses()
            with pauses.watching():
                for _ in range(frames):
                    drawn_before = app.frames_drawn
                    w0 = time.perf_counter()
                    app.work(dt=dt)
                    total = (time.perf_counter() - w0) * 1000.0
                    if app.frames_drawn == drawn_before:
                        continue  # nothing new this round (the match's end)
                    drawn = app.frame_ms or 0.0  # set by every frame drawn
                    whole.append(total)
                    read.append(spent[0])
                    frame.append(drawn)
                    rest.append(max(total - spent[0] - drawn, 0.0))
        finally:
            gc.unfreeze()  # back to the collector (a bench's process goes on to other work)
            with contextlib.redirect_stdout(quiet):
                app.stop()
    if len(whole) < frames // 2:
        raise RuntimeError(f"only {len(whole)} of {frames} rounds drew a frame")
    out: list[dict[str, float | str]] = []
    for part, values in (
        ("match source: read, merge, build the world", read),
        ("frame: both analyzers, timeline, scene, panels", frame),
        ("the rest: viser sends the round's messages", rest),
        ("the whole round", whole),
    ):
        med = statistics.median(values)
        cuts = statistics.quantiles(values, n=100, method="inclusive")  # within the samples
        out.append(
            {
                "part": part,
                "median": med,
                "p90": cuts[89],
                "p99": cuts[98],
                "max": max(values),
                "of budget": med / BUDGET_MS,
                "late": float(sum(v > BUDGET_MS for v in values)),
                "rounds": float(len(values)),
            }
        )
    return out, pauses


def table(rows: list[dict[str, float | str]], frames: int, pauses: Pauses | None = None) -> Table:
    """The measured parts as a :class:`~.table.Table` (what text and JSON print), with a note
    of the collector's ``pauses`` when given."""
    out = Table(
        f"The board playing a match at {RATE:.0f} Hz (serve --log, both analyzers shown, "
        f"{frames} rounds, no browser): one round against the {BUDGET_MS:.1f} ms a frame has",
        {
            "part": "",
            "median": "ms",
            "p90": "ms",
            "p99": "ms",
            "max": "ms",
            "of budget": "%",
            "late": "rounds",
            "rounds": "",
        },
        notes=[
            "match source = MatchPlayer.advance (the next frame read from the log); frame = "
            "App.frame_ms, as the board measures it and its status line shows it; the rest = "
            "the round's other work, mostly viser queueing the round's messages when its "
            "atomic block ends. of budget = median / "
            f"{BUDGET_MS:.1f} ms: the share of one core the server needs to keep up at "
            f"{RATE:.0f} Hz; late = rounds (of those timed) in which the part alone took longer "
            f"than {BUDGET_MS:.1f} ms: each a frame shown late.",
            *([pauses.note()] if pauses is not None else []),
        ],
    )
    for r in rows:
        out.add(r)
    return out


def format_table(data: Table) -> str:
    """The table as text (from :func:`table`'s data)."""
    return render(
        data,
        {
            "median": ".2f",
            "p90": ".2f",
            "p99": ".2f",
            "max": ".2f",
            "of budget": ".0%",
            "late": lambda r: f"{r['late']:.0f} of {r['rounds']:.0f}",
        },
        hide=("rounds",),
    )


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The playback table, keyed as ``rolecall bench --json`` prints it."""
    args = _parser().parse_args(argv)
    if args.frames < 20:
        _parser().error("--frames must be at least 20")
    rows, pauses = measure(args.frames)
    return {"playback": table(rows, args.frames, pauses)}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m rolecall.app.bench.playback", description=__doc__
    )
    parser.add_argument(
        "--frames", type=int, default=600, help="rounds timed (default 600: 10 s of match)"
    )
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    return print_tables(tables(argv), {"playback": format_table}, as_json=args.json)


__all__ = ["BUDGET_MS", "RATE", "measure", "table", "tables"]

if __name__ == "__main__":
    raise SystemExit(main())
