"""Where role labels go: beside their robot, clear of other labels, robots and the ball.

Pure geometry in field metres (labels are drawn to scale, see :mod:`.strokefont`), so the
layout is the same at every zoom and testable without a browser. Greedy: the most crowded
robots choose first, each takes the cheapest of a few candidate spots around it (below, above,
beside, diagonal; further out when the near ring is taken, then with a leader line), and a
label keeps last frame's spot while that spot stays clear, so labels do not hop during
playback.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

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


@lru_cache(maxsize=16)
def _candidates(gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per candidate (ring-major, as :func:`candidate`): direction x, y, ring radius, and the
    preference cost (near ring, first directions); read-only, one set per gap."""
    nd = len(DIRECTIONS)
    n = nd * len(RINGS)
    dirs = np.array(DIRECTIONS * len(RINGS), dtype=float)
    radius = np.repeat(np.array(RINGS, dtype=float) * gap, nd)
    diagonal = (dirs[:, 0] != 0) & (dirs[:, 1] != 0)
    radius = np.where(diagonal, radius / math.sqrt(2.0), radius)
    preference = 0.02 * (np.arange(n) % nd) + 0.3 * (np.arange(n) // nd)
    out = (dirs[:, 0].copy(), dirs[:, 1].copy(), radius, preference)
    for a in out:
        a.setflags(write=False)
    return out


def _overlap(boxes: np.ndarray, others: np.ndarray) -> np.ndarray:
    """Area each of ``boxes`` (n × 4: x0 y0 x1 y1) shares with each of ``others`` (m × 4)."""
    b = boxes.reshape(-1, 4).T[:, :, None]  # each coordinate a column, the others a row:
    o = np.ascontiguousarray(others.T)[:, None, :]  # every operation runs along a row
    w = np.minimum(b[2], o[2]) - np.maximum(b[0], o[0])
    h = np.minimum(b[3], o[3]) - np.maximum(b[1], o[1])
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
    choice. See :func:`place_boxes`, which does the work on arrays.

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
    choices, boxes = place_boxes(
        [r.key for r in requests],
        np.array([(r.anchor.x, r.anchor.y) for r in requests], dtype=float),
        np.array([r.width for r in requests], dtype=float),
        np.array([r.height for r in requests], dtype=float),
        centres=np.array([(c.x, c.y) for c, _ in obstacles], dtype=float).reshape(-1, 2),
        radii=np.array([r for _, r in obstacles], dtype=float),
        bounds=bounds,
        gap=gap,
        previous=previous,
    )
    nd = len(DIRECTIONS)
    return {
        r.key: Placement(Box(*(float(v) for v in box)), int(c), int(c) >= nd)
        for r, c, box in zip(requests, choices, boxes, strict=True)
    }


def place_boxes(
    keys: Sequence[Hashable],
    anchors: np.ndarray,
    widths: np.ndarray,
    heights: np.ndarray,
    *,
    centres: np.ndarray,
    radii: np.ndarray,
    bounds: Box,
    gap: float,
    previous: Mapping[Hashable, int] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`place_labels` on arrays: the choice (candidate index) and box of every label.

    The labels go one after the other, most crowded first, each taking its cheapest candidate
    given the labels placed before it. Most labels keep last frame's spot, and most of those
    spots are among the three preferred ones: such a label, if its kept spot's cost (obstacles,
    bounds, and the kept labels placed before it, all checked in one array operation) is below
    every other candidate's least possible cost (its preference), stays without its other
    candidates being scored. Only the others are scored in full. The result is the same as
    scoring every candidate of every label.

    Args:
        keys: Each label's key (stable across frames, looked up in ``previous``).
        anchors: ``(n, 2)`` robot positions the labels belong to.
        widths: ``(n,)`` label widths.
        heights: ``(n,)`` label heights.
        centres: ``(m, 2)`` obstacle centres (robots, the ball).
        radii: ``(m,)`` obstacle radii.
        bounds: The area labels must stay inside.
        gap: Distance from the anchor to the near edge of a label on the first ring (> 0).
        previous: Last frame's choice per key.

    Returns:
        ``(choices, boxes)``: ``(n,)`` ints (``>= len(DIRECTIONS)``: a leader line) and
        ``(n, 4)`` boxes ``x0 y0 x1 y1``.
    """
    count = len(keys)
    n = len(DIRECTIONS) * len(RINGS)
    dx, dy, radius, preference = _candidates(gap)
    m = len(centres)
    r = radii[:, None]
    solid = np.concatenate([centres - r, centres + r], axis=1)
    area = widths * heights
    kept_list = [-1] * count
    if previous:
        for i, key in enumerate(keys):
            kept = previous.get(key)
            if kept is not None and 0 <= kept < n:
                kept_list[i] = kept
    kept_of = np.array(kept_list)
    d = np.hypot(
        anchors[:, 0, None] - centres[None, :, 0], anchors[:, 1, None] - centres[None, :, 1]
    )

    def placement_order() -> tuple[np.ndarray, np.ndarray]:
        """The labels in the order they are placed (most crowded first, then as asked), and
        each label's place in it."""
        crowding = (d < 4 * gap + widths[:, None]).sum(axis=1)
        order = np.argsort(-crowding, kind="stable")
        rank = np.empty(count, dtype=int)
        rank[order] = np.arange(count)
        return order, rank

    # Every label on its kept spot (the first candidate if none), placed in order: each spot's
    # cost, with the labels before it (summed in placement order, as one by one does). Kept
    # spots that overlap no other (the rule: labels do not overlap) cost the same in any order.
    kk = np.maximum(kept_of, 0)
    half = np.empty((count, 2))
    half[:, 0], half[:, 1] = widths, heights
    half /= 2
    centre = anchors + _directions(gap)[kk] * (radius[kk, None] + half)
    spots = np.concatenate([centre - half, centre + half], axis=1)
    over = _overlap(spots, np.concatenate([solid, spots]))
    spot_base = 4.0 * over[:, :m].sum(axis=1) / area
    inside = np.maximum(
        np.minimum(spots[:, 2:], (bounds.x1, bounds.y1))
        - np.maximum(spots[:, :2], (bounds.x0, bounds.y0)),
        0.0,
    )
    spot_base += 10.0 * (area - inside[:, 0] * inside[:, 1]) / area
    spot_base += preference[kk]
    spot_base -= 0.05  # stay put unless another spot is clearly better
    ordered: tuple[np.ndarray, np.ndarray] | None = None
    pairs = over[:, m:]
    if np.count_nonzero(pairs) > count:  # some kept spots overlap (each overlaps itself)
        ordered = placement_order()
        order, rank = ordered
        labels = np.where(np.arange(count)[None] < rank[:, None], pairs[:, order], 0.0)
        cost = spot_base + 10.0 * _in_order(labels) / area
    else:
        cost = spot_base

    def stays(which: np.ndarray, cost: np.ndarray) -> np.ndarray:
        """Whether each label ``which`` (at ``cost`` on its kept spot) keeps its spot: it
        costs less than every candidate before it and no more than every one after it. Only
        the candidates whose preference is below that cost can cost as little (every other
        part of a cost is an area, never negative): only those are scored."""
        kept = kept_of[which]
        out = (kept >= 0) & (cost < _floor(n)[kk[which]])
        doubt = np.flatnonzero((kept >= 0) & ~out)
        if len(doubt) == 0:
            return out
        # Few labels (those kept on a spot of lower preference): one by one, in plain floats.
        pref = preference.tolist()
        for j, c in zip(doubt.tolist(), cost[doubt].tolist(), strict=True):
            i, k = int(which[j]), int(kept[j])
            below = above = math.inf
            for cand in range(bisect.bisect_right(pref, c + 1e-9)):
                if cand != k:
                    base = _base_of(i, cand)
                    if cand < k:
                        below = min(below, base)
                    else:
                        above = min(above, base)
            out[j] = c < below and c <= above
        return out

    solid_rows = solid.tolist()
    near: dict[int, list[list[float]]] = {}
    span = 2 * float(radius.max())
    corner = radii * 1.5  # an obstacle's square reaches out to its corner, under 1.5 radii

    def near_of(i: int) -> list[list[float]]:
        """The obstacles any candidate of label ``i`` can touch (no point of a candidate box
        is further from the anchor than twice the outer ring plus the box's width and
        height)."""
        rows = near.get(i)
        if rows is None:
            close = d[i] - corner < span + wl[i] + hl[i]
            rows = near[i] = [solid_rows[j] for j in np.flatnonzero(close).tolist()]
        return rows

    anchor_rows = anchors.tolist()
    wl, hl = widths.tolist(), heights.tolist()
    dxl, dyl, radl = dx.tolist(), dy.tolist(), radius.tolist()

    def _base_of(i: int, cand: int) -> float:
        """Label ``i``'s candidate ``cand``'s order-free cost, as :func:`_base` computes it."""
        w, h = wl[i], hl[i]
        cx = anchor_rows[i][0] + dxl[cand] * (radl[cand] + w / 2)
        cy = anchor_rows[i][1] + dyl[cand] * (radl[cand] + h / 2)
        x0, y0, x1, y1 = cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2
        hits = []
        for a0, b0, a1, b1 in near_of(i):
            ow = min(x1, a1) - max(x0, a0)
            oh = min(y1, b1) - max(y0, b0)
            if ow > 0 and oh > 0:
                hits.append(ow * oh)
        if len(hits) > 2:  # numpy's order of summation, as for every candidate at once
            box = np.array([[[x0, y0, x1, y1]]])
            return float(_base(box, np.array([[w * h]]), solid, bounds, preference[cand])[0, 0])
        area_i = w * h
        inside_w = max(min(x1, bounds.x1) - max(x0, bounds.x0), 0.0)
        inside_h = max(min(y1, bounds.y1) - max(y0, bounds.y0), 0.0)
        return (
            4.0 * sum(hits) / area_i + 10.0 * (area_i - inside_w * inside_h) / area_i + pref_l[cand]
        )

    pref_l = preference.tolist()

    everyone = np.arange(count)
    sure = stays(everyone, cost)
    if sure.all():
        return kept_of, spots
    order, _ = ordered or placement_order()

    # The others one by one, in order, against what was placed before them; a label that
    # moves changes what the labels after it overlap: those are checked again.
    choices = kept_of.copy()
    out = spots.copy()
    placed = spots[order]
    pending = np.flatnonzero(~sure[order]).tolist()
    while pending:
        pos = pending.pop(0)
        i = int(order[pos])
        kept = kept_list[i]
        every = _boxes(anchors[i : i + 1], widths[i : i + 1, None], heights[i : i + 1, None],
                       dx[None], dy[None], radius[None])  # fmt: skip
        row = _base(every, area[i : i + 1, None], solid, bounds, preference[None])[0]
        if kept >= 0:
            row[kept] -= 0.05
        choice = _choose(row, kept, spots[i], float(area[i]), placed[:pos], every[0])
        choices[i] = choice
        if choice == kept:
            continue
        out[i] = placed[pos] = every[0, choice]
        rest = order[pos + 1 :]
        if not sure[rest].any():
            continue
        # Label i moved: the labels after it were sure only of the kept spots before them.
        later = _overlap(spots[rest], placed)
        later[np.arange(count)[None] >= np.arange(pos + 1, count)[:, None]] = 0.0
        sure[rest] = stays(rest, spot_base[rest] + 10.0 * _in_order(later) / area[rest])
        pending = [p for p in range(pos + 1, count) if not sure[order[p]]]
    return choices, out


def _boxes(
    anchors: np.ndarray,
    w: np.ndarray,
    h: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """Candidate boxes ``(labels, candidates, 4)`` of labels ``w`` × ``h`` (``(labels, 1)``) at
    ``anchors``, for candidate directions and radii broadcast against them."""
    cx = anchors[:, :1] + dx * (radius + w / 2)
    cy = anchors[:, 1:] + dy * (radius + h / 2)
    return np.stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2], axis=2)


