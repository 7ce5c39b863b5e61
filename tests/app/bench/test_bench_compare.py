"""Smoke test of the method-comparison bench (a few seconds of match, not ten minutes)."""

from __future__ import annotations

from rolecall.app.bench import compare as bench


def test_table_times_the_planner_and_the_full_compare() -> None:
    rows = bench.measure(3.0)
    assert [r[0] for r in rows] == ["planner alone (analyze --log)", "compare, 6 methods"]
    assert rows[0][1] == rows[1][1] and int(rows[0][1]) >= 29  # the same frames at 10 Hz
    text = bench.format_table(rows, 3.0)
    assert "goal: under 0.3 s for 0.05 min" in text and "compare / planner alone (cpu):" in text
    assert ("within the goal" in text) or ("OVER the goal" in text)
