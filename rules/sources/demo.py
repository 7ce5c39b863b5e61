"""A demonstration match in the league's log layout: ``rolecall demo-log``.

About six and a half minutes (6:15) of a Division A game, both halves, played out by a small
simulation so that the referee's commands and the robots agree: robots drive (accelerating,
at most 2 m/s, 1.5 m/s under stop) toward spots a coach would expect for the command in force
(kick-off halves, 0.5 m from the ball under stop and free kicks, lined up behind the ball for
a penalty, the keeper in its goal); in play the team with the ball dribbles and passes, the
other presses. The script:

- kick-off yellow, play, the ball kicked out over a touch line, ball placement by blue with a
  placement point, blue's free kick kicked 2.5 s after the command (in play);
- yellow scores; ball placement to the centre, kick-off blue;
- a foul: yellow card for yellow 7, which leaves the field at the halfway line (and comes back
  when the card ends), a free kick for blue; a penalty for blue, saved by the keeper; a free
  kick for yellow;
- half time (the teams swap halves), kick-off blue, a yellow free kick, blue scores, kick-off
  yellow, the end.

SSL-Vision is four cameras (each a quarter of the field and 0.6 m more, 60 Hz, 2 mm noise,
2 ms apart); a tracker (an autoref's) publishes the merged frames with velocities; the game
controller sends its state at 10 Hz. Everything follows from the seed: the same seed gives the
same file, byte for byte.
"""

from __future__ import annotations

import math
import os
import random
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from .records import MESSAGE_REFEREE_2013, MESSAGE_VISION_2014, MESSAGE_VISION_TRACKER_2020
from .ssl_log_pb2 import BLUE, YELLOW, Referee, SSL_WrapperPacket, TrackerWrapperPacket
from .synth import START_NS, add_tracked_ball, add_tracked_robot, geometry_packet, log_ns
from .writer import LogWriter

RATE = 60.0
DT = 1.0 / RATE
HALF_LENGTH, HALF_WIDTH = 6.0, 4.5
BOUNDARY = 0.3
TEAMS = ("yellow", "blue")
NAMES = {"yellow": "Yellowstone", "blue": "Bluebirds"}
N = 11
KEEPER = 0
CARDED = ("yellow", 7)
CARD_SECONDS = 120.0
TRACKER_UUID = "3f6c2a1e-demo-4c1b-9e1f-autoref000001"
TRACKER_NAME = "Demo AutoRef"

# Formation spots in a team's own frame (u toward the goal it attacks, own goal at u = -6).
_HOME = (
    (-5.7, 0.0),
    (-3.8, -2.6),
    (-3.8, -0.9),
    (-3.8, 0.9),
    (-3.8, 2.6),
    (-2.2, -3.2),
    (-2.2, -1.1),
    (-2.2, 1.1),
    (-2.2, 3.2),
    (-0.9, -1.6),
    (-0.9, 1.6),
)
_KICKER = 10
_HOME_U = np.array([u for u, _ in _HOME])
_HOME_V = np.array([v for _, v in _HOME])
_MARGIN = np.array([HALF_LENGTH + 0.15, HALF_WIDTH + 0.15])
_INSIDE = np.array([HALF_LENGTH - 0.4, HALF_WIDTH - 0.4])


def _other(color: str) -> str:
    return "blue" if color == "yellow" else "yellow"


@dataclass
class _Ball:
    pos: np.ndarray = field(default_factory=lambda: np.zeros(2))
    vel: np.ndarray = field(default_factory=lambda: np.zeros(2))
    holder: tuple[str, int] | None = None
    receiver: tuple[str, int] | None = None
    """Who the ball rolling now is meant for (picks it up when near)."""


@dataclass
class _Referee:
    command: str = "HALT"
    counter: int = 0
    command_t: float = 0.0
    stage: str = "NORMAL_FIRST_HALF_PRE"
    score: dict[str, int] = field(default_factory=lambda: {"yellow": 0, "blue": 0})
    cards: dict[str, int] = field(default_factory=lambda: {"yellow": 0, "blue": 0})
    card_until: dict[str, float] = field(default_factory=dict)
    blue_on_positive: bool = True
    placement: tuple[float, float] | None = None


