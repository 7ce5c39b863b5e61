"""Ball in play on the board: the session's tracker of whose position rules hold.

The session feeds one :class:`~rolecall.rules.sslrules.inplay.BallInPlay` with every world it
analyses
and that world's time (:meth:`PlayTracker.update`), and hands the planners the result
(``Planner.step(world, play=...)``). The time is the sequence's in playback, with the keyframes
passed on the way fed too, with what they state (``ball_in_play:``), so the board agrees with
``rolecall check``; a log replay or the live feed passes its frames' own times
(``Session.step(t=...)``).

What is the board's own:

* **A coach's edit is not a kick.** When the ball moves while the time stands still (a drag,
  an undo, a scenario loaded, a referee command picked), its movement toward the 0.05 m is
  measured afresh from where it was put (:meth:`BallInPlay.moved_by_hand`): dragging the ball
  at their free kick explores the set piece, it does not take it. The first frame after an
  edit when time moves again is a jump too: a sequence is then tracked again from its first
  keyframe (as after a scrub back), a log from where it is.
* **The coach may declare it** (:meth:`PlayTracker.declare`): "the free kick is taken", "the
  kick-off is kicked", or take that back. Only where the rules can have it: a set piece whose
  kick may be taken (a free kick, the normal start after a kick-off or penalty); the
  declaration lasts until the command changes.

:class:`PlayInfo` is what the panel shows: the state, the set piece's timeout and the time left.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ...rules import Vec, World
from ...rules.scenario import Keyframe
from ...rules.sslrules.inplay import (
    BALL_MOVED,
    FREE_KICKS,
    KICKOFF_TIMEOUT,
    KICKS,
    BallInPlay,
    PlayState,
    free_kick_timeout,
)
from ...rules.sslrules.rulebook import spoken

COACH = "the coach"
"""Who states the ball in play when the coach declares it (``stated by the coach``)."""


@dataclass(frozen=True)
class PlayInfo:
    """Whether the ball is in play in the frame shown, and for how long the rules still hold.

    Attributes:
        state: The frame's :class:`PlayState` (from our point of view).
        t: The frame's time in seconds.
        since: When the set piece's clock started (seconds), or None.
        timeout: Seconds after which the set piece is in play anyway, when its kick may be taken
            and the rulebook has a timeout for it (kick-off 10 s; free kick 5 s in Division A,
            10 s in Division B); None otherwise.
    """

    state: PlayState
    t: float = 0.0
    since: float | None = None
    timeout: float | None = None

    @property
    def left(self) -> float | None:
        """Seconds left before the timeout, or None when there is none."""
        if self.timeout is None or self.since is None:
            return None
        return max(self.timeout - (self.t - self.since), 0.0)

    @property
    def declared(self) -> bool:
        """Whether the coach declared the ball in play."""
        return self.state.in_play and self.state.reason == f"stated by {COACH}"

    @property
    def can_declare(self) -> bool:
        """Whether the coach may declare the ball in play now (a kick that may be taken)."""
        s = self.state
        return not s.in_play and s.started and s.rules_for in KICKS

    @property
    def can_change(self) -> bool:
        """Whether the coach's *ball in play* switch does anything now (declare or take back)."""
        return self.can_declare or self.declared


def timeout_for(state: PlayState, world: World) -> float | None:
    """The set piece's timeout in seconds while its rules hold and its kick may be taken."""
    rules = state.rules_for
    if state.in_play or not state.started or rules is None:
        return None
    if rules in FREE_KICKS:
        return free_kick_timeout(world)
    if rules in ("prepare_kickoff_us", "prepare_kickoff_them"):
        return KICKOFF_TIMEOUT
    return None  # a penalty waits for the ball


