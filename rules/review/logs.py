"""Running the analyzer and the assigner over a recorded match (``rolecall analyze --log``)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Any, TextIO

from ..analyzer import TaskInfo
from ..planner import FrameResult, Planner
from ..playbook import Playbook
from ..sources.match import LogFrame, MatchLog
from ..sources.referee import other
from ..sslrules.inplay import PlayState
from ..testing.check import frame_record
from ..world import mirror_referee
from .ball_in_play import LogPlay


def parse_time(text: str) -> float:
    """Seconds from ``"75.5"``, ``"1:15.5"`` or ``"0:01:15.5"`` (hours:minutes:seconds).

    Raises:
        ValueError: Not a time.
    """
    parts = text.strip().split(":")
    if not 1 <= len(parts) <= 3 or any(p.strip() == "" for p in parts):
        raise ValueError(f"not a time: {text!r} (use seconds, m:ss or h:mm:ss)")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"not a time: {text!r} (use seconds, m:ss or h:mm:ss)") from None
    if any(v < 0 for v in values) or any(v >= 60 for v in values[1:]):
        raise ValueError(f"not a time: {text!r} (use seconds, m:ss or h:mm:ss)")
    seconds = 0.0
    for v in values:
        seconds = seconds * 60 + v
    return seconds


def format_time(t: float) -> str:
    """``m:ss.ss`` for a time in seconds (rounded first: 59.9956 s is ``1:00.00``)."""
    minutes, seconds = divmod(round(t, 2), 60.0)
    return f"{int(minutes)}:{seconds:05.2f}"


def analyze_log(
    log: MatchLog,
    playbook: Playbook,
    *,
    us: str = "yellow",
    team: str = "us",
    start: float = 0.0,
    end: float | None = None,
    rate: float = 60.0,
    play: LogPlay | None = None,
) -> Iterator[tuple[LogFrame, FrameResult]]:
    """Every frame of the stretch through one planner (hysteresis carries from frame to frame).

    Whether the ball is in play in each frame comes from the match as a whole
    (:class:`~.ball_in_play.LogPlay`): a free kick kicked before ``start`` is in play at
    ``start``, whatever the ``rate``.

    For ``team="them"`` the frames are built from their side (their colour as "us"), which is
    what their analyzer sees, and each result is turned back into our frame of reference, as
    ``Planner(team="them")`` gives it: the same answers without mirroring every world.

    Args:
        log: The match.
        playbook: The rules.
        us: Our colour or team name.
        team: Whose analyzer: ``us`` or ``them``.
        start: First frame, seconds from the start of the log.
        end: Last frame at most.
        rate: Frames per second.
        play: The match's ball-in-play tracking for our colour (tracked here when None).

    Yields:
        ``(frame, result)``; ``frame.world`` is the world the analyzer saw (for ``them``,
        seen from their side).
    """
    planner = Planner(playbook, team="us")
    frames = team_frames(log, us=us, team=team, start=start, end=end, rate=rate, play=play)
    for frame, state in frames:
        result = planner.step(frame.world, play=state)
        yield frame, result if team == "us" else _as_them(result)


def team_frames(
    log: MatchLog,
    *,
    us: str = "yellow",
    team: str = "us",
    start: float = 0.0,
    end: float | None = None,
    rate: float = 60.0,
    play: LogPlay | None = None,
) -> Iterator[tuple[LogFrame, PlayState]]:
    """Every frame of the stretch as ``team``'s analyzer sees it, with the state of play from
    its side: what :func:`analyze_log` gives its planner (arguments as there).

    For ``team="them"`` the frames are built from their side (their colour as "us") and the
    state is the match's, turned to their side.
    """
    if team not in ("us", "them"):
        raise ValueError(f"team must be 'us' or 'them', not {team!r}")
    color = log.resolve_us(us)
    seen_by = color if team == "us" else other(color)
    if play is None or play.color != color:
        play = LogPlay.track(log, us=color, until=end)
    for frame in log.frames(start=start, end=end, rate=rate, us=seen_by):
        referee = frame.world.referee
        if team == "us":
            yield frame, play.state_at(frame.t, referee)
        else:
            yield frame, play.state_at(frame.t, mirror_referee(referee)).mirrored()


def _as_them(r: FrameResult) -> FrameResult:
    """A result computed on their side's world, in our frame of reference."""

    def task(t: TaskInfo) -> TaskInfo:
        return TaskInfo(t.key, t.role, t.point.mirrored(), t.priority, t.source)

    return replace(
        r,
        team="them",
        tasks=[task(t) for t in r.tasks],
        dropped=[task(t) for t in r.dropped],
        targets={k: v.mirrored() for k, v in r.targets.items()},
        keeper_task=None if r.keeper_task is None else task(r.keeper_task),
    )