class _Match:
    """The simulation: robots, ball, referee; :meth:`run` yields one tick at a time."""

    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)
        self.t = 0.0
        # Both teams in one array each (yellow's rows first), and a view per team.
        self._pos, self._vel = np.zeros((2 * N, 2)), np.zeros((2 * N, 2))
        self._heading, self._on = np.zeros(2 * N), np.ones(2 * N, bool)
        self.pos = {"yellow": self._pos[:N], "blue": self._pos[N:]}
        self.vel = {"yellow": self._vel[:N], "blue": self._vel[N:]}
        self.heading = {"yellow": self._heading[:N], "blue": self._heading[N:]}
        self.on_field = {"yellow": self._on[:N], "blue": self._on[N:]}
        self.ball = _Ball()
        self.ref = _Referee()
        self.hold_since = 0.0
        self.k = 0
        self._formations: dict[tuple[str, str], tuple[int, np.ndarray]] = {}
        self.last_kick = "yellow"
        """The team that kicked the ball last."""
        for c in TEAMS:  # a scattered start: robots drive to their spots under stop
            for i in range(N):
                u, v = _HOME[i]
                self.pos[c][i] = self.to_vision(c, u * 0.8 - 0.6, v * 1.1)
                self.heading[c][i] = 0.0 if self.attack(c) > 0 else math.pi

    # -- frames --------------------------------------------------------------------------------

    def attack(self, color: str) -> float:
        """+1 when ``color`` attacks the goal at positive x."""
        defends_pos = self.ref.blue_on_positive == (color == "blue")
        return -1.0 if defends_pos else 1.0

    def to_vision(self, color: str, u: float, v: float) -> np.ndarray:
        a = self.attack(color)
        return np.array([a * u, a * v])

    def to_team(self, color: str, p: np.ndarray) -> tuple[float, float]:
        a = self.attack(color)
        return float(a * p[0]), float(a * p[1])

    # -- referee -------------------------------------------------------------------------------

    def command(self, name: str, placement: tuple[float, float] | None = None) -> None:
        self.ref.command = name
        self.ref.counter += 1
        self.ref.command_t = self.t
        self.ref.placement = placement

    # -- targets -------------------------------------------------------------------------------

    def formation(self, color: str, mode: str) -> np.ndarray:
        """Every robot's spot for ``mode`` (vision frame), renewed ten times a second."""
        key = (color, mode)
        hit = self._formations.get(key)
        if hit is None or self.k - hit[0] >= 6:
            hit = self._formations[key] = (self.k, self._formation(color, mode))
        return hit[1].copy()

    def _formation(self, color: str, mode: str) -> np.ndarray:
        a = self.attack(color)
        bu, bv = a * self.ball.pos[0], a * self.ball.pos[1]
        u, v = _HOME_U.copy(), _HOME_V.copy()
        if mode == "kickoff":
            u = np.minimum(u * 0.9, -0.3)
            r = np.hypot(u, v)
            near = r < 0.8
            u[near], v[near] = u[near] * 0.8 / r[near], v[near] * 0.8 / r[near]
        else:
            u = u + 0.45 * (bu + 1.0) + np.where(_HOME_U > -2.5, 0.8, 0.0) * (mode == "attack")
            v = v + 0.3 * (bv - v)
            u = np.minimum(u, np.where(np.abs(v) < 2.3, 3.7, 5.5))
            u = np.where(np.abs(v) < 2.0, np.maximum(u, -3.9), u)
        u[KEEPER], v[KEEPER] = -5.75, max(-0.7, min(0.7, 0.25 * bv))
        return np.stack((a * u, a * v), axis=1)

    def keep_off_ball(self, targets: np.ndarray, dist: float, skip: int | None = None) -> None:
        d = targets - self.ball.pos
        r = np.hypot(d[:, 0], d[:, 1])
        close = r < dist
        if skip is not None:
            close[skip] = False
        if close.any():
            r = np.maximum(r, 1e-6)
            targets[close] = self.ball.pos + d[close] / r[close, None] * dist

    def nearest(self, color: str, p: np.ndarray, *, keeper: bool = False) -> int:
        d = np.hypot(*(self.pos[color] - p).T)
        d[~self.on_field[color]] = np.inf
        if (color, 7) == CARDED and self.ref.card_until.get(color, -1) > self.t:
            d[CARDED[1]] = np.inf
        if not keeper:
            d[KEEPER] = np.inf
        return int(np.argmin(d))

    # -- motion --------------------------------------------------------------------------------

    def drive(self, targets: dict[str, np.ndarray], vmax: float) -> None:
        p, v = self._pos, self._vel
        goal = np.concatenate((targets["yellow"], targets["blue"]))
        inside = np.clip(goal, -_MARGIN, _MARGIN)
        if self.ref.card_until.get(CARDED[0], -1.0) > self.t:  # the carded robot leaves
            j = CARDED[1] + (0 if CARDED[0] == "yellow" else N)
            inside[j] = goal[j]
        d = inside - p
        dist = np.hypot(d[:, 0], d[:, 1])
        speed = np.minimum(vmax, np.sqrt(6.0 * dist))
        want = d * (speed / np.maximum(dist, 1e-9))[:, None]
        dv = want - v
        n = np.hypot(dv[:, 0], dv[:, 1])
        v += dv * np.minimum(1.0, 3.0 * DT / np.maximum(n, 1e-9))[:, None]
        if self.ref.command == "HALT":
            v[:] = 0.0
        p += v * DT
        to_ball = self.ball.pos - p
        self._heading[:] = np.arctan2(to_ball[:, 1], to_ball[:, 0])
        self._on[:] = (np.abs(p[:, 0]) < HALF_LENGTH + BOUNDARY + 0.12) & (
            np.abs(p[:, 1]) < HALF_WIDTH + BOUNDARY + 0.12
        )

    def step_ball(self) -> None:
        b = self.ball
        if b.holder is not None:
            c, i = b.holder
            h = self.heading[c][i] = self._hold_heading(c)
            b.pos = self.pos[c][i] + 0.11 * np.array([math.cos(h), math.sin(h)])
            b.vel = self.vel[c][i].copy()
            return
        speed = float(np.hypot(*b.vel))
        if speed > 0:
            new = max(0.0, speed - 0.4 * DT)  # rolling friction
            b.vel *= new / speed
            b.pos = b.pos + b.vel * DT
        if b.receiver is not None:
            c, i = b.receiver
            if np.hypot(*(self.pos[c][i] - b.pos)) < 0.14:
                self.take(c, i)

    def _hold_heading(self, color: str) -> float:
        return 0.0 if self.attack(color) > 0 else math.pi

    def take(self, color: str, i: int) -> None:
        self.ball.holder, self.ball.receiver = (color, i), None
        self.ball.vel = np.zeros(2)
        self.hold_since = self.t

    def kick(self, to: np.ndarray, speed: float, receiver: tuple[str, int] | None) -> None:
        b = self.ball
        d = to - b.pos
        r = float(np.hypot(*d)) or 1.0
        # Enough speed to get there against friction, arriving at about ``speed``.
        v0 = math.sqrt(speed**2 + 2 * 0.4 * r)
        if b.holder is not None:
            self.last_kick = b.holder[0]
        b.holder, b.receiver = None, receiver
        b.pos = b.pos + d / r * 0.02
        b.vel = d / r * v0

    def pass_target(self, color: str, *, forward: bool = True) -> int:
        holder = self.ball.holder
        assert holder is not None
        hu, _ = self.to_team(color, self.pos[color][holder[1]])
        choices = []
        for i in range(1, N):
            if i == holder[1] or not self.on_field[color][i]:
                continue
            if (color, i) == CARDED and self.ref.card_until.get(color, -1) > self.t:
                continue
            d = float(np.hypot(*(self.pos[color][i] - self.pos[color][holder[1]])))
            u, _v = self.to_team(color, self.pos[color][i])
            if 1.2 <= d <= 5.0:
                choices.append((i, 2.0 if (u > hu) == forward else 1.0))
        if not choices:
            return self.nearest(color, self.ball.pos)
        total = sum(w for _, w in choices)
        x = self.rng.random() * total
        for i, w in choices:
            x -= w
            if x <= 0:
                return i
        return choices[-1][0]


