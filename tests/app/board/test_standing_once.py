"""The board judges the robots standing where the command forbids once per round and team in
view, and its red rings and its read-out's *In a zone now* lines name the same robots."""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import pytest
from rolecall.app.board import standing as standing_module
from rolecall.app.board.session import Entity
from rolecall.app.scene.rulebook_layer import STANDING_RADIUS
from rolecall.app.server import App, serve
from rolecall.rules import FrameResult, Vec, World, default_playbook_text


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(default_playbook_text(), encoding="utf-8")
    a = serve(rules=rules_file, tests=tmp_path / "tests", port=0, block=False, worker=False)
    assert a.process() is not None
    yield a
    a.stop()


@pytest.fixture
def judged(monkeypatch: pytest.MonkeyPatch) -> Counter[str]:
    """How often each team's standing robots were judged (the board's one way to judge them)."""
    calls: Counter[str] = Counter()
    pure = standing_module.standing_robots

    def counted(world: World, frame: FrameResult) -> list:  # type: ignore[type-arg]
        calls[frame.team] += 1
        return pure(world, frame)

    monkeypatch.setattr(standing_module, "standing_robots", counted)
    return calls


def named_in_readout(text: str) -> Counter[int]:
    """Robot ids the read-out's *In a zone now* lines name."""
    ids: Counter[int] = Counter()
    for block in text.split("In a zone now**")[1:]:
        lines = block.split("\n\n")[0]
        ids.update(int(m) for m in re.findall(r"robot (\d+) stands", lines))
    return ids


def test_each_team_is_judged_once_a_round_and_rings_and_lines_agree(
    app: App, judged: Counter[str]
) -> None:
    s = app.session
    s.set_referee("stop")
    s.move(Entity.ball(), Vec(-1.0, 2.0))  # away from everyone
    s.move(Entity.parse("us 3"), Vec(-0.8, 2.1))  # inside the 0.5 m circle around the ball
    s.move(Entity.parse("them 4"), Vec(-1.2, 1.8))
    app.set_view("both")
    app.process(force=True)
    assert judged == {"us": 1, "them": 1}  # once per team, for the layer and the read-out

    drawn = app.rulebook.last
    assert drawn is not None
    assert sorted((team, rid) for team, rid, _ in drawn.standing) == [("them", 4), ("us", 3)]
    for _, _, at in drawn.standing:  # each one ringed on the field, where it stands
        assert any(abs(a.dist(at) - STANDING_RADIUS) < 1e-6 for a, _ in drawn.violation_rings)
    text = str(app.panels.status.content)
    assert named_in_readout(text) == Counter(rid for _, rid, _ in drawn.standing)

    judged.clear()
    app.process(force=True)  # the same world again: a new round, judged again, once
    assert judged == {"us": 1, "them": 1}

    judged.clear()
    app.set_view("ours")
    app.process(force=True)  # their analysis not shown: not judged
    assert judged == {"us": 1}
    drawn = app.rulebook.last
    assert drawn is not None and [(t, r) for t, r, _ in drawn.standing] == [("us", 3)]
    assert named_in_readout(str(app.panels.status.content)) == Counter({3: 1})

    judged.clear()
    s.move(Entity.parse("us 3"), Vec(-0.8, 2.6))  # out of the circle: nobody ringed or named
    app.process(force=True)
    assert judged == {"us": 1}
    assert app.rulebook.last is not None and app.rulebook.last.standing == []
    assert "In a zone now" not in str(app.panels.status.content)
