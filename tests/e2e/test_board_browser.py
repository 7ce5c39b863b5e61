"""The board in a real headless Chromium: field renders, a mouse drag of the ball changes the
assignment shown, a broken playbook edit is refused with file:line:col, a fix applies.

The drag uses real mouse events on the canvas: the ball's screen position comes from the
camera the browser reported to the server (position, orientation, fov, canvas size).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import imageio.v3 as iio
import numpy as np
import pytest
from rolecall.app.board.session import Entity, position_of
from rolecall.rules.geometry import Vec

from tests.support import wait_until

from .viewer import (
    board_caught_up,
    camera_still,
    page_frames,
    project,
    reset_board,
    status_text,
)


def assignment_rows(text: str) -> list[str]:
    """The robot → role → task rows of the analysis table as the page shows them."""
    return [line for line in text.splitlines() if line.count("\t") >= 2]


@pytest.fixture(scope="module")
def start(board: Any) -> Any:
    """The scenario the module's board opened with (taken before any test edits it)."""
    return board.session.scenario


@pytest.fixture(autouse=True)
def fresh(board: Any, start: Any) -> None:
    """Each test starts from the opening world, paused, our analyzer shown."""
    reset_board(board, start)


@pytest.fixture(scope="module")
def page(browser: Any, board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1400, "height": 860})
    pg = context.new_page()
    pg.goto(board.url)
    pg.locator("canvas").first.wait_for(state="visible", timeout=60_000)
    pg.get_by_text("situation:").first.wait_for(timeout=60_000)
    wait_until(lambda: len(board.server.get_clients()) == 1, what="client connected")
    client = next(iter(board.server.get_clients().values()))
    wait_until(lambda: client.camera.update_timestamp != 0.0, what="camera state")
    # The board fits the camera to the canvas once the browser reports it. Projection uses the
    # camera the browser reports, so what matters is that it has stopped moving.
    wait_until(lambda: client.client_id in board.scene.camera_for, what="camera fit")
    wait_until(camera_still(client), timeout=40.0, what="camera to settle")
    yield pg
    context.close()


def test_field_renders_with_analysis(page: Any, board: Any) -> None:
    canvas = page.locator("canvas").first
    assert canvas.is_visible()
    box = canvas.bounding_box()
    assert box["width"] > 400 and box["height"] > 300
    text = status_text(page)
    assert "situation:" in text and "bottleneck" in text
    assert assignment_rows(text), text


def test_mouse_drag_of_ball_changes_assignment(page: Any, board: Any) -> None:
    world = board.session.world
    before_rows = assignment_rows(status_text(page))
    before = board.session.last_frame.results["us"].assignment
    start = world.ball.pos
    # Deep into our half, next to our defence area: the ball handler and markers change.
    target = Vec(-world.field.half_length + 1.6, world.field.half_width * 0.6)
    box = page.locator("canvas").first.bounding_box()
    # Grab the halo a few cm off the ball's centre: the grab offset must be kept.
    grab, z = Vec(0.06, 0.03), 0.015
    u0, v0 = project(board, start + grab, z, box)
    u1, v1 = project(board, target + grab, z, box)
    page.mouse.move(box["x"] + u0, box["y"] + v0)
    page.mouse.down()
    for k in range(1, 7):
        f = k / 6
        page.mouse.move(box["x"] + u0 + (u1 - u0) * f, box["y"] + v0 + (v1 - v0) * f, steps=2)
        page_frames(page, 1)
    page.mouse.up()
    wait_until(
        lambda: position_of(board.session.world, Entity.ball()).dist(target) < 0.05,
        what=lambda: f"ball to follow the mouse to {target}: at {board.session.world.ball.pos}",
    )
    wait_until(
        lambda: board.session.last_frame.results["us"].assignment != before,
        what="assignment to change",
    )
    wait_until(lambda: assignment_rows(status_text(page)) != before_rows, what="page to show it")
    # The dragged ball landed where the pointer went (the grab offset is kept, no overshoot).
    page_frames(page)
    board_caught_up(board)
    assert board.session.world.ball.pos.dist(target) < 0.05


def test_broken_rules_are_refused_and_a_fix_applies(page: Any, board: Any) -> None:
    good = board.session.playbook
    page.get_by_role("tab", name="Rules").click()
    editor = page.locator("textarea").first
    editor.wait_for(state="visible")
    original = editor.input_value()
    assert "roles" in original
    broken = original.replace("roles:", "roles: [", 1)
    editor.fill(broken)
    wait_until(
        lambda: board.panels.rules.editor.value == broken, what="editor text to reach the server"
    )
    page.get_by_role("button", name="apply").click()
    page.get_by_text("Rules not applied").first.wait_for(timeout=20_000)
    note = status_text(page)
    # file:line:col: message
    assert any(part.count(":") >= 3 and "playbook.yaml" in part for part in note.splitlines()), note
    assert board.session.playbook is good
    assert editor.input_value() == broken  # the coach's text stays
    editor.fill(original)
    wait_until(
        lambda: board.panels.rules.editor.value == original, what="fixed text to reach the server"
    )
    page.get_by_role("button", name="apply").click()
    page.get_by_text("Rules applied").first.wait_for(timeout=20_000)
    assert board.session.playbook is not good


