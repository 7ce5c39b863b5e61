"""The report benchmark (``rolecall bench``) runs and prints its table."""

from __future__ import annotations

from rolecall.app.bench import logs as bench


def test_the_report_benchmark_table_runs_small() -> None:
    rows = bench.measure_report(5.0, logs=2)
    text = bench.format_report_table(rows)
    assert "report of one match" in text and "--jobs 2" in text and "peak MB" in text
    one, folder1, folder2, floor1, floor2 = rows
    assert float(one[2]) > 0 and one[5].endswith("x")
    assert folder1[7] == "1.0x" and folder2[7].endswith("x")
    # --jobs 2's cpu is its workers' too (the parent alone does next to nothing)
    assert float(folder2[3]) > 0.5 * float(folder1[3]) > 0
    # the machine's floor: the same pool on busy work, beside the folder's speed-up
    assert "floor" in floor1[0] and floor1[7] == "1.0x"
    assert float(floor2[7].rstrip("x")) > 0 and float(floor1[2]) > 0
    assert float(one[4]) > 0  # the report's own peak memory, measured
