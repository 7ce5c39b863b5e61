"""Hostile game logs and live packets: nothing in a record or a packet empties the teams, stalls
the feed or stretches a match; every damage is dropped and reported (byte offset or packet)."""

from __future__ import annotations

import gzip
import io
import math
import struct
from pathlib import Path

import pytest
from rolecall.app.cli import main
from rolecall.rules import DIVISION_A, World
from rolecall.rules.sources import LogWriter, MatchLog
from rolecall.rules.sources.live import LiveFeed
from rolecall.rules.sources.records import (
    INDEX_MARKER,
    MESSAGE_REFEREE_2013,
    MESSAGE_VISION_2014,
    RECORD,
)
from rolecall.rules.sources.ssl_log_pb2 import SSL_WrapperPacket
from rolecall.rules.sources.synth import START_NS, Synth, records, referee_packet
from rolecall.rules.sources.vision import MAX_CAMERA, MAX_SPEED, REBASE_FRAMES, CameraMerger

HOUR_NS = 3600 * 10**9


def write(path: Path, recs: list[tuple[int, int, bytes]], *, index: bool = False) -> Path:
    with LogWriter(path, index=index) as w:
        for ts, mtype, payload in recs:
            w.write(ts, mtype, payload)
    return path


def synth_records(seconds: float = 4.0, **kw: object) -> list[tuple[int, int, bytes]]:
    return list(records(Synth(duration=seconds, **kw)))  # type: ignore[arg-type]


def offsets(data: bytes) -> list[int]:
    out, pos = [], 16
    while pos + 16 <= len(data):
        _ts, mtype, size = RECORD.unpack_from(data, pos)
        if mtype == 6:
            break
        out.append(pos)
        pos += 16 + size
    return out


def robots_seen(world: World) -> int:
    return len(world.us.all_robots) + len(world.them.all_robots)


def detection(t: float, cam: int = 0, robots: int = 11, **robot: object) -> bytes:
    w = SSL_WrapperPacket()
    d = w.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = 1, t, t, cam
    for i in range(robots):
        d.robots_yellow.add(confidence=0.9, robot_id=i, x=-3000.0 + 100 * i, y=0.0, orientation=0.5)
    if robot:
        d.robots_blue.add(**robot)  # type: ignore[arg-type]
    d.balls.add(confidence=0.9, x=0.0, y=0.0)
    return w.SerializeToString()


# -- game logs --------------------------------------------------------------------------------


def test_an_index_record_pointing_inside_its_own_header_is_refused_and_the_file_scanned(
    tmp_path: Path,
) -> None:
    path = write(tmp_path / "m.log", synth_records(2.0), index=True)
    data = bytearray(path.read_bytes())
    length = struct.unpack(">q", data[-15:-7])[0]
    idx_start = len(data) - length
    last = len(data) - 15 - 8  # the last offset of the index's list
    data[last : last + 8] = struct.pack(">q", idx_start - 8)  # within 16 bytes of the index
    path.write_bytes(bytes(data))
    with MatchLog.open(path) as log:
        assert not log.index.used_index_record
        assert any("index record" in p.message and "scanned" in p.message for p in log.problems)
        assert 1.9 < log.duration < 2.1
        assert robots_seen(log.world_at(1.0)) == 22


def test_records_a_day_apart_are_damage_not_a_two_day_match(tmp_path: Path) -> None:
    ref = referee_packet(0.0, Synth()).SerializeToString()
    path = write(
        tmp_path / "m.log",
        [(START_NS + k * 23 * HOUR_NS, MESSAGE_REFEREE_2013, ref) for k in range(3)],
    )
    with MatchLog.open(path) as log:
        assert log.duration == 0.0
        dropped = [p for p in log.problems if "dropped as damaged" in p.message]
        assert [p.offset for p in dropped] == offsets(path.read_bytes())[1:]


def test_the_index_records_times_are_checked_too(tmp_path: Path) -> None:
    recs = synth_records(2.0)
    ts, mtype, payload = recs[40]
    recs[40] = (ts + 23 * HOUR_NS, mtype, payload)
    path = write(tmp_path / "m.log", recs, index=True)
    with MatchLog.open(path) as log:
        assert not log.index.used_index_record
        assert any("receive times jump" in p.message for p in log.problems)
        assert 1.9 < log.duration < 2.1
        assert [p.offset for p in log.problems if "damaged" in p.message] == [
            offsets(path.read_bytes())[40]
        ]


