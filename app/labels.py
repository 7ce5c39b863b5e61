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

from ..rules import Vec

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


def place_labels(
    requests: Sequence[LabelRequest],
    *,
    obstacles: Sequence[tuple[Vec, float]],
    bounds: Box,
    gap: float,
    previous: Mapping[Hashable, int] | None = None,
) -> dict[Hashable, Placement]:
    """Places every label next to its anchor, avoiding overlaps where it can.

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
    previous = previous or {}
    solid = [Box.around(c, 2 * r, 2 * r) for c, r in obstacles]

    def crowding(req: LabelRequest) -> int:
        return sum(1 for c, _ in obstacles if c.dist(req.anchor) < 4 * gap + req.width)

    order = sorted(range(len(requests)), key=lambda i: (-crowding(requests[i]), i))
    placed: list[Box] = []
    out: dict[Hashable, Placement] = {}
    n = len(DIRECTIONS) * len(RINGS)
    for i in order:
        req = requests[i]
        best: tuple[float, int, Box] | None = None
        for choice in range(n):
            box = candidate(req, choice, gap)
            area = req.width * req.height
            cost = 10.0 * sum(box.overlap(p) for p in placed) / area
            cost += 4.0 * sum(box.overlap(s) for s in solid) / area
            cost += 10.0 * box.outside(bounds) / area
            cost += 0.02 * (choice % len(DIRECTIONS)) + 0.3 * (choice // len(DIRECTIONS))
            if previous.get(req.key) == choice:
                cost -= 0.05  # stay put unless another spot is clearly better
            if best is None or cost < best[0]:
                best = (cost, choice, box)
        assert best is not None
        _, choice, box = best
        placed.append(box)
        out[req.key] = Placement(box, choice, choice >= len(DIRECTIONS))
    return out
