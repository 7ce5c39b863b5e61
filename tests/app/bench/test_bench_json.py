"""``rolecall bench --json``: every table as data, the same data the text tables print from."""

from __future__ import annotations

import json
from collections.abc import Callable
from types import ModuleType

import pytest
from rolecall.app import cli
from rolecall.app.bench import board, compare, floor, frame, logs, playback, solver
from rolecall.app.bench.table import Table, to_json

SMALL: dict[str, list[str]] = {  # the quick modes, cut further so the test stays short
    "solver": ["--quick", "--repeats", "1"],
    "frame": ["--frames", "3"],
    "floor": ["--frames", str(floor.WARMUP + 3), "--seconds", "3"],
    "board": ["--frames", "4"],
    "logs": ["--quick", "--frames", "120", "--report-seconds", "6"],
    "playback": ["--frames", "40"],
    "compare": ["--seconds", "3"],
}


def _small(monkeypatch: pytest.MonkeyPatch) -> dict[str, list[list[str]]]:
    """Each bench's ``tables`` run on :data:`SMALL`'s input; returns what the command asked for."""
    asked: dict[str, list[list[str]]] = {}
    for module in (solver, frame, floor, board, logs, playback, compare):
        name = module.__name__.rpartition(".")[2]
        real: Callable[[list[str] | None], dict[str, Table]] = module.tables

        def small(
            argv: list[str] | None = None,
            name: str = name,
            real: Callable[[list[str] | None], dict[str, Table]] = real,
        ) -> dict[str, Table]:
            asked.setdefault(name, []).append(list(argv or []))
            return real(SMALL[name])

        monkeypatch.setattr(module, "tables", small)
    return asked


def _table(data: dict[str, object]) -> Table:
    return Table(data["title"], data["units"], data["rows"], data["notes"])  # type: ignore[arg-type]


