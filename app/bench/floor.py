"""Where a frame's time goes: the expression evaluator, the library functions, the rest.

Run with ``rolecall bench`` (after the full-frame tables) or ``python -m rolecall.app.bench.floor``.

An analysis runs the playbook's expressions (the evaluator: :mod:`rules.expr`'s closures) and
the library functions they call (``spread``, ``mark``, ``circle``, ``outside``, ...: plain
Python on numbers and shapes, :mod:`rules.expr.library`). To split the two, a second copy of
the playbook is compiled with every library function wrapped to record its arguments; on each
frame that copy analyses the world, and the calls it made are then replayed alone, timed
without the evaluator around them. The frame and the analysis are timed on the usual playbook,
on the same worlds, in turn.

The split is what no faster evaluator can change: ``floor`` = library + rest is the frame an
evaluator that cost nothing would leave. It errs low: calls the evaluator computes in line
(``dist`` of two points, ``min``/``max`` of two numbers) and the special forms (``map``,
``filter``, ...: they run the evaluator per item) count as the evaluator's.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import statistics
import time
from collections.abc import Callable, Iterator
from typing import Any

from ...rules.analyzer import DecisionState, analyze
from ...rules.expr.library import FUNCTIONS
from ...rules.planner import Planner
from ...rules.playbook import load_playbook
from .frame import LSA_BATCH, REFEREES, lsa_sample, situation
from .table import Table, print_tables, render

__all__ = ["Call", "main", "measure", "recording", "replay", "tables"]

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
    hold them); every other playbook is untouched.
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


def measure(rules: str | None = None, *, frames: int = 400, seed: int = 7) -> Table:
    """The split of the frame in each referee situation (medians over its frames).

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
    sink: list[list[Call]] = []
    with recording(sink):
        recorder = load_playbook(rules)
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
            "frame = Planner.step with the rulebook (as in the full-frame table); analyze = the "
            "analysis alone; library = the library calls that analysis made (spread, mark, "
            "circle, outside, ...), replayed alone; evaluator = analyze - library; rest = frame "
            "- analyze (rulebook, cost matrix, assignment, hysteresis); calls = library calls "
            "a frame. Medians over each situation's frames, the three timed in turn on the "
            "same worlds.",
            "floor = library + rest: the frame if the expression evaluator cost nothing (it "
            "errs low: calls the evaluator makes in line, dist of two points or min/max of "
            "two numbers, and the special forms map/filter count as the evaluator's); "
            "floor x LSA = floor / LSA (issue 22's goal for the frame: <= 100).",
        ],
    )
    for referee in REFEREES:
        worlds, mats = situation(referee, frames=frames, seed=seed)
        planner = Planner(playbook)
        state, recorded_state = DecisionState(), DecisionState()
        samples: dict[str, list[float]] = {k: [] for k in ("frame", "an", "lib", "lsa", "calls")}
        for k, w in enumerate(worlds):  # in turn: the machine's load hits them alike
            sink.append([])
            analyze(recorder, w, state=recorded_state)
            calls = sink.pop()
            t0 = time.perf_counter()
            analyze(playbook, w, state=state)
            t1 = time.perf_counter()
            planner.step(w)
            t2 = time.perf_counter()
            lib = replay(calls)
            lsa = lsa_sample(mats[k * LSA_BATCH : (k + 1) * LSA_BATCH])
            if k < WARMUP:
                continue
            samples["an"].append(t1 - t0)
            samples["frame"].append(t2 - t1)
            samples["lib"].append(lib)
            samples["lsa"].append(lsa)
            samples["calls"].append(len(calls))
        frame, an, lib, lsa = (
            statistics.median(samples[k]) * 1e6 for k in ("frame", "an", "lib", "lsa")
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
                "calls": round(statistics.median(samples["calls"])),
            }
        )
    return table


_FORMATS: dict[str, str] = {"LSA": ".1f", "floor x LSA": ".0f"}


def format_table(table: Table) -> str:
    """The table as text."""
    return render(table, _FORMATS)


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The table, keyed as ``rolecall bench --json`` has it."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.frames <= WARMUP:
        parser.error(f"--frames must be more than the {WARMUP} warm-up frames")
    return {"frame_floor": measure(args.rules, frames=args.frames)}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.floor", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=400, help="frames per situation (default 400)"
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    return print_tables(tables(argv), {"frame_floor": format_table}, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
