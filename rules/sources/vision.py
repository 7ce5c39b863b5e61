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
- velocities are estimated from the merged positions about 0.1 s apart.

:class:`TrackerView` takes a tracker's frames as they are (already merged, with velocities).
Both give a :class:`VisionSnapshot` in the vision frame of reference, in metres.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple

from ..world import MAX_ROBOT_ID
from .ssl_log_pb2 import BLUE, YELLOW, SSL_DetectionFrame, TrackedFrame


class Seen(NamedTuple):
    """One object as vision sees it: position (m), velocity (m/s), orientation (rad)."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    orientation: float | None = None
    confidence: float = 1.0


@dataclass(frozen=True)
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

    def team(self, color: str) -> dict[int, Seen]:
        return self.yellow if color == "yellow" else self.blue


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class _Velocity:
    """Finite-difference velocities: each snapshot's positions against an earlier one's.

    Keeps the positions of the snapshots of the last ``window`` seconds (a few dozen small
    dicts); an object's velocity is its displacement since the oldest of them that saw it.
    """

    __slots__ = ("_hist", "window")

    def __init__(self, window: float) -> None:
        self.window = window
        self._hist: deque[tuple[float, dict[int, tuple[float, float]]]] = deque()

    def push(self, t: float, pos: dict[int, tuple[float, float]]) -> dict[int, tuple[float, float]]:
        """Records the positions at ``t``; returns the velocities of those with a history."""
        h = self._hist
        while len(h) > 1 and t - h[1][0] >= self.window:
            h.popleft()
        vel: dict[int, tuple[float, float]] = {}
        if h:
            t0, old = h[0]
            dt = t - t0
            if 0.02 <= dt <= 3 * self.window:
                for key, (x, y) in pos.items():
                    p0 = old.get(key)
                    if p0 is not None:
                        vel[key] = ((x - p0[0]) / dt, (y - p0[1]) / dt)
        h.append((t, pos))
        return vel


_BALL = -1  # the ball's key among robot keys (team * 16 + id)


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
        """Forgets everything (after a jump in time)."""
        # camera id -> (capture time, {team * 16 + id: (confidence, x, y, orientation)}, balls)
        self._cams: dict[int, tuple[float, dict[int, tuple[float, float, float, float]], list]] = {}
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

    def add(self, frame: SSL_DetectionFrame) -> None:
        """Takes one camera's detection frame (positions in mm, as SSL-Vision sends them)."""
        t = frame.t_capture
        robots: dict[int, tuple[float, float, float, float]] = {}
        for base, detections in ((0, frame.robots_yellow), (16, frame.robots_blue)):
            for r in detections:
                rid, x, y, c = r.robot_id, r.x, r.y, r.confidence
                # x - x is 0.0 for a finite x and NaN (true) for NaN or an infinity.
                if rid > MAX_ROBOT_ID or (x - x) or (y - y) or (c - c):
                    continue
                key = base + rid
                prev = robots.get(key)
                if prev is None or c > prev[0]:
                    o = r.orientation
                    robots[key] = (c, x * 0.001, y * 0.001, o if o - o == 0 else math.nan)
        balls = [
            (b.confidence, b.x * 0.001, b.y * 0.001)
            for b in frame.balls
            if not ((b.x - b.x) or (b.y - b.y) or (b.confidence - b.confidence))
        ]
        self._cams[frame.camera_id] = (t, robots, balls)
        if t > self._t:
            self._t = t

    def snapshot(self) -> VisionSnapshot:
        """The merged view as of the newest frame added."""
        now = self._t
        if now == self._snap_t:
            return self._snapshot
        cut = now - self.fresh
        acc: dict[int, list[float]] = {}
        balls: list[tuple[float, float, float]] = []
        for t, robots, cam_balls in self._cams.values():
            if t < cut:
                continue
            if cam_balls:
                balls += cam_balls
            for key, (c, x, y, o) in robots.items():
                w = c if c > 0 else 1e-6
                a = acc.get(key)
                if a is None:
                    acc[key] = [w * x, w * y, w, o, c]
                else:
                    a[0] += w * x
                    a[1] += w * y
                    a[2] += w
                    if c > a[4]:
                        a[3], a[4] = o, c
        mem = self._mem
        for key, (sx, sy, sw, o, c) in acc.items():
            mem[key] = (now, sx / sw, sy / sw, o, c)
        gone = now - self.hold
        positions: dict[int, tuple[float, float]] = {}
        for key in [k for k, m in mem.items() if m[0] < gone]:
            del mem[key]
        for key, m in mem.items():
            positions[key] = (m[1], m[2])
        ball = self._merge_ball(now, balls)
        if ball is not None and self._ball is not None and self._ball[0] == now:
            positions[_BALL] = (ball.x, ball.y)
        vel = self._vel.push(now, positions)
        yellow: dict[int, Seen] = {}
        blue: dict[int, Seen] = {}
        zero = (0.0, 0.0)
        for key in sorted(mem):
            _seen, x, y, o, c = mem[key]
            vx, vy = vel.get(key, zero)
            s = Seen(x, y, vx, vy, None if o != o else o, c)
            if key < 16:
                yellow[key] = s
            else:
                blue[key - 16] = s
        if ball is not None and _BALL in vel:
            ball = ball._replace(vx=vel[_BALL][0], vy=vel[_BALL][1])
            self._ball = (self._ball[0], ball) if self._ball is not None else None
        self._snap_t = now
        self._snapshot = VisionSnapshot(now, yellow, blue, ball)
        return self._snapshot

    def _merge_ball(self, now: float, balls: list[tuple[float, float, float]]) -> Seen | None:
        last = self._ball
        if not balls:
            return None if last is None else last[1]
        if last is not None and now - last[0] <= self.hold:
            lx, ly = last[1].x, last[1].y
            best = min(balls, key=lambda b: (b[1] - lx) ** 2 + (b[2] - ly) ** 2)
            if (best[1] - lx) ** 2 + (best[2] - ly) ** 2 > 1.0:
                best = max(balls, key=lambda b: b[0])
        else:
            best = max(balls, key=lambda b: b[0])
        sx = sy = sw = 0.0
        for c, x, y in balls:
            if (x - best[1]) ** 2 + (y - best[2]) ** 2 <= 0.0225:
                w = c if c > 0 else 1e-6
                sx += w * x
                sy += w * y
                sw += w
        ball = Seen(sx / sw, sy / sw, 0.0, 0.0, None, best[0])
        self._ball = (now, ball)
        return ball


