"""Official SSL game logs in, rolecall worlds out.

Every log here is written by the test itself in the league's format: the framing by hand
(``struct``, big-endian, as the format description says), the payloads with the protobuf
classes generated from ``rules/sources/ssl_log.proto``. Damaged files (a truncated last record,
an unknown message type, a corrupted payload or header) must be read past and reported with
their byte offset, never crash the reader.
"""

from __future__ import annotations

import gzip
import json
import math
import struct
from pathlib import Path

import pytest
from rolecall.rules import DIVISION_A, DIVISION_B, load_playbook, load_scenario
from rolecall.rules.review.logs import format_time, parse_time
from rolecall.rules.sources import LogFormatError, LogWriter, MatchLog, command_for
from rolecall.rules.sources.gzseek import GzipReader
from rolecall.rules.sources.synth import CARDED, Synth, truth, write_log
from rolecall.rules.testing.check import run_scenario

from tests.rules.sources.packets import ROBOTS, detection, geometry, referee, tracker
from tests.support import rolecall

T0 = 1_700_000_000 * 10**9  # receive time of the first record, ns


def header() -> bytes:
    return b"SSL_LOG_FILE" + struct.pack(">i", 1)


def record(t: float, mtype: int, payload: bytes) -> bytes:
    """One record: int64 receive time (ns), int32 type, int32 size, all big-endian."""
    return struct.pack(">qii", T0 + round(t * 1e9), mtype, len(payload)) + payload


def index_record(offsets: list[int]) -> bytes:
    """The index record as ssl-go-tools writes it: offsets, the record's length, INDEXED."""
    body = struct.pack(f">{len(offsets)}q", *offsets)
    length = 16 + len(body) + 8 + 7
    return struct.pack(">qii", 0, 6, len(body) + 15) + body + struct.pack(">q", length) + b"INDEXED"


def match_records(duration: float = 2.0) -> list[bytes]:
    """Two cameras (x < 0 and x > 0), referee at 10 Hz, geometry, one of every record type."""
    out = [record(0.0, 3, referee("STOP")), record(0.001, 4, geometry())]
    n = int(duration * 60)
    for k in range(n):
        t = k / 60
        left = {key: p for key, p in ROBOTS.items() if p[0] <= 0.1}
        right = {key: p for key, p in ROBOTS.items() if p[0] >= -0.1}
        out.append(record(t + 0.002, 4, detection(t, 0, left, ball=(-1.0, 0.5))))
        out.append(record(t + 0.003, 4, detection(t + 0.001, 1, right)))
        if k % 6 == 0:
            cmd = "STOP" if t < duration / 2 else "DIRECT_FREE_BLUE"
            out.append(record(t + 0.004, 3, referee(cmd, counter=int(t >= duration / 2))))
        if k == 10:
            out.append(record(t + 0.005, 0, b""))  # blank: skipped
            out.append(record(t + 0.005, 2, detection(t, 2, {})))  # legacy vision 2010
            out.append(record(t + 0.006, 1, referee("STOP")))  # "unknown": a referee message
    return out


def write(path: Path, records: list[bytes], *, index: bool = False, gz: bool = False) -> Path:
    data = bytearray(header())
    offsets = []
    for r in records:
        offsets.append(len(data))
        data += r
    if index:
        data += index_record(offsets)
    path.write_bytes(gzip.compress(bytes(data)) if gz else bytes(data))
    return path


# -- the framing ---------------------------------------------------------------------------------


def test_a_log_with_every_record_type_reads(tmp_path: Path) -> None:
    path = write(tmp_path / "match.log", match_records())
    with MatchLog.open(path) as log:
        assert log.problems == []
        counts = log.counts()
        assert counts["vision"] == 2 * 120 + 1 and counts["referee"] == 21
        assert counts["blank"] == counts["unknown"] == counts["vision 2010"] == 1
        assert log.field is DIVISION_A
        assert log.team_names() == {"yellow": "Yellowstone", "blue": "Bluebirds"}
        assert [(round(c.t, 3), c.command) for c in log.commands()] == [
            (0.0, "STOP"),
            (1.004, "DIRECT_FREE_BLUE"),
        ]
        assert log.source == "vision"
        assert math.isclose(log.duration, 119 / 60 + 0.003, abs_tol=1e-6)  # the last camera frame


