"""Minimal reproducer for viser's console error on drags (for the upstream report).

Plain viser, nothing of rolecall: one batched mesh with a drag callback (plain and shift).
Dragging it logs, in Chromium's console, on every drag start:

    Unable to preventDefault inside passive event listener invocation.

viser's scene nodes call ``event.nativeEvent.preventDefault()`` in their ``onPointerDown``
(client ``src/SceneTree.tsx``), which react-three-fiber runs inside pointer listeners it
registers as passive, where ``preventDefault`` is not allowed. Run it with
``python static/repro_passive_listener.py`` (needs playwright and Chromium, as the browser
tests); it prints the console errors a plain drag and a shift-drag produce, and exits 0 when the
error shows (1 if it no longer does).
"""

from __future__ import annotations

import contextlib
import io
import sys
import time

import numpy as np
import viser


def main() -> int:
    from playwright.sync_api import sync_playwright

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    verts = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    faces = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    mesh = server.scene.add_batched_meshes_simple(
        "/piece",
        verts,
        faces,
        batched_wxyzs=np.array([[1.0, 0.0, 0.0, 0.0]], np.float32),
        batched_positions=np.zeros((1, 3), np.float32),
    )
    drags: list[str] = []
    mesh.on_drag(lambda event: drags.append(event.phase))
    on_drag: object = mesh.on_drag
    on_drag(modifier="shift")(lambda event: drags.append("shift " + event.phase))  # type: ignore[operator]
    server.initial_camera.position = (0.0, -0.01, 6.0)
    server.initial_camera.look_at = (0.0, 0.0, 0.0)
    errors: list[str] = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(
                executable_path="/usr/lib/chromium/chromium",
                args=["--headless=new", "--no-sandbox", "--use-angle=swiftshader",
                      "--enable-unsafe-swiftshader"],
            )  # fmt: skip
            page = browser.new_page(viewport={"width": 800, "height": 600})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.goto(f"http://127.0.0.1:{server.get_port()}")
            page.wait_for_function("() => window.__viserMutable && window.__viserMutable.scene")
            time.sleep(3.0)
            box = page.locator("canvas").first.bounding_box()
            cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            for shift in (False, True):
                page.mouse.move(cx, cy)
                if shift:
                    page.keyboard.down("Shift")
                page.mouse.down()
                page.mouse.move(cx + 60, cy + 20, steps=6)
                page.mouse.up()
                if shift:
                    page.keyboard.up("Shift")
                time.sleep(0.5)
            browser.close()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    print(f"viser {viser.__version__}; drag events seen: {drags}")
    for e in errors:
        print("console error:", e)
    return 0 if any("passive event listener" in e for e in errors) else 1


if __name__ == "__main__":
    sys.exit(main())