def test_bench_json_prints_one_object_with_a_key_per_table(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    asked = _small(monkeypatch)
    assert cli.main(["bench", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)  # the whole output is one JSON object
    assert list(out) == [
        "solver",
        "frame",
        "frame_cost_models",
        "frame_floor",
        "frame_floor_log",
        "board_motion",
        "board",
        "logs",
        "logs_report",
        "playback",
        "compare",
    ]
    assert asked == {  # the quick modes, as the text tables run them
        "solver": [["--quick"]],
        "frame": [["--frames", "100"]],
        "floor": [["--frames", "100", "--seconds", "10"]],
        "board": [["--frames", "60"]],
        "logs": [["--quick"]],
        "playback": [["--frames", "120"]],
        "compare": [["--quick"]],
    }
    for key, data in out.items():
        assert data["title"] and data["rows"], key
        for row in data["rows"]:
            assert set(row) <= set(data["units"]), (key, row)  # every cell has a unit
            assert any(isinstance(v, int | float) for v in row.values()), (key, row)
    sizes = [r["size"] for r in out["solver"]["rows"]]
    assert "11x11" in sizes and "1000x1000" not in sizes  # quick: no 1000x1000
    assert [r["situation (referee)"] for r in out["frame"]["rows"]] == list(frame.REFEREES)
    for r in out["frame"]["rows"]:  # the goal's ratio is the frame over the LSA beside it
        assert r["x LSA"] == pytest.approx(r["frame"] / r["LSA"])
    for r in out["frame_cost_models"]["rows"]:
        assert r["time x LSA"] == pytest.approx(r["time"] / r["LSA"])
    split = out["frame_floor"]["rows"]
    assert [r["situation (referee)"] for r in split] == list(frame.REFEREES)
    for r in split:  # the frame split in three; the floor is what no evaluator can remove
        assert r["evaluator"] + r["library"] + r["rest"] == pytest.approx(r["frame"])
        assert r["floor"] == pytest.approx(r["library"] + r["rest"])
        assert r["floor x LSA"] == pytest.approx(r["floor"] / r["LSA"])
        assert r["calls"] > 0  # the shipped playbook calls the library in every situation
    log_split = out["frame_floor_log"]["rows"]
    assert [r["analysis"] for r in log_split] == ["our team", "their team"]
    for r in log_split:  # 3 s at 60 Hz, read as analyze --log reads it
        assert r["frames"] == 180
        assert r["evaluator"] + r["library"] == pytest.approx(r["analyze"])
        assert r["floor"] == pytest.approx(r["whole"] - r["evaluator"])
        assert r["whole vs real time"] == pytest.approx(1e6 / 60 / r["whole"])
        assert r["floor vs real time"] == pytest.approx(1e6 / 60 / r["floor"])
    assert [r["case"] for r in out["board"]["rows"]] == [c[0] for c in board.CASES]
    analysis = [r for r in out["logs"]["rows"] if r["step"] == "analysis, our team"]
    assert analysis and analysis[0]["frames"] == 120 and analysis[0]["vs real time"] > 0
    parts = {r["part"]: r for r in out["playback"]["rows"]}
    whole = parts.pop("the whole round")
    assert len(parts) == 3 and whole["of budget"] == pytest.approx(
        whole["median"] / playback.BUDGET_MS
    )
    assert sum(r["median"] for r in parts.values()) == pytest.approx(whole["median"], rel=0.5)
    for r in out["playback"]["rows"]:  # the tail, and how many rounds a frame came late
        assert r["median"] <= r["p90"] <= r["p99"] <= r["max"], r
        assert 0 <= r["late"] <= r["rounds"] >= 20, r
    assert max(r["late"] for r in parts.values()) <= whole["late"]  # a part late: the round too


_RUNS: dict[str, dict[str, object]] = {}


def _json_of(module: ModuleType) -> dict[str, object]:
    """The module's tables (on :data:`SMALL`) through JSON, run once for all its tables."""
    name = module.__name__.rpartition(".")[2]
    if name not in _RUNS:
        _RUNS[name] = json.loads(to_json(module.tables(SMALL[name])))
    return _RUNS[name]


@pytest.mark.parametrize(
    ("module", "key", "fmt"),
    [
        (frame, "frame", frame.format_table),
        (frame, "frame_cost_models", frame.format_cost_models),
        (floor, "frame_floor", floor.format_table),
        (floor, "frame_floor_log", floor.format_table),
        (board, "board_motion", board.format_motion),
        (board, "board", board.format_table),
        (logs, "logs", logs.format_table),
        (logs, "logs_report", logs.format_report_table),
        (playback, "playback", playback.format_table),
        (solver, "solver", solver.format_table),
        (compare, "compare", compare.format_table),
    ],
)
def test_the_text_table_prints_the_jsons_numbers(
    module: ModuleType, key: str, fmt: Callable[[Table], str]
) -> None:
    data = _json_of(module)[key]
    assert isinstance(data, dict)
    text = fmt(_table(data))  # the text, printed from the JSON's own data
    first = next(iter(data["units"]))
    for row in data["rows"]:
        line = next(ln for ln in text.splitlines() if ln.startswith(str(row[first])))
        shown = line[len(str(row[first])) :].split()
        numbers = [v for k, v in row.items() if isinstance(v, float) and k in text.splitlines()[1]]
        assert numbers, row
        for v in numbers:  # each measured number is on the row's line, as printed
            assert any(_close(s, v) for s in shown), (v, line)


def _close(shown: str, value: float) -> bool:
    """Whether ``shown`` is ``value`` printed to its own precision (µs, ratios, percentages)."""
    core = shown.removeprefix("~").removesuffix("x")
    try:
        if core.endswith("%"):
            return abs(float(core[:-1]) / 100 - value) <= 0.005 + 1e-9
        number = float(core)
    except ValueError:
        return False
    digits = core.split("e")[0]
    places = len(digits.partition(".")[2])
    scale = 10 ** int(core.split("e")[1]) if "e" in core else 1
    return abs(number - value) <= 0.5 * 10**-places * scale + 1e-9


def test_bench_json_and_browser_refuse_together(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["bench", "--json", "--browser"]) == 2
    assert "--json" in capsys.readouterr().err