@pytest.mark.parametrize("gz", [False, True], ids=["plain", "gzip"])
@pytest.mark.parametrize("index", [False, True], ids=["scanned", "indexed"])
def test_gzip_and_index_record_read_the_same_match(tmp_path: Path, gz: bool, index: bool) -> None:
    plain = write(tmp_path / "plain.log", match_records())
    other = write(tmp_path / ("o.log.gz" if gz else "o.log"), match_records(), index=index, gz=gz)
    with MatchLog.open(plain) as a, MatchLog.open(other) as b:
        assert b.problems == []
        assert b.index.used_index_record == (index and not gz)
        assert b.counts() == a.counts()
        assert [f.world for f in b.frames(start=0.5, end=1.5)] == [
            f.world for f in a.frames(start=0.5, end=1.5)
        ]


def test_the_package_writer_writes_the_official_framing(tmp_path: Path) -> None:
    payloads = [(0.0, 3, referee("HALT")), (0.5, 4, geometry()), (1.0, 42, b"xyz")]
    with LogWriter(tmp_path / "w.log", index=True) as w:
        for t, mtype, p in payloads:
            w.write(T0 + round(t * 1e9), mtype, p)
    by_hand = write(tmp_path / "h.log", [record(*p) for p in payloads], index=True)
    assert (tmp_path / "w.log").read_bytes() == by_hand.read_bytes()


def test_a_truncated_last_record_is_reported_with_its_offset(tmp_path: Path) -> None:
    records = match_records(1.0)
    good = write(tmp_path / "good.log", records)
    size = good.stat().st_size
    cut = tmp_path / "cut.log"
    last = record(1.5, 4, detection(1.5, 0, ROBOTS))
    cut.write_bytes(good.read_bytes() + last[: len(last) - 10])
    for path in (cut, write(tmp_path / "cut.log.gz", [], gz=False)):
        if path.name.endswith(".gz"):
            path.write_bytes(gzip.compress(cut.read_bytes()))
        with MatchLog.open(path) as log:
            (problem,) = log.problems
            assert problem.offset == size
            assert "truncated last record" in problem.message
            assert log.counts()["vision"] == 2 * 60 + 1
            assert len(list(log.frames())) == 60


def test_a_half_header_at_the_end_is_reported(tmp_path: Path) -> None:
    path = write(tmp_path / "m.log", match_records(0.5))
    size = path.stat().st_size
    path.write_bytes(path.read_bytes() + b"\x00\x00\x01")
    with MatchLog.open(path) as log:
        assert [(p.offset, "record header" in p.message) for p in log.problems] == [(size, True)]


def test_unknown_message_types_are_skipped_and_reported_once(tmp_path: Path) -> None:
    records = match_records(0.5)
    first = len(header()) + sum(len(r) for r in records[:5])
    records[5:5] = [record(0.05, 42, b"\x01\x02"), record(0.06, 42, b""), record(0.07, 99, b"x")]
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        msgs = {p.message.split(":")[0]: p.offset for p in log.problems}
        assert msgs["unknown message type 42"] == first
        assert "2 records skipped" in log.problems[0].message
        assert "unknown message type 99" in msgs
        assert log.counts()["type 42"] == 2
        assert len(list(log.frames())) == 30


