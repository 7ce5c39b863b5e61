"""The game in front of you on the board: ``rolecall serve --live``.

:class:`LivePlayer` is the board's :class:`~.sources.WorldSource` around a
:class:`~rolecall.rules.sources.live.LiveFeed`: every round of the frame worker (about 30 a
second) the newest world the feed merged is shown and analysed by both teams' planners, so
the hysteresis timeline follows the game. The feed's own thread only receives and merges.

Dragging a piece (or any edit) pauses the board into a *what-if* copy of that moment: the feed
keeps listening, the board keeps the coach's world, and :meth:`LivePlayer.resume` returns to
the live game (the what-if stays an undo step). *Pause* freezes the game without an edit.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from ...rules.sources.live import REFEREE, VISION, Endpoint, LiveFeed, LiveFrame
from ...rules.sources.referee import COLORS, defends_positive
from ..board.session import Session


@dataclass(frozen=True)
class LiveOptions:
    """Where ``serve --live`` listens (see :class:`~rolecall.rules.sources.live.LiveFeed`).

    Attributes:
        vision: SSL-Vision's multicast group or a unicast address, or None.
        tracker: A tracker's endpoint (positions from it instead of vision), or None.
        referee: The game controller's endpoint, or None.
        us: Our colour.
        tracker_name: Which tracker source (name or uuid) when several publish, or None.
    """

    vision: Endpoint | None = VISION
    tracker: Endpoint | None = None
    referee: Endpoint | None = REFEREE
    us: str = "yellow"
    tracker_name: str | None = None

    def feed(self) -> LiveFeed:
        """A feed (not started) listening where these options say."""
        return LiveFeed(
            vision=self.vision,
            tracker=self.tracker,
            referee=self.referee,
            us=self.us,
            tracker_name=self.tracker_name,
        )

    def endpoints(self) -> list[tuple[str, Endpoint]]:
        named = (("vision", self.vision), ("tracker", self.tracker), ("referee", self.referee))
        return [(k, e) for k, e in named if e is not None]


class LivePlayer:
    """The live feed shown on the board (see the module's text).

    Args:
        session: The board's state.
        feed: The feed (started by :meth:`start`, stopped by :meth:`close`).
        request_frame: The app's request for a frame (``fit_camera=`` when the field changes).
        wake: Wakes the app's worker for a round (a request waits for the next one else).
    """

    def __init__(
        self,
        session: Session,
        feed: LiveFeed,
        *,
        request_frame: Callable[..., None] | None = None,
        wake: Callable[[], None] | None = None,
    ) -> None:
        self.session = session
        self.feed = feed
        self._request_frame = request_frame or (lambda **_: None)
        self._wake = wake or (lambda: None)
        self.paused = False
        """The coach froze the game (*pause*)."""
        self.what_if = False
        """The coach edited the board: the live game waits for *resume*."""
        self.frames_shown = 0
        self.last: LiveFrame | None = None
        """The frame on the board (the newest the feed had when it was shown)."""
        self._lock = threading.Lock()
        self._resume = False
        self._pause = False
        self._shown: object = None
        self._field = session.world.field
        self.observers: list[Callable[[], None]] = []
        """Called at the end of every :meth:`advance` (the panel refreshes)."""

    def start(self) -> LivePlayer:
        """Binds the feed's sockets and starts listening.

        Raises:
            OSError: A socket cannot be bound (the message names the address).
        """
        self.feed.start()
        return self

    # -- requests (any thread) ---------------------------------------------------------------

    def pause(self) -> None:
        with self._lock:
            self._pause, self._resume = True, False
        self._wake()

    def resume(self) -> None:
        """Back to the live game (a what-if stays an undo step)."""
        with self._lock:
            self._resume, self._pause = True, False
        self._wake()

    def set_us(self, color: str) -> None:
        """Our colour (``ValueError`` unless yellow or blue); the next world is seen from it."""
        if color not in COLORS:
            raise ValueError(f"us must be yellow or blue, not {color!r}")
        self.feed.us = color
        self._wake()

    @property
    def us(self) -> str:
        return self.feed.us

    @property
    def live(self) -> bool:
        """Whether the board follows the game now."""
        return not (self.paused or self.what_if)

    def age(self) -> float | None:
        """Seconds since the feed's newest frame (None before the first)."""
        frame = self.feed.latest()
        if frame is None:
            return None
        return max(0.0, self.feed.now() - frame.t)

    def defends_positive(self) -> bool:
        frame = self.feed.latest()
        return defends_positive(self.us, None if frame is None else frame.referee)

    # -- the worker --------------------------------------------------------------------------

    @property
    def running(self) -> bool:
        """Following the game: the worker comes round every playback period."""
        return self.live and self.feed.running

    def advance(self, dt: float) -> bool:
        """One round: requests, then the feed's newest world if there is a new one."""
        try:
            return self._advance()
        finally:
            for observer in list(self.observers):
                observer()

    def _advance(self) -> bool:
        with self._lock:
            resume, self._resume = self._resume, False
            pause, self._pause = self._pause, False
        edited = self._shown is not None and self.session.world is not self._shown
        if edited and not self.what_if:
            self.what_if = True
        if pause:
            self.paused = True
        keep = False
        if resume:
            keep = self.what_if
            self.what_if = self.paused = False
        if not self.live:
            return False
        frame = self.feed.latest()
        if frame is None or (frame is self.last and not resume):
            return False
        self._shown = self.session.show_source(frame.world, time=frame.t, keep_edit=keep)
        self.last = frame
        self.frames_shown += 1
        if frame.world.field != self._field:
            self._field = frame.world.field
            self._request_frame(fit_camera=True)
        return True

    def close(self) -> None:
        self.feed.stop()


__all__ = ["LiveOptions", "LivePlayer"]