def our_referee(frame: LogFrame, result: FrameResult) -> str:
    """The frame's referee command from our point of view."""
    referee = frame.world.referee
    return mirror_referee(referee) if result.team == "them" else referee


def log_record(frame: LogFrame, result: FrameResult) -> dict[str, Any]:
    """One frame as JSON-ready data: the scenario record plus the log's time and referee."""
    record = frame_record(result, t=round(frame.t, 4))
    record["referee"] = our_referee(frame, result)
    if frame.referee is not None:
        record["command"] = frame.referee.command
        record["stage"] = frame.referee.stage
    return record


@dataclass
class Stretch:
    """Frames under one referee command, summarised for a coach."""

    start: float
    end: float
    referee: str
    frames: int = 0
    situations: dict[str, int] = field(default_factory=dict)
    switches: int = 0
    held: int = 0
    errors: int = 0
    worst_bottleneck: float = 0.0
    unit: str = "m"

    def line(self) -> str:
        sits = ", ".join(
            f"{name} {n * 100 // max(1, self.frames)}%"
            for name, n in sorted(self.situations.items(), key=lambda kv: -kv[1])
        )
        extra = f", {self.errors} rule errors" if self.errors else ""
        return (
            f"{format_time(self.start)}-{format_time(self.end)}  {self.referee:<22} "
            f"{self.frames:>6} frames  {sits}  switches {self.switches}, held {self.held}, "
            f"longest trip {self.worst_bottleneck:.2f} {self.unit}{extra}"
        )


def summarize(results: Iterator[tuple[LogFrame, FrameResult]]) -> Iterator[Stretch]:
    """One :class:`Stretch` per run of frames under the same referee command."""
    current: Stretch | None = None
    for frame, result in results:
        referee = our_referee(frame, result)
        if current is None or referee != current.referee:
            if current is not None:
                yield current
            current = Stretch(frame.t, frame.t, referee)
        current.end = frame.t
        current.frames += 1
        name = result.situation or "(none)"
        current.situations[name] = current.situations.get(name, 0) + 1
        current.switches += result.switched
        current.held += result.held
        current.errors += len(result.errors)
        current.worst_bottleneck = max(current.worst_bottleneck, result.bottleneck)
        current.unit = result.cost_unit  # metres, or seconds with the playbook's cost: time
    if current is not None:
        yield current


def write_json(
    out: TextIO,
    log: MatchLog,
    results: Iterator[tuple[LogFrame, FrameResult]],
    *,
    head: dict[str, Any],
) -> int:
    """Streams ``{...head, "frames": [...], "problems": [...]}`` to ``out``; returns frames.

    Records are written one at a time, so memory does not grow with the stretch.
    """
    out.write("{\n")
    for key, value in head.items():
        out.write(f"  {json.dumps(key)}: {json.dumps(value)},\n")
    out.write('  "frames": [')
    n = 0
    for frame, result in results:
        out.write(",\n    " if n else "\n    ")
        out.write(json.dumps(log_record(frame, result), separators=(",", ":")))
        n += 1
    out.write("\n  ],\n" if n else "],\n")
    problems = [{"offset": p.offset, "message": p.message} for p in log.problems]
    out.write(f'  "problems": {json.dumps(problems)},\n')
    out.write(f'  "more_problems": {log.index.more_problems}\n')
    out.write("}\n")
    return n
