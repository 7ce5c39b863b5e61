"""Browser benchmark: rolecall against a bare viser app, in one headless Chromium run.

``rolecall bench --browser`` (or ``python -m rolecall.app.bench.browser``). Two figures, each
beside its floor measured in the same browser, one app at a time:

* **playback rate**: how many times a second the page draws *new* role lines (sampled after
  every render, :data:`~.browser.SAMPLER_JS`). rolecall plays an 11-a-side Division A sequence
  with both analyzers drawn and the Timeline tab open; the floor is a bare viser app moving 22
  robots, 22 labels and 11 lines at 30 Hz, the way viser's examples do (a node per robot and
  label, moved by pose; one line-segments node).
* **release-to-redraw**: from the pointer release (the ``pointerup`` event's timestamp) to the
  first drawn frame whose role lines changed, for a quick drag of the ball; the floor drags a
  bare viser node whose callback redraws the lines.

With a software renderer the browser, not the server, sets both figures; the board's own
*drag-to-redraw* read-out is the server's part only.
"""

from __future__ import annotations

import argparse
import math
import statistics
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ...rules import Vec
from .chromium import SAMPLER_JS, chromium, wait_for_viewer

VIEWPORT = {"width": 1280, "height": 800}
RATE_HZ = 30.0


def eleven_a_side_sequence(seconds: float = 12.0, step: float = 1.5, seed: int = 7) -> str:
    """An 11-a-side Division A sequence: both teams drift, the ball crosses the field."""
    rng = np.random.default_rng(seed)
    frames = []
    n = int(seconds / step) + 1
    for k in range(n):
        t = k * step
        bx = -4.0 + 8.0 * k / (n - 1)
        by = 2.5 * math.sin(k)

        def team(sign: float, bx: float = bx) -> str:
            robots = [f"0: [{sign * 5.6:.2f}, {rng.uniform(-0.4, 0.4):.2f}]"]
            for i in range(1, 11):
                row, col = divmod(i - 1, 4)
                x = sign * (3.3 - row * 1.8) + rng.uniform(-0.8, 0.8) + 0.3 * bx
                y = (col - 1.5) * 1.8 + rng.uniform(-0.6, 0.6)
                robots.append(f"{i}: [{x:.2f}, {y:.2f}]")
            return "{" + ", ".join(robots) + "}"

        frames.append(
            f"  - t: {t:.2f}\n    referee: normal_start\n    ball: [{bx:.2f}, {by:.2f}]\n"
            f"    us: {{color: yellow, keeper: 0, robots: {team(-1.0)}}}\n"
            f"    them: {{color: blue, keeper: 0, robots: {team(1.0)}}}"
        )
    return 'name: "11 a side"\nfield: division_a\nframes:\n' + "\n".join(frames) + "\n"


