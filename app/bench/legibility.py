"""Legibility measured on a screenshot: label text against its plate, robot digit heights.

What the coach sees, not what the server meant to draw: the plates and robots of the scene's
last drawing are projected through the page's camera onto the screenshot, and the pixels
there are read. A label's contrast is that of the plate's own colour (the commonest pixel
inside it) against its most distinct text pixels (the 99th percentile, so a stray pixel does
not count); a robot's digit height is the height of the white strokes drawn on it (the digits
are white over a dark casing, so they form their own blobs of white), cut half-way from
the casing to white so that a blurred stroke measures as tall as a sharp one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from io import BytesIO
from typing import Any

import numpy as np
from scipy import ndimage

from ...rules import Vec
from ..scene.field import ID_CASING_RGB, ID_HEIGHT, RGB, Z_IDS, Z_PLATES, contrast
from .browser import project


@dataclass(frozen=True)
class LabelReading:
    """One label as the screenshot shows it."""

    text: str
    plate: RGB
    ink: RGB
    contrast: float


@dataclass(frozen=True)
class Legibility:
    """Every label's reading and every robot's digit height (CSS pixels) on one screenshot."""

    labels: list[LabelReading]
    digits: dict[str, float]

    @property
    def worst_contrast(self) -> float:
        return min((r.contrast for r in self.labels), default=math.inf)

    @property
    def smallest_digit(self) -> float:
        return min(self.digits.values(), default=math.inf)

    def summary(self) -> str:
        worst = min(self.labels, key=lambda r: r.contrast, default=None)
        low = f"{self.worst_contrast:.1f}:1" + (
            f" ({worst.text}: text {worst.ink} on {worst.plate})" if worst else ""
        )
        return (
            f"{len(self.labels)} labels, lowest text/plate contrast {low}; "
            f"{len(self.digits)} robot numbers, smallest {self.smallest_digit:.0f} px tall"
        )


WHITE_MIN = (255 + max(ID_CASING_RGB)) // 2
"""A digit's pixels: brighter than half-way from the casing to white (every channel), the
edge of a stroke at any resolution: viser draws at a lower one while frames are slow and
the screenshot scales it up, which blurs a stroke but keeps its half-way height."""


def digit_height(window: np.ndarray) -> float | None:
    """The height (pixels) of the tallest white stroke in ``window`` (``(h, w, 3)`` RGB around
    one robot's number), or None if it shows none taller than 2 pixels."""
    white = (window.min(axis=2) > WHITE_MIN) & (window.max(axis=2) - window.min(axis=2) < 40)
    blobs, n = ndimage.label(white)
    heights = [s[0].stop - s[0].start for s in ndimage.find_objects(blobs) if s is not None]
    tall = [h for h in heights if h > 2]
    return float(max(tall)) if n and tall else None


def pixels_per_metre(client: Any, canvas: Mapping[str, float]) -> float:
    """Screen pixels (CSS) per field metre at the grass, for a camera looking straight down
    (``canvas``: the canvas's box on the page)."""
    a = project(client, Vec(0.0, 0.0), 0.0, canvas=canvas)
    b = project(client, Vec(1.0, 0.0), 0.0, canvas=canvas)
    return math.hypot(b[0] - a[0], b[1] - a[1])


def measure(png: bytes, app: Any, *, canvas: Mapping[str, float]) -> Legibility:
    """Reads ``app``'s last drawn frame off ``png`` (a screenshot of its only page at a
    device pixel ratio of 1, whose canvas is at ``canvas``: Playwright's ``bounding_box()``).
    """
    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(np.int16)
    client = next(iter(app.server.get_clients().values()))
    d = app.scene.last
    ox, oy = float(canvas["x"]), float(canvas["y"])
    labels: list[LabelReading] = []
    for (box, _), text in zip(d.plates, d.labels.values(), strict=True):
        u0, v0 = project(client, Vec(box.x0, box.y1), Z_PLATES, canvas=canvas)
        u1, v1 = project(client, Vec(box.x1, box.y0), Z_PLATES, canvas=canvas)
        x0, x1 = sorted((u0 + ox, u1 + ox))
        y0, y1 = sorted((v0 + oy, v1 + oy))
        # Inside the plate, clear of its edge (theirs have a light one).
        inner = img[int(y0) + 3 : int(y1) - 2, int(x0) + 3 : int(x1) - 2]
        if inner.shape[0] < 6 or inner.shape[1] < 6:
            continue
        patch = inner.reshape(-1, 3)
        # The plate's colour: the commonest along its padding, above and below the text.
        pad = np.concatenate([inner[:2], inner[-2:]]).reshape(-1, 3)
        colors, counts = np.unique(pad, axis=0, return_counts=True)
        plate = tuple(int(c) for c in colors[np.argmax(counts)])
        colors, counts = np.unique(patch, axis=0, return_counts=True)
        ratios = np.array([contrast(plate, tuple(p)) for p in colors])  # type: ignore[arg-type]
        weights = np.repeat(ratios, counts)
        level = float(np.percentile(weights, 99))
        ink_i = int(np.argmin(np.abs(ratios - level)))
        ink = tuple(int(c) for c in colors[ink_i])
        labels.append(LabelReading(text, plate, ink, level))  # type: ignore[arg-type]
    digits: dict[str, float] = {}
    half = max(8, int(ID_HEIGHT * pixels_per_metre(client, canvas)))
    for e, c, r, *_ in d.instances:
        if e.kind != "robot" or r >= 0.1:
            continue
        u, v = project(client, c, Z_IDS, canvas=canvas)
        u, v = round(u + ox), round(v + oy)
        height = digit_height(img[max(v - half, 0) : v + half, max(u - half, 0) : u + half])
        if height is not None:
            digits[e.label] = height
    return Legibility(labels, digits)


__all__ = ["LabelReading", "Legibility", "digit_height", "measure", "pixels_per_metre"]
