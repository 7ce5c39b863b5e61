"""Real games in headless Chromium: a match log scrubbed from the page, a velocity shift-dragged.

* ``serve --log``: the Match panel's buttons, slider (keyboard), command list and play button
  move the match, and what the page draws is the log's world at that time;
* a shift-drag from a robot with the real mouse and keyboard sets its velocity, and the page
  draws the arrow where the pointer was let go.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rolecall.app.bench.chromium import wait_for_viewer
from rolecall.app.board.velocity import ARROW_SECONDS
from rolecall.app.games.match_source import MatchPlayer
from rolecall.app.scene.field import ROBOT_HEIGHT
from rolecall.rules import Vec
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.synth import Synth, write_log
from rolecall.rules.world import ROBOT_RADIUS

from tests.support import wait_until

from .conftest import free_port
from .viewer import board_caught_up, camera_still, page_frames, project

PIECES_JS = r"""
() => {
  const m = window.__viserMutable;
  let im = null;
  m.nodeRefFromName["/pieces"]?.traverse((o) => {
    if (im === null && o.getMatrixAt && o.instancesCount !== undefined) im = o;
  });
  if (!im) return null;
  const M = new m.scene.matrix.constructor();
  const out = [];
  for (let i = 0; i < im.instancesCount; i++) {
    im.getMatrixAt(i, M);
    out.push([M.elements[12], M.elements[13], M.elements[0]]);
  }
  return out;
}
"""
"""Centre and radius of every disc the page draws (robots, role discs, ball)."""

SEGMENTS_JS = r"""
(name) => {
  const node = window.__viserMutable.nodeRefFromName[name];
  let seg = null;
  if (node) node.traverse((o) => {
    if (seg === null && o.geometry && o.geometry.attributes &&
        o.geometry.attributes.instanceStart) seg = o;
  });
  if (!seg) return null;
  const a = seg.geometry.attributes.instanceStart, b = seg.geometry.attributes.instanceEnd;
  const out = [];
  for (let i = 0; i < a.count; i++) out.push([a.getX(i), a.getY(i), b.getX(i), b.getY(i)]);
  return out;
}
"""


def page_pieces(page: Any) -> np.ndarray:
    got = page.evaluate(PIECES_JS)
    return np.zeros((0, 3)) if got is None else np.array(got, dtype=np.float64)


def drawn_pieces(app: Any) -> np.ndarray:
    d = app.scene.last
    return np.array([(c.x, c.y, r) for _, c, r, *_ in d.instances], dtype=np.float64)


def page_shows_the_board(page: Any, app: Any) -> bool:
    """Whether the discs the page draws are those of the server's last drawn frame."""
    a, b = page_pieces(page), drawn_pieces(app)
    return a.shape == b.shape and bool(np.allclose(a, b, atol=1e-3))


def wait_drawn(page: Any, app: Any, t: float, what: str) -> None:
    """Waits until the server drew the match at ``t`` and the page shows that frame."""

    def drawn() -> bool:
        frame, d = app.session.last_frame, app.scene.last
        if frame is None or d is None or abs(frame.time - t) > 0.05:
            return False
        bodies = sorted(
            (c.x, c.y) for e, c, r, *_ in d.instances if e.kind == "robot" and r == ROBOT_RADIUS
        )
        want = robots_of(frame.world)
        return len(bodies) == len(want) and bool(np.allclose(bodies, want, atol=1e-6))

    wait_until(drawn, what=f"{what}: the server to draw the match at {t} s")
    wait_until(lambda: page_shows_the_board(page, app), what=f"{what}: the page to draw it")


def robots_of(world: Any) -> np.ndarray:
    return np.array(
        sorted((r.pos.x, r.pos.y) for t in (world.us, world.them) for r in t.all_robots)
    )


# -- a match log -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def match_board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    from rolecall.app.server import serve

    folder: Path = tmp_path_factory.mktemp("match")
    log = folder / "final.log"
    write_log(log, Synth(duration=70.0, cameras=2), index=True)
    app = serve(log=log, tests=folder / "tests", port=free_port(), block=False)
    try:
        yield app
    finally:
        app.stop()


