"""One tracker source at a time: two autorefs publishing are never mixed, in a log or live."""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import pytest
from rolecall.app.cli import _serve_games, build_parser, main
from rolecall.rules import parse_scenario
from rolecall.rules.sources import LogWriter, MatchLog
from rolecall.rules.sources import live as live_module
from rolecall.rules.sources.live import LiveFeed
from rolecall.rules.sources.records import MESSAGE_VISION_TRACKER_2020
from rolecall.rules.sources.ssl_log_pb2 import YELLOW, TrackerWrapperPacket
from rolecall.rules.sources.synth import START_NS, Synth, records


def tracked(t: float, uuid: str, name: str, x: float) -> bytes:
    p = TrackerWrapperPacket(uuid=uuid, source_name=name)
    f = p.tracked_frame
    f.frame_number, f.timestamp = int(t * 60), t
    r = f.robots.add()
    r.robot_id.id, r.robot_id.team = 1, YELLOW
    r.pos.x, r.pos.y = x, 0.0
    b = f.balls.add()
    b.pos.x, b.pos.y, b.pos.z = 0.0, 0.0, 0.0
    return p.SerializeToString()


@pytest.fixture(scope="module")
def two_trackers(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """TIGERs' autoref sends 300 packets in the first 5 s only, ER-Force's 600 all along: most
    of the first 200 packets are TIGERs', most over the log ER-Force's."""
    path = tmp_path_factory.mktemp("trk") / "two.log"
    with LogWriter(path) as w:
        for k, (ts, mtype, payload) in enumerate(records(Synth(duration=20.0, cameras=1))):
            w.write(ts, mtype, payload)
            if mtype == 4:
                t = (ts - START_NS) / 1e9
                if k % 2 == 0:
                    erf = tracked(t, "uuid-erf", "ER-Force", 2.0)
                    w.write(ts + 1, MESSAGE_VISION_TRACKER_2020, erf)
                if t < 5.0:
                    tig = tracked(t, "uuid-tig", "TIGERs", -2.0)
                    w.write(ts + 2, MESSAGE_VISION_TRACKER_2020, tig)
    return path


def test_the_tracker_that_sent_most_over_the_whole_log_is_read(two_trackers: Path) -> None:
    with MatchLog.open(two_trackers) as log:
        assert log.source == "tracker"
        assert log.tracker is not None and log.tracker.name == "ER-Force"
        counts = {s.name: s.seen for s in log.index.trackers.values()}
        assert counts["ER-Force"] > counts["TIGERs"] > 200
        # never mixed: robot 1 is ER-Force's at every frame, even while TIGERs' publishes
        xs = {
            round(f.snapshot.yellow[1].x, 3)
            for f in log.frames(end=6.0, rate=30)
            if 1 in f.snapshot.yellow
        }
        assert xs == {2.0}


def test_tracker_asks_for_another_source_by_name_or_uuid(two_trackers: Path) -> None:
    for wanted in ("TIGERs", "uuid-tig"):
        with MatchLog.open(two_trackers, tracker=wanted) as log:
            assert log.tracker is not None and log.tracker.uuid == "uuid-tig"
            assert log.frame_at(2.0).snapshot.yellow[1].x == pytest.approx(-2.0)


def test_analyze_and_cut_take_tracker_and_name_it(
    two_trackers: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["analyze", "--log", str(two_trackers), "--to", "2", "--rate", "2", "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["tracker"] == {"uuid": "uuid-erf", "name": "ER-Force"}
    assert "positions from tracker (ER-Force; 1 other tracker ignored: TIGERs" in out.err
    args = ["analyze", "--log", str(two_trackers), "--to", "2", "--rate", "2", "--json"]
    assert main([*args, "--tracker", "TIGERs"]) == 0
    assert json.loads(capsys.readouterr().out)["tracker"]["uuid"] == "uuid-tig"
    assert main([*args, "--tracker", "nope"]) == 1
    err = capsys.readouterr().err
    assert "no tracker 'nope'" in err and "ER-Force (uuid-erf" in err and "TIGERs" in err
    cut = tmp_path / "c.yaml"
    argv = ["cut", "--log", str(two_trackers), "--at", "2", "--no-expect", "-o", str(cut)]
    assert main([*argv, "--tracker", "uuid-tig"]) == 0
    world = parse_scenario(cut.read_text(encoding="utf-8"), filename=str(cut)).world
    robot = world.us.robot(1)
    assert robot is not None and robot.pos.x == pytest.approx(-2.0)  # TIGERs', not ER-Force's


def serve_args(*argv: str) -> argparse.Namespace:
    return build_parser().parse_args(["serve", *argv])


def test_serve_tracker_is_an_address_or_a_source_name() -> None:
    games = _serve_games(serve_args("--log", "x.log", "--tracker", "TIGERs"))
    assert games["match"]["tracker"] == "TIGERs"
    live = _serve_games(serve_args("--live", "--tracker", "TIGERs"))["live"]
    assert live.tracker_name == "TIGERs" and live.tracker.port == 10010  # listens to it
    live = _serve_games(serve_args("--live", "--tracker", "127.0.0.1:9999", "--tracker", "u-1"))[
        "live"
    ]
    assert (live.tracker.address, live.tracker.port, live.tracker_name) == (
        "127.0.0.1",
        9999,
        "u-1",
    )
    live = _serve_games(serve_args("--live", "--tracker"))["live"]
    assert live.tracker.port == 10010 and live.tracker_name is None
    with pytest.raises(ValueError, match="needs --log or --live"):
        _serve_games(serve_args("--tracker", "TIGERs"))
    with pytest.raises(ValueError, match="one tracker source at most"):
        _serve_games(serve_args("--live", "--tracker", "a", "--tracker", "b"))


def live_feed(**kw: object) -> LiveFeed:
    return LiveFeed(vision=None, tracker=live_module.Endpoint("127.0.0.1", 0), referee=None, **kw)  # type: ignore[arg-type]


def test_two_trackers_on_the_live_port_are_never_mixed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(live_module, "CHOOSE_SECONDS", 0.2)
    feed = live_feed()
    shown: list[float] = []
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < 0.6:
        k += 1
        t = 100 + k / 60
        for data in (
            tracked(t, "uuid-tig", "TIGERs", -2.0),
            tracked(t, "uuid-erf", "ER-Force", 2.0),
        ):
            frame = feed.feed("tracker", data)
            if frame is not None:
                shown.append(frame.snapshot.yellow[1].x)
        if k % 3 == 0:  # ER-Force sends more
            frame = feed.feed("tracker", tracked(t + 0.001, "uuid-erf", "ER-Force", 2.0))
            if frame is not None:
                shown.append(frame.snapshot.yellow[1].x)
        time.sleep(0.005)
    switches = sum(1 for a, b in itertools.pairwise(shown) if a != b)
    assert switches <= 1, "one switch at most: when the first second's choice is made"
    assert shown[-1] == 2.0 and feed.tracker_source == ("uuid-erf", "ER-Force")
    assert feed.stats.other_trackers > 0
    assert any("ER-Force" in n and "most packets" in n for n in feed.stats.notices)


def test_a_live_tracker_asked_by_name_is_the_only_one_shown() -> None:
    feed = live_feed(tracker_name="TIGERs")
    xs = set()
    for k in range(50):
        t = 10 + k / 60
        for data in (
            tracked(t, "uuid-erf", "ER-Force", 2.0),
            tracked(t, "uuid-tig", "TIGERs", -2.0),
        ):
            frame = feed.feed("tracker", data)
            if frame is not None:
                xs.add(frame.snapshot.yellow[1].x)
    assert xs == {-2.0} and feed.tracker_source == ("uuid-tig", "TIGERs")


def test_a_hostile_tracker_name_is_shown_as_plain_text() -> None:
    from rolecall.app.games.live_panel import live_status
    from rolecall.app.games.live_source import LivePlayer
    from rolecall.rules import DIVISION_A, World

    class Board:
        world = World(field=DIVISION_A)

    feed = live_feed(tracker_name="x")
    evil = "<img src=x onerror=alert(1)>**[link](http://evil)**"
    feed.tracker_name = evil
    for k in range(3):
        feed.feed("tracker", tracked(10 + k / 60, "u-1", evil, 1.0))
    status = live_status(LivePlayer(Board(), feed))  # type: ignore[arg-type]
    assert feed.tracker_source == ("u-1", evil)
    assert "<img" not in status and "](http" not in status and "**[" not in status
    assert "img src?x onerror?alert?1??" in status
