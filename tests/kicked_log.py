"""A short match log whose set pieces are kicked, and one that is not (for ball-in-play tests).

0 s stop; 2 s blue's kick-off; 4 s normal start, the ball kicked at 5 s; 6 s stop; 8 s blue's
free kick, the ball still until it is kicked 1.4 m at 11 s; 13 s stop; 14 s yellow's free
kick that nobody takes (Division A: in play after 5 s, at 19 s); the log ends at 21 s. The
robots are :mod:`rolecall.rules.sources.synth`'s, one camera, no noise.
"""

from __future__ import annotations

import math
from pathlib import Path

from rolecall.rules.sources.records import MESSAGE_REFEREE_2013, MESSAGE_VISION_2014
from rolecall.rules.sources.ssl_log_pb2 import Referee, SSL_WrapperPacket
from rolecall.rules.sources.synth import START_NS, Synth, geometry_packet, truth
from rolecall.rules.sources.writer import LogWriter

DURATION = 21.0
COMMANDS = (
    (0.0, "STOP"),
    (2.0, "PREPARE_KICKOFF_BLUE"),
    (4.0, "NORMAL_START"),
    (6.0, "STOP"),
    (8.0, "DIRECT_FREE_BLUE"),
    (13.0, "STOP"),
    (14.0, "DIRECT_FREE_YELLOW"),
)
KICKOFF_KICK = 5.0
FREE_KICK_KICK = 11.0
"""When blue's free kick is taken (the ball moves 1.4 m in 0.3 s)."""


def ball_at(t: float) -> tuple[float, float]:
    """Where the ball is (vision metres)."""
    if t < 6.0:  # the kick-off: still at the centre, then rolled 1 m
        return (min(max(t - KICKOFF_KICK, 0.0), 0.5) * 2.0, 0.0)
    if t < 8.0:  # the stop: carried to the free kick's spot
        f = (t - 6.0) / 2.0
        return (1.0 + 1.0 * f, 1.0 * f)
    if t < 13.0:  # blue's free kick, kicked at 11 s
        f = min(max(t - FREE_KICK_KICK, 0.0), 0.3) / 0.3
        return (2.0 - 1.4 * f, 1.0)
    return (-1.5, -2.0)  # yellow's free kick spot: nobody kicks


def command_at(t: float) -> tuple[str, int]:
    i = max(j for j, (start, _) in enumerate(COMMANDS) if start <= t)
    return COMMANDS[i][1], i


def write(path: str | Path) -> Path:
    """Writes the log (gzip if the name ends in ``.gz``)."""
    synth = Synth(duration=DURATION, cameras=1)
    geo = geometry_packet().SerializeToString()
    with LogWriter(path) as w:
        for k in range(int(DURATION * 60)):
            t = k / 60.0
            if k % 6 == 0:
                command, counter = command_at(t)
                r = Referee()
                r.packet_timestamp = int(START_NS // 1000 + t * 1e6)
                r.stage = Referee.NORMAL_FIRST_HALF
                r.command = Referee.Command.Value(command)
                r.command_counter = counter
                r.command_timestamp = int(START_NS // 1000 + COMMANDS[counter][0] * 1e6)
                for info, name in ((r.yellow, "Yellowstone"), (r.blue, "Bluebirds")):
                    info.name = name
                    info.score = 0
                    info.red_cards = 0
                    info.yellow_cards = 0
                    info.timeouts = 4
                    info.timeout_time = 300_000_000
                    info.goalkeeper = 0
                r.blue_team_on_positive_half = True
                w.write(START_NS + round(t * 1e9), MESSAGE_REFEREE_2013, r)
            pkt = SSL_WrapperPacket()
            d = pkt.detection
            d.frame_number, d.t_capture, d.t_sent, d.camera_id = k, t, t + 0.001, 0
            for (kind, rid), (x, y, o) in truth(t, synth).items():
                if kind == "ball":
                    continue
                lst = d.robots_yellow if kind == "yellow" else d.robots_blue
                lst.add(confidence=0.9, robot_id=rid, x=x * 1000, y=y * 1000, orientation=o)
            bx, by = ball_at(t)
            d.balls.add(confidence=0.93, x=bx * 1000, y=by * 1000, z=0.0)
            w.write(START_NS + round((t + 0.003) * 1e9), MESSAGE_VISION_2014, pkt)
            if k % 120 == 0:
                w.write(START_NS + round((t + 0.004) * 1e9), MESSAGE_VISION_2014, geo)
    return Path(path)


def moved(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
