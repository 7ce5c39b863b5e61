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
from dataclasses import replace
from pathlib import Path

from ..planner import Planner
from ..playbook import Playbook
from ..scenario import Scenario, dump_scenario, dump_sequence, parse_scenario
from ..sources.match import MatchLog
from ..sslrules.inplay import FREE_KICKS, PREPARES, BallInPlay, PlayState
from ..testing.check import between_times, play_states, run_frames
from ..testing.expectations import expectation
from .ball_in_play import LogPlay
from .logs import format_time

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
                parsed.world, name=title, expect=expectation(result, team=team), ball_in_play=stated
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
    stated_at = {i: v for i, v in enumerate(statements) if v is not None}
    text = dump_sequence(
        keyframes, name=title, rate=None if step is None else rate, ball_in_play=stated_at
    )
    if playbook is None:
        return text
    parsed = parse_scenario(text, filename=title)
    expects = {
        i: expectation(result, team=team)
        for i, result in run_frames(parsed, playbook, team, step=step)
    }
    return dump_sequence(
        keyframes,
        name=title,
        expect=expects,
        rate=None if step is None else rate,
        ball_in_play=stated_at,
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
        for t in between_times(scenario, i, step):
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
