"""Every assignment method of assign.methods against brute force over all orderings."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from rolecall.assign import Hysteresis
from rolecall.assign.methods import METHODS, greedy_assignment, solve, validate_method

INF = math.inf


def _orderings(m: int, n: int) -> list[list[tuple[int, int]]]:
    """Every assignment of min(m, n) pairs covering the smaller side, as (row, col) lists."""
    if m >= n:
        return [[(p[j], j) for j in range(n)] for p in itertools.permutations(range(m), n)]
    return [sorted((i, p[i]) for i in range(m)) for p in itertools.permutations(range(n), m)]


def _key(method: str, cost: np.ndarray, pairs: list[tuple[int, int]]) -> tuple[Any, ...]:
    """The method's objective of an assignment, exactly (smaller is better)."""
    vals = [Fraction(float(cost[i, j])) for i, j in pairs]
    b = max(vals, default=Fraction(0))
    if method == "minimax":
        return b, sum(vals)
    if method == "minimax_sum_squares":
        return b, sum(v * v for v in vals)
    if method == "minimax_lexicographic":
        return b, tuple(sorted(vals, reverse=True))
    if method == "sum":
        return (sum(vals),)
    if method == "sum_squares":
        return (sum(v * v for v in vals),)
    # greedy: task by task in priority (column) order, the nearest agent, the lowest row on
    # equal costs; a task left without an agent (fewer agents than tasks) comes last
    assert method == "greedy"
    by_col = {j: (0, Fraction(float(cost[i, j])), i) for i, j in pairs}
    return tuple(by_col.get(j, (1, 0, 0)) for j in range(cost.shape[1]))


def _brute(method: str, cost: np.ndarray) -> tuple[Any, ...] | None:
    m, n = cost.shape
    keys = [
        _key(method, cost, pairs)
        for pairs in _orderings(m, n)
        if all(cost[i, j] < INF for i, j in pairs)
    ]
    return min(keys) if keys else None


def _instance(rng: np.random.Generator, kind: int) -> np.ndarray:
    m, n = (int(x) for x in rng.integers(1, 7, 2))
    if kind == 0:  # floats
        return rng.random((m, n)) * 10
    if kind == 1:  # exact ties everywhere
        return rng.integers(0, 3, (m, n)).astype(float)
    if kind == 2:  # forbidden pairs on ties (sometimes infeasible)
        c = rng.integers(0, 4, (m, n)).astype(float)
        c[rng.random((m, n)) < 0.35] = INF
        return c
    if kind == 3:  # forbidden pairs on floats
        c = rng.random((m, n))
        c[rng.random((m, n)) < 0.3] = INF
        return c
    # field-like distances with robots on the same spots (equal rows)
    pts = rng.uniform(-3, 3, (3, 2)).round(1)
    robots = pts[rng.integers(0, 3, m)]
    targets = rng.uniform(-3, 3, (n, 2)).round(1)
    return np.linalg.norm(robots[:, None] - targets[None], axis=2)


def _check_pairs(cost: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> None:
    m, n = cost.shape
    assert len(rows) == len(cols) == min(m, n)
    assert len(set(rows.tolist())) == len(rows), "an agent used twice"
    assert len(set(cols.tolist())) == len(cols), "a task used twice"
    assert list(rows) == sorted(rows)
    assert all(cost[i, j] < INF for i, j in zip(rows, cols, strict=True))


@pytest.mark.parametrize("method", METHODS)
def test_every_method_agrees_with_brute_force(method: str) -> None:
    rng = np.random.default_rng(18)
    checked = infeasible = 0
    for k in range(300):
        cost = _instance(rng, k % 5)
        best = _brute(method, cost)
        if best is None:
            with pytest.raises(ValueError, match="no feasible assignment"):
                solve(method, cost)
            infeasible += 1
            continue
        rows, cols = solve(method, cost)
        _check_pairs(cost, rows, cols)
        got = _key(method, cost, list(zip(rows.tolist(), cols.tolist(), strict=True)))
        assert got == best, (method, cost.tolist(), got, best)
        checked += 1
    assert checked > 190 and infeasible > 5  # both outcomes were exercised


def test_greedy_is_priority_order_not_optimal() -> None:
    # task 0 (first priority) takes robot 0, its nearest; task 1 is left the far robot
    cost = np.array([[1.0, 2.0], [1.5, 9.0]])
    rows, cols = greedy_assignment(cost)
    assert dict(zip(rows.tolist(), cols.tolist(), strict=True)) == {0: 0, 1: 1}
    rows, cols = solve("minimax", cost)
    assert dict(zip(rows.tolist(), cols.tolist(), strict=True)) == {0: 1, 1: 0}


def test_greedy_avoids_a_dead_end_with_forbidden_pairs() -> None:
    # the nearest robot for task 0 is the only one allowed on task 1
    cost = np.array([[0.0, 5.0], [1.0, INF]])
    rows, cols = greedy_assignment(cost)
    assert dict(zip(rows.tolist(), cols.tolist(), strict=True)) == {0: 1, 1: 0}


def test_fewer_agents_than_tasks_greedy_serves_the_first_tasks() -> None:
    cost = np.array([[3.0, 1.0, 0.5]])
    assert greedy_assignment(cost)[1].tolist() == [0]
    assert solve("sum", cost)[1].tolist() == [2]


def test_unknown_method_is_refused_with_the_names() -> None:
    with pytest.raises(ValueError, match=r"unknown method 'hungarian'.*'minimax'"):
        validate_method("hungarian")
    with pytest.raises(ValueError, match="unknown method"):
        Hysteresis(method="fastest")


def test_bad_costs_are_refused_by_every_method() -> None:
    for method in METHODS:
        with pytest.raises(ValueError, match="NaN"):
            solve(method, [[1.0, math.nan]])
        assert solve(method, np.zeros((0, 3)))[0].size == 0


def test_hysteresis_with_a_method_holds_and_switches_by_the_margin() -> None:
    h = Hysteresis(margin=0.5, method="greedy")
    first = h.update(["a", "b"], ["x", "y"], [[1.0, 2.0], [2.0, 1.0]])
    assert first.assignment == {"a": "x", "b": "y"}
    # greedy now wants b on x (1.0 < 1.2): worse for nobody by more than the margin: held
    step = h.update(["a", "b"], ["x", "y"], [[1.2, 1.3], [1.0, 1.3]])
    assert step.held and step.assignment == {"a": "x", "b": "y"}
    # far beyond the margin: switched
    step = h.update(["a", "b"], ["x", "y"], [[5.0, 1.0], [1.0, 5.0]])
    assert step.switched and step.assignment == {"a": "y", "b": "x"}


def test_a_given_optimum_is_not_solved_again() -> None:
    h = Hysteresis(method="sum")
    step = h.update(["a", "b"], ["x", "y"], [[1.0, 2.0], [2.0, 1.0]], optimum=([0, 1], [1, 0]))
    assert step.optimal == {"a": "y", "b": "x"}  # what the caller vouched for
