"""Payloads to protobuf messages, checked for what rolecall needs.

Parsing is protobuf's (the generated :mod:`ssl_log_pb2`); this module only says which message
a record type holds and refuses, with a reason, a payload that does not parse or lacks the
fields the reader relies on.
"""

from __future__ import annotations

import math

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
