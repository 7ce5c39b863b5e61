"""Exact minimax (linear bottleneck) assignment with tie-breaks.

The problem: given an ``m × n`` cost matrix (rows = agents, columns = tasks), choose
``min(m, n)`` pairs, no agent or task twice, covering every task when ``m >= n`` and every agent
when ``m <= n``, so that the **largest** chosen cost (the bottleneck) is as small as possible.
Among the bottleneck optima a tie-break picks one:

* ``"sum"``: least total cost (the STOx's 2018 ETDP rule);
* ``"sum_squares"``: least sum of squared costs (SCRAM's MMD+MSD²);
* ``"lexicographic"``: least cost vector sorted in descending order (largest first, then the
  second largest, ...), which is dynamically consistent;
* ``"none"``: any optimal-bottleneck assignment.

Why this is polynomial (the ETDP's enumeration of all ``m!/(m-n)!`` orderings is not needed):
an assignment with bottleneck ``<= t`` exists iff the bipartite graph of pairs with
``cost <= t`` has a matching covering the smaller side, which is decidable in polynomial time
(Hopcroft-Karp, or a linear sum assignment on the 0/1 matrix ``cost > t``). Feasibility is
monotone in ``t`` and the optimal bottleneck is one of the matrix's values, so a search over the
sorted distinct values finds it with ``O(log(mn))`` polynomial tests. Forbidding the pairs above
it and solving one linear sum assignment (``O(n³)``) then gives the ``"sum"`` / ``"sum_squares"``
tie-break. The lexicographic tie-break is the classic lexicographic bottleneck assignment
(Burkard & Rendl, 1991), also polynomial: see :func:`_lexicographic`.

How this module searches (all steps are calls into scipy's C code):

1. One linear sum assignment on the *heuristic* weights ``x**32`` (``x`` = costs shifted and
   scaled to ``[0, 1]``; an order-preserving map that makes large costs dominate) yields a
   feasible assignment whose bottleneck ``b`` is an upper bound; on field-like distances it is
   already optimal about 97 % of the time.
2. *Descent*: solve again with every pair of cost ``>= b`` forbidden (``+inf``). If that is
   infeasible, ``b`` is optimal (a proof, not a guess: no assignment avoids all pairs ``>= b``).
   Otherwise its bottleneck is a strictly smaller new ``b``; repeat. After a few steps the search
   switches to bisection over the distinct matrix values in ``[lb, b)``, where ``lb`` is the
   largest row/column minimum of the side that must be covered, so the number of solves stays
   ``O(log(mn))`` even for adversarial matrices. A feasible probe at threshold ``t`` also lowers
   the upper bound to its own bottleneck (``<= t``).
3. Tie-break: one linear sum assignment on ``cost`` (or ``cost**2``) with the pairs above the
   optimal bottleneck forbidden. Nothing is decided by an epsilon: thresholds are matrix values
   and feasibility is decided on the boolean mask ``cost <= t`` (or ``cost < b``).

Hopcroft-Karp (``scipy.sparse.csgraph.maximum_bipartite_matching``) was measured as the
feasibility test too: at 1000 × 1000 it costs 2-6 ms far from the critical threshold but
~75 ms right at it (about as much as a linear sum assignment, ~60-110 ms), and it cannot also
return a tie-break solution or a tighter bound, so the linear sum assignment is used throughout.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

__all__ = [
    "TIEBREAKS",
    "assignment_cost",
    "minimax_assignment",
    "validate_cost",
    "validate_tiebreak",
]

TIEBREAKS: Final = ("sum", "sum_squares", "lexicographic", "none")

_INF: Final = math.inf
_POWER: Final = 32  # heuristic exponent: x**32 makes the largest costs dominate the sum
_MAX_DESCENT: Final = 3  # descent steps before switching to bisection
_EXACT_LIMIT: Final = 2**48  # float64 integer weights stay exact well below 2**53


def validate_tiebreak(tiebreak: object) -> str:
    """Return ``tiebreak`` if it is one of :data:`TIEBREAKS`, else raise ``ValueError``."""
    if not isinstance(tiebreak, str) or tiebreak not in TIEBREAKS:
        raise ValueError(
            f"unknown tiebreak {tiebreak!r}; expected one of {', '.join(map(repr, TIEBREAKS))}"
        )
    return tiebreak


def validate_cost(cost: ArrayLike) -> NDArray[np.float64]:
    """Validate a cost matrix and return it as a 2-D float64 array.

    Args:
        cost: A 2-D array-like of real numbers; ``+inf`` marks a forbidden pair.

    Returns:
        The matrix as ``float64`` (a copy only if a conversion was needed).

    Raises:
        ValueError: If the input is not 2-D, not real-valued, or contains NaN or ``-inf``.
    """
    c = _convert(cost)
    if c.size and not c.min() > -_INF:  # NaN propagates through min; -inf would be the min
        _raise_bad_value(c)
    return c


def _convert(cost: ArrayLike) -> NDArray[np.float64]:
    if type(cost) is np.ndarray and cost.dtype == np.float64 and cost.ndim == 2:
        return cost  # fast path: nothing to convert
    arr = np.asarray(cost)
    if arr.ndim != 2:
        raise ValueError(f"cost must be a 2-D array, got {arr.ndim}-D with shape {arr.shape}")
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"cost must contain real numbers, got dtype {arr.dtype}")
    return np.asarray(arr, dtype=np.float64)


def _raise_bad_value(c: NDArray[np.float64]) -> None:
    nan = np.argwhere(np.isnan(c))
    if nan.size:
        i, j = (int(x) for x in nan[0])
        raise ValueError(
            f"cost contains NaN (first at row {i}, column {j}); use +inf for a forbidden pair"
        )
    i, j = (int(x) for x in np.argwhere(c == -_INF)[0])
    raise ValueError(
        f"cost contains -inf (first at row {i}, column {j}); "
        "costs must be finite or +inf (forbidden)"
    )


def _infeasible(shape: tuple[int, ...]) -> ValueError:
    m, n = shape
    side = "task" if m >= n else "agent"
    return ValueError(
        f"no feasible assignment: the forbidden (+inf) pairs of the {m}×{n} cost matrix "
        f"leave no way to give every {side} a distinct partner"
    )


def _empty() -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)


def assignment_cost(
    cost: NDArray[np.float64], rows: NDArray[np.intp], cols: NDArray[np.intp]
) -> tuple[float, float]:
    """Return ``(bottleneck, total)`` of the pairs ``(rows[k], cols[k])``.

    The total is summed with :func:`math.fsum` (exactly rounded, independent of pair order), so
    two assignments with the same multiset of costs always score the same. An empty assignment
    scores ``(0.0, 0.0)``.
    """
    if len(rows) == 0:
        return 0.0, 0.0
    vals = cost[rows, cols]
    return float(vals.max()), math.fsum(vals.tolist())


def _prepare(cost: ArrayLike) -> tuple[NDArray[np.float64], float, float]:
    """:func:`validate_cost` plus the smallest and largest finite entries (one ``min``).

    For an empty matrix the range is ``(0.0, 0.0)``.
    """
    c = _convert(cost)
    if not c.size:
        return c, 0.0, 0.0
    lo = float(c.min())
    if not lo > -_INF:  # NaN propagates through min; -inf would be the min
        _raise_bad_value(c)
    return c, *_finite_range(c, lo)


def _finite_range(c: NDArray[np.float64], lo: float) -> tuple[float, float]:
    """Smallest and largest finite entries, given ``lo = c.min()`` (no NaN, no -inf)."""
    hi = float(c.max())
    if hi == _INF:
        finite = c[c < _INF]
        if finite.size == 0:
            raise _infeasible(c.shape)
        lo, hi = float(finite.min()), float(finite.max())
    return lo, hi


def _scale(lo: float, hi: float) -> float:
    return max(abs(lo), abs(hi))


def _heuristic(c: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """Order-preserving weights that make the largest costs dominate a sum (a guess only)."""
    if lo >= 0.0 and 1e-6 <= hi <= 1e6:
        return np.power(c, _POWER)
    s = _scale(lo, hi)
    if s == 0.0:
        return c
    x = c / s - lo / s  # in [0, 2] for finite entries, +inf stays +inf
    span = hi / s - lo / s
    if span > 0.0:
        x /= span
    return np.power(x, _POWER, out=x)


def _solve(w: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """Linear sum assignment, or ``None`` if ``w``'s +inf entries make it infeasible."""
    try:
        return linear_sum_assignment(w)
    except ValueError:
        return None


