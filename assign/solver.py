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

1. One linear sum assignment on *heuristic* weights (``x`` = costs shifted and scaled to
   ``[0, 1]``, an order-preserving map that makes large costs dominate: ``exp(400 x)`` for
   the ``"sum"`` and ``"sum_squares"`` tie-breaks on float64 input, ``x**32`` otherwise)
   yields a feasible assignment whose bottleneck ``b`` is an upper bound; on field-like
   distances it is already optimal about 99.9 % (``exp``) or 99 % (``x**32``) of the time.
2. *Descent*: solve again with every pair of cost ``>= b`` forbidden (``+inf``). If that is
   infeasible, ``b`` is optimal (a proof, not a guess: no assignment avoids all pairs ``>= b``).
   Otherwise its bottleneck is a strictly smaller new ``b``; repeat. After a few steps the search
   switches to bisection over the distinct matrix values in ``[lb, b)``, where ``lb`` is the
   largest row/column minimum of the side that must be covered, so the number of solves stays
   ``O(log(mn))`` even for adversarial matrices. A feasible probe at threshold ``t`` also lowers
   the upper bound to its own bottleneck (``<= t``).
3. Tie-break, exactly (see :func:`_least_sum`): the pairs above the optimal bottleneck are
   forbidden and the costs (or squares) are rounded to integers ``Q`` small enough that scipy's
   solver computes on them without rounding. A second solve with the chosen pairs made 2 units
   dearer proves that every other assignment is worse by more than the rounding could hide;
   when it cannot (exact or near ties), dual potentials narrow the candidates to the pairs that
   could still tie or win, and an exact Hungarian algorithm on Python integers decides among
   them.

The common case skips steps 2 and 3's first solve (:func:`_certified_least_sum`; float64
input, tie-break ``"sum"`` or ``"sum_squares"``): one integer solve on the pairs up to the
heuristic's ``b``, with the heuristic's pair at ``b`` made dearer than any difference of
sums, *decides* both questions. If its answer keeps that pair, no assignment avoids it, so
``b`` is optimal, and the answer is the least sum among all assignments of bottleneck ``b``;
the usual proof solve then makes it exact. Three solves instead of four; up to 9 pairs the
first of them already tries the heuristic's own answer as the one to prove, which decides
in two solves when it is the least sum (most small matrices). With a *hint*
(:func:`minimax_prepared`; the hysteresis passes the pairs it holds, usually this frame's
answer too) the hint takes the heuristic's place: one solve when it is the answer. Anything
else (ties at ``b``, a better bottleneck, a failed proof, magnitudes that leave too few bits)
takes the steps above. No decision depends on which way found it: a proved answer is the
unique optimum, and whatever is not proved is solved the long way, as without these
shortcuts (``tests/assign/test_solver_fast_path.py`` checks it, layouts included).

Exactness. Nothing is decided by an epsilon: thresholds are matrix values, feasibility is
decided on boolean masks of the exact input, and the tie-break objective is compared as an
exact rational. This holds for **every finite float64** (5e-324 to 1.8e308, both signs, mixed)
and for **integers of any size within float64's range** (``|x| <= 1.797e308``; int64, uint64,
Python ints in lists or object arrays, beyond 2**53 too): integer costs are never rounded before
a decision. Refused with ``ValueError``: NaN, ``-inf``, integers beyond float64's range, long
double (``float128``) and other non-real entries. Speed: the integer proof costs one extra
linear sum assignment; the exact fallback only runs on ties or near ties (costs within about
``2**-40`` of each other relative to the largest) and then only on the few pairs that can tie.

Hopcroft-Karp (``scipy.sparse.csgraph.maximum_bipartite_matching``) was measured as the
feasibility test too: at 1000 × 1000 it costs 2-6 ms far from the critical threshold but
~75 ms right at it (about as much as a linear sum assignment, ~60-110 ms), and it cannot also
return a tie-break solution or a tighter bound, so the linear sum assignment is used throughout.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import Any, Final, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

__all__ = [
    "TIEBREAKS",
    "PreparedCost",
    "assignment_cost",
    "least_sum_assignment",
    "minimax_assignment",
    "minimax_prepared",
    "prepare_cost",
    "validate_cost",
    "validate_tiebreak",
]

TIEBREAKS: Final = ("sum", "sum_squares", "lexicographic", "none")

_INF: Final = math.inf
_F64: Final = np.dtype(np.float64)
_POWER: Final = 32  # heuristic exponent: x**32 makes the largest costs dominate the sum
_STEEP: Final = 400.0  # exponent scale of _steep_heuristic: weights up to e**400
_MAX_DESCENT: Final = 3  # descent steps before switching to bisection
_EXACT_LIMIT: Final = 2**48  # float64 integer weights stay exact well below 2**53
_FLOAT_EXACT_INT: Final = 2**53  # every integer of at most this magnitude is a float64
_MAX_INT: Final = int(sys.float_info.max)  # integers beyond float64's range are refused
_TINY: Final = 2.0**-1074  # smallest subnormal: bound on the error of an underflow
_Q_BITS: Final = 47  # integer tie-break weights stay below 2**(_Q_BITS - ceil(log2 N))
_SHORTCUT_PAIRS: Final = 9  # _certified_least_sum tries the heuristic's answer up to this size

Matrix = NDArray[Any]
"""A validated cost matrix: float64, or int64/uint64/object (Python ints and floats) when
float64 would round the input."""


def validate_tiebreak(tiebreak: object) -> str:
    """Return ``tiebreak`` if it is one of :data:`TIEBREAKS`, else raise ``ValueError``."""
    if not isinstance(tiebreak, str) or tiebreak not in TIEBREAKS:
        raise ValueError(
            f"unknown tiebreak {tiebreak!r}; expected one of {', '.join(map(repr, TIEBREAKS))}"
        )
    return tiebreak