def project(client: Any, p: Vec, z: float, *, canvas: Mapping[str, float]) -> tuple[float, float]:
    """Canvas position (CSS px) of a field point, from the camera the page reported.

    Args:
        client: The page's viser client (its camera: pose, fov, drawing-buffer size).
        p: The field point.
        z: Its height above the grass.
        canvas: The canvas's box on the page (Playwright's ``bounding_box()``): the camera
            reports its drawing buffer in device pixels, which viser's adaptive resolution
            shrinks below the CSS size while frames are slow, so positions are scaled to
            the canvas's CSS width.
    """
    cam = client.camera
    w, x, y, zq = cam.wxyz
    r = np.array(
        [
            [1 - 2 * (y * y + zq * zq), 2 * (x * y - w * zq), 2 * (x * zq + w * y)],
            [2 * (x * y + w * zq), 1 - 2 * (x * x + zq * zq), 2 * (y * zq - w * x)],
            [2 * (x * zq - w * y), 2 * (y * zq + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    pc = r.T @ (np.array([p.x, p.y, z]) - np.asarray(cam.position))
    fy = (cam.image_height / 2) / math.tan(cam.fov / 2)
    u = fy * pc[0] / pc[2] + cam.image_width / 2
    v = fy * pc[1] / pc[2] + cam.image_height / 2
    scale = float(canvas["width"]) / cam.image_width
    return float(u) * scale, float(v) * scale


def _wait(cond: Callable[[], bool], timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.05)
    return False


def _open(browser: Any, url: str, server: Any) -> tuple[Any, Any, Any]:
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.goto(url)
    wait_for_viewer(page)
    _wait(lambda: len(server.get_clients()) >= 1, 30)
    client = next(iter(server.get_clients().values()))
    _wait(lambda: client.camera.update_timestamp != 0.0, 30)
    time.sleep(3.0)  # the camera fit and the first frames
    return context, page, client


def _rate(page: Any, lines: list[str], seconds: float) -> float:
    page.evaluate(SAMPLER_JS, {"lines": lines, "pieces": None, "markers": [], "keep": False})
    time.sleep(2.0)  # warm up
    page.evaluate("() => { const S = window.__rolecallSampler; S.lineChanges = 0; }")
    t0 = time.perf_counter()
    time.sleep(seconds)
    changes = page.evaluate("() => window.__rolecallSampler.lineChanges")
    return float(changes) / (time.perf_counter() - t0)


def _latencies(page: Any, client: Any, grab: Callable[[], Vec], drags: int) -> list[float]:
    """Quick drags of the thing at ``grab()``: press, two moves, release; ms per release."""
    box = page.locator("canvas").first.bounding_box()
    out: list[float] = []
    for k in range(drags):
        page.evaluate("() => { window.__rolecallSampler.latencies = []; }")
        start = grab()
        target = start + Vec(0.8 if k % 2 == 0 else -0.8, 0.4)
        u0, v0 = project(client, start, 0.02, canvas=box)
        u1, v1 = project(client, target, 0.02, canvas=box)
        page.mouse.move(box["x"] + u0, box["y"] + v0)
        page.mouse.down()
        page.mouse.move(box["x"] + (u0 + u1) / 2, box["y"] + (v0 + v1) / 2, steps=2)
        page.mouse.move(box["x"] + u1, box["y"] + v1, steps=2)
        page.mouse.up()
        ok = _wait(
            lambda: bool(page.evaluate("() => window.__rolecallSampler.latencies.length")), 10
        )
        if ok:
            out.append(float(page.evaluate("() => window.__rolecallSampler.latencies[0]")))
        time.sleep(1.0)
    return out


# -- the two apps ----------------------------------------------------------------------------


def measure_rolecall(browser: Any, seconds: float, drags: int) -> tuple[float, list[float]]:
    from ..server import serve

    app = serve(port=0, block=False)
    try:
        app.panels.rules.load_scenario_text(eleven_a_side_sequence(), "11_a_side.yaml")
        app.set_view("both")
        context, page, client = _open(browser, app.url, app.server)
        page.get_by_role("tab", name="Timeline").click()
        app.session.play()
        app.request_frame()
        rate = _rate(page, ["/analysis/us/lines", "/analysis/them/lines"], seconds)
        app.session.playback.playing = False
        time.sleep(1.0)
        page.get_by_role("tab", name="Board").click()
        lat = _latencies(page, client, lambda: app.session.world.ball.pos, drags)
        context.close()
        return rate, lat
    finally:
        app.stop()


def measure_bare_viser(browser: Any, seconds: float, drags: int) -> tuple[float, list[float]]:
    """The floor: viser's plain way of drawing a board, no rolecall code involved."""
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    server.scene.set_up_direction("+z")
    server.initial_camera.position = (0.0, -0.02, 24.0)
    server.initial_camera.look_at = (0.0, 0.0, 0.0)
    server.initial_camera.fov = math.radians(30)
    server.scene.add_box("/ground", color=(34, 102, 58), dimensions=(13.0, 9.6, 0.02))
    robots, labels = [], []
    for i in range(22):
        color = (250, 210, 20) if i < 11 else (35, 100, 235)
        robots.append(server.scene.add_cylinder(f"/r/{i}", radius=0.09, height=0.15, color=color))
        labels.append(server.scene.add_label(f"/l/{i}", f"robot {i}", anchor="top-center"))
    lines = server.scene.add_line_segments(
        "/lines", np.zeros((11, 2, 3), np.float32), (214, 39, 40), thickness=0.03
    )
    ball = server.scene.add_cylinder("/ball", radius=0.13, height=0.01, color=(255, 120, 0))
    state = {"ball": Vec(0.0, 0.0), "playing": True}
    lock = threading.Lock()

    def draw(t: float) -> None:
        with lock, server.atomic():
            b = state["ball"]
            pts = np.zeros((11, 2, 3), np.float32)
            for i in range(22):
                x = (i % 11 - 5) * 1.0 + (0.6 * math.sin(t + i) if state["playing"] else 0.0)
                y = (1.5 if i < 11 else -1.5) + 0.5 * math.cos(0.7 * t + i)
                robots[i].position = (x, y, 0.075)
                labels[i].position = (x, y - 0.12, 0.15)
                if i < 11:
                    pts[i] = ((x, y, 0.02), (b.x, b.y, 0.02))
            lines.points = pts
            ball.position = (b.x, b.y, 0.005)

    @ball.on_drag
    async def _(event: Any) -> None:
        p = event.end_position
        state["ball"] = Vec(float(p[0]), float(p[1]))
        draw(time.perf_counter())

    stop = threading.Event()

    def run() -> None:
        while not stop.is_set():
            if state["playing"]:
                draw(time.perf_counter())
            time.sleep(1.0 / RATE_HZ)

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    try:
        context, page, client = _open(browser, f"http://127.0.0.1:{server.get_port()}", server)
        rate = _rate(page, ["/lines"], seconds)
        state["playing"] = False
        time.sleep(1.0)
        lat = _latencies(page, client, lambda: state["ball"], drags)
        context.close()
        return rate, lat
    finally:
        stop.set()
        worker.join(timeout=2)
        server.stop()


def _median(xs: list[float]) -> str:
    return f"{statistics.median(xs):.0f}" if xs else "n/a"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="rolecall bench --browser", description=__doc__)
    parser.add_argument("--seconds", type=float, default=12.0, help="playback measured (s)")
    parser.add_argument("--drags", type=int, default=5, help="releases timed per app")
    args = parser.parse_args(argv)
    try:
        with chromium() as browser:
            floor = measure_bare_viser(browser, args.seconds, args.drags)
            ours = measure_rolecall(browser, args.seconds, args.drags)
    except RuntimeError as exc:
        print(f"rolecall bench --browser: {exc}")
        return 2
    rows = [
        ("role-line redraws per second", f"{ours[0]:.2f}", f"{floor[0]:.2f}"),
        ("release-to-redraw, median ms", _median(ours[1]), _median(floor[1])),
        (
            "  (each release, ms)",
            " ".join(f"{x:.0f}" for x in ours[1]),
            " ".join(f"{x:.0f}" for x in floor[1]),
        ),
    ]
    print("Browser, headless Chromium (software WebGL), 1280x800, both apps in one run")
    print(f"{'':32}  {'rolecall':>22}  {'bare viser (floor)':>22}")
    for name, a, b in rows:
        print(f"{name:32}  {a:>22}  {b:>22}")
    print(
        "rolecall: 11 a side (Division A sequence), both analyzers, Timeline tab open.\n"
        "Floor: a bare viser app moving 22 robots, 22 labels and 11 lines at 30 Hz.\n"
        "Release-to-redraw: pointerup timestamp to the first drawn frame with new role lines."
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
