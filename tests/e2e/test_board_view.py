"""The board as a coach sees it, in headless Chromium at 1280×800.

* the camera stays top-down: dragging the grass pans, arrow keys in a slider move the slider
  and not the view;
* every drawn frame of a playback shows robots, lines, markers and labels of one instant;
* the field gets most of the window, the board controls are on screen, and the role colours
  are on the screen in their true colour.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rolecall.app.bench.chromium import SAMPLER_JS, wait_for_viewer
from rolecall.app.scene.camera import is_top_down
from rolecall.app.scene.field import hex_to_rgb
from rolecall.rules import Vec

from tests.support import wait_until

from .viewer import camera_still, free_grass, page_caught_up, page_frames, project, reset_board

W, H = 1280, 800
HELD_FRAMES = 8  # drawn frames a key is held for (the camera moves on every frame it is held)
SAMPLES = 5  # drawn playback frames compared with the server's
FIG3 = Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig3_free_kick.yaml"


@pytest.fixture(scope="module")
def coach_board() -> Iterator[Any]:
    """The default board (shipped playbook, Fig. 6 opening mid-move) on a free port."""
    from rolecall.app.server import serve

    app = serve(port=0, block=False)
    try:
        yield app
    finally:
        app.stop()


@pytest.fixture(scope="module")
def coach_page(browser: Any, coach_board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": W, "height": H})
    page = context.new_page()
    page.goto(coach_board.url)
    wait_for_viewer(page)
    page.get_by_text("situation:").first.wait_for(timeout=60_000)
    wait_until(lambda: len(coach_board.server.get_clients()) == 1, what="client connected")
    client = next(iter(coach_board.server.get_clients().values()))
    wait_until(lambda: client.client_id in coach_board.scene.camera_for, what="camera fit")
    wait_until(camera_still(client), timeout=40.0, what="camera to settle")
    yield page
    context.close()


@pytest.fixture(scope="module")
def start(coach_board: Any) -> Any:
    """The scenario the module's board opened with (taken before any test edits it)."""
    return coach_board.session.scenario


@pytest.fixture(autouse=True)
def fresh(coach_page: Any, coach_board: Any, start: Any) -> None:
    """Each test starts from the opening world, paused, our analyzer, the camera fitted."""
    reset_board(coach_board, start)
    coach_board.scene.reset_camera()
    wait_until(camera_still(client_of(coach_board)), timeout=40.0, what="camera to settle")
    page_caught_up(coach_page, client_of(coach_board))  # the fit is on the page, not on its way


def client_of(board: Any) -> Any:
    return next(iter(board.server.get_clients().values()))


def page_camera(page: Any) -> dict[str, float]:
    return dict(
        page.evaluate(
            "() => { const c = window.__viserMutable.cameraControl;"
            " return {polar: c.polarAngle, azimuth: c.azimuthAngle, distance: c.distance}; }"
        )
    )


def test_dragging_the_grass_pans_and_never_tilts(coach_page: Any, coach_board: Any) -> None:
    page, client = coach_page, client_of(coach_board)
    before = np.array(client.camera.look_at)
    corrected = coach_board.scene.camera.corrections  # a page still loading may report a tilt
    box = page.locator("canvas").first.bounding_box()
    u, v = project(coach_board, free_grass(coach_board), 0.0, box)
    page.mouse.move(box["x"] + u, box["y"] + v)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(box["x"] + u + 30 * k, box["y"] + v + 18 * k, steps=2)
        page_frames(page, 1)
    page.mouse.up()

    def panned() -> float:
        return float(np.linalg.norm(np.array(client.camera.look_at) - before))

    # it panned (the page's report can come late under load: wait for it, then for the calm)
    wait_until(lambda: panned() > 0.2, timeout=30.0, what=lambda: f"a pan: moved {panned():.2f} m")
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")
    assert is_top_down(client.camera.wxyz), client.camera.wxyz
    assert page_camera(page)["polar"] < 1e-3
    assert coach_board.scene.camera.corrections == corrected  # the page's own lock held
    # The wheel zooms, still from straight above.
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.wheel(0, 300)
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")
    assert is_top_down(client.camera.wxyz)
    page.get_by_role("button", name="Reset view").click()
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")


