"""Tests of assign.minimax_assignment against the exhaustive oracle, plus validation."""

from __future__ import annotations

import math
import sys
from fractions import Fraction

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


def _exact(x: object) -> Fraction:
    """A cost as an exact rational (floats and ints alike; never rounded)."""
    return Fraction(x.item() if isinstance(x, np.generic) else x)  # type: ignore[arg-type]


def _objective(cost: np.ndarray, rows: np.ndarray, cols: np.ndarray, tiebreak: str) -> tuple:
    """The objective as exact rationals: bottleneck, then the tie-break's value."""
    vals = [_exact(x) for x in cost[rows, cols].tolist()]
    if not vals:
        return (Fraction(0),)
    b = max(vals)
    if tiebreak == "sum":
        return b, sum(vals)
    if tiebreak == "sum_squares":
        return b, sum(v * v for v in vals)
    if tiebreak == "lexicographic":
        return b, tuple(sorted(vals, reverse=True))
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
        assert all(x < INF for x in cost[rows, cols].tolist())


def _agree(cost: np.ndarray, tiebreak: str) -> None:
    """Solver and oracle agree on feasibility and, exactly, on the objective values."""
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
    assert og == oe, (cost.tolist(), tiebreak, og, oe)


def _random_instance(rng: np.random.Generator, kind: int) -> np.ndarray:
    m, n = (int(x) for x in rng.choice(np.arange(1, 9), size=2, p=_SIZE_P))
    if kind == 0:  # floats
        return rng.random((m, n)) * 10
    if kind == 1:  # heavy ties: integers 0..3
        return rng.integers(0, 4, (m, n)).astype(float)
    if kind == 2:  # field-like distances with duplicate positions (zero costs)
        pts = rng.uniform(-3, 3, (4, 2)).round(1)
        robots = pts[rng.integers(0, 4, m)]
        targets = np.vstack([pts, rng.uniform(-3, 3, (4, 2))])[rng.integers(0, 8, n)]
        return np.linalg.norm(robots[:, None] - targets[None], axis=2)
    if kind == 3:  # forbidden pairs on heavy ties, often infeasible
        c = rng.integers(0, 4, (m, n)).astype(float)
        c[rng.random((m, n)) < rng.uniform(0.1, 0.6)] = INF
        return c
    if kind == 4:  # forbidden pairs on floats
        c = rng.random((m, n))
        c[rng.random((m, n)) < 0.3] = INF
        return c
    # negative integers and zeros
    return rng.integers(-3, 3, (m, n)).astype(float)


