"""The Timeline's Compare with markers: another method's switches over the recorded frames."""

from __future__ import annotations

import numpy as np
from rolecall.app.board.session import Session
from rolecall.app.board.timeline import SWITCH_MARK, MethodSwitches, score_series
from rolecall.rules import load_playbook, load_scenario

from tests.conftest import SCENARIOS


def _played() -> Session:
    scenario = load_scenario(SCENARIOS / "fig6_sequence.yaml")
    s = Session(scenario.world, playbook=load_playbook(), scenario=scenario)
    for t in np.linspace(0.0, s.duration, 60):
        s.seek(float(t))
        s.step()
    return s


def test_minimax_replayed_marks_the_planners_own_switches() -> None:
    s = _played()
    assert s.playbook.tiebreak == "sum"  # the planner runs the method called minimax
    frames = list(s.history)
    planner = score_series(frames, "us", s.margin)
    ours = MethodSwitches().series(frames, "us", "minimax", s.margin)
    assert planner.switch_count > 0
    assert np.array_equal(~np.isnan(ours), ~np.isnan(planner.switched))
    assert set(ours[~np.isnan(ours)].tolist()) == {SWITCH_MARK}


def test_another_method_is_computed_once_per_frame_and_follows_new_frames() -> None:
    s = _played()
    frames = list(s.history)
    marks = MethodSwitches()
    first = marks.series(frames[:40], "us", "greedy", s.margin)
    again = marks.series(frames, "us", "greedy", s.margin)
    fresh = MethodSwitches().series(frames, "us", "greedy", s.margin)
    assert np.array_equal(again[:40], first, equal_nan=True)  # the first 40 kept their answer
    assert np.array_equal(again, fresh, equal_nan=True)  # continuing equals starting afresh
    off = MethodSwitches().series(frames, "us", "greedy", s.margin, enabled=False)
    assert np.count_nonzero(~np.isnan(off)) >= np.count_nonzero(~np.isnan(fresh))
