"""*Save as test* and the lint on Apply, clicked in headless Chromium.

The held board is made on the server (the drags are the server's part, see
``test_board_browser.py`` for real mouse drags); the page clicks *Save as test* and reads the
notice, and the file it names passes ``rolecall check`` with the roles the page showed.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rolecall.app.board.session import Entity
from rolecall.app.cli import main as rolecall
from rolecall.rules import default_playbook_text, load_scenario

from tests.cases import DRAG, FIG6, HELD_STEP
from tests.support import wait_until

from .conftest import free_port
from .viewer import reset_board


@pytest.fixture(scope="module")
def held_board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """Fig. 6 on a board with its own rules file, hysteresis holding robots 4 and 5."""
    from rolecall.app.server import serve

    folder: Path = tmp_path_factory.mktemp("held")
    rules_file = folder / "playbook.yaml"
    rules_file.write_text(default_playbook_text(), encoding="utf-8")
    app = serve(
        rules=rules_file, scenario=FIG6, tests=folder / "tests", port=free_port(), block=False
    )
    try:
        yield app
    finally:
        app.stop()


@pytest.fixture(scope="module")
def start(held_board: Any) -> Any:
    """The scenario the module's board opened with (Fig. 6, before any test edits it)."""
    return held_board.session.scenario


@pytest.fixture(autouse=True)
def held(held_board: Any, start: Any) -> None:
    """Each test starts at Fig. 6 dragged until hysteresis holds robots 4 and 5."""
    app = held_board
    reset_board(app, start)
    for k in range(1, HELD_STEP + 1):  # one drawn frame per pointer position
        for rid, (a, b) in DRAG.items():
            app.push_drag(Entity.robot("us", rid), a + (b - a) * (k / 10))
        app.process()
    assert app.session.last_frame.results["us"].held


@pytest.fixture(scope="module")
def page(browser: Any, held_board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    pg = context.new_page()
    pg.goto(held_board.url)
    pg.get_by_text("situation:").first.wait_for(timeout=60_000)
    yield pg
    context.close()


def test_save_as_test_in_the_browser_keeps_the_held_roles(
    page: Any, held_board: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    def shows_held_pairs() -> bool:
        text = page.locator("body").inner_text()
        return bool(re.search(r"\b4\s+■?\s*clearer", text)) and bool(
            re.search(r"\b5\s+■?\s*defender", text)
        )

    wait_until(shows_held_pairs, what="the page to show 4 clearer, 5 defender")
    page.get_by_role("tab", name="Rules").click()
    page.get_by_role("button", name="Save as test").click()
    note = page.get_by_text("hysteresis held robot 4 clearer").first
    note.wait_for(timeout=20_000)
    body = page.locator("body").inner_text()
    assert "Test saved" in body
    tests = held_board.session.places.tests
    match = re.search(re.escape(str(tests)) + r"/\S+\.yaml", body)
    assert match, body
    path = Path(match.group(0))
    scenario = load_scenario(path)
    assert scenario.rules == "../playbook.yaml"
    exp = scenario.keyframes[-1].expect[0]
    assert exp.roles is not None and (exp.roles[4], exp.roles[5]) == ("clearer", "defender")
    assert exp.held is True
    capsys.readouterr()
    assert rolecall(["check", str(path)]) == 0


def test_apply_shows_the_lint_findings_in_the_rules_tab(page: Any, held_board: Any) -> None:
    good = held_board.session.rules_text
    start = good.index("  - name: attack\n")
    end = good.index("\n", good.index("    tasks:", start)) + 1
    bad = (
        good[:end]
        + "      - role: defender\n"
        + "        at: toward(ball.pos, our_goal, side(field.center + (0, 1)))\n"
        + good[end:]
    )
    page.get_by_role("tab", name="Rules").click()
    editor = page.locator("textarea").first
    editor.fill(bad)
    wait_until(lambda: held_board.panels.rules.editor.value == bad, what="the edited text")
    page.get_by_role("button", name="apply").click()
    page.get_by_text("Lint: 1 error, 0 notes").first.wait_for(timeout=180_000)
    page.get_by_text("expected a number for 'd'").first.wait_for(timeout=20_000)
    editor.fill(good)
    wait_until(lambda: held_board.panels.rules.editor.value == good, what="the fixed text")
    page.get_by_role("button", name="apply").click()
    page.get_by_text("Lint: clean").first.wait_for(timeout=180_000)
