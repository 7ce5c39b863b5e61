"""The live listener, fed over loopback unicast only.

Packets go to 127.0.0.1 on ports the listener picked itself (port 0), a bounded number of
them; nothing is ever sent to a multicast group or any other address.
"""

from __future__ import annotations

import socket
import threading
import time

import pytest
from rolecall.rules.sources.live import (
    REFEREE,
    TRACKER,
    VISION,
    Endpoint,
    LiveFeed,
    LiveFrame,
    membership_request,
    open_socket,
)

from tests.rules.sources.packets import ROBOTS, detection, geometry, referee, tracker
from tests.support import wait_for

LOOPBACK = "127.0.0.1"


def local(port: int = 0) -> Endpoint:
    return Endpoint(LOOPBACK, port)


def send(port: int, payloads: list[bytes]) -> None:
    assert len(payloads) <= 200, "bounded counts only"
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for p in payloads:
            s.sendto(p, (LOOPBACK, port))


def test_the_defaults_are_the_league_addresses() -> None:
    assert (VISION.address, VISION.port, VISION.multicast) == ("224.5.23.2", 10006, True)
    assert (TRACKER.address, TRACKER.port) == ("224.5.23.2", 10010)
    assert (REFEREE.address, REFEREE.port) == ("224.5.23.1", 10003)
    assert not local().multicast
    assert membership_request("224.5.23.2", "192.168.1.7") == bytes([224, 5, 23, 2, 192, 168, 1, 7])
    assert membership_request("224.5.23.1") == bytes([224, 5, 23, 1, 0, 0, 0, 0])


def test_vision_and_referee_over_unicast_make_worlds() -> None:
    frames: list[LiveFrame] = []
    feed = LiveFeed(vision=local(), referee=local(), us="blue")
    feed.on_frame(frames.append)
    with feed:
        ports = feed.ports
        assert set(ports) == {"vision", "referee"} and all(p > 0 for p in ports.values())
        send(ports["referee"], [referee("DIRECT_FREE_YELLOW", blue_positive=True)])
        assert wait_for(lambda: feed.stats.referee == 1)
        left = {k: p for k, p in ROBOTS.items() if p[0] <= 0}
        right = {k: p for k, p in ROBOTS.items() if p[0] > 0}
        send(ports["vision"], [geometry(11000, 8000)])  # a field of its own
        send(
            ports["vision"], [detection(1.0, 0, left, ball=(-1.0, 0.5)), detection(1.001, 1, right)]
        )
        assert wait_for(lambda: feed.stats.vision == 3 and len(frames) == 2)
    assert not feed.running
    world = feed.latest_world()
    assert world is not None and world is frames[-1].world
    assert (feed.field.name, feed.field.length) == ("custom", 11.0)  # from the geometry
    assert world.referee == "direct_free_them"
    assert world.us.color == "blue" and world.us.keeper_id == 1
    # blue defends positive x: seen by blue the world turns half a turn
    assert world.us.robot(1).pos == pytest.approx((-5.5, -0.2), abs=1e-4)  # type: ignore[union-attr]
    assert world.them.robot(3).pos == pytest.approx((2.0, -1.0), abs=1e-4)  # type: ignore[union-attr]
    assert world.ball.pos == pytest.approx((1.0, -0.5), abs=1e-4)


def test_tracker_feed_and_switching_our_colour() -> None:
    with LiveFeed(vision=None, tracker=local(), referee=None, us="yellow") as feed:
        port = feed.ports["tracker"]
        send(port, [tracker(0.5, {("yellow", 2): (1.0, 2.0)}, (0.25, 0.5))])
        assert wait_for(lambda: feed.latest() is not None)
        assert feed.latest_world().us.robot(2).vel == pytest.approx((1.0, 0.0))  # type: ignore[union-attr]
        feed.us = "blue"
        send(port, [tracker(0.6, {("yellow", 2): (1.0, 2.0)}, (0.25, 0.5))])
        assert wait_for(lambda: feed.latest().world.us.color == "blue")  # type: ignore[union-attr]
        w = feed.latest_world()
        # no referee: yellow defends negative x, so blue sees the field turned
        assert w.them.robot(2).pos == pytest.approx((-1.0, -2.0))  # type: ignore[union-attr]


def test_bad_packets_are_refused_with_the_sender_and_the_feed_goes_on() -> None:
    def broken(frame: LiveFrame) -> None:
        raise RuntimeError("board bug")

    with LiveFeed(vision=local(), referee=local(), on_frame=broken) as feed:
        send(feed.ports["vision"], [b"\xff\xff\xff", b""])
        send(feed.ports["referee"], [b"\x08\x01"])  # parses, but no command or teams
        send(feed.ports["vision"], [detection(0.1, 0, ROBOTS)])
        assert wait_for(lambda: feed.latest() is not None and feed.stats.refused >= 4)
        assert feed.running
    problems = "\n".join(feed.stats.problems)
    assert "vision packet from 127.0.0.1:" in problems and "does not parse" in problems
    assert "referee packet from 127.0.0.1:" in problems and "without command" in problems
    assert "callback 'broken' failed: board bug" in problems


def test_binding_errors_name_the_address() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind((LOOPBACK, 0))
        port = taken.getsockname()[1]
        feed = LiveFeed(vision=local(), referee=local(port))
        with pytest.raises(OSError, match=f"cannot listen on 127.0.0.1:{port}"):
            feed.start()
        assert feed.ports == {} and not feed.running
    with pytest.raises(OSError, match="not an IPv4 address"):
        open_socket(Endpoint("no-such-host", 1))
    with pytest.raises(ValueError, match="vision or a tracker"):
        LiveFeed(vision=None)


def test_stop_returns_at_once_and_start_again_works() -> None:
    feed = LiveFeed(vision=local(), referee=None)
    feed.start()
    t0 = time.monotonic()
    feed.stop()
    assert time.monotonic() - t0 < 1.0 and not feed.running
    with feed:
        send(feed.ports["vision"], [detection(0.2, 0, ROBOTS)])
        assert wait_for(lambda: feed.stats.vision == 1)
    assert threading.active_count() >= 1
