"""Fast smoke test of the benchmark (a few small sizes, one repeat)."""

from __future__ import annotations

import math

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
