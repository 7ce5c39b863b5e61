"""Tests of assign.minimax_assignment against the exhaustive oracle, plus validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import rolecall.assign.solver as solver
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from rolecall.assign import TIEBREAKS, exhaustive_assignment, minimax_assignment
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching

INF = math.inf


def _objective(cost: np.ndarray, rows: np.ndarray, cols: np.ndarray, tiebreak: str) -> tuple:
    vals = cost[rows, cols]
    if vals.size == 0:
        return (0.0,)
    b = float(vals.max())
    if tiebreak == "sum":
        return b, math.fsum(vals.tolist())
    if tiebreak == "sum_squares":
        return b, math.fsum((vals * vals).tolist())
    if tiebreak == "lexicographic":
        return b, tuple(sorted(vals.tolist(), reverse=True))
    return (b,)


def _check_shape(cost: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> None:
    m, n = cost.shape
    k = min(m, n)
    assert rows.shape == cols.shape == (k,)
    assert rows.dtype.kind == cols.dtype.kind == "i"
    assert np.all(np.diff(rows) > 0), "rows must be strictly ascending"
    assert len(set(cols.tolist())) == k
    assert np.all((rows >= 0) & (rows < m)) and np.all((cols >= 0) & (cols < n))
    if k:
        assert np.all(np.isfinite(cost[rows, cols]))


def _agree(cost: np.ndarray, tiebreak: str, *, integer: bool) -> None:
    """Solver and oracle agree on feasibility and on the objective values."""
    try:
        expected = exhaustive_assignment(cost, tiebreak=tiebreak)
    except ValueError as err:
        assert "no feasible assignment" in str(err)
        with pytest.raises(ValueError, match="no feasible assignment"):
            minimax_assignment(cost, tiebreak=tiebreak)
        return
    got = minimax_assignment(cost, tiebreak=tiebreak)
    _check_shape(cost, *got)
    _check_shape(cost, *expected)
    og, oe = _objective(cost, *got, tiebreak), _objective(cost, *expected, tiebreak)
    assert og[0] == oe[0], (cost, tiebreak, og, oe)
    if tiebreak in ("sum", "sum_squares"):
        if integer:
            assert og[1] == oe[1], (cost, tiebreak, og, oe)
        else:
            assert math.isclose(og[1], oe[1], rel_tol=1e-9, abs_tol=1e-12), (cost, og, oe)
    elif tiebreak == "lexicographic":
        assert og[1] == oe[1], (cost, og, oe)


def _random_instance(rng: np.random.Generator, kind: int) -> tuple[np.ndarray, bool]:
    m, n = (int(x) for x in rng.choice(np.arange(1, 9), size=2, p=_SIZE_P))
    if kind == 0:  # floats
        return rng.random((m, n)) * 10, False
    if kind == 1:  # heavy ties: integers 0..3
        return rng.integers(0, 4, (m, n)).astype(float), True
    if kind == 2:  # field-like distances with duplicate positions (zero costs)
        pts = rng.uniform(-3, 3, (4, 2)).round(1)
        robots = pts[rng.integers(0, 4, m)]
        targets = np.vstack([pts, rng.uniform(-3, 3, (4, 2))])[rng.integers(0, 8, n)]
        return np.linalg.norm(robots[:, None] - targets[None], axis=2), False
    if kind == 3:  # forbidden pairs on heavy ties, often infeasible
        c = rng.integers(0, 4, (m, n)).astype(float)
        c[rng.random((m, n)) < rng.uniform(0.1, 0.6)] = INF
        return c, True
    if kind == 4:  # forbidden pairs on floats
        c = rng.random((m, n))
        c[rng.random((m, n)) < 0.3] = INF
        return c, False
    # negative integers and zeros
    return rng.integers(-3, 3, (m, n)).astype(float), True


# sizes 1..8, weighted towards the cheap ones (the oracle tries up to 8! = 40320 orderings)
_SIZE_P = np.array([1, 2, 3, 3, 3, 2, 1.2, 0.5])
_SIZE_P = _SIZE_P / _SIZE_P.sum()
N_RANDOM = 4000


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_agrees_with_exhaustive_on_random_instances(tiebreak: str) -> None:
    rng = np.random.default_rng(20180 + TIEBREAKS.index(tiebreak))
    shapes = {"tall": 0, "wide": 0, "square": 0, "infeasible": 0}
    for trial in range(N_RANDOM):
        cost, integer = _random_instance(rng, trial % 6)
        m, n = cost.shape
        shapes["tall" if m > n else "wide" if m < n else "square"] += 1
        try:
            exhaustive_assignment(cost, tiebreak="none")
        except ValueError:
            shapes["infeasible"] += 1
        _agree(cost, tiebreak, integer=integer)
    assert min(shapes.values()) >= 50, shapes


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_bisection_and_descent_paths_agree(tiebreak: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Force the bisection fallback (no descent) and a useless heuristic (pure descent)."""
    rng = np.random.default_rng(7)
    for max_descent, plain in ((0, False), (0, True), (50, True)):
        monkeypatch.setattr(solver, "_MAX_DESCENT", max_descent)
        if plain:
            monkeypatch.setattr(solver, "_heuristic", lambda c, lo, hi: c)
        for trial in range(300):
            cost, integer = _random_instance(rng, trial % 6)
            _agree(cost, tiebreak, integer=integer)


