"""A synthetic match in the official log format, for tests and benchmarks.

Eleven robots a side on a Division A field move smoothly about their places (up to ~1.5 m/s),
the ball wanders the field; four cameras (by default) each see one quarter of the field plus a
0.6 m overlap, at 60 Hz, slightly out of step, with 2 mm of noise; the referee sends its state
at 10 Hz, cycling through a minute of commands (stop, kick-off, play, ball placement, free
kicks), with a yellow card for yellow robot 10 a third of the way in. Every position is a pure
function of time (:func:`truth`), so tests can compare what a reader merged with what was sent.
"""

from __future__ import annotations

import math
import os
import random
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from .records import MESSAGE_REFEREE_2013, MESSAGE_VISION_2014, MESSAGE_VISION_TRACKER_2020
from .ssl_log_pb2 import BLUE, YELLOW, Referee, SSL_WrapperPacket, TrackerWrapperPacket
from .writer import LogWriter

START_NS = 1_700_000_000 * 10**9
"""Receive time of the first record."""

CYCLE: tuple[tuple[float, str], ...] = (
    (0.0, "STOP"),
    (4.0, "PREPARE_KICKOFF_BLUE"),
    (7.0, "NORMAL_START"),
    (25.0, "STOP"),
    (28.0, "BALL_PLACEMENT_YELLOW"),
    (32.0, "DIRECT_FREE_YELLOW"),
    (34.0, "NORMAL_START"),
    (50.0, "STOP"),
    (53.0, "DIRECT_FREE_BLUE"),
    (55.0, "NORMAL_START"),
)
"""The referee's minute, repeated: (seconds into the minute, command)."""

PLACEMENT_MM = (2000.0, 1500.0)
CARDED = ("yellow", 10)
CARD_SECONDS = 120.0
LEAVES_AFTER = 5.0
"""Seconds after its card until the carded robot is off the field (out of vision)."""


@dataclass(frozen=True)
class Synth:
    """Parameters of a synthetic match.

    Attributes:
        duration: Seconds of play.
        cameras: 1, 2 or 4.
        rate: Frames per second per camera.
        tracker: Also write tracker packets (type 5) at ``rate``.
        switch_sides_at: Time of half time (the teams swap halves), or None.
        noise_mm: Standard deviation of the position noise.
        seed: For the noise.
    """

    duration: float = 60.0
    cameras: int = 4
    rate: float = 60.0
    tracker: bool = False
    switch_sides_at: float | None = None
    noise_mm: float = 2.0
    seed: int = 0

    @property
    def card_at(self) -> float:
        return self.duration / 3

    def blue_on_positive(self, t: float) -> bool:
        return self.switch_sides_at is None or t < self.switch_sides_at

    def command_at(self, t: float) -> tuple[str, int]:
        """The command in force at ``t`` and its counter."""
        cycle, into = divmod(t, 60.0)
        i = max(j for j, (start, _) in enumerate(CYCLE) if start <= into)
        return CYCLE[i][1], int(cycle) * len(CYCLE) + i


def truth(t: float, synth: Synth) -> dict[tuple[str, int], tuple[float, float, float]]:
    """Where every robot is at ``t`` (vision coordinates, metres, orientation in rad), and the
    ball under key ``("ball", 0)``. The carded robot is missing once it has left."""
    out: dict[tuple[str, int], tuple[float, float, float]] = {}
    for color in ("yellow", "blue"):
        defends_pos = synth.blue_on_positive(t) == (color == "blue")
        side = 1.0 if defends_pos else -1.0
        for rid in range(11):
            if (color, rid) == CARDED and t >= synth.card_at + LEAVES_AFTER:
                continue
            if rid == 0:
                x, y = side * 5.5, 0.4 * math.sin(0.7 * t)
            else:
                row, col = divmod(rid - 1, 4)
                hx = side * (4.0 - 1.6 * row)
                hy = -3.0 + 2.0 * col + (0.8 if row == 1 else 0.0)
                ph = rid * 0.9 + (0.0 if color == "yellow" else 2.0)
                x = hx + 0.9 * math.sin(0.45 * t + ph)
                y = hy + 0.8 * math.sin(0.6 * t + 1.3 * ph)
            out[(color, rid)] = (x, y, math.remainder(0.3 * t + rid, math.tau))
    out[("ball", 0)] = (4.5 * math.sin(0.13 * t), 3.0 * math.sin(0.21 * t + 1.0), 0.0)
    return out


def _camera_sees(cam: int, cameras: int, x: float, y: float) -> bool:
    if cameras == 1:
        return True
    if cameras == 2:
        return (x <= 0.3) if cam == 0 else (x >= -0.3)
    xs = -1.0 if cam in (0, 1) else 1.0
    ys = -1.0 if cam in (0, 2) else 1.0
    return x * xs >= -0.3 and y * ys >= -0.3


def geometry_packet() -> SSL_WrapperPacket:
    """A Division A field as SSL-Vision describes it."""
    w = SSL_WrapperPacket()
    f = w.geometry.field
    f.field_length, f.field_width = 12000, 9000
    f.goal_width, f.goal_depth, f.boundary_width = 1800, 180, 300
    f.penalty_area_depth, f.penalty_area_width, f.center_circle_radius = 1800, 3600, 500
    return w


