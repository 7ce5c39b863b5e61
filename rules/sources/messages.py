"""Payloads to protobuf messages, checked for what rolecall needs.

Parsing is protobuf's (the generated :mod:`ssl_log_pb2`); this module only says which message
a record type holds and refuses, with a reason, a payload that does not parse or lacks the
fields the reader relies on.
"""

from __future__ import annotations

import math
import re
import struct
from collections.abc import Iterable

from google.protobuf.message import DecodeError

from .records import (
    MESSAGE_REFEREE_2013,
    MESSAGE_UNKNOWN,
    MESSAGE_VISION_2010,
    MESSAGE_VISION_2014,
    MESSAGE_VISION_TRACKER_2020,
)
from .ssl_log_pb2 import Referee, SSL_WrapperPacket, TrackerWrapperPacket


class PayloadError(Exception):
    """A payload that does not parse, or lacks what the reader needs."""


def parse_wrapper(payload: bytes) -> SSL_WrapperPacket:
    """An ``SSL_WrapperPacket`` with a usable detection frame or field geometry.

    Raises:
        PayloadError: It does not parse, or holds neither.
    """
    try:
        msg = SSL_WrapperPacket.FromString(payload)
    except DecodeError:
        raise PayloadError("payload does not parse as SSL_WrapperPacket (vision)") from None
    if msg.HasField("detection"):
        det = msg.detection
        if not det.HasField("camera_id") or not det.HasField("t_capture"):
            raise PayloadError("vision detection frame without camera_id or t_capture")
        if not math.isfinite(det.t_capture):
            raise PayloadError("vision detection frame with a non-finite t_capture")
    elif not (msg.HasField("geometry") and msg.geometry.field.HasField("field_length")):
        raise PayloadError("vision packet holds neither a detection frame nor field geometry")
    if msg.HasField("geometry"):
        size = msg.geometry.field
        length, width = size.field_length, size.field_width
        if not (4000 <= length <= 20000 and 3000 <= width <= 15000):
            raise PayloadError(
                f"field geometry of {length} x {width} mm refused (no SSL field is that size)"
            )
        for name in _FIELD_PARTS:
            if size.HasField(name) and not 0 <= getattr(size, name) <= length:
                raise PayloadError(f"field geometry with {name} {getattr(size, name)} mm refused")
    return msg


_FIELD_PARTS = (
    "goal_width",
    "goal_depth",
    "boundary_width",
    "penalty_area_depth",
    "penalty_area_width",
    "center_circle_radius",
)


RobotView = tuple[float, int, float, float, float]
"""One robot detection: ``(confidence, robot_id, x, y, orientation)`` (mm, rad); the id is -1
and the orientation NaN where the message leaves them out."""
Detection = tuple[int, float, Iterable[RobotView], Iterable[RobotView], list[tuple[float, ...]]]
"""A detection frame: ``(camera_id, t_capture, yellow robots, blue robots, balls)``, each ball
``(confidence, x, y)``."""

# The wire layout SSL-Vision writes (fields in order, each once): the wrapper's detection
# (field 1) and nothing else, frame_number, t_capture, t_sent, camera_id (ids < 128), balls,
# yellow robots, blue robots, t_capture_camera. Robots hold confidence, robot_id (< 128), x, y
# and orientation, and maybe pixel_x, pixel_y and height (not read); balls confidence, area, x,
# y, z, pixel_x, pixel_y.
_HEAD_BYTES = (
    rb"\x0a([\x80-\xff]{0,2}[\x00-\x7f])(?:\x08[\x80-\xff]{0,3}[\x00-\x7f])?"
    rb"\x11(........)(?:\x19........)?\x20([\x00-\x7f])"
)
_HEAD = re.compile(_HEAD_BYTES, re.S)
_ROBOT_BYTES = rb"\x16\x0d....\x10[\x00-\x7f]\x1d....\x25....\x2d...."
_FRAME = re.compile(
    _HEAD_BYTES
    + rb"((?:\x2a\x14\x0d....\x1d....\x25....\x2d....)*)"
    + rb"((?:\x32"
    + _ROBOT_BYTES
    + rb")*)((?:\x3a"
    + _ROBOT_BYTES
    + rb")*)(?:\x41........)?",
    re.S,
)
"""The whole frame in one match when no robot or ball has pixel fields (nor a ball its area)."""
_BALLS = struct.Struct("<3xfxfxf5x")
_ROBOT = struct.Struct("<3xfxBxfxfxf")
_ROBOTS = {
    tag: [
        (
            re.compile(
                rb"(?:" + tag + rb"\x16\x0d....\x10[\x00-\x7f]\x1d....\x25....\x2d....)+", re.S
            ),
            _ROBOT,
        ),
        (
            re.compile(
                rb"(?:" + tag + rb"\x25\x0d....\x10[\x00-\x7f]\x1d....\x25....\x2d...."
                rb"\x35....\x3d....\x45....)+",
                re.S,
            ),
            struct.Struct("<3xfxBxfxfxf15x"),
        ),
    ]
    for tag in (b"\x32", b"\x3a")
}
_BALL = re.compile(
    rb"\x0d(....)(?:\x10[\x80-\xff]{0,3}[\x00-\x7f])?\x1d(....)\x25(....)(?:\x2d....)?"
    rb"(?:\x35....)?(?:\x3d....)?",
    re.S,
)
_TAIL = re.compile(rb"(?:\x41........)?", re.S)
_FLOAT = struct.Struct("<f")
_PAIR = struct.Struct("<ff")
_DOUBLE = struct.Struct("<d")


def _varint(data: bytes) -> int:
    """The value of a varint of one to three bytes."""
    if len(data) == 1:
        return data[0]
    if len(data) == 2:
        return (data[0] & 0x7F) | (data[1] << 7)
    return (data[0] & 0x7F) | ((data[1] & 0x7F) << 7) | (data[2] << 14)