class TrackerView:
    """The newest frame of one tracker source (positions already merged, in metres)."""

    def __init__(self) -> None:
        self.reset()

    @property
    def time(self) -> float:
        return self._snapshot.t

    def reset(self) -> None:
        """Forgets everything (after a jump in time)."""
        self._snapshot = VisionSnapshot(-math.inf)
        self._ball: Seen | None = None

    def add(self, frame: TrackedFrame) -> None:
        """Takes one tracked frame."""
        yellow: dict[int, Seen] = {}
        blue: dict[int, Seen] = {}
        for r in frame.robots:
            rid = r.robot_id.id
            team = r.robot_id.team
            x, y = r.pos.x, r.pos.y
            if rid > MAX_ROBOT_ID or team not in (YELLOW, BLUE) or not _finite(x, y):
                continue
            vx, vy = (r.vel.x, r.vel.y) if r.HasField("vel") else (0.0, 0.0)
            if not _finite(vx, vy):
                vx = vy = 0.0
            o = r.orientation if r.HasField("orientation") and _finite(r.orientation) else None
            (yellow if team == YELLOW else blue)[rid] = Seen(x, y, vx, vy, o)
        for b in frame.balls:
            if _finite(b.pos.x, b.pos.y):
                vx, vy = (b.vel.x, b.vel.y) if b.HasField("vel") else (0.0, 0.0)
                self._ball = (
                    Seen(b.pos.x, b.pos.y, vx, vy) if _finite(vx, vy) else Seen(b.pos.x, b.pos.y)
                )
                break
        self._snapshot = VisionSnapshot(
            frame.timestamp, dict(sorted(yellow.items())), dict(sorted(blue.items())), self._ball
        )

    def snapshot(self) -> VisionSnapshot:
        return self._snapshot
