"""Benchmark: minimax assignment vs scipy's plain LSA vs the ETDP's exhaustive method.

Run ``python -m rolecall.app.bench.solver [--quick] [--repeats N]`` (also ``rolecall bench``).
Matrices are
field-like: robots and targets uniform on a 12 × 9 m field, Euclidean distances, fixed seed.
Every cell is the median time of one call in microseconds, all from the same run.
"""

from __future__ import annotations

import argparse
import functools
import math
import statistics
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from ...assign.exhaustive import count_orderings, exhaustive_assignment
from ...assign.solver import TIEBREAKS, minimax_assignment
from .table import Cell, Format, Table, render, to_json

__all__ = [
    "DEFAULT_SIZES",
    "BenchRow",
    "field_costs",
    "format_table",
    "main",
    "run_benchmark",
    "table",
    "tables",
]

DEFAULT_SIZES: tuple[tuple[int, int], ...] = (
    *((k, k) for k in range(3, 12)),
    (11, 5),
    (100, 100),
    (1000, 1000),
)
FIELD = (12.0, 9.0)  # Division A playing area, metres
_DIRECT_LIMIT = 400_000  # run the exhaustive method directly up to this many orderings
_CHUNK = 6  # matrices per timing sample (see _interleaved_us)
_LEX_LIMIT = 200  # lexicographic: ~levels/L solves with L = 4 at 1000 x 1000 (minutes)


@dataclass(frozen=True)
class BenchRow:
    """One size of the benchmark; times are median microseconds per call (``None`` = n/a).

    Attributes:
        shape: ``(agents, tasks)``.
        ours: Our ``minimax_assignment`` time per tie-break.
        lsa: scipy's plain ``linear_sum_assignment`` (a floor: an easier problem).
        exhaustive: The exhaustive method (tie-break ``"sum"``).
        exhaustive_extrapolated: ``exhaustive`` is time per ordering × number of orderings.
        orderings: Number of orderings the exhaustive method tries.
        notes: Why a cell is n/a.
    """

    shape: tuple[int, int]
    ours: dict[str, float | None]
    lsa: float
    exhaustive: float | None
    exhaustive_extrapolated: bool
    orderings: int
    notes: tuple[str, ...] = field(default=())
    per_ordering: float = math.nan

    @property
    def exhaustive_log10(self) -> float | None:
        """log10 of ``exhaustive`` (finite even when the extrapolation overflows float)."""
        if self.exhaustive is None:
            return None
        if math.isfinite(self.exhaustive):
            return math.log10(self.exhaustive)
        return (math.log(self.per_ordering) + _log_perm(*self.shape)) / math.log(10)

    @property
    def ours_over_lsa(self) -> float | None:
        """``ours("sum") / lsa``."""
        ours = self.ours.get("sum")
        return None if ours is None else ours / self.lsa

    @property
    def exhaustive_over_ours(self) -> float | None:
        """``exhaustive / ours("sum")``."""
        ours = self.ours.get("sum")
        log = self.exhaustive_log10
        if ours is None or log is None:
            return None
        rel = log - math.log10(ours)
        return 10**rel if rel < 300 else math.inf


