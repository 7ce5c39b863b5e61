"""Nothing written into the ``--tests`` folder leaves it through a link.

A cloned scenario repository may hold symlinks, dangling ones too: *Save as test* and the match
panel's *Cut* (which share :meth:`Places.save_test`) write only new plain files in the folder,
skip every name something already has, and name the true path in their notice.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.board.places import Places, numbered
from rolecall.app.games.match_source import MatchPlayer, cut_name
from rolecall.app.server import App, serve
from rolecall.rules.files import create_new_file
from rolecall.rules.sources.synth import Synth, write_log

from tests.conftest import record_notices


@pytest.fixture
def outside(tmp_path: Path) -> Path:
    (tmp_path / "outside").mkdir()
    return tmp_path / "outside"


@pytest.fixture
def places(tmp_path: Path) -> Places:
    (tmp_path / "tests").mkdir()
    return Places.of(tmp_path / "playbook.yaml", tmp_path / "tests")


def test_a_dangling_link_is_never_written_through(places: Places, outside: Path) -> None:
    target = outside / "victim.yaml"
    (places.tests / "corner.yaml").symlink_to(target)
    with pytest.raises(FileExistsError, match="symlink"):
        places.save_test("x: 1\n", "corner")
    assert not target.exists() and not os.path.lexists(outside / "corner.yaml")
    assert (places.tests / "corner.yaml").is_symlink()  # the planted link is left alone


def test_a_link_to_a_file_is_neither_followed_nor_replaced(places: Places, outside: Path) -> None:
    target = outside / "victim.yaml"
    target.write_text("theirs\n", encoding="utf-8")
    (places.tests / "corner.yaml").symlink_to(target)
    with pytest.raises(FileExistsError):
        places.save_test("x: 1\n", "corner.yaml")
    assert target.read_text(encoding="utf-8") == "theirs\n"
    assert (places.tests / "corner.yaml").is_symlink()


def test_an_auto_chosen_name_skips_planted_and_taken_names(places: Places, outside: Path) -> None:
    (places.tests / "test_kickoff_1.yaml").symlink_to(outside / "one.yaml")  # dangling
    (places.tests / "test_kickoff_2.yaml").write_text("mine\n", encoding="utf-8")
    (places.tests / "test_kickoff_3.yaml").mkdir()
    path = places.save_test("x: 1\n", names=numbered("test_kickoff"))
    assert path == places.tests / "test_kickoff_4.yaml"
    assert path.read_text(encoding="utf-8") == "x: 1\n" and not path.is_symlink()
    assert list(outside.iterdir()) == []
    assert (places.tests / "test_kickoff_2.yaml").read_text(encoding="utf-8") == "mine\n"


def test_the_written_file_is_whole_and_no_temporary_is_left(places: Places) -> None:
    text = "name: big\n" + "# padding\n" * 100_000
    path = places.save_test(text, "big")
    assert path.read_text(encoding="utf-8") == text
    assert sorted(p.name for p in places.tests.iterdir()) == ["big.yaml"]


def test_the_true_path_is_named_when_the_folder_is_reached_through_a_link(
    tmp_path: Path,
) -> None:
    real = tmp_path / "real_tests"
    real.mkdir()
    (tmp_path / "tests").symlink_to(real)
    path = create_new_file(tmp_path / "tests" / "a.yaml", "x: 1\n")
    assert path == real / "a.yaml" and path.read_text(encoding="utf-8") == "x: 1\n"


@pytest.fixture
def board(tmp_path: Path) -> Iterator[App]:
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    (tmp_path / "tests").mkdir()
    app = serve(rules=rules_file, tests=tmp_path / "tests", port=0, block=False, worker=False)
    assert app.process() is not None
    yield app
    app.stop()


def test_save_as_test_skips_a_planted_link_and_names_the_true_path(
    board: App, outside: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    said = record_notices(board, monkeypatch)
    tests = board.session.places.tests
    situation = board.session.export_test(tests).situation
    planted = tests / f"test_{situation}_1.yaml"
    planted.symlink_to(outside / "victim.yaml")
    path = board.panels.rules.save_test()
    assert path == tests / f"test_{situation}_2.yaml" and path.is_file()
    assert not path.is_symlink() and list(outside.iterdir()) == []
    title, body = said[-1]
    assert title == "Test saved" and body.startswith(str(path))
    # a name the coach gives that a link holds: refused with a notice, nothing written outside
    (tests / "corner.yaml").symlink_to(outside / "corner.yaml")
    assert board.panels.rules.save_test("corner") is None
    title, body = said[-1]
    assert title == "Test not saved" and "corner.yaml exists" in body
    assert list(outside.iterdir()) == []


def test_the_match_panels_cut_skips_a_planted_link(
    tmp_path: Path, outside: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = tmp_path / "final.log.gz"
    write_log(log, Synth(duration=5.0, cameras=2))
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    tests = tmp_path / "tests"
    tests.mkdir()
    app = serve(
        rules=rules_file, tests=tests, port=0, block=False, worker=False, log=log, match={"at": 2}
    )
    try:
        assert isinstance(app.source, MatchPlayer) and app.source.wait_ready()
        app.work()
        said = record_notices(app, monkeypatch)
        name = cut_name(log, app.source.time, None)
        (tests / name).symlink_to(outside / name)  # the name the cut would choose
        path = app.match_panel.save_cut(stretch=False)  # type: ignore[attr-defined]
        assert path == tests / name.replace(".yaml", "_2.yaml") and path.is_file()
        assert list(outside.iterdir()) == []
        assert said[-1][0] == "Cut the moment" and str(path) in said[-1][1]
    finally:
        app.stop()
