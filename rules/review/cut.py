"""Cutting a moment or a stretch out of a match as a scenario file (``rolecall cut``).

A moment becomes a single-world scenario (:func:`~rolecall.rules.scenario.dump_scenario`), a
stretch a sequence with one keyframe every ``every`` seconds. With a playbook, each world gets
the ``expect:`` block that pins what the rules decide now (situation, tasks per role, every
robot's task key, or role without a task: :mod:`..testing.expectations`), computed on the file
as written (positions rounded to the millimetre) and, for a sequence, through one planner as
``rolecall check`` runs it: the file passes as a test until the rules change. The file is
written by the one scenario writer, :mod:`..scenario`.
"""

from __future__ import annotations

from ..planner import Planner
from ..playbook import Playbook
from ..scenario import dump_scenario, dump_sequence, parse_scenario
from ..sources.match import MatchLog
from ..testing.check import run_frames
from ..testing.expectations import expectation
from ..world import World
from .logs import format_time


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
        return dump_scenario(parsed.world, name=title, expect=expectation(result, team=team))
    if to < at:
        raise ValueError(f"--to {format_time(to)} is before --at {format_time(at)}")
    if every < 0:
        raise ValueError(f"--every must not be negative, got {every:g}")
    title = f"{log.path.name} {format_time(at)}-{format_time(to)}, {color} is us"
    keyframes: list[tuple[float, World, str | None]] = []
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
    expects = {
        i: expectation(result, team=team) for i, result in run_frames(parsed, playbook, team)
    }
    return dump_sequence(keyframes, name=title, expect=expects)