def field_costs(m: int, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """Distances from ``m`` robots to ``n`` targets, all uniform on the 12 × 9 m field."""
    half = np.array(FIELD) / 2
    robots = rng.uniform(-half, half, (m, 2))
    targets = rng.uniform(-half, half, (n, 2))
    return np.sqrt(((robots[:, None, :] - targets[None, :, :]) ** 2).sum(axis=2))


def _median_us(
    fn: Callable[[NDArray[np.float64]], object],
    matrices: Sequence[NDArray[np.float64]],
    *,
    repeats: int,
    inner: int,
) -> float:
    """Median time per call over ``repeats × inner`` passes through ``matrices``
    (:func:`_interleaved_us` with one method)."""
    return _interleaved_us({"fn": fn}, matrices, repeats=repeats, inner=inner)["fn"]


def _interleaved_us(
    fns: Mapping[str, Callable[[NDArray[np.float64]], object]],
    matrices: Sequence[NDArray[np.float64]],
    *,
    repeats: int,
    inner: int,
) -> dict[str, float]:
    """Median time per call of each method over ``repeats × inner`` passes through
    ``matrices``, the methods' passes taking turns.

    Each pass calls one method once per matrix in turn (a new matrix every call, as frames
    are), so no method profits from solving the very same matrix again and again; a sample is
    the mean over :data:`_CHUNK` consecutive matrices, so that a burst of load on the shared
    machine spoils few samples. The methods go through the matrices one after the other,
    starting each round with the next one, so that ours and the LSA floor share the machine's
    state: a ratio of methods timed seconds apart read 7.3× in one run and 10.3× in the next
    on the same code, as the virtual machine's speed moved between them.
    """
    names = list(fns)
    samples: dict[str, list[float]] = {name: [] for name in names}
    for r in range(repeats * inner):
        turn = r % len(names)
        for name in names[turn:] + names[:turn]:
            fn, out = fns[name], samples[name]
            for k in range(0, len(matrices), _CHUNK):
                part = matrices[k : k + _CHUNK]
                start = time.perf_counter()
                for c in part:
                    fn(c)
                out.append((time.perf_counter() - start) / len(part) * 1e6)
    return {name: statistics.median(v) for name, v in samples.items()}


def _plan(m: int, n: int, quick: bool) -> tuple[int, int, int]:
    """(number of matrices, passes over them per repeat, matrices for the exhaustive method).

    Up to 11 × 11 every timing pass goes through many distinct matrices: over a handful cycled
    again and again the CPU learns scipy's branches, and an 11 × 11 ``linear_sum_assignment``
    then takes about half the time it takes on a matrix it has not just seen (2.6 against
    5.2 µs over 6 cycled and 120 distinct matrices, interleaved in one process; ours 30.3
    against 36.6 µs), which is neither how a frame calls it nor the floor the ratio means.
    """
    k = max(m, n)
    if k <= 11:
        return (60, 1, 1) if quick else (200, 2, 5)
    if k <= 100:
        return (2, 1, 1) if quick else (5, 2, 1)
    return 1, 1, 1


def run_benchmark(
    *,
    repeats: int = 5,
    quick: bool = False,
    seed: int = 2018,
    sizes: Sequence[tuple[int, int]] | None = None,
) -> list[BenchRow]:
    """Time every method on every size and return one :class:`BenchRow` per size.

    Args:
        repeats: Timing repetitions per matrix (the 1000 × 1000 row uses at most 3).
        quick: Fewer matrices and calls, and no 1000 × 1000 row.
        seed: Seed of the random field positions.
        sizes: Shapes to run (default :data:`DEFAULT_SIZES`).

    Returns:
        The rows, in the order of ``sizes``.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    shapes = list(DEFAULT_SIZES if sizes is None else sizes)
    if quick:
        shapes = [s for s in shapes if max(s) < 1000]
    rng = np.random.default_rng(seed)
    per_ordering = _per_ordering_us(rng, repeats=repeats, quick=quick)
    rows = []
    for m, n in shapes:
        count, inner, exhaustive_count = _plan(m, n, quick)
        reps = repeats if max(m, n) < 1000 else min(repeats, 3)
        mats = [field_costs(m, n, rng) for _ in range(count)]
        notes: list[str] = []
        ours: dict[str, float | None] = {}
        # Timed taking turns with the LSA floor: every tie-break but lexicographic above 11 × 11,
        # which gets one repeat of its own (seconds a pass at 100 × 100).
        paired: dict[str, Callable[[NDArray[np.float64]], object]] = {}
        for tb in TIEBREAKS:
            if tb == "lexicographic" and max(m, n) > _LEX_LIMIT:
                ours[tb] = None
                notes.append(
                    "lexicographic n/a above 200x200: at 1000x1000 it fixes only ~4 cost levels "
                    "per 1000x1000 LSA + Bellman-Ford, i.e. thousands of solves (minutes)"
                )
                continue
            solve = functools.partial(minimax_assignment, tiebreak=tb)
            if tb == "lexicographic" and max(m, n) > 11:
                ours[tb] = _median_us(solve, mats, repeats=1, inner=inner)
            else:
                paired[tb] = solve
        timed = _interleaved_us(
            {**paired, "lsa": linear_sum_assignment}, mats, repeats=reps, inner=inner
        )
        lsa = timed.pop("lsa")
        ours.update(timed)
        ours = {tb: ours[tb] for tb in TIEBREAKS}  # the table's column order
        orderings = count_orderings(m, n)
        if orderings <= _DIRECT_LIMIT:
            exh: float | None = _median_us(
                exhaustive_assignment,
                mats[:exhaustive_count],
                repeats=1 if quick else 2,
                inner=1,
            )
            extrapolated = False
        else:
            log_us = math.log(per_ordering) + _log_perm(m, n)
            exh = math.exp(log_us) if log_us < 700 else math.inf  # 1000! overflows float
            extrapolated = True
        rows.append(
            BenchRow((m, n), ours, lsa, exh, extrapolated, orderings, tuple(notes), per_ordering)
        )
    return rows


def _log_perm(m: int, n: int) -> float:
    """Natural log of m!/(m-n)! for the larger side m (exact enough for display)."""
    big, small = max(m, n), min(m, n)
    return math.lgamma(big + 1) - math.lgamma(big - small + 1)


def _per_ordering_us(rng: np.random.Generator, *, repeats: int, quick: bool) -> float:
    """Exhaustive time per ordering, measured at 8 × 8 (quick) or 9 × 9."""
    k = 8 if quick else 9
    mats = [field_costs(k, k, rng) for _ in range(2)]
    t = _median_us(exhaustive_assignment, mats, repeats=min(repeats, 2), inner=1)
    return t / count_orderings(k, k)


def _fmt_log(log10: float) -> str:
    exp = math.floor(log10)
    return f"{10 ** (log10 - exp):.1f}e+{exp}"


def _fmt_time(us: Cell, approx: bool = False, log10: Cell = None) -> str:
    if us is None and isinstance(log10, float):
        return ("~" if approx else "") + _fmt_log(log10)
    if not isinstance(us, float | int):
        return "n/a"
    text = f"{us:.3g}" if us < 1e6 else f"{us:.2e}"
    return ("~" if approx else "") + text


def _fmt_ratio(r: Cell, approx: bool = False) -> str:
    if not isinstance(r, float | int):
        return "n/a"
    text = f"{r:.2f}" if r < 100 else f"{r:.3g}" if r < 1e6 else f"{r:.2e}"
    return ("~" if approx else "") + text


def _fmt_big_ratio(row: Mapping[str, Cell]) -> str:
    rel, approx = row["exh/ours log10"], bool(row["extrapolated"])
    if not isinstance(rel, float):
        return "n/a"
    if rel > 300:
        return "~" + _fmt_log(rel)
    return _fmt_ratio(10**rel, approx)


_HIDDEN = ("extrapolated", "exhaustive log10", "exh/ours log10")


def table(rows: Sequence[BenchRow]) -> Table:
    """The benchmark rows as a :class:`~.table.Table` (what both the text and the JSON print)."""
    units = {
        "size": "",
        **{f"ours:{tb}": "µs" for tb in TIEBREAKS},
        "scipy LSA": "µs",
        "exhaustive": "µs",
        "ours/LSA": "x",
        "exh/ours": "x",
        "extrapolated": "",
        "exhaustive log10": "log10 µs",
        "exh/ours log10": "log10 x",
    }
    out = Table(
        "Solver: minimax assignment vs scipy's plain LSA vs the exhaustive method",
        units,
        notes=[
            "Median microseconds per call on field-like distances (12 x 9 m, fixed seed); up to "
            "11x11 each pass solves 60 (--quick) or 200 distinct matrices in turn, as frames "
            "bring new ones; the tie-breaks' passes and scipy's take turns, so that they share "
            "the machine's state. scipy LSA = plain linear_sum_assignment (minimum sum: an "
            "easier problem, a floor). ours/LSA = ours:sum / scipy LSA (issue 22's goal at "
            "11x11: <= 10).",
            "Exhaustive = the ETDP's method (every ordering, vectorised numpy), tie-break sum; "
            "'~' = extrapolated: time per ordering measured at 9x9 (8x8 with --quick) times the "
            "number of orderings m!/(m-n)!.",
            *sorted({note for r in rows for note in r.notes}),
        ],
    )
    for r in rows:
        ours, log = r.ours.get("sum"), r.exhaustive_log10
        out.add(
            {
                "size": f"{r.shape[0]}x{r.shape[1]}",
                **{f"ours:{tb}": r.ours[tb] for tb in TIEBREAKS},
                "scipy LSA": r.lsa,
                "exhaustive": r.exhaustive,
                "ours/LSA": r.ours_over_lsa,
                "exh/ours": r.exhaustive_over_ours,
                "extrapolated": r.exhaustive_extrapolated,
                "exhaustive log10": log,
                "exh/ours log10": None if log is None or ours is None else log - math.log10(ours),
            }
        )
    return out


def format_table(rows: Sequence[BenchRow] | Table) -> str:
    """Plain-text table of benchmark rows, with the footnotes it needs."""
    data = rows if isinstance(rows, Table) else table(rows)

    def time_of(name: str) -> Format:
        return lambda row: _fmt_time(row[name])

    formats: dict[str, Format] = {
        **{f"ours:{tb}": time_of(f"ours:{tb}") for tb in TIEBREAKS},
        "scipy LSA": time_of("scipy LSA"),
        "exhaustive": lambda row: _fmt_time(
            row["exhaustive"], bool(row["extrapolated"]), row["exhaustive log10"]
        ),
        "ours/LSA": lambda row: _fmt_ratio(row["ours/LSA"]),
        "exh/ours": _fmt_big_ratio,
    }
    return render(data, formats, hide=_HIDDEN)


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The solver table, keyed as ``rolecall bench --json`` prints it."""
    parser = _parser()
    args = parser.parse_args(argv)
    repeats = args.repeats if args.repeats is not None else (2 if args.quick else 5)
    if repeats < 1:
        parser.error("--repeats must be >= 1")
    return {"solver": table(run_benchmark(repeats=repeats, quick=args.quick))}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rolecall bench", description="Benchmark the minimax role assignment."
    )
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no 1000x1000")
    parser.add_argument("--repeats", type=int, default=None, help="timing repetitions (>= 1)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the benchmark table; returns the exit status."""
    args = _parser().parse_args(argv)
    start = time.perf_counter()
    result = tables(argv)
    if args.json:
        print(to_json(result))
        return 0
    print(format_table(result["solver"]))
    print(f"({math.ceil(time.perf_counter() - start)} s)")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