@pytest.fixture(scope="module")
def match_page(browser: Any, match_board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    page = context.new_page()
    page.goto(match_board.url)
    wait_for_viewer(page)
    page.get_by_text("of 1:09.99").first.wait_for(timeout=60_000)  # indexed, shown
    yield page
    context.close()


def player(app: Any) -> MatchPlayer:
    assert isinstance(app.source, MatchPlayer)
    return app.source


def shows_log_at(app: Any, t: float) -> bool:
    """Whether the board shows the log's world at ``t`` (robots where the log has them)."""
    with MatchLog.open(app.source.path) as log:
        expected = log.frame_at(t).world
    got = app.session.world
    a, b = robots_of(got), robots_of(expected)
    return a.shape == b.shape and bool(np.allclose(a, b, atol=1e-6))


def test_the_match_panel_moves_the_match_and_the_page_draws_it(
    match_page: Any, match_board: Any
) -> None:
    page, app, p = match_page, match_board, player(match_board)
    p.pause()
    p.seek(0.0)  # the opening, whatever ran before
    text = page.locator("body").inner_text()
    assert "Yellowstone" in text and "Match time (s)" in text
    wait_until(lambda: page_shows_the_board(page, app), what="the opening frame drawn")

    page.get_by_role("button", name="command ▶").click()  # the next referee command
    wait_until(lambda: p.time == pytest.approx(4.0), what=lambda: f"a jump to 4 s, at {p.time}")
    page.get_by_text("prepare_kickoff_them since 0:04.00").first.wait_for(timeout=20_000)
    assert shows_log_at(app, 4.0)
    wait_drawn(page, app, 4.0, "the kick-off")
    kickoff = page_pieces(page)

    slider = page.get_by_role("slider").first  # the match time, by keyboard
    slider.focus()
    page.keyboard.press("End")
    wait_until(lambda: p.time == pytest.approx(p.duration), what="the slider's end")
    wait_drawn(page, app, p.duration, "the end")
    end = page_pieces(page)
    assert end.shape != kickoff.shape or not np.allclose(end, kickoff, atol=0.05)

    page.get_by_label("Jump to").click()  # the list of commands
    page.get_by_role("option", name="0:53.00 direct_free_them").click()
    wait_until(lambda: p.time == pytest.approx(53.0), what="a jump to 53 s")
    wait_drawn(page, app, 53.0, "their free kick")
    assert app.session.world.referee == "direct_free_them" and shows_log_at(app, 53.0)
    assert "direct_free_them since 0:53.00" in page.locator("body").inner_text()

    page.get_by_role("button", name="play", exact=True).click()
    wait_until(lambda: p.time > 54.0, timeout=30.0, what="the match to play on")
    page.get_by_role("button", name="pause", exact=True).click()
    wait_until(lambda: not p.playing, what="pause")
    t = p.time
    board_caught_up(app, rounds=3)  # the worker ticks on: a paused match stays where it is
    assert p.time == t
    wait_drawn(page, app, t, "the paused frame")
    records = [r.time for r in app.session.history]
    assert records[0] == pytest.approx(51.0, abs=0.05) and records[-1] > 54.0  # lead-in + play


def test_a_cut_from_the_page_lands_in_the_test_folder(match_page: Any, match_board: Any) -> None:
    page, app = match_page, match_board
    page.get_by_text("Cut a test").click()
    page.get_by_role("button", name="moment", exact=True).click()
    tests = app.session.places.tests
    page.get_by_text("Cut the moment").first.wait_for(timeout=20_000)  # the notice: written
    (cut,) = list(tests.iterdir())
    assert cut.name.startswith("cut_final_") and "expect:" in cut.read_text()


# -- a velocity --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def board_page(browser: Any, board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1400, "height": 860})
    page = context.new_page()
    page.goto(board.url)
    wait_for_viewer(page)
    page.get_by_text("situation:").first.wait_for(timeout=60_000)
    wait_until(lambda: len(board.server.get_clients()) == 1, what="client connected")
    client = next(iter(board.server.get_clients().values()))
    wait_until(lambda: client.client_id in board.scene.camera_for, what="camera fit")
    wait_until(camera_still(client), timeout=40.0, what="camera to settle")
    yield page
    context.close()


def test_a_shift_drag_from_a_robot_sets_its_velocity_and_the_page_draws_the_arrow(
    board_page: Any, board: Any
) -> None:
    page = board_page
    robot = board.session.world.us.robot(3)
    assert robot is not None and robot.vel == (0.0, 0.0)
    start = robot.pos
    offset = Vec(0.9, 0.45)
    z = ROBOT_HEIGHT  # the grab point is on the robot's top
    box = page.locator("canvas").first.bounding_box()
    u0, v0 = project(board, start, z, box)
    u1, v1 = project(board, start + offset, z, box)
    page.mouse.move(box["x"] + u0, box["y"] + v0)
    page.keyboard.down("Shift")
    page.mouse.down()
    for k in range(1, 6):
        f = k / 5
        page.mouse.move(box["x"] + u0 + (u1 - u0) * f, box["y"] + v0 + (v1 - v0) * f, steps=2)
        page_frames(page, 1)
    page.mouse.up()
    page.keyboard.up("Shift")
    expected = offset / ARROW_SECONDS

    def vel() -> Vec:
        r = board.session.world.us.robot(3)
        return Vec(0.0, 0.0) if r is None else r.vel

    wait_until(
        lambda: vel().dist(expected) < 0.1,
        what=lambda: f"velocity {expected} from the shift-drag: it is {vel()}",
    )
    r = board.session.world.us.robot(3)
    assert r is not None and r.pos.dist(start) < 1e-9  # the robot did not move
    tip = start + r.vel * ARROW_SECONDS

    def arrow_drawn() -> bool:
        segs = page.evaluate(SEGMENTS_JS, "/robots/velocities") or []
        return any(abs(s[2] - tip.x) < 1e-3 and abs(s[3] - tip.y) < 1e-3 for s in segs)

    wait_until(arrow_drawn, what="the arrow drawn in the page")
    assert board.session.last_edit is not None
    assert board.session.last_edit.label == "set the velocity of us 3"
    board.session.undo()
    board.request_frame()
    wait_until(lambda: vel() == (0.0, 0.0), what="undo")
    wait_until(lambda: not arrow_drawn(), what="the arrow gone")