def detection_views(payload: bytes) -> Detection | None:
    """The detection frame of a vision payload written the way SSL-Vision writes it, read
    straight from its bytes; None for any other payload (parse it with :func:`parse_wrapper`).

    What it returns is what :func:`parse_wrapper` would give for such a payload (every field it
    accepts is there once, in order, with the values protobuf reads), without building the
    message: a log holds millions of these.
    """
    m = _FRAME.fullmatch(payload)
    if m is not None:
        size, capture, cam, ball_bytes, yellow, blue = m.group(1, 2, 3, 4, 5, 6)
        t = _DOUBLE.unpack(capture)[0]
        n = (size[0] & 0x7F) | (size[1] << 7) if len(size) == 2 else _varint(size)
        if n + len(size) + 1 == len(payload) and t - t == 0:  # t finite
            return (
                cam[0],
                t,
                _ROBOT.iter_unpack(yellow),
                _ROBOT.iter_unpack(blue),
                list(_BALLS.iter_unpack(ball_bytes)),
            )
    m = _HEAD.match(payload)
    if m is None:
        return None
    end = len(payload)
    if _varint(m.group(1)) + m.end(1) != end:
        return None  # more than the detection frame (a geometry too), or cut short
    t = _DOUBLE.unpack(m.group(2))[0]
    if not math.isfinite(t):
        return None
    pos = m.end()
    balls: list[tuple[float, ...]] = []
    while pos < end and payload[pos] == 0x2A:
        n = payload[pos + 1] if pos + 1 < end else 0x80
        stop = pos + 2 + n
        b = _BALL.fullmatch(payload, pos + 2, stop) if n < 0x80 and stop <= end else None
        if b is None:
            return None
        balls.append((_FLOAT.unpack(b.group(1))[0], *_PAIR.unpack(b.group(2) + b.group(3))))
        pos = stop
    teams: list[Iterable[RobotView]] = []
    for tag in (b"\x32", b"\x3a"):
        views: Iterable[RobotView] = ()
        if pos < end and payload[pos] == tag[0]:
            for pattern, layout in _ROBOTS[tag]:
                run = pattern.match(payload, pos)
                if run is not None:
                    views = layout.iter_unpack(run.group())
                    pos = run.end()
                    break
            else:
                return None
        teams.append(views)
    tail = _TAIL.match(payload, pos)
    if tail is None or tail.end() != end:
        return None
    return m.group(3)[0], t, teams[0], teams[1], balls


def parse_referee(payload: bytes) -> Referee:
    """A ``Referee`` message with a command, a stage and both teams.

    Raises:
        PayloadError: It does not parse or lacks one of those.
    """
    try:
        msg = Referee.FromString(payload)
    except DecodeError:
        raise PayloadError("payload does not parse as Referee") from None
    if not (
        msg.HasField("command")
        and msg.HasField("stage")
        and msg.HasField("yellow")
        and msg.HasField("blue")
    ):
        missing = [f for f in ("command", "stage", "yellow", "blue") if not msg.HasField(f)]
        raise PayloadError(
            "referee message without " + ", ".join(missing) + " (or an unknown value there)"
        )
    return msg


def parse_tracker(payload: bytes) -> TrackerWrapperPacket:
    """A ``TrackerWrapperPacket`` with a tracked frame and its timestamp.

    Raises:
        PayloadError: It does not parse or has no timed frame.
    """
    try:
        msg = TrackerWrapperPacket.FromString(payload)
    except DecodeError:
        raise PayloadError("payload does not parse as TrackerWrapperPacket") from None
    if not msg.HasField("tracked_frame") or not msg.tracked_frame.HasField("timestamp"):
        raise PayloadError("tracker packet without a timed tracked_frame")
    return msg


def tracker_names(msg: TrackerWrapperPacket) -> tuple[str, str]:
    """``(uuid, source_name)`` as text (a proto2 string that is not UTF-8 comes back as bytes)."""
    uuid, name = msg.uuid, msg.source_name
    if isinstance(uuid, bytes):
        uuid = uuid.decode("utf-8", "replace")
    if isinstance(name, bytes):
        name = name.decode("utf-8", "replace")
    return uuid, name


def classify_unknown(payload: bytes) -> int | None:
    """The record type an "unknown" (type 1) payload really is, or None.

    Tried in turn as a referee message (which must carry every field the game controller always
    sends), a tracker packet (with a uuid) and a vision packet.
    """
    try:
        ref = Referee.FromString(payload)
        needed = (
            "packet_timestamp",
            "stage",
            "command",
            "command_counter",
            "command_timestamp",
            "yellow",
            "blue",
        )
        if all(ref.HasField(f) for f in needed):
            return MESSAGE_REFEREE_2013
    except DecodeError:
        pass
    try:
        trk = TrackerWrapperPacket.FromString(payload)
        if trk.HasField("uuid") and trk.HasField("tracked_frame"):
            parse_tracker(payload)
            return MESSAGE_VISION_TRACKER_2020
    except (DecodeError, PayloadError):
        pass
    try:
        parse_wrapper(payload)
        return MESSAGE_VISION_2014
    except PayloadError:
        return None


VISION_TYPES = frozenset({MESSAGE_VISION_2010, MESSAGE_VISION_2014})
READ_TYPES = frozenset(
    {
        MESSAGE_UNKNOWN,
        MESSAGE_VISION_2010,
        MESSAGE_REFEREE_2013,
        MESSAGE_VISION_2014,
        MESSAGE_VISION_TRACKER_2020,
    }
)
"""Record types whose payloads the reader may use."""