def test_arrow_keys_in_a_slider_move_the_slider_not_the_view(
    coach_page: Any, coach_board: Any
) -> None:
    page, client = coach_page, client_of(coach_board)
    page.get_by_role("tab", name="Timeline").click()
    slider = page.get_by_role("slider").first
    slider.wait_for(state="visible")
    margin = coach_board.panels.timeline.margin.value
    wxyz, pos = np.array(client.camera.wxyz), np.array(client.camera.position)
    cam = page_camera(page)
    slider.focus()
    for _ in range(26):
        page.keyboard.press("ArrowRight")
    page.keyboard.down("ArrowLeft")  # held, as the camera's key handler expects
    page_frames(page, HELD_FRAMES)
    page.keyboard.up("ArrowLeft")
    wait_until(
        lambda: coach_board.panels.timeline.margin.value != margin, what="the slider to move"
    )
    page_frames(page, HELD_FRAMES)  # time for a camera that moved to say so
    assert np.allclose(client.camera.wxyz, wxyz, atol=1e-6)
    assert np.allclose(client.camera.position, pos, atol=1e-6)
    assert page_camera(page) == pytest.approx(cam, abs=1e-6)
    assert page.evaluate("() => window.__rolecallTopDown.blockedKeys") >= 26
    # With the canvas focused the keys reach the camera, which still cannot turn.
    page.locator("canvas").first.focus()
    page.keyboard.down("ArrowLeft")
    page.keyboard.down("ArrowUp")
    page_frames(page, HELD_FRAMES)
    page.keyboard.up("ArrowLeft")
    page.keyboard.up("ArrowUp")
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")
    assert is_top_down(client.camera.wxyz)
    page.get_by_role("tab", name="Board").click()


def test_the_server_puts_a_tilted_camera_back(coach_page: Any, coach_board: Any) -> None:
    """A client build without the page lock (simulated: the server is told of a tilt)."""
    client = client_of(coach_board)
    cam = client.camera
    look = np.array(cam.look_at)
    with client.atomic():
        cam.position = (look[0], look[1] - 6.0, 8.0)  # 37° off vertical
        cam.look_at = look
    wait_until(lambda: is_top_down(cam.wxyz), timeout=30.0, what="the camera put back top-down")
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")
    assert is_top_down(cam.wxyz)
    coach_board.scene.reset_camera([client])
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")


def test_field_gets_most_of_the_window_and_the_board_controls_are_on_screen(
    coach_page: Any, coach_board: Any
) -> None:
    page = coach_page
    page.get_by_role("tab", name="Board").click()
    canvas = page.locator("canvas").first.bounding_box()
    assert canvas["width"] >= 0.6 * W, canvas
    # The whole field (with run-off) is inside the canvas.
    f = coach_board.session.world.field
    for corner in (Vec(-f.half_length, -f.half_width), Vec(f.half_length, f.half_width)):
        u, v = project(coach_board, corner, 0.0, canvas)
        assert 0 <= u <= canvas["width"] and 0 <= v <= canvas["height"], (corner, u, v)
    for name in ("Analyzer shown", "Referee", "Division", "Robot"):
        box = page.get_by_text(name, exact=True).first.bounding_box()
        assert box is not None and box["y"] + box["height"] <= H, name
    for button in ("undo", "Reset view", "Take out / put back"):
        box = page.get_by_role("button", name=button).first.bounding_box()
        assert box is not None and box["y"] + box["height"] <= H, button