def test_two_corrupted_bytes_in_a_gz_do_not_make_a_long_match(tmp_path: Path) -> None:
    plain = write(tmp_path / "m.log", synth_records(10.0))
    data = bytearray(plain.read_bytes())
    at = offsets(bytes(data))[500]
    data[at + 1] ^= 0x5A  # the high bytes of one receive time
    data[at + 2] ^= 0xA5
    path = tmp_path / "m.log.gz"
    path.write_bytes(gzip.compress(bytes(data)))
    with MatchLog.open(path) as log:
        assert 9.9 < log.duration < 10.1
        assert [p.offset for p in log.problems if "damaged" in p.message] == [at]
        assert robots_seen(log.world_at(6.0)) == 22


def test_a_real_recording_gap_is_kept_and_reported(tmp_path: Path) -> None:
    first = synth_records(2.0)
    later = [(ts + 300 * 10**9, m, p) for ts, m, p in synth_records(2.0)]
    path = write(tmp_path / "m.log", first + later)
    with MatchLog.open(path) as log:
        assert 301.9 < log.duration < 302.1
        gaps = [p for p in log.problems if "recording gap" in p.message]
        assert len(gaps) == 1 and gaps[0].offset == offsets(path.read_bytes())[len(first)]
        assert robots_seen(log.world_at(301.0)) == 22


def test_a_clock_that_steps_back_is_shifted_out_not_frozen(tmp_path: Path) -> None:
    first = synth_records(2.0)
    later = [(ts - HOUR_NS, m, p) for ts, m, p in synth_records(2.0)]
    path = write(tmp_path / "m.log", first + later)
    with MatchLog.open(path) as log:
        assert 3.9 < log.duration < 4.1
        assert any("jumps back" in p.message for p in log.problems)
        assert robots_seen(log.world_at(3.5)) == 22


def test_one_frame_captured_at_1e300_does_not_empty_the_teams(tmp_path: Path) -> None:
    recs = synth_records(4.0)
    i = next(
        k for k, (ts, m, _) in enumerate(recs) if m == MESSAGE_VISION_2014 and ts > START_NS + 2e9
    )
    bad = SSL_WrapperPacket.FromString(recs[i][2])
    bad.detection.t_capture = 1e300
    recs.insert(i, (recs[i][0], MESSAGE_VISION_2014, bad.SerializeToString()))
    path = write(tmp_path / "m.log", recs)
    with MatchLog.open(path) as log:
        for f in log.frames(start=1.5, end=3.0, rate=30):
            assert robots_seen(f.world) == 22, f.t
        refused = [p for p in log.problems if "impossible" in p.message]
        assert [p.offset for p in refused] == [offsets(path.read_bytes())[i]]


def test_a_bad_position_neither_flies_a_robot_nor_breaks_a_cut(tmp_path: Path) -> None:
    recs = synth_records(4.0, cameras=1)
    for k, (ts, m, payload) in enumerate(recs):
        if m == MESSAGE_VISION_2014 and ts > START_NS + 2e9:
            w = SSL_WrapperPacket.FromString(payload)
            if w.HasField("detection"):
                w.detection.robots_blue[3].x = -1e13  # mm: out of this world
                w.detection.robots_blue[4].x += 3000.0  # a 3 m jump, within the field
                recs[k] = (ts, m, w.SerializeToString())
                break
    path = write(tmp_path / "m.log", recs)
    with MatchLog.open(path) as log:
        for f in log.frames(start=1.8, end=2.4, rate=60):
            for r in f.world.us.all_robots + f.world.them.all_robots:
                assert r.vel.norm <= MAX_SPEED * 1.0001 and math.isfinite(r.pos.x)
        assert any("off the field skipped" in p.message for p in log.problems)
    out = tmp_path / "moment.yaml"
    assert main(["cut", "--log", str(path), "--at", "2.02", "--no-expect", "-o", str(out)]) == 0
    assert out.exists()


def test_corrupt_headers_in_a_gz_are_read_past_in_bulk(tmp_path: Path) -> None:
    """Every 20th header broken: each is skipped to the next record, nothing else is lost."""
    data = bytearray(write(tmp_path / "m.log", synth_records(10.0)).read_bytes())
    offs = offsets(bytes(data))
    broken = offs[5::20]
    for o in broken:
        data[o + 8 : o + 16] = b"\xff" * 8
    path = tmp_path / "m.log.gz"
    path.write_bytes(gzip.compress(bytes(data)))
    with MatchLog.open(path) as log:
        corrupt = [p.offset for p in log.problems if "corrupt record header" in p.message]
        assert corrupt == broken[: len(corrupt)]
        assert len(corrupt) + log.index.more_problems >= len(broken) - 1
        assert 9.9 < log.duration < 10.1


