"""Hostile Sumatra snapshots: refused before parsing completes, with the JSON path, in the CLI
and in the board's upload, and never written as a file ``rolecall check`` would refuse."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rolecall.rules as rules
from rolecall.app.server import App, serve
from rolecall.rules.sources.sumatra import MAX_DEPTH, SnapshotError, is_snapshot, parse_snapshot

from tests.conftest import record_notices, run_rolecall

SNAPSHOT = (
    '{"ball": {"pos": [100.0, -200.0, 0.0], "vel": [0.0, 0.0, 0.0]}, "bots": ['
    '{"id": {"number": 0, "color": "YELLOW"},'
    ' "obj": {"pos": [-4000.0, 0.0, 0.0], "vel": [0.5, 0, 0]}},'
    '{"id": {"number": 1, "color": "BLUE"},'
    ' "obj": {"pos": [4000.0, 10.0, 3.0], "vel": [0, 0, 0]}}]}'
)
"""Two robots and the ball, Sumatra's form."""


def snapshot(**changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(SNAPSHOT)
    data.update(changes)
    return data


def deep(levels: int) -> str:
    """A snapshot whose ``stage`` nests ``levels`` arrays deep."""
    text = json.dumps(snapshot(stage="HOLE"))
    return text.replace('"HOLE"', "[" * levels + "]" * levels)


def digits(n: int) -> str:
    """A snapshot whose first robot's x is an integer of ``n`` digits."""
    return json.dumps(snapshot()).replace("-4000.0", "4" * n, 1)


def fast() -> str:
    data = snapshot()
    data["bots"][1]["obj"]["vel"] = [1e30, 0.0, 0.0]
    return json.dumps(data)


HOSTILE = {
    "nested 10^4 deep": (deep(10_000), f"stage{'[0]' * (MAX_DEPTH - 1)}: nested deeper"),
    "4,300 digits": (digits(4_300), "bots[0].obj.pos[0]: a number 4,300 characters long"),
    "5,000 digits": (digits(5_000), "bots[0].obj.pos[0]: a number 5,000 characters long"),
    "1e30 m/s": (fast(), "bots[1].obj.vel [1e+30, 0] is 1e+30 m/s; a world holds at most 10"),
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_a_hostile_snapshot_is_refused_naming_its_json_path(case: str) -> None:
    text, message = HOSTILE[case]
    assert is_snapshot(text)  # the board's upload takes it as a snapshot, and says why not
    with pytest.raises(SnapshotError) as info:
        parse_snapshot(text)
    assert message in str(info.value)


def test_nesting_a_snapshot_needs_is_read() -> None:
    assert parse_snapshot(deep(MAX_DEPTH - 1)).referee == "normal_start"
    with pytest.raises(SnapshotError, match="nested deeper"):
        parse_snapshot(deep(MAX_DEPTH))


def test_the_refusal_names_line_and_column_in_the_file() -> None:
    text = json.dumps(snapshot(), indent=2).replace("-4000.0", "9" * 50)
    with pytest.raises(rules.RuleError) as info:
        from rolecall.rules.testing.snapshots import parse_snapshot as to_rules

        to_rules(text, filename="snap.json")
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "9" * 50 in t)
    column = text.splitlines()[line - 1].index("9" * 50) + 1
    assert str(info.value).startswith(f"snap.json:{line}:{column}: bots[0].obj.pos[0]: a number")


@pytest.mark.parametrize("case", list(HOSTILE))
@pytest.mark.parametrize("expect", [True, False])
def test_import_snapshot_refuses_in_one_line_and_writes_nothing(
    case: str, expect: bool, tmp_path: Path
) -> None:
    text, message = HOSTILE[case]
    src = tmp_path / "hostile.json"
    src.write_text(text, encoding="utf-8")
    out = tmp_path / "out.yaml"
    args = ["import-snapshot", str(src), "-o", str(out)] + ([] if expect else ["--no-expect"])
    r = run_rolecall(*args)
    assert r.returncode == 1, r.stdout + r.stderr
    assert f"{src}:" in r.stderr and message in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.fixture(scope="module")
def board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[App]:
    folder = tmp_path_factory.mktemp("board")
    (folder / "playbook.yaml").write_text(rules.default_playbook_text(), encoding="utf-8")
    app = serve(
        rules=folder / "playbook.yaml", tests=folder / "tests", port=0, block=False, worker=False
    )
    yield app
    app.stop()


@pytest.mark.parametrize("case", list(HOSTILE))
@pytest.mark.parametrize("box", ["Upload scenario", "Upload rules"])
def test_the_boards_upload_gives_a_notice_not_a_traceback(
    board: App, case: str, box: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    text, message = HOSTILE[case]
    said = record_notices(board, monkeypatch)
    world = board.session.world
    tab = board.panels.rules
    if box == "Upload scenario":
        assert tab.load_scenario_text(text, "hostile.json") is False
    else:
        assert tab.upload("hostile.json", text.encode("utf-8")) is not None
    assert said[-1][0] == "Snapshot not loaded"
    assert said[-1][1].startswith("hostile.json:") and message in said[-1][1]
    assert board.session.world == world  # the board keeps what it showed
