"""A recorded match on the board: the log indexed on a thread, then played, scrubbed and cut.

:class:`MatchPlayer` is the board's :class:`~.sources.WorldSource` for ``rolecall serve --log``.
Opening a big log takes seconds (the index), so it happens on a thread of its own while the
board already serves (``progress`` says how far). After that the log is read only by the
app's frame worker, in :meth:`MatchPlayer.advance`, and by :meth:`MatchPlayer.cut`, one at a
time under a lock: the GUI's callbacks only leave requests (seek, play, our team), which the
next round of the worker carries out.

Playing analyses every frame of the match at ``rate`` frames per second of match time (each
one through both teams' planners, so the hysteresis timeline is the match's own) and draws the
newest. A jump (the slider, a referee command) starts the planners afresh a ``lead_in`` before
the moment and runs them up to it, so the roles shown there carry the hysteresis a team would
have had, and the timeline shows how they got there. What is kept is what is shown: the
timeline's bounded history and the frame on the board; the log is read from the file.
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import threading
from bisect import bisect_right
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TextIO

from ...rules import Playbook
from ...rules.review.ball_in_play import LogPlay
from ...rules.review.commands import ProgressBar
from ...rules.review.cut import cut_name, cut_scenario
from ...rules.review.logs import format_time
from ...rules.review.report import match_report
from ...rules.sources import CommandEvent, LogFrame, MatchLog
from ...rules.sources.records import LogFormatError
from ...rules.sources.referee import COLORS, RefereeState, command_for, defends_positive
from ...rules.sslrules.inplay import PlayState
from ..board.session import Session

DEFAULT_RATE = 30.0
"""Frames per second of match time the board analyses (the board draws about 30 a second)."""
LEAD_IN = 2.0
"""Seconds of match analysed before a moment jumped to (hysteresis and timeline warm up)."""
MAX_FRAMES_PER_ROUND = 40
"""At most this many frames analysed per round of the worker (fast playback skips the rest)."""
MAX_STRETCH = 120.0
"""Longest stretch cut as a sequence, in seconds."""
SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
OPENING_SEARCH = 30.0
"""Seconds from the start searched for the first robots the board opens on."""

COMMAND_KINDS: dict[str, tuple[str, ...] | None] = {
    "all": None,
    "free kicks": ("direct_free", "indirect_free"),
    "kick-offs": ("prepare_kickoff",),
    "penalties": ("prepare_penalty",),
    "ball placement": ("ball_placement",),
    "stop and halt": ("stop", "halt"),
    "play on": ("normal_start", "force_start"),
    "timeouts": ("timeout",),
}
"""Filters for jumping between referee commands, by the command's name without ``_us``/``_them``."""

Status = Literal["indexing", "ready", "failed"]
SummaryStatus = Literal["waiting", "running", "ready", "failed"]


def command_kind(command: str) -> str:
    """A rolecall command without its team: ``direct_free_us`` → ``direct_free``."""
    for suffix in ("_us", "_them"):
        if command.endswith(suffix):
            return command[: -len(suffix)]
    return command


def of_kind(command: str, kind: str) -> bool:
    """Whether the rolecall ``command`` is one of ``kind`` (a key of ``COMMAND_KINDS``)."""
    stems = COMMAND_KINDS[kind]
    return stems is None or command_kind(command) in stems


def stage_text(stage: str) -> str:
    """``NORMAL_FIRST_HALF`` → ``first half``."""
    s = stage.lower().replace("normal_", "").replace("_", " ")
    return s.replace("pre", "before the ") if s.endswith(" pre") else s


@dataclass(frozen=True)
class Cut:
    """A cut out of the match: the file text and what it is.

    Attributes:
        text: The scenario file.
        at: Start, seconds from the log's start.
        to: End of a stretch, or None for a moment.
        name: A file name for it (plain, ``.yaml``).
    """

    text: str
    at: float
    to: float | None
    name: str


