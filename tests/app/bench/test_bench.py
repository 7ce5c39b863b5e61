"""Fast smoke test of the benchmark (a few small sizes, one repeat)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rolecall.app.bench import solver as bench


def test_run_and_format_small() -> None:
    rows = bench.run_benchmark(repeats=1, quick=True, sizes=[(3, 3), (11, 5), (11, 11)])
    assert [r.shape for r in rows] == [(3, 3), (11, 5), (11, 11)]
    for r in rows:
        assert r.lsa > 0 and all(v is not None and v > 0 for v in r.ours.values())
        assert r.exhaustive is not None and r.exhaustive > 0
    assert not rows[0].exhaustive_extrapolated and rows[2].exhaustive_extrapolated
    table = bench.format_table(rows)
    assert "11x11" in table and "~" in table and "extrapolated" in table


def test_huge_extrapolation_formats() -> None:
    ours = {"sum": 1e5, "sum_squares": 1e5, "lexicographic": None, "none": 1e5}
    row = bench.BenchRow((1000, 1000), ours, 1e4, math.inf, True, 0, (), 0.05)
    assert row.exhaustive_log10 is not None and row.exhaustive_log10 > 2500
    text = bench.format_table([row])
    assert "e+25" in text and "n/a" in text


def test_main_rejects_bad_repeats(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        bench.main(["--repeats", "0"])
    assert "repeats" in capsys.readouterr().err


def test_the_methods_and_the_floor_take_turns_through_the_matrices() -> None:
    # ours and scipy's LSA are timed pass by pass in turn, each round starting with the next
    # method: a change in the machine's speed then reaches both, not the ratio.
    calls: list[tuple[str, int]] = []
    mats = [np.full((2, 2), float(i)) for i in range(14)]

    def method(name: str):  # type: ignore[no-untyped-def]
        return lambda c: calls.append((name, int(c[0, 0])))

    got = bench._interleaved_us(
        {"a": method("a"), "b": method("b"), "c": method("c")}, mats, repeats=2, inner=2
    )
    assert set(got) == {"a", "b", "c"} and all(v > 0 for v in got.values())
    passes = [calls[i : i + 14] for i in range(0, len(calls), 14)]
    assert len(passes) == 12
    for p in passes:  # a pass: one method, every matrix once, in order
        assert {name for name, _ in p} == {p[0][0]} and [k for _, k in p] == list(range(14))
    order = [p[0][0] for p in passes]
    assert order == ["a", "b", "c", "b", "c", "a", "c", "a", "b", "a", "b", "c"]