def test_screenshot_shows_task_markers_in_role_colours(
    page: Any, board: Any, tmp_path: Path
) -> None:
    """The paper's Fig. 3 free kick with both analyzers: every marker in its role's colour.

    (The README's images are retaken with ``python -m rolecall.app.bench.shots static``.)
    """
    fig3 = Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig3_free_kick.yaml"
    assert board.panels.rules.load_scenario_text(fig3.read_text(encoding="utf-8"), fig3.name)
    board.set_view("both")
    page.get_by_role("tab", name="Board").click()
    page.get_by_text("Theirs").first.wait_for(timeout=20_000)
    wait_until(lambda: board.session.last_frame.results.get("them") is not None, what="both views")
    for close in page.locator("[class*=Notification] button").all():
        with contextlib.suppress(Exception):
            close.click(timeout=1000)
    page.evaluate("document.querySelectorAll('*').forEach(e => { e.scrollTop = 0; })")
    shot = tmp_path / "s.png"
    frame = board.session.last_frame
    box = page.locator("canvas").first.bounding_box()
    missing: list[str] = []

    def markers_shown() -> bool:  # the page draws the frame, then it is on the screenshot
        nonlocal image, missing
        page.screenshot(path=str(shot))
        image = iio.imread(shot)[..., :3].astype(int)
        missing = markers_not_shown(image, board, frame, box)
        return not missing

    image = np.zeros((0, 0, 3), int)
    wait_until(markers_shown, what=lambda: f"task markers in their role's colour: {missing}")
    field = image[int(box["y"] + box["height"] / 2), int(box["x"] + 40)]
    assert field[1] > field[0] + 40 and field[1] > field[2] + 20, f"no green field: {field}"


def hex_rgb(color: str) -> np.ndarray:
    return np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)])


def markers_not_shown(image: np.ndarray, board: Any, frame: Any, canvas: Any) -> list[str]:
    """The task markers of ``frame`` that the screenshot does not show in their role's colour.

    Looks within 7 px of each task point drawn for both teams; points a robot or the ball
    covers (closer than 0.25 m) are skipped. Returns one line per marker not found.
    """
    colors = {name: role.color for name, role in board.session.playbook.roles.items()}
    pieces = [r.pos for t in (frame.world.us, frame.world.them) for r in t.all_robots]
    pieces.append(frame.world.ball.pos)
    missing, checked = [], 0
    for team, result in frame.results.items():
        for task in result.tasks:
            if any(task.point.dist(p) < 0.25 for p in pieces):
                continue
            u, v = project(board, task.point, 0.02, canvas)
            x, y = round(canvas["x"] + u), round(canvas["y"] + v)
            patch = image[max(y - 7, 0) : y + 8, max(x - 7, 0) : x + 8]
            want = hex_rgb(colors[task.role])
            checked += 1
            if not (np.abs(patch - want).max(axis=2) < 40).any():
                missing.append(f"{team} {task.key} ({task.role} {colors[task.role]}) at {x},{y}")
    assert checked >= 4, f"only {checked} task points were not covered by a robot"
    return missing


ATTACK = """<html><body><script>
window.result = new Promise((resolve) => {
  const ws = new WebSocket("ws://127.0.0.1:%d", ["viser-v%s"]);
  ws.onopen = () => resolve("open");
  ws.onerror = () => resolve("refused");
});
</script></body></html>"""


def test_a_page_on_another_site_cannot_open_the_boards_websocket(browser: Any, board: Any) -> None:
    """The issue's attack: a web page the coach visits opens ws://127.0.0.1:<port>."""
    import viser

    context = browser.new_context()
    try:
        html = ATTACK % (board.port, viser.__version__)
        context.route("http://evil.example/", lambda route: route.fulfill(body=html))
        evil = context.new_page()
        before = set(board.server.get_clients())
        evil.goto("http://evil.example/")
        assert evil.evaluate("window.result") == "refused"
        assert set(board.server.get_clients()) == before
    finally:
        context.close()


def test_a_second_page_is_shown_and_its_edits_announced(
    page: Any, browser: Any, board: Any
) -> None:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    try:
        other = context.new_page()
        other.goto(board.url)
        other.get_by_text("situation:").first.wait_for(timeout=60_000)
        wait_until(lambda: len(board.presence.pages) == 2, what="the second page to join")
        page.get_by_text("page 2").first.wait_for(timeout=20_000)
        assert "(you)" in status_text(other) and "page 1" in status_text(other)
        other.get_by_role("tab", name="Board").click()
        selected = board.panels.board.selected()
        other.get_by_role("button", name="Take out / put back").click()
        page.get_by_text("Edited on another page").first.wait_for(timeout=20_000)
        shown_at = page.evaluate("performance.now()")
        assert f"page 2: took out {selected.label}" in status_text(page)
        # Readable: still there 6 s of the page's own clock later (it stays 8).
        page.wait_for_function("t0 => performance.now() - t0 > 6000", arg=shown_at, timeout=20_000)
        assert page.get_by_text("Edited on another page").first.is_visible()
        other.get_by_role("button", name="undo").click()  # page 2 takes back its own edit
        wait_until(
            lambda: board.session.world.us.robot(selected.id).available,
            what="page 2's undo",
        )
    finally:
        context.close()
    wait_until(lambda: len(board.presence.pages) == 1, what="the second page to leave")
