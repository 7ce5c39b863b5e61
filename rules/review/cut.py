"""Cutting a moment or a stretch out of a match as a scenario file (``rolecall cut``).

A moment becomes a single-world scenario (:func:`~rolecall.rules.scenario.dump_scenario`), a
stretch a sequence with one keyframe every ``every`` seconds. With a playbook, each world gets
the ``expect:`` block that pins what the rules decide now (situation, tasks per role, every
robot's role), computed on the file as written (positions rounded to the millimetre) and, for a
sequence, through one planner as ``rolecall check`` runs it: the file passes as a test until
the rules change.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import fields
from typing import Any

from ..geometry import ZERO, Vec
from ..planner import FrameResult, Planner
from ..playbook import Playbook
from ..scenario import dump_scenario, parse_scenario
from ..sources.match import MatchLog
from ..testing.check import run_frames
from ..world import FIELD_PRESETS, FieldGeometry, Team, World
from .logs import format_time


def expectation(result: FrameResult, team: str = "us") -> dict[str, Any]:
    """The ``expect:`` block pinning a frame: situation, tasks per role, roles per robot (and
    ``legal: false`` when the rules' points break an SSL rule)."""
    block: dict[str, Any] = {
        "situation": result.situation,
        "tasks": dict(sorted(Counter(t.role for t in result.tasks).items())),
        "roles": {int(k): str(v) for k, v in sorted(result.roles.items())},
    }
    if team != "us":
        block["team"] = team
    if result.violations:  # the rules' own points break an SSL rule: the test says so
        block["legal"] = False
    return block


def cut_scenario(
    log: MatchLog,
    *,
    at: float,
    to: float | None = None,
    every: float = 0.25,
    us: str = "yellow",
    playbook: Playbook | None = None,
    team: str = "us",
) -> str:
    """The scenario file text for the moment ``at`` (or the stretch ``at``..``to``).

    Args:
        log: The match.
        at: Seconds from the start of the log.
        to: End of the stretch; None for a single moment.
        every: Seconds between keyframes of a stretch (0: every 60 Hz frame).
        us: Our colour or team name.
        playbook: The rules to pin as expectations; None writes no ``expect:``.
        team: Whose analyzer the expectations are about.

    Raises:
        ValueError: ``to`` before ``at``, a negative ``every``, or a time outside the log.
    """
    color = log.resolve_us(us)
    if not 0 <= at <= log.duration:
        raise ValueError(
            f"--at {format_time(at)} is outside the log (0:00.00-{format_time(log.duration)})"
        )
    title = f"{log.path.name} at {format_time(at)}, {color} is us"
    if to is None:
        world = log.world_at(at, us=color)
        text = dump_scenario(world, name=title)
        if playbook is None:
            return text
        parsed = parse_scenario(text, filename=title)
        result = Planner(playbook, team=team).step(parsed.world)
        return dump_scenario(parsed.world, name=title, expect=expectation(result, team))
    if to < at:
        raise ValueError(f"--to {format_time(to)} is before --at {format_time(at)}")
    if every < 0:
        raise ValueError(f"--every must not be negative, got {every:g}")
    title = f"{log.path.name} {format_time(at)}-{format_time(to)}, {color} is us"
    keyframes: list[tuple[float, World, str]] = []
    next_t = at
    for frame in log.frames(start=at, end=to, us=color):
        if frame.t + 1e-9 >= next_t:
            note = f"log {format_time(frame.t)}"
            if frame.referee is not None:
                note += f", {frame.referee.command}"
            keyframes.append((round(frame.t - at, 4), frame.world, note))
            next_t = frame.t + every
    text = dump_sequence(keyframes, name=title)
    if playbook is None:
        return text
    parsed = parse_scenario(text, filename=title)
    expects = [expectation(result, team) for _i, result in run_frames(parsed, playbook, team)]
    return dump_sequence(keyframes, name=title, expects=expects)


def _num(v: float) -> str:
    r = round(v, 3)
    return "0" if r == 0 else f"{r:g}"


def _vec(v: Vec) -> str:
    return f"[{_num(v.x)}, {_num(v.y)}]"


def _field_text(f: FieldGeometry) -> str:
    if f.name in FIELD_PRESETS and FIELD_PRESETS[f.name] == f:
        return f.name
    names = [x.name for x in fields(FieldGeometry) if x.name != "name"]
    return "{" + ", ".join(f"{n}: {_num(getattr(f, n))}" for n in names) + "}"


def _team_lines(name: str, team: Team, prev: Team | None) -> list[str]:
    keeper = "~" if team.keeper_id is None else str(team.keeper_id)
    lines = [f"    {name}:"]
    if prev is None:
        lines.append(f"      color: {team.color}")
    lines.append(f"      keeper: {keeper}")
    body = []
    before = {r.id: r for r in prev.all_robots} if prev is not None else {}
    for r in team.all_robots:
        old = before.pop(r.id, None)
        parts = [f"pos: {_vec(r.pos)}"]
        # A keyframe changes only what it names: say the velocity and availability whenever
        # they differ from the default or from the frame before, so nothing is inherited.
        if r.vel != ZERO or (old is not None and old.vel != ZERO):
            parts.append(f"vel: {_vec(r.vel)}")
        if not r.available or (old is not None and not old.available):
            parts.append(f"available: {'true' if r.available else 'false'}")
        if r.orientation is not None:
            parts.append(f"orientation: {_num(r.orientation)}")
        body.append(f"        {r.id}: {{{', '.join(parts)}}}")
    body += [f"        {rid}: ~" for rid in sorted(before)]
    if body:
        lines.append("      robots:")
        lines += body
    elif prev is None:
        lines.append("      robots: {}")
    return lines


def _expect_flow(block: dict[str, Any]) -> str:
    parts = []
    if block.get("team"):
        parts.append(f"team: {block['team']}")
    if block.get("situation") is not None:
        parts.append(f"situation: {block['situation']}")
    tasks = ", ".join(f"{k}: {v}" for k, v in sorted(block.get("tasks", {}).items()))
    parts.append(f"tasks: {{{tasks}}}")
    roles = ", ".join(f"{k}: {v}" for k, v in sorted(block.get("roles", {}).items()))
    parts.append(f"roles: {{{roles}}}")
    return "{" + ", ".join(parts) + "}"


def dump_sequence(
    keyframes: list[tuple[float, World, str]],
    *,
    name: str | None = None,
    expects: list[dict[str, Any]] | None = None,
) -> str:
    """A sequence file: one keyframe per ``(t, world, note)``, each stating every robot.

    Args:
        keyframes: Times (seconds, increasing), worlds (one field) and notes.
        name: Optional title.
        expects: Optional ``expect:`` block per keyframe.
    """
    if not keyframes:
        raise ValueError("a sequence needs at least one keyframe")
    lines = []
    if name:
        lines.append('name: "' + name.replace("\\", "\\\\").replace('"', '\\"') + '"')
    lines += [f"field: {_field_text(keyframes[0][1].field)}", "frames:"]
    prev: World | None = None
    for i, (t, world, note) in enumerate(keyframes):
        lines.append(f"  - t: {f'{t:.4f}'.rstrip('0').rstrip('.') or '0'}")
        lines.append('    note: "' + note.replace('"', "'") + '"')
        lines.append(f"    referee: {world.referee}")
        if world.placement is not None:
            lines.append(f"    placement: {_vec(world.placement)}")
        elif prev is not None and prev.placement is not None:
            lines.append("    placement: ~")
        lines += _team_lines("us", world.us, prev.us if prev else None)
        lines += _team_lines("them", world.them, prev.them if prev else None)
        if world.ball.vel != ZERO or (prev is not None and prev.ball.vel != ZERO):
            lines.append(f"    ball: {{pos: {_vec(world.ball.pos)}, vel: {_vec(world.ball.vel)}}}")
        else:
            lines.append(f"    ball: {_vec(world.ball.pos)}")
        if expects is not None:
            lines.append(f"    expect: {_expect_flow(expects[i])}")
        prev = world
    return "\n".join(lines) + "\n"
