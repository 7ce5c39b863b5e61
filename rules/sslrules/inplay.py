"""Ball in play: which referee command's position rules hold this frame.

The SSL rules restrict where robots may stand until the ball is in play: at once after a force
start; after a kick-off, free kick or penalty once the ball has moved 0.05 m, or after the
rulebook's timeout (10 s for a kick-off; 5 s for a free kick in Division A, 10 s in Division B;
a penalty has none here). A normal start that follows a kick-off or penalty command keeps that
command's positions until then.

:class:`PlayState` is the answer for one frame; :meth:`PlayState.of` gives it for a world seen
alone (no history), :class:`BallInPlay` tracks it through a sequence of frames with times::

    tracker = BallInPlay()
    for t, world in frames:                    # in time order; a jump back starts afresh
        play = tracker.update(world, t)        # PlayState
        frame = planner.step(world, play=play)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..world import World, mirror_referee

BALL_MOVED = 0.05
"""Metres the ball must move for a kick-off, free kick or penalty to be in play."""
KICKOFF_TIMEOUT = 10.0
"""Seconds after the normal start after which a kick-off is in play anyway."""
FREE_KICK_TIMEOUT = {"division_a": 5.0, "division_b": 10.0}
"""Seconds after the free-kick command after which the ball is in play anyway."""

PLAY_NAMES: tuple[str, ...] = ("ball_in_play", "rules_for")
"""The names rule expressions read from the play state (beside the world's names)."""

IN_PLAY_COMMANDS = frozenset({"normal_start", "force_start"})
FREE_KICKS = frozenset(
    {"direct_free_us", "direct_free_them", "indirect_free_us", "indirect_free_them"}
)
PREPARES = frozenset(
    {"prepare_kickoff_us", "prepare_kickoff_them", "prepare_penalty_us", "prepare_penalty_them"}
)
KICKS = FREE_KICKS | PREPARES
"""Commands after which the ball comes into play by being kicked."""


def free_kick_timeout(world: World) -> float:
    """The free-kick timeout for this world's field (Division A: 5 s, otherwise 10 s)."""
    f = world.field
    if f.name in FREE_KICK_TIMEOUT:
        return FREE_KICK_TIMEOUT[f.name]
    return FREE_KICK_TIMEOUT["division_a" if f.max_robots >= 11 else "division_b"]


@dataclass(frozen=True, init=False)
class PlayState:
    """Which position rules hold in one frame.

    Attributes:
        command: The referee command of the frame (from the analysed team's point of view).
        rules_for: The command whose position rules hold: ``command`` itself, or the kick-off
            or penalty command during the normal start that follows it; None when the ball is
            in play (only the rules that always hold remain).
        started: The kick may be taken (free kick, or the normal start after a kick-off or
            penalty command): our kicker may touch the ball.
        reason: Why the ball is in play (``force start``, ``ball moved 0.06 m``,
            ``5 s passed``, ``stated by the scenario``), or empty.
    """

    command: str
    rules_for: str | None
    started: bool = False
    reason: str = ""

    def __init__(
        self, command: str, rules_for: str | None, started: bool = False, reason: str = ""
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many;
        # measured against the generated one in the note above rules.shapes.Disc).
        d = self.__dict__
        d["command"] = command
        d["rules_for"] = rules_for
        d["started"] = started
        d["reason"] = reason

    @property
    def in_play(self) -> bool:
        """Whether the ball is in play (only the always-rules hold)."""
        return self.rules_for is None

    @classmethod
    def of(cls, command: str, *, ball_in_play: bool | None = None) -> PlayState:
        """The state of a world seen alone, without the frames before it.

        A free kick, kick-off or penalty command holds its rules; normal and force start are in
        play. ``ball_in_play`` states it: ``True`` for a free kick already taken, ``False``
        (the default for set pieces) for one not yet taken.

        Raises:
            ValueError: When the statement contradicts the command (a ball in play at stop, or
                a normal start that is not in play: that needs the command before it).
        """
        if command in IN_PLAY_COMMANDS:
            if ball_in_play is False:
                raise ValueError(
                    f"ball_in_play: false with {command}: a normal start keeps kick-off or "
                    "penalty positions only after the prepare_kickoff/prepare_penalty command; "
                    "write a sequence whose earlier keyframe has that command"
                )
            return cls(command, None, True, command.replace("_", " "))
        if ball_in_play:
            if command not in FREE_KICKS:
                raise ValueError(
                    f"ball_in_play: true with {command}: only a free kick (or a normal or "
                    "force start) can have the ball in play"
                )
            return cls(command, None, True, "stated by the scenario")
        return cls(command, command, command in FREE_KICKS)

    def mirrored(self) -> PlayState:
        """The same state seen by the other team (``_us`` and ``_them`` swap)."""
        return replace(
            self,
            command=mirror_referee(self.command),
            rules_for=None if self.rules_for is None else mirror_referee(self.rules_for),
        )


class BallInPlay:
    """Tracks, frame by frame, whether the ball is in play and whose rules hold.

    Feed it the frames in time order (seconds); a time earlier than the last one starts it
    afresh, as after a scrub. Each :meth:`update` returns the frame's :class:`PlayState`.
    """

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forgets every frame seen."""
        self._t: float | None = None
        self._command: str | None = None
        self._set_piece: str | None = None  # whose rules hold until the ball is in play
        self._started = False
        self._start_t = 0.0
        self._ball0 = (0.0, 0.0)
        self._lifted: str | None = None  # why the ball is in play, or None
        self._state: PlayState | None = None

    @property
    def state(self) -> PlayState | None:
        """The last frame's state, or None before the first frame."""
        return self._state

    @property
    def since(self) -> float | None:
        """When the current command's clock started (seconds, the frames' time): a set piece's
        timeout counts from here. None before the first frame."""
        return None if self._t is None else self._start_t

    def moved_by_hand(self, world: World) -> None:
        """The ball was put where ``world`` has it by hand (a coach dragged it, a log jumped),
        not kicked: its movement toward the 0.05 m is measured from here on. Whether the ball
        is in play, and whose rules hold, do not change."""
        bx, by = world.ball.pos
        self._ball0 = (bx, by)

    def update(
        self,
        world: World,
        t: float,
        *,
        ball_in_play: bool | None = None,
        stated_by: str = "the scenario",
    ) -> PlayState:
        """The state of ``world`` at time ``t`` (seconds), given the frames before it.

        Args:
            world: The frame's world (its referee command and ball are read).
            t: Its time in seconds.
            ball_in_play: What the frame states, if anything (a scenario's ``ball_in_play:``).
                ``True`` puts the ball in play from this frame on; ``False`` holds the set
                piece's rules and measures the ball's movement and the timeout afresh from here.
            stated_by: Who states it, for the reason (``stated by the scenario``).

        Raises:
            ValueError: When ``ball_in_play`` contradicts the command (see :meth:`PlayState.of`).
        """
        if self._t is not None and t < self._t:
            self.reset()
        self._t = t
        command = world.referee
        bx, by = world.ball.pos
        if command != self._command:
            if (
                command == "normal_start"
                and self._set_piece in PREPARES
                and not self._started
                and self._lifted is None
            ):
                self._started = True  # the kick-off or penalty positions hold until in play
            elif command in IN_PLAY_COMMANDS:
                self._set_piece, self._started = None, True
            else:
                self._set_piece, self._started = command, command in FREE_KICKS
            self._start_t, self._ball0 = t, (bx, by)
            self._lifted = None if self._set_piece is not None else command.replace("_", " ")
            self._command = command
        if self._lifted is None and self._started and self._set_piece in KICKS:
            moved = math.hypot(bx - self._ball0[0], by - self._ball0[1])
            limit = self._timeout(world)
            if moved >= BALL_MOVED:
                self._lifted = f"ball moved {moved:.2f} m"
            elif limit is not None and t - self._start_t >= limit:
                self._lifted = f"{limit:g} s passed"
        if ball_in_play is True and self._lifted is None:
            if not (self._started and self._set_piece in KICKS):
                PlayState.of(command, ball_in_play=True)  # raises, saying why
            self._lifted = f"stated by {stated_by}"
        elif ball_in_play is False and self._lifted is not None:
            if self._set_piece is None or not self._started:
                PlayState.of(command, ball_in_play=False)  # raises, saying why
            self._lifted = None
            self._start_t, self._ball0 = t, (bx, by)
        self._state = PlayState(
            command,
            None if self._lifted is not None else self._set_piece,
            self._started,
            self._lifted or "",
        )
        return self._state

    def _timeout(self, world: World) -> float | None:
        if self._set_piece in FREE_KICKS:
            return free_kick_timeout(world)
        if self._set_piece in ("prepare_kickoff_us", "prepare_kickoff_them"):
            return KICKOFF_TIMEOUT
        return None  # penalties: the ball must move
