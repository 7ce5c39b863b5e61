"""What the panel keeps in view, in headless Chromium (issue 19, item 8): the failing line of
the rules under the editor, and the last Save-as-test result after its notice has gone."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rolecall.rules import default_playbook_text

from tests.support import wait_until

from .conftest import free_port

SHIPPED = default_playbook_text()


@pytest.fixture(scope="module")
def board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    from rolecall.app.server import serve

    folder: Path = tmp_path_factory.mktemp("kept")
    rules_file = folder / "playbook.yaml"
    rules_file.write_text(SHIPPED, encoding="utf-8")
    app = serve(rules=rules_file, tests=folder / "tests", port=free_port(), block=False)
    try:
        app.process()
        yield app
    finally:
        app.stop()


@pytest.fixture(scope="module")
def page(browser: Any, board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    pg = context.new_page()
    pg.goto(board.url)
    pg.get_by_text("situation:").first.wait_for(timeout=60_000)
    yield pg
    context.close()


def test_a_broken_apply_shows_the_numbered_line_under_the_editor(page: Any, board: Any) -> None:
    lines = SHIPPED.splitlines()
    n = len(lines) - 3
    lines[n - 1] += " ((("
    bad = "\n".join(lines) + "\n"
    page.get_by_role("tab", name="Rules").click()
    editor = page.locator("textarea").first
    editor.fill(bad)
    wait_until(lambda: board.panels.rules.editor.value == bad, what="the edited text")
    page.get_by_role("button", name="apply").click()
    page.get_by_text("Rules not applied").first.wait_for(timeout=20_000)
    err_line = int(board.panels.rules.error_view.content.split()[1].rstrip(","))
    page.get_by_text(f"Line {err_line}, column").first.wait_for(timeout=20_000)
    body = page.locator("body").inner_text()
    assert f">{err_line} | " in body and f" {err_line - 1} | " in body
    editor.fill(SHIPPED)
    wait_until(lambda: board.panels.rules.editor.value == SHIPPED, what="the good text")
    page.get_by_role("button", name="apply").click()
    wait_until(lambda: board.panels.rules.error_view.content == "", what="the excerpt to go")


def test_the_last_save_as_test_stays_after_its_notice(page: Any, board: Any) -> None:
    page.get_by_role("tab", name="Rules").click()
    page.get_by_role("button", name="Save as test").click()
    page.get_by_text("Last: Test saved").first.wait_for(timeout=20_000)
    time.sleep(6)  # the notice closes after 4 s; the panel keeps the result
    body = page.locator("body").inner_text()
    assert "Last: Test saved" in body and "rolecall check" in body
    assert str(board.session.places.tests) in body