def test_a_corrupted_payload_is_skipped_and_reported_with_its_offset(tmp_path: Path) -> None:
    records = match_records(1.0)
    bad_vision = 10
    bad_referee = next(i for i, r in enumerate(records) if i > 20 and r[8:12] == b"\0\0\0\x03")
    offsets = [len(header()) + sum(len(r) for r in records[:i]) for i in range(len(records))]
    for i in (bad_vision, bad_referee):
        r = bytearray(records[i])
        r[16:] = b"\xff" * (len(r) - 16)  # the payload, header intact
        records[i] = bytes(r)
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        assert [p.offset for p in log.problems] == [offsets[bad_referee]]
        assert "does not parse as Referee" in log.problems[0].message
        frames = list(log.frames())
        assert len(frames) == 60
        assert [p.offset for p in log.problems] == [offsets[bad_referee], offsets[bad_vision]]
        assert "does not parse as SSL_WrapperPacket" in log.problems[1].message
        list(log.frames())
        assert len(log.problems) == 2, "reading again does not report it twice"


def test_a_corrupted_record_header_is_skipped_to_the_next_record(tmp_path: Path) -> None:
    records = match_records(1.0)
    offsets = [len(header()) + sum(len(r) for r in records[:i]) for i in range(len(records))]
    r = bytearray(records[30])
    r[8:16] = struct.pack(">ii", 7, -5)  # type 7, size -5: not a record
    records[30] = bytes(r)
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        (problem,) = log.problems
        assert problem.offset == offsets[30]
        assert f"skipped {len(records[30])} bytes" in problem.message
        assert len(list(log.frames())) == 60


def test_an_index_record_that_does_not_fit_is_reported_and_the_file_scanned(
    tmp_path: Path,
) -> None:
    records = match_records(0.5)
    data = bytearray(header())
    offsets = []
    for r in records:
        offsets.append(len(data))
        data += r
    offsets[3] += 5  # a wrong offset
    start = len(data)
    (tmp_path / "m.log").write_bytes(bytes(data) + index_record(offsets))
    with MatchLog.open(tmp_path / "m.log") as log:
        assert not log.index.used_index_record
        assert [(p.offset, "index record does not match" in p.message) for p in log.problems] == [
            (start, True)
        ]
        assert log.counts()["vision"] == 61


def test_not_a_log_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "x.log").write_bytes(b"hello world, not a log at all")
    with pytest.raises(LogFormatError, match="does not start with SSL_LOG_FILE"):
        MatchLog.open(tmp_path / "x.log")
    (tmp_path / "v2.log").write_bytes(b"SSL_LOG_FILE" + struct.pack(">i", 2))
    with pytest.raises(LogFormatError, match="version 2"):
        MatchLog.open(tmp_path / "v2.log")
    (tmp_path / "x.log.gz").write_bytes(gzip.compress(b"nope"))
    with pytest.raises(LogFormatError, match="gzip file whose content"):
        MatchLog.open(tmp_path / "x.log.gz")
    with pytest.raises(LogFormatError, match="cannot open"):
        MatchLog.open(tmp_path / "missing.log")


def test_a_truncated_gzip_stream_keeps_what_was_read(tmp_path: Path) -> None:
    path = write(tmp_path / "m.log.gz", match_records(2.0), gz=True)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])
    with MatchLog.open(path) as log:
        assert any("truncated" in p.message for p in log.problems)
        assert 30 < len(list(log.frames())) < 120


def test_gzip_random_access_matches_sequential_reading(tmp_path: Path) -> None:
    import random

    data = bytes(random.Random(1).getrandbits(8) for _ in range(200_000)) * 100  # 20 MB
    (tmp_path / "d.gz").write_bytes(gzip.compress(data, compresslevel=1))
    with open(tmp_path / "d.gz", "rb") as fh:
        r = GzipReader(fh)
        assert r.skip(len(data) + 10) == len(data)
        assert r.checkpoints >= 2
        for pos in (19_000_000, 5, 12_345_678, 8 << 20, 0, len(data) - 3):
            r.seek(pos)
            assert r.read(1000) == data[pos : pos + 1000]


# -- the worlds ----------------------------------------------------------------------------------


