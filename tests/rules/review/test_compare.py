"""rules.review.compare: every method on every frame, the invariants between them, the summary."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from rolecall.assign.methods import METHODS, MINIMAX_METHODS
from rolecall.rules.playbook import load_playbook
from rolecall.rules.review import compare
from rolecall.rules.review.compare import (
    compare_log,
    compare_scenarios,
    compare_worlds,
    format_table,
)
from rolecall.rules.scenario import load_scenario
from rolecall.rules.sources.match import MatchLog
from rolecall.rules.sources.synth import Synth, write_log

from tests.conftest import SCENARIOS


@pytest.fixture(scope="module")
def synth_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("compare") / "match.log"
    write_log(path, Synth(duration=14.0, cameras=1))  # stop, kick-off, play
    return path


def check_invariants(data: dict[str, Any]) -> None:
    """What must hold on every frame of a compare result."""
    assert data["methods"] == list(METHODS)
    assert data["frames"], "no frames"
    for frame in data["frames"]:
        per = frame["methods"]
        assert set(per) == set(METHODS)
        tasks = None
        for name, r in per.items():
            robots = [p[0] for p in r["pairs"]]
            keys = [p[1] for p in r["pairs"]]
            assert len(set(robots)) == len(robots), f"{name}: a robot used twice"
            assert len(set(keys)) == len(keys), f"{name}: a task used twice"
            if tasks is None:
                tasks = set(keys)
            assert set(keys) == tasks, f"{name} covers other tasks than minimax"
            costs = [p[2] for p in r["pairs"]]
            assert r["bottleneck"] == max(costs, default=0.0)  # the pairs reproduce the scores
            assert r["total"] == math.fsum(costs)
            assert r["formation_time"] >= 0.0
        least = min(r["bottleneck"] for r in per.values())
        for name in MINIMAX_METHODS:
            assert per[name]["bottleneck"] == least, f"{name} is not the least bottleneck"
            assert per["minimax"]["total"] <= per[name]["total"]
        assert per["sum"]["total"] == min(r["total"] for r in per.values())
        assert per["sum_squares"]["total"] >= per["sum"]["total"]


def test_random_worlds_every_method_every_frame(playbook) -> None:  # type: ignore[no-untyped-def]
    data = compare_worlds(playbook, 96, seed=3)
    check_invariants(data)
    assert len(data["frames"]) == 96
    sources = [f["source"] for f in data["frames"]]
    assert len(set(sources)) == 96
    assert {s.split(":")[1] for s in sources} == {"division_a", "division_b"}
    assert len({s.split(":")[2] for s in sources}) == 24  # every case of the sampler
    summary = data["summary"]
    assert summary["minimax"]["differs_from_minimax"] == 0.0
    assert summary["greedy"]["differs_from_minimax"] > 0.0  # greedy is not minimax
    assert summary["minimax"]["switches_per_minute"] is None  # worlds have no time
    for name in METHODS:
        assert summary[name]["bottleneck_max"] >= summary[name]["bottleneck_p95"]
        assert summary[name]["bottleneck_p95"] >= summary["minimax"]["bottleneck_p95"] or (
            name not in MINIMAX_METHODS
        )
    assert compare_worlds(playbook, 96, seed=3)["frames"] == data["frames"]  # seeded


def test_log_every_method_every_frame(playbook, synth_log: Path) -> None:  # type: ignore[no-untyped-def]
    data = compare_log(playbook, synth_log, us="yellow", start=3.0, end=13.0, rate=5.0)
    check_invariants(data)
    times = [f["t"] for f in data["frames"]]
    assert times[0] == pytest.approx(3.0) and times[-1] <= 13.0
    assert len(times) == 51
    assert data["minutes"] == pytest.approx(51 / 5.0 / 60.0)
    s = data["summary"]
    for name in METHODS:  # hysteresis can only remove switches
        assert s[name]["switches_per_minute"] <= s[name]["switches_per_minute_no_hysteresis"]
    assert data["log"] == str(synth_log) and data["us"] == "yellow"


def test_reusing_the_planners_answer_changes_nothing(
    playbook, synth_log: Path, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    """The minimax row reuses the planner's optimum and hysteresis; solving it anew agrees."""
    fast = compare_log(playbook, synth_log, us="yellow", start=5.0, end=12.0, rate=5.0)
    monkeypatch.setattr(compare, "_PLANNERS_METHOD", {})
    slow = compare_log(playbook, synth_log, us="yellow", start=5.0, end=12.0, rate=5.0)
    assert fast["summary"] == slow["summary"]
    assert fast["frames"] == slow["frames"]
    assert fast["summary"]["minimax"]["switches_per_minute"] > 0  # something to agree on


def test_log_team_them_and_an_open_log(playbook, synth_log: Path) -> None:  # type: ignore[no-untyped-def]
    with MatchLog.open(synth_log) as log:
        data = compare_log(playbook, log, us="blue", team="them", end=4.0, rate=2.0)
    check_invariants(data)
    assert data["team"] == "them" and data["us"] == "blue"


def test_formation_time_is_the_bottleneck_under_cost_time() -> None:
    pb = load_playbook(str(SCENARIOS / "counter_press_rules.yaml"))
    assert pb.cost_unit == "s"
    data = compare_worlds(pb, 48, seed=1)
    check_invariants(data)
    for frame in data["frames"]:
        for r in frame["methods"].values():
            assert r["formation_time"] == r["bottleneck"]


def test_formation_time_under_cost_distance_is_seconds(playbook) -> None:  # type: ignore[no-untyped-def]
    data = compare_worlds(playbook, 48, seed=1)
    top = playbook.motion["us"].max_speed
    timed = 0
    for frame in data["frames"]:
        for r in frame["methods"].values():
            # no robot covers d metres faster than d / max_speed: the longest trip bounds it
            assert r["formation_time"] >= r["bottleneck"] / top * (1 - 1e-12)
            timed += r["formation_time"] > 0.0
    assert timed > 200


def test_sequence_counts_switches_over_its_time(playbook) -> None:  # type: ignore[no-untyped-def]
    sc = load_scenario(SCENARIOS / "fig6_sequence.yaml")
    data = compare_scenarios([sc], playbook)
    check_invariants(data)
    assert len(data["frames"]) == len(sc.keyframes)
    assert data["minutes"] == pytest.approx((sc.keyframes[-1].t - sc.keyframes[0].t) / 60.0)
    assert [f["t"] for f in data["frames"]] == [kf.t for kf in sc.keyframes]
    s = data["summary"]
    assert all(s[m]["switches_per_minute"] is not None for m in METHODS)


def test_single_worlds_are_one_frame_each(playbook) -> None:  # type: ignore[no-untyped-def]
    scs = [load_scenario(SCENARIOS / f"fig6_moment_{i}.yaml") for i in (1, 2, 3)]
    data = compare_scenarios(scs, playbook)
    check_invariants(data)
    assert [f["source"] for f in data["frames"]] == [sc.path for sc in scs]
    assert all(f["t"] is None for f in data["frames"])


def test_table_names_every_method_with_units(playbook) -> None:  # type: ignore[no-untyped-def]
    text = format_table(compare_worlds(playbook, 24))
    for name in METHODS:
        assert f"\n{name} " in text
    assert "bottleneck mean (m)" in text and "24 frames" in text


def test_a_tracker_the_open_log_does_not_use_is_refused(playbook, synth_log: Path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="tracker"):
        compare_log(playbook, synth_log, us="yellow", end=1.0, tracker="TIGERs")