def first_robots(log: MatchLog, color: str) -> float:
    """The first time (on a 10 Hz grid) a robot is on the field, within ``OPENING_SEARCH``
    seconds of the start; 0 when none is."""
    for frame in log.frames(start=0.0, end=OPENING_SEARCH, rate=10.0, us=color):
        if frame.world.us.all_robots or frame.world.them.all_robots:
            return frame.t
    return 0.0


class MatchPlayer:
    """A match log shown on the board (see the module's text).

    Args:
        session: The board's state.
        path: The ``.log`` or ``.log.gz``.
        us: Our team: ``yellow``, ``blue`` or a team name in the log.
        source: Positions from ``vision``, ``tracker`` or ``auto`` (see :meth:`MatchLog.open`).
        tracker: Which tracker (source name or uuid; default: the one that sent most).
        rate: Frames per second of match time analysed.
        lead_in: Seconds analysed before a moment jumped to.
        at: Where the board opens, seconds from the log's start (default: the first moment
            vision sees robots, within the first ``OPENING_SEARCH`` seconds).
        request_frame: The app's request for a frame (``fit_camera=`` when the field changes).
        wake: Wakes the app's worker for a round (a request waits for the next one else).
        stream: Where the indexing progress bar and problems are printed (stderr).
    """

    def __init__(
        self,
        session: Session,
        path: str | Path,
        *,
        us: str = "yellow",
        source: str = "auto",
        tracker: str | None = None,
        rate: float = DEFAULT_RATE,
        lead_in: float = LEAD_IN,
        at: float | None = None,
        request_frame: Callable[..., None] | None = None,
        wake: Callable[[], None] | None = None,
        stream: TextIO | None = None,
    ) -> None:
        if not (math.isfinite(rate) and 0 < rate <= 240):
            raise ValueError(f"rate must be 0 to 240 frames per second, not {rate}")
        if not (math.isfinite(lead_in) and 0 <= lead_in <= 30):
            raise ValueError(f"lead-in must be 0 to 30 seconds, not {lead_in}")
        if at is not None and not (math.isfinite(at) and at >= 0):
            raise ValueError(f"the opening time must be a positive number of seconds, not {at}")
        self.session = session
        self.path = Path(path)
        self.rate = float(rate)
        self.lead_in = float(lead_in)
        self._us_asked = us
        self._source = source
        self._tracker = tracker
        self._request_frame = request_frame or (lambda **_: None)
        self._wake = wake or (lambda: None)
        self._stream = stream if stream is not None else sys.stderr
        self.status: Status = "indexing"
        self.progress = 0.0
        """Fraction of the file indexed (0 to 1)."""
        self.error: str | None = None
        """Why the log could not be opened, or why ``us`` was not taken."""
        self.log: MatchLog | None = None
        self.color = "yellow"
        """Our colour."""
        self.time = 0.0
        """The match time shown, seconds from the log's start."""
        self.playing = False
        self.speed = 1.0
        self.what_if = False
        """The coach edited the board: the match waits until play, seek or resume."""
        self.frames_analysed = 0
        self._commands: list[CommandEvent] = []
        self._command_times: list[float] = []
        self._opened: MatchLog | None = None
        self._log_play: LogPlay | None = None
        """The match's ball in play (for yellow), tracked once after indexing."""
        self._thread: threading.Thread | None = None
        self._closed = False
        self._log_lock = threading.Lock()
        self._req_lock = threading.Lock()
        self._seek: float | None = at
        self._open_at_first_robots = at is None
        self._resume = False
        self._new_us: str | None = None
        self._iter: Iterator[LogFrame] | None = None
        self._ahead: LogFrame | None = None
        self._last: LogFrame | None = None
        self._shown: object = None
        self._field = session.world.field
        self.summary: dict[str, Any] | None = None
        """The match's report (:func:`~rolecall.rules.review.report.match_report`) for our
        colour, with the rules running when it started; None until computed."""
        self.summary_status: SummaryStatus = "waiting"
        self.summary_progress = 0.0
        """Fraction of the match summarised (0 to 1)."""
        self.summary_error: str | None = None
        self._summary_for: str | None = None  # the colour the summary under way is for
        self._summary_proc: Any = None
        self.observers: list[Callable[[], None]] = []
        """Called at the end of every :meth:`advance` (the panel refreshes)."""

    # -- opening -----------------------------------------------------------------------------

    def start(self) -> MatchPlayer:
        """Indexes the log on a thread of its own; the board serves meanwhile."""
        self._thread = threading.Thread(target=self.load, name="rolecall-index", daemon=True)
        self._thread.start()
        return self

    def load(self) -> None:
        """Indexes the log (here, on this thread), printing progress on a terminal."""
        bar = ProgressBar(f"indexing {self.path.name}", self._stream)

        def progress(done: int, total: int) -> None:
            self.progress = done / total if total else 1.0
            bar(done, total)

        try:
            log = MatchLog.open(
                self.path, progress=progress, source=self._source, tracker=self._tracker
            )
        except (LogFormatError, ValueError, OSError) as exc:
            self.error = str(exc)
            self.status = "failed"
            print(f"error: {exc}", file=self._stream, flush=True)
            self._wake()
            return
        except Exception as exc:  # a reader's bug must not leave the panel at "Indexing… 0%"
            self.error = f"indexing failed at {self.progress:.0%}: {type(exc).__name__}: {exc}"
            self.status = "failed"
            print(f"error: {self.path}: {self.error}", file=self._stream, flush=True)
            self._wake()
            return
        bar.done(log)
        for p in log.problems[:20]:
            print(f"{log.path.name}: {p}", file=self._stream)
        try:
            color = log.resolve_us(self._us_asked)
        except ValueError as exc:
            color = "yellow"
            self.error = f"{exc}; showing yellow as us: pick our team in the Match panel"
            print(f"warning: {self.error}", file=self._stream, flush=True)
        try:
            play: LogPlay | None = LogPlay.track(log, us="yellow")
        except (LogFormatError, ValueError, OSError) as exc:  # the board tracks it then
            play = None
            print(f"warning: ball in play not tracked over the match: {exc}", file=self._stream)
        with self._req_lock:
            if self._closed:
                log.close()
                return
            self.color = color
            self._log_play = play
            self._opened = log
        self._wake()

    def wait_ready(self, timeout: float = 60.0) -> bool:
        """Blocks until the index thread finished (tests); whether the log is open."""
        if self._thread is not None:
            self._thread.join(timeout)
        return self._opened is not None or self.log is not None

    # -- what the match knows ----------------------------------------------------------------

    @property
    def duration(self) -> float:
        return 0.0 if self.log is None else self.log.duration

    @property
    def commands(self) -> list[CommandEvent]:
        """Every referee command of the match, in order (empty until indexed)."""
        return self._commands

    def command_text(self, event: CommandEvent) -> str:
        """``12:31.50 direct_free_them`` (from our side)."""
        return f"{format_time(event.t)} {command_for(event.command, self.color)}"

    def current_command(self, t: float | None = None) -> int | None:
        """Index of the command in force at ``t`` (default: the time shown)."""
        t = self.time if t is None else t
        i = bisect_right(self._command_times, t + 1e-6) - 1
        return i if i >= 0 else None

    def command_time(self, step: int, kind: str = "all") -> float | None:
        """Time of the next (``step=1``) or previous (``-1``) command of ``kind`` from the time
        shown; a command less than half a second behind counts as the current one, so
        *previous* goes further back. None when there is none."""
        if kind not in COMMAND_KINDS:
            raise ValueError(f"kind must be one of {', '.join(COMMAND_KINDS)}, not {kind!r}")
        wanted = [c for c in self._commands if of_kind(command_for(c.command, self.color), kind)]
        if step > 0:
            after = [c.t for c in wanted if c.t > self.time + 1e-3]
            return after[0] if after else None
        before = [c.t for c in wanted if c.t < self.time - 0.5]
        return before[-1] if before else None

    def referee(self) -> RefereeState | None:
        """The referee state of the frame shown."""
        return None if self._last is None else self._last.referee

    def team_names(self) -> dict[str, str]:
        return {} if self.log is None else self.log.team_names()

    def defends_positive(self) -> bool:
        """Whether our team defends vision's positive x at the time shown (the board turns the
        field then, so that we always defend the left goal)."""
        return defends_positive(self.color, self.referee())

    # -- requests (any thread) ---------------------------------------------------------------

    def seek(self, t: float) -> None:
        """Shows the match at ``t`` seconds (clamped): after a lead-in, paused or playing on."""
        if math.isfinite(t):
            with self._req_lock:
                self._seek = max(0.0, t)
            self._wake()

    def jump_command(self, step: int, kind: str = "all") -> float | None:
        """Seeks to the next or previous referee command of ``kind``; its time, or None."""
        t = self.command_time(step, kind)
        if t is not None:
            self.seek(t)
        return t

    def play(self) -> None:
        """Plays on from the time shown (from the start at the end); leaves a what-if."""
        with self._req_lock:
            self._resume = True
        self._wake()

    def pause(self) -> None:
        self.playing = False
        self._wake()

    def set_speed(self, speed: float) -> None:
        """Times real time (``ValueError`` outside 0.1 to 10)."""
        v = float(speed)
        if not (math.isfinite(v) and 0.1 <= v <= 10.0):
            raise ValueError(f"speed must be 0.1 to 10 times real time, not {speed!r}")
        self.speed = v

    def set_us(self, us: str) -> None:
        """Our team, a colour or a team name: the match is seen again from that side.

        Raises:
            ValueError: Neither a colour nor a team of the log.
        """
        color = us.lower() if us.lower() in COLORS else None
        if color is None:
            if self.log is None:
                raise ValueError(f"us must be yellow or blue until the log is open, not {us!r}")
            color = self.log.resolve_us(us)
        with self._req_lock:
            self._new_us = color
        self._wake()

    # -- the worker --------------------------------------------------------------------------

    @property
    def running(self) -> bool:
        """Indexing (progress to show) or playing: the worker comes round every period."""
        return self.playing or (self.status == "indexing" and not self._closed)

    def advance(self, dt: float) -> bool:
        """One round of the worker: requests, then ``dt`` wall seconds of play."""
        try:
            return self._advance(dt)
        finally:
            for observer in list(self.observers):
                observer()

    def _advance(self, dt: float) -> bool:
        if self.log is None:
            opened = self._opened
            if opened is None:
                return False
            self.log = opened
            self._open_at_first_robots, first_needed = False, self._open_at_first_robots
            self._commands = opened.commands()
            self._command_times = [c.t for c in self._commands]
            if self._log_play is not None:
                self.session.play_tracker.source = self._play_at
            self.status = "ready"
            self.summarise()
            if first_needed:
                with self._log_lock:
                    first = first_robots(opened, self.color)
                with self._req_lock:
                    if self._seek is None:  # the coach did not ask for a time meanwhile
                        self._seek = first
        with self._req_lock:
            seek, self._seek = self._seek, None
            resume, self._resume = self._resume, False
            new_us, self._new_us = self._new_us, None
        edited = self._shown is not None and self.session.world is not self._shown
        if edited and not self.what_if:
            self.what_if = True
            self.playing = False
        with self._log_lock:
            if self.log is None or self._closed:
                return False
            if new_us is not None and new_us != self.color:
                self.color = new_us
                seek = self.time if seek is None else seek
                self.summarise()
            if seek is not None:
                self._jump(seek)
                return True
            changed = False
            if resume:
                if self.time >= self.duration - 1e-6:
                    self._jump(0.0)
                    changed = True
                elif self.what_if and self._last is not None:
                    self._show(self._last)
                    changed = True
                self.playing = True
            if self.playing and dt > 0:
                changed = self._play(dt) or changed
            return changed

    def _play_at(self, t: float, command: str) -> tuple[PlayState, float | None] | None:
        """The match's ball in play at ``t`` from our side (the board's tracker asks)."""
        ours = self._ours()
        if ours is None:
            return None
        return ours.state_at(t, command), ours.since(t, command)

    def _ours(self) -> LogPlay | None:
        """The match's ball-in-play tracking from our colour's side."""
        play = self._log_play
        if play is not None and play.color != self.color:
            play = self._log_play = play.for_color(self.color)
        return play

    def _show(self, frame: LogFrame, *, fresh: bool = False) -> None:
        keep = self.what_if
        self.what_if = False
        self._shown = self.session.show_source(
            frame.world, time=frame.t, keep_edit=keep, fresh=fresh
        )
        self._last = frame
        if frame.world.field != self._field:
            self._field = frame.world.field
            self._request_frame(fit_camera=True)

    def _analyse(self, frame: LogFrame, *, fresh: bool = False) -> None:
        """Shows ``frame`` without drawing it and runs the planners (the timeline records it)."""
        self._show(frame, fresh=fresh)
        self.session.step()
        self.frames_analysed += 1

    def _frames(self, start: float) -> Iterator[LogFrame]:
        assert self.log is not None
        self._ahead = None
        self._iter = self.log.frames(start=start, rate=self.rate, us=self.color)
        return self._iter

    def _pull(self, until: float) -> list[LogFrame]:
        """The frames up to ``until`` from the running read (kept: the first one after it)."""
        out: list[LogFrame] = []
        if self._iter is None:
            start = self.time if self._last is None else self._last.t + 1.0 / self.rate
            self._frames(start)
        assert self._iter is not None
        while True:
            frame = self._ahead if self._ahead is not None else next(self._iter, None)
            self._ahead = None
            if frame is None:
                self._iter = None
                break
            if frame.t > until + 1e-9:
                self._ahead = frame
                break
            out.append(frame)
        return out

    def _jump(self, t: float) -> None:
        """Shows the match at ``t``: fresh planners and timeline, the lead-in analysed."""
        t = min(max(0.0, t), self.duration)
        self._frames(max(0.0, t - self.lead_in))
        frames = self._pull(t)
        if not frames:  # past the last frame: the last one there is
            self._frames(max(0.0, t - 1.0 / self.rate))
            frames = self._pull(self.duration)[-1:]
        for i, f in enumerate(frames[:-1]):  # the lead-in
            self._analyse(f, fresh=i == 0)
        if frames:
            self._show(frames[-1], fresh=len(frames) == 1)
        self.time = t

    def _play(self, dt: float) -> bool:
        target = min(self.time + dt * self.speed, self.duration)
        frames = self._pull(target)
        self.time = target
        if self._iter is None or target >= self.duration - 1e-9:  # the end of the match
            self.playing = False
            self.time = self.duration
        if not frames:
            return False
        for f in frames[-MAX_FRAMES_PER_ROUND:-1]:
            self._analyse(f)
        self._show(frames[-1])
        return True

    # -- the summary -------------------------------------------------------------------------

    def summarise(self) -> None:
        """Computes the match's report for our colour in a child process (its own reader of
        the file, its own interpreter: the board's frames neither wait for it nor share numpy
        with it), with the rules running now; ``summary_progress`` says how far. A new call
        (another colour) or :meth:`close` ends the one under way."""
        if self._closed or self._summary_for == self.color:
            return
        self._stop_summary()
        color = self._summary_for = self.color
        self.summary_status = "running"
        self.summary_progress = 0.0
        self.summary_error = None
        self.summary = None
        ctx = multiprocessing.get_context("spawn")
        done = ctx.Value("d", 0.0)
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(
            target=_summary_child,
            args=(
                str(self.path),
                self.session.rules_text,
                color,
                self._source,
                self._tracker,
                done,
                child,
            ),
            name="rolecall-summary",
            daemon=True,
        )
        proc.start()
        child.close()
        self._summary_proc = proc

        def wait() -> None:
            woken = 0.0
            while self._summary_for == color and not self._closed:
                if parent.poll(0.25):
                    try:
                        ok, value = parent.recv()
                    except (EOFError, OSError):
                        ok, value = False, "the summary process ended without a report"
                    break
                frac = float(done.value)
                self.summary_progress = frac
                if frac - woken >= 0.05:
                    woken = frac
                    self._wake()  # a round of the worker: the panel shows how far
                if not proc.is_alive() and not parent.poll(0.1):
                    ok, value = False, f"the summary process ended (exit code {proc.exitcode})"
                    break
            else:
                parent.close()
                return
            parent.close()
            proc.join(1.0)
            if self._summary_for != color:
                return
            if ok:
                self.summary = value
                self.summary_progress = 1.0
                self.summary_status = "ready"
            else:
                self.summary_error = str(value)
                self.summary_status = "failed"
            self._wake()

        threading.Thread(target=wait, name="rolecall-summary-wait", daemon=True).start()

    def _stop_summary(self) -> None:
        proc, self._summary_proc = self._summary_proc, None
        if proc is not None and proc.is_alive():
            proc.terminate()
            proc.join(2.0)

    # -- cutting -----------------------------------------------------------------------------

    def cut(
        self,
        *,
        at: float,
        to: float | None = None,
        every: float = 0.25,
        playbook: Playbook | None = None,
        team: str = "us",
    ) -> Cut:
        """The moment ``at`` (or the stretch to ``to``) as a scenario file (``rolecall cut``).

        With ``playbook`` each world gets the ``expect:`` block that pins what those rules
        decide (for ``team``'s analyzer): the file passes ``rolecall check`` as a test.

        Raises:
            ValueError: The log is not open, a time outside it, or a stretch longer than
                ``MAX_STRETCH``.
        """
        if self.log is None:
            raise ValueError("the log is not open yet")
        if to is not None:
            to = min(to, self.duration)
            if to - at > MAX_STRETCH:
                raise ValueError(f"a stretch is at most {MAX_STRETCH:g} s long")
        with self._log_lock:
            self._iter = None  # the cut reads the file: playing reads on from where it was
            self._ahead = None
            text = cut_scenario(
                self.log,
                at=at,
                to=to,
                every=every,
                us=self.color,
                playbook=playbook,
                team=team,
                play=self._ours(),
            )
        return Cut(text, at, to, cut_name(self.path, at, to))

    # -- lifetime ----------------------------------------------------------------------------

    def close(self) -> None:
        with self._req_lock:
            self._closed = True
            opened = self._opened
        self.playing = False
        self._summary_for = None
        self._stop_summary()
        if self.session.play_tracker.source == self._play_at:
            self.session.play_tracker.source = None
        with self._log_lock:
            self._iter = None
            for log in {id(x): x for x in (self.log, opened) if x is not None}.values():
                log.close()


def _summary_child(
    path: str,
    rules_text: str,
    color: str,
    source: str,
    tracker: str | None,
    done: Any,
    out: Any,
) -> None:
    """The board's summary in a child process: the report, sent back through ``out``."""
    from ...rules.playbook import parse_playbook

    def progress(at: int, total: int) -> None:
        done.value = at / total if total else 1.0

    try:
        playbook = parse_playbook(rules_text)
        with MatchLog.open(path, source=source, tracker=tracker) as log:
            report = match_report(log, playbook, us=color, progress=progress)
        out.send((True, report))
    except Exception as exc:  # a rule that breaks, a file gone: say it, never crash
        out.send((False, str(exc) or type(exc).__name__))
    finally:
        out.close()


__all__ = [
    "COMMAND_KINDS",
    "DEFAULT_RATE",
    "LEAD_IN",
    "MAX_STRETCH",
    "SPEEDS",
    "Cut",
    "MatchPlayer",
    "command_kind",
    "cut_name",
    "of_kind",
    "stage_text",
]
