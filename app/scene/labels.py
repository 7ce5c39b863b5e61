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
    nd = len(DIRECTIONS)
    n = nd * len(RINGS)
    dx, dy, radius = _candidate_offsets(gap)
    preference = 0.02 * (np.arange(n) % nd) + 0.3 * (np.arange(n) // nd)
    if obstacles:
        centres = np.array([(c.x, c.y) for c, _ in obstacles], dtype=float)
        radii = np.array([r for _, r in obstacles], dtype=float)
        solid = np.column_stack([centres - radii[:, None], centres + radii[:, None]])
    else:
        centres = np.zeros((0, 2))
        solid = np.zeros((0, 4))

    # Every label's candidates at once (labels × candidates × x0 y0 x1 y1), and the part of
    # their cost that does not depend on the order: obstacles, bounds, preference, last spot.
    anchors = np.array([(r.anchor.x, r.anchor.y) for r in requests], dtype=float)
    w = np.array([r.width for r in requests], dtype=float)[:, None]
    h = np.array([r.height for r in requests], dtype=float)[:, None]
    cx = anchors[:, :1] + dx[None] * (radius[None] + w / 2)
    cy = anchors[:, 1:] + dy[None] * (radius[None] + h / 2)
    boxes = np.stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2], axis=2)
    area = w * h
    flat = boxes.reshape(-1, 4)
    base = 4.0 * _overlap(flat, solid).sum(axis=1).reshape(len(requests), n) / area
    inside_w = np.clip(
        np.minimum(boxes[..., 2], bounds.x1) - np.maximum(boxes[..., 0], bounds.x0), 0, None
    )
    inside_h = np.clip(
        np.minimum(boxes[..., 3], bounds.y1) - np.maximum(boxes[..., 1], bounds.y0), 0, None
    )
    base += 10.0 * (area - inside_w * inside_h) / area
    base += preference[None]
    kept_of = np.full(len(requests), -1)
    for i, req in enumerate(requests):
        kept = previous.get(req.key)
        if kept is not None and 0 <= kept < n:
            base[i, kept] -= 0.05  # stay put unless another spot is clearly better
            kept_of[i] = kept
    # A kept spot whose cost, overlaps with the labels placed before it included, is still no
    # more than every other candidate's cost without them is the cheapest: no need to score
    # the others against those labels.
    masked = base.copy()
    rows = np.flatnonzero(kept_of >= 0)
    masked[rows, kept_of[rows]] = np.inf
    before = np.where(np.arange(n)[None] < kept_of[:, None], masked, np.inf).min(axis=1)
    after = np.where(np.arange(n)[None] > kept_of[:, None], masked, np.inf).min(axis=1)

    d = np.hypot(
        anchors[:, None, 0] - centres[None, :, 0], anchors[:, None, 1] - centres[None, :, 1]
    )
    crowding = np.count_nonzero(d < 4 * gap + w, axis=1)
    order = sorted(range(len(requests)), key=lambda i: (-int(crowding[i]), i))
    placed: list[tuple[float, float, float, float]] = []
    out: dict[Hashable, Placement] = {}
    for i in order:
        req = requests[i]
        kept = int(kept_of[i])
        choice = -1
        if kept >= 0:
            x0, y0, x1, y1 = (float(v) for v in boxes[i, kept])
            hit = 0.0
            for a0, b0, a1, b1 in placed:
                ow = min(x1, a1) - max(x0, a0)
                oh = min(y1, b1) - max(y0, b0)
                if ow > 0 and oh > 0:
                    hit += ow * oh
            cost = float(base[i, kept]) + 10.0 * hit / float(area[i, 0])
            if cost < before[i] and cost <= after[i]:
                choice = kept
        if choice < 0:
            cost_all = base[i].copy()
            if placed:
                cost_all += 10.0 * _overlap(boxes[i], np.array(placed)).sum(axis=1) / area[i, 0]
            choice = int(np.argmin(cost_all))
        box = Box(*(float(v) for v in boxes[i, choice]))
        placed.append((box.x0, box.y0, box.x1, box.y1))
        out[req.key] = Placement(box, choice, choice >= nd)
    return out