@settings(max_examples=250, deadline=None)
@given(
    cost=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=6),
        elements=st.sampled_from([0.0, 1.0, 2.0, 3.0, INF]),
    ),
    tiebreak=st.sampled_from(TIEBREAKS),
)
def test_hypothesis_ties_and_forbidden(cost: np.ndarray, tiebreak: str) -> None:
    _agree(cost, tiebreak, integer=True)


@settings(max_examples=150, deadline=None)
@given(
    cost=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=6),
        elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False),
    ),
    tiebreak=st.sampled_from(TIEBREAKS),
)
def test_hypothesis_floats(cost: np.ndarray, tiebreak: str) -> None:
    _agree(cost, tiebreak, integer=False)


def _bottleneck_by_matching(cost: np.ndarray) -> float:
    """Independent oracle at scale: smallest value t with a covering matching in cost <= t."""
    vals = np.unique(cost[np.isfinite(cost)])
    k = min(cost.shape)
    lo, hi = 0, vals.size - 1
    while lo < hi:
        mid = (lo + hi) // 2
        match = maximum_bipartite_matching(csr_matrix(cost <= vals[mid]), perm_type="column")
        if int((match >= 0).sum()) == k:
            hi = mid
        else:
            lo = mid + 1
    return float(vals[lo])


