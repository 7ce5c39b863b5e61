"""TIGERs Sumatra snapshots as scenarios.

The ten snapshots live in ``shared/data/sumatra-snapshots`` beside the repository (their
licence forbids copying them in): found as ``<repo>/../shared/...``, ``/work/shared/...`` or
``$ROLECALL_SUMATRA_SNAPSHOTS``; the tests that need them skip, saying so, where they are absent.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rolecall.rules import DIVISION_B, Planner, RuleError, load_playbook, load_scenario
from rolecall.rules.testing.check import run_scenario
from rolecall.rules.testing.snapshots import is_snapshot, parse_snapshot, scenario_from_snapshot

from tests.conftest import ROOT


def snapshot_folder() -> Path | None:
    candidates = [
        os.environ.get("ROLECALL_SUMATRA_SNAPSHOTS", ""),
        str(ROOT.parent / "shared" / "data" / "sumatra-snapshots"),
        "/work/shared/data/sumatra-snapshots",
    ]
    for c in candidates:
        if c and Path(c).is_dir() and any(Path(c).glob("*.json")):
            return Path(c)
    return None


FOLDER = snapshot_folder()
needs_snapshots = pytest.mark.skipif(
    FOLDER is None,
    reason="TIGERs Sumatra snapshots not found (../shared/data/sumatra-snapshots or "
    "$ROLECALL_SUMATRA_SNAPSHOTS): their licence keeps them out of the repository",
)


def eleven_a_side() -> list[Path]:
    if FOLDER is None:
        return []
    out = []
    for p in sorted(FOLDER.glob("*.json")):
        colors = [b["id"]["color"] for b in json.loads(p.read_text())["bots"]]
        if colors.count("YELLOW") == 11 and colors.count("BLUE") == 11:
            out.append(p)
    return out


@needs_snapshots
def test_the_six_eleven_a_side_snapshots_are_found() -> None:
    assert len(eleven_a_side()) == 6


@needs_snapshots
@pytest.mark.parametrize("us", ["yellow", "blue"])
@pytest.mark.parametrize("path", eleven_a_side(), ids=lambda p: p.stem)
def test_every_11v11_snapshot_loads_and_gets_a_full_assignment(path: Path, us: str) -> None:
    scenario = scenario_from_snapshot(path.read_text(), filename=str(path), us=us)
    world = scenario.world
    assert world.us.color == us and world.us.count == 11 and world.them.count == 11
    assert world.us.keeper is not None and world.them.keeper is not None
    assert world.us.keeper.pos.x < -4, "we defend negative x: our keeper is in our goal"
    frame = Planner(load_playbook()).step(world)
    assert frame.errors == []
    players = {r.id for r in world.us.field_players}
    assert set(frame.assignment) == players, "every field player has a task"
    assert len(frame.tasks) >= len(players)
    assert frame.situation is not None
    broken = [f"{v.rule}: {v.message}" for v in frame.violations]
    assert broken == [], "the shipped playbook's own points break no rule"
    assert frame.unresolved == [], "and every target the board draws is legal"


@needs_snapshots
def test_sides_commands_and_placement_are_read_as_the_snapshot_says() -> None:
    assert FOLDER is not None
    text = (FOLDER / "ballPlacementAtBorder.json").read_text()
    raw = json.loads(text)
    yellow = parse_snapshot(text, us="yellow")
    blue = parse_snapshot(text, us="blue")
    assert yellow.referee == "ball_placement_us" and blue.referee == "ball_placement_them"
    # Sumatra's snapshots have yellow's keeper at positive x: yellow's world is mirrored
    px, py = (v / 1000 for v in raw["placementPos"])
    assert yellow.placement == pytest.approx((-px, -py)) and blue.placement == pytest.approx(
        (px, py)
    )
    bot = next(b for b in raw["bots"] if b["id"] == {"number": 5, "color": "YELLOW"})
    x, y, o = bot["obj"]["pos"]
    r = yellow.us.robot(5)
    assert r is not None and r.pos == pytest.approx((-x / 1000, -y / 1000))
    assert r.orientation == pytest.approx(math.remainder(o + math.pi, math.tau))
    assert r.vel == pytest.approx((-bot["obj"]["vel"][0], -bot["obj"]["vel"][1]))
    forced = parse_snapshot(text, us="yellow", yellow_defends="negative")
    assert forced.us.robot(5).pos == pytest.approx((x / 1000, y / 1000))  # type: ignore[union-attr]
    pen = parse_snapshot((FOLDER / "penalty11vs11.json").read_text(), us="blue")
    assert pen.referee == "prepare_penalty_us"


@needs_snapshots
def test_import_snapshot_writes_a_scenario_that_passes_as_a_test(tmp_path: Path) -> None:
    assert FOLDER is not None
    out = tmp_path / "corner.yaml"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "rolecall",
            "import-snapshot",
            str(FOLDER / "cornerKick11vs11.json"),
            "-o",
            str(out),
            "--us",
            "blue",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    scenario = load_scenario(out)
    assert scenario.name == "Sumatra snapshot cornerKick11vs11.json"
    assert scenario.world.referee == "stop" and scenario.world.us.color == "blue"
    results = run_scenario(scenario, load_playbook())
    assert len(results) == 1 and results[0].passed, results[0].failures


def minimal(**extra: object) -> str:
    data = {
        "ball": {"pos": [100.0, -200.0, 0.0], "vel": [0.0, 0.0, 0.0]},
        "bots": [
            {
                "id": {"number": 0, "color": "YELLOW"},
                "obj": {"pos": [-4000.0, 0.0, 0.0], "vel": [0.5, 0.0, 0.0]},
            },
            {
                "id": {"number": 1, "color": "BLUE"},
                "obj": {"pos": [4000.0, 10.0, 3.0], "vel": [0.0, 0.0, 0.0]},
            },
        ],
        **extra,
    }
    return json.dumps(data)


def test_a_small_snapshot_reads_without_the_shared_data() -> None:
    assert is_snapshot(minimal()) and not is_snapshot("referee: stop\n")
    w = parse_snapshot(minimal(command="DIRECT_FREE_BLUE"), field="division_b")
    assert w.field is DIVISION_B and w.referee == "direct_free_them"
    assert w.us.robot(0).pos == (-4.0, 0.0) and w.us.robot(0).vel == (0.5, 0.0)  # type: ignore[union-attr]
    assert w.us.keeper_id == 0 and w.them.keeper_id == 1
    assert w.ball.pos == pytest.approx((0.1, -0.2))
    assert parse_snapshot(minimal()).referee == "normal_start"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{nope", "snap.json:1:2: not JSON"),
        ('{"ball": {}}', "not a Sumatra snapshot"),
        (minimal(command="KICK_IT"), "unknown SSL referee command 'KICK_IT'"),
        (minimal().replace('"YELLOW"', '"GREEN"'), "bots[0].id.color must be YELLOW or BLUE"),
        (minimal().replace("-4000.0, 0.0, 0.0", "-9000.0, 0.0, 0.0"), "bots[0] (yellow 0)"),
        (
            minimal().replace('"number": 1', '"number": 0').replace('"BLUE"', '"YELLOW"'),
            "yellow robot 0 appears twice",
        ),
        (minimal().replace("[100.0, -200.0, 0.0]", '["x", 1]'), "ball.pos must be a list"),
    ],
)
def test_bad_snapshots_say_what_is_wrong(text: str, message: str) -> None:
    with pytest.raises(RuleError) as info:
        parse_snapshot(text, filename="snap.json")
    assert message in str(info.value)