@dataclass(frozen=True)
class Tick:
    """One sixtieth of a second of the match, as the feeds report it."""

    t: float
    yellow: list[tuple[int, float, float, float, float, float]]
    """(id, x, y, orientation, vx, vy) of the robots on the field."""
    blue: list[tuple[int, float, float, float, float, float]]
    ball: tuple[float, float, float, float]
    referee: Referee | None


def _referee_message(m: _Match) -> Referee:
    ref = m.ref
    r = Referee()
    r.packet_timestamp = int(START_NS // 1000 + m.t * 1e6)
    r.stage = Referee.Stage.Value(ref.stage)
    r.command = Referee.Command.Value(ref.command)
    r.command_counter = ref.counter
    r.command_timestamp = int(START_NS // 1000 + ref.command_t * 1e6)
    for c, info in (("yellow", r.yellow), ("blue", r.blue)):
        info.name = NAMES[c]
        info.score = ref.score[c]
        info.red_cards = 0
        info.yellow_cards = ref.cards[c]
        info.timeouts = 4
        info.timeout_time = 300_000_000
        info.goalkeeper = KEEPER
        info.max_allowed_bots = N
        left = ref.card_until.get(c, -1.0) - m.t
        if left > 0:
            info.yellow_card_times.append(int(left * 1e6))
            info.max_allowed_bots = N - 1
    r.blue_team_on_positive_half = ref.blue_on_positive
    if ref.placement is not None:
        r.designated_position.x = ref.placement[0] * 1000
        r.designated_position.y = ref.placement[1] * 1000
    return r


def _script(m: _Match) -> Iterator[None]:
    """The match: a generator advanced once per tick (it sets targets and the referee)."""

    targets: dict[str, np.ndarray] = {}
    vmax = 1.5

    def tick() -> Iterator[None]:
        m.drive(targets, vmax)
        m.step_ball()
        yield

    def wait(seconds: float, plan: object) -> Iterator[None]:
        end = m.t + seconds
        while m.t < end - 1e-9:
            plan()  # type: ignore[operator]
            yield from tick()

    def stop_plan() -> None:
        for c in TEAMS:
            targets[c] = m.formation(c, "defend")
            m.keep_off_ball(targets[c], 0.75)
            _carded_away(c)

    def _carded_away(c: str) -> None:
        if (c, CARDED[1]) == CARDED and m.ref.card_until.get(c, -1) > m.t:
            y = -(HALF_WIDTH + BOUNDARY + 0.5)
            inside = abs(m.pos[c][CARDED[1]][1]) < HALF_WIDTH
            targets[c][CARDED[1]] = (
                (0.3, -HALF_WIDTH + 0.2) if inside and m.pos[c][CARDED[1]][0] > 0.4 else (0.3, y)
            )

    def halt() -> Iterator[None]:
        m.command("HALT")
        yield from wait(2.0, lambda: targets.update({c: m.pos[c].copy() for c in TEAMS}))

    def stop(seconds: float) -> Iterator[None]:
        m.command("STOP")
        if m.ball.holder is not None:  # the robot with the ball lets it go
            m.ball.holder = None
            m.ball.vel = np.zeros(2)
        m.ball.receiver = None
        nonlocal vmax
        vmax = 1.4
        yield from wait(seconds, stop_plan)

    def placement(team: str, point: tuple[float, float]) -> Iterator[None]:
        nonlocal vmax
        p = np.array(point)
        m.command(f"BALL_PLACEMENT_{team.upper()}", point)
        placer = m.nearest(team, m.ball.pos)
        vmax = 1.5
        m.ball.receiver = (team, placer)
        state = "fetch"
        while True:
            stop_plan()
            if state == "fetch":
                targets[team][placer] = m.ball.pos
                if m.ball.holder == (team, placer):
                    state = "carry"
            if state == "carry":
                # Drive so the ball (held 0.11 m ahead) ends on the point.
                h = m._hold_heading(team)
                targets[team][placer] = p - 0.11 * np.array([math.cos(h), math.sin(h)])
                if np.hypot(*(m.ball.pos - p)) < 0.03 and np.hypot(*m.vel[team][placer]) < 0.05:
                    m.ball.holder = None
                    m.ball.pos = p.copy()
                    m.ball.vel = np.zeros(2)
                    state = "leave"
                    leave_until = m.t + 1.5
            if state == "leave":
                targets[team][placer] = m.pos[team][placer] + (m.pos[team][placer] - p) * 4
                m.keep_off_ball(targets[team], 0.7)
                if m.t >= leave_until:
                    return
            yield from tick()

    def restart_kick(
        team: str, command: str, wait_s: float, to_pass: bool = True
    ) -> Iterator[None]:
        """A kicker walks to the ball, waits, then passes (the ball is then in play)."""
        nonlocal vmax
        kicker = m.nearest(team, m.ball.pos)
        end = m.t + wait_s

        def plan() -> None:
            mode = "kickoff" if command.startswith("PREPARE_KICKOFF") else "attack"
            for c in TEAMS:
                targets[c] = m.formation(
                    c, mode if c == team else ("kickoff" if mode == "kickoff" else "defend")
                )
                m.keep_off_ball(targets[c], 0.75, skip=kicker if c == team else None)
                _carded_away(c)
            h = m._hold_heading(team)
            targets[team][kicker] = m.ball.pos - 0.2 * np.array([math.cos(h), math.sin(h)])

        vmax = 1.5
        yield from wait(max(0.0, end - m.t), plan)
        m.take(team, kicker)
        m.step_ball()
        mate = m.pass_target(team, forward=not command.startswith("PREPARE_KICKOFF"))
        m.kick(m.pos[team][mate] + 0.3 * m.vel[team][mate], 2.0, (team, mate))

    def kickoff(team: str) -> Iterator[None]:
        m.command(f"PREPARE_KICKOFF_{team.upper()}")

        def plan() -> None:
            for c in TEAMS:
                targets[c] = m.formation(c, "kickoff")
                _carded_away(c)
            h = m._hold_heading(team)
            targets[team][_KICKER] = m.ball.pos - 0.25 * np.array([math.cos(h), math.sin(h)])

        yield from wait(4.0, plan)
        m.command("NORMAL_START")
        yield from wait(1.5, plan)
        m.take(team, _KICKER)
        m.step_ball()
        mate = 7 if team != CARDED[0] else 6
        m.kick(m.pos[team][mate], 2.0, (team, mate))

    def free_kick(team: str) -> Iterator[None]:
        m.command(f"DIRECT_FREE_{team.upper()}")
        yield from restart_kick(team, "DIRECT_FREE", 2.5)

    def play(seconds: float, turnovers: tuple[float, ...] = ()) -> Iterator[None]:
        """Open play: the holder dribbles forward and passes; a turnover gives the ball away."""
        nonlocal vmax
        vmax = 2.0
        end = m.t + seconds
        pending = sorted(m.t + s for s in turnovers)
        hold_for = 1.2
        while m.t < end or m.ball.holder is None:
            owner = (m.ball.holder or m.ball.receiver or (None, 0))[0]
            for c in TEAMS:
                targets[c] = m.formation(c, "attack" if c == owner else "defend")
                _carded_away(c)
            b = m.ball
            if b.holder is not None:
                c, i = b.holder
                h = m._hold_heading(c)
                targets[c][i] = m.pos[c][i] + 1.0 * np.array([math.cos(h), math.sin(h)])
                u, _ = m.to_team(c, m.pos[c][i])
                if u > 3.0 or i == KEEPER:
                    targets[c][i] = m.pos[c][i]
                presser = m.nearest(_other(c), b.pos)
                targets[_other(c)][presser] = b.pos + (m.pos[_other(c)][presser] - b.pos) * 0.6
                if pending and m.t >= pending[0]:
                    pending.pop(0)
                    rival = _other(c)
                    j = m.nearest(rival, b.pos + 2.5 * np.array([math.cos(h), math.sin(h)]))
                    m.kick(m.pos[rival][j], 1.5, (rival, j))
                elif m.t - m.hold_since >= hold_for and m.t < end:
                    mate = m.pass_target(c)
                    lead = np.clip(m.pos[c][mate] + 0.4 * m.vel[c][mate], -_INSIDE, _INSIDE)
                    m.kick(lead, 0.5 + 0.6 * m.rng.random(), (c, mate))
                    hold_for = 0.8 + 1.4 * m.rng.random()
            else:
                r = b.receiver
                if r is None:
                    near = {c: m.nearest(c, b.pos) for c in TEAMS}
                    c = min(TEAMS, key=lambda k: float(np.hypot(*(m.pos[k][near[k]] - b.pos))))
                    b.receiver = r = (c, near[c])
                c, i = r
                ahead = b.pos + b.vel * 0.35
                targets[c][i] = ahead
                # Open play stays on the field: a ball at the margin stops there.
                lim = np.abs(b.pos) > _INSIDE + 0.3
                if lim.any():
                    b.pos = np.clip(b.pos, -_INSIDE - 0.3, _INSIDE + 0.3)
                    b.vel[lim] = 0.0
            yield from tick()

    def attack_with(team: str, seconds: float = 6.0) -> Iterator[None]:
        """Play on until ``team`` holds the ball within 3.5 m of the goal it attacks."""
        end = m.t + seconds
        while True:
            b = m.ball
            if b.holder is not None and b.holder[0] != team and b.receiver is None:
                j = m.nearest(team, b.pos)
                m.kick(m.pos[team][j], 1.0, (team, j))
            if b.holder is not None and b.holder[0] == team:
                i = b.holder[1]
                u, v = m.to_team(team, m.pos[team][i])
                if u >= 2.5 or m.t >= end:
                    return
            for c in TEAMS:
                targets[c] = m.formation(c, "attack" if c == team else "defend")
                _carded_away(c)
            if b.holder is not None and b.holder[0] == team:
                i = b.holder[1]
                targets[team][i] = m.to_vision(team, 3.0, 0.6 * v)
            elif b.receiver is not None:
                c, i = b.receiver
                targets[c][i] = b.pos + b.vel * 0.35
            yield from tick()

    def shoot(goal: bool) -> Iterator[None]:
        """The holder shoots at the goal it attacks: in (a goal) or saved by the keeper."""
        c = (m.ball.holder or (None, 0))[0]
        assert c is not None
        rival = _other(c)
        gx = HALF_LENGTH * m.attack(c)
        if goal:
            m.kick(np.array([gx + 0.1 * m.attack(c), 0.55]), 4.0, None)
            while abs(m.ball.pos[0]) < HALF_LENGTH + 0.05:
                for k in TEAMS:
                    targets[k] = m.formation(k, "defend")
                    _carded_away(k)
                yield from tick()
            m.ball.vel = np.zeros(2)
            m.ref.score[c] += 1
            yield from wait(0.5, lambda: None)
        else:
            keeper = m.pos[rival][KEEPER]
            m.kick(keeper.copy(), 2.0, (rival, KEEPER))
            while m.ball.holder is None:
                for k in TEAMS:
                    targets[k] = m.formation(k, "defend")
                targets[rival][KEEPER] = m.ball.pos + m.ball.vel * 0.2
                yield from tick()

    def kick_out() -> Iterator[None]:
        """The holder's pass goes over the touch line; returns when the ball is out."""
        c = (m.ball.holder or (None, 0))[0]
        assert c is not None
        side = 1.0 if m.ball.pos[1] >= 0 else -1.0
        m.kick(np.array([m.ball.pos[0] + 1.0 * m.attack(c), side * (HALF_WIDTH + 0.25)]), 1.0, None)
        while abs(m.ball.pos[1]) < HALF_WIDTH + 0.05:
            yield from tick()
        m.ball.vel = np.zeros(2)  # it stops against the fence

    def penalty(team: str) -> Iterator[None]:
        """Penalty for ``team``: ball on the mark 8 m from the goal shot at, others 1 m behind."""
        nonlocal vmax
        gx = HALF_LENGTH * m.attack(team)
        mark = np.array([gx - 8.0 * m.attack(team), 0.0])
        m.command(f"PREPARE_PENALTY_{team.upper()}")
        m.ball.holder = m.ball.receiver = None
        m.ball.vel = np.zeros(2)
        kicker = _KICKER
        rival = _other(team)

        def plan() -> None:
            behind = mark[0] - 1.3 * m.attack(team)
            for c in TEAMS:
                tg = np.zeros((N, 2))
                row = 0
                for i in range(N):
                    if c == rival and i == KEEPER:
                        tg[i] = (gx, 0.0)
                        continue
                    if c == team and i == kicker:
                        tg[i] = mark - np.array([0.25 * m.attack(team), 0.0])
                        continue
                    slot = row * 2 + (0 if c == team else 1)
                    row += 1
                    tg[i] = (behind - 0.5 * m.attack(team) * (slot % 2), -4.0 + slot * 0.4)
                targets[c] = tg
                _carded_away(c)

        vmax = 1.5
        yield from wait(5.0, plan)
        m.command("NORMAL_START")
        yield from wait(2.0, plan)
        m.take(team, kicker)
        m.step_ball()
        yield from shoot(goal=False)

    # -- the match ---------------------------------------------------------------------------------
    ref = m.ref
    yield from halt()
    ref.stage = "NORMAL_FIRST_HALF_PRE"
    yield from stop(6.0)
    yield from kickoff("yellow")
    ref.stage = "NORMAL_FIRST_HALF"
    yield from play(34.0, turnovers=(9.0, 16.0, 25.0))
    yield from kick_out()
    out = m.ball.pos.copy()
    yield from stop(2.0)
    point = (float(np.clip(out[0], -5.5, 5.5)), float(np.sign(out[1]) * (HALF_WIDTH - 0.3)))
    kicker_team = _other(m.last_kick)
    yield from placement(kicker_team, point)
    yield from free_kick(kicker_team)
    yield from play(22.0, turnovers=(6.0, 14.0))
    scorer = "yellow"
    yield from attack_with(scorer)
    yield from shoot(goal=True)
    yield from stop(2.0)
    conceded = _other(scorer)
    yield from placement(conceded, (0.0, 0.0))
    yield from stop(1.5)
    yield from kickoff(conceded)
    yield from play(18.0, turnovers=(8.0,))
    # A foul by yellow: a yellow card for yellow 7, a free kick for blue.
    foul_at = m.ball.pos.copy()
    yield from stop(1.0)
    ref.cards["yellow"] += 1
    ref.card_until["yellow"] = m.t + CARD_SECONDS
    yield from stop(3.0)
    fk = (float(np.clip(foul_at[0], -4.0, 4.0)), float(np.clip(foul_at[1], -4.2, 4.2)))
    yield from placement("blue", fk)
    yield from free_kick("blue")
    yield from play(16.0, turnovers=(5.0, 11.0))
    # A foul in yellow's defence area: penalty for blue (saved).
    yield from stop(2.0)
    mark_x = HALF_LENGTH * m.attack("blue") - 8.0 * m.attack("blue")
    yield from placement("blue", (mark_x, 0.0))
    yield from stop(1.0)
    yield from penalty("blue")
    yield from play(16.0, turnovers=(7.0,))
    # A foul by blue: yellow's free kick where it happened.
    yield from stop(2.0)
    spot = m.ball.pos.copy()
    fk = (float(np.clip(spot[0], -4.0, 4.0)), float(np.clip(spot[1], -4.2, 4.2)))
    yield from placement("yellow", fk)
    yield from free_kick("yellow")
    yield from play(24.0, turnovers=(9.0, 17.0))
    yield from stop(2.0)
    # Half time: the teams change halves.
    ref.stage = "NORMAL_HALF_TIME"
    ref.blue_on_positive = not ref.blue_on_positive
    yield from placement("blue", (0.0, 0.0))
    yield from stop(14.0)
    ref.stage = "NORMAL_SECOND_HALF_PRE"
    yield from kickoff("blue")
    ref.stage = "NORMAL_SECOND_HALF"
    yield from play(30.0, turnovers=(10.0, 21.0))
    yield from kick_out()
    out = m.ball.pos.copy()
    yield from stop(2.0)
    point = (float(np.clip(out[0], -5.5, 5.5)), float(np.sign(out[1]) * (HALF_WIDTH - 0.3)))
    yield from placement("yellow", point)
    yield from free_kick("yellow")
    yield from play(20.0, turnovers=(4.0, 12.0))
    yield from play(14.0, turnovers=(7.0,))
    scorer = "blue"
    yield from attack_with(scorer)
    yield from shoot(goal=True)
    yield from stop(2.0)
    conceded = _other(scorer)
    yield from placement(conceded, (0.0, 0.0))
    yield from stop(1.0)
    yield from kickoff(conceded)
    yield from play(40.0, turnovers=(9.0, 20.0, 31.0))
    yield from stop(3.0)
    ref.stage = "POST_GAME"
    yield from halt()


def ticks(seed: int = 0) -> Iterator[Tick]:
    """The match, one tick (1/60 s) at a time."""
    m = _Match(seed)
    for k, _ in enumerate(_script(m), 1):
        m.t, m.k = k * DT, k
        rows = zip(
            m._pos[:, 0].tolist(),
            m._pos[:, 1].tolist(),
            m._heading.tolist(),
            m._vel[:, 0].tolist(),
            m._vel[:, 1].tolist(),
            m._on.tolist(),
            strict=True,
        )
        every = [(j % N, x, y, o, vx, vy) for j, (x, y, o, vx, vy, on) in enumerate(rows) if on]
        n_yellow = int(m._on[:N].sum())
        teams = {"yellow": every[:n_yellow], "blue": every[n_yellow:]}
        b = m.ball
        yield Tick(
            m.t,
            teams["yellow"],
            teams["blue"],
            (float(b.pos[0]), float(b.pos[1]), float(b.vel[0]), float(b.vel[1])),
            _referee_message(m) if k % 6 == 1 else None,
        )


def _cameras_see(cameras: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``(cameras, objects)``: which camera sees what (as :func:`.synth._camera_sees`)."""
    if cameras == 1:
        return np.ones((1, len(x)), bool)
    if cameras == 2:
        return np.stack((x <= 0.3, x >= -0.3))
    xs = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
    ys = np.array([-1.0, 1.0, -1.0, 1.0])[:, None]
    return (x * xs >= -0.3) & (y * ys >= -0.3)


def records(seed: int = 0, *, cameras: int = 4) -> Iterator[tuple[int, int, bytes]]:
    """Every record of the demonstration match in time order: (receive ns, type, payload)."""
    noise = np.random.default_rng(seed + 1)
    geo = geometry_packet().SerializeToString()
    for k, tick in enumerate(ticks(seed)):
        t = tick.t
        if tick.referee is not None:
            yield log_ns(t), MESSAGE_REFEREE_2013, tick.referee.SerializeToString()
        objs = tick.yellow + tick.blue
        n_yellow = len(tick.yellow)
        xs = np.array([o[1] for o in objs] + [tick.ball[0]])
        ys = np.array([o[2] for o in objs] + [tick.ball[1]])
        seen = _cameras_see(cameras, xs, ys).tolist()
        mm_x = (xs * 1000 + noise.normal(0.0, 2.0, (cameras, len(xs)))).tolist()
        mm_y = (ys * 1000 + noise.normal(0.0, 2.0, (cameras, len(xs)))).tolist()
        for cam in range(cameras):
            tc = t + cam * 0.002
            w = SSL_WrapperPacket()
            d = w.detection
            d.frame_number = k
            d.t_capture = tc
            d.t_sent = tc + 0.004
            d.camera_id = cam
            see, cx, cy = seen[cam], mm_x[cam], mm_y[cam]
            if see[-1]:
                d.balls.add(confidence=0.93, x=cx[-1], y=cy[-1], z=0.0)
            yellow, blue = d.robots_yellow, d.robots_blue
            for j, o in enumerate(objs):
                if see[j]:
                    (yellow if j < n_yellow else blue).add(
                        confidence=0.9, robot_id=o[0], x=cx[j], y=cy[j], orientation=o[3]
                    )
            yield log_ns(tc + 0.005), MESSAGE_VISION_2014, w.SerializeToString()
        yield log_ns(t + 0.012), MESSAGE_VISION_TRACKER_2020, _tracker(k, tick)
        if k % 120 == 0:
            yield log_ns(t + 0.013), MESSAGE_VISION_2014, geo


def _tracker(k: int, tick: Tick) -> bytes:
    p = TrackerWrapperPacket(uuid=TRACKER_UUID, source_name=TRACKER_NAME)
    f = p.tracked_frame
    f.frame_number = k
    f.timestamp = tick.t
    add_tracked_ball(f, *tick.ball)
    for team, robots in ((YELLOW, tick.yellow), (BLUE, tick.blue)):
        for robot in robots:
            add_tracked_robot(f, robot[0], team, *robot[1:])
    return p.SerializeToString()


def write_demo(path: str | os.PathLike[str], *, seed: int = 0) -> int:
    """Writes the demonstration match to ``path`` with an index record; returns the records.

    A name ending in ``.gz`` is written as one gzip stream (as the league publishes logs).
    """
    count = 0
    with LogWriter(path, index=True) as w:
        for ts, mtype, payload in records(seed):
            w.write(ts, mtype, payload)
            count += 1
    return count
