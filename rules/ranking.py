"""Ranking with hysteresis: an item moves ahead of another only when its metric is smaller
by more than the margin.

The rule is insertion sort with a margin: take the items in last frame's order (newcomers
after), and let each one move back past every item it beats by more than ``margin``, stopping
at the first it does not beat. Done literally that is O(n²) (10,000 items whose order flips
took 7 s). :func:`hysteresis_order` gives exactly the same order in O(n log n) comparisons.

Why it works: the item moving back stops right after the *last* placed item whose metric minus
the margin is at most its own. Only placed items smaller than everything after them (the
suffix minima, a "staircase" whose metrics increase from left to right) can be that item, so a
binary search over the staircase finds it; the new item then joins the staircase and retires
the steps it undercuts. The order itself is a linked list, so inserting is O(1).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

__all__ = ["hysteresis_order"]


def hysteresis_order(start: Sequence[int], metric: Sequence[float], margin: float) -> list[int]:
    """The order of ``start`` after every item moved ahead of those it beats by ``margin``.

    Args:
        start: Item indices in last frame's order (newcomers appended).
        metric: Each item's metric, by index (smaller comes first); finite numbers.
        margin: How much smaller a metric must be to overtake (>= 0).

    Returns:
        The item indices in their new order: exactly what insertion sort with the test
        ``metric[j] < metric[i] - margin`` gives, in O(n log n) comparisons.
    """
    # The usual frame: nobody beats the item just ahead of it by the margin, so every
    # insertion stops where it starts (its first comparison is with that item).
    prev = None
    for j in start:
        m = metric[j]
        if prev is not None and m < prev - margin:
            break
        prev = m
    else:
        return list(start)
    head = len(metric)
    after = [-1] * (head + 1)  # linked list of the order; index ``head`` is its start
    shifted = [m - margin for m in metric]
    by_shifted = shifted.__getitem__
    by_metric = metric.__getitem__
    steps: list[int] = []  # the staircase: suffix minima of the order, left to right
    right, left = bisect.bisect_right, bisect.bisect_left
    for j in start:
        m = metric[j]
        k = right(steps, m, key=by_shifted) - 1  # the last step j does not beat by margin
        p = steps[k] if k >= 0 else head
        after[j] = after[p]
        after[p] = j
        lo = left(steps, m, 0, k + 1, key=by_metric)  # steps that j undercuts retire
        steps[lo : k + 1] = (j,)
    order: list[int] = []
    i = after[head]
    while i != -1:
        order.append(i)
        i = after[i]
    return order
