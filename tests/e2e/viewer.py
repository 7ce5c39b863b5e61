"""What the browser tests read off a page and its camera (no test module imports another)."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from rolecall.app.bench.browser import project as canvas_point
from rolecall.rules.geometry import Vec
from viser import _messages as viser_messages

_SYNC = itertools.count(1)


def status_text(page: Any) -> str:
    """The page's text as the coach reads it."""
    return str(page.locator("body").inner_text())


def camera_still(client: Any, quiet: float = 0.5) -> Callable[[], bool]:
    """A condition for :func:`tests.support.wait_until`: the camera has not moved (neither the
    page nor the server changed it) for ``quiet`` seconds, counted from this call at the
    earliest, so a camera change still on its way has had time to arrive."""
    start = time.time()
    return lambda: time.time() - max(start, client.camera.update_timestamp) >= quiet


def page_caught_up(page: Any, client: Any, timeout: float = 30.0) -> None:
    """Returns once the page has applied every message the server queued for ``client`` before
    this call (a camera fit, a scene update) and drawn two frames after it.

    The page applies messages in the order they were sent, once per drawn frame; a marker sent
    behind them shows when it got there. Under load a fit can reach the page seconds late and
    put back a pan the test has just made, which no wait on the server's side can see.
    """
    token = next(_SYNC)
    client._websock_connection.queue_message(
        viser_messages.RunJavascriptMessage(source=f"window.__rolecallSync = {token};")
    )
    page.wait_for_function("(t) => window.__rolecallSync >= t", arg=token, timeout=timeout * 1000)
    page_frames(page, 2)


def free_grass(board: Any) -> Vec:
    """A point on the field far from every robot and the ball."""
    w = board.session.world
    taken = [r.pos for t in (w.us, w.them) for r in t.all_robots] + [w.ball.pos]
    spots = [
        Vec(x * w.field.half_length * 0.8, y * w.field.half_width * 0.8)
        for x in np.linspace(-1, 1, 9)
        for y in np.linspace(-1, 1, 7)
    ]
    return max(spots, key=lambda p: min(p.dist(q) for q in taken))


def project(board: Any, point: Vec, z: float, canvas: Mapping[str, float]) -> tuple[float, float]:
    """Screen position (CSS pixels in the canvas) of a world point, from the camera the
    board's page reported (the benches' projection); ``canvas`` is the canvas's box on the
    page (its CSS width, which the reported drawing buffer shrinks below at low frame rates).
    """
    client = next(iter(board.server.get_clients().values()))
    return canvas_point(client, point, z, canvas=canvas)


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
