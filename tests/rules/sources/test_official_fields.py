"""The league's optional fields read as the league means them, and the times printed right."""

from __future__ import annotations

from pathlib import Path

import pytest
from rolecall.rules.review.logs import format_time
from rolecall.rules.sources import LogWriter, MatchLog
from rolecall.rules.sources.records import MESSAGE_VISION_2014
from rolecall.rules.sources.ssl_log_pb2 import SSL_WrapperPacket
from rolecall.rules.sources.synth import START_NS, Synth, records, truth
from rolecall.rules.sources.vision import CameraMerger


def frame(t: float, cam: int, robots: list[dict[str, float]]) -> SSL_WrapperPacket:
    w = SSL_WrapperPacket()
    d = w.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = 0, t, t, cam
    for r in robots:
        d.robots_blue.add(**r)  # type: ignore[arg-type]
    return w


def test_a_robot_without_robot_id_is_skipped_and_reported_with_its_byte_offset(
    tmp_path: Path,
) -> None:
    path = tmp_path / "m.log"
    with LogWriter(path) as w:
        for k in range(30):
            t = k / 60
            robots = [
                {"confidence": 0.9, "robot_id": 0, "x": -4000.0, "y": 0.0, "orientation": 0.0}
            ]
            if k == 20:
                robots.append({"confidence": 0.95, "x": 2000.0, "y": 1000.0, "orientation": 1.0})
                bad = w.position
            w.write(START_NS + round(t * 1e9), MESSAGE_VISION_2014, frame(t, 0, robots))
    with MatchLog.open(path) as log:
        snap = log.frame_at(log.duration).snapshot
        assert snap.blue[0].x == pytest.approx(-4.0), "robot 0 is not moved by the id-less one"
        assert list(snap.blue) == [0]
        assert [p.offset for p in log.problems if "without robot_id" in p.message] == [bad]


def test_a_missing_orientation_is_unknown_not_zero() -> None:
    merger = CameraMerger()
    merger.add(frame(1.0, 0, [{"confidence": 0.9, "robot_id": 3, "x": 0.0, "y": 0.0}]).detection)
    merger.add(
        frame(
            1.0, 1, [{"confidence": 0.9, "robot_id": 4, "x": 1.0, "y": 0.0, "orientation": 0.0}]
        ).detection
    )
    snap = merger.snapshot()
    assert snap.blue[3].orientation is None
    assert snap.blue[4].orientation == 0.0, "an orientation of 0 rad sent is 0 rad"


def test_the_board_draws_no_heading_for_an_unknown_orientation() -> None:
    """The scene draws a heading only for a known orientation (app/scene/field.py)."""
    from rolecall.app.scene import field

    source = Path(field.__file__).read_text(encoding="utf-8")
    assert "if r.orientation is not None:" in source


@pytest.mark.parametrize(
    ("seconds", "text"),
    [
        (59.9956, "1:00.00"),
        (59.994, "0:59.99"),
        (0.0, "0:00.00"),
        (119.999, "2:00.00"),
        (75.5, "1:15.50"),
    ],
)
def test_times_print_rounded_not_as_sixty_seconds(seconds: float, text: str) -> None:
    assert format_time(seconds) == text


def test_cameras_on_computers_with_clocks_apart_still_merge(tmp_path: Path) -> None:
    """Camera 1's computer is 0.2 s ahead: without the offsets the 50 ms freshness rule keeps
    one camera; with them both halves of the field are seen."""
    synth = Synth(duration=3.0, cameras=2)
    path = tmp_path / "m.log"
    with LogWriter(path) as w:
        for ts, mtype, payload in records(synth):
            if mtype == MESSAGE_VISION_2014:
                msg = SSL_WrapperPacket.FromString(payload)
                if msg.HasField("detection") and msg.detection.camera_id == 1:
                    msg.detection.t_capture += 0.2
                    payload = msg.SerializeToString()
            w.write(ts, mtype, payload)
    with MatchLog.open(path, source="vision") as log:
        for t in (1.0, 2.0, 2.9):
            snap = log.frame_at(t).snapshot
            want = truth(t, synth)
            assert len(snap.yellow) + len(snap.blue) == 22, t
            for (color, rid), (x, y, _o) in want.items():
                if color == "ball":
                    continue
                seen = snap.team(color)[rid]
                assert abs(seen.x - x) < 0.05 and abs(seen.y - y) < 0.05, (t, color, rid)
