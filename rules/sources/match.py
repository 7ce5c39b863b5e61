"""A recorded match: open an SSL game log, then read worlds from it at any time.

Example:
    >>> with MatchLog.open("2024-07-20_final.log.gz") as match:  # doctest: +SKIP
    ...     for frame in match.frames(start=60, end=90, us="blue"):
    ...         print(frame.t, frame.world.referee, len(frame.world.us.robots))

Times are seconds from the log's first record (receive times). Worlds are seen from the team
called ``us`` (a colour, or a team name as the referee messages spell it), in rolecall's
convention: we defend negative x, the world is mirrored when we defend positive x.
"""

from __future__ import annotations

import math
import os
from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..world import DIVISION_A, FieldGeometry, World
from .gzseek import GzipReader
from .logindex import LogIndex, Progress, TrackerSource, build_index
from .messages import (
    VISION_TYPES,
    PayloadError,
    classify_unknown,
    detection_views,
    parse_tracker,
    tracker_names,
)
from .records import (
    MESSAGE_NAMES,
    MESSAGE_UNKNOWN,
    MESSAGE_VISION_2010,
    MESSAGE_VISION_2014,
    MESSAGE_VISION_TRACKER_2020,
    Clock,
    LogProblem,
    PlainSource,
    open_source,
    scan,
)
from .referee import COLORS, RefereeState
from .trackers import choose_tracker
from .vision import CameraMerger, TrackerView, VisionSnapshot, add_vision, add_with_protobuf
from .worlds import build_world

SOURCES = ("auto", "vision", "tracker")
WARMUP = 0.5
MAX_SEEN_PROBLEMS = 10_000
"""Problems remembered (so a stretch read again does not report them twice); past this, a
damaged log read again may count a problem twice, but memory does not grow."""
"""Seconds of data read before a requested time, so every camera has reported."""


@dataclass(frozen=True, init=False)
class LogFrame:
    """One time step of a match.

    Attributes:
        t: Seconds from the start of the log.
        world: The world seen by the chosen team.
        referee: The referee state in force, or None before the first referee message.
        snapshot: What vision saw (vision coordinates, both colours).
    """

    t: float
    world: World
    referee: RefereeState | None
    snapshot: VisionSnapshot

    def __init__(
        self, t: float, world: World, referee: RefereeState | None, snapshot: VisionSnapshot
    ) -> None:
        d = self.__dict__  # frozen: set once, here (as rolecall.rules.world's records do)
        d["t"] = t
        d["world"] = world
        d["referee"] = referee
        d["snapshot"] = snapshot


@dataclass(frozen=True)
class CommandEvent:
    """A new referee command: when, which, and in which stage."""

    t: float
    command: str
    stage: str
    counter: int


