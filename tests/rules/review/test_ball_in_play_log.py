"""One answer to "is the ball in play?" at every instant of a match, whoever reads the log.

The log (:mod:`tests.kicked_log`) has blue's kick-off kicked at 5 s, blue's free kick from 8 s
kicked 1.4 m at 11 s, and yellow's free kick from 14 s that nobody takes (5 s timeout). The
analysis (any rate, any start), a moment cut, a stretch cut (as ``rolecall check`` replays it),
the board's match player and the report must say the same, frame by frame.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.bench.playback import match_board
from rolecall.rules.review.ball_in_play import LogPlay
from rolecall.rules.review.cut import cut_scenario
from rolecall.rules.review.logs import analyze_log
from rolecall.rules.scenario import parse_scenario
from rolecall.rules.sources import MatchLog
from rolecall.rules.testing.check import play_states, run_scenario, run_timeline

from tests import kicked_log


@pytest.fixture(scope="module")
def log_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return kicked_log.write(tmp_path_factory.mktemp("kicked") / "kicked.log")


def in_play(t: float) -> bool:
    """What the rules say, from the log's making: when each set piece's ball is in play."""
    if 0 <= t < 2 or 6 <= t < 8 or 13 <= t < 14:
        return False  # stop
    if 2 <= t < 4:
        return False  # prepare kick-off
    if 4 <= t < 6:
        return t >= 5.04  # kicked at 5 s: 0.05 m after 25 ms, seen on the next 60 Hz frame
    if 8 <= t < 13:
        return t >= 11.02  # kicked at 11 s
    return t >= 19.0  # yellow's free kick at 14 s, 5 s timeout


def close_to_a_change(t: float) -> bool:
    return any(abs(t - c) < 0.05 for c in (2, 4, 5.04, 6, 8, 11.02, 13, 14, 19))


def test_the_match_tracking_lifts_each_set_piece_when_the_rules_say(log_path: Path) -> None:
    with MatchLog.open(log_path) as log:
        play = LogPlay.track(log, us="yellow")
    lifted = [(round(t, 2), s.reason) for t, s in play.changes() if s.in_play]
    assert lifted[0][0] == pytest.approx(5.05, abs=0.02) and "ball moved" in lifted[0][1]
    assert lifted[1][0] == pytest.approx(11.03, abs=0.02) and "ball moved" in lifted[1][1]
    assert lifted[2] == (19.0, "5 s passed")
    assert play.state_at(12.0, "direct_free_them").in_play
    assert not play.state_at(10.9, "direct_free_them").in_play
    assert play.for_color("blue").state_at(12.0, "direct_free_us").in_play


@pytest.mark.parametrize(("rate", "start"), [(10.0, 0.0), (60.0, 9.0), (7.0, 11.5)])
def test_analysis_agrees_at_any_rate_and_start(
    log_path: Path, playbook: rules.Playbook, rate: float, start: float
) -> None:
    with MatchLog.open(log_path) as log:
        frames = list(analyze_log(log, playbook, rate=rate, start=start))
        them = list(analyze_log(log, playbook, rate=rate, start=start, team="them"))
    assert len(frames) > 20
    for (frame, result), (_, theirs) in zip(frames, them, strict=True):
        assert result.play is not None and theirs.play is not None
        if not close_to_a_change(frame.t):
            assert result.play.in_play == in_play(frame.t), frame.t
        assert theirs.play.in_play == result.play.in_play, frame.t
    # the free kick kicked at 11 s: in play to its end, never "restricted for ever"
    late = [r.play.in_play for f, r in frames if 11.2 <= f.t < 13.0 and r.play is not None]
    assert late and all(late)


def test_a_moment_cut_says_what_the_match_says(log_path: Path, playbook: rules.Playbook) -> None:
    with MatchLog.open(log_path) as log:
        play = LogPlay.track(log, us="yellow")
        for at in (3.0, 4.5, 5.5, 9.0, 11.5, 12.9, 15.0, 19.5):
            text = cut_scenario(log, at=at, playbook=playbook, play=play)
            scenario = parse_scenario(text, filename=f"cut at {at}")
            last = play_states(scenario)[-1]
            assert last.in_play == in_play(at) == play.state_at(at).in_play, (at, text[:300])
            assert all(r.passed for r in run_scenario(scenario, playbook)), at


def test_a_stretch_cut_replays_as_the_match_did(log_path: Path, playbook: rules.Playbook) -> None:
    with MatchLog.open(log_path) as log:
        play = LogPlay.track(log, us="yellow")
        for at, to in ((9.5, 12.5), (11.5, 13.5), (4.2, 6.5), (17.0, 20.0)):
            text = cut_scenario(log, at=at, to=to, every=0.25, playbook=playbook, play=play)
            scenario = parse_scenario(text, filename=f"cut {at}-{to}")
            assert scenario.rate == 20.0
            # a stretch opening in a kick-off's normal start gets the kick-off command first
            lead = scenario.keyframes[0].world.referee.startswith("prepare")
            offset = at - (0.05 if lead else 0.0)
            states = {
                index: frame.play
                for _t, index, frame in run_timeline(scenario, playbook, step=0.05)
                if index is not None
            }
            for i, kf in enumerate(scenario.keyframes):
                if kf.world.referee.startswith("prepare"):
                    continue  # the kick-off command put before a normal start
                t_log = kf.t + offset
                state = states[i]
                assert state is not None
                assert state.in_play == play.state_at(t_log, kf.world.referee).in_play, t_log
            results = run_scenario(scenario, playbook)  # at its rate: 20 Hz, as the board plays
            assert results and all(r.passed for r in results), [
                (r.name, [f.message for f in r.failures]) for r in results if not r.passed
            ]


def test_the_board_shows_what_the_analysis_says(log_path: Path, tmp_path: Path) -> None:
    app = match_board(log_path, tmp_path, at=10.0, lead_in=0.5)
    try:
        player = app.source
        seen: list[tuple[float, bool]] = []
        # jump past the kick (the lead-in starts after it) and play on: the board's tracker
        # alone would start afresh at the jump and hold the free kick for ever
        player.seek(11.8)
        app.work()
        for _ in range(8):
            player.play()
            app.work()
            player.advance(0.25)
            info = app.session.play_tracker.info
            assert info is not None
            seen.append((player.time, info.state.in_play))
        assert all(in_play(t) == s for t, s in seen if not close_to_a_change(t)), seen
        assert any(s for _t, s in seen)
    finally:
        app.stop()


def test_the_report_says_what_the_analysis_says(log_path: Path, playbook: rules.Playbook) -> None:
    from rolecall.rules.review.report import match_report

    with MatchLog.open(log_path) as log:
        report = match_report(log, playbook, compare=False)
        analysed = [r.play.in_play for _f, r in analyze_log(log, playbook, rate=10.0) if r.play]
    series = report["series"]
    assert series["ball_in_play"] == analysed
    for t, s in zip(series["t"], series["ball_in_play"], strict=True):
        if not close_to_a_change(t):
            assert s == in_play(t), t
    lifted = [c for c in report["ball_in_play_changes"] if c["in_play"]]
    assert [round(c["t"]) for c in lifted] == [5, 11, 19]