def validate_cost(cost: ArrayLike) -> Matrix:
    """Validate a cost matrix and return it as a 2-D array that holds it exactly.

    Args:
        cost: A 2-D array-like of real numbers; ``+inf`` marks a forbidden pair.

    Returns:
        The matrix as ``float64`` whenever that represents every entry exactly (floats of at
        most 64 bits, booleans, integers of magnitude ``<= 2**53``; a copy only if a conversion
        was needed). Larger integers keep an exact type: the input's ``int64``/``uint64``
        array, or an ``object`` array of Python ints and floats.

    Raises:
        ValueError: If the input is not 2-D, not real-valued, a long double, or contains NaN,
            ``-inf`` or an integer beyond float64's range.
    """
    c = _convert(cost)
    if c.size and c.dtype == np.float64 and not c.min() > -_INF:  # NaN propagates through min
        _raise_bad_value(c)
    return c


def _convert(cost: ArrayLike) -> Matrix:
    if type(cost) is np.ndarray and cost.dtype is _F64 and cost.ndim == 2:
        return cost  # fast path: nothing to convert
    if not isinstance(cost, np.ndarray):
        try:
            obj = np.asarray(cost, dtype=object)
        except ValueError:  # ragged nesting
            obj = np.asarray(cost)
        if obj.dtype == object and obj.ndim == 2:
            return _from_objects(obj)
    arr = np.asarray(cost)
    if arr.ndim != 2:
        raise ValueError(f"cost must be a 2-D array, got {arr.ndim}-D with shape {arr.shape}")
    kind = arr.dtype.kind
    if kind == "O":
        return _from_objects(arr)
    if kind not in "biuf":
        raise ValueError(f"cost must contain real numbers, got dtype {arr.dtype}")
    if kind == "f" and arr.dtype.itemsize > 8:
        raise ValueError(
            f"cost has dtype {arr.dtype}: only float64 or narrower floats (and integers) are "
            "solved exactly; convert it with .astype(float) if rounding is acceptable"
        )
    if (
        kind in "iu"
        and arr.size
        and not (int(arr.max()) <= _FLOAT_EXACT_INT and int(arr.min()) >= -_FLOAT_EXACT_INT)
    ):
        return arr  # int64 / uint64 beyond 2**53: numpy compares them exactly
    return np.asarray(arr, dtype=np.float64)


def _from_objects(obj: Matrix) -> Matrix:
    """An object array of numbers as float64 if that is exact, else Python ints and floats."""
    flat: list[int | float] = []
    exact = True
    for k, x in enumerate(obj.flat):
        if isinstance(x, bool | np.bool_):
            flat.append(int(x))
        elif isinstance(x, int | np.integer):
            v = int(x)
            if abs(v) > _FLOAT_EXACT_INT:
                exact = False
                if abs(v) > _MAX_INT:
                    i, j = divmod(k, obj.shape[1])
                    raise ValueError(
                        f"cost has an integer beyond float64's range (first at row {i}, "
                        f"column {j}, {v.bit_length()} bits); costs must satisfy "
                        f"|x| <= {sys.float_info.max:.4g}"
                    )
            flat.append(v)
        elif isinstance(x, float | np.floating) and np.asarray(x).dtype.itemsize <= 8:
            v_f = float(x)
            if not v_f > -_INF:
                i, j = divmod(k, obj.shape[1])
                what = "NaN" if v_f != v_f else "-inf"
                raise ValueError(
                    f"cost contains {what} (first at row {i}, column {j}); "
                    "costs must be finite or +inf (forbidden)"
                )
            flat.append(v_f)
        else:
            raise ValueError(f"cost must contain real numbers, got {type(x).__name__} {x!r}")
    if exact:
        return np.array(flat, dtype=np.float64).reshape(obj.shape)
    out = np.empty(obj.shape, dtype=object)
    out.ravel()[:] = flat
    return out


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
    cost: Matrix, rows: NDArray[np.intp], cols: NDArray[np.intp]
) -> tuple[float, float]:
    """Return ``(bottleneck, total)`` of the pairs ``(rows[k], cols[k])`` as floats.

    The total is summed with :func:`math.fsum` (the exact sum, rounded once, independent of
    pair order), so two assignments with the same multiset of costs always score the same.
    Integers beyond ``2**53`` are rounded to the nearest float here (the solver itself compares
    them exactly). An empty assignment scores ``(0.0, 0.0)``.
    """
    if len(rows) == 0:
        return 0.0, 0.0
    vals = cost[rows, cols].tolist()
    return float(max(vals)), math.fsum(vals)


class PreparedCost(NamedTuple):
    """A validated cost matrix and what the solver derives from it, computed once.

    Made by :func:`prepare_cost`, solved by :func:`minimax_prepared`: for callers that
    validate a matrix themselves before solving it (as :class:`assign.Hysteresis` does).

    Attributes:
        exact: The matrix as :func:`validate_cost` returns it.
        floats: Its float64 view (``exact`` itself for float64 input).
        lo: Smallest finite entry (0.0 for an empty matrix).
        hi: Largest finite entry (0.0 for an empty matrix).
    """

    exact: Matrix
    floats: NDArray[np.float64]
    lo: float
    hi: float


def prepare_cost(
    cost: ArrayLike, *, shape: tuple[int, int] | None = None, what: str = ""
) -> PreparedCost:
    """:func:`validate_cost`, then its float64 view and finite range.

    Args:
        cost: The matrix.
        shape: The shape it must have, checked after its entries and before feasibility.
        what: Appended to the wrong-shape message (e.g. what ``shape`` stands for).

    Raises:
        ValueError: As :func:`validate_cost`; a shape other than ``shape``; every entry
            ``+inf`` (no feasible assignment).
    """
    return PreparedCost(*_prepare(cost, shape, what))


