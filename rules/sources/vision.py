"""One view of the field from many cameras (or from a tracker), shared by logs and live play.

SSL-Vision sends one detection frame per camera, each seeing part of the field; cameras overlap
and are not synchronised. :class:`CameraMerger` keeps each camera's newest frame and merges the
cameras that are current (within :attr:`~CameraMerger.fresh` seconds of the newest capture):

- a robot seen by several cameras is placed at the confidence-weighted mean of their positions,
  with the orientation of the most confident view;
- an object no current camera sees (occluded, between views) stays where it was last seen for
  :attr:`~CameraMerger.hold` seconds, then is gone (a robot taken off the field disappears);
- the ball is the candidate nearest the last ball (within 1 m), else the most confident one;
  candidates within 15 cm of it are averaged. A ball nobody sees stays where it was last seen;
- velocities are estimated from the merged positions about 0.1 s apart (at most
  :data:`MAX_SPEED`).

What the league's data can be is checked frame by frame: a robot without ``robot_id`` or an
object outside the field and its margin (:data:`MAX_X`, :data:`MAX_Y`) is skipped, a camera id
beyond :data:`MAX_CAMERA` refused, a missing orientation is unknown (None). Cameras on separate
computers have separate clocks: given receive times, each camera's capture clock is tracked
against them (:class:`CameraMerger`), so cameras whose clocks differ merge, and a frame whose
capture time is off its camera's clock (damage, ``t_capture = 1e300``) is refused; a camera
whose clock really changed (a restart, a replay) is followed after :data:`REBASE_FRAMES` frames,
and when the reference camera's does, tracking restarts.

:class:`TrackerView` takes a tracker's frames as they are (already merged, with velocities).
Both give a :class:`VisionSnapshot` in the vision frame of reference, in metres.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import NamedTuple

from ..world import MAX_ROBOT_ID
from .messages import RobotView, detection_views, parse_wrapper
from .ssl_log_pb2 import (
    BLUE,
    YELLOW,
    SSL_DetectionFrame,
    SSL_DetectionRobot,
    SSL_GeometryFieldSize,
    TrackedFrame,
)

MAX_CAMERA = 15
"""Camera ids above this are refused (the league's largest fields use 8 cameras)."""
MAX_X = 8.0
MAX_Y = 6.0
"""Metres from the centre beyond which nothing is on a field (Division A with its margin is
6.6 x 4.8): a detection further out is damage."""
MAX_SPEED = 15.0
"""m/s: a faster estimate (a jump in vision) is cut to this (robots drive < 5, balls < 6.5)."""
CLOCK_JUMP = 0.5
"""Seconds a capture time may stray from its camera's clock before the frame is refused."""
REBASE_FRAMES = 30
"""Frames in a row on a new clock after which a camera is taken to have changed clocks."""
SAME_CLOCK = 0.02
"""Cameras whose clocks differ by less than this are taken to share one (no correction)."""
FORGET = 1.0
"""Seconds after which a silent camera is forgotten."""
_MAX_MM_X, _MAX_MM_Y = MAX_X * 1000, MAX_Y * 1000


class Seen(NamedTuple):
    """One object as vision sees it: position (m), velocity (m/s), orientation (rad)."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    orientation: float | None = None
    confidence: float = 1.0


@dataclass(frozen=True, init=False)
class VisionSnapshot:
    """Everything vision sees at time ``t`` (seconds, the vision or tracker clock).

    Attributes:
        t: Time of the newest data merged in.
        yellow: Yellow robots by id.
        blue: Blue robots by id.
        ball: The ball, or None if it has never been seen.
    """

    t: float
    yellow: dict[int, Seen] = field(default_factory=dict)
    blue: dict[int, Seen] = field(default_factory=dict)
    ball: Seen | None = None

    def __init__(
        self,
        t: float,
        yellow: dict[int, Seen] | None = None,
        blue: dict[int, Seen] | None = None,
        ball: Seen | None = None,
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (as rolecall.rules.world's
        # records do): a log makes one snapshot per frame.
        d = self.__dict__
        d["t"] = t
        d["yellow"] = {} if yellow is None else yellow
        d["blue"] = {} if blue is None else blue
        d["ball"] = ball

    def team(self, color: str) -> dict[int, Seen]:
        return self.yellow if color == "yellow" else self.blue


class _Velocity:
    """Finite-difference velocities: each snapshot's positions against an earlier one's.

    Keeps the merged objects of the snapshots of the last ``window`` seconds (a few dozen small
    dicts, ``key: (seen at, x, y, ...)``); an object's velocity is its displacement since the
    oldest of them that saw it (:meth:`base`, then :func:`_velocity` per object).
    """

    __slots__ = ("_hist", "window")

    def __init__(self, window: float) -> None:
        self.window = window
        self._hist: deque[tuple[float, dict[int, tuple[float, ...]]]] = deque()

    def base(self, t: float) -> tuple[dict[int, tuple[float, ...]], float] | None:
        """Forgets what is older than needed at ``t``; the objects velocities at ``t`` are
        measured against and the seconds since them, or None when there are none."""
        h = self._hist
        while len(h) > 1 and t - h[1][0] >= self.window:
            h.popleft()
        if h:
            t0, old = h[0]
            dt = t - t0
            if 0.02 <= dt <= 3 * self.window:
                return old, dt
        return None

    def record(self, t: float, objects: dict[int, tuple[float, ...]]) -> None:
        """Keeps the objects seen at ``t`` (not changed afterwards)."""
        self._hist.append((t, objects))


def _velocity(x: float, y: float, p0: tuple[float, ...], dt: float) -> tuple[float, float]:
    """The velocity from ``p0`` (``(seen at, x, y, ...)``) to ``(x, y)`` in ``dt`` seconds, a
    jump beyond :data:`MAX_SPEED` cut to it (a jump, not a drive)."""
    dx, dy = x - p0[1], y - p0[2]
    top = MAX_SPEED * dt
    d2 = dx * dx + dy * dy
    if d2 > top * top:
        k = top / math.sqrt(d2)
        dx, dy = dx * k, dy * k
    return dx / dt, dy / dt


_BALL = -1  # the ball's key among robot keys (team * 16 + id)
_View = tuple[float, float, float, float, float]
_new = tuple.__new__  # a NamedTuple made without its Python-level __new__


class CameraMerger:
    """Merges SSL-Vision detection frames from several cameras into one snapshot.

    Args:
        fresh: A camera's frame counts while it is at most this many seconds older than the
            newest frame of any camera.
        hold: An object no current camera sees stays this long at its last position.
        velocity_window: Seconds between the positions a velocity is estimated from.
    """

    def __init__(
        self, *, fresh: float = 0.05, hold: float = 0.25, velocity_window: float = 0.1
    ) -> None:
        self.fresh = fresh
        self.hold = hold
        self.velocity_window = velocity_window
        self.reset()

    def reset(self) -> None:
        """Forgets everything (after a jump in time), the cameras' clocks too."""
        self._clocks: dict[int, list[float]] = {}
        self._ref: int | None = None
        self.restarts = 0
        """How often tracking restarted because the vision clock changed."""
        self._forget_objects()

    def _forget_objects(self) -> None:
        # camera id -> (capture time, {team * 16 + id: (w * x, w * y, w, orientation,
        # confidence)}, balls), the weight w the confidence (at least 1e-6): what a merge adds up
        self._cams: dict[int, tuple[float, dict[int, _View], list]] = {}
        self._t = -math.inf
        self._mem: dict[int, tuple[float, float, float, float, float]] = {}
        self._ball: tuple[float, Seen] | None = None
        self._vel = _Velocity(self.velocity_window)
        self._snap_t = -math.inf
        self._snapshot = VisionSnapshot(-math.inf)

    @property
    def time(self) -> float:
        """Capture time of the newest frame added (seconds, vision clock)."""
        return self._t

    def add(self, frame: SSL_DetectionFrame, received: float | None = None) -> str | None:
        """Takes one camera's detection frame (positions in mm, as SSL-Vision sends them).

        Args:
            frame: The frame.
            received: When it was received (seconds, any clock common to all cameras: the log's
                receive times, the live feed's monotonic clock), so that each camera's capture
                clock can be checked and aligned; None takes capture times as they are.

        Returns:
            None, or what was refused or skipped (the frame, or some of its detections).
        """
        return self.add_views(
            frame.camera_id,
            frame.t_capture,
            _robot_views(frame.robots_yellow),
            _robot_views(frame.robots_blue),
            [(b.confidence, b.x, b.y) for b in frame.balls],
            received,
        )

    def add_views(
        self,
        cam: int,
        t: float,
        yellow: Iterable[RobotView],
        blue: Iterable[RobotView],
        balls: list[tuple[float, ...]],
        received: float | None = None,
    ) -> str | None:
        """:meth:`add` for a frame already read (:func:`~.messages.detection_views`'s tuple).

        Args:
            cam: ``camera_id``.
            t: ``t_capture``.
            yellow: ``(confidence, robot_id, x, y, orientation)`` per yellow detection (mm, rad;
                robot_id -1 and orientation NaN where the message has none).
            blue: The same for blue.
            balls: ``(confidence, x, y)`` per ball (mm).
            received: As for :meth:`add`.
        """
        if cam > MAX_CAMERA:
            return f"vision frame from camera {cam} refused (ids go up to {MAX_CAMERA})"
        note: str | None = None
        if received is not None:
            checked = self._clock(cam, t, received)
            if isinstance(checked, str):
                return checked
            t, note = checked
        robots: dict[int, _View] = {}
        get = robots.get
        no_id = outside = 0
        lx, ly, low_x, low_y, top_id = _MAX_MM_X, _MAX_MM_Y, -_MAX_MM_X, -_MAX_MM_Y, MAX_ROBOT_ID
        for base, detections in ((0, yellow), (16, blue)):
            for c, rid, x, y, o in detections:
                # Range checks are false for NaN too.
                if not (low_x <= x <= lx and low_y <= y <= ly and 0.0 <= c <= 1.0):
                    outside += 1
                    continue
                if rid > top_id:
                    continue
                if rid < 0:
                    no_id += 1
                    continue
                key = base + rid
                prev = get(key)
                if prev is None or c > prev[4]:
                    if o - o != 0:
                        o = math.nan  # unknown
                    w = c if c > 0 else 1e-6
                    robots[key] = (w * (x * 0.001), w * (y * 0.001), w, o, c)
        cam_balls = []
        for c, x, y in balls:
            if low_x <= x <= lx and low_y <= y <= ly and 0.0 <= c <= 1.0:
                cam_balls.append((c, x * 0.001, y * 0.001))
            else:
                outside += 1
        self._cams[cam] = (t, robots, cam_balls)
        if t > self._t:
            self._t = t
        if no_id or outside:
            skipped = []
            if no_id:
                skipped.append(f"{no_id} robot{'s' if no_id > 1 else ''} without robot_id")
            if outside:
                skipped.append(f"{outside} detection{'s' if outside > 1 else ''} off the field")
            text = f"camera {cam}: " + " and ".join(skipped) + " skipped"
            note = text if note is None else f"{note}; {text}"
        return note

    def _clock(self, cam: int, t: float, received: float) -> tuple[float, str | None] | str:
        """The capture time ``t`` on the reference camera's clock, or why the frame is refused.

        Per camera: ``[last capture, its receive time, capture - receive, a new
        clock's capture, its receive time, frames on it]``. A frame is out of line when its
        capture time moved more than :data:`CLOCK_JUMP` away from what the receive times moved
        since the camera's last frame (fast replays stay in line: each step is small).
        """
        if not -1e11 < t < 1e11:
            return f"vision frame from camera {cam} refused: capture time {t:.6g} s is impossible"
        clocks = self._clocks
        c = clocks.get(cam)
        note = None
        if c is None:
            c = clocks[cam] = [t, received, t - received, 0.0, 0.0, 0.0]
        elif abs((t - c[0]) - (received - c[1])) > CLOCK_JUMP:
            if c[5] and abs((t - c[3]) - (received - c[4])) <= CLOCK_JUMP:
                c[5] += 1
            else:
                c[5] = 1
            c[3], c[4] = t, received
            if c[5] < REBASE_FRAMES:
                return (
                    f"vision frame from camera {cam} refused: its capture time is "
                    f"{(t - c[0]) - (received - c[1]):+.6g} s off the camera's clock"
                )
            jump = (t - c[0]) - (received - c[1])
            c[:] = [t, received, t - received, 0.0, 0.0, 0.0]
            note = f"camera {cam}'s clock jumped {jump:+.3g} s: following it"
            if cam == self._ref:
                self._forget_objects()
                self.restarts += 1
                note += "; tracking restarted"
        else:
            # The newest frame's offset (not an average: a replay faster than real time keeps
            # every camera's offset current, and the network's jitter is under SAME_CLOCK).
            c[0], c[1], c[2], c[5] = t, received, t - received, 0.0
        ref = clocks.get(self._ref) if self._ref is not None else None
        if ref is None:  # the first camera, or the reference was forgotten: this one leads
            self._ref, ref = cam, c
        if ref is c:
            return t, note
        delta = c[2] - ref[2]
        if -SAME_CLOCK < delta < SAME_CLOCK:
            return t, note
        return t - delta, note

    def snapshot(self) -> VisionSnapshot:
        """The merged view as of the newest frame added."""
        now = self._t
        if now == self._snap_t:
            return self._snapshot
        cut = now - self.fresh
        silent = now - FORGET
        # Each robot's views added up over the current cameras, in the cameras' order.
        acc: dict[int, _View] | None = None
        balls: list[tuple[float, float, float]] = []
        dead: list[int] = []
        for cam, (t, robots, cam_balls) in self._cams.items():
            if t < cut:
                if t < silent:
                    dead.append(cam)
                continue
            if cam_balls:
                balls += cam_balls
            if acc is None:
                acc = dict(robots)
                continue
            get = acc.get
            for key, v in robots.items():
                a = get(key)
                if a is None:
                    acc[key] = v
                elif v[4] > a[4]:  # the most confident view's orientation
                    acc[key] = (a[0] + v[0], a[1] + v[1], a[2] + v[2], v[3], v[4])
                else:
                    acc[key] = (a[0] + v[0], a[1] + v[1], a[2] + v[2], a[3], a[4])
        for cam in dead:
            del self._cams[cam]
            self._clocks.pop(cam, None)
        # key -> (seen at, x, y, orientation, confidence): the current views' weighted mean,
        # else the last one for ``hold`` seconds.
        mem = self._mem
        if acc is not None:
            for key, (sx, sy, sw, o, c) in acc.items():
                mem[key] = (now, sx / sw, sy / sw, o, c)
        gone = now - self.hold
        for key in [k for k, m in mem.items() if m[0] < gone]:
            del mem[key]
        ball = self._merge_ball(now, balls)
        objects: dict[int, tuple[float, ...]] = dict(mem)
        if ball is not None and self._ball is not None and self._ball[0] == now:
            objects[_BALL] = (now, ball.x, ball.y)
        base = self._vel.base(now)
        self._vel.record(now, objects)
        old, dt = base if base is not None else ({}, 0.0)
        top = MAX_SPEED * dt
        top2 = top * top
        yellow: dict[int, Seen] = {}
        blue: dict[int, Seen] = {}
        before = old.get
        for key in sorted(mem):  # (ints sort faster than the items)
            _seen, x, y, o, c = mem[key]
            p0 = before(key)
            if p0 is None:
                vx = vy = 0.0
            else:  # _velocity, inline (the snapshot's one loop over every robot)
                dx, dy = x - p0[1], y - p0[2]
                d2 = dx * dx + dy * dy
                if d2 > top2:
                    k = top / math.sqrt(d2)
                    dx, dy = dx * k, dy * k
                vx, vy = dx / dt, dy / dt
            s = _new(Seen, (x, y, vx, vy, None if o != o else o, c))
            if key < 16:
                yellow[key] = s
            else:
                blue[key - 16] = s
        if ball is not None and _BALL in objects and _BALL in old:
            vx, vy = _velocity(ball.x, ball.y, old[_BALL], dt)
            ball = _new(Seen, (ball.x, ball.y, vx, vy, ball.orientation, ball.confidence))
            self._ball = (self._ball[0], ball) if self._ball is not None else None
        self._snap_t = now
        self._snapshot = VisionSnapshot(now, yellow, blue, ball)
        return self._snapshot

    def _merge_ball(self, now: float, balls: list[tuple[float, float, float]]) -> Seen | None:
        last = self._ball
        if not balls:
            return None if last is None else last[1]
        if len(balls) == 1:
            best = balls[0]  # nearest the last ball and the most confident alike
        elif last is not None and now - last[0] <= self.hold:
            lx, ly = last[1].x, last[1].y
            best = min(balls, key=lambda b: (b[1] - lx) ** 2 + (b[2] - ly) ** 2)
            if (best[1] - lx) ** 2 + (best[2] - ly) ** 2 > 1.0:
                best = max(balls, key=_confidence)
        else:
            best = max(balls, key=_confidence)
        sx = sy = sw = 0.0
        bx, by = best[1], best[2]
        for c, x, y in balls:
            if (x - bx) ** 2 + (y - by) ** 2 <= 0.0225:
                w = c if c > 0 else 1e-6
                sx += w * x
                sy += w * y
                sw += w
        ball = _new(Seen, (sx / sw, sy / sw, 0.0, 0.0, None, best[0]))
        self._ball = (now, ball)
        return ball


class VisionPacket(NamedTuple):
    """What :func:`add_vision` made of one vision packet."""

    detection: bool
    """The packet held a detection frame, and it went to the merger."""
    note: str | None
    """What the merger said of that frame (:meth:`CameraMerger.add_views`'s answer)."""
    geometry: SSL_GeometryFieldSize | None
    """The field size the packet carried (protobuf's way only: SSL-Vision's detection frames
    come alone), or None."""


_ADDED = VisionPacket(True, None, None)
_NOTHING = VisionPacket(False, None, None)


def add_vision(
    merger: CameraMerger | None, payload: bytes, received: float | None = None
) -> VisionPacket:
    """Reads one SSL-Vision packet (an ``SSL_WrapperPacket``'s bytes) into ``merger``: the one
    place the log reader and the live feed decide how a vision packet is read.

    - **The bytes way:** a packet laid out as SSL-Vision writes it (a detection frame and nothing
      else, its fields in order; :func:`~.messages.detection_views`) is read straight from its
      bytes and given to :meth:`CameraMerger.add_views`: the same views, to the bit, that
      protobuf would give, without building the message.
    - **Protobuf's way:** every other packet (another writer's field order, pixel fields the
      bytes way does not know, a packet with field geometry, a damaged one), and every packet
      when ``merger`` is None, is parsed by :func:`~.messages.parse_wrapper`; its detection
      frame, if any, goes to :meth:`CameraMerger.add`, its field size comes back.

    Refusals come two ways: a packet protobuf refuses (it does not parse, its detection frame
    lacks ``camera_id`` or ``t_capture``, its geometry is no SSL field) raises
    :class:`~.messages.PayloadError` and changes nothing; a frame the merger refuses (a camera id
    out of range, a capture time off its camera's clock) or trims (detections without an id or
    off the field) comes back as :attr:`VisionPacket.note`, as :meth:`CameraMerger.add` says it.

    The two ways are two pieces, :func:`~.messages.detection_views` (then
    :meth:`CameraMerger.add_views`) and :func:`add_with_protobuf`: the log reader's loop
    (:meth:`~.match.MatchLog.frames`) calls them itself, in this order, to save a call per
    record (2-3 % of reading a log).

    Args:
        merger: Where detection frames go; None to read the packet for its geometry only (a
            feed shown from a tracker).
        payload: The packet's bytes.
        received: The receive time, as for :meth:`CameraMerger.add`.

    Raises:
        PayloadError: Protobuf's way refused the packet.
    """
    if merger is not None:
        seen = detection_views(payload)
        if seen is not None:
            note = merger.add_views(*seen, received)
            return _ADDED if note is None else VisionPacket(True, note, None)
    return add_with_protobuf(merger, payload, received)


def add_with_protobuf(
    merger: CameraMerger | None, payload: bytes, received: float | None = None
) -> VisionPacket:
    """:func:`add_vision`'s protobuf way, for a packet the bytes way did not take.

    Raises:
        PayloadError: Protobuf refused the packet.
    """
    msg = parse_wrapper(payload)
    size = msg.geometry.field if msg.HasField("geometry") else None
    if size is not None and not size.HasField("field_length"):
        size = None
    if merger is None or not msg.HasField("detection"):
        return _NOTHING if size is None else VisionPacket(False, None, size)
    note = merger.add(msg.detection, received)
    return _ADDED if note is None and size is None else VisionPacket(True, note, size)


def _robot_views(detections: Iterable[SSL_DetectionRobot]) -> Iterator[RobotView]:
    """Each detection as :meth:`CameraMerger.add_views` takes it (presence read off the message:
    a proto2 field left out reads as 0)."""
    for r in detections:
        rid = r.robot_id
        if not rid and not r.HasField("robot_id"):
            rid = -1
        o = r.orientation
        if not o and not r.HasField("orientation"):
            o = math.nan
        yield r.confidence, rid, r.x, r.y, o


def _confidence(b: tuple[float, float, float]) -> float:
    return b[0]


class TrackerView:
    """The newest frame of one tracker source (positions already merged, in metres).

    The same checks as :class:`CameraMerger`'s: robots without an id or a team and objects off
    the field are skipped, speeds beyond :data:`MAX_SPEED` taken as unknown (0), and given
    receive times, a frame whose timestamp is off the tracker's clock is refused (a clock that
    really changed is followed after :data:`REBASE_FRAMES` frames, restarting the view).
    """

    def __init__(self) -> None:
        self.restarts = 0
        self.reset()

    @property
    def time(self) -> float:
        return self._snapshot.t

    def reset(self) -> None:
        """Forgets everything (after a jump in time)."""
        self._snapshot = VisionSnapshot(-math.inf)
        self._ball: Seen | None = None
        self._clock: list[float] | None = None

    def add(self, frame: TrackedFrame, received: float | None = None) -> str | None:
        """Takes one tracked frame; returns None or what was refused or skipped."""
        note = None
        t = frame.timestamp
        if received is not None:
            if not -1e11 < t < 1e11:
                return f"tracker frame refused: timestamp {t:.6g} s is impossible"
            c = self._clock
            if c is None:
                self._clock = [t, received, 0.0, 0.0, 0.0]
            elif abs((t - c[0]) - (received - c[1])) > CLOCK_JUMP:
                if c[4] and abs((t - c[2]) - (received - c[3])) <= CLOCK_JUMP:
                    c[4] += 1
                else:
                    c[4] = 1
                c[2], c[3] = t, received
                jump = (t - c[0]) - (received - c[1])
                if c[4] < REBASE_FRAMES:
                    return f"tracker frame refused: its timestamp is {jump:+.6g} s off its clock"
                self.reset()
                self.restarts += 1
                self._clock = [t, received, 0.0, 0.0, 0.0]
                note = f"the tracker's clock jumped {jump:+.3g} s: tracking restarted"
            else:
                c[0], c[1], c[4] = t, received, 0.0
        yellow: dict[int, Seen] = {}
        blue: dict[int, Seen] = {}
        skipped = 0
        top2 = MAX_SPEED * MAX_SPEED
        for r in frame.robots:
            ident, pos = r.robot_id, r.pos  # each submessage read once
            rid, team, x, y = ident.id, ident.team, pos.x, pos.y
            if not (-MAX_X <= x <= MAX_X and -MAX_Y <= y <= MAX_Y) or team not in (YELLOW, BLUE):
                skipped += 1
                continue
            if rid > MAX_ROBOT_ID:
                continue
            vx = vy = 0.0
            if r.HasField("vel"):
                vel = r.vel
                vx, vy = vel.x, vel.y
            if not (vx * vx + vy * vy <= top2):  # NaN too
                vx = vy = 0.0
            o = r.orientation if r.HasField("orientation") else None
            if o is not None and not math.isfinite(o):
                o = None
            (yellow if team == YELLOW else blue)[rid] = _new(Seen, (x, y, vx, vy, o, 1.0))
        for b in frame.balls:
            pos = b.pos
            x, y = pos.x, pos.y
            if -MAX_X <= x <= MAX_X and -MAX_Y <= y <= MAX_Y:
                vx, vy = (b.vel.x, b.vel.y) if b.HasField("vel") else (0.0, 0.0)
                if not vx * vx + vy * vy <= top2:
                    vx = vy = 0.0
                self._ball = _new(Seen, (x, y, vx, vy, None, 1.0))
                break
            skipped += 1
        self._snapshot = VisionSnapshot(
            frame.timestamp, dict(sorted(yellow.items())), dict(sorted(blue.items())), self._ball
        )
        if skipped:
            many = "s" if skipped > 1 else ""
            text = f"{skipped} tracked object{many} without a team or off the field skipped"
            note = text if note is None else f"{note}; {text}"
        return note

    def snapshot(self) -> VisionSnapshot:
        return self._snapshot