def _base(
    boxes: np.ndarray, area: np.ndarray, solid: np.ndarray, bounds: Box, preference: np.ndarray
) -> np.ndarray:
    """The cost of candidate boxes ``(labels, candidates, 4)`` that does not depend on the
    order: obstacles covered (4 per label area), area outside ``bounds`` (10), preference."""
    labels, cands = boxes.shape[:2]
    base = 4.0 * _overlap(boxes.reshape(-1, 4), solid).sum(axis=1).reshape(labels, cands) / area
    inside_w = np.maximum(
        np.minimum(boxes[..., 2], bounds.x1) - np.maximum(boxes[..., 0], bounds.x0), 0.0
    )
    inside_h = np.maximum(
        np.minimum(boxes[..., 3], bounds.y1) - np.maximum(boxes[..., 1], bounds.y0), 0.0
    )
    base += 10.0 * (area - inside_w * inside_h) / area
    base += preference
    return base


@lru_cache(maxsize=16)
def _directions(gap: float) -> np.ndarray:
    """Per candidate, its direction ``(x, y)`` (read-only)."""
    dx, dy, _, _ = _candidates(gap)
    out = np.column_stack([dx, dy])
    out.setflags(write=False)
    return out


def _in_order(overlaps: np.ndarray) -> np.ndarray:
    """Each row's sum, added left to right as one label after the other would (the areas are
    never negative: a row with none is 0, and only rows with some are added in Python)."""
    out = overlaps.sum(axis=1)
    for i in np.flatnonzero(out).tolist():
        total = 0.0
        for v in overlaps[i].tolist():
            total += v
        out[i] = total
    return out