def _bottleneck(
    c: NDArray[np.float64], h: NDArray[np.float64]
) -> tuple[float, NDArray[np.intp], NDArray[np.intp]]:
    """Optimal bottleneck of ``c`` and an assignment attaining it (found via weights ``h``)."""
    sol = _solve(h)
    if sol is None:
        raise _infeasible(c.shape)
    rows, cols = sol
    b = max(c[rows, cols].tolist())
    for _ in range(_MAX_DESCENT):
        sol = _solve(_forbid(h, c >= b))
        if sol is None:
            return b, rows, cols
        rows, cols = sol
        b = max(c[rows, cols].tolist())
    return _bisect(c, h, b, rows, cols)


def _forbid(w: NDArray[np.float64], drop: NDArray[np.bool_]) -> NDArray[np.float64]:
    """A copy of ``w`` with ``+inf`` where ``drop``."""
    out = w.copy()
    out[drop] = _INF
    return out


def _bisect(
    c: NDArray[np.float64],
    h: NDArray[np.float64],
    b: float,
    rows: NDArray[np.intp],
    cols: NDArray[np.intp],
) -> tuple[float, NDArray[np.intp], NDArray[np.intp]]:
    """Bisection over the distinct values in ``[lb, b)``; ``(rows, cols)`` attains ``b``."""
    m, n = c.shape
    lb = -_INF
    if m >= n:
        lb = max(lb, float(c.min(axis=0).max()))
    if m <= n:
        lb = max(lb, float(c.min(axis=1).max()))
    vals = np.unique(c[(c >= lb) & (c < b)])
    lo, hi = 0, vals.size  # invariant: threshold vals[hi] (or b when hi == size) is feasible
    while lo < hi:
        mid = (lo + hi) // 2
        sol = _solve(_forbid(h, c > vals[mid]))
        if sol is None:
            lo = mid + 1
            continue
        rows, cols = sol
        b = max(c[rows, cols].tolist())
        hi = int(np.searchsorted(vals, b))
    return b, rows, cols


