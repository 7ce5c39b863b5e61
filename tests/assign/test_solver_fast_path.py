"""The solver's fast paths never change a decision (issue 22: faster, every frame the same).

The certified common case (steep heuristic, one-solve shortcut, tall matrices on their
transpose) must return exactly what the slower ways return, for every input layout, and
agree with the exhaustive oracle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import rolecall.assign.solver as solver
from rolecall.assign import exhaustive_assignment, minimax_assignment

from tests.assign.test_assign import _agree, _random_instance

INF = math.inf


def _field(rng: np.random.Generator, m: int, n: int) -> np.ndarray:
    robots = rng.uniform(-6, 6, (m, 2))
    targets = rng.uniform(-6, 6, (n, 2))
    return np.sqrt(((robots[:, None] - targets[None]) ** 2).sum(axis=2))


def _instances(seed: int, count: int) -> list[np.ndarray]:
    """Field distances (rounded ones tie), forbidden pairs, and the oracle's random kinds."""
    rng = np.random.default_rng(seed)
    out = []
    for trial in range(count):
        kind = trial % 4
        if kind == 3:
            out.append(_random_instance(rng, trial % 6))
            continue
        m, n = (int(x) for x in rng.integers(1, 9, 2))
        c = _field(rng, m, n)
        if kind == 1:
            c = c.round(0)  # many exact ties
        if kind == 2:
            c[rng.random((m, n)) < 0.2] = INF
        out.append(c)
    return out


def _solve_all(costs: list[np.ndarray], tiebreak: str) -> list[object]:
    results: list[object] = []
    for c in costs:
        try:
            rows, cols = minimax_assignment(c, tiebreak=tiebreak)
        except ValueError as err:
            results.append(str(err))
        else:
            results.append((rows.tolist(), cols.tolist()))
    return results


@pytest.mark.parametrize("tiebreak", ["sum", "sum_squares"])
def test_non_contiguous_inputs_decide_as_their_copies(tiebreak: str) -> None:
    costs = _instances(1, 400)
    expected = _solve_all(costs, tiebreak)
    for layout in (np.asfortranarray, lambda c: np.repeat(c, 2, axis=1)[:, ::2]):
        assert _solve_all([layout(c) for c in costs], tiebreak) == expected
    for c in costs[::7]:
        _agree(np.asfortranarray(c), tiebreak)


@pytest.mark.parametrize("tiebreak", ["sum", "sum_squares"])
def test_shortcut_and_heuristic_change_no_decision(
    tiebreak: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    costs = _instances(2, 600)
    fast = _solve_all(costs, tiebreak)
    monkeypatch.setattr(solver, "_SHORTCUT_PAIRS", 0)  # never try the heuristic's answer
    assert _solve_all(costs, tiebreak) == fast
    monkeypatch.setattr(solver, "_steep_heuristic", solver._heuristic)  # x**32 instead
    assert _solve_all(costs, tiebreak) == fast
    monkeypatch.setattr(solver, "_fast_least_sum", lambda f, lo, hi, squares: None)
    assert _solve_all(costs, tiebreak) == fast  # the long way alone


@pytest.mark.parametrize("layout", [np.ascontiguousarray, np.asfortranarray])
def test_a_heuristic_that_guesses_wrong_is_never_certified(
    layout: object, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Any feasible assignment as the first guess (its bottleneck mostly not optimal)."""

    def anything(c: np.ndarray, lo: float, hi: float) -> np.ndarray:
        return np.where(c < INF, 0.0, INF)

    costs = _instances(4, 400)
    expected = _solve_all(costs, "sum")
    monkeypatch.setattr(solver, "_steep_heuristic", anything)
    assert _solve_all([layout(c) for c in costs], "sum") == expected  # type: ignore[operator]


def test_shortcut_decides_small_field_matrices_in_two_solves(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    calls = {"n": 0}
    solve = solver.linear_sum_assignment

    def counting(w: np.ndarray) -> object:
        calls["n"] += 1
        return solve(w)

    monkeypatch.setattr(solver, "linear_sum_assignment", counting)
    rng = np.random.default_rng(3)
    two = 0
    for _ in range(100):
        c = _field(rng, 3, 3)
        calls["n"] = 0
        got = minimax_assignment(c)
        expected = exhaustive_assignment(c)
        assert sorted(c[got].tolist()) == sorted(c[expected].tolist())
        two += calls["n"] == 2
    assert two >= 80  # the heuristic's answer is proved by one integer solve


@pytest.mark.parametrize("tiebreak", ["sum", "sum_squares"])
def test_a_hint_never_changes_the_answer(tiebreak: str) -> None:
    """The answer itself, a near miss, another assignment, garbage: the same decisions."""
    rng = np.random.default_rng(5)
    for c in _instances(6, 500):
        m, n = c.shape
        try:
            prepared = solver.prepare_cost(c)
            rows, cols = solver.minimax_prepared(prepared, tiebreak=tiebreak)
        except ValueError:
            continue
        expected = (rows.tolist(), cols.tolist())
        swapped = cols.tolist()
        if len(swapped) >= 2:
            swapped[0], swapped[1] = swapped[1], swapped[0]
        hints = [
            (rows.tolist(), cols.tolist()),
            (range(m), swapped),
            (range(m), rng.permutation(max(m, n))[:m].tolist()),
            (range(m), [0] * m),  # not an assignment
            ([0], [n]),  # out of range
        ]
        for hint in hints:
            got = solver.minimax_prepared(prepared, tiebreak=tiebreak, hint=hint)
            assert (got[0].tolist(), got[1].tolist()) == expected, (c.tolist(), hint)


def test_a_right_hint_is_proved_by_one_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = {"n": 0}
    solve = solver.linear_sum_assignment

    def counting(w: np.ndarray) -> object:
        calls["n"] += 1
        return solve(w)

    rng = np.random.default_rng(7)
    costs = [_field(rng, 10, 10) for _ in range(50)]
    answers = [minimax_assignment(c) for c in costs]
    monkeypatch.setattr(solver, "linear_sum_assignment", counting)
    for c, (rows, cols) in zip(costs, answers, strict=True):
        calls["n"] = 0
        got = solver.minimax_prepared(solver.prepare_cost(c), hint=(rows, cols))
        assert got[1].tolist() == cols.tolist()
        assert calls["n"] == 1
