"""Ball in play through a whole match: one answer per instant for every reader of a log.

The SSL rules lift a set piece's restrictions once the ball has moved 0.05 m after the kick may
be taken, or after a timeout (:class:`~rolecall.rules.sslrules.inplay.BallInPlay`). Whether
that has happened at a moment depends on the match before it, not on where a reader starts or
how often it samples: :class:`LogPlay` tracks it once over the log, at the log's own frame rate
(:data:`TRACK_RATE`) on one time grid, and answers for any time. ``rolecall analyze --log``,
``rolecall cut`` (a moment and a stretch), ``rolecall report`` and the board's match player all
ask it, so they agree at every instant::

    play = LogPlay.track(log, us="yellow")
    state = play.state_at(12.5, world.referee)      # PlayState, from our side

Only the stretches where the answer can change are read: from a free kick (or the normal
start after a kick-off or penalty command) until the ball moves or the timeout; every other
command is known from the referee messages alone.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, replace

from ..sources.match import MatchLog
from ..sources.referee import command_for
from ..sslrules.inplay import FREE_KICKS, BallInPlay, PlayState
from ..world import World, mirror_referee

TRACK_RATE = 60.0
"""Frames per second the ball is followed at (the rate of the league's vision)."""
NEAR = 1e-3
"""Seconds within which a reader's frame may see a command change on either side of it."""


@dataclass(frozen=True)
class PlaySpan:
    """One referee command's stretch of the match and whether its ball came into play.

    Attributes:
        start: When the command came (seconds from the log's start).
        command: The command, from our side (``direct_free_them``).
        before: The state from ``start`` on.
        lifted_at: When the ball came into play within the stretch, or None.
        after: The state from ``lifted_at`` on, or None.
    """

    start: float
    command: str
    before: PlayState
    lifted_at: float | None = None
    after: PlayState | None = None

    def state(self, t: float) -> PlayState:
        """The state at ``t`` within this stretch."""
        if self.after is not None and self.lifted_at is not None and t >= self.lifted_at - 1e-9:
            return self.after
        return self.before


class LogPlay:
    """Whether the ball is in play at every instant of a match (see the module's text).

    Build it with :meth:`track`; the states are from the side of the colour it was built for.
    """

    def __init__(self, spans: list[PlaySpan], color: str) -> None:
        self.spans = spans
        self.color = color
        self._starts = [s.start for s in spans]

    @classmethod
    def track(cls, log: MatchLog, *, us: str = "yellow", until: float | None = None) -> LogPlay:
        """Tracks the match from its start (up to ``until`` seconds, default the end).

        Args:
            log: The match.
            us: Our colour or team name (the states say ``us`` and ``them`` for it).
            until: The last time a reader will ask about.
        """
        color = log.resolve_us(us)
        end = log.duration if until is None else min(until, log.duration)
        events: list[tuple[float, str]] = []
        for ev in log.commands():
            command = command_for(ev.command, color)
            if ev.t > end + NEAR:
                break
            if not events or events[-1][1] != command:
                events.append((ev.t, command))
        tracker = BallInPlay()
        spans: list[PlaySpan] = []
        base: World | None = None
        for i, (start, command) in enumerate(events):
            stop = events[i + 1][0] if i + 1 < len(events) else log.duration
            if command in FREE_KICKS or command == "normal_start":
                span, base = _follow(log, tracker, color, start, stop, command, base)
                if span is not None:
                    spans.append(span)
                    continue
            if base is None:
                base = log.world_at(start, us=color)
            # The ball is not read for other commands: their clock starts, nothing lifts.
            state = tracker.update(replace(base, referee=command), _grid(start))
            spans.append(PlaySpan(start, command, state))
        return cls(spans, color)

    def for_color(self, color: str) -> LogPlay:
        """The same tracking seen by the team of ``color`` (``us`` and ``them`` swap)."""
        if color == self.color:
            return self
        return LogPlay(
            [
                PlaySpan(
                    s.start,
                    mirror_referee(s.command),
                    s.before.mirrored(),
                    s.lifted_at,
                    None if s.after is None else s.after.mirrored(),
                )
                for s in self.spans
            ],
            color,
        )

    def span_at(self, t: float, command: str | None = None) -> PlaySpan | None:
        """The command's stretch at ``t``; with ``command``, the stretch of that command when a
        change lies within :data:`NEAR` of ``t`` (a reader's frame on the other side of it)."""
        i = bisect_right(self._starts, t) - 1
        if command is None:
            return self.spans[i] if i >= 0 else None
        for j in (i, i + 1, i - 1):
            if (
                0 <= j < len(self.spans)
                and self.spans[j].command == command
                and (j == i or abs(self.spans[max(i, j)].start - t) <= NEAR)
            ):
                return self.spans[j]
        return None

    def state_at(self, t: float, command: str | None = None) -> PlayState:
        """The state at ``t`` seconds, from our side.

        Args:
            t: Seconds from the log's start.
            command: The referee command of the reader's frame, from our side; when the match
                has no such command at ``t`` (before the first referee message), the state of
                that command seen alone.
        """
        span = self.span_at(t, command)
        if span is None:
            return PlayState.of(command or "normal_start")
        return span.state(t)

    def since(self, t: float, command: str | None = None) -> float | None:
        """When the command in force at ``t`` came (its set piece's clock starts there)."""
        span = self.span_at(t, command)
        return None if span is None else span.start

    def changes(self) -> list[tuple[float, PlayState]]:
        """Every change of state: ``(time, state from then on)``."""
        out: list[tuple[float, PlayState]] = []
        for s in self.spans:
            out.append((s.start, s.before))
            if s.after is not None and s.lifted_at is not None:
                out.append((s.lifted_at, s.after))
        return out


def _grid(t: float) -> float:
    """The first time of the tracking grid at or after ``t``."""
    return math.ceil(t * TRACK_RATE - 1e-6) / TRACK_RATE


def _follow(
    log: MatchLog,
    tracker: BallInPlay,
    color: str,
    start: float,
    stop: float,
    command: str,
    base: World | None,
) -> tuple[PlaySpan | None, World | None]:
    """Feeds the frames of a free kick or normal start until the ball is in play."""
    before: PlayState | None = None
    for frame in log.frames(start=_grid(start), end=stop, rate=TRACK_RATE, us=color):
        world = frame.world
        base = world
        if world.referee != command:
            if before is None:
                continue  # a frame on the grid before the message, by a rounding
            break
        state = tracker.update(world, frame.t)
        if before is None:
            before = state
            if state.in_play or not state.started:
                return PlaySpan(start, command, state), base
        elif state.in_play:
            return PlaySpan(start, command, before, frame.t, state), base
    if before is None:
        return None, base
    return PlaySpan(start, command, before), base


__all__ = ["NEAR", "TRACK_RATE", "LogPlay", "PlaySpan"]