@lru_cache(maxsize=4)
def _floor(n: int) -> np.ndarray:
    """Per candidate ``k``: a cost below which ``k``, when kept, is sure to be chosen.

    A kept spot is chosen while it costs less than every candidate before it and no more than
    every one after it; no candidate costs less than its preference (every other part of a
    cost is an area, never negative), so below the least preference of the others (less a
    margin for rounding) the kept spot is chosen without scoring them.
    """
    nd = len(DIRECTIONS)
    preference = 0.02 * (np.arange(n) % nd) + 0.3 * (np.arange(n) // nd)
    out = np.array([np.delete(preference, k).min() - 1e-9 for k in range(n)])
    out.setflags(write=False)
    return out


def _choose(
    row: np.ndarray, kept: int, spot: np.ndarray, area: float, placed: np.ndarray, every: np.ndarray
) -> int:
    """One label's choice given every candidate's order-free cost ``row`` (candidate boxes
    ``every``) and the boxes ``placed`` before it: the kept spot while it costs less than any
    candidate before it and no more than any after it without the placed labels, else the
    cheapest candidate with them."""
    if kept >= 0:
        before = row[:kept].min() if kept else np.inf
        after = row[kept + 1 :].min() if kept + 1 < len(row) else np.inf
        hit = 0.0
        if len(placed):
            hit = float(np.cumsum(_overlap(spot[None], placed)[0])[-1])
        cost = float(row[kept]) + 10.0 * hit / area
        if cost < before and cost <= after:
            return kept
    cost_all = row.copy()
    if len(placed):
        cost_all += 10.0 * _overlap(every, placed).sum(axis=1) / area
    return int(np.argmin(cost_all))