def referee_packet(t: float, synth: Synth) -> Referee:
    """The referee message at ``t``."""
    command, counter = synth.command_at(t)
    r = Referee()
    r.packet_timestamp = int(START_NS // 1000 + t * 1e6)
    r.stage = Referee.NORMAL_FIRST_HALF
    if synth.switch_sides_at is not None and t >= synth.switch_sides_at:
        r.stage = Referee.NORMAL_SECOND_HALF
    r.command = Referee.Command.Value(command)
    r.command_counter = counter
    since_command = (t % 60.0) - max(start for start, _ in CYCLE if start <= t % 60.0)
    r.command_timestamp = r.packet_timestamp - int(since_command * 1e6)
    for info, name in ((r.yellow, "Yellowstone"), (r.blue, "Bluebirds")):
        info.name = name
        info.score = 0
        info.red_cards = 0
        info.yellow_cards = 0
        info.timeouts = 4
        info.timeout_time = 300_000_000
        info.goalkeeper = 0
        info.max_allowed_bots = 11
    since = t - synth.card_at
    if 0 <= since < CARD_SECONDS:
        r.yellow.yellow_cards = 1
        r.yellow.yellow_card_times.append(int((CARD_SECONDS - since) * 1e6))
        r.yellow.max_allowed_bots = 10
    elif since >= CARD_SECONDS:
        r.yellow.yellow_cards = 1
    r.blue_team_on_positive_half = synth.blue_on_positive(t)
    if command.startswith("BALL_PLACEMENT"):
        r.designated_position.x, r.designated_position.y = PLACEMENT_MM
    return r


def records(synth: Synth) -> Iterator[tuple[int, int, bytes]]:
    """Every record of the match in time order: ``(receive time ns, type, payload)``."""
    rng = random.Random(synth.seed)
    period = 1.0 / synth.rate
    n = int(synth.duration * synth.rate)
    ref_every = max(1, round(synth.rate / 10))
    geo = geometry_packet().SerializeToString()
    noise = synth.noise_mm
    frame_no = 0
    for k in range(n):
        base = k * period
        if k % ref_every == 0:
            yield (
                log_ns(base),
                MESSAGE_REFEREE_2013,
                referee_packet(base, synth).SerializeToString(),
            )
        for cam in range(synth.cameras):
            t = base + cam * 0.002
            objs = truth(t, synth)
            w = SSL_WrapperPacket()
            d = w.detection
            d.frame_number = frame_no
            d.t_capture = t
            d.t_sent = t + 0.001
            d.camera_id = cam
            for (kind, rid), (x, y, o) in objs.items():
                if not _camera_sees(cam, synth.cameras, x, y):
                    continue
                xm = x * 1000 + rng.gauss(0, noise)
                ym = y * 1000 + rng.gauss(0, noise)
                if kind == "ball":
                    d.balls.add(confidence=0.93, x=xm, y=ym, z=0.0)
                else:
                    lst = d.robots_yellow if kind == "yellow" else d.robots_blue
                    lst.add(confidence=0.9, robot_id=rid, x=xm, y=ym, orientation=o)
            yield log_ns(t + 0.003), MESSAGE_VISION_2014, w.SerializeToString()
        frame_no += 1
        if synth.tracker:
            yield log_ns(base + 0.008), MESSAGE_VISION_TRACKER_2020, _tracker(base, synth)
        if k % 120 == 0:
            yield log_ns(base + 0.009), MESSAGE_VISION_2014, geo


def _tracker(t: float, synth: Synth) -> bytes:
    now = truth(t, synth)
    later = truth(t + 0.01, synth)
    p = TrackerWrapperPacket(uuid="synth-tracker-1", source_name="Synth AutoRef")
    f = p.tracked_frame
    f.frame_number = int(t * synth.rate)
    f.timestamp = t
    for key, (x, y, o) in now.items():
        nx, ny, _ = later.get(key, (x, y, o))
        vx, vy = (nx - x) / 0.01, (ny - y) / 0.01
        if key[0] == "ball":
            add_tracked_ball(f, x, y, vx, vy)
        else:
            add_tracked_robot(f, key[1], YELLOW if key[0] == "yellow" else BLUE, x, y, o, vx, vy)
    return p.SerializeToString()


def add_tracked_ball(f: Any, x: float, y: float, vx: float, vy: float) -> None:
    """Adds a ball on the grass to tracked frame ``f`` (also the demo match's writer)."""
    b = f.balls.add()
    b.pos.x, b.pos.y, b.pos.z = x, y, 0.0
    b.vel.x, b.vel.y, b.vel.z = vx, vy, 0.0


def add_tracked_robot(
    f: Any, rid: int, team: int, x: float, y: float, o: float, vx: float, vy: float
) -> None:
    """Adds robot ``rid`` of ``team`` (``YELLOW``/``BLUE``) to tracked frame ``f``."""
    r = f.robots.add()
    r.robot_id.id = rid
    r.robot_id.team = team
    r.pos.x, r.pos.y = x, y
    r.orientation = o
    r.vel.x, r.vel.y = vx, vy


def log_ns(t: float) -> int:
    """Receive time in ns of the synthetic logs' second ``t`` (``START_NS`` is second 0)."""
    return START_NS + round(t * 1e9)


def write_log(
    path: str | os.PathLike[str], synth: Synth | None = None, *, index: bool = False
) -> int:
    """Writes the synthetic match to ``path`` (gzip if it ends in ``.gz``); returns the records."""
    synth = synth or Synth()
    count = 0
    with LogWriter(path, index=index) as w:
        for ts, mtype, payload in records(synth):
            w.write(ts, mtype, payload)
            count += 1
    return count
