"""The SSL rules on the board, in headless Chromium at 1280×800.

* under a stop command the ball circle is drawn, faint, and *Show zones* hides it;
* a coach's point that breaks a rule is ringed red on the canvas and named in the panel;
* ticking *Ball in play* at their free kick lifts the restriction: the red ring goes.
"""

from __future__ import annotations

from collections.abc import Iterator
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rolecall.app.scene.rulebook_style import VIOLATION_RGB
from rolecall.rules import Vec

from tests.cases import CLOSE
from tests.support import wait_until

from .conftest import free_port
from .viewer import camera_still, project, status_text

W, H = 1280, 800


@pytest.fixture(scope="module")
def rule_board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """A board running rules that put the ball handler 0.2 m behind the ball."""
    from rolecall.app.board.session import default_world
    from rolecall.app.server import serve
    from rolecall.rules import dump_scenario

    folder: Path = tmp_path_factory.mktemp("rulebook")
    (folder / "close.yaml").write_text(CLOSE, encoding="utf-8")
    (folder / "world.yaml").write_text(dump_scenario(default_world("division_b")), encoding="utf-8")
    app = serve(
        rules=folder / "close.yaml",
        scenario=folder / "world.yaml",
        tests=folder / "tests",
        port=free_port(),
        block=False,
    )
    try:
        yield app
    finally:
        app.stop()


@pytest.fixture(scope="module")
def rule_page(browser: Any, rule_board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": W, "height": H})
    page = context.new_page()
    page.goto(rule_board.url)
    page.locator("canvas").first.wait_for(state="visible", timeout=60_000)
    page.get_by_text("situation:").first.wait_for(timeout=60_000)
    wait_until(lambda: len(rule_board.server.get_clients()) == 1, what="client connected")
    client = next(iter(rule_board.server.get_clients().values()))
    wait_until(lambda: client.client_id in rule_board.scene.camera_for, what="camera fit")
    wait_until(camera_still(client), timeout=40.0, what="camera to settle")
    page.add_style_tag(content="[class*=Notification] { display: none !important; }")
    yield page
    context.close()


def canvas_image(page: Any) -> np.ndarray:
    from PIL import Image

    box = page.locator("canvas").first.bounding_box()
    png = page.screenshot(clip=box)
    return np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.float32)


def pixel(img: np.ndarray, board: Any, p: Vec) -> np.ndarray:
    """The mean colour of the 5×5 pixels around the field point ``p``."""
    u, v = project(board, p, 0.0, {"width": img.shape[1]})
    x, y = round(u), round(v)
    return np.asarray(img[y - 2 : y + 3, x - 2 : x + 3].reshape(-1, 3).mean(axis=0))


def red_pixels(img: np.ndarray, board: Any, around: Vec, radius: float = 0.35) -> int:
    """Pixels of the violation red within ``radius`` metres of ``around``."""
    u0, v0 = project(board, around, 0.0, {"width": img.shape[1]})
    u1, _ = project(board, around + Vec(radius, 0.0), 0.0, {"width": img.shape[1]})
    r = int(abs(u1 - u0)) + 2
    x, y = round(u0), round(v0)
    patch = img[max(y - r, 0) : y + r, max(x - r, 0) : x + r]
    return int((np.linalg.norm(patch - np.array(VIOLATION_RGB), axis=2) < 30).sum())


def tinted(img: np.ndarray, board: Any, inside: Vec, outside: Vec) -> list[np.ndarray]:
    """``[img]`` if the zone's fill shows at ``inside`` against the grass at ``outside``."""
    tint = pixel(img, board, inside) - pixel(img, board, outside)
    return [img] if np.linalg.norm(tint) > 12 else []


def show(board: Any, referee: str) -> None:
    board.session.set_referee(referee)
    board.request_frame()
    wait_until(
        lambda: (
            board.session.last_frame is not None
            and board.session.last_frame.world.referee == referee
        ),
        what=f"a frame at {referee}",
    )