def _prepare(
    cost: ArrayLike, shape: tuple[int, int] | None = None, what: str = ""
) -> tuple[Matrix, NDArray[np.float64], float, float]:
    """:func:`prepare_cost` as a plain tuple (what :func:`minimax_assignment` unpacks)."""
    c = _convert(cost)
    f = c if c.dtype is _F64 or c.dtype == np.float64 else np.asarray(c, dtype=np.float64)
    if not c.size:
        if shape is not None and c.shape != shape:
            raise ValueError(f"cost has shape {c.shape}, expected {shape}{what}")
        return c, f, 0.0, 0.0
    # f.min() in a third of the time: argmin is cheaper than a reduction on small arrays, and
    # it finds a NaN first too (then lo is NaN)
    lo = f.item(f.argmin())
    if not lo > -_INF:  # NaN propagates through min; -inf would be the min
        _raise_bad_value(f)
    if shape is not None and c.shape != shape:
        raise ValueError(f"cost has shape {c.shape}, expected {shape}{what}")
    hi = f.item(f.argmax())  # f.max(), as lo
    if hi == _INF:
        lo, hi = _finite_range(f)
    return c, f, lo, hi


def _finite_range(c: NDArray[np.float64]) -> tuple[float, float]:
    """Smallest and largest finite entries of ``c`` (no NaN, no -inf, some +inf)."""
    finite = c[c < _INF]
    if finite.size == 0:
        raise _infeasible(c.shape)
    return float(finite.min()), float(finite.max())


def _scale(lo: float, hi: float) -> float:
    return max(abs(lo), abs(hi))


