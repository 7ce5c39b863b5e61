"""The Timeline tab in headless Chromium while the paper's Fig. 6 sequence plays.

Both charts must draw their data: their x window covers the frames shown, in seconds while
the sequence plays forward and in frame numbers once it ran back, and switching between the
two logs no error in the page's console.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rolecall.app.bench.chromium import wait_for_viewer
from rolecall.app.board.timeline import FRAME_LABEL, TIME_LABEL

from tests.support import wait_until

from .conftest import free_port

CHARTS_JS = r"""
() => Object.values(window.__viserTestpoints?.uplots ?? {}).map(({ chart }) => {
  const x = chart.data[0];
  return {
    label: chart.axes[0].label ?? null,
    min: chart.scales.x.min, max: chart.scales.x.max,
    first: x.length ? x[0] : null, last: x.length ? x[x.length - 1] : null, n: x.length,
  };
})
"""
"""What each chart the page shows draws: its x window and the x of its data."""


@pytest.fixture(scope="module")
def sequence_board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """A board on the default scenario: the paper's Fig. 6 sequence."""
    from rolecall.app.server import serve

    folder: Path = tmp_path_factory.mktemp("timeline")
    app = serve(tests=folder / "tests", port=free_port(), block=False)
    try:
        yield app
    finally:
        app.stop()


def charts_draw_their_data(page: Any, label: str) -> bool:
    """Whether both charts show, read in ``label``, with an x window over their data."""
    charts = page.evaluate(CHARTS_JS)
    if len(charts) != 2:
        return False
    for c in charts:
        if c["label"] != label or c["n"] < 2 or c["min"] is None:
            return False
        span = max(c["last"] - c["first"], 1e-9)
        if c["max"] < c["first"] or c["min"] > c["last"] or c["max"] - c["min"] > 3 * span:
            return False
    return True


def test_the_timeline_charts_follow_playback_in_seconds_and_frames(
    browser: Any, sequence_board: Any
) -> None:
    app = sequence_board
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    errors: list[str] = []
    try:
        page = context.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(app.url)
        wait_for_viewer(page)
        page.get_by_text("situation:").first.wait_for(timeout=60_000)
        page.get_by_role("tab", name="Timeline").click()
        # A few edits on the still board first: frame numbers.
        for _ in range(3):
            app.session.seek(5.5)
            app.request_frame()
        wait_until(lambda: charts_draw_their_data(page, FRAME_LABEL), what="charts in frames")

        app.session.reset_world()  # a fresh timeline, then the sequence plays: seconds
        app.request_frame()
        page.get_by_role("button", name="play", exact=True).click()
        wait_until(lambda: app.session.playback.time > 2.5, timeout=60.0, what="playback")
        page.get_by_role("button", name="pause", exact=True).click()
        wait_until(
            lambda: charts_draw_their_data(page, TIME_LABEL),
            what=lambda: f"charts in seconds: {page.evaluate(CHARTS_JS)}",
        )

        # Back to near the start and play again: the clock ran back, so the charts show the new
        # run of time alone, in seconds (no line joins it to the run before).
        app.session.seek(0.5)
        app.request_frame()
        page.get_by_role("button", name="play", exact=True).click()
        wait_until(lambda: app.session.playback.time > 1.5, timeout=60.0, what="playback again")
        page.get_by_role("button", name="pause", exact=True).click()
        wait_until(lambda: not app.session.playback.playing, what="the board to pause")
        stopped = app.session.playback.time  # under load the click can come late, or at the end

        def new_run_in_seconds() -> bool:  # from where it was sent back to where it stopped
            charts = page.evaluate(CHARTS_JS)
            return charts_draw_their_data(page, TIME_LABEL) and all(
                c["first"] >= 0.4 and stopped - 0.2 <= c["last"] <= stopped + 1e-6 for c in charts
            )

        wait_until(
            new_run_in_seconds,
            what=lambda: f"the new run in seconds: {page.evaluate(CHARTS_JS)}",
        )
        assert not errors, errors
    finally:
        context.close()
