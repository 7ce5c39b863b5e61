"""The assignment methods SSL teams use, side by side with minimax, on one cost matrix.

Every method takes the same ``m × n`` cost matrix (rows = agents, columns = tasks in priority
order, ``+inf`` = forbidden pair) and returns ``(rows, cols)`` in
:func:`assign.minimax_assignment`'s conventions: ``min(m, n)`` pairs, rows ascending, every
task covered when ``m >= n``. So every method covers the same tasks; only who takes which
differs. The methods (:data:`METHODS`):

* ``minimax``: least bottleneck, then least total (the STOx's 2018 ETDP; rolecall's default);
* ``minimax_sum_squares``: least bottleneck, then least sum of squares (UT Austin Villa's
  SCRAM, MMD + MSD²);
* ``minimax_lexicographic``: least cost vector sorted in descending order;
* ``sum``: least total, the linear sum (Hungarian) assignment most SSL teams run;
* ``sum_squares``: least sum of squared costs;
* ``greedy``: tasks in priority order (column order), each taking the nearest free agent
  (lowest row on ties), as priority-ordered play engines do.

All are exact for every finite float64 (the sums are compared as exact rationals, see
:mod:`assign.solver`). ``greedy`` with forbidden pairs takes, for each task in turn, the
nearest free agent that still leaves the later tasks a feasible assignment, so it never fails
where the others succeed; on finite matrices that is the plain greedy rule. Its objective is
the cost vector in priority order, compared lexicographically (first task first).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from .solver import least_sum_assignment, minimax_assignment, validate_cost

__all__ = ["METHODS", "MINIMAX_METHODS", "greedy_assignment", "solve", "validate_method"]

METHODS: Final = (
    "minimax",
    "minimax_sum_squares",
    "minimax_lexicographic",
    "sum",
    "sum_squares",
    "greedy",
)
"""The method names, rolecall's default first."""

MINIMAX_METHODS: Final = METHODS[:3]
"""The methods that minimise the bottleneck first (they share the least bottleneck)."""

Assignment = tuple[NDArray[np.intp], NDArray[np.intp]]

_SOLVERS: Final[dict[str, Callable[[ArrayLike], Assignment]]] = {
    "minimax": lambda c: minimax_assignment(c, tiebreak="sum"),
    "minimax_sum_squares": lambda c: minimax_assignment(c, tiebreak="sum_squares"),
    "minimax_lexicographic": lambda c: minimax_assignment(c, tiebreak="lexicographic"),
    "sum": lambda c: least_sum_assignment(c),
    "sum_squares": lambda c: least_sum_assignment(c, squares=True),
    "greedy": lambda c: greedy_assignment(c),
}


def validate_method(method: object) -> str:
    """Return ``method`` if it is one of :data:`METHODS`, else raise ``ValueError``."""
    if not isinstance(method, str) or method not in _SOLVERS:
        raise ValueError(
            f"unknown method {method!r}; expected one of {', '.join(map(repr, METHODS))}"
        )
    return method


def solve(method: str, cost: ArrayLike) -> Assignment:
    """The assignment ``method`` (one of :data:`METHODS`) makes on ``cost``.

    Raises:
        ValueError: Unknown method, or as :func:`assign.minimax_assignment` (bad entries, no
            feasible assignment).
    """
    return _SOLVERS[validate_method(method)](cost)


def greedy_assignment(cost: ArrayLike) -> Assignment:
    """Tasks in column order, each taking the nearest free agent (lowest row on ties).

    With ``m < n`` the first tasks that can be served take the agents; with forbidden pairs
    a task only takes an agent whose choice leaves the remaining tasks (or agents, when
    ``m < n``) a feasible completion. See the module docstring.

    Raises:
        ValueError: As :func:`assign.minimax_assignment`.
    """
    c = np.asarray(validate_cost(cost), dtype=np.float64)  # greedy only compares: floats do
    m, n = c.shape
    if c.size == 0:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    if not np.isfinite(c).all():
        return _greedy_feasible(c)
    rows: list[int] = []
    cols: list[int] = []
    work = c.copy()
    for j in range(min(m, n)):
        i = int(np.argmin(work[:, j]))  # argmin: the first of equal minima, the lowest row
        rows.append(i)
        cols.append(j)
        work[i, :] = np.inf
    return _sorted(rows, cols)


def _greedy_feasible(c: NDArray[np.float64]) -> Assignment:
    m, n = c.shape
    k = min(m, n)
    finite = np.isfinite(c)
    if _matching_size(finite) < k:
        minimax_assignment(c)  # raises the solver's "no feasible assignment" message
    free_rows = list(range(m))
    rows: list[int] = []
    cols: list[int] = []
    for j in range(n):
        if len(rows) == k:
            break
        order = sorted((i for i in free_rows if finite[i, j]), key=lambda i: (c[i, j], i))
        for i in order:
            rest_rows = [r for r in free_rows if r != i]
            need = k - len(rows) - 1
            if need == 0 or _matching_size(finite[np.ix_(rest_rows, range(j + 1, n))]) >= need:
                rows.append(i)
                cols.append(j)
                free_rows = rest_rows
                break
    return _sorted(rows, cols)


def _matching_size(mask: NDArray[np.bool_]) -> int:
    """Largest number of pairs, no row or column twice, among the ``True`` entries."""
    if mask.size == 0:
        return 0
    weights = np.where(mask, 0.0, 1.0)  # a least-weight assignment uses the most True pairs
    r, k = linear_sum_assignment(weights)
    return int(mask[r, k].sum())


def _sorted(rows: list[int], cols: list[int]) -> Assignment:
    r = np.array(rows, dtype=np.intp)
    k = np.array(cols, dtype=np.intp)
    order = np.argsort(r, kind="stable")
    return r[order], k[order]