def minimax_assignment(
    cost: ArrayLike, *, tiebreak: str = "sum"
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Solve the minimax (linear bottleneck) assignment problem exactly.

    Same conventions as :func:`scipy.optimize.linear_sum_assignment`: rows are agents, columns
    are tasks, and the result is two integer arrays ``(rows, cols)`` of length ``min(m, n)``
    with ``rows`` ascending, pairing agent ``rows[k]`` with task ``cols[k]``. With ``m > n``
    every task is covered (some agents stay idle); with ``m < n`` every agent gets a task.

    Args:
        cost: ``m × n`` real matrix; ``+inf`` forbids a pair.
        tiebreak: Which bottleneck-optimal assignment to return: ``"sum"`` (least total),
            ``"sum_squares"`` (least sum of squares), ``"lexicographic"`` (least cost vector
            sorted in descending order) or ``"none"`` (any).

    Returns:
        ``(rows, cols)``; two empty integer arrays if ``m == 0`` or ``n == 0``.

    Raises:
        ValueError: If ``cost`` is not 2-D or not real, contains NaN or ``-inf``, ``tiebreak``
            is unknown, or the forbidden pairs leave no feasible assignment.

    Example:
        >>> rows, cols = minimax_assignment([[1.0, 9.0], [2.0, 3.0]])
        >>> rows.tolist(), cols.tolist()
        ([0, 1], [0, 1])
    """
    tb = validate_tiebreak(tiebreak)
    c, lo, hi = _prepare(cost)
    if c.size == 0:
        return _empty()
    b, rows, cols = _bottleneck(c, _heuristic(c, lo, hi))
    if tb == "none":
        return rows, cols
    if tb == "lexicographic":
        return _lexicographic(c, b)
    s = _scale(lo, hi)
    if tb == "sum":
        w = c if s <= 1e100 else c / s
    elif s == 0.0 or 1e-100 <= s <= 1e100:
        w = c * c
    else:
        w = np.square(c / s)
    sol = _solve(_forbid(w, c > b))
    assert sol is not None  # (rows, cols) is feasible under this mask
    return sol


def _lexicographic(c: NDArray[np.float64], t: float) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Lexicographic bottleneck assignment among the pairs with cost ``<= t`` (exact).

    Costs become integer ranks of their distinct values. Levels are fixed from the top down in
    groups of ``L`` levels, ``L`` the largest with ``(k+1)**L <= 2**48`` (``k`` = number of
    pairs): inside a group the level with position ``p`` weighs ``(k+1)**p``, lower levels weigh
    0 and removed pairs ``+inf``. One pair of a level outweighs all ``k`` pairs of the levels
    below it, so a least-weight assignment minimises the count at the group's top level, then at
    the next, ...; every weight and partial sum is an integer below ``2**53`` and thus exact in
    float64. An optimal dual (Bellman-Ford potentials on the residual graph) then keeps only the
    zero-reduced-cost pairs: by complementary slackness the perfect matchings of that equality
    subgraph are exactly the group's optimal assignments. The next group works on those pairs.
    The matrix is padded to square with zero-weight dummy tasks, which are restricted too.
    """
    transposed = c.shape[0] < c.shape[1]
    if transposed:
        c = c.T
    m, n = c.shape
    allowed = np.ones((m, m), dtype=bool)
    allowed[:, :n] = c <= t
    vals = np.unique(c[allowed[:, :n]])
    rank = np.full((m, m), -1, dtype=np.int64)
    rank[:, :n] = np.searchsorted(vals, c)  # meaningful where allowed; inf/above-t are masked
    base = n + 1
    group = 1
    while base ** (group + 1) <= _EXACT_LIMIT:
        group += 1
    top = vals.size - 1
    rows = np.arange(m)
    cols = np.arange(m)
    while top >= 0:
        real = allowed & (rank >= 0) & (rank <= top)
        present = np.unique(rank[real])
        if present.size == 0:
            break
        levels = present[-group:]
        first = int(levels[0])
        in_group = real & (rank >= first)
        w = np.zeros((m, m))
        w[in_group] = np.power(float(base), np.searchsorted(levels, rank[in_group]))
        w[~allowed] = _INF
        sol = _solve(w)
        assert sol is not None  # the previous group's optimum is still available
        rows, cols = sol
        v = _potentials(w, cols)
        u = w[rows, cols] - v[cols]
        allowed &= (w - u[:, None] - v[None, :]) == 0.0
        top = first - 1
    keep = cols < n
    r, k = rows[keep], cols[keep]
    if transposed:
        order = np.argsort(k)
        return k[order], r[order]
    return r, k


def _potentials(w: NDArray[np.float64], cols: NDArray[np.intp]) -> NDArray[np.float64]:
    """Column potentials ``v`` of an optimal dual for the square matrix ``w``.

    ``cols[i]`` is the column of row ``i`` in an optimal assignment. ``v`` are shortest
    distances (from a virtual source joined to every column by a 0 edge) in the graph with an
    edge ``cols[i] -> j`` of weight ``w[i, j] - w[i, cols[i]]`` for every finite ``w[i, j]``;
    then ``u[i] = w[i, cols[i]] - v[cols[i]]`` and ``w - u - v >= 0`` with equality on the
    matching. Optimality of the matching means no negative cycle, so Bellman-Ford converges.
    """
    m = w.shape[0]
    row_of = np.empty(m, dtype=np.intp)
    row_of[cols] = np.arange(m)
    d = w[row_of] - w[row_of, np.arange(m)][:, None]  # d[a, j]; diagonal is 0
    v = np.zeros(m)
    for _ in range(m + 1):
        nv = (v[:, None] + d).min(axis=0)
        if np.array_equal(nv, v):
            return v
        v = nv
    raise AssertionError("negative cycle: the linear sum assignment was not optimal")
