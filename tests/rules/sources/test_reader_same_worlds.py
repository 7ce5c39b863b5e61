"""The log reader's fast paths give exactly the worlds the plain ones give.

Detection frames laid out as SSL-Vision writes them are read straight from their bytes
(``detection_views``); every other payload goes through protobuf. Whatever the layout, the
merged views and the worlds must be the same to the last bit, and the merge must still do what
a coach relies on: a robot two cameras see at their confidence-weighted mean with the most
confident view's orientation, an occluded robot held for a while then gone, velocities from
the positions.
"""

from __future__ import annotations

import dataclasses
import math
import random
import struct
from pathlib import Path
from typing import Any

import pytest
from rolecall.rules.sources import LogWriter, MatchLog
from rolecall.rules.sources import ssl_log_pb2 as pb
from rolecall.rules.sources.messages import detection_views, parse_wrapper
from rolecall.rules.sources.records import MESSAGE_REFEREE_2013, MESSAGE_VISION_2014
from rolecall.rules.sources.synth import START_NS, Synth, records
from rolecall.rules.sources.vision import CameraMerger

from tests.rules.sources.packets import referee


def bits(o: Any) -> Any:
    """A value with every float as its 8 bytes (so -0.0, 0.0 and NaNs differ) and every
    record as its class name and fields."""
    if isinstance(o, float):
        return struct.pack("<d", o)
    if isinstance(o, tuple | list):
        return (type(o).__name__, tuple(bits(v) for v in o))
    if isinstance(o, dict):
        return tuple((k, bits(v)) for k, v in o.items())
    if dataclasses.is_dataclass(o):
        return (type(o).__name__, tuple(bits(getattr(o, f.name)) for f in dataclasses.fields(o)))
    return o


# -- payloads ----------------------------------------------------------------------------------


def _f(v: float) -> bytes:
    return struct.pack("<f", v)


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        out.append((n & 0x7F) | (0x80 if n > 0x7F else 0))
        n >>= 7
        if not n:
            return bytes(out)


def _field(tag: int, body: bytes) -> bytes:
    return bytes([tag]) + _varint(len(body)) + body


def vision_payload(rng: random.Random, *, pixels: bool) -> bytes:
    """A detection frame as SSL-Vision writes it (with its pixel fields when ``pixels``), with
    now and then a field left out or an id past one byte (layouts the fast path leaves alone)."""
    head = (
        b"\x08" + _varint(rng.randrange(1 << 20)) + b"\x11" + struct.pack("<d", rng.uniform(0, 1e4))
    )
    head += (
        b"\x19" + struct.pack("<d", 1.0) + b"\x20" + _varint(rng.choice([0, 1, 3, 7, 15, 16, 99]))
    )
    body = head
    for _ in range(rng.choice([0, 1, 1, 2])):
        ball = b"\x0d" + _f(rng.choice([0.0, 0.93, rng.random()]))
        if pixels:
            ball += b"\x10" + _varint(rng.randrange(1 << 14))
        ball += b"\x1d" + _f(rng.uniform(-7000, 7000)) + b"\x25" + _f(rng.uniform(-5000, 5000))
        ball += b"\x2d" + _f(0.0) + (b"\x35" + _f(1.0) + b"\x3d" + _f(2.0) if pixels else b"")
        body += _field(0x2A, ball)
    for tag in (0x32, 0x3A):
        for _ in range(rng.randint(0, 8)):
            rid = rng.choice([0, 1, 2, 5, 11, 15, 16, 200])
            robot = b"\x0d" + _f(rng.choice([0.9, 0.0, 1.0, rng.random(), 1.5]))
            if rng.random() > 0.05:
                robot += b"\x10" + _varint(rid)
            robot += b"\x1d" + _f(rng.uniform(-9000, 9000)) + b"\x25" + _f(rng.uniform(-6000, 6000))
            if rng.random() > 0.05:
                robot += b"\x2d" + _f(rng.choice([0.0, math.nan, rng.uniform(-4, 4)]))
            if pixels:
                robot += b"\x35" + _f(3.0) + b"\x3d" + _f(4.0) + b"\x45" + _f(150.0)
            body += _field(tag, robot)
    if pixels and rng.random() < 0.5:
        body += b"\x41" + struct.pack("<d", 5.0)  # t_capture_camera, not read
    return _field(0x0A, body)