class MatchLog:
    """An indexed SSL game log (``.log`` or ``.log.gz``); payloads are read on demand.

    Use :meth:`open`. The object holds the file open until :meth:`close` (or the end of a
    ``with`` block). It reads through one file position: use it from one thread at a time, and
    finish (or drop) one :meth:`frames` iteration before starting another; open the log again
    for a second reader.
    """

    def __init__(
        self,
        index: LogIndex,
        source: PlainSource | GzipReader,
        *,
        vision_source: str,
        tracker: TrackerSource | None,
        field: FieldGeometry,
    ) -> None:
        self._ix = index
        self._src = source
        self._source = vision_source
        self._tracker = tracker
        self.field = field
        self._ref_times = [t for t, _ in index.referee]
        self._seen_problems = {(p.offset, p.message) for p in index.problems}

    @classmethod
    def open(
        cls,
        path: str | os.PathLike[str],
        *,
        progress: Progress | None = None,
        source: str = "auto",
        tracker: str | None = None,
        field: FieldGeometry | None = None,
    ) -> MatchLog:
        """Opens and indexes a log.

        Args:
            path: The ``.log`` or ``.log.gz`` file (gzip is recognised by its content).
            progress: Called with (bytes done, bytes in all) while indexing.
            source: ``vision`` (SSL-Vision's detection frames, merged across cameras),
                ``tracker`` (a tracker's frames) or ``auto`` (the tracker when the log has one).
            tracker: Which tracker, by source name or uuid (default: the one that sent most).
            field: The field, overriding the log's geometry.

        Raises:
            LogFormatError: Not an SSL log, or not readable.
            ValueError: A bad ``source`` or an unknown ``tracker``.
        """
        if source not in SOURCES:
            raise ValueError(f"source must be one of {', '.join(SOURCES)}, not {source!r}")
        src = open_source(path)
        try:
            index = build_index(path, src, progress=progress)
            chosen = choose_tracker(index.trackers, tracker, where=str(path))
            if source == "auto":
                source = "tracker" if index.counts[MESSAGE_VISION_TRACKER_2020] else "vision"
            if source == "tracker" and not index.counts[MESSAGE_VISION_TRACKER_2020]:
                raise ValueError(f"{path} holds no tracker packets; use source='vision'")
            geometry = field or index.geometry
            if geometry is None:
                geometry = DIVISION_A
                index.report(LogProblem(0, "no field geometry in the log: assuming division_a"))
            return cls(index, src, vision_source=source, tracker=chosen, field=geometry)
        except BaseException:
            src.close()
            raise

    # -- what the index knows ------------------------------------------------------------------

    @property
    def path(self) -> Path:
        return self._ix.path

    @property
    def index(self) -> LogIndex:
        return self._ix

    @property
    def source(self) -> str:
        """``vision`` or ``tracker``: where the worlds' positions come from."""
        return self._source

    @property
    def tracker(self) -> TrackerSource | None:
        """The tracker read when :attr:`source` is ``tracker``."""
        return self._tracker if self._source == "tracker" else None

    @property
    def duration(self) -> float:
        """Seconds from the first record to the last."""
        return (self._ix.end_ns - self._ix.start_ns) / 1e9

    @property
    def problems(self) -> list[LogProblem]:
        """Everything read past so far (indexing, then any frames read), with byte offsets."""
        return self._ix.problems

    def counts(self) -> dict[str, int]:
        """Records per message type, by name."""
        return {MESSAGE_NAMES.get(k, f"type {k}"): v for k, v in sorted(self._ix.counts.items())}

    def team_names(self) -> dict[str, str]:
        """Team name per colour, from the referee messages (empty if there are none)."""
        names: dict[str, str] = {}
        for _t, s in self._ix.referee:
            for color in COLORS:
                if s.team(color).name:
                    names.setdefault(color, s.team(color).name)
        return names

    def resolve_us(self, us: str) -> str:
        """Our colour, from a colour or a team name (case-insensitive).

        Raises:
            ValueError: Neither a colour nor one of the log's team names.
        """
        if us.lower() in COLORS:
            return us.lower()
        names = self.team_names()
        for color, name in names.items():
            if name.lower() == us.lower():
                return color
        known = ", ".join(f"{n} ({c})" for c, n in names.items()) or "none in this log"
        raise ValueError(f"us must be yellow, blue or a team name; {us!r} is none (teams: {known})")

    def referee_at(self, t: float) -> RefereeState | None:
        """The referee state in force at ``t`` seconds."""
        i = bisect_right(self._ref_times, self._ix.start_ns + round(t * 1e9)) - 1
        return self._ix.referee[i][1] if i >= 0 else None

    def commands(self) -> list[CommandEvent]:
        """Every new referee command (a change of ``command_counter`` or of the command)."""
        out: list[CommandEvent] = []
        last: tuple[int, str] | None = None
        for ts, s in self._ix.referee:
            key = (s.command_counter, s.command)
            if key != last:
                out.append(
                    CommandEvent(
                        (ts - self._ix.start_ns) / 1e9, s.command, s.stage, s.command_counter
                    )
                )
                last = key
        return out

    # -- reading frames ------------------------------------------------------------------------

    def _report(self, problem: LogProblem) -> None:
        key = (problem.offset, problem.message)
        if key not in self._seen_problems:
            if len(self._seen_problems) < MAX_SEEN_PROBLEMS:  # memory stays bounded
                self._seen_problems.add(key)
            self._ix.report(problem)

    def frames(
        self,
        *,
        start: float = 0.0,
        end: float | None = None,
        rate: float = 60.0,
        us: str = "yellow",
    ) -> Iterator[LogFrame]:
        """The match as worlds at ``rate`` per second from ``start`` to ``end`` (seconds).

        Reads the records of that stretch only (and :data:`WARMUP` seconds before it);
        nothing is kept from one frame to the next but the merging state.

        Args:
            start: First frame's time.
            end: Last frame's time at most (default: the end of the log).
            rate: Frames per second.
            us: Our team: ``yellow``, ``blue`` or a team name.
        """
        if not (rate > 0 and math.isfinite(rate)):
            raise ValueError(f"rate must be a positive number of frames per second, not {rate}")
        if not math.isfinite(start):
            raise ValueError(f"start must be a number of seconds, not {start}")
        color = self.resolve_us(us)
        last = self.duration if end is None else min(end, self.duration)
        start = max(0.0, start)
        if last < start:
            return
        ix = self._ix
        step_ns = 1e9 / rate
        t0 = ix.start_ns + round(start * 1e9)  # integer ns: floats at 1.7e18 ns are 256 ns apart
        n_frames = math.floor((last - start) * rate + 1e-9) + 1
        merger: CameraMerger | TrackerView
        if self._source == "tracker":
            merger = TrackerView()
            wanted = {MESSAGE_VISION_TRACKER_2020, MESSAGE_UNKNOWN}
        else:
            merger = CameraMerger()
            wanted = {MESSAGE_VISION_2014, MESSAGE_VISION_2010, MESSAGE_UNKNOWN}
        uuid = self._tracker.uuid if self._tracker is not None else None
        ci = int(np.searchsorted(ix.cp_times, t0 - round(WARMUP * 1e9), side="right")) - 1
        if len(ix.cp_offsets) == 0:
            records: Iterator = iter(())
        else:
            c = max(ci, 0)
            records = scan(
                self._src,
                want=wanted.__contains__,
                problems=self._report,
                start=int(ix.cp_offsets[c]),
                end=ix.data_end,
                clock=Clock(int(ix.cp_times[c]), int(ix.cp_shifts[c])) if ci > 0 else None,
            )
        camera = merger if isinstance(merger, CameraMerger) else None
        direct = camera.add_views if camera is not None else None
        views = detection_views
        ref = ix.referee
        ref_times = self._ref_times
        ri = -1
        k = 0
        grid = t0
        warm = t0 - round(
            WARMUP * 1e9
        )  # snapshots before start too, so velocities are known at once
        last_ts = -(2**63)
        start_ns = ix.start_ns
        vision_types = VISION_TYPES
        for ev in records:
            payload = ev.payload
            if payload is None:
                continue
            ts = ev.timestamp if ev.timestamp > last_ts else last_ts
            last_ts = ts
            if ts > warm and warm < t0:
                merger.snapshot()
                while warm < ts:
                    warm += round(step_ns)
            while ts > grid:
                while ri + 1 < len(ref_times) and ref_times[ri + 1] <= grid:
                    ri += 1
                state = ref[ri][1] if ri >= 0 else None
                snap = merger.snapshot()
                yield LogFrame(
                    start + k / rate, build_world(snap, state, self.field, us=color), state, snap
                )
                k += 1
                if k >= n_frames:
                    return
                grid = t0 + round(k * step_ns)
            received = (ts - start_ns) * 1e-9
            if direct is not None and ev.type in vision_types:
                # The common case, without _apply's dispatch on the record type: add_vision's
                # two ways called here, in its order (one call fewer per record).
                seen = views(payload)
                if seen is not None:
                    note = direct(*seen, received)
                else:
                    try:
                        note = add_with_protobuf(camera, payload, received).note
                    except PayloadError as exc:
                        note = _skipped(ev.type, exc)
                if note is not None:
                    self._report(LogProblem(ev.offset, note))
                continue
            self._apply(merger, ev.type, ev.offset, payload, uuid, received)
        while k < n_frames:
            grid = t0 + round(k * step_ns)
            while ri + 1 < len(ref_times) and ref_times[ri + 1] <= grid:
                ri += 1
            state = ref[ri][1] if ri >= 0 else None
            snap = merger.snapshot()
            yield LogFrame(
                start + k / rate, build_world(snap, state, self.field, us=color), state, snap
            )
            k += 1

    def _apply(
        self,
        merger: CameraMerger | TrackerView,
        mtype: int,
        offset: int,
        payload: bytes,
        uuid: str | None,
        received: float,
    ) -> None:
        if mtype == MESSAGE_UNKNOWN:
            kind = classify_unknown(payload)
            if kind is None:
                return
            mtype = kind
        try:
            if isinstance(merger, TrackerView):
                if mtype != MESSAGE_VISION_TRACKER_2020:
                    return
                trk = parse_tracker(payload)
                if uuid is None or tracker_names(trk)[0] == uuid:
                    note = merger.add(trk.tracked_frame, received)
                    if note is not None:
                        self._report(LogProblem(offset, note))
            elif mtype in VISION_TYPES:
                note = add_vision(merger, payload, received).note
                if note is not None:
                    self._report(LogProblem(offset, note))
        except PayloadError as exc:
            self._report(LogProblem(offset, _skipped(mtype, exc)))

    def frame_at(self, t: float, *, us: str = "yellow") -> LogFrame:
        """The frame at ``t`` seconds (clamped to the log)."""
        t = min(max(0.0, t), self.duration)
        for frame in self.frames(start=t, end=t, us=us):
            return frame
        raise AssertionError("unreachable: frames() yields the frame at start")

    def world_at(self, t: float, *, us: str = "yellow") -> World:
        """The world at ``t`` seconds, seen by ``us``."""
        return self.frame_at(t, us=us).world

    # -- lifetime ------------------------------------------------------------------------------

    def close(self) -> None:
        self._src.close()

    def __enter__(self) -> MatchLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _skipped(mtype: int, exc: PayloadError) -> str:
    """The problem filed for a record whose payload was refused."""
    return f"{MESSAGE_NAMES[mtype]} record skipped: {exc}"


def open_log(path: str | os.PathLike[str], **options: object) -> MatchLog:
    """Shorthand for :meth:`MatchLog.open`."""
    return MatchLog.open(path, **options)  # type: ignore[arg-type]
