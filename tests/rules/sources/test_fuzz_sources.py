"""Fuzzing game logs and live packets: mutations of valid ones never crash, stretch, empty or
stall anything.

Log records (headers, payloads, times, the index record; plain and gzip) and live packets
(vision, tracker, referee) are mutated the way damage and attacks do: flipped bytes, random
values written over header fields and times, cut short, stretches of junk inserted, records
repeated or swapped. Whatever comes in, a log opens (or is refused with ``LogFormatError``), is
no longer than its records say, and every world read from it holds at most a team of robots per
side, on the field, at robot speeds; a live feed never raises, and once valid packets follow the
board shows what they say. The campaign here is sized for CI (well under a minute);
``python tests/fuzz_long.py --sources`` runs the same checks on many more inputs with a fresh
seed and prints the figures.
"""

from __future__ import annotations

import gzip
import math
import random
import struct
from collections.abc import Callable
from pathlib import Path

from rolecall.rules.sources import LogWriter, MatchLog
from rolecall.rules.sources.live import Endpoint, LiveFeed
from rolecall.rules.sources.records import RECORD, LogFormatError
from rolecall.rules.sources.synth import START_NS, Synth, records
from rolecall.rules.sources.vision import MAX_SPEED

SYNTH = Synth(duration=3.0, cameras=2, tracker=True)


def base_log(tmp: Path, *, index: bool) -> bytes:
    path = tmp / f"base{'-indexed' if index else ''}.log"
    with LogWriter(path, index=index) as w:
        for ts, mtype, payload in records(SYNTH):
            w.write(ts, mtype, payload)
    return path.read_bytes()


def record_offsets(data: bytes) -> list[int]:
    out, pos = [], 16
    while pos + 16 <= len(data):
        _ts, mtype, size = RECORD.unpack_from(data, pos)
        if mtype == 6 or size < 0:
            break
        out.append(pos)
        pos += 16 + size
    return out


def mutate_log(data: bytes, rng: random.Random) -> bytes:
    """One to three kinds of damage at random places."""
    b = bytearray(data)
    offs = record_offsets(data)
    for _ in range(rng.randint(1, 3)):
        kind = rng.randrange(9)
        inside = [x for x in offs if x + 16 < len(b)]
        if not inside:
            break
        o = rng.choice(inside)
        if kind == 0:  # flipped bytes anywhere
            for _ in range(rng.randint(1, 8)):
                i = rng.randrange(16, len(b))
                b[i] ^= 1 << rng.randrange(8)
        elif kind == 1:  # a header field overwritten
            field = rng.choice([(0, ">q"), (8, ">i"), (12, ">i")])
            value = rng.choice([0, -1, 1, 2**31 - 1, -(2**31), rng.getrandbits(31)])
            if field[1] == ">q":
                value = rng.choice([0, -1, 2**62, START_NS + rng.getrandbits(50), 2**63 - 1])
            struct.pack_into(field[1], b, o + field[0], value)
        elif kind == 2:  # cut short
            del b[rng.randrange(16, len(b)) :]
        elif kind == 3:  # junk inserted
            b[o:o] = rng.randbytes(rng.randint(1, 5000))
        elif kind == 4:  # a record repeated
            size = RECORD.unpack_from(b, o)[2] if o + 16 <= len(b) else 0
            b[o:o] = b[o : o + 16 + max(0, size)]
        elif kind == 5:  # zeros over a stretch
            n = rng.randint(1, 4000)
            b[o : o + n] = bytes(min(n, len(b) - o))
        elif kind == 6:  # a payload byte set to anything
            if o + 17 < len(b):
                b[rng.randrange(o + 16, min(len(b), o + 200))] = rng.randrange(256)
        elif kind == 7:  # the index record's tail
            i = rng.randrange(max(16, len(b) - 64), len(b))
            b[i] = rng.randrange(256)
        else:  # two records swapped
            p = rng.choice(inside)
            if o != p and max(o, p) + 16 <= len(b):
                lo, hi = sorted((o, p))
                s1 = RECORD.unpack_from(b, lo)[2]
                if s1 >= 0 and lo + 16 + s1 <= hi:
                    first = bytes(b[lo : lo + 16 + s1])
                    del b[lo : lo + 16 + s1]
                    b[hi - len(first) : hi - len(first)] = first
    return bytes(b)


