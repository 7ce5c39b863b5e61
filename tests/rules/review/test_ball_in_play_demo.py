"""Ball in play on ``rolecall demo-log``'s match: the analysis, a moment cut and a stretch cut
agree with the match's own tracking at every set piece."""

from __future__ import annotations

from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.rules.review.ball_in_play import LogPlay
from rolecall.rules.review.cut import cut_scenario
from rolecall.rules.review.logs import analyze_log
from rolecall.rules.scenario import parse_scenario
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.demo import write_demo
from rolecall.rules.testing.check import play_states, run_timeline


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("demo") / "demo.log.gz"
    write_demo(path)
    return path


def test_every_set_piece_of_the_demo_agrees(demo: Path, playbook: rules.Playbook) -> None:
    with MatchLog.open(demo) as log:
        play = LogPlay.track(log, us="yellow")
        kicked = [s for s in play.spans if s.lifted_at is not None]
        assert len(kicked) >= 4  # kick-offs and free kicks whose ball came into play
        for span in kicked[:4]:
            lift = span.lifted_at
            assert lift is not None
            # the analysis from anywhere before, at 10 Hz, turns at the lift
            start = max(span.start, lift - 1.0)
            for frame, result in analyze_log(log, playbook, start=start, end=lift + 1.0, rate=10):
                assert result.play is not None
                if abs(frame.t - lift) > 0.06:
                    assert result.play.in_play == (frame.t > lift), (span, frame.t)
            # a moment after the kick is in play in its file, one before is not
            for at, expected in ((lift + 0.5, True), (max(span.start, lift - 0.3), False)):
                scenario = parse_scenario(cut_scenario(log, at=at, play=play), filename="m")
                assert play_states(scenario)[-1].in_play is expected, (span, at)
            # a stretch across the kick replays, at its rate, as the match went
            text = cut_scenario(log, at=start, to=lift + 1.0, every=0.25, play=play)
            scenario = parse_scenario(text, filename="s")
            lead = scenario.keyframes[0].world.referee.startswith("prepare")
            offset = start - (1.0 / scenario.rate if lead and scenario.rate else 0.0)
            for _t, i, frame in run_timeline(scenario, playbook, step=0.05):
                if i is None or (lead and i == 0):
                    continue
                kf = scenario.keyframes[i]
                assert frame.play is not None
                assert frame.play.in_play == play.state_at(kf.t + offset, kf.world.referee).in_play
