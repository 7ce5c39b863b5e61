"""Legible at a glance, in headless Chromium at 1280×800 (issue 21):

* every label reads at 4.5:1 or more and every robot number is 12 px tall or more, measured on
  screenshots of the default board, Fig. 3 with both analyzers and Division A;
* a ball placement's target is dragged with the mouse;
* W/Q (and S/E) zoom within the wheel's limits;
* the Timeline's x axis reads the Time slider's seconds, and playback stops at the end;
* a plain drag and a shift-drag leave no error of our own in the console;
* (another page's edit stays announced for 8 s: tests/e2e/test_board_browser.py).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rolecall.app.bench.chromium import wait_for_viewer
from rolecall.app.bench.legibility import measure
from rolecall.app.board.session import Entity
from rolecall.app.scene.camera import MIN_HEIGHT
from rolecall.rules import Vec, parse_scenario

from tests.support import wait_until

from .viewer import (
    board_caught_up,
    camera_still,
    free_grass,
    page_caught_up,
    page_frames,
    project,
    reset_board,
)

W, H = 1280, 800
FIG3 = Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig3_free_kick.yaml"


@pytest.fixture(scope="module")
def app() -> Iterator[Any]:
    from rolecall.app.server import serve

    board = serve(port=0, block=False)
    try:
        yield board
    finally:
        board.stop()


@pytest.fixture(scope="module")
def start(app: Any) -> Any:
    """The scenario the module's board opened with (taken before any test edits it)."""
    return app.session.scenario


@pytest.fixture(autouse=True)
def fresh(app: Any, start: Any) -> None:
    """Each test starts from the opening world, paused, our analyzer shown: no result
    depends on the order the tests run in."""
    reset_board(app, start)


