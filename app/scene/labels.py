"""Where role labels go: beside their robot, clear of other labels, robots and the ball.

Pure geometry in field metres (labels are drawn to scale, see :mod:`.strokefont`), so the
layout is the same at every zoom and testable without a browser. Greedy: the most crowded
robots choose first, each takes the cheapest of a few candidate spots around it (below, above,
beside, diagonal; further out when the near ring is taken, then with a leader line), and a
label keeps last frame's spot while that spot stays clear, so labels do not hop during
playback.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ...rules import Vec

DIRECTIONS: tuple[tuple[float, float], ...] = (
    (0.0, -1.0),
    (0.0, 1.0),
    (1.0, 0.0),
    (-1.0, 0.0),
    (1.0, -1.0),
    (-1.0, -1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
)
"""Candidate directions from the robot, in order of preference (below first)."""
RINGS: tuple[float, ...] = (1.0, 2.2, 3.6)
"""Distances of the candidate rings, in multiples of the gap; beyond the first: a leader."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned rectangle in field metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    @staticmethod
    def around(center: Vec, width: float, height: float) -> Box:
        return Box(
            center.x - width / 2, center.y - height / 2, center.x + width / 2, center.y + height / 2
        )

    @property
    def center(self) -> Vec:
        return Vec((self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2)

    def overlap(self, other: Box) -> float:
        """Area shared with ``other``."""
        w = min(self.x1, other.x1) - max(self.x0, other.x0)
        h = min(self.y1, other.y1) - max(self.y0, other.y0)
        return w * h if w > 0 and h > 0 else 0.0

    def outside(self, bounds: Box) -> float:
        """Area of this box that lies outside ``bounds``."""
        return (self.x1 - self.x0) * (self.y1 - self.y0) - self.overlap(bounds)

    def nearest(self, p: Vec) -> Vec:
        """The point of the box nearest to ``p``."""
        return Vec(min(max(p.x, self.x0), self.x1), min(max(p.y, self.y0), self.y1))


@dataclass(frozen=True)
class LabelRequest:
    """A label to place: ``key`` (stable across frames), the robot it belongs to, its size."""

    key: Hashable
    anchor: Vec
    width: float
    height: float


@dataclass(frozen=True)
class Placement:
    """Where a label went: its box, the candidate chosen, and whether it needs a leader line."""

    box: Box
    choice: int
    leader: bool


def candidate(req: LabelRequest, choice: int, gap: float) -> Box:
    """The box of candidate ``choice`` (ring-major: ring ``choice // 8``, direction ``% 8``)."""
    ring, d = divmod(choice, len(DIRECTIONS))
    dx, dy = DIRECTIONS[d]
    r = gap * RINGS[ring]
    if dx and dy:  # diagonal: the box's near corner on the ring
        r /= math.sqrt(2.0)
    c = Vec(
        req.anchor.x + dx * (r + req.width / 2),
        req.anchor.y + dy * (r + req.height / 2),
    )
    return Box.around(c, req.width, req.height)


def _candidate_offsets(gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per candidate (ring-major, as :func:`candidate`): direction x, y and ring radius."""
    dirs = np.array(DIRECTIONS * len(RINGS), dtype=float)
    radius = np.repeat(np.array(RINGS, dtype=float) * gap, len(DIRECTIONS))
    diagonal = (dirs[:, 0] != 0) & (dirs[:, 1] != 0)
    radius = np.where(diagonal, radius / math.sqrt(2.0), radius)
    return dirs[:, 0], dirs[:, 1], radius


def _overlap(boxes: np.ndarray, others: np.ndarray) -> np.ndarray:
    """Area each of ``boxes`` (n × 4: x0 y0 x1 y1) shares with each of ``others`` (m × 4)."""
    w = np.minimum(boxes[:, None, 2], others[None, :, 2]) - np.maximum(
        boxes[:, None, 0], others[None, :, 0]
    )
    h = np.minimum(boxes[:, None, 3], others[None, :, 3]) - np.maximum(
        boxes[:, None, 1], others[None, :, 1]
    )
    return np.where((w > 0) & (h > 0), w * h, 0.0)


def place_labels(
    requests: Sequence[LabelRequest],
    *,
    obstacles: Sequence[tuple[Vec, float]],
    bounds: Box,
    gap: float,
    previous: Mapping[Hashable, int] | None = None,
) -> dict[Hashable, Placement]:
    """Places every label next to its anchor, avoiding overlaps where it can.

    Each label takes the cheapest of its candidates (:func:`candidate`): overlap with labels
    already placed counts 10 per label area, with obstacles 4, outside ``bounds`` 10, plus a
    small preference for the near ring and the first directions, and a bonus for last frame's
    choice. Candidates are scored together with numpy (a frame places 22 labels in about a
    millisecond); the labels themselves go one after the other, most crowded first.

    Args:
        requests: The labels (sizes in metres).
        obstacles: Circles (centre, radius) labels should not cover: robots, the ball.
        bounds: The area labels must stay inside (the field with its run-off).
        gap: Distance from the anchor to the near edge of a label on the first ring.
        previous: Last frame's choice per key; kept while it costs no more than a clear spot.

    Returns:
        key → :class:`Placement`. Overlaps remain only when every candidate overlaps.
    """
    if not math.isfinite(gap) or gap <= 0:
        raise ValueError("gap must be a positive number")
    if not requests:
        return {}
    previous = previous or {}
    n = len(DIRECTIONS) * len(RINGS)
    dx, dy, radius = _candidate_offsets(gap)
    preference = 0.02 * (np.arange(n) % len(DIRECTIONS)) + 0.3 * (np.arange(n) // len(DIRECTIONS))
    if obstacles:
        centres = np.array([(c.x, c.y) for c, _ in obstacles], dtype=float)
        radii = np.array([r for _, r in obstacles], dtype=float)
        solid = np.column_stack([centres - radii[:, None], centres + radii[:, None]])
    else:
        centres = np.zeros((0, 2))
        solid = np.zeros((0, 4))
    bound = np.array([[bounds.x0, bounds.y0, bounds.x1, bounds.y1]])

    def crowding(req: LabelRequest) -> int:
        d = np.hypot(centres[:, 0] - req.anchor.x, centres[:, 1] - req.anchor.y)
        return int(np.count_nonzero(d < 4 * gap + req.width))

    order = sorted(range(len(requests)), key=lambda i: (-crowding(requests[i]), i))
    placed = np.zeros((0, 4))
    out: dict[Hashable, Placement] = {}
    for i in order:
        req = requests[i]
        w, h = req.width, req.height
        cx = req.anchor.x + dx * (radius + w / 2)
        cy = req.anchor.y + dy * (radius + h / 2)
        boxes = np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])
        area = w * h
        cost = 10.0 * _overlap(boxes, placed).sum(axis=1) / area
        cost += 4.0 * _overlap(boxes, solid).sum(axis=1) / area
        cost += 10.0 * (area - _overlap(boxes, bound)[:, 0]) / area
        cost += preference
        kept = previous.get(req.key)
        if kept is not None and 0 <= kept < n:
            cost[kept] -= 0.05  # stay put unless another spot is clearly better
        choice = int(np.argmin(cost))
        box = Box(*(float(v) for v in boxes[choice]))
        placed = np.vstack([placed, boxes[choice : choice + 1]])
        out[req.key] = Placement(box, choice, choice >= len(DIRECTIONS))
    return out
