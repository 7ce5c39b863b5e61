"""``rolecall serve --live``: the game in front of you on the board, fed over loopback.

Packets go to 127.0.0.1 only, on ports the board's feed picked itself (port 0), a bounded
number of them; nothing is ever sent to a multicast group or any other address. The board
runs without its frame worker: each test calls ``app.work()`` for one round.
"""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.board.session import Entity
from rolecall.app.cli import main
from rolecall.app.games.live_panel import live_status
from rolecall.app.games.live_source import LiveOptions, LivePlayer
from rolecall.app.server import App, serve
from rolecall.rules import Vec
from rolecall.rules.sources.live import Endpoint
from rolecall.rules.sources.records import MESSAGE_REFEREE_2013, MESSAGE_VISION_2014
from rolecall.rules.sources.synth import Synth, records

from tests.support import wait_for

LOOPBACK = "127.0.0.1"
MAX_PACKETS = 200


def packets(seconds: float, *, start: float = 0.0) -> tuple[list[bytes], list[bytes]]:
    """Vision and referee packets of a synthetic match from ``start`` for ``seconds``."""
    vision, referee = [], []
    synth = Synth(duration=60.0, cameras=2)  # the yellow card comes at 20 s
    for ts, mtype, payload in records(synth):
        t = (ts - 1_700_000_000 * 10**9) / 1e9
        if t < start:
            continue
        if t > start + seconds:
            break
        if mtype == MESSAGE_VISION_2014:
            vision.append(payload)
        elif mtype == MESSAGE_REFEREE_2013:
            referee.append(payload)
    return vision, referee


def send(port: int, payloads: list[bytes]) -> None:
    assert len(payloads) <= MAX_PACKETS, "bounded counts only"
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for p in payloads:
            s.sendto(p, (LOOPBACK, port))


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    options = LiveOptions(
        vision=Endpoint(LOOPBACK, 0), tracker=None, referee=Endpoint(LOOPBACK, 0), us="yellow"
    )
    a = serve(
        rules=rules_file, tests=tmp_path / "tests", port=0, block=False, worker=False, live=options
    )
    yield a
    a.stop()


def player(app: App) -> LivePlayer:
    assert isinstance(app.source, LivePlayer)
    return app.source


def feed_game(app: App, seconds: float = 0.3, start: float = 0.0) -> None:
    """Sends a stretch of a game to the board's feed and waits until it has merged it all."""
    p = player(app)
    vision, referee = packets(seconds, start=start)
    before = p.feed.stats.vision
    send(p.feed.ports["referee"], referee)
    send(p.feed.ports["vision"], vision)
    assert wait_for(lambda: p.feed.stats.vision == before + len(vision))


def test_the_board_shows_the_game_as_it_arrives(app: App) -> None:
    p = player(app)
    assert set(p.feed.ports) == {"vision", "referee"}
    app.work()
    assert app.session.world.us.all_robots == ()  # nothing yet: the empty field
    assert "Waiting for the first frame" in live_status(p)
    feed_game(app)
    assert app.work() is not None
    world = app.session.world
    assert len(world.us.robots) == 11 and len(world.them.robots) == 11
    assert world.referee == "stop" and world.us.color == "yellow"
    frame = app.session.last_frame
    assert frame is not None and set(frame.results) == {"us", "them"}  # both analyzers
    assert frame.results["us"].roles
    assert app.work() is None  # no new packet: nothing to draw
    feed_game(app, 0.2, start=4.5)  # the referee moved on to a kick-off for blue
    assert app.work() is not None
    assert app.session.world.referee == "prepare_kickoff_them"
    assert len(app.session.history) >= 2  # the timeline follows the game
    text = live_status(p)
    assert "**Live**" in text and "Yellowstone 0 : 0 Bluebirds" in text


def test_a_drag_pauses_into_a_what_if_and_resume_returns_to_live(app: App) -> None:
    p = player(app)
    feed_game(app)
    app.work()
    app.push_drag(Entity.ball(), Vec(-2.0, 1.5), begin=True, by=5)
    app.work()
    assert app.session.world.ball.pos == pytest.approx((-2.0, 1.5))
    feed_game(app, 0.2, start=4.5)  # the game goes on
    app.work()
    assert p.what_if and not p.live
    assert app.session.world.ball.pos == pytest.approx((-2.0, 1.5))  # the board keeps the edit
    assert app.session.world.referee == "stop"
    assert "What-if" in live_status(p)
    p.resume()
    assert app.work() is not None
    assert not p.what_if and app.session.world.referee == "prepare_kickoff_them"
    latest = p.feed.latest()
    assert latest is not None and app.session.world.ball.pos == pytest.approx(latest.world.ball.pos)
    assert app.session.undo(by=None)  # the what-if is an undo step
    assert app.session.world.ball.pos == pytest.approx((-2.0, 1.5))


