"""Changing division without losing the formation or the robots.

A world moved to another field keeps its shape: every position is scaled by the ratio of the
fields' half-lengths and half-widths, so keepers stay in their goals (Division B's keeper at
-4.3 m lands at -5.73 m in Division A) and every robot keeps its place relative to the lines.
Robots beyond the new field's maximum go to the bench, keeper first to stay on; a later switch
to a bigger field brings them back where they stood, relative to the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from ...rules import FieldGeometry, Robot, Team, Vec, World

Bench = Mapping[str, tuple[Robot, ...]]
"""Team name (``us``/``them``) → benched robots, positions as fractions of the half-field."""


def scaled(p: Vec, old: FieldGeometry, new: FieldGeometry) -> Vec:
    """``p`` on ``old`` moved to the same place relative to the lines of ``new``."""
    return Vec(p.x * new.half_length / old.half_length, p.y * new.half_width / old.half_width)


def _normalised(r: Robot, field: FieldGeometry) -> Robot:
    return replace(r, pos=Vec(r.pos.x / field.half_length, r.pos.y / field.half_width))


def _placed(r: Robot, field: FieldGeometry) -> Robot:
    return replace(r, pos=Vec(r.pos.x * field.half_length, r.pos.y * field.half_width))


def _fit(
    team: Team, field: FieldGeometry, bench: tuple[Robot, ...]
) -> tuple[Team, tuple[Robot, ...]]:
    robots = list(team.all_robots)
    ids = {r.id for r in robots}
    back = [r for r in bench if r.id not in ids]
    while back and len(robots) < field.max_robots:
        robots.append(_placed(back.pop(0), field))
    # The keeper stays on; then the lowest ids.
    robots.sort(key=lambda r: (r.id != team.keeper_id, r.id))
    kept, cut = robots[: field.max_robots], robots[field.max_robots :]
    benched = tuple(_normalised(r, field) for r in cut) + tuple(back)
    return replace(team, all_robots=tuple(sorted(kept, key=lambda r: r.id))), benched


def change_field(
    world: World, field: FieldGeometry, bench: Bench
) -> tuple[World, dict[str, tuple[Robot, ...]]]:
    """``world`` on ``field``: positions scaled, extra robots benched, benched ones brought back.

    Args:
        world: The current world.
        field: The new field.
        bench: Robots benched by earlier switches.

    Returns:
        The new world (positions not yet clamped: the caller sanitises) and the new bench.
    """
    old = world.field

    def move(team: Team) -> Team:
        return replace(
            team,
            all_robots=tuple(replace(r, pos=scaled(r.pos, old, field)) for r in team.all_robots),
        )

    us, bench_us = _fit(move(world.us), field, tuple(bench.get("us", ())))
    them, bench_them = _fit(move(world.them), field, tuple(bench.get("them", ())))
    ball = replace(world.ball, pos=scaled(world.ball.pos, old, field))
    return (
        replace(world, field=field, us=us, them=them, ball=ball),
        {"us": bench_us, "them": bench_them},
    )