def test_playback_frames_show_one_instant(coach_page: Any, coach_board: Any) -> None:
    """Sampled in the page after each render: robots, lines, markers and label text drawn in
    one frame all belong to the same server frame."""
    page, app = coach_page, coach_board
    app.set_view("both")
    page.get_by_role("tab", name="Timeline").click()
    spec = {
        "lines": ["/analysis/us/lines", "/analysis/them/lines"],
        "pieces": "/pieces",
        "markers": ["/analysis/us/tasks", "/analysis/them/tasks"],
        "text": "/labels/text",
        "keep": True,
    }
    page.evaluate(SAMPLER_JS, spec)
    app.scene.drawn = deque(maxlen=300)  # remember every frame drawn while the page samples
    app.session.set_playback(loop=True)  # the board opens 2 s before the end: keep playing
    app.session.play()
    app.request_frame()
    wait_until(
        lambda: page.evaluate("() => window.__rolecallSampler.samples.length") >= SAMPLES,
        timeout=60.0,
        what=f"{SAMPLES} drawn frames whose lines changed",
    )
    app.session.playback.playing = False
    app.session.set_playback(loop=False)
    samples = page.evaluate("() => window.__rolecallSampler.samples")
    drawn = list(app.scene.drawn)
    keys = {name: team for team in ("us", "them") for name in [f"/analysis/{team}/lines"]}

    def pieces_of(d: Any) -> np.ndarray:
        return np.array([(c.x, c.y) for _, c, *_ in d.instances], np.float32)

    matched = 0
    for s in samples:
        got = np.array(s["pieces"], np.float32)[:, :2]
        frame = next(
            (d for d in reversed(drawn) if pieces_of(d).shape == got.shape
             and np.allclose(pieces_of(d), got, atol=1e-4)),
            None,
        )  # fmt: skip
        if frame is None:
            continue  # drawn before the recording started
        matched += 1
        for name, team in keys.items():
            want = np.array([(a.x, a.y, b.x, b.y) for a, b in frame.lines.get(team, [])])
            seg = np.array(s["lines"][name], np.float32)
            if len(want) == 0:
                assert np.all(seg[:, 2] < -1), f"{team}: stale lines drawn"
            else:
                assert np.allclose(seg[:, [0, 1, 3, 4]], want, atol=1e-4), f"{team} lines"
        for team in ("us", "them"):
            pts, _ = frame.markers.get(team, ([], []))
            got_pts = np.array(s["markers"][f"/analysis/{team}/tasks"], np.float32)
            if pts:
                assert np.allclose(got_pts[:, :2], [(p.x, p.y) for p in pts], atol=1e-4)
        first = frame.text[0]
        assert np.allclose(s["text"][0][:2], first[0], atol=1e-4) and np.allclose(
            s["text"][0][3:5], first[1], atol=1e-4
        ), "label text of another frame"
    assert matched >= 0.8 * len(samples), f"{matched} of {len(samples)} frames matched"
    app.set_view("ours")
    page.get_by_role("tab", name="Board").click()


def colour_pixels(png: bytes, rgb: tuple[int, int, int], tol: float = 18.0) -> int:
    from io import BytesIO

    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.float32)
    return int((np.linalg.norm(img - np.array(rgb, np.float32), axis=2) < tol).sum())


def test_screenshot_shows_the_role_colours_as_they_are(coach_page: Any, coach_board: Any) -> None:
    pytest.importorskip("PIL")
    app, page = coach_board, coach_page
    assert app.panels.rules.load_scenario_text(FIG3.read_text(encoding="utf-8"), FIG3.name)
    app.set_view("both")
    wait_until(lambda: app.session.last_frame.results.get("them") is not None, what="both views")
    client = client_of(app)
    wait_until(camera_still(client), timeout=30.0, what="camera to settle")
    canvas = page.locator("canvas").first.bounding_box()
    colors = {n: r.color for n, r in app.session.playbook.roles.items()}
    roles = ("ball_handler", "marker", "defender")
    png = b""

    def all_on_screen() -> bool:  # once the page draws Fig. 3, every colour is there
        nonlocal png
        png = page.screenshot(clip=canvas)
        return all(colour_pixels(png, hex_to_rgb(colors[role])) > 40 for role in roles)

    wait_until(all_on_screen, what="the role colours on screen as themselves")
    for role in roles:
        rgb = hex_to_rgb(colors[role])
        assert colour_pixels(png, rgb) > 40, f"{role} {colors[role]} not on screen as itself"
    # ... and not the washed-out pastel three.js made of it before.
    pale = (236, 116, 115)
    assert colour_pixels(png, pale, tol=10) < 20
    app.set_view("ours")


def test_camera_fit_uses_the_canvas_beside_the_panel(coach_page: Any, coach_board: Any) -> None:
    client = client_of(coach_board)
    cam = client.camera
    assert cam.image_width / cam.image_height == pytest.approx(
        coach_page.locator("canvas").first.bounding_box()["width"] / H, rel=0.05
    )
    assert math.degrees(cam.fov) == pytest.approx(30.0, abs=0.1)
