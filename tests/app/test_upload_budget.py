"""All unfinished uploads share one budget, per page and for the whole board (issue 23).

viser keeps every part of a file until its last part arrives. A page that opens upload after
upload and never finishes one must not fill the server's memory: past the budget its next
upload is refused with a notice, and what it held is freed when it disconnects.
"""

from __future__ import annotations

import pytest
import rolecall.rules as rules
from rolecall.app.guard import MAX_UPLOAD, UploadBudget
from rolecall.app.server import App

from tests.app.pages import Page, open_page
from tests.support import wait_until

BUDGET = UploadBudget()
HALF = MAX_UPLOAD // 2  # one of viser's 512 KB parts


@pytest.fixture
def board(quiet_board: App) -> App:
    return quiet_board


def held(app: App) -> int:
    """Unfinished uploads the board keeps in memory."""
    return len(app.server.gui._current_file_upload_states)


def start_unfinished(page: Page, n: int, name: str = "part") -> None:
    """Opens ``n`` uploads of a 1 MB file and sends the first half of each."""
    for i in range(n):
        page.upload("Upload rules", f"{name}{i}.yaml", b"#" * MAX_UPLOAD, parts_sent=1)


def test_a_page_past_its_budget_is_refused_and_frees_it_on_disconnect(board: App) -> None:
    page = open_page(board)
    wait_until(lambda: board.presence.pages, "the page to join")
    per_page = BUDGET.page_bytes // MAX_UPLOAD  # whole 1 MB files a page may have under way
    start_unfinished(page, per_page)
    wait_until(lambda: held(board) == per_page, f"{per_page} uploads under way")
    start_unfinished(page, 3, name="more")
    body = page.note("Upload refused")
    assert "more0.yaml" in body and f"{BUDGET.page_bytes:,} bytes" in body
    wait_until(lambda: len([t for t, _ in page.notes if t == "Upload refused"]) == 3, "3 refusals")
    assert held(board) == per_page, "refused uploads keep nothing"
    page.close()
    wait_until(lambda: held(board) == 0, "the page's uploads to be freed as it goes")
    # The budget is back: another page uploads a whole file.
    other = open_page(board)
    wait_until(lambda: board.presence.pages, "the second page to join")
    text = rules.default_playbook_text().replace("hysteresis: 0.15", "hysteresis: 0.3")
    other.upload("Upload rules", "mine.yaml", text.encode())
    other.note("Rules applied")
    other.close()


def test_many_pages_share_the_boards_budget(board: App) -> None:
    per_page = BUDGET.page_bytes // MAX_UPLOAD
    full = BUDGET.server_bytes // BUDGET.page_bytes  # pages that fill the board's budget
    pages = [open_page(board) for _ in range(full + 1)]
    try:
        wait_until(lambda: len(board.presence.pages) == full + 1, "every page to join")
        for page in pages[:full]:
            start_unfinished(page, per_page)
        wait_until(lambda: held(board) == full * per_page, "the board's budget used")
        last = pages[-1]
        start_unfinished(last, 1, name="late")
        body = last.note("Upload refused")
        assert "late0.yaml" in body and f"{BUDGET.server_bytes:,} bytes" in body
        assert held(board) == full * per_page
        pages[0].close()
        wait_until(lambda: held(board) == (full - 1) * per_page, "the first page's share freed")
        start_unfinished(last, 1, name="now")
        wait_until(lambda: held(board) == (full - 1) * per_page + 1, "the last page's upload")
    finally:
        for page in pages[1:]:
            page.close()
    wait_until(lambda: held(board) == 0, "all uploads freed")


def test_an_upload_that_sends_more_than_it_declared_is_dropped(board: App) -> None:
    page = open_page(board)
    page.upload("Upload rules", "grows.yaml", b"#" * MAX_UPLOAD, declared=1000)
    body = page.note("Upload refused")
    assert "grows.yaml" in body and "after declaring 1,000" in body
    wait_until(lambda: held(board) == 0, "its parts dropped")
    page.close()