def test_cameras_merge_into_one_world_close_to_the_truth(tmp_path: Path) -> None:
    synth = Synth(duration=6.0, noise_mm=2.0)
    write_log(tmp_path / "s.log", synth)
    with MatchLog.open(tmp_path / "s.log") as log:
        for frame in log.frames(start=1.0, end=5.0, rate=5):
            world = frame.world
            # the frame holds what vision captured just before t
            true = truth(frame.snapshot.t, synth)
            for team, color in ((world.us, "yellow"), (world.them, "blue")):
                for r in team.all_robots:
                    x, y, _ = true[(color, r.id)]
                    assert math.hypot(r.pos.x - x, r.pos.y - y) < 0.01, (frame.t, color, r.id)
                assert {r.id for r in team.all_robots} == {rid for (c, rid) in true if c == color}
            bx, by, _ = true[("ball", 0)]
            assert math.hypot(world.ball.pos.x - bx, world.ball.pos.y - by) < 0.01
            # velocities from 0.1 s of merged positions: the synthetic robots move smoothly
            t = frame.snapshot.t
            r3 = world.us.robot(3)
            assert r3 is not None
            a, b = truth(t - 0.05, synth)[("yellow", 3)], truth(t + 0.05, synth)[("yellow", 3)]
            assert math.hypot(r3.vel.x - (b[0] - a[0]) / 0.1, r3.vel.y - (b[1] - a[1]) / 0.1) < 0.1


def test_blue_as_us_on_the_positive_half_is_mirrored(tmp_path: Path) -> None:
    path = write(tmp_path / "m.log", match_records())
    with MatchLog.open(path) as log:
        yellow = log.world_at(1.5, us="yellow")
        blue = log.world_at(1.5, us="Bluebirds")  # a team name works too
    assert yellow.referee == "direct_free_them" and blue.referee == "direct_free_us"
    assert yellow.us.color == "yellow" and blue.us.color == "blue"
    assert yellow.us.keeper_id == 0 and blue.us.keeper_id == 1
    # blue defends positive x in the log: seen by blue, everything turns half a turn
    assert blue.us.robot(1).pos == pytest.approx((-5.5, -0.2), abs=1e-4)  # type: ignore[union-attr]
    assert yellow.us.robot(0).pos == pytest.approx((-5.5, 0.0), abs=1e-4)  # type: ignore[union-attr]
    assert blue.ball.pos == pytest.approx((1.0, -0.5), abs=1e-4)
    assert yellow.them.robot(1).orientation == pytest.approx(0.5)  # type: ignore[union-attr]
    assert blue.us.robot(1).orientation == pytest.approx(0.5 - math.pi)  # type: ignore[union-attr]


def test_sides_follow_the_referee_across_half_time(tmp_path: Path) -> None:
    synth = Synth(duration=8.0, switch_sides_at=4.0)
    write_log(tmp_path / "s.log", synth)
    with MatchLog.open(tmp_path / "s.log") as log:
        for t in (2.0, 6.0):
            for us in ("yellow", "blue"):
                keeper = log.world_at(t, us=us).us.keeper
                assert keeper is not None and keeper.pos.x < -5, (t, us)
        stages = {log.referee_at(t).stage for t in (2.0, 6.0)}  # type: ignore[union-attr]
        assert stages == {"NORMAL_FIRST_HALF", "NORMAL_SECOND_HALF"}


@pytest.mark.parametrize(
    ("command", "us", "expected"),
    [
        ("PREPARE_KICKOFF_YELLOW", "yellow", "prepare_kickoff_us"),
        ("PREPARE_PENALTY_BLUE", "yellow", "prepare_penalty_them"),
        ("DIRECT_FREE_YELLOW", "blue", "direct_free_them"),
        ("INDIRECT_FREE_BLUE", "blue", "indirect_free_us"),
        ("TIMEOUT_YELLOW", "blue", "timeout_them"),
        ("BALL_PLACEMENT_BLUE", "blue", "ball_placement_us"),
        ("GOAL_YELLOW", "yellow", "stop"),
        ("FORCE_START", "blue", "force_start"),
        ("HALT", "yellow", "halt"),
    ],
)
def test_referee_commands_from_our_point_of_view(command: str, us: str, expected: str) -> None:
    assert command_for(command, us) == expected


