"""The match report in headless Chromium: it opens offline and its pictures are drawn."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import rolecall.rules as rules
from rolecall.rules.review.report import match_report
from rolecall.rules.review.report_html import render
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.synth import Synth, write_log


@pytest.fixture(scope="module")
def page_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("report")
    log = folder / "friendly.log"
    write_log(log, Synth(duration=30.0, cameras=1))
    with MatchLog.open(log) as match:
        report = match_report(match, rules.load_playbook())
    out = folder / "friendly.html"
    out.write_text(render(report), encoding="utf-8")
    return out


def test_the_report_opens_offline_with_its_pictures(browser: Any, page_file: Path) -> None:
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    asked: list[str] = []

    def route(r: Any) -> None:
        url = r.request.url
        if url.startswith("file:"):
            r.continue_()
        else:  # the network is not there: the page must not need it
            asked.append(url)
            r.abort()

    page.route("**/*", route)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.as_uri())
    assert asked == [] and errors == []
    for fig in ("fig-bottleneck", "fig-switches", "fig-situations", "fig-field", "fig-compare"):
        box = page.locator(f"#{fig} svg").bounding_box()
        assert box is not None and box["width"] > 300 and box["height"] > 100, fig
        # drawn, not empty: the picture holds its paths
        assert page.locator(f"#{fig} svg path").count() > 20, fig
    # the first screen shows the title, the key numbers and the first picture
    assert page.locator("h1").inner_text().startswith("friendly.log")
    first = page.locator("#fig-bottleneck svg").bounding_box()
    assert first is not None and first["y"] < 800
    assert page.locator(".card").count() == 6
    page.close()
