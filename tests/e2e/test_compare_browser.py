"""Compare with, in a real headless Chromium: choosing a method draws its ghost lines and
puts its bottleneck and total beside minimax's in the read-out."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from tests.support import wait_until


@pytest.fixture(scope="module")
def page(browser: Any, board: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1400, "height": 860})
    pg = context.new_page()
    pg.goto(board.url)
    pg.locator("canvas").first.wait_for(state="visible", timeout=60_000)
    pg.get_by_text("situation:").first.wait_for(timeout=60_000)
    yield pg
    context.close()


def test_choosing_a_method_draws_its_ghost_lines(page: Any, board: Any) -> None:
    ghosts = board.scene.ghosts
    assert not ghosts.node.visible  # nothing compared yet
    box = page.get_by_label("Compare with")
    box.click()
    page.get_by_role("option", name="greedy", exact=True).click()
    wait_until(lambda: ghosts.last.method == "greedy", "the board to draw greedy's answer")
    assert ghosts.node.visible
    points = np.asarray(ghosts.node.points)
    assert points.shape[1:] == (2, 3) and (points[:, :, 2] > 0).all()  # on the field
    answer = ghosts.last.answers["us"]
    assert len(ghosts.last.segments) == len(answer.assignment) > 0
    text = wait_until(
        lambda: "Compare with greedy" in (t := page.locator("body").inner_text()) and t,
        "the read-out to compare",
    )
    assert f"bottleneck {answer.bottleneck:.2f} m vs minimax" in text
    box.click()
    page.get_by_role("option", name="none", exact=True).click()
    wait_until(lambda: ghosts.last.method is None, "the ghosts to go")
    assert not ghosts.node.visible
    wait_until(lambda: "Compare with greedy" not in page.locator("body").inner_text(), "read-out")