def test_yellow_card_marks_a_robot_out_until_it_has_left(tmp_path: Path) -> None:
    synth = Synth(duration=12.0)
    write_log(tmp_path / "s.log", synth)
    color, rid = CARDED
    with MatchLog.open(tmp_path / "s.log") as log:
        before = log.world_at(synth.card_at - 1, us=color).us
        during = log.world_at(synth.card_at + 1, us=color).us
        after = log.world_at(synth.card_at + 6, us=color).us
    assert before.count == 11 and all(r.available for r in before.all_robots)
    assert len(during.all_robots) == 11 and during.count == 10
    (out,) = [r for r in during.all_robots if not r.available]
    assert out.id != during.keeper_id
    assert len(after.all_robots) == 10 and after.count == 10 and after.robot(rid) is None


def test_ball_placement_point_and_custom_field(tmp_path: Path) -> None:
    records = [
        record(0.0, 4, geometry(11000, 8000, goal_width=1200, penalty_area_depth=1000)),
        record(0.0, 3, referee("BALL_PLACEMENT_YELLOW", placement=(2.0, 1.5))),
        record(0.01, 4, detection(0.0, 0, ROBOTS, ball=(0.5, 0.5))),
        record(0.5, 4, detection(0.5, 0, ROBOTS, ball=(0.5, 0.5))),
    ]
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        f = log.field
        assert (f.name, f.length, f.width, f.goal_width, f.defense_depth, f.max_robots) == (
            "custom",
            11.0,
            8.0,
            1.2,
            1.0,
            11,
        )
        blue = log.world_at(0.2, us="blue")
        yellow = log.world_at(0.2, us="yellow")
    assert yellow.referee == "ball_placement_us" and blue.referee == "ball_placement_them"
    assert yellow.placement == pytest.approx((2.0, 1.5)) and blue.placement == pytest.approx(
        (-2.0, -1.5)
    )


def test_a_division_b_field_is_the_preset(tmp_path: Path) -> None:
    records = [
        record(
            0.0,
            4,
            geometry(9000, 6000, goal_width=1000, penalty_area_depth=1000, penalty_area_width=2000),
        ),
        record(0.01, 4, detection(0.0, 0, {("yellow", 1): (1.0, 1.0)})),
    ]
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        assert log.field is DIVISION_B
        assert log.world_at(0).referee == "normal_start"  # no referee message: play on


def test_robots_off_the_field_are_left_out_and_the_ball_clamped(tmp_path: Path) -> None:
    robots = {("yellow", 1): (6.35, 0.0), ("yellow", 2): (0.0, 4.95), ("blue", 3): (9.0, 0.0)}
    records = [
        record(0.0, 4, geometry()),
        record(0.01, 4, detection(0.0, 0, robots, ball=(7.5, 0.0))),
    ]
    with MatchLog.open(write(tmp_path / "m.log", records)) as log:
        w = log.world_at(0.01)
    assert w.us.robot(1).pos == (6.3, 0.0)  # type: ignore[union-attr]
    assert w.us.robot(2) is None and w.them.robot(3) is None
    assert w.ball.pos == (6.3, 0.0)