def check_log(path: Path, duration: float) -> str:
    """Opens and reads a (damaged) log; an AssertionError if a property breaks."""
    try:
        log = MatchLog.open(path)
    except LogFormatError:
        return "refused"
    with log:
        assert log.duration <= duration + 1.0, f"stretched to {log.duration} s"
        assert math.isfinite(log.duration) and log.duration >= 0
        hx = log.field.half_length + log.field.boundary + 1e-9
        hy = log.field.half_width + log.field.boundary + 1e-9
        for f in log.frames(rate=4):
            for team in (f.world.us, f.world.them):
                assert len(team.all_robots) <= log.field.max_robots
                for r in team.all_robots:
                    assert abs(r.pos.x) <= hx and abs(r.pos.y) <= hy, r
                    assert r.vel.norm <= MAX_SPEED * 1.0001, r
                    assert r.orientation is None or math.isfinite(r.orientation)
            ball = f.world.ball
            assert math.isfinite(ball.vel.x) and math.isfinite(ball.vel.y)
    return "damaged" if log.problems else "clean"


def log_campaign(
    n: int, seed: int, tmp: Path, report: Callable[[str], None] | None = None
) -> dict[str, int]:
    rng = random.Random(seed)
    plain, indexed = base_log(tmp, index=False), base_log(tmp, index=True)
    outcomes: dict[str, int] = {}
    for k in range(n):
        data = mutate_log(indexed if k % 2 else plain, rng)
        path = tmp / (f"f{k}.log.gz" if k % 3 == 0 else f"f{k}.log")
        path.write_bytes(gzip.compress(data, compresslevel=1) if k % 3 == 0 else data)
        try:
            end = check_log(path, SYNTH.duration)
        except AssertionError as exc:
            raise AssertionError(f"mutant {k} (seed {seed}) breaks a property: {exc}") from None
        outcomes[end] = outcomes.get(end, 0) + 1
        if report is not None:
            report(end)
        path.unlink()
    return outcomes


def test_mutated_logs_never_crash_stretch_or_empty(tmp_path: Path) -> None:
    outcomes = log_campaign(100, seed=2023, tmp=tmp_path)
    assert sum(outcomes.values()) == 100
    assert outcomes.get("damaged", 0) >= 50, outcomes  # the mutations do damage


# -- live packets -----------------------------------------------------------------------------


def live_packets() -> list[tuple[str, bytes]]:
    out: list[tuple[str, bytes]] = []
    for _ts, mtype, payload in records(SYNTH):
        kind = {3: "referee", 4: "vision", 5: "tracker"}[mtype]
        out.append((kind, payload))
    return out


def mutate_packet(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    kind = rng.randrange(5)
    if kind == 0 and b:
        for _ in range(rng.randint(1, 6)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
    elif kind == 1:
        del b[rng.randrange(len(b) + 1) :]
    elif kind == 2:
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.randbytes(rng.randint(1, 40))
    elif kind == 3 and b:
        b[rng.randrange(len(b))] = rng.randrange(256)
    else:
        b = bytearray(rng.randbytes(rng.randint(0, 60)))
    return bytes(b)


def live_campaign(n: int, seed: int) -> tuple[int, int]:
    """``n`` mutants among a game's packets, on a vision feed and on a tracker feed; returns
    (packets refused, restarts)."""
    rng = random.Random(seed)
    packets = live_packets()
    refused = restarts = 0
    for tracker in (False, True):
        where = Endpoint("127.0.0.1", 0) if tracker else None
        clean, hostile = LiveFeed(tracker=where), LiveFeed(tracker=where)
        per = max(1, n // len(packets) + 1)
        sent = 0
        tail = len(packets) - 130  # the last ~1 s of the game comes clean
        for i, (kind, data) in enumerate(packets):
            clean.feed(kind, data)
            if i < tail and sent < n:
                for _ in range(per):
                    k2, d2 = rng.choice(packets)
                    hostile.feed(k2, mutate_packet(d2, rng), sender="fuzz")
                    sent += 1
            hostile.feed(kind, data)
        a, b = clean.latest_world(), hostile.latest_world()
        assert a is not None and b is not None
        assert len(b.us.all_robots) == len(a.us.all_robots), "the valid packets show the game"
        assert len(b.them.all_robots) == len(a.them.all_robots)
        refused += hostile.stats.refused
        restarts += hostile.stats.restarts
    return refused, restarts


def test_mutated_live_packets_never_crash_or_stall_the_feed() -> None:
    refused, _restarts = live_campaign(3000, seed=7)
    assert refused > 300
