"""Cutting a moment or a stretch out of a match as a scenario file (``rolecall cut``).

A moment becomes a single-world scenario (:func:`~rolecall.rules.scenario.dump_scenario`), a
stretch a sequence with one keyframe every ``every`` seconds. With a playbook, each world gets
the ``expect:`` block that pins what the rules decide now (situation, tasks per role, every
robot's role), computed on the file as written (positions rounded to the millimetre) and, for a
sequence, through one planner as ``rolecall check`` runs it: the file passes as a test until
the rules change.
"""

from __future__ import annotations

import copy
import math
import re
from collections import Counter
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from ..geometry import ZERO, Vec
from ..planner import FrameResult, Planner
from ..playbook import Playbook
from ..scenario import Scenario, dump_scenario, parse_scenario
from ..sources.match import MatchLog
from ..sslrules.inplay import FREE_KICKS, PREPARES, BallInPlay, PlayState
from ..testing.check import play_states, run_frames
from ..world import FIELD_PRESETS, FieldGeometry, Team, World
from .ball_in_play import LogPlay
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


CUT_RATE = 20.0
"""Frames per second a cut stretch's expectations are decided at, and ``rolecall check``
replays it at (the file's ``rate:``): the rate the board plays a sequence back at."""


def cut_scenario(
    log: MatchLog,
    *,
    at: float,
    to: float | None = None,
    every: float = 0.25,
    us: str = "yellow",
    playbook: Playbook | None = None,
    team: str = "us",
    play: LogPlay | None = None,
    rate: float = CUT_RATE,
) -> str:
    """The scenario file text for the moment ``at`` (or the stretch ``at``..``to``).

    Whether the ball is in play comes from the match (:class:`~.ball_in_play.LogPlay`): the file
    states ``ball_in_play:`` where ``rolecall check``'s own tracking of the file would say
    otherwise, and a moment or stretch that opens in the normal start after a kick-off or
    penalty gets a first keyframe with that command, so the file keeps its positions.

    Args:
        log: The match.
        at: Seconds from the start of the log.
        to: End of the stretch; None for a single moment.
        every: Seconds between keyframes of a stretch (0: every 60 Hz frame).
        us: Our colour or team name.
        playbook: The rules to pin as expectations; None writes no ``expect:``.
        team: Whose analyzer the expectations are about.
        play: The match's ball-in-play tracking for our colour (tracked here when None).
        rate: Frames per second a stretch's expectations are decided at (written as
            ``rate:``; ``rolecall check`` replays the file at it).

    Raises:
        ValueError: ``to`` before ``at``, a negative ``every``, or a time outside the log.
    """
    color = log.resolve_us(us)
    if not 0 <= at <= log.duration:
        raise ValueError(
            f"--at {format_time(at)} is outside the log (0:00.00-{format_time(log.duration)})"
        )
    if to is not None and to < at:
        raise ValueError(f"--to {format_time(to)} is before --at {format_time(at)}")
    if every < 0:
        raise ValueError(f"--every must not be negative, got {every:g}")
    if not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"rate must be a positive number of frames per second, not {rate}")
    if play is None or play.color != color:
        play = LogPlay.track(log, us=color, until=at if to is None else to)
    if to is None:
        title = f"{log.path.name} at {format_time(at)}, {color} is us"
        world = log.world_at(at, us=color)
        state = play.state_at(at, world.referee)
        if not _opens_after_kickoff(state):
            stated = True if state.in_play and state.command in FREE_KICKS else None
            text = dump_scenario(world, name=title, ball_in_play=stated)
            if playbook is None:
                return text
            parsed = parse_scenario(text, filename=title)
            result = Planner(playbook, team=team).step(parsed.world, play=play_states(parsed)[0])
            return dump_scenario(
                parsed.world, name=title, expect=expectation(result, team), ball_in_play=stated
            )
        keyframes = [(0.0, world, f"log {format_time(at)}")]
        states = [state]
        step = None  # a moment is its two keyframes: nothing between them to replay
    else:
        title = f"{log.path.name} {format_time(at)}-{format_time(to)}, {color} is us"
        keyframes, states = [], []
        next_t = at
        for frame in log.frames(start=at, end=to, us=color):
            if frame.t + 1e-9 >= next_t:
                note = f"log {format_time(frame.t)}"
                if frame.referee is not None:
                    note += f", {frame.referee.command}"
                keyframes.append((round(frame.t - at, 4), frame.world, note))
                states.append(play.state_at(frame.t, frame.world.referee))
                next_t = frame.t + every
        step = 1.0 / rate
    if states and _opens_after_kickoff(states[0]):
        # check's tracking starts at the first keyframe: a normal start alone is in play, so
        # the kick-off (or penalty) command comes first, with the same positions.
        first = keyframes[0][1]
        rules_for = states[0].rules_for
        assert rules_for is not None
        lead = (0.0, replace(first, referee=rules_for), f"{rules_for} before the normal start")
        shift = 1.0 / rate
        keyframes = [lead] + [(round(t + shift, 4), w, n) for t, w, n in keyframes]
        states = [PlayState.of(rules_for), *states]
    text = dump_sequence(keyframes, name=title, rate=None if step is None else rate)
    statements = _statements(parse_scenario(text, filename=title), states, step)
    text = dump_sequence(
        keyframes, name=title, rate=None if step is None else rate, statements=statements
    )
    if playbook is None:
        return text
    parsed = parse_scenario(text, filename=title)
    expects = [
        expectation(result, team) for _i, result in run_frames(parsed, playbook, team, step=step)
    ]
    return dump_sequence(
        keyframes,
        name=title,
        expects=expects,
        rate=None if step is None else rate,
        statements=statements,
    )


