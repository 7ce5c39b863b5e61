"""A page that goes leaves nothing of itself on the board (issue 23: memory per websocket).

The board keeps a little for each page (its name on the "on this board" line, its camera fit,
its error notices, its unfinished uploads); all of it goes when the page disconnects, so
pages that come and go all day cost nothing lasting.
"""

from __future__ import annotations

import pytest
from rolecall.app.guard import MAX_UPLOAD
from rolecall.app.server import App

from tests.app.pages import open_page
from tests.support import wait_until


@pytest.fixture
def board(quiet_board: App) -> App:
    return quiet_board


def kept_for_pages(app: App) -> dict[str, int]:
    """How many things the board keeps for pages, by kind."""
    return {
        "connected": len(app.server.get_clients()),
        "names": len(app.presence.pages),
        "camera fits": len(app.scene.camera_for),
        "error notices": app.notices.errors_shown(),
        "uploads": len(app.server.gui._current_file_upload_states),
    }


def test_pages_that_come_and_go_leave_nothing_kept_for_them(board: App) -> None:
    nothing = dict.fromkeys(kept_for_pages(board), 0)
    for _ in range(5):
        page = open_page(board)
        wait_until(lambda: board.scene.camera_for and board.presence.pages, "the page's fit")
        page.upload("Upload rules", "big.yaml", b"#" * (MAX_UPLOAD + 1))  # an error notice
        page.note("Upload refused")
        page.upload("Upload rules", "half.yaml", b"#" * MAX_UPLOAD, parts_sent=1)
        wait_until(lambda: board.server.gui._current_file_upload_states, "an unfinished upload")
        assert all(kept_for_pages(board).values()), kept_for_pages(board)
        page.close()
        wait_until(
            lambda: kept_for_pages(board) == nothing,
            lambda: f"the board to let go of the page: {kept_for_pages(board)}",
        )


def test_a_page_that_goes_leaves_the_others_theirs(board: App) -> None:
    stays, goes = open_page(board), open_page(board)
    wait_until(lambda: len(board.scene.camera_for) == 2, "both pages fitted")
    goes.close()
    wait_until(lambda: len(board.presence.pages) == 1, "one page left")
    assert len(board.scene.camera_for) == 1 and len(board.server.get_clients()) == 1
    stays.close()


def test_pages_that_close_at_once_are_not_kept_as_connected(board: App) -> None:
    """A page that closes while the board still greets it (a port scan, a reload storm)."""
    for _ in range(30):
        open_page(board).close()
    wait_until(lambda: not board.server.get_clients(), "every page to disconnect")
    wait_until(
        lambda: not board.presence.pages and not board.scene.camera_for,
        lambda: f"the board to let go of them: {kept_for_pages(board)}",
    )


def test_a_camera_report_handled_after_its_page_went_fits_nothing(board: App) -> None:
    """viser hands camera reports to a thread pool: the last one of a page can be handled
    after the page went and the board let go of it."""
    page = open_page(board)
    wait_until(lambda: board.scene.camera_for, "the page's fit")
    (client,) = board.server.get_clients().values()
    page.close()
    wait_until(lambda: not board.presence.pages and not board.scene.camera_for, "the page gone")
    board.scene.camera.fit([client])  # what its late report does
    assert not board.scene.camera_for
