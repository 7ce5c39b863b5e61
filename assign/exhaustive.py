"""The ETDP's exhaustive minimax assignment: the test oracle and the benchmark baseline.

As the STOx's 2018 paper describes it: choose ``n`` of the ``m`` agents, try every permutation
of them over the ``n`` tasks (``m!/(m-n)!`` orderings; with ``m < n`` the matrix is transposed),
and keep the best by bottleneck, then by the tie-break. The enumeration is vectorised with numpy
in chunks, which makes it a fast oracle and a fair (strong) baseline; it is still exponential.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .solver import validate_cost, validate_tiebreak

__all__ = ["count_orderings", "exhaustive_assignment"]

_CHUNK = 1 << 16  # orderings evaluated per numpy batch


def count_orderings(m: int, n: int) -> int:
    """Number of orderings the exhaustive method tries for an ``m × n`` matrix."""
    big, small = max(m, n), min(m, n)
    return math.perm(big, small)


@lru_cache(maxsize=32)
def _orderings(m: int, n: int) -> NDArray[np.intp]:
    """All ordered choices of ``n`` of ``m`` agents, shape ``(m!/(m-n)!, n)`` (cached)."""
    flat = np.fromiter(
        itertools.chain.from_iterable(itertools.permutations(range(m), n)),
        dtype=np.intp,
        count=count_orderings(m, n) * n,
    )
    return flat.reshape(-1, n)


def exhaustive_assignment(
    cost: ArrayLike, *, tiebreak: str = "sum"
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Minimax assignment by trying every ordering (exponential: small matrices only).

    Same arguments, return format and validation as :func:`assign.minimax_assignment`.

    Exact, as the oracle of the tests must be: orderings are compared on the integer ranks of
    the matrix's distinct values (exact for any float64 and any integer), and sums and sums of
    squares as Python integers (every value scaled by one common power of two, so nothing is
    rounded, however large or small the costs).

    Raises:
        ValueError: As :func:`assign.minimax_assignment`, including for infeasible matrices.
    """
    tb = validate_tiebreak(tiebreak)
    c = validate_cost(cost)
    if c.size == 0:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    transposed = c.shape[0] < c.shape[1]
    if transposed:
        c = c.T
    m, n = c.shape
    rank, exact, inf_rank = _exact_tables(c, squares=tb == "sum_squares")
    best_key: tuple[Any, ...] | None = None
    best: NDArray[np.intp] | None = None
    task_idx = np.arange(n)
    small = count_orderings(m, n) <= 1 << 20  # cache the orderings of small shapes only
    chunks: Iterable[NDArray[np.intp]] = _chunks(_orderings(m, n)) if small else _lazy_chunks(m, n)
    for agents in chunks:
        ranks = rank[agents, task_idx]  # (k, n): rank of agent agents[r, j]'s cost on task j
        key, idx = _best_in_chunk(ranks, agents, exact, tb, inf_rank)
        if best_key is None or key < best_key:
            best_key, best = key, agents[idx].copy()
    assert best_key is not None and best is not None
    if best_key[0] == inf_rank:
        side = "task" if not transposed else "agent"
        raise ValueError(
            f"no feasible assignment: the forbidden (+inf) pairs of the cost matrix leave no way "
            f"to give every {side} a distinct partner"
        )
    if transposed:
        return task_idx.astype(np.intp), best.astype(np.intp)
    order = np.argsort(best)
    return best[order].astype(np.intp), task_idx[order].astype(np.intp)


def _exact_tables(c: NDArray[Any], *, squares: bool) -> tuple[NDArray[np.int64], NDArray[Any], int]:
    """Integer ranks of ``c``'s entries, their exact values as Python ints, the rank of +inf.

    Finite values become ``numerator * (L // denominator)`` with ``L`` the largest denominator
    (all are powers of two), i.e. the matrix times ``L``: order and sums are kept exactly.
    ``inf_rank`` is one above the largest rank when no entry is +inf.
    """
    vals, inverse = np.unique(c, return_inverse=True)
    items = vals.tolist()
    inf_rank = len(items)
    if items and items[-1] == math.inf:
        inf_rank = len(items) - 1
        items = items[:-1]
    ratios = [(int(x), 1) if isinstance(x, int) else float(x).as_integer_ratio() for x in items]
    den = max((d for _, d in ratios), default=1)
    ints = [num * (den // d) for num, d in ratios]
    table = np.empty(len(ints) + 1, dtype=object)
    table[: len(ints)] = [x * x for x in ints] if squares else ints
    table[len(ints)] = None  # +inf: never summed (such orderings lose on the bottleneck)
    rank = inverse.reshape(c.shape).astype(np.int64)
    return rank, table[: len(ints) + 1], inf_rank


def _chunks(orderings: NDArray[np.intp]) -> list[NDArray[np.intp]]:
    return [orderings[i : i + _CHUNK] for i in range(0, len(orderings), _CHUNK)]


def _lazy_chunks(m: int, n: int) -> Iterator[NDArray[np.intp]]:
    it = itertools.permutations(range(m), n)
    while block := list(itertools.islice(it, _CHUNK)):
        yield np.array(block, dtype=np.intp)


def _best_in_chunk(
    ranks: NDArray[np.int64],
    agents: NDArray[np.intp],
    exact: NDArray[Any],
    tb: str,
    inf_rank: int,
) -> tuple[tuple[Any, ...], int]:
    """Best row of ``ranks`` by (bottleneck, tie-break): its comparison key and its index.

    Keys compare exactly: the bottleneck as a rank, sums as Python ints, the lexicographic
    vector as ranks.
    """
    worst = ranks.max(axis=1)
    b = int(worst.min())
    cand = np.flatnonzero(worst == b)
    if b == inf_rank or tb == "none":
        return (b,), int(cand[0])
    sub = ranks[cand]
    if tb == "lexicographic":
        desc = -np.sort(-sub, axis=1)
        order = np.lexsort(desc.T[::-1])
        i = int(order[0])
        return (b, *desc[i].tolist()), int(cand[i])
    sums = exact[sub].sum(axis=1)
    i = int(np.argmin(sums))
    return (b, sums[i]), int(cand[i])
