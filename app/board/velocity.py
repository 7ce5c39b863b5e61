"""Velocities on the board: set by a shift-drag from a piece, drawn as arrows (pure functions).

A piece's arrow runs from its centre to where it would be ``ARROW_SECONDS`` later at its
velocity, so a shift-drag from a robot to a point sets the velocity that reaches that point in
``ARROW_SECONDS``. Releasing on the piece itself (within its radius) sets it still. Speeds are
kept within what a scenario file may state (``MAX_ROBOT_SPEED``, ``MAX_BALL_SPEED`` of
:mod:`rolecall.rules.world`), so every world the board holds can be saved and read back.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ...rules import Vec, World
from ...rules.geometry import ZERO
from ...rules.world import BALL_RADIUS, MAX_BALL_SPEED, MAX_ROBOT_SPEED, ROBOT_RADIUS
from .world_edits import TEAMS, Entity, finite, team_of, with_team

ARROW_SECONDS = 0.5
"""An arrow is the way its piece goes in this many seconds (a 2 m/s robot: a 1 m arrow)."""
MIN_ARROW_SPEED = 0.1
"""Slower pieces get no arrow (vision noise makes robots at rest crawl a few cm/s)."""
HEAD_LENGTH = 0.12
"""Arrow head length in metres (at most a third of the arrow)."""
HEAD_ANGLE = math.radians(28.0)

RGB = tuple[int, int, int]
Segment = tuple[Vec, Vec]


def max_speed(entity: Entity) -> float:
    """The fastest velocity the board gives ``entity`` (m/s)."""
    return MAX_BALL_SPEED if entity.kind == "ball" else MAX_ROBOT_SPEED


def radius_of(entity: Entity) -> float:
    return BALL_RADIUS if entity.kind == "ball" else ROBOT_RADIUS


def velocity_from_pointer(entity: Entity, center: Vec, pointer: Vec) -> Vec | None:
    """The velocity a shift-drag from ``center`` to ``pointer`` sets (None for NaN input).

    The arrow's tip follows the pointer: ``(pointer - center) / ARROW_SECONDS``, capped at
    :func:`max_speed`; a pointer on the piece itself (within its radius, at least 0.09 m for the
    small ball) means standing still.
    """
    if not (finite(center) and finite(pointer)):
        return None
    d = pointer - center
    if d.norm <= max(radius_of(entity), ROBOT_RADIUS):
        return ZERO
    v = d / ARROW_SECONDS
    top = max_speed(entity)
    if v.norm > top:
        v = v * (top / v.norm)
    return Vec(round(v.x, 3), round(v.y, 3))


def velocity_of(world: World, entity: Entity) -> Vec | None:
    """``entity``'s velocity in ``world`` (None if that robot does not exist, and for the
    placement target, which has none)."""
    if entity.kind == "ball":
        return world.ball.vel
    if entity.team is None:
        return None
    robot = team_of(world, entity.team).robot(entity.id if entity.id is not None else -1)
    return None if robot is None else robot.vel


def with_velocity(world: World, entity: Entity, vel: Vec) -> World:
    """``world`` with ``entity`` moving at ``vel`` (capped at :func:`max_speed`; NaN: unchanged)."""
    if not finite(vel):
        return world
    top = max_speed(entity)
    if vel.norm > top:
        vel = vel * (top / vel.norm)
    if entity.kind == "ball":
        return replace(world, ball=replace(world.ball, vel=vel))
    assert entity.team is not None
    team = team_of(world, entity.team)
    robots = tuple(replace(r, vel=vel) if r.id == entity.id else r for r in team.all_robots)
    return with_team(world, entity.team, replace(team, all_robots=robots))


def arrow(center: Vec, vel: Vec, start_radius: float) -> list[Segment]:
    """An arrow for a piece at ``center`` moving at ``vel``: a shaft from the piece's edge to
    ``center + vel * ARROW_SECONDS`` and a two-stroke head; empty below ``MIN_ARROW_SPEED``."""
    vx, vy = vel
    speed = math.hypot(vx, vy)
    if not (math.isfinite(speed) and speed >= MIN_ARROW_SPEED):
        return []
    # plain floats, the same operations as the Vec arithmetic they stand for (a board draws
    # 23 arrows a frame)
    cx, cy = center
    ux, uy = vx / speed, vy / speed
    tx, ty = cx + vx * ARROW_SECONDS, cy + vy * ARROW_SECONDS
    tip = Vec(tx, ty)
    length = speed * ARROW_SECONDS
    k = min(start_radius, length * 0.5)
    head = min(HEAD_LENGTH, length / 3)
    back = math.atan2(-uy, -ux)
    segs: list[Segment] = [(Vec(cx + ux * k, cy + uy * k), tip)]
    for sign in (1.0, -1.0):
        a = back + sign * HEAD_ANGLE
        segs.append((tip, Vec(tx + math.cos(a) * head, ty + math.sin(a) * head)))
    return segs


def velocity_arrows(
    world: World, team_rgb: dict[str, RGB], ball_rgb: RGB
) -> tuple[list[Segment], list[RGB]]:
    """Every moving piece's arrow (robots in their team's colour, the ball in ``ball_rgb``)."""
    segs: list[Segment] = []
    colors: list[RGB] = []
    for team in TEAMS:
        t = team_of(world, team)
        rgb = team_rgb.get(t.color, (150, 150, 150))
        for r in t.all_robots:
            a = arrow(r.pos, r.vel, ROBOT_RADIUS)
            segs += a
            colors += [rgb] * len(a)
    a = arrow(world.ball.pos, world.ball.vel, BALL_RADIUS * 1.4)
    segs += a
    colors += [ball_rgb] * len(a)
    return segs, colors


__all__ = [
    "ARROW_SECONDS",
    "MIN_ARROW_SPEED",
    "arrow",
    "max_speed",
    "velocity_arrows",
    "velocity_from_pointer",
    "velocity_of",
    "with_velocity",
]
