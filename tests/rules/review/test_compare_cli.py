"""``rolecall compare``: the --json every tool reads, the table, and the errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from rolecall.app.cli import main
from rolecall.assign.methods import METHODS
from rolecall.rules.sources.synth import Synth, write_log

from tests.conftest import SCENARIOS


def _reproduces(data: dict) -> None:  # type: ignore[type-arg]
    assert data["methods"] == list(METHODS)
    for frame in data["frames"]:
        assert set(frame) >= {"t", "source", "methods"}
        for name in METHODS:
            r = frame["methods"][name]
            costs = [c for _, _, c in r["pairs"]]
            assert r["bottleneck"] == max(costs, default=0.0)
            assert r["total"] == math.fsum(costs)
            assert all(isinstance(rid, int) and isinstance(key, str) for rid, key, _ in r["pairs"])
    keys = {
        "bottleneck_mean",
        "bottleneck_p95",
        "bottleneck_max",
        "total_mean",
        "formation_time_mean",
        "switches_per_minute",
        "switches_per_minute_no_hysteresis",
        "differs_from_minimax",
    }
    assert all(keys <= set(data["summary"][m]) for m in METHODS)


def test_worlds_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--worlds", "100", "--json", "-q"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["frames"]) == 100
    assert all(f["t"] is None for f in data["frames"])
    _reproduces(data)


def test_log_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "m.log"
    write_log(path, Synth(duration=8.0, cameras=1))
    assert main(["compare", "--log", str(path), "--from", "0:02", "--rate", "4", "--json"]) == 0
    out = capsys.readouterr()
    data = json.loads(out.out)
    assert data["frames"][0]["t"] == pytest.approx(2.0)
    assert all(f["source"] == str(path) for f in data["frames"])
    _reproduces(data)
    assert "frames compared in" in out.err


def test_scenarios_table(capsys: pytest.CaptureFixture[str]) -> None:
    seq = str(SCENARIOS / "fig6_sequence.yaml")
    assert main(["compare", seq, str(SCENARIOS / "fig6_moment_1.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("method ")
    assert all(any(line.startswith(m + " ") for line in out.splitlines()) for m in METHODS)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare"], "needs SCENARIO files, --log FILE or --worlds N"),
        (["compare", "--worlds", "5", "x.yaml"], "needs SCENARIO files, --log FILE or --worlds N"),
        (["compare", "--worlds", "5", "--from", "3"], "--from, --to and --tracker need --log"),
        (["compare", "--worlds", "0"], "--worlds must be at least 1"),
    ],
)
def test_bad_combinations(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_unreadable_inputs_name_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["compare", str(tmp_path / "none.yaml")]) == 1
    assert "none.yaml" in capsys.readouterr().err
    bad = tmp_path / "bad.log"
    bad.write_bytes(b"not a log at all")
    assert main(["compare", "--log", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error:") and "Traceback" not in err


def test_an_unknown_tracker_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "m.log"
    write_log(path, Synth(duration=2.0, cameras=1))
    assert main(["compare", "--log", str(path), "--tracker", "ER-Force", "-q"]) == 1
    assert "no tracker 'ER-Force'" in capsys.readouterr().err