# sizes 1..8, weighted towards the cheap ones (the oracle tries up to 8! = 40320 orderings)
_SIZE_P = np.array([1, 2, 3, 3, 3, 2, 1.2, 0.5])
_SIZE_P = _SIZE_P / _SIZE_P.sum()
N_RANDOM = 4000


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_agrees_with_exhaustive_on_random_instances(tiebreak: str) -> None:
    rng = np.random.default_rng(20180 + TIEBREAKS.index(tiebreak))
    shapes = {"tall": 0, "wide": 0, "square": 0, "infeasible": 0}
    for trial in range(N_RANDOM):
        cost = _random_instance(rng, trial % 6)
        m, n = cost.shape
        shapes["tall" if m > n else "wide" if m < n else "square"] += 1
        try:
            exhaustive_assignment(cost, tiebreak="none")
        except ValueError:
            shapes["infeasible"] += 1
        _agree(cost, tiebreak)
    assert min(shapes.values()) >= 50, shapes


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_bisection_and_descent_paths_agree(tiebreak: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Force the bisection fallback (no descent) and a useless heuristic (pure descent)."""
    rng = np.random.default_rng(7)
    for max_descent, plain in ((0, False), (0, True), (50, True)):
        monkeypatch.setattr(solver, "_MAX_DESCENT", max_descent)
        if plain:
            monkeypatch.setattr(solver, "_heuristic", lambda c, lo, hi: c)
            monkeypatch.setattr(solver, "_steep_heuristic", lambda c, lo, hi: c)
        for trial in range(300):
            cost = _random_instance(rng, trial % 6)
            _agree(cost, tiebreak)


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
    _agree(cost, tiebreak)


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
    _agree(cost, tiebreak)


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


# ---------------------------------------------------------------------------------------------
# Exactness at the extremes: every finite float64, integers beyond 2**53 (issue 8)

FLOAT_POOL = [
    0.0,
    -0.0,
    5e-324,
    1e-323,
    2.2250738585072014e-308,
    1e-300,
    1e-20,
    0.1,
    0.2,
    0.30000000000000004,
    1.0,
    1.0000000000000002,
    2.0,
    3.0,
    2.0**53,
    2.0**53 + 2,
    1e20,
    1e300,
    1e308,
    1.7976931348623157e308,
    -1.0,
    -1e-300,
    -1e308,
    -5e-324,
]
INT64_POOL = [0, 1, 2, 3, 2**53 - 1, 2**53, 2**53 + 1, 2**53 + 2, 2**62 + 1, 2**63 - 1, -(2**63)]
BIG_POOL: list[float | int] = [
    0,
    1,
    2**53 + 1,
    2**64 + 1,
    2**100,
    2**100 + 1,
    10**300,
    10**300 + 1,
    -(10**300),
    int(sys.float_info.max),
    1.5,
    5e-324,
    1e308,
    INF,
]


def _extreme_instance(rng: np.random.Generator, kind: int) -> np.ndarray:
    """Small matrices of extreme magnitudes with heavy ties (kinds 0-3)."""
    m, n = (int(x) for x in rng.integers(1, 7, size=2))
    if kind == 0:  # a few extreme float values: many exact ties, sums far below the ulps
        pool = rng.choice(np.array(FLOAT_POOL), size=int(rng.integers(2, 6)), replace=False)
        c = rng.choice(pool, size=(m, n))
        if rng.random() < 0.3:
            c[rng.random((m, n)) < 0.25] = INF
        return c
    if kind == 1:  # near ties: a few ulps apart, at a random magnitude
        x = float(rng.choice(np.array([5e-324, 1e-310, 1e-300, 1.0, 3.7, 1e200, 1e307])))
        return x + rng.integers(0, 4, (m, n)) * np.spacing(x)
    if kind == 2:  # int64 beyond 2**53 (float64 would round them)
        return np.array(INT64_POOL, dtype=np.int64)[rng.integers(0, len(INT64_POOL), (m, n))]
    # Python ints beyond int64 mixed with floats and +inf: an object array
    pool = rng.choice(len(BIG_POOL), size=int(rng.integers(2, 6)), replace=False)
    c = np.empty((m, n), dtype=object)
    c.ravel()[:] = [BIG_POOL[int(i)] for i in rng.choice(pool, size=m * n)]
    return c


N_EXTREME = 1500


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_exact_on_extreme_magnitudes(tiebreak: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Solver vs the exact oracle, objectives compared as exact rationals."""
    calls = {"exact": 0}
    exact = solver._exact_among_candidates

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls["exact"] += 1
        return exact(*args, **kwargs)

    monkeypatch.setattr(solver, "_exact_among_candidates", spy)
    rng = np.random.default_rng(8 + TIEBREAKS.index(tiebreak))
    for trial in range(N_EXTREME):
        _agree(_extreme_instance(rng, trial % 4), tiebreak)
    if tiebreak in ("sum", "sum_squares"):
        assert calls["exact"] >= 20, "the exact fallback must be exercised"


@pytest.mark.parametrize("tiebreak", ["sum", "sum_squares"])
@pytest.mark.parametrize("path", ["candidates", "all pairs"])
def test_exact_fallback_alone_agrees(
    tiebreak: str, path: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The exact fallback on its own (no integer proof), with and without the candidate cut."""
    monkeypatch.setattr(solver, "_Q_BITS", 0)  # step 1 never applies
    if path == "all pairs":
        monkeypatch.setattr(solver, "_candidates", lambda w, perm: None)
    rng = np.random.default_rng(88)
    for trial in range(300):
        kind = trial % 6
        cost = _extreme_instance(rng, kind) if kind < 4 else _random_instance(rng, kind)
        _agree(cost, tiebreak)


@settings(max_examples=300, deadline=None)
@given(
    cost=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=5),
        elements=st.one_of(
            st.floats(allow_nan=False, allow_infinity=False),
            st.sampled_from([0.0, 5e-324, 1.0, 1e308, INF]),
        ),
    ),
    tiebreak=st.sampled_from(TIEBREAKS),
)
def test_hypothesis_any_finite_float(cost: np.ndarray, tiebreak: str) -> None:
    _agree(cost, tiebreak)


def test_issue_examples_are_exact() -> None:
    cost = [[1e300, 2, 1e308, 2, 5e-324, 5e-324], [5e-324, 1, 1e308, 0, 1e300, 1]]
    rows, cols = minimax_assignment(cost)
    assert [cost[i][j] for i, j in zip(rows, cols, strict=True)] in ([5e-324, 0], [0, 5e-324])
    for big in ([[2**53 + 1, 2**53], [2**53, 2**53 + 1]],):
        for fn in (minimax_assignment, exhaustive_assignment):
            for arr in (big, np.array(big), np.array(big, dtype=np.uint64)):
                rows, cols = fn(arr)
                assert cols.tolist() == [1, 0], (fn, arr)  # bottleneck 2**53, not 2**53 + 1


def test_integers_keep_their_exact_type() -> None:
    assert solver.validate_cost([[2**53, 1]]).dtype == np.float64  # exact in float64
    assert solver.validate_cost(np.array([[2**53 + 1, 1]])).dtype == np.int64
    # numpy would make this float64 (2**63 does not fit int64, -1 not uint64) and round it
    mixed = solver.validate_cost([[2**63 + 1, -1], [2**63, 0]])
    assert mixed.dtype == object and mixed[0, 0] == 2**63 + 1
    _, cols = minimax_assignment([[2**63 + 1, -1], [2**63, 0]])
    assert cols.tolist() == [1, 0]  # 2**63 + 1 is the worse of the two, exactly
    assert solver.validate_cost([[1.5, 2**70, INF]]).dtype == object


@pytest.mark.parametrize(
    ("cost", "message"),
    [
        ([[10**309, 1]], "beyond float64's range"),
        ([[1, -(2**1024)]], "beyond float64's range"),
        (np.array([[1.0, 2.0]], dtype=np.longdouble), "longdouble|float128"),
        (np.array([[2**70, math.nan]], dtype=object), r"NaN \(first at row 0, column 1\)"),
        (np.array([[2**70], [-INF]], dtype=object), r"-inf \(first at row 1, column 0\)"),
        (np.array([[2**70, "x"]], dtype=object), "real numbers"),
        (np.array([[Fraction(1, 3)]], dtype=object), "real numbers"),
    ],
)
def test_refused_inputs(cost: object, message: str) -> None:
    for fn in (minimax_assignment, exhaustive_assignment):
        with pytest.raises(ValueError, match=message):
            fn(cost)
