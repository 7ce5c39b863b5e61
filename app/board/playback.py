"""Sequence playback and simulation: where the sequence is, and the worlds it shows.

:class:`Playback` holds the state (playing, time, speed, simulate, ...) and computes worlds; it
never changes the session's world itself. :class:`~rolecall.app.board.session.Session` calls it
under its lock and is the only writer of its settings (``Session.set_playback``, ``play``,
``pause``, ``seek``), so GUI callbacks and the frame worker never race on them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

from ...rules import Scenario, Vec, World
from ...rules.world import MAX_ROBOT_SPEED
from .world_edits import finite, sanitized, with_team

MAX_SPEED = 10.0
"""Fastest playback (times real time)."""
"""Fastest simulated robot, m/s."""


class Playback:
    """Playback state of one scenario.

    Args:
        scenario: The scenario whose keyframes are played, if any.

    Attributes:
        scenario: The scenario played.
        playing: Whether time advances.
        time: Current sequence time in seconds.
        speed: Playback speed factor.
        simulate: Our robots drive to their task points while the opponents follow the sequence.
        robot_speed: Simulated robot speed in m/s.
        loop: Start again at the end (off: playback stops on the last frame).
    """

    def __init__(self, scenario: Scenario | None = None) -> None:
        self.scenario = scenario
        self.playing = False
        self.time = 0.0
        self.speed = 1.0
        self.simulate = False
        self.robot_speed = 1.5
        self.loop = False

    @property
    def duration(self) -> float:
        return 0.0 if self.scenario is None else self.scenario.duration

    @property
    def has_sequence(self) -> bool:
        return self.scenario is not None and bool(self.scenario.keyframes) and self.duration > 0

    def configure(
        self,
        *,
        speed: float | None = None,
        simulate: bool | None = None,
        robot_speed: float | None = None,
        loop: bool | None = None,
    ) -> None:
        """Changes the settings given (``ValueError`` for a speed that is not a sane number)."""
        if speed is not None:
            self.speed = _bounded(speed, "speed", 0.0, MAX_SPEED)
        if robot_speed is not None:
            self.robot_speed = _bounded(robot_speed, "robot speed", 0.0, MAX_ROBOT_SPEED)
        if simulate is not None:
            self.simulate = bool(simulate)
        if loop is not None:
            self.loop = bool(loop)

    def clamped(self, t: float) -> float:
        return min(max(t, 0.0), self.duration)

    def world_at(self, t: float, current: World) -> World:
        """The sequence at ``t`` (while simulating, our robots stay as in ``current``)."""
        assert self.scenario is not None
        seq = sanitized(self.scenario.world_at(t))
        return with_team(seq, "us", current.us) if self.simulate else seq

    def edited(self, world: World) -> bool:
        """Whether ``world`` differs from what the sequence shows now (the coach changed it)."""
        return self.has_sequence and world != self.world_at(self.time, world)

    def advanced(self, dt: float) -> float:
        """The time ``dt`` wall seconds later, at the current speed (stops or loops at the end)."""
        t = self.time + dt * self.speed
        if t > self.duration:
            if self.loop:
                return 0.0
            self.playing = False
            return self.duration
        return t


def driven(world: World, targets: Mapping[int, Vec], speed: float, dt: float) -> World | None:
    """``world`` with our robots moved toward ``targets`` at ``speed`` for ``dt`` seconds.

    Returns None when no robot moved.
    """
    step = speed * dt
    robots = []
    moved_any = False
    for r in world.us.all_robots:
        target = targets.get(r.id)
        if target is None or not r.available or not finite(target):
            robots.append(r)
            continue
        d = target - r.pos
        dist = d.norm
        if dist < 1e-9:
            robots.append(r)
            continue
        k = min(1.0, step / dist)
        vel = d * (speed / dist) if k < 1.0 else Vec(0.0, 0.0)
        robots.append(replace(r, pos=r.pos + d * k, vel=vel))
        moved_any = True
    if not moved_any:
        return None
    return sanitized(with_team(world, "us", replace(world.us, all_robots=tuple(robots))))


def _bounded(value: float, what: str, lo: float, hi: float) -> float:
    v = float(value)
    if not math.isfinite(v) or not lo < v <= hi:
        raise ValueError(f"{what} must be a number above {lo:g} and at most {hi:g}, got {value!r}")
    return v


__all__ = ["Playback", "driven"]
