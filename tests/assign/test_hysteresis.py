"""Tests of assign.Hysteresis: the documented switching rule, case by case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rolecall.assign import Hysteresis, HysteresisStep, minimax_assignment

INF = math.inf
R = ["r1", "r2"]
T = ["a", "b"]


def _swap_cost(gain: float) -> np.ndarray:
    """Held pairing r1-a, r2-b costs (2 + gain) each; the swap costs 2 each.

    The optimum improves both bottleneck and total: by ``gain`` and ``2 * gain``.
    """
    return np.array([[2.0 + gain, 2.0], [2.0, 2.0 + gain]])


def _start(h: Hysteresis) -> HysteresisStep:
    step = h.update(R, T, [[1.0, 5.0], [5.0, 1.0]])
    assert step.assignment == {"r1": "a", "r2": "b"}
    return step


def test_first_frame_takes_the_optimum_and_refills_everyone() -> None:
    h = Hysteresis(margin=1.0)
    step = _start(h)
    assert step.optimal == step.assignment
    assert (step.bottleneck, step.total) == (1.0, 2.0)
    assert (step.optimal_bottleneck, step.optimal_total) == (1.0, 2.0)
    assert not step.switched and not step.held
    assert step.refilled == ("r1", "r2")
    assert h.current == {"r1": "a", "r2": "b"}


@pytest.mark.parametrize("margin", [0.1, 0.5, 2.0])
def test_margin_boundary(margin: float) -> None:
    # improvement of the bottleneck = gain; of the total = 2 * gain
    below = margin / 2 * 0.99  # both improvements below the margin: hold
    for gain, expect_switch in ((below, False), (margin / 2, False), (margin * 1.01, True)):
        h = Hysteresis(margin=margin)
        _start(h)
        step = h.update(R, T, _swap_cost(gain))
        assert step.switched is expect_switch, (margin, gain)
        assert step.held is not expect_switch
        assert step.optimal == {"r1": "b", "r2": "a"}
        if expect_switch:
            assert step.assignment == step.optimal
        else:
            assert step.assignment == {"r1": "a", "r2": "b"}
            assert step.bottleneck == pytest.approx(2.0 + gain)
        assert step.refilled == ()


def test_exact_margin_holds_and_just_above_switches() -> None:
    # total improves by exactly the margin (bottleneck by less): strict inequality holds
    cost_hold = np.array([[3.0, 2.5], [2.0, 2.5]])  # held a/b: (2.5, 5.5); swap: (2.5, 4.5)
    h = Hysteresis(margin=1.0)
    h.update(R, T, [[0.0, 9.0], [9.0, 0.0]])
    step = h.update(R, T, cost_hold)
    assert (step.bottleneck, step.total, step.optimal_total) == (3.0, 5.5, 4.5)
    assert step.held and not step.switched
    step = h.update(R, T, [[3.0, 2.5], [1.999, 2.5]])  # improvement 1.001 > 1.0
    assert step.switched and step.assignment == {"r1": "b", "r2": "a"}


def test_bottleneck_clause_alone_switches() -> None:
    # totals equal, bottleneck improves by 1.5 > margin 1.0
    h = Hysteresis(margin=1.0)
    h.update(R, T, [[0.0, 9.0], [9.0, 0.0]])
    step = h.update(R, T, [[3.5, 2.0], [0.0, 1.5]])  # held: (3.5, 5.0); optimum: (2.0, 2.0)
    assert step.switched
    h = Hysteresis(margin=1.0)
    h.update(R, T, [[0.0, 9.0], [9.0, 0.0]])
    step = h.update(R, T, [[3.5, 3.0], [1.5, 1.0]])  # held: (3.5, 4.5) optimum: (3.0, 4.5)
    assert step.held and step.total == step.optimal_total


def test_total_clause_unsticks_non_bottleneck_robots() -> None:
    # r3 is the bottleneck (10) in both; r1/r2 are swapped badly, costing 3 in total
    agents, tasks = ["r1", "r2", "r3"], ["a", "b", "c"]
    h = Hysteresis(margin=1.0)
    h.update(agents, tasks, [[5.0, 0.0, 99], [0.0, 5.0, 99], [99, 99, 10.0]])
    assert h.current == {"r1": "b", "r2": "a", "r3": "c"}
    step = h.update(agents, tasks, [[0.0, 1.5, 99], [1.5, 0.0, 99], [99, 99, 10.0]])
    assert step.bottleneck == step.optimal_bottleneck == 10.0
    assert step.switched and step.assignment == {"r1": "a", "r2": "b", "r3": "c"}


@pytest.mark.parametrize("margin", [0.0, 0.3])
def test_equal_score_flips_of_the_optimum_never_switch(margin: float) -> None:
    h = Hysteresis(margin=margin)
    tie = np.array([[1.0, 1.0], [1.0, 1.0]])
    first = h.update(R, T, tie)
    for _ in range(5):
        # the optimum may name either pairing: the held one must stay
        for cost in (tie, tie[:, ::-1], tie.T):
            step = h.update(R, T, cost)
            assert step.assignment == first.assignment
            assert not step.switched
            assert step.bottleneck == step.optimal_bottleneck
    # two pairings with the same multiset of costs in different orders: fsum scores them
    # identically, so even margin 0 holds
    h = Hysteresis(margin=0.0)
    agents, tasks = ["x", "y", "z"], ["a", "b", "c"]
    h.update(agents, tasks, [[0.0, 9, 9], [9, 0.0, 9], [9, 9, 0.0]])
    diagonal = {"x": "a", "y": "b", "z": "c"}
    tie3 = np.array([[0.1, 0.3, 9], [9, 0.2, 0.1], [0.2, 9, 0.3]])  # vs x-b, y-c, z-a
    for cost in (tie3, tie3[::-1, ::-1]):
        perm = [2, 1, 0] if cost is not tie3 else [0, 1, 2]
        step = h.update([agents[i] for i in perm], [tasks[i] for i in perm], cost)
        assert step.assignment == diagonal and not step.switched
        assert (step.bottleneck, step.total) == (step.optimal_bottleneck, step.optimal_total)


def test_flicker_visible_when_disabled() -> None:
    h = Hysteresis(margin=10.0, enabled=False)
    _start(h)
    step = h.update(R, T, _swap_cost(0.01))
    assert step.switched and not step.held
    assert step.assignment == step.optimal == {"r1": "b", "r2": "a"}
    h.enabled = True
    step = h.update(R, T, [[2.0, 2.01], [2.01, 2.0]])
    assert step.held and step.assignment == {"r1": "b", "r2": "a"}


def test_task_vanishes_and_appears_refilled_at_once() -> None:
    h = Hysteresis(margin=100.0)
    h.update(["r1", "r2", "r3"], ["a", "b", "c"], np.diag([1.0, 1.0, 1.0]) + 5 - 5 * np.eye(3))
    assert h.current == {"r1": "a", "r2": "b", "r3": "c"}
    # task b vanishes, task d appears: r2 is re-filled despite the huge margin
    step = h.update(["r1", "r2", "r3"], ["a", "c", "d"], [[1, 5, 5], [5, 5, 1], [5, 1, 5]])
    assert step.assignment == {"r1": "a", "r2": "d", "r3": "c"}
    assert step.refilled == ("r2",)
    assert not step.switched and not step.held


def test_tasks_reordered_keep_pairs() -> None:
    h = Hysteresis(margin=0.5)
    h.update(R, T, [[1.0, 5.0], [5.0, 1.0]])
    step = h.update(R, ["b", "a"], [[5.0, 1.0], [1.0, 5.0]])
    assert step.assignment == {"r1": "a", "r2": "b"}
    step = h.update(["r2", "r1"], ["b", "a"], [[1.2, 1.0], [1.0, 1.2]])  # swap gains only 0.2
    assert step.assignment == {"r1": "a", "r2": "b"} and step.held


def test_robot_leaves_and_joins() -> None:
    h = Hysteresis(margin=100.0)
    h.update(["r1", "r2", "r3"], ["a", "b"], [[1.0, 9.0], [9.0, 1.0], [2.0, 2.0]])
    assert h.current == {"r1": "a", "r2": "b"}
    # r1 leaves: r3 (idle) takes its task at once
    step = h.update(["r2", "r3"], ["a", "b"], [[9.0, 1.0], [2.0, 2.0]])
    assert step.assignment == {"r2": "b", "r3": "a"} and step.refilled == ("r3",)
    # r1 joins again, closer: the margin keeps r3 (a join is not a vanished pair)
    step = h.update(["r1", "r2", "r3"], ["a", "b"], [[1.0, 9.0], [9.0, 1.0], [2.0, 2.0]])
    assert step.assignment == {"r2": "b", "r3": "a"} and step.held and step.refilled == ()
    # with a small margin the optimum wins
    h.margin = 0.5
    step = h.update(["r1", "r2", "r3"], ["a", "b"], [[1.0, 9.0], [9.0, 1.0], [2.0, 2.0]])
    assert step.switched and step.assignment == {"r1": "a", "r2": "b"}


def test_fewer_robots_than_tasks() -> None:
    h = Hysteresis(margin=100.0)
    step = h.update(["r1"], ["a", "b", "c"], [[3.0, 1.0, 2.0]])
    assert step.assignment == {"r1": "b"}
    step = h.update(["r1", "r2"], ["a", "b", "c"], [[0.0, 1.0, 2.0], [0.5, 0.5, 0.5]])
    assert step.assignment["r1"] == "b" and step.refilled == ("r2",)
    assert step.assignment["r2"] in ("a", "c")
    # the held task becomes forbidden: refilled at once
    step = h.update(["r1", "r2"], ["a", "b", "c"], [[0.0, INF, 2.0], [0.5, 0.5, 0.5]])
    assert "r1" in step.refilled and step.assignment["r1"] != "b"


def test_infeasible_held_candidate_switches() -> None:
    h = Hysteresis(margin=100.0)
    h.update(R, T, [[1.0, 2.0], [2.0, 1.0]])
    assert h.current == {"r1": "a", "r2": "b"}
    # r1-a still valid but then r2 can only take a: the held candidate is infeasible
    step = h.update(R, T, [[1.0, 2.0], [3.0, INF]])
    assert step.assignment == {"r1": "b", "r2": "a"}
    assert step.switched and not step.held


def test_infeasible_frame_raises_and_keeps_state() -> None:
    h = Hysteresis()
    h.update(R, T, [[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="no feasible assignment"):
        h.update(R, T, [[INF, INF], [1.0, 2.0]])
    assert h.current == {"r1": "a", "r2": "b"}


def test_empty_frames_and_reset() -> None:
    h = Hysteresis()
    step = h.update([], ["a"], np.zeros((0, 1)))
    assert step.assignment == {} and step.total == 0.0
    step = h.update(["r1"], [], [])
    assert step.assignment == {}
    h.update(R, T, [[1.0, 2.0], [2.0, 1.0]])
    h.reset()
    assert h.current == {}
    h.margin = 100.0
    step = h.update(R, T, [[2.0, 1.0], [1.0, 2.0]])
    assert step.assignment == {"r1": "b", "r2": "a"} and not step.held


def test_validation() -> None:
    for bad in (-0.1, math.nan, math.inf, "x"):
        with pytest.raises(ValueError, match="margin"):
            Hysteresis(margin=bad)  # type: ignore[arg-type]
    h = Hysteresis()
    with pytest.raises(ValueError, match="margin"):
        h.margin = -1.0
    with pytest.raises(ValueError, match="unknown tiebreak"):
        Hysteresis(tiebreak="max")
    with pytest.raises(ValueError, match="duplicate agent"):
        h.update(["r", "r"], T, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="duplicate task"):
        h.update(R, ["a", "a"], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="shape"):
        h.update(R, T, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="NaN"):
        h.update(R, T, [[math.nan, 1.0], [1.0, 1.0]])


@pytest.mark.parametrize("tiebreak", ["sum", "sum_squares", "lexicographic", "none"])
def test_random_walk_invariants(tiebreak: str) -> None:
    """Over a noisy sequence: the executed assignment is always feasible and complete, the
    optimal fields match minimax_assignment, and switches only happen when the rule says."""
    rng = np.random.default_rng(3)
    h = Hysteresis(margin=0.3, tiebreak=tiebreak)
    robots = rng.uniform(-4, 4, (6, 2))
    for frame in range(150):
        robots += rng.normal(0, 0.05, robots.shape)
        k = 4 + frame % 4  # tasks appear and vanish
        targets = np.array([[np.cos(j + frame / 30), np.sin(j)] for j in range(k)]) * 3
        cost = np.linalg.norm(robots[:, None] - targets[None], axis=2)
        agents = [f"r{i}" for i in range(6)]
        tasks = [f"t{j}" for j in range(k)]
        before = h.current
        step = h.update(agents, tasks, cost)
        assert len(step.assignment) == min(6, k)
        assert len(set(step.assignment.values())) == len(step.assignment)
        rows, cols = minimax_assignment(cost, tiebreak=tiebreak)
        assert step.optimal == {agents[i]: tasks[j] for i, j in zip(rows, cols, strict=True)}
        assert step.bottleneck >= step.optimal_bottleneck
        if step.held:
            assert step.bottleneck - step.optimal_bottleneck <= 0.3
            assert step.total - step.optimal_total <= 0.3
        if not step.switched:  # every still-valid pair survived
            for agent, task in before.items():
                if task in tasks:
                    assert step.assignment[agent] == task


def test_integers_beyond_2_53_are_not_rounded() -> None:
    # as float64 both pairings cost 2**53 each; exactly, the diagonal costs 2**53 + 1
    h = Hysteresis(margin=0.0)
    step = h.update(R, T, np.array([[2**53 + 1, 2**53], [2**53, 2**53 + 1]]))
    assert step.assignment == {"r1": "b", "r2": "a"}
    assert step.optimal == step.assignment