def _heuristic(c: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """Order-preserving weights that make the largest costs dominate a sum (a guess only)."""
    if lo >= 0.0 and 1e-6 <= hi <= 1e6:
        return np.power(c, _POWER)
    x = _unit_range(c, lo, hi)
    return c if x is None else np.power(x, _POWER, out=x)


def _unit_range(c: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64] | None:
    """``(c - lo) / (hi - lo)`` (a new array), in ``[0, 1]`` for finite entries, without
    overflow at any magnitude; +inf stays +inf. None if every finite entry is 0."""
    s = _scale(lo, hi)
    if s == 0.0:
        return None
    x = c / s - lo / s  # in [0, 2] for finite entries, +inf stays +inf
    span = hi / s - lo / s
    if span > 0.0:
        x /= span
    return x


def _steep_heuristic(c: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """``exp(K x)``, ``x = (c - lo) / (hi - lo)`` in ``[0, 1]``: :func:`_heuristic`'s role, sharper.

    With ``K`` about 400 (weights up to ``e**512 ~ 2e222``, sums far from overflow) the largest
    costs dominate far more than under ``x**32``: on field distances the first solve has the
    optimal bottleneck about 99.9 % of the time instead of 99 %, and the two array operations
    cost less than one ``np.power``. Non-negative costs are scaled by the power of two that
    puts ``hi`` in ``[256, 512)`` (``K`` in that range: a cached scale, faster to apply). A
    guess only, as :func:`_heuristic`.
    """
    if lo >= 0.0 and hi > 0.0:
        p = 9 - math.frexp(hi)[1]  # hi * 2**p in [256, 512)
        if p <= 1023:  # hi is not below 2**-1014
            x = c * _power_of_two(p)  # in [0, 512); +inf stays +inf
            return np.exp(x, out=x)
    unit = _unit_range(c, lo, hi)
    if unit is None:
        return c
    unit *= _STEEP
    return np.exp(unit, out=unit)


def _solve(w: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """Linear sum assignment, or ``None`` if ``w``'s +inf entries make it infeasible."""
    try:
        return linear_sum_assignment(w)
    except ValueError:
        return None


def _bottleneck(
    c: Matrix,
    h: NDArray[np.float64],
    first: tuple[NDArray[np.intp], NDArray[np.intp]],
) -> tuple[Any, NDArray[np.intp], NDArray[np.intp]]:
    """Optimal bottleneck of ``c`` and an assignment attaining it (found via weights ``h``).

    ``first`` is the least-``h`` assignment (the heuristic solve). ``h`` only guides the
    search; every decision compares entries of the exact ``c``.
    """
    rows, cols = first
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
    return np.where(drop, _INF, w)


def _bisect(
    c: Matrix,
    h: NDArray[np.float64],
    b: Any,
    rows: NDArray[np.intp],
    cols: NDArray[np.intp],
) -> tuple[Any, NDArray[np.intp], NDArray[np.intp]]:
    """Bisection over the distinct values in ``[lb, b)``; ``(rows, cols)`` attains ``b``."""
    m, n = c.shape
    bounds = []  # exact matrix values: a float threshold would make numpy round int64 entries
    if m >= n:
        bounds.append(c.min(axis=0).max())
    if m <= n:
        bounds.append(c.min(axis=1).max())
    lb = max(bounds)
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

    Exactness: the bottleneck and the tie-break are exact for every finite float64 (any
    magnitudes, mixed) and for integers of any size up to float64's range (int64, uint64,
    Python ints in lists or object arrays, above ``2**53`` too): sums and sums of squares are
    compared as exact rationals, never as rounded floats. Ties that remain (two assignments
    with exactly the same objective) may go either way. See the module docstring for how.

    Args:
        cost: ``m × n`` real matrix; ``+inf`` forbids a pair.
        tiebreak: Which bottleneck-optimal assignment to return: ``"sum"`` (least total),
            ``"sum_squares"`` (least sum of squares), ``"lexicographic"`` (least cost vector
            sorted in descending order) or ``"none"`` (any).

    Returns:
        ``(rows, cols)``; two empty integer arrays if ``m == 0`` or ``n == 0``.

    Raises:
        ValueError: If ``cost`` is not 2-D or not real, contains NaN or ``-inf``, an integer
            beyond float64's range or long doubles, ``tiebreak`` is unknown, or the forbidden
            pairs leave no feasible assignment.

    Example:
        >>> rows, cols = minimax_assignment([[1.0, 9.0], [2.0, 3.0]])
        >>> rows.tolist(), cols.tolist()
        ([0, 1], [0, 1])
    """
    return _minimax(*_prepare(cost), validate_tiebreak(tiebreak))


def minimax_prepared(
    prepared: PreparedCost,
    *,
    tiebreak: str = "sum",
    hint: tuple[Sequence[int], Sequence[int]] | None = None,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """:func:`minimax_assignment` of a matrix :func:`prepare_cost` validated (not again).

    Args:
        prepared: The matrix, as :func:`prepare_cost` made it.
        tiebreak: As :func:`minimax_assignment`.
        hint: An assignment ``(rows, cols)`` that is probably the answer, e.g. the previous
            frame's (:class:`assign.Hysteresis` passes the pairs it holds). A guess only: it
            never changes the answer (a ``"sum"`` / ``"sum_squares"`` answer is unique when
            it is proved, and anything unproved is solved as without a hint), but when it is
            the answer one integer solve proves it, instead of three. Used with more tasks
            than agents or as many, float64 costs and those two tie-breaks.

    Raises:
        ValueError: An unknown tie-break, or no feasible assignment.
    """
    return _minimax(*prepared, validate_tiebreak(tiebreak), hint)


def _minimax(
    c: Matrix,
    f: NDArray[np.float64],
    lo: float,
    hi: float,
    tb: str,
    hint: tuple[Sequence[int], Sequence[int]] | None = None,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """:func:`minimax_assignment` of a matrix :func:`prepare_cost` gave (and a valid tie-break)."""
    if c.size == 0:
        return _empty()
    fast = (tb == "sum" or tb == "sum_squares") and (c.dtype is _F64 or c.dtype == np.float64)
    if fast:
        squares = tb == "sum_squares"
        certified = None
        if hint is not None:
            certified = _hinted_least_sum(f, lo, hi, hint, squares=squares)
        if certified is None:
            certified = _fast_least_sum(f, lo, hi, squares=squares)
        if certified is not None:
            return certified
    # "none" keeps the x**32 heuristic: its answer (any optimum) is the descent's, so the
    # heuristic chooses it; every other answer is decided exactly, whatever the heuristic.
    h = _steep_heuristic(f, lo, hi) if fast else _heuristic(f, lo, hi)
    first = _solve(h)
    if first is None:
        raise _infeasible(c.shape)
    b, rows, cols = _bottleneck(c, h, first)
    if tb == "none":
        return rows, cols
    if tb == "lexicographic":
        return _lexicographic(c, b)
    if fast and b == 0.0 and lo == 0.0:
        # Every allowed cost is 0: _least_sum returns the bottleneck's assignment as it is,
        # the one the x**32 heuristic leads to (as before the steep heuristic).
        h = _heuristic(f, lo, hi)
        first = _solve(h)
        assert first is not None
        b, rows, cols = _bottleneck(c, h, first)
    return _least_sum(c, f, b, lo, (rows, cols), squares=tb == "sum_squares")


def _hinted_least_sum(
    f: NDArray[np.float64],
    lo: float,
    hi: float,
    hint: tuple[Sequence[int], Sequence[int]],
    *,
    squares: bool,
) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """:func:`_certified_least_sum` with ``hint`` as the first guess (no heuristic solve), or
    None if it is not a full assignment of an ``m × n`` matrix with ``m <= n`` or is not proved.
    """
    m, n = f.shape
    rows, cols = hint
    if m > n or len(cols) != m:
        return None
    if not (rows == range(m) if type(rows) is range else list(rows) == list(range(m))):
        return None
    guess = np.asarray(cols, dtype=np.intp)
    if guess.shape != (m,):
        return None
    try:  # a column out of range raises in the first take; a negative one only wraps
        certified = _certified_least_sum(f, lo, hi, (guess, guess), squares=squares, shortcut=True)
    except IndexError:
        return None
    if certified is not None and certified[0] is guess:  # the hint itself: rows 0..m-1
        return np.arange(m, dtype=np.intp), guess
    return certified


def _fast_least_sum(
    f: NDArray[np.float64], lo: float, hi: float, *, squares: bool
) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """The common case of ``"sum"`` / ``"sum_squares"`` on float64: heuristic solve, then
    :func:`_certified_least_sum`; None when that cannot decide (the long way then does).

    With more agents than tasks it all runs on the transpose (tasks as rows: every row is
    assigned, as :func:`_certified_least_sum` needs), and the answer is turned back.

    Raises:
        ValueError: No feasible assignment.
    """
    m, n = f.shape
    g = f if m <= n else np.ascontiguousarray(f.T)
    first = _solve(_steep_heuristic(g, lo, hi))
    if first is None:
        raise _infeasible(f.shape)
    certified = _certified_least_sum(g, lo, hi, first, squares=squares)
    if certified is None or m <= n:
        return certified
    agents = certified[1]
    order = agents.argsort()
    return agents[order], order


def least_sum_assignment(
    cost: ArrayLike, *, squares: bool = False
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Least total cost (or least sum of squared costs), exactly: no bottleneck first.

    What :func:`scipy.optimize.linear_sum_assignment` solves (``squares=False``), with the
    same return format and conventions as :func:`minimax_assignment`, but decided exactly for
    every finite float64 and every integer within float64's range, as the ``"sum"`` and
    ``"sum_squares"`` tie-breaks are (the same integer proof and exact fallback, on all the
    finite pairs instead of those up to the bottleneck). Ties may go either way.

    Args:
        cost: ``m × n`` real matrix; ``+inf`` forbids a pair.
        squares: Minimise the sum of squared costs instead of the sum.

    Returns:
        ``(rows, cols)``; two empty integer arrays if ``m == 0`` or ``n == 0``.

    Raises:
        ValueError: As :func:`minimax_assignment` (bad entries, no feasible assignment).

    Example:
        >>> rows, cols = least_sum_assignment([[1.0, 9.0], [2.0, 3.0]])
        >>> cols.tolist()
        [0, 1]
    """
    c, f, lo, hi = prepare_cost(cost)
    if c.size == 0:
        return _empty()
    finite = f < _INF
    if finite.all():
        m, n = c.shape
        k = min(m, n)
        fallback = np.arange(k, dtype=np.intp), np.arange(k, dtype=np.intp)
    else:
        sol = _solve(np.where(finite, 0.0, _INF))  # any assignment of finite pairs
        if sol is None:
            raise _infeasible(c.shape)
        fallback = sol
    # the largest finite entry, exactly (``hi`` is its float rounding for integer input)
    top: Any = hi if c.dtype == np.float64 else max(c[finite].tolist())
    return _least_sum(c, f, top, lo, fallback, squares=squares)


# ---------------------------------------------------------------------------------------------
# The exact "sum" / "sum_squares" tie-break


def _certified_least_sum(
    f: NDArray[np.float64],
    lo: float,
    hi: float,
    first: tuple[NDArray[np.intp], NDArray[np.intp]],
    *,
    squares: bool,
    shortcut: bool = False,
) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """The ``"sum"`` / ``"sum_squares"`` answer in one or two more solves, or None.

    The common case on field distances (float64 input): the heuristic solve ``first`` already
    has the optimal bottleneck ``b``, and its pair ``(i, j)`` at ``b`` is in every assignment
    of cost ``<= b`` (as when no other pair costs exactly ``b``). Then integer solves decide
    the bottleneck *and* the tie-break, instead of a bottleneck proof, a tie-break solve and its
    proof (:func:`_bottleneck`, :func:`_least_sum`).

    The weights: ``Q = rint(w * 2**p)`` on the pairs with cost ``<= b`` (``w`` the costs or
    their squares, ``+inf`` above ``b``), ``|Q| <= 2**(K - 2L - 2)`` (``K`` = ``_Q_BITS``,
    ``L = ceil(log2 N)``), and ``BIG = 2**(K - L - 1)`` added on ``(i, j)``. Every entry stays
    below ``2**(K - L)``, where scipy's solver computes exactly (see :func:`_least_sum`). Any
    two assignments' ``Q`` sums differ by at most ``2 N 2**(K - 2L - 2) = BIG``, by at most
    ``BIG / 2`` when ``Q >= 0`` (squares, or costs ``>= 0``).

    The proof: a candidate ``A`` that holds ``(i, j)`` is solved with 2 added on its pairs
    (``M = Q + BIG + 2 [A]``). If ``A`` stays optimal, (1) every assignment ``B`` of cost
    ``<= b`` holds ``(i, j)``: one without it would cost at most ``Q(B) + 2 (n - 1)``, below
    ``A``'s ``Q(A) + BIG + 2 n``; so ``b`` is optimal (a proof, as the descent's infeasible
    solve is); and (2) every other ``B`` of bottleneck ``b`` has ``Q(B) - Q(A) >= 2 k``,
    ``k = |A \\ B|``, so ``A`` is the unique exact optimum (:func:`_least_sum`'s argument, the
    rounding error of ``Q`` being at most ``1/2`` plus ``eps < 1/4``).

    Two ways to a candidate. The two-solve certificate: ``A`` = the least ``Q + BIG`` if it
    holds ``(i, j)``, then its proof. The shortcut, for at most :data:`_SHORTCUT_PAIRS` pairs
    and ``Q >= 0``: ``first`` itself is the candidate, so one solve decides when the heuristic's
    answer is already the least sum (on field distances: 94 % of 3 × 3 matrices, 42 % of
    8 × 8, 21 % of 11 × 11, hence the limit). If not, that solve's answer ``A'`` is the least
    ``Q + BIG`` but for differences of at most ``2 n``; if it holds ``(i, j)`` it is proved
    without undoing the first ``+2``: ``M' = M + 4 [A']`` keeps ``A'`` optimal only if every
    ``B`` has ``Q(B) - Q(A') >= 4 k - 2 |B ∩ A \\ A'| >= 2 k`` (and ``B`` without ``(i, j)``
    cannot win: ``Q(B) - Q(A') <= BIG / 2 < BIG - 2 n``). If ``A'`` avoids ``(i, j)`` so does
    every least ``Q + BIG`` (an avoiding ``B`` beats every holding one by more than ``2 n``):
    the certificate would fail too. Otherwise (near ties) the two-solve certificate decides.
    Whenever the shortcut proves an answer it is the unique exact optimum, so every decision
    is the one the two-solve certificate and the long way make.

    ``first`` may also be a hint (:func:`_hinted_least_sum`, ``shortcut=True``): any column per
    row, its bottleneck pair taken as ``(i, j)``; the arguments above hold for it as they stand,
    and a guess that is not an assignment is never returned (no solve returns it) or at worst
    makes the first solve infeasible (None).

    Preconditions: ``m <= n`` (every row assigned: an assignment is its columns, ``first[1]``).
    Any doubt (ties at ``b``, a better bottleneck, a failed proof, magnitudes that leave too
    few bits): None.
    """
    m, n = f.shape
    cols = first[1]
    vals = f.take(cols, axis=1).diagonal().tolist()  # f[i, cols[i]]
    b = max(vals)
    i = vals.index(b)  # the first largest
    bound = max(abs(lo), abs(b))
    if bound == 0.0 or not b < _INF:  # +inf: a hint with a forbidden pair
        return None
    bits = (n - 1).bit_length()
    q_exp = _Q_BITS - 2 * bits - 2
    q = _integer_weights(f, lo, hi, b, bound, q_exp, squares=squares)
    if q is None:
        return None
    c_list = cols.tolist()
    j = c_list[i]
    q[i, j] += math.ldexp(1.0, _Q_BITS - bits - 1)
    twos = _scaled_identity(n, 2)
    if (shortcut or m <= _SHORTCUT_PAIRS) and (squares or lo >= 0.0):
        np.add(q, twos.take(cols, axis=0), out=q)
        sol = _solve(q)
        if sol is None:  # a hint that is not an assignment
            return None
        s_cols = sol[1].tolist()
        if s_cols == c_list:
            return first
        if s_cols[i] != j:
            return None  # an assignment of cost <= b avoids (i, j)
        fours = _scaled_identity(n, 4).take(sol[1], axis=0)
        np.add(q, fours, out=q)
        check = linear_sum_assignment(q)  # feasible: sol is
        if check[1].tolist() == s_cols:
            return sol
        q -= fours  # exact (integers below 2**53): Q + BIG again
        q -= twos.take(cols, axis=0)
    sol = _solve(q)
    if sol is None:  # a hint that is not an assignment
        return None
    s_cols = sol[1].tolist()
    if s_cols[i] != j:
        return None  # some assignment avoids the pair
    np.add(q, twos.take(sol[1], axis=0), out=q)
    check = linear_sum_assignment(q)  # feasible: sol is
    if check[1].tolist() == s_cols:
        return sol
    return None


_IDENTITIES: dict[tuple[int, int], NDArray[np.float64]] = {}
_POWERS_OF_TWO: dict[int, NDArray[np.float64]] = {}
_INF_0D: Final = np.array(_INF)  # 0-d arrays: numpy applies them faster than Python floats
_INF_0D.flags.writeable = False


def _power_of_two(p: int) -> NDArray[np.float64]:
    """``2.0**p`` as a read-only 0-d array (cached; ``-1022 <= p <= 1023``)."""
    x = _POWERS_OF_TWO.get(p)
    if x is not None:
        return x
    x = np.array(math.ldexp(1.0, p))
    x.flags.writeable = False
    _POWERS_OF_TWO[p] = x
    return x


def _scaled_identity(n: int, d: int) -> NDArray[np.float64]:
    """``d * eye(n)``, read-only (cached): its rows ``cols`` add ``d`` on ``(i, cols[i])``."""
    eye = _IDENTITIES.get((n, d))
    if eye is not None:
        return eye
    eye = np.eye(n) * float(d)
    eye.flags.writeable = False
    if len(_IDENTITIES) < 256:
        _IDENTITIES[n, d] = eye
    return eye


def _integer_weights(
    f: NDArray[np.float64],
    lo: float,
    hi: float,
    b: float,
    bound: float,
    q_exp: int,
    *,
    squares: bool,
) -> NDArray[np.float64] | None:
    """``rint(w * 2**p)`` with ``|.| <= 2**q_exp`` on the pairs ``f <= b``, +inf above.

    ``w`` is ``f`` or its square, ``bound >= |f|`` on those pairs (> 0). None if the rounding
    error could reach 1/4 beyond the rint's 1/2 or ``q_exp`` leaves too few bits.
    """
    if q_exp < 24:  # too few bits left to separate anything but a clear winner
        return None
    e = math.frexp(bound)[1]
    if not squares:
        p = q_exp - e
        # hi * 2**-900 <= bound implies frexp(hi)[1] + p <= 947 without a second frexp (if
        # the product underflows, hi < 2**-122 and the sum is at most 998).
        if -1022 <= p <= 1023 and (hi * 2.0**-900 <= bound or math.frexp(hi)[1] + p <= 1023):
            # Scaled first, the pairs above b then set to +inf: the same numbers as the other
            # way round (the scaling is exact per entry), in two array operations fewer; no
            # finite entry overflows, as the largest stays below 2**1023. The only error is
            # an underflow (p < 0): eps = _TINY < 1/4.
            q = f * _power_of_two(p)
            np.putmask(q, f > b, _INF_0D)
            return np.rint(q, out=q)
        err = 0.0  # float64 input: scaling by a power of two is exact but for underflow
        q = np.where(f <= b, f, _INF)
        if -1022 <= p <= 1023:
            q *= math.ldexp(1.0, p)
        else:
            np.ldexp(q, p, out=q)
    elif 0 <= e <= 511 and hi < 2.0**511:
        # Every finite |x| < 2**511: no square overflows. bound >= 1/2 (e >= 0): the rounded
        # squares are scaled by at most 2**(q_exp - 1), so RN(x**2) * 2**(q_exp - 1 - 2e)
        # errs within the bound below (2**-53 relative, a subnormal's 2**-1074, the
        # down-scaling's underflow), in one array operation fewer than the scaled square.
        q = np.square(f)
        q *= math.ldexp(1.0, q_exp - 1 - 2 * e)
        np.putmask(q, f > b, _INF)
        return np.rint(q, out=q)
    else:  # scaled to |x| <= 1 first (no overflow: pairs above b are +inf already)
        q = np.where(f <= b, f, _INF)
        if -1022 <= -e <= 1023:
            q *= math.ldexp(1.0, -e)
        else:
            np.ldexp(q, -e, out=q)
        np.square(q, out=q)
        err = 4.0 * 2.0**-53 + 4.0 * _TINY
        p = q_exp - 1  # the largest square is below 1 = 2**0: frexp(1.0)[1] = 1
        if -1022 <= p <= 1023:
            q *= math.ldexp(1.0, p)
        else:
            np.ldexp(q, p, out=q)
    eps = math.ldexp(err, p) + (_TINY if p < 0 else 0.0)
    if not eps < 0.25:
        return None
    return np.rint(q, out=q)


def _least_sum(
    c: Matrix,
    f: NDArray[np.float64],
    b: Any,
    lo: float,
    fallback: tuple[NDArray[np.intp], NDArray[np.intp]],
    *,
    squares: bool,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Least (exact) sum of costs, or of squared costs, among the pairs with cost ``<= b``.

    Step 1, the common case. ``Q = rint(w * 2**p)``, ``w`` the costs (or squares) as floats and
    ``p`` the power of two that brings ``|Q|`` to at most ``2**K``, ``K = 47 - ceil(log2 N)``
    (``N = max(m, n)``). scipy's solver (shortest augmenting paths, ``rectangular_lsap.cpp``)
    only adds, subtracts and compares; its potentials and path lengths are sums of at most
    ``2 N`` reduced costs, so on integers of that size every value it forms is an integer below
    ``2**53`` and it returns an exact optimum ``A`` of ``Q``. If ``Q`` is ``w * 2**p`` exactly
    (integer costs, float64 sums), ``A`` is the exact optimum. Otherwise each ``Q`` differs from
    the exact scaled cost ``X * 2**p`` by at most ``rho = 1/2 + eps`` (``eps`` the float error of
    ``w`` and of the scaling). Then ``Q + D`` on ``A``'s pairs (``D`` an integer above
    ``2 rho``) is solved: if ``A`` is still optimal, every other assignment ``B`` has
    ``sum_B Q - sum_A Q >= k D`` with ``k = |A \\ B| >= 1``, hence
    ``sum_B X - sum_A X >= k (D - 2 rho) > 0``: ``A`` is the unique exact optimum.

    Step 2, ties and near ties (or magnitudes step 1 cannot scale):
    :func:`_exact_among_candidates`.

    ``fallback`` is a feasible assignment within ``c <= b``; ``lo`` the smallest finite entry.
    """
    allowed = c <= b  # exact comparison; +inf and everything above b is dropped
    bound = max(abs(lo), abs(float(b)))  # >= |f| on allowed pairs (rounding is monotone)
    if bound == 0.0:
        return fallback  # every allowed cost is 0: all allowed assignments tie
    inexact = c.dtype != np.float64  # f rounds c
    if squares:
        with np.errstate(over="ignore"):  # only pairs above b (dropped below) can overflow
            w = np.square(np.ldexp(f, -math.frexp(bound)[1]))  # allowed: squares of |x| < 1
        wmax = 1.0
        err = 4.0 * 2.0**-53 + 4.0 * _TINY  # rounding of f, of the scaling and of the square
    else:
        w = f
        wmax = bound
        err = 2.0**-52 * bound if inexact else 0.0
    big = max(c.shape)
    k_exp = _Q_BITS - (big - 1).bit_length()  # 2**k_exp <= 2**53 / (64 N)
    p = k_exp - math.frexp(wmax)[1]  # wmax * 2**p < 2**k_exp
    qlim = 2.0**k_exp
    q = np.where(allowed, w, _INF)
    if -1022 <= p <= 1023:
        q *= math.ldexp(1.0, p)  # exact: a power of two, no overflow, underflow bounded below
    else:
        np.ldexp(q, p, out=q)
    eps = math.ldexp(err, p) + (_TINY if p < 0 else 0.0)  # scaling down can underflow
    # an integer above 2 rho = 1 + 2 eps
    penalty = 2.0 if eps < 0.25 else math.floor(1.0 + 2.0 * eps * (1.0 + 2.0**-40)) + 1.0
    if penalty <= qlim:
        qr = np.rint(q)
        sol = _solve(qr)
        assert sol is not None  # the bottleneck solution is feasible under this mask
        rows, cols = sol
        qr[rows, cols] += penalty
        check = _solve(qr)
        assert check is not None
        if check[1].tolist() == cols.tolist() and (
            c.shape[0] <= c.shape[1] or check[0].tolist() == rows.tolist()
        ):  # rows are 0..m-1 unless m > n
            return rows, cols
        qr[rows, cols] -= penalty
        if eps == 0.0 and np.array_equal(qr, q):
            return rows, cols  # Q is X * 2**p exactly: its optimum is the exact optimum
    return _exact_among_candidates(c, np.where(allowed, w, _INF), allowed, squares=squares)


def _exact_among_candidates(
    c: Matrix, w: NDArray[np.float64], allowed: NDArray[np.bool_], *, squares: bool
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Exact least sum when the integer proof of :func:`_least_sum` failed (ties, near ties).

    The float weights ``w`` (``+inf`` outside ``allowed``) are padded to a square ``N × N``
    (zero columns for idle agents; the wide case is transposed), solved, and given dual
    potentials by Bellman-Ford (:func:`_candidates`). With them, the pairs that can belong to an
    assignment at least as good as the float optimum are few: those whose reduced cost is within
    the float error bound. An exact Hungarian algorithm on Python integers (floats scaled by a
    common power of two, so every cost is an integer; squares squared exactly) then solves each
    connected component of those pairs.
    """
    transposed = c.shape[0] < c.shape[1]
    if transposed:
        c, w, allowed = c.T, w.T, allowed.T
    m, n = c.shape
    wp = np.zeros((m, m))
    wp[:, :n] = w
    finite = np.abs(w[allowed])
    top = float(finite.max()) if finite.size else 0.0
    if top > 2.0**800:  # scale down (by a power of two) so no difference can overflow
        np.ldexp(wp, 800 - math.frexp(top)[1], out=wp)
    sol = _solve(wp)
    assert sol is not None
    perm = sol[1]
    cand = _candidates(wp, perm)
    if cand is None:
        cand = np.zeros((m, m), dtype=bool)
        cand[:, :n] = allowed
        cand[:, n:] = True
    cand[np.arange(m), perm] = True
    perm = _exact_on_components(c, cand, perm, squares=squares)
    rows = np.arange(m, dtype=np.intp)
    keep = perm < n
    r, k = rows[keep], perm[keep].astype(np.intp)
    if transposed:
        order = np.argsort(k)
        return k[order], r[order]
    return r, k


def _candidates(w: NDArray[np.float64], perm: NDArray[np.intp]) -> NDArray[np.bool_] | None:
    """Pairs that may lie in an assignment of ``w`` at least as good as ``perm`` (a superset).

    ``w`` is square with ``+inf`` for forbidden pairs; ``perm[i]`` is row ``i``'s column in a
    (float) optimum. Column potentials ``v`` are shortest distances in the graph with an edge
    ``a -> j`` of weight ``d[a, j] = w[i, j] - w[i, a]`` (``i`` the row on column ``a``), from a
    virtual source joined to every column by a 0 edge; the reduced cost of pair ``(i, j)`` is
    ``r = d[a, j] + v[a] - v[j] >= 0`` as computed, and exactly 0 on ``perm``. For any
    assignment ``B``, ``sum_B X - sum_perm X = sum_B R`` with ``R`` the exact reduced costs
    (``v`` taken as exact numbers), and ``|R - r| <= e`` (the float error of three additions
    plus the entries' own error). A ``B`` at least as good has ``sum_B R <= 0``, so each of its
    pairs has ``r <= N e``. Returns ``None`` when the potentials do not settle within ``N + 1``
    rounds (a float negative cycle) or could overflow: then every allowed pair is a candidate.
    """
    size = w.shape[0]
    finite = w[w < _INF]
    wmax = float(np.abs(finite).max()) if finite.size else 0.0
    if not wmax <= 2.0**900 / (4 * size + 4):
        return None
    row_of = np.empty(size, dtype=np.intp)
    row_of[perm] = np.arange(size)
    d = w[row_of] - w[row_of, np.arange(size)][:, None]
    v = np.zeros(size)
    for _ in range(size + 1):
        buf = v[:, None] + d
        nv = buf.min(axis=0)
        if nv.tolist() == v.tolist():
            break
        v = nv
    else:
        return None
    r = buf - v[None, :]
    vmax = float(-v.min())
    # error of r: 3 roundings of terms <= 2 wmax + 2 vmax, each <= 2**-53 relative, plus the
    # entries' own rounding (squares: 3 * 2**-53 wmax) twice; generous constants
    e = 2.0**-48 * (wmax + vmax) + 2.0**-1060
    return (r <= (size + 1) * e)[perm]  # r's row a is column a's row, row_of[a]


def _exact_value(x: Any) -> tuple[int, int]:
    """``x`` (a Python or numpy int or float) as ``(numerator, denominator)``, exactly."""
    if isinstance(x, float | np.floating):
        return float(x).as_integer_ratio()
    return int(x), 1


def _exact_on_components(
    c: Matrix, cand: NDArray[np.bool_], perm: NDArray[np.intp], *, squares: bool
) -> NDArray[np.intp]:
    """Exact least-sum perfect matching within ``cand`` (square), one component at a time.

    ``cand`` contains the matching ``perm``; columns ``>= c.shape[1]`` are zero-cost padding.
    """
    size, n = cand.shape[0], c.shape[1]
    parent = list(range(2 * size))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    edges = np.argwhere(cand).tolist()
    for i, j in edges:
        a, bb = find(i), find(size + j)
        if a != bb:
            parent[a] = bb
    groups: dict[int, list[tuple[int, int]]] = {}
    for i, j in edges:
        groups.setdefault(find(i), []).append((i, j))
    out = perm.copy()
    for group in groups.values():
        rows = sorted({i for i, _ in group})
        if len(group) == len(rows):
            continue  # only the matching's own pairs: nothing to choose
        cols = sorted({j for _, j in group})
        values = {(i, j): _exact_value(c[i, j]) if j < n else (0, 1) for i, j in group}
        den = max(d for _, d in values.values())  # powers of two: the largest is a multiple
        ri = {i: k for k, i in enumerate(rows)}
        ci = {j: k for k, j in enumerate(cols)}
        table: list[dict[int, int]] = [{} for _ in rows]
        for (i, j), (num, d) in values.items():
            x = num * (den // d)
            table[ri[i]][ci[j]] = x * x if squares else x
        for k, col in enumerate(_hungarian(table)):
            out[rows[k]] = cols[col]
    return out


def _hungarian(cost: list[dict[int, int]]) -> list[int]:
    """Exact minimum-sum perfect matching of a square sparse integer matrix (Python ints).

    ``cost[i]`` maps column -> cost for the allowed pairs of row ``i``; a perfect matching must
    exist. The classic O(k³) Hungarian algorithm with potentials (Kuhn-Munkres, in the
    shortest-augmenting-path form); integers of any size, so nothing is rounded. Returns the
    column of every row.
    """
    k = len(cost)
    u = [0] * (k + 1)
    v = [0] * (k + 1)
    owner = [0] * (k + 1)  # owner[j]: row (1-based) matched to column j; 0 = free
    way = [0] * (k + 1)
    for i in range(1, k + 1):
        owner[0] = i
        j0 = 0
        minv: list[int | None] = [None] * (k + 1)
        used = [False] * (k + 1)
        while True:
            used[j0] = True
            i0 = owner[j0]
            row = cost[i0 - 1]
            ui = u[i0]
            delta: int | None = None
            j1 = 0
            for j in range(1, k + 1):
                if used[j]:
                    continue
                cij = row.get(j - 1)
                if cij is not None:
                    cur = cij - ui - v[j]
                    mj = minv[j]
                    if mj is None or cur < mj:
                        minv[j] = cur
                        way[j] = j0
                mj = minv[j]
                if mj is not None and (delta is None or mj < delta):
                    delta = mj
                    j1 = j
            if delta is None:
                raise AssertionError("no perfect matching among the candidate pairs")
            for j in range(k + 1):
                if used[j]:
                    u[owner[j]] += delta
                    v[j] -= delta
                else:
                    mj = minv[j]
                    if mj is not None:
                        minv[j] = mj - delta
            j0 = j1
            if owner[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            owner[j0] = owner[j1]
            j0 = j1
    result = [0] * k
    for j in range(1, k + 1):
        result[owner[j] - 1] = j - 1
    return result


# ---------------------------------------------------------------------------------------------
# The lexicographic tie-break


def _lexicographic(c: Matrix, t: Any) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Lexicographic bottleneck assignment among the pairs with cost ``<= t`` (exact).

    Costs become integer ranks of their distinct values (compared exactly, whatever the dtype).
    Levels are fixed from the top down in groups of ``L`` levels, ``L`` the largest with
    ``(k+1)**L <= 2**48`` (``k`` = number of pairs): inside a group the level with position
    ``p`` weighs ``(k+1)**p``, lower levels weigh 0 and removed pairs ``+inf``. One pair of a
    level outweighs all ``k`` pairs of the levels below it, so a least-weight assignment
    minimises the count at the group's top level, then at the next, ...; every weight and
    partial sum is an integer below ``2**53`` and thus exact in float64. An optimal dual
    (Bellman-Ford potentials on the residual graph) then keeps only the zero-reduced-cost pairs:
    by complementary slackness the perfect matchings of that equality subgraph are exactly the
    group's optimal assignments. The next group works on those pairs. The matrix is padded to
    square with zero-weight dummy tasks, which are restricted too.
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