class PlayTracker:
    """The board's :class:`BallInPlay`: fed every analysed world, in the board's time.

    One lives in the session (``session.play``); see the module docstring.
    """

    def __init__(self) -> None:
        self._tracker = BallInPlay()
        self._pending: bool | None = None
        self.source: Callable[[float, str], tuple[PlayState, float | None] | None] | None = None
        """The match's own answer (a log's :class:`~rolecall.rules.review.ball_in_play.LogPlay`):
        ``(t, command)`` → ``(state, when its command came)``, or None where it has none. While
        set, a frame the coach has not edited or declared takes it, so the board says what
        ``rolecall analyze --log``, ``cut`` and ``report`` say at that instant."""
        self.reset()

    def reset(self) -> None:
        """Forgets every frame seen (a new scenario or log, the board reset)."""
        self._tracker.reset()
        self._keyframes: tuple[Keyframe, ...] | None = None
        self._next = 0  # the first keyframe not yet fed
        self._last: tuple[float, str, Vec] | None = None  # time, command, ball fed last
        self._edited = False
        self._declared_in: str | None = None  # the command the coach declared in
        self.info: PlayInfo | None = None
        """The last frame's :class:`PlayInfo`, or None before the first frame."""

    def declare(self, in_play: bool) -> None:
        """The coach's statement for the next frame: the ball is in play (True) or not yet."""
        self._pending = bool(in_play)

    @property
    def pending(self) -> bool | None:
        """The coach's statement the next frame takes, or None."""
        return self._pending

    def update(self, world: World, t: float, *, keyframes: tuple[Keyframe, ...] = ()) -> PlayState:
        """The state of ``world`` at time ``t`` (seconds).

        Args:
            world: The world analysed (its referee command and ball are read).
            t: Its time: the sequence time, or a log's.
            keyframes: The sequence played (``scenario.keyframes``), if any: the keyframes up
                to ``t`` are fed first, once each, with what they state. Another tuple than
                the last frame's (compared by identity) starts the tracking afresh.
        """
        kfs = keyframes
        last = self._last
        jump = last is not None and t != last[0] and self._edited
        if (
            last is None
            or t < last[0]
            or kfs is not self._keyframes
            or (jump and kfs)  # a sequence after an edit: track it again from its start
        ):
            pending = self._pending
            self.reset()
            self._pending = pending
            self._keyframes = kfs
            last, jump = None, False
        tr = self._tracker
        while self._next < len(kfs) and kfs[self._next].t <= t:
            kf = kfs[self._next]
            self._next += 1
            try:
                tr.update(kf.world, kf.t, ball_in_play=kf.ball_in_play)
            except ValueError:  # checked when the scenario loaded; never stop the board
                tr.update(kf.world, kf.t)
            last = (kf.t, kf.world.referee, kf.world.ball.pos)
        ball = world.ball.pos
        if last is not None and t == last[0]:
            if (world.referee, ball) != last[1:]:
                self._edited = True  # the time stands still: the coach changed the world
                tr.moved_by_hand(world)
        elif jump:  # a log resumes after an edit: the ball jumps back, nobody kicked it
            tr.moved_by_hand(world)
            self._edited = False
        stated, self._pending = self._pending, None
        try:
            state = tr.update(world, t, ball_in_play=stated, stated_by=COACH)
        except ValueError:  # the rules cannot have it now (the command changed): dropped
            state = tr.update(world, t)
        since = tr.since
        if stated is not None:
            self._declared_in = world.referee
        elif self._declared_in != world.referee:
            self._declared_in = None
        if self.source is not None and not self._edited and self._declared_in is None:
            given = self.source(t, world.referee)
            if given is not None:
                state, since = given
        self._last = (t, world.referee, ball)
        self.info = PlayInfo(state, t, since, timeout_for(state, world))
        return state


def play_markdown(info: PlayInfo | None) -> str:
    """One line for the panel: whether the ball is in play, or what holds until when."""
    if info is None:
        return ""
    s = info.state
    if s.in_play:
        why = f" ({s.reason})" if s.reason else ""
        return f"**Ball in play**{why}: only the rules that always hold."
    rules = s.rules_for or s.command
    if rules == "halt":
        return "**Halt**: nobody moves."
    if rules in ("timeout_us", "timeout_them"):
        whose = "Our" if rules == "timeout_us" else "Their"
        return f"**{whose} timeout**: no position rules."
    name = _cap(spoken(rules))
    if s.command != rules:
        name += f" ({spoken(s.command)})"
    if not s.started:
        if rules in ("prepare_kickoff_us", "prepare_kickoff_them"):
            until = (
                f"the normal start, then until the ball moves {BALL_MOVED:g} m "
                f"or {KICKOFF_TIMEOUT:g} s pass"
            )
        elif rules in ("prepare_penalty_us", "prepare_penalty_them"):
            until = f"the normal start, then until the ball moves {BALL_MOVED:g} m"
        else:
            until = "the next command"
        return f"**{name}**: restrictions until {until}."
    until = f"the ball moves {BALL_MOVED:g} m"
    if info.timeout is not None:
        until += f" or {info.timeout:g} s pass"
        left = info.left
        if left is not None and left < info.timeout:
            until += f" ({left:.1f} s left)"
    return f"**{name}**: restrictions until {until} (or you tick *Ball in play*)."


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


__all__ = ["COACH", "PlayInfo", "PlayTracker", "play_markdown", "timeout_for"]