def test_zones_are_drawn_faint_under_stop_and_the_box_hides_them(
    rule_page: Any, rule_board: Any
) -> None:
    pytest.importorskip("PIL")
    page, board = rule_page, rule_board
    show(board, "stop")
    ball = board.session.world.ball.pos
    inside, outside = ball + Vec(0.25, 0.3), ball + Vec(0.25, 0.75)
    (img,) = wait_until(
        lambda: tinted(canvas_image(page), board, inside, outside), what="the page to draw zones"
    )
    grass = pixel(img, board, outside)  # the page's grass (three.js shades the box's colour)
    assert grass[1] > grass[0] + 40 and grass[1] > grass[2] + 20, f"not grass: {grass}"
    tint = pixel(img, board, inside) - grass
    assert np.linalg.norm(tint) > 12, f"no zone drawn in the ball circle: {tint}"
    assert tint[0] > 0 and tint[1] > 0, "the fill lightens the grass toward the zones' amber"
    assert np.linalg.norm(tint) < 60, "faint, not a patch of paint"
    page.get_by_role("tab", name="Board").click()
    page.get_by_label("Show zones").click()
    wait_until(lambda: not board.panels.board.show_zones.value, what="the box to untick")
    board.request_frame()
    wait_until(
        lambda: np.linalg.norm(pixel(canvas_image(page), board, inside) - grass) < 8,
        what="the zones to go",
    )
    page.get_by_label("Show zones").click()
    wait_until(lambda: board.panels.board.show_zones.value, what="the box to tick")


def test_a_violating_target_is_ringed_red_and_named_in_the_panel(
    rule_page: Any, rule_board: Any
) -> None:
    pytest.importorskip("PIL")
    page, board = rule_page, rule_board
    show(board, "stop")
    result = board.session.last_frame.results["us"]
    (v,) = result.violations
    assert v.rule == "ball_distance" and v.key == "ball_handler"
    wait_until(
        lambda: red_pixels(canvas_image(page), board, v.point) > 40,
        what="a red ring at the coach's point",
    )
    text = status_text(page)
    assert "1 point breaks an SSL rule" in text
    assert "0.5 m from the ball" in text and "ball_handler" in text and "0.39 m" in text
    # In open play the same point is legal: the ring goes.
    show(board, "force_start")
    assert not board.session.last_frame.results["us"].violations
    wait_until(lambda: red_pixels(canvas_image(page), board, v.point) < 10, what="the ring to go")


def test_ticking_ball_in_play_at_their_free_kick_lifts_the_restriction(
    rule_page: Any, rule_board: Any
) -> None:
    pytest.importorskip("PIL")
    page, board = rule_page, rule_board
    show(board, "direct_free_them")
    point = board.session.last_frame.results["us"].violations[0].point
    box = page.get_by_label("Ball in play")
    wait_until(lambda: box.is_enabled(), what="the Ball in play box to be live")
    wait_until(lambda: red_pixels(canvas_image(page), board, point) > 40, what="the red ring")
    assert "Their free kick" in status_text(page)
    box.click()
    wait_until(
        lambda: "stated by the coach" in status_text(page), what="the panel to say ball in play"
    )
    wait_until(lambda: not board.session.last_frame.results["us"].violations, what="no violation")
    wait_until(lambda: red_pixels(canvas_image(page), board, point) < 10, what="the ring to go")
    box.click()  # taken back: the restriction holds again
    wait_until(lambda: board.session.last_frame.results["us"].violations, what="the violation")


def test_a_robot_standing_in_the_ball_circle_is_ringed_and_named(
    rule_page: Any, rule_board: Any
) -> None:
    pytest.importorskip("PIL")
    from rolecall.app.board.session import Entity

    page, board = rule_page, rule_board
    show(board, "stop")
    spot = Vec(0.35, 0.35)
    assert red_pixels(canvas_image(page), board, spot, 0.2) < 10
    board.session.move(Entity.parse("us 3"), spot)
    show(board, "stop")
    assert red_pixels(canvas_image(page), board, spot, 0.2) > 40, "no red ring at the robot"
    text = status_text(page)
    assert "robot 3 stands" in text and "it must leave" in text
    board.session.move(Entity.parse("us 3"), Vec(-2.475, 0.6))
    show(board, "stop")