def _opens_after_kickoff(state: PlayState) -> bool:
    """A normal start whose kick-off or penalty positions still hold: a file cannot start so."""
    return state.command == "normal_start" and state.rules_for in PREPARES


def _statements(
    scenario: Scenario, states: list[PlayState], step: float | None
) -> list[bool | None]:
    """``ball_in_play:`` per keyframe where check's tracking of the file (keyframes and the
    worlds between them every ``step``) would differ from the match's ``states``."""
    out: list[bool | None] = []
    tracker = BallInPlay()
    frames = scenario.keyframes
    for i, kf in enumerate(frames):
        if step is not None and i > 0:
            prev = frames[i - 1].t
            n = math.ceil((kf.t - prev) / step - 1e-9)
            for k in range(1, n):
                t = prev + k * step
                tracker.update(scenario.world_at(t), t)
        trial = copy.copy(tracker)
        if trial.update(kf.world, kf.t).in_play == states[i].in_play:
            tracker = trial
            out.append(None)
            continue
        try:
            tracker.update(kf.world, kf.t, ball_in_play=states[i].in_play)
            out.append(states[i].in_play)
        except ValueError:  # the file cannot say it (the rules cannot have it there)
            tracker = trial
            out.append(None)
    return out


def cut_name(log_path: Path, at: float, to: float | None) -> str:
    """A plain file name for a cut: ``cut_<log>_12m31s5.yaml`` (letters, digits, ``_``)."""
    stem = log_path.name
    for suffix in (".gz", ".log"):
        stem = stem.removesuffix(suffix)
    stem = re.sub(r"[^A-Za-z0-9]+", "_", stem).strip("_")[:40] or "match"

    def clock(t: float) -> str:
        tenths = round(t * 10)
        minutes, rest = divmod(tenths, 600)
        return f"{minutes}m{rest // 10:02d}s{rest % 10}"

    span = clock(at) + ("" if to is None else f"_to_{clock(to)}")
    return f"cut_{stem}_{span}.yaml"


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
    rate: float | None = None,
    statements: list[bool | None] | None = None,
) -> str:
    """A sequence file: one keyframe per ``(t, world, note)``, each stating every robot.

    Args:
        keyframes: Times (seconds, increasing), worlds (one field) and notes.
        name: Optional title.
        expects: Optional ``expect:`` block per keyframe.
        rate: The frame rate the expectations were decided at (``rate:``), if any.
        statements: Optional ``ball_in_play:`` per keyframe (None: not stated).
    """
    if not keyframes:
        raise ValueError("a sequence needs at least one keyframe")
    lines = []
    if name:
        lines.append('name: "' + name.replace("\\", "\\\\").replace('"', '\\"') + '"')
    if rate is not None:
        lines.append(f"rate: {rate:g}")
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
        if statements is not None and statements[i] is not None:
            lines.append(f"    ball_in_play: {'true' if statements[i] else 'false'}")
        if expects is not None:
            lines.append(f"    expect: {_expect_flow(expects[i])}")
        prev = world
    return "\n".join(lines) + "\n"