@pytest.fixture(scope="module")
def page(browser: Any, app: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": W, "height": H})
    pg = context.new_page()
    pg.errors = []  # type: ignore[attr-defined]
    pg.on("console", lambda m: pg.errors.append(m.text) if m.type == "error" else None)  # type: ignore[attr-defined]
    pg.goto(app.url)
    wait_for_viewer(pg)
    pg.get_by_text("situation:").first.wait_for(timeout=60_000)
    wait_until(lambda: len(app.server.get_clients()) == 1, what="client connected")
    client = next(iter(app.server.get_clients().values()))
    wait_until(lambda: client.client_id in app.scene.camera_for, what="camera fit")
    wait_until(camera_still(client), timeout=40.0, what="camera to settle")
    yield pg
    context.close()


def client_of(app: Any) -> Any:
    return next(iter(app.server.get_clients().values()))


def settled_shot(page: Any, app: Any) -> Any:
    app.request_frame(fit_camera=True)
    board_caught_up(app)
    page_caught_up(page, client_of(app))
    wait_until(camera_still(client_of(app)), timeout=40.0, what="camera to settle")
    page.add_style_tag(content="[class*=Notification] { display: none !important; }")
    page_frames(page, 2)
    box = page.locator("canvas").first.bounding_box()
    return measure(page.screenshot(), app, canvas=box)


def test_labels_read_at_4_5_to_1_and_numbers_are_12_px(page: Any, app: Any) -> None:
    pytest.importorskip("PIL")
    default = settled_shot(page, app)
    assert len(default.labels) >= 5 and len(default.digits) >= 10
    assert default.worst_contrast >= 4.5, default.summary()
    assert default.smallest_digit >= 12, default.summary()
    app.panels.rules.load_scenario_text(FIG3.read_text(encoding="utf-8"), FIG3.name)
    app.set_view("both")
    fig3 = settled_shot(page, app)
    assert len(fig3.labels) == 12 and fig3.worst_contrast >= 4.5, fig3.summary()
    assert fig3.smallest_digit >= 12, fig3.summary()
    # Theirs on dark plates, ours on white: told apart on the screen.
    plates = {r.plate for r in fig3.labels}
    assert (255, 255, 255) in plates and any(max(p) < 80 for p in plates), plates
    app.session.set_field("division_a")
    div_a = settled_shot(page, app)
    assert div_a.worst_contrast >= 4.5, div_a.summary()
    assert div_a.smallest_digit >= 12, div_a.summary()  # the biggest field, the default zoom
    app.session.set_field("division_b")
    app.set_view("ours")


def test_a_ball_placements_target_is_dragged_on_the_board(page: Any, app: Any) -> None:
    app.session.pause()
    app.session.set_referee("ball_placement_us")
    first = app.session.world.placement
    assert first is not None and first.dist(app.session.world.ball.pos) > 0.5
    target = free_grass(app)  # where nothing covers the target, for the mouse to grab it
    app.session.move(Entity.placement(), target)
    app.request_frame()

    def drawn() -> bool:
        d = app.scene.last
        return d is not None and any(e.kind == "placement" for e, *_ in d.instances)

    wait_until(drawn, what="the placement target drawn")
    page_caught_up(page, client_of(app))
    box = page.locator("canvas").first.bounding_box()
    goal = Vec(target.x * 0.5, target.y * 0.5)
    u0, v0 = project(app, target, 0.008, box)
    u1, v1 = project(app, goal, 0.008, box)
    page.mouse.move(box["x"] + u0, box["y"] + v0)
    page.mouse.down()
    for k in range(1, 8):
        f = k / 7
        page.mouse.move(box["x"] + u0 + (u1 - u0) * f, box["y"] + v0 + (v1 - v0) * f, steps=2)
        page_frames(page, 1)
    page.mouse.up()

    def placed() -> float:
        p = app.session.world.placement
        return 99.0 if p is None else p.dist(goal)

    wait_until(lambda: placed() < 0.05, what=lambda: f"the target at {goal}: {placed():.2f} m off")
    saved = app.session.scenario_yaml()  # what Download scenario writes
    back = parse_scenario(saved).world.placement
    assert back is not None and back.dist(goal) < 0.05
    app.session.set_referee("normal_start")
    app.request_frame()


def distance(page: Any) -> float:
    return float(page.evaluate("() => window.__viserMutable.cameraControl.distance"))


def test_keys_zoom_within_the_wheels_limits(page: Any, app: Any) -> None:
    client = client_of(app)
    box = page.locator("canvas").first.bounding_box()
    page.mouse.move(box["x"] + 20, box["y"] + 20)
    page.locator("canvas").first.focus()
    start = distance(page)
    page.keyboard.down("KeyQ")
    time.sleep(2.0)  # held for 2 s: the keys zoom per second, not per drawn frame
    page.keyboard.up("KeyQ")
    assert distance(page) < start - 0.2  # Q zooms in
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    for _ in range(6):  # the wheel, all the way in: its closest zoom
        page.mouse.wheel(0, -1500)
        page_frames(page, 2)
    wheel = distance(page)
    page.locator("canvas").first.focus()
    page.keyboard.down("KeyQ")  # Q past the wheel's closest: no further
    time.sleep(3.0)
    page.keyboard.up("KeyQ")
    near = distance(page)
    assert near >= MIN_HEIGHT - 0.01 and near >= min(wheel, MIN_HEIGHT + 0.5) - 0.01
    wait_until(camera_still(client), timeout=30.0, what="the page to report its camera")
    assert float(np.array(client.camera.position)[2]) >= MIN_HEIGHT - 0.05
    page.keyboard.down("KeyE")
    time.sleep(3.0)
    page.keyboard.up("KeyE")
    far = distance(page)
    assert far > near + 0.2  # E zooms out
    assert far <= float(page.evaluate("() => window.__viserMutable.cameraControl.maxDistance"))
    page.get_by_role("button", name="Reset view").click()
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")


def test_the_timeline_reads_seconds_and_playback_stops_at_the_end(page: Any, app: Any) -> None:
    page.get_by_role("tab", name="Timeline").click()
    s = app.session
    assert s.has_sequence and not s.playback.loop
    s.seek(0.0)
    s.set_playback(speed=4.0)
    page.get_by_role("button", name="play").click()
    wait_until(lambda: not s.playback.playing, timeout=30.0, what="playback to stop at the end")
    assert s.playback.time == pytest.approx(s.duration)
    board_caught_up(app)  # the charts redraw once the frames stop
    with app.server.atomic():
        app.panels.timeline.redraw()
    xs = np.asarray(app.panels.timeline.scores_plot.data[0])
    axis = app.panels.timeline.scores_plot.axes[0]
    assert (axis["label"] if isinstance(axis, dict) else axis.label) == "time (s)"
    assert xs[-1] == pytest.approx(app.panels.timeline.time.value, abs=0.05)  # the slider's
    assert xs[-1] == pytest.approx(s.duration, abs=0.05)
    assert np.all(np.diff(xs) >= 0)  # one run: no line back to the start
    assert page.get_by_text("time (s)").count() >= 1
    n = len(s.history)
    page.get_by_label("Loop").check()
    wait_until(lambda: s.playback.loop, what="Loop ticked")
    page.get_by_label("Loop").uncheck()
    drawn = app.frames_drawn
    app.panels.timeline.set_hysteresis(margin=0.0)
    app.panels.timeline.set_hysteresis(margin=0.3)
    assert app.wait_frame(drawn + 1, timeout=20.0), "the new margin drew no frame"
    wait_until(lambda: app.session.margin == 0.3 and not app.session._replay_due, what="re-decided")
    assert len(s.history) == n  # paused: the margin re-decides, no frame is added
    s.set_playback(speed=1.0)
    page.get_by_role("tab", name="Board").click()


def test_drags_leave_no_console_error_of_ours(page: Any, app: Any) -> None:
    page.errors.clear()
    robot = app.session.world.us.robot(2)
    assert robot is not None
    box = page.locator("canvas").first.bounding_box()
    u0, v0 = project(app, robot.pos, 0.15, box)
    page.mouse.move(box["x"] + u0, box["y"] + v0)
    page.keyboard.down("Shift")
    page.mouse.down()
    page.mouse.move(box["x"] + u0 + 40, box["y"] + v0 + 10, steps=5)
    page.mouse.up()
    page.keyboard.up("Shift")
    page_caught_up(page, client_of(app))
    ours = [e for e in page.errors if "passive event listener" not in e]
    assert ours == []
    # viser's own: reported upstream with static/repro_passive_listener.py (see the README).
    app.session.undo()
    app.request_frame()