def test_tracker_packets_are_used_when_present(tmp_path: Path) -> None:
    robots = {("yellow", 2): (1.0, 2.0), ("blue", 5): (-3.0, 0.5)}
    records = [record(0.0, 4, geometry()), record(0.0, 3, referee("NORMAL_START"))]
    for k in range(30):
        t = k / 60
        records.append(record(t, 4, detection(t, 0, ROBOTS, ball=(0.0, 0.0))))
        records.append(record(t, 5, tracker(t, robots, (0.25, 0.5))))
        records.append(record(t, 5, tracker(t, {}, (3.0, 3.0), uuid="trk-2", name="AutoRef B")))
        records.append(record(t, 5, tracker(t, {}, (3.0, 3.0), uuid="trk-2", name="AutoRef B")))
    path = write(tmp_path / "m.log", records)
    with MatchLog.open(path) as log:
        assert log.source == "tracker" and log.tracker.name == "AutoRef B"  # type: ignore[union-attr]
    with MatchLog.open(path, tracker="AutoRef A") as log:
        w = log.world_at(0.3)
        assert w.us.robot(2).pos == pytest.approx((1.0, 2.0))  # type: ignore[union-attr]
        assert w.us.robot(2).vel == pytest.approx((1.0, 0.0))  # type: ignore[union-attr]
        assert w.ball.pos == pytest.approx((0.25, 0.5))
    with MatchLog.open(path, source="vision") as log:
        assert log.world_at(0.3).us.robot(3) is not None
    with pytest.raises(ValueError, match="no tracker 'nope'"):
        MatchLog.open(path, tracker="nope")


def test_frames_cover_the_stretch_at_the_rate(tmp_path: Path) -> None:
    path = write(tmp_path / "m.log", match_records(2.0))
    with MatchLog.open(path) as log:
        ts = [f.t for f in log.frames(start=0.5, end=1.0, rate=20)]
        assert ts == pytest.approx([0.5 + k / 20 for k in range(11)])
        assert [f.t for f in log.frames(start=5, end=6)] == []
        with pytest.raises(ValueError, match="rate"):
            next(log.frames(rate=0))
        with pytest.raises(ValueError, match="team name"):
            log.world_at(0, us="green")


def test_times_read_as_seconds_or_minutes() -> None:
    assert parse_time("75.5") == 75.5 and parse_time("1:15.5") == 75.5
    assert parse_time("1:00:01") == 3601 and format_time(75.5) == "1:15.50"
    for bad in ("", "1:", "a", "1:75", "-3"):
        with pytest.raises(ValueError):
            parse_time(bad)


# -- the command line ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def synth_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("logs") / "synth.log.gz"
    write_log(path, Synth(duration=40.0))
    return path


