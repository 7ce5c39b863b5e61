"""What the browser tests read off a page and its camera (no test module imports another)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rolecall.app.bench.browser import project as canvas_point
from rolecall.rules.geometry import Vec


def status_text(page: Any) -> str:
    """The page's text as the coach reads it."""
    return str(page.locator("body").inner_text())


def camera_still(client: Any, quiet: float = 0.5) -> Callable[[], bool]:
    """A condition for :func:`tests.support.wait_until`: the camera has not moved (neither the
    page nor the server changed it) for ``quiet`` seconds, counted from this call at the
    earliest, so a camera change still on its way has had time to arrive."""
    start = time.time()
    return lambda: time.time() - max(start, client.camera.update_timestamp) >= quiet


def project(board: Any, point: Vec, z: float) -> tuple[float, float]:
    """Screen position (CSS pixels in the canvas) of a world point, from the camera the
    board's page reported (the benches' projection)."""
    client = next(iter(board.server.get_clients().values()))
    return canvas_point(client, point, z)


FRAMES_JS = """(n) => new Promise((done) => {
  const next = (k) => (k <= 0 ? done(true) : requestAnimationFrame(() => next(k - 1)));
  next(n);
})"""


def page_frames(page: Any, n: int = 2) -> None:
    """Returns once the page has drawn ``n`` more animation frames (its input handled first)."""
    page.evaluate(FRAMES_JS, n)


def board_caught_up(board: Any, rounds: int = 2) -> None:
    """Returns once the board's worker has drawn ``rounds`` frames asked for after now, so every
    drag and edit that reached the server before this call is applied and drawn."""
    for _ in range(rounds):
        count = board.frames_drawn + 1
        board.request_frame()
        assert board.wait_frame(count, timeout=20.0), "the board drew no frame"


def reset_board(board: Any, scenario: Any) -> None:
    """Puts a shared board back where its module started: ``scenario``'s first frame, playback
    paused, fresh planners (no hysteresis memory), our analyzer shown; returns once drawn.

    Tests that share a module's live board call it first, so no result depends on the order.
    """
    board.session.pause()
    board.session.load_scenario(scenario)
    board.session.reset_planners()
    board.set_view("ours")
    board_caught_up(board)
