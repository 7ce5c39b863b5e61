"""``rolecall demo-log``: a match to try every log command on, played as the rules say."""

from __future__ import annotations

import gzip
import itertools
import math
from pathlib import Path

import pytest
from rolecall.app.cli import main
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.demo import TRACKER_NAME, records
from rolecall.rules.sources.records import INDEX_MARKER


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("demo") / "demo.log.gz"
    assert main(["demo-log", "-o", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def match(demo: Path) -> MatchLog:
    m = MatchLog.open(demo)
    yield m  # type: ignore[misc]
    m.close()


def test_the_file_is_a_gzipped_log_with_an_index_record(demo: Path) -> None:
    with gzip.open(demo, "rb") as fh:
        data = fh.read()
    assert data.startswith(b"SSL_LOG_FILE\x00\x00\x00\x01")
    assert data.endswith(INDEX_MARKER)


def test_it_reads_cleanly_as_several_minutes_of_play(match: MatchLog) -> None:
    assert 6 * 60 <= match.duration <= 8 * 60
    assert match.problems == []
    assert match.source == "tracker" and match.tracker is not None
    assert match.tracker.name == TRACKER_NAME
    assert match.team_names() == {"yellow": "Yellowstone", "blue": "Bluebirds"}
    assert match.field.name == "division_a"


def test_four_cameras_see_the_field(demo: Path) -> None:
    from rolecall.rules.sources.ssl_log_pb2 import SSL_WrapperPacket

    cams = set()
    for _ts, mtype, payload in itertools.islice(records(), 2000):
        if mtype == 4:
            w = SSL_WrapperPacket.FromString(payload)
            if w.HasField("detection"):
                cams.add(w.detection.camera_id)
    assert cams == {0, 1, 2, 3}


def test_both_halves_and_every_kind_of_restart(match: MatchLog) -> None:
    commands = {c.command for c in match.commands()}
    for needed in (
        "STOP",
        "HALT",
        "NORMAL_START",
        "PREPARE_KICKOFF_YELLOW",
        "PREPARE_KICKOFF_BLUE",
        "DIRECT_FREE_YELLOW",
        "DIRECT_FREE_BLUE",
        "BALL_PLACEMENT_YELLOW",
        "BALL_PLACEMENT_BLUE",
        "PREPARE_PENALTY_BLUE",
    ):
        assert needed in commands, needed
    stages = {c.stage for c in match.commands()}
    assert {"NORMAL_FIRST_HALF", "NORMAL_SECOND_HALF"} <= stages
    sides = {s.blue_on_positive_half for _t, s in match.index.referee}
    assert sides == {True, False}, "the teams change halves at half time"
    last = match.index.referee[-1][1]
    assert last.yellow.score + last.blue.score >= 1, "a goal"


def test_ball_placements_give_their_point_and_the_ball_gets_there(match: MatchLog) -> None:
    events = match.commands()
    placements = [(i, e) for i, e in enumerate(events) if e.command.startswith("BALL_PLACEMENT")]
    assert placements
    for i, e in placements:
        state = match.referee_at(e.t + 0.05)
        assert state is not None and state.designated_position is not None
        px, py = state.designated_position
        end = events[i + 1].t
        snap = match.frame_at(end - 0.05).snapshot
        assert snap.ball is not None
        assert math.hypot(snap.ball.x - px, snap.ball.y - py) < 0.1, e


def test_free_kicks_are_kicked_within_a_few_seconds(match: MatchLog) -> None:
    """The ball moves 0.05 m (it is in play) a few seconds after each free kick's command."""
    kicks = [e for e in match.commands() if e.command.startswith("DIRECT_FREE")]
    assert len(kicks) >= 3
    for e in kicks:
        frames = list(match.frames(start=e.t + 0.1, end=e.t + 5.0, rate=10))
        b0 = frames[0].snapshot.ball
        assert b0 is not None
        moved = [
            f.t
            for f in frames
            if f.snapshot.ball is not None
            and math.hypot(f.snapshot.ball.x - b0.x, f.snapshot.ball.y - b0.y) >= 0.05
        ]
        assert moved and 1.0 <= moved[0] - e.t <= 4.0, (e, moved[:1])


def test_a_yellow_card_sends_a_robot_off(match: MatchLog) -> None:
    carded = [(t, s) for t, s in match.index.referee if s.yellow.active_yellow_cards]
    assert carded, "a yellow card"
    t0 = (carded[0][0] - match.index.start_ns) / 1e9
    before = match.frame_at(t0 - 1.0).snapshot
    during = match.frame_at(t0 + 20.0).snapshot
    assert len(before.yellow) == 11
    assert len(during.yellow) == 10 and 7 not in during.yellow
    world = match.world_at(t0 + 20.0, us="yellow")
    assert len(world.us.robots) == 10


def test_robots_keep_the_rules_distances_before_restarts(match: MatchLog) -> None:
    """At the end of every stop all robots are 0.5 m from the ball; at a kick-off's normal
    start every robot is in its own half."""
    events = match.commands()
    for e, nxt in itertools.pairwise(events):
        if e.command == "STOP" and nxt.t - e.t >= 2.0:
            w = match.world_at(nxt.t - 0.05)
            for r in w.us.robots + w.them.robots:
                assert (r.pos - w.ball.pos).norm >= 0.5, (e, r)
        if e.command.startswith("PREPARE_KICKOFF") and nxt.command == "NORMAL_START":
            w = match.world_at(nxt.t - 0.05, us="yellow")
            assert all(r.pos.x <= 0.05 for r in w.us.robots), e
            assert all(r.pos.x >= -0.05 for r in w.them.robots), e


def test_robots_move_at_robot_speeds(match: MatchLog) -> None:
    fast = 0.0
    for f in match.frames(start=10, end=120, rate=5):
        for r in f.world.us.robots + f.world.them.robots:
            fast = max(fast, r.vel.norm)
    assert 0.8 < fast < 2.5


def test_the_same_seed_writes_the_same_match() -> None:
    a = list(itertools.islice(records(seed=0), 3000))
    b = list(itertools.islice(records(seed=0), 3000))
    c = list(itertools.islice(records(seed=1), 3000))
    assert a == b
    assert a != c


def test_the_command_says_what_it_wrote_and_refuses_an_unwritable_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["demo-log", "-o", str(tmp_path / "missing" / "x.log.gz")]) == 1
    err = capsys.readouterr().err
    assert "cannot write" in err and "Traceback" not in err