def test_analyze_log_json_runs_the_match_for_either_team(synth_log: Path) -> None:
    r = rolecall(
        "analyze",
        "--log",
        str(synth_log),
        "--from",
        "0:05",
        "--to",
        "6",
        "--us",
        "blue",
        "--team",
        "them",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert (out["us"], out["team"], out["source"], out["field"]) == (
        "blue",
        "them",
        "vision",
        "division_a",
    )
    frames = out["frames"]
    assert len(frames) == 61 and frames[0]["t"] == 5.0 and frames[-1]["t"] == 6.0
    # 0:04-0:07 is blue's kick-off: seen by blue it is ours, the analyzer runs for yellow
    assert {f["referee"] for f in frames} == {"prepare_kickoff_us"}
    assert {f["team"] for f in frames} == {"them"} and frames[0]["situation"] == "kickoff_them"
    assert all(len(f["roles"]) == 11 for f in frames)
    assert out["problems"] == []
    assert "synth.log.gz" in r.stderr and "real time" in r.stderr


def test_analyze_log_summary_and_errors(synth_log: Path, tmp_path: Path) -> None:
    r = rolecall("analyze", "--log", str(synth_log), "--to", "10")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("0:00.00-0:03.98  stop") and "prepare_kickoff_them" in lines[1]
    (tmp_path / "x.log").write_text("nope")
    r = rolecall("analyze", "--log", str(tmp_path / "x.log"))
    assert r.returncode == 1 and "not an SSL game log" in r.stderr and "Traceback" not in r.stderr
    r = rolecall("analyze", "--log", str(synth_log), "--us", "green")
    assert r.returncode == 1 and "Yellowstone (yellow)" in r.stderr
    r = rolecall("analyze", "--log", str(synth_log), "--from", "1:99")
    assert r.returncode == 2 and "not a time" in r.stderr


def test_a_cut_moment_is_a_scenario_that_passes_as_a_test(synth_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "moment.yaml"
    r = rolecall("cut", "--log", str(synth_log), "--at", "29.5", "--us", "blue", "-o", str(out))
    assert r.returncode == 0, r.stderr
    scenario = load_scenario(out)
    assert scenario.world.referee == "ball_placement_them"
    assert scenario.world.placement == pytest.approx((-2.0, -1.5))
    assert scenario.world.us.color == "blue" and scenario.world.us.count == 11
    assert scenario.expect is not None and scenario.expect["situation"] == "ball_placement_them"
    check = rolecall("check", str(out))
    assert check.returncode == 0 and check.stdout.strip().endswith("1 passed, 0 failed")


def test_a_cut_stretch_is_a_sequence_that_passes_as_a_test(synth_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "stretch.yaml"
    r = rolecall(
        "cut",
        "--log",
        str(synth_log),
        "--at",
        "11",
        "--to",
        "0:16",
        "--every",
        "0.5",
        "-o",
        str(out),
    )
    assert r.returncode == 0, r.stderr
    scenario = load_scenario(out)
    assert [kf.t for kf in scenario.keyframes] == pytest.approx([k / 2 for k in range(11)])
    # yellow 10 got a card at 13.3 s and is off the field 5 s later: out, then gone
    first, mid, last = (scenario.keyframes[i].world.us for i in (0, 6, 10))
    assert first.count == 11 and mid.count == 10 and len(mid.all_robots) == 11
    assert last.count == 10
    results = run_scenario(scenario, load_playbook())
    assert len(results) == 11 and all(r.passed for r in results), [r.failures for r in results]
    world = scenario.keyframes[3].world
    with MatchLog.open(synth_log) as log:
        truth_world = log.world_at(12.5)
    for a, b in zip(world.them.all_robots, truth_world.them.all_robots, strict=True):
        assert a.pos == pytest.approx(b.pos, abs=6e-4) and a.vel == pytest.approx(b.vel, abs=6e-4)


def test_cut_refuses_times_outside_the_log(synth_log: Path, tmp_path: Path) -> None:
    r = rolecall("cut", "--log", str(synth_log), "--at", "5:00", "-o", str(tmp_path / "x.yaml"))
    assert r.returncode == 1 and "outside the log" in r.stderr
    assert not (tmp_path / "x.yaml").exists()


def test_the_benchmark_table_runs_small() -> None:
    from rolecall.app.bench import logs as bench

    rows = bench.measure(120)
    text = bench.format_table(rows, 120)
    assert "analysis, our team" in text and "vs real time" in text
    assert rows[-1][1] == "120" and rows[-1][-1].endswith("x")


def test_their_analysis_of_a_log_equals_the_planners_for_them(synth_log: Path) -> None:
    from rolecall.rules import Planner
    from rolecall.rules.review.logs import analyze_log

    playbook = load_playbook()
    from rolecall.rules.review.ball_in_play import LogPlay

    with MatchLog.open(synth_log) as log:
        planner = Planner(playbook, team="them")
        play = LogPlay.track(log)  # the match's ball in play, as the analysis takes it
        direct = [
            planner.step(f.world, play=play.state_at(f.t, f.world.referee))
            for f in log.frames(start=3, end=9)
        ]
        fast = [r for _f, r in analyze_log(log, playbook, team="them", start=3, end=9)]
    assert len(direct) == len(fast) == 361
    for a, b in zip(direct, fast, strict=True):
        assert (a.team, a.situation, a.roles, a.assignment) == (
            b.team,
            b.situation,
            b.roles,
            b.assignment,
        )
        assert [t.key for t in a.tasks] == [t.key for t in b.tasks]
        for t, u in zip(a.tasks, b.tasks, strict=True):
            assert t.point == pytest.approx(u.point, abs=1e-9)
        assert a.targets.keys() == b.targets.keys()
        for k, v in a.targets.items():
            assert v == pytest.approx(b.targets[k], abs=1e-9)
