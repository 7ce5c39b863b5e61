"""The README's screenshots, taken in headless Chromium: ``python -m rolecall.app.bench.shots DIR``.

Writes ``screenshot.png`` (the default board: Fig. 6 opening, our analyzer),
``screenshot-both.png`` (the paper's Fig. 3 free kick with both teams' analyzers) and
``screenshot-log.png`` (a synthetic Division A match log in playback, both analyzers, the
Timeline tab open) at 1280×800, palette-compressed so the README stays light; ``--size
1920x1080`` for other windows.
"""

from __future__ import annotations

import argparse
import time
from importlib import resources
from io import BytesIO
from pathlib import Path
from typing import Any

from .chromium import chromium, wait_for_viewer


def _settle(page: Any, app: Any) -> None:
    page.get_by_text("situation:").first.wait_for(timeout=60_000)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not app.scene.camera_for:
        time.sleep(0.1)
    # viser's "software WebGL" warning would cover the field: not part of the board.
    page.add_style_tag(content="[class*=Notification] { display: none !important; }")
    time.sleep(2.5)


def _save(png: bytes, path: Path, *, palette: bool) -> None:
    try:
        from PIL import Image
    except ImportError:  # no Pillow: keep the browser's PNG as it is
        path.write_bytes(png)
        return
    img = Image.open(BytesIO(png)).convert("RGB")
    if palette:
        img = img.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    img.save(path, optimize=True)


def _shoot(page: Any, app: Any, path: Path) -> str:
    """Saves the page's screenshot at ``path``; returns what it measures (:mod:`.legibility`)."""
    from .legibility import measure

    png = page.screenshot()
    _save(png, path, palette=True)
    box = page.locator("canvas").first.bounding_box()
    reading = measure(png, app, canvas=box)
    return f"{path.name}: {reading.summary()}"


MEASURED: list[str] = []
"""What the last :func:`take` measured on each screenshot."""


def take(folder: Path, *, width: int = 1280, height: int = 800, suffix: str = "") -> list[Path]:
    """Takes both screenshots into ``folder``; returns their paths."""
    from ..server import serve

    folder.mkdir(parents=True, exist_ok=True)
    out: list[Path] = []
    app = serve(port=0, block=False)
    try:
        with chromium() as browser:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.goto(app.url)
            wait_for_viewer(page)
            _settle(page, app)
            MEASURED.clear()
            path = folder / f"screenshot{suffix}.png"
            MEASURED.append(_shoot(page, app, path))
            out.append(path)
            fig3 = resources.files("rolecall.static") / "scenarios" / "fig3_free_kick.yaml"
            app.panels.rules.load_scenario_text(
                fig3.read_text(encoding="utf-8"), "fig3_free_kick.yaml"
            )
            app.set_view("both")
            _settle(page, app)
            path = folder / f"screenshot-both{suffix}.png"
            MEASURED.append(_shoot(page, app, path))
            out.append(path)
            page.close()
        out.append(_log_shot(folder, width=width, height=height, suffix=suffix))
    finally:
        app.stop()
    return out


def _log_shot(folder: Path, *, width: int, height: int, suffix: str) -> Path:
    """A match log in playback: both analyzers, the Timeline tab, 20 s into the match."""
    import tempfile

    from ...rules.sources.synth import Synth, write_log
    from ..games.match_source import MatchPlayer
    from ..server import serve

    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "match.log"
        write_log(log, Synth(duration=40.0, cameras=2), index=True)
        app = serve(log=log, tests=Path(tmp) / "tests", port=0, block=False)
        try:
            with chromium() as browser:
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(app.url)
                wait_for_viewer(page)
                player = app.source
                assert isinstance(player, MatchPlayer)
                player.wait_ready()
                app.set_view("both")
                page.get_by_role("tab", name="Timeline").click()
                player.seek(14.0)
                player.play()
                app.request_frame()
                _settle(page, app)
                time.sleep(4.0)
                player.pause()
                time.sleep(1.0)
                path = folder / f"screenshot-log{suffix}.png"
                MEASURED.append(_shoot(page, app, path))
        finally:
            app.stop()
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.shots", description=__doc__)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--size", default="1280x800", help="window WIDTHxHEIGHT (CSS pixels)")
    parser.add_argument("--suffix", default="", help="added to the file names")
    args = parser.parse_args(argv)
    w, _, h = args.size.partition("x")
    for path in take(args.folder, width=int(w), height=int(h), suffix=args.suffix):
        print(path, path.stat().st_size // 1024, "KiB")
    for line in MEASURED:
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
