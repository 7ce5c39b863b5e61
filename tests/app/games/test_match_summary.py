"""The *Match* panel's summary: the report of the open log, computed after indexing, and a jump
to each moment it lists."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.bench.playback import match_board
from rolecall.app.games.match_panel import moment_options, summary_markdown
from rolecall.rules.review.report import match_report
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.synth import Synth, write_log


@pytest.fixture(scope="module")
def match_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("logs") / "friendly.log"
    write_log(path, Synth(duration=30.0, cameras=1))
    return path


def test_the_panel_summarises_the_log_and_jumps_to_its_moments(
    match_log: Path, tmp_path: Path, playbook: rules.Playbook
) -> None:
    app = match_board(match_log, tmp_path, at=1.0)
    try:
        player = app.source
        panel = app.match_panel  # type: ignore[attr-defined]
        assert player.summary_status in ("running", "ready")
        seen_progress = summary_markdown(player)
        deadline = time.monotonic() + 120
        while player.summary_status == "running" and time.monotonic() < deadline:
            time.sleep(0.2)
        assert player.summary_status == "ready", player.summary_error
        app.work()
        assert seen_progress.startswith(("Summarising the match", "Role switches"))
        # the same numbers as rolecall report on the same log
        with MatchLog.open(match_log) as log:
            expected = match_report(log, playbook)
        summary = player.summary
        assert summary is not None
        assert summary["switches"] == expected["switches"]
        assert summary["moments"] == expected["moments"]
        text = panel.summary.content
        assert f"{expected['switches']['per_minute']:.1f}" in text
        options = moment_options(player)
        assert tuple(panel.moment.options) == options and len(options) >= 3
        assert not panel.moment.disabled
        # each listed moment seeks the match there
        for option, moment in zip(options[1:], expected["moments"], strict=False):
            at = panel.jump_to_moment(option)
            app.work()
            assert at == pytest.approx(moment["t"]) and player.time == pytest.approx(moment["t"])
            assert app.session.last_frame is not None
    finally:
        app.stop()