def test_pause_freezes_the_game_and_our_colour_can_change(app: App) -> None:
    p = player(app)
    feed_game(app)
    app.work()
    p.pause()
    app.work()
    frozen = app.session.world
    feed_game(app, 0.2, start=4.5)
    assert app.work() is None and app.session.world is frozen and "Paused" in live_status(p)
    p.set_us("blue")
    p.resume()
    feed_game(app, 0.1, start=5.0)
    app.work()
    world = app.session.world
    assert world.us.color == "blue" and world.referee == "prepare_kickoff_us"
    with pytest.raises(ValueError):
        p.set_us("Bluebirds")


def test_packets_that_do_not_parse_are_counted_and_shown(app: App) -> None:
    p = player(app)
    send(p.feed.ports["vision"], [b"\x00garbage", b"\xff" * 40])
    assert wait_for(lambda: p.feed.stats.refused == 2)
    app.work()
    assert "2 refused" in live_status(p) and "from 127.0.0.1:" in live_status(p)


def test_a_port_taken_is_an_error_naming_it(tmp_path: Path) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind((LOOPBACK, 0))
        port = taken.getsockname()[1]
        options = LiveOptions(vision=Endpoint(LOOPBACK, port), referee=None)
        with pytest.raises(OSError, match=f"cannot listen on 127.0.0.1:{port}"):
            serve(port=0, block=False, worker=False, tests=tmp_path, live=options)


def test_serve_flags_are_checked(capsys: pytest.CaptureFixture[str]) -> None:
    cases = [
        (["serve", "--vision", "127.0.0.1:1"], "--vision needs --live"),
        (["serve", "--live", "--log", "x.log"], "not both"),
        (["serve", "--live", "--vision", "localhost:99999"], "port must be 0 to 65535"),
        (["serve", "--live", "--vision", "vision.local:10006"], "not an IPv4 address"),
        (["serve", "--live", "--us", "TIGERs"], "a colour"),
        (["serve", "--live", "--vision", "none"], "needs --tracker"),
        (["serve", "--rate", "60"], "need --log"),
        (["serve", "--at", "0"], "need --log"),
        (["serve", "--us", "blue"], "--us needs --log or --live"),
        (["serve", "--log", "x.log", "--scenario", "s.yaml"], "--scenario cannot"),
    ]
    for argv, message in cases:
        assert main(argv) == 1, argv
        assert message in capsys.readouterr().err, argv


def test_serve_log_opens_where_at_says_even_at_zero() -> None:
    from rolecall.app.cli import _serve_games, build_parser

    def match(*flags: str) -> dict[str, object]:
        got = _serve_games(build_parser().parse_args(["serve", "--log", "x.log", *flags]))
        return dict(got["match"])

    assert "at" not in match()  # no --at: the first robots the log shows
    assert match("--at", "0")["at"] == 0.0  # 0:00 is a time like any other
    assert match("--at", "1:05")["at"] == 65.0


def test_the_endpoint_flags_make_what_the_feed_takes() -> None:
    import argparse

    from rolecall.app.cli import _serve_games, build_parser

    def live(*flags: str) -> LiveOptions:
        args = build_parser().parse_args(["serve", "--live", *flags])
        assert isinstance(args, argparse.Namespace)
        got = _serve_games(args)["live"]
        assert isinstance(got, LiveOptions)
        return got

    default = live()
    assert (default.vision, default.referee, default.tracker) == (
        Endpoint("224.5.23.2", 10006),
        Endpoint("224.5.23.1", 10003),
        None,
    )
    o = live("--vision", "127.0.0.1:5000", "--referee", ":5001", "--interface", "10.0.0.2")
    assert o.vision == Endpoint("127.0.0.1", 5000, "10.0.0.2")
    assert o.referee == Endpoint("224.5.23.1", 5001, "10.0.0.2")
    t = live("--tracker", "--vision", "none", "--referee", "none", "--us", "blue")
    assert t.tracker == Endpoint("224.5.23.2", 10010) and t.vision is None and t.referee is None
    assert t.us == "blue"