@pytest.mark.parametrize("filler", [b"\0", b"\xff", bytes(range(256))])
def test_megabytes_of_filler_after_a_few_records_end_the_reading(
    tmp_path: Path, filler: bytes
) -> None:
    """Zeros are blank records (skipped, as the format says); other filler is one corrupt
    header, and nothing valid after it."""
    data = write(tmp_path / "m.log", synth_records(0.5)).read_bytes()
    path = tmp_path / "m.log.gz"
    path.write_bytes(gzip.compress(data + filler * ((4 << 20) // len(filler))))
    with MatchLog.open(path) as log:
        assert 0.45 < log.duration < 0.6
        if filler != b"\0":
            assert [p.message for p in log.problems][-1].endswith(
                "the rest of the file is not read"
            )


def test_the_cli_reports_a_damaged_index_in_a_line_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path / "m.log", synth_records(1.0), index=True)
    data = bytearray(path.read_bytes())
    data[-15:-7] = struct.pack(">q", 10**15)  # an index length beyond the file
    path.write_bytes(bytes(data))
    assert main(["analyze", "--log", str(path), "--rate", "2"]) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert data.endswith(INDEX_MARKER)


def test_the_match_panel_says_when_indexing_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rolecall.app.games import match_source
    from rolecall.app.games.match_panel import match_status
    from rolecall.app.games.match_source import MatchPlayer

    def broken(*_a: object, **_k: object) -> MatchLog:
        raise IndexError("index 40 is out of bounds")

    monkeypatch.setattr(match_source.MatchLog, "open", broken)

    class Board:
        world = World(field=DIVISION_A)

    path = write(tmp_path / "m.log", synth_records(0.5))
    player = MatchPlayer(Board(), path, stream=io.StringIO())  # type: ignore[arg-type]
    player.start()
    player.wait_ready(10)
    assert player.status == "failed"
    status = match_status(player)
    assert "could not be opened" in status and "IndexError" in status
    assert "Indexing" not in status


# -- the live feed ----------------------------------------------------------------------------


def feed_vision(feed: LiveFeed, packets: list[bytes]) -> None:
    for p in packets:
        feed.feed("vision", p, sender="10.0.0.9:10006")


def test_a_live_packet_captured_at_1e300_is_refused_and_the_board_keeps_its_robots() -> None:
    feed = LiveFeed()
    feed_vision(feed, [detection(100 + k / 60) for k in range(10)])
    feed_vision(feed, [detection(1e300)])
    feed_vision(feed, [detection(100 + k / 60) for k in range(10, 20)])
    world = feed.latest_world()
    assert world is not None and len(world.us.all_robots) == 11
    assert feed.stats.refused == 1 and feed.stats.reasons == {"time off its clock": 1}
    assert "impossible" in feed.stats.problems[-1] and "10.0.0.9:10006" in feed.stats.problems[-1]


def test_a_vision_clock_that_goes_back_restarts_tracking_and_says_so() -> None:
    feed = LiveFeed()
    feed_vision(feed, [detection(500 + k / 60) for k in range(30)])
    feed_vision(feed, [detection(k / 60, robots=5) for k in range(REBASE_FRAMES + 5)])
    assert feed.stats.restarts == 1
    assert any("tracking restarted" in n for n in feed.stats.notices)
    world = feed.latest_world()
    assert world is not None and len(world.us.all_robots) == 5  # the new game, not a freeze


def test_forged_camera_ids_cost_nothing_lasting() -> None:
    feed = LiveFeed()
    feed_vision(feed, [detection(1.0 + k * 1e-4, cam=16 + k) for k in range(2000)])
    assert feed.stats.reasons == {"camera id out of range": 2000}
    merger = feed._merger
    assert isinstance(merger, CameraMerger) and not merger._cams
    # cameras 0..15 once, then only camera 0 for two seconds: the others are forgotten
    feed_vision(feed, [detection(10.0, cam=c) for c in range(MAX_CAMERA + 1)])
    feed_vision(feed, [detection(10.0 + k / 60, cam=0) for k in range(1, 130)])
    assert set(merger._cams) == {0}


def test_a_live_robot_without_id_is_skipped_and_reported_with_the_packet() -> None:
    feed = LiveFeed()
    feed_vision(feed, [detection(1.0)])
    feed_vision(feed, [detection(1.02, confidence=0.9, x=1000.0, y=0.0)])  # blue, no robot_id
    world = feed.latest_world()
    assert world is not None and world.them.all_robots == ()
    assert feed.stats.reasons == {"robot without robot_id": 1}
    assert "(no. 2)" in feed.stats.problems[-1] and "without robot_id" in feed.stats.problems[-1]
