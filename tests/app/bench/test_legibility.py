"""A robot number's height read off a screenshot is the height it was drawn at, also when the
viewer drew the canvas at a lower resolution and the screenshot scaled it up (viser lowers it
while frames are slow, as they are in headless Chromium under load)."""

from __future__ import annotations

import numpy as np
import pytest
from rolecall.app.bench.legibility import digit_height
from rolecall.app.scene.field import ID_CASING_RGB

SUPERSAMPLE = 8


def number_seven(
    resolution: float, offset: float, *, height: float = 15.0, stroke: float = 1.6
) -> np.ndarray:
    """A white "7" ``height`` CSS px tall on the casing, drawn with antialiasing at
    ``resolution`` device px per CSS px, ``offset`` px off the pixel grid, then scaled to
    CSS px as the page shows it."""
    from PIL import Image

    css = 40
    scale = resolution * SUPERSAMPLE
    n = round(css * scale)
    img = np.empty((n, n, 3), np.uint8)
    img[:] = ID_CASING_RGB
    top = left = 10 + offset

    def stroke_box(x0: float, y0: float, x1: float, y1: float) -> None:
        img[round(y0 * scale) : round(y1 * scale), round(x0 * scale) : round(x1 * scale)] = 255

    stroke_box(left + 8, top, left + 8 + stroke, top + height)  # the stem
    stroke_box(left + 2, top, left + 8 + stroke, top + stroke)  # the bar
    device = round(css * resolution)
    drawn = Image.fromarray(img).resize((device, device), Image.Resampling.BOX)
    shown = drawn.resize((css, css), Image.Resampling.BILINEAR)
    return np.asarray(shown).astype(np.int16)


@pytest.mark.parametrize("resolution", [1.0, 0.875, 0.75])
def test_a_number_measures_as_tall_as_drawn_at_any_resolution(resolution: float) -> None:
    pytest.importorskip("PIL")
    heights = [digit_height(number_seven(resolution, o)) for o in np.linspace(0.0, 1.0, 7)]
    assert all(h is not None and 14 <= h <= 16 for h in heights), heights


def test_no_number_is_read_where_none_is_drawn() -> None:
    casing = np.empty((30, 30, 3), np.int16)
    casing[:] = ID_CASING_RGB
    assert digit_height(casing) is None
    casing[10:12, 10:12] = 255  # a speck, not a stroke
    assert digit_height(casing) is None