@pytest.mark.parametrize("shape", [(30, 30), (40, 25), (25, 40), (120, 120)])
def test_large_instances_against_matching_oracle(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(shape[0] * 1000 + shape[1])
    for kind in range(3):
        if kind == 0:
            cost = np.linalg.norm(
                rng.uniform(-6, 6, (shape[0], 1, 2)) - rng.uniform(-6, 6, (1, shape[1], 2)), axis=2
            )
        elif kind == 1:
            cost = rng.integers(0, 20, shape).astype(float)
        else:
            cost = rng.random(shape)
            cost[rng.random(shape) < 0.5] = INF
        t = _bottleneck_by_matching(cost)
        for tiebreak in TIEBREAKS:
            if tiebreak == "lexicographic" and shape[0] > 40:
                continue
            rows, cols = minimax_assignment(cost, tiebreak=tiebreak)
            _check_shape(cost, rows, cols)
            assert cost[rows, cols].max() == t
        rows, cols = minimax_assignment(cost, tiebreak="sum")
        r2, c2 = linear_sum_assignment(np.where(cost <= t, cost, INF))
        assert math.isclose(cost[rows, cols].sum(), cost[r2, c2].sum(), rel_tol=1e-12)


def _dist(robots: list[tuple[float, float]], targets: list[tuple[float, float]]) -> np.ndarray:
    r, t = np.asarray(robots, float), np.asarray(targets, float)
    return np.linalg.norm(r[:, None] - t[None], axis=2)


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_thunderbots_overlap_case(tiebreak: str) -> None:
    # Robot (-1, 1) near target (-1, 0); robot (-3, 1.5) far behind. Sending the near robot to
    # its near target leaves the far one a 4.27 m trip; minimax (and min-sum, 4.74 < 5.27)
    # sends robot (-1, 1) to target (1, 0) (2.24 m) and robot (-3, 1.5) to (-1, 0) (2.5 m).
    cost = _dist([(-1, 1), (-3, 1.5)], [(-1, 0), (1, 0)])
    rows, cols = minimax_assignment(cost, tiebreak=tiebreak)
    pairs = dict(zip(cols.tolist(), rows.tolist(), strict=True))
    assert pairs == {1: 0, 0: 1}, "target (1,0) gets robot (-1,1); target (-1,0) gets (-3,1.5)"
    assert cost[rows, cols].max() == pytest.approx(2.5)


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_robojackets_equal_sums_case(tiebreak: str) -> None:
    # Both candidates total 3·√2: three diagonal steps, or two robots staying put and one
    # robot walking three diagonals. Minimax prefers the three single steps.
    cost = _dist([(1, 1), (2, 2), (3, 3), (4, 4)], [(0, 0), (1, 1), (2, 2)])
    rows, cols = minimax_assignment(cost, tiebreak=tiebreak)
    assert rows.tolist() == [0, 1, 2]  # robots (1,1), (2,2), (3,3) ...
    assert cols.tolist() == [0, 1, 2]  # ... go to targets (0,0), (1,1), (2,2)
    assert cost[rows, cols].max() == pytest.approx(math.sqrt(2))
    r_sum, c_sum = linear_sum_assignment(cost)  # plain min-sum ties and may pick either
    assert cost[r_sum, c_sum].sum() == pytest.approx(3 * math.sqrt(2))


def test_tiebreaks_differ_where_they_should() -> None:
    # Both assignments have bottleneck 5. "sum": 5 + 0 + 4 = 9 < 5 + 3 + 3 = 11 ...
    cost = np.array([[5.0, 9.0, 9.0], [9.0, 0.0, 3.0], [9.0, 3.0, 4.0]])
    assert minimax_assignment(cost, tiebreak="sum")[1].tolist() == [0, 1, 2]
    # ... "lexicographic": (5, 4, 0) > (5, 3, 3) at the second entry.
    assert minimax_assignment(cost, tiebreak="lexicographic")[1].tolist() == [0, 2, 1]
    # squares: 25 + 0 + 16 = 41 < 25 + 9 + 9 = 43
    assert minimax_assignment(cost, tiebreak="sum_squares")[1].tolist() == [0, 1, 2]
    # the bottleneck beats the sum: min-sum would take 1 + 1 + 10 = 12 over 6 + 6 + 6 = 18
    cost = np.array([[1.0, 6.0, 20.0], [20.0, 1.0, 6.0], [6.0, 20.0, 10.0]])
    rows, cols = minimax_assignment(cost)
    assert cost[rows, cols].max() == 6.0


def test_rectangular_conventions() -> None:
    tall = np.array([[4.0, 1.0], [1.0, 4.0], [0.0, 0.0]])  # 3 agents, 2 tasks
    rows, cols = minimax_assignment(tall)
    assert len(rows) == 2 and set(cols.tolist()) == {0, 1}
    assert tall[rows, cols].max() == 1.0
    wide = tall.T  # 2 agents, 3 tasks: every agent gets a task
    rows, cols = minimax_assignment(wide)
    assert rows.tolist() == [0, 1]
    assert wide[rows, cols].max() == 1.0  # agent 0 takes the free task 2, agent 1 task 0


@pytest.mark.parametrize("shape", [(0, 0), (0, 3), (3, 0)])
@pytest.mark.parametrize("fn", [minimax_assignment, exhaustive_assignment])
def test_empty_shapes(shape: tuple[int, int], fn) -> None:  # type: ignore[no-untyped-def]
    for tiebreak in TIEBREAKS:
        rows, cols = fn(np.zeros(shape), tiebreak=tiebreak)
        assert rows.shape == cols.shape == (0,)
        assert rows.dtype.kind == cols.dtype.kind == "i"


@pytest.mark.parametrize("fn", [minimax_assignment, exhaustive_assignment])
def test_return_types_match_scipy(fn) -> None:  # type: ignore[no-untyped-def]
    cost = [[3, 1, 2], [2, 2, 9]]  # plain lists of ints are accepted
    rows, cols = fn(cost)
    r0, c0 = linear_sum_assignment(cost)
    assert isinstance(rows, np.ndarray) and isinstance(cols, np.ndarray)
    assert rows.dtype == r0.dtype and cols.dtype == c0.dtype
    assert rows.tolist() == [0, 1]
    rows, cols = fn(np.array([[True, False], [False, True]]))
    assert sorted(zip(rows.tolist(), cols.tolist(), strict=True)) == [(0, 1), (1, 0)]


@pytest.mark.parametrize("fn", [minimax_assignment, exhaustive_assignment])
@pytest.mark.parametrize(
    ("cost", "message"),
    [
        ([[1.0, math.nan], [0.0, 1.0]], r"NaN \(first at row 0, column 1\)"),
        ([[1.0, 2.0], [-INF, 1.0]], r"-inf \(first at row 1, column 0\)"),
        ([1.0, 2.0], "2-D"),
        (np.zeros((2, 2, 2)), "2-D"),
        (5.0, "2-D"),
        ([["a", "b"]], "real numbers"),
        ([[1 + 1j]], "real numbers"),
        ([[INF, INF], [1.0, INF]], "no feasible assignment"),
        ([[INF, 1.0], [INF, 2.0]], "no feasible assignment"),
        ([[INF]], "no feasible assignment"),
        ([[INF, 1.0, INF], [INF, 2.0, INF]], "every agent"),
        ([[INF, INF], [1.0, INF], [3.0, INF]], "every task"),
    ],
)
def test_validation_errors(fn, cost, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=message):
        fn(cost)


@pytest.mark.parametrize("fn", [minimax_assignment, exhaustive_assignment])
@pytest.mark.parametrize("tiebreak", ["max", "", None, "SUM", 3])
def test_bad_tiebreak(fn, tiebreak) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="unknown tiebreak"):
        fn([[1.0]], tiebreak=tiebreak)
    with pytest.raises(ValueError, match="unknown tiebreak"):
        fn(np.zeros((0, 0)), tiebreak=tiebreak)


def test_tiebreak_is_keyword_only() -> None:
    with pytest.raises(TypeError):
        minimax_assignment([[1.0]], "sum")  # type: ignore[misc]


def test_extreme_magnitudes() -> None:
    for scale in (1e-300, 1e-120, 1e120, 1e300):
        cost = np.array([[1.0, 9.0, 4.0], [2.0, 3.0, 1.0], [7.0, 1.0, 8.0]]) * scale
        for tiebreak in TIEBREAKS:
            _, cols = minimax_assignment(cost, tiebreak=tiebreak)
            assert cols.tolist() == [0, 2, 1], (scale, tiebreak)


def test_input_not_modified() -> None:
    cost = np.array([[1.0, INF], [2.0, 0.0]])
    before = cost.copy()
    for tiebreak in TIEBREAKS:
        minimax_assignment(cost, tiebreak=tiebreak)
    np.testing.assert_array_equal(cost, before)