def mutated(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    kind = rng.randrange(4)
    if kind == 0 and b:
        b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
    elif kind == 1:
        del b[rng.randrange(len(b) + 1) :]
    elif kind == 2:
        b += b"\x12\x00"  # an empty geometry after the detection
    else:
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.randbytes(rng.randint(1, 4))
    return bytes(b)


def protobuf_views(payload: bytes) -> Any:
    """The detection frame as protobuf reads it, in the fast path's terms."""
    det = parse_wrapper(payload).detection
    merger = CameraMerger()
    got: dict[str, Any] = {}

    def take(cam: Any, t: Any, yellow: Any, blue: Any, balls: Any, received: Any) -> None:
        got["views"] = (cam, t, list(yellow), list(blue), balls)

    merger.add_views = take  # type: ignore[method-assign]
    merger.add(det)
    return got["views"]


def test_detection_frames_read_from_their_bytes_are_what_protobuf_reads() -> None:
    rng = random.Random(22)
    fast = {False: 0, True: 0}
    for k in range(3000):
        payload = vision_payload(rng, pixels=k % 2 == 1)
        if k % 3 == 2:
            payload = mutated(payload, rng)
        views = detection_views(payload)
        if views is None:
            continue
        fast[k % 2 == 1] += 1
        cam, t, yellow, blue, balls = views
        assert bits((cam, t, list(yellow), list(blue), balls)) == bits(protobuf_views(payload))
    # SSL-Vision's layouts, with and without pixels, are read directly.
    assert fast[False] > 150 and fast[True] > 150, fast


# -- logs --------------------------------------------------------------------------------------


def irregular_records(seed: int, seconds: float = 6.0) -> list[tuple[int, int, bytes]]:
    """Three cameras on two clocks, overlapping; robots occluded, seen twice in one frame, with
    any confidence, without orientation or id; several balls; cards and changing commands."""
    rng = random.Random(seed)
    out: list[tuple[int, int, bytes]] = []
    offsets = (0.0, 0.0, 0.2)
    robots = [
        (color, rid, rng.uniform(-5, 5), rng.uniform(-4, 4))
        for color in ("y", "b")
        for rid in rng.sample(range(16), 13)
    ]
    commands = ("STOP", "NORMAL_START", "BALL_PLACEMENT_BLUE", "DIRECT_FREE_YELLOW")
    for k in range(int(seconds * 60)):
        t = k / 60
        if k % 6 == 0:
            payload = referee(
                commands[(k // 90) % len(commands)],
                counter=k // 90,
                blue_positive=(k // 200) % 2 == 0,
                yellow_cards=(k // 120) % 3,
                placement=(1.0, -2.0),
            )
            out.append((START_NS + round(t * 1e9), MESSAGE_REFEREE_2013, payload))
        for cam in range(3):
            if rng.random() < 0.05 or (cam == 1 and 2.0 < t < 2.6):
                continue
            w = pb.SSL_WrapperPacket()
            d = w.detection
            d.frame_number, d.t_capture, d.t_sent, d.camera_id = k, t + offsets[cam], t, cam
            for color, rid, x0, y0 in robots:
                x = x0 + math.sin(0.5 * t + rid)
                y = y0 + math.cos(0.7 * t + rid)
                if (cam == 0 and x > 0.5) or (cam == 1 and x < -0.5) or rng.random() < 0.1:
                    continue
                for _ in range(2 if rng.random() < 0.05 else 1):
                    r = (d.robots_yellow if color == "y" else d.robots_blue).add()
                    r.confidence = rng.choice([0.9, 0.0, 1.0, rng.random()])
                    if rng.random() > 0.01:
                        r.robot_id = rid
                    r.x, r.y = x * 1000 + rng.gauss(0, 5), y * 1000 + rng.gauss(0, 5)
                    if rng.random() > 0.03:
                        r.orientation = math.remainder(t + rid, math.tau)
            for j in range(rng.choice([0, 1, 1, 2])):
                d.balls.add(confidence=rng.random(), x=3000 * math.sin(t) + j * 90, y=-500.0, z=0.0)
            received = START_NS + round((t + 0.002 * cam + rng.uniform(0, 0.003)) * 1e9)
            out.append((received, MESSAGE_VISION_2014, w.SerializeToString()))
    return out


def write(path: Path, recs: list[tuple[int, int, bytes]], *, plain: bool) -> None:
    """Writes the records; ``plain``: every vision payload given one more (unknown, empty)
    wrapper field, which protobuf skips and the fast path does not take."""
    with LogWriter(path) as w:
        for ts, mtype, payload in recs:
            if plain and mtype == MESSAGE_VISION_2014:
                payload += b"\xa2\x06\x00"
            w.write(ts, mtype, payload)


@pytest.mark.parametrize(
    "name",
    ["synthetic", "synthetic-two-cameras", "irregular-1", "irregular-2"],
)
def test_worlds_from_the_fast_path_are_those_of_the_plain_path(tmp_path: Path, name: str) -> None:
    if name == "synthetic":
        recs = list(records(Synth(duration=8.0, seed=4, switch_sides_at=5.0)))
    elif name == "synthetic-two-cameras":
        recs = list(records(Synth(duration=5.0, cameras=2, seed=9, noise_mm=0.0)))
    else:
        recs = irregular_records(int(name[-1]))
    fast, plain = tmp_path / "fast.log", tmp_path / "plain.log"
    write(fast, recs, plain=False)
    write(plain, recs, plain=True)
    vision = [p for _ts, mtype, p in recs if mtype == MESSAGE_VISION_2014]
    taken = sum(detection_views(p) is not None for p in vision)
    assert taken > len(vision) // 4  # the fast log is read by the fast path too
    for options in ({"us": "yellow"}, {"us": "blue", "rate": 25.0, "start": 1.3}):
        with MatchLog.open(fast) as a, MatchLog.open(plain) as b:
            got = [bits(f) for f in a.frames(**options)]
            want = [bits(f) for f in b.frames(**options)]
            assert len(got) == len(want) > 20
            for i, (x, y) in enumerate(zip(got, want, strict=True)):
                assert x == y, f"frame {i} differs ({options})"
            # Same refusals and skips, at the same records (the plain log's offsets are later).
            assert [p.message for p in a.problems] == [p.message for p in b.problems]


def test_the_live_path_merges_as_the_log_path(tmp_path: Path) -> None:
    """The live feed adds protobuf frames; a log adds the same frames read from their bytes."""
    a, b = CameraMerger(), CameraMerger()
    fast = 0
    for ts, mtype, payload in irregular_records(3, seconds=3.0):
        if mtype != MESSAGE_VISION_2014:
            continue
        received = (ts - START_NS) * 1e-9
        views = detection_views(payload)
        fast += views is not None
        note_a = a.add(parse_wrapper(payload).detection, received)
        note_b = (
            b.add_views(*views, received)
            if views is not None
            else b.add(parse_wrapper(payload).detection, received)
        )
        assert note_a == note_b
        assert bits(a.snapshot()) == bits(b.snapshot())
    assert fast > 100


def test_the_live_feed_reads_the_bytes_as_protobuf_would(monkeypatch: pytest.MonkeyPatch) -> None:
    """``serve --live`` reads SSL-Vision's frames from their bytes too: a feed given the same
    packets at the same moments gives the same frames, bit for bit, as one made to parse every
    packet with protobuf; damaged packets are refused alike and counted alike."""
    from rolecall.rules.sources import live, vision

    class Clock:
        t = 1000.0

        def monotonic(self) -> float:
            return self.t

    clock = Clock()
    monkeypatch.setattr(live, "time", clock)
    packets = [
        p for _, mtype, p in irregular_records(4, seconds=3.0) if mtype == MESSAGE_VISION_2014
    ]
    rng = random.Random(9)
    packets = [p[: rng.randrange(len(p))] if k % 37 == 0 else p for k, p in enumerate(packets)]

    def run(plain: bool) -> tuple[list[Any], Any]:
        if plain:
            monkeypatch.setattr(vision, "detection_views", lambda payload: None)
        else:
            monkeypatch.setattr(vision, "detection_views", detection_views)
        clock.t = 1000.0
        feed = live.LiveFeed()
        out = []
        for k, payload in enumerate(packets):
            clock.t = 1000.0 + k / 240
            frame = feed.feed("vision", payload, sender="10.0.0.9:10006")
            out.append(None if frame is None else bits((frame.world, frame.snapshot)))
        return out, (feed.stats.vision, feed.stats.refused, dict(feed.stats.reasons))

    fast, plain = run(plain=False), run(plain=True)
    assert fast == plain
    assert sum(f is not None for f in fast[0]) > 100
    assert sum(1 for p in packets if detection_views(p) is not None) > 100  # the bytes path ran


# -- what the merge does -----------------------------------------------------------------------


def frame(t: float, cam: int, robots: list[tuple[int, float, float, float, float]]) -> bytes:
    w = pb.SSL_WrapperPacket()
    d = w.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = round(t * 60), t, t, cam
    for rid, conf, x, y, o in robots:
        d.robots_yellow.add(confidence=conf, robot_id=rid, x=x * 1000, y=y * 1000, orientation=o)
    return w.SerializeToString()


def test_two_cameras_views_hold_and_velocity(tmp_path: Path) -> None:
    """Robot 1 seen by two cameras (0.9 at x, 0.3 at x + 0.06) moves at 1 m/s along x; robot 2
    is seen by camera 0 only until 1.0 s."""
    path = tmp_path / "two.log"
    with LogWriter(path) as w:
        for k in range(120):
            t = k / 60
            x = -1.0 + t
            for cam, conf, dx, o in ((0, 0.9, 0.0, 0.5), (1, 0.3, 0.06, -0.5)):
                robots = [(1, conf, x + dx, 2.0, o)]
                if cam == 0 and t < 1.0:
                    robots.append((2, 0.8, 3.0, -1.0, 0.1))
                w.write(
                    START_NS + round((t + 0.001 * cam) * 1e9),
                    MESSAGE_VISION_2014,
                    frame(t, cam, robots),
                )
    with MatchLog.open(path) as log:
        frames = {round(f.t * 60): f for f in log.frames(us="yellow")}
    c1, c2 = struct.unpack("<ff", struct.pack("<ff", 0.9, 0.3))
    for k in (30, 60, 90):
        r = frames[k].snapshot.yellow[1]
        # The frame at k/60 s holds camera 0's frame of then and camera 1's of 1/60 s before.
        x1 = struct.unpack("<f", struct.pack("<f", (-1.0 + k / 60) * 1000))[0] * 0.001
        x2 = struct.unpack("<f", struct.pack("<f", (-1.0 + (k - 1) / 60 + 0.06) * 1000))[0] * 0.001
        assert r.x == pytest.approx((c1 * x1 + c2 * x2) / (c1 + c2), abs=1e-9)
        assert abs(r.x - (x1 + x2) / 2) > 0.01  # weighted, not a plain mean
        assert r.orientation == pytest.approx(0.5)  # the most confident camera's
        assert r.vx == pytest.approx(1.0, abs=1e-3) and r.vy == pytest.approx(0.0, abs=1e-6)
    assert 2 in frames[60].snapshot.yellow  # unseen for ~1/60 s: held
    assert 2 in frames[73].snapshot.yellow  # 0.2 s: still held
    assert 2 not in frames[80].snapshot.yellow  # past 0.25 s: gone
    world = frames[60].world
    assert [r.id for r in world.us.robots] == [1, 2]
