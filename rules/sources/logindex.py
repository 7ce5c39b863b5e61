"""Indexing a log: one pass that finds where things are, keeping little of what it reads.

What the index keeps (memory grows with the match's length in seconds, not with its bytes):

- a sparse table of restart points, every :data:`CHECKPOINT_EVERY`-th record's offset and time,
  from which frames are read on demand;
- the referee's states, one entry per change (commands, stage, cards, keepers, sides);
- the field geometry (the first geometry packet), the tracker sources (packets per ``uuid`` over
  the whole log), counts per message type;
- every problem met, with its byte offset.

A plain file that ends with an index record (type 6, ``INDEXED``) is read through its offsets:
the record headers are gathered with numpy a batch at a time and checked against the offsets;
if they disagree the file is scanned record by record instead (and the reader says so).
"""

from __future__ import annotations

import os
from array import array
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..world import FieldGeometry
from .gzseek import GzipReader
from .messages import (
    READ_TYPES,
    PayloadError,
    classify_unknown,
    parse_referee,
    parse_tracker,
    parse_wrapper,
)
from .records import (
    BACK_NS,
    FILE_HEADER_SIZE,
    INDEX_TRAILER,
    MAX_PAYLOAD,
    MESSAGE_BLANK,
    MESSAGE_INDEX_2021,
    MESSAGE_NAMES,
    MESSAGE_REFEREE_2013,
    MESSAGE_UNKNOWN,
    MESSAGE_VISION_2014,
    MESSAGE_VISION_TRACKER_2020,
    RECORD,
    RECORD_HEADER_SIZE,
    ByteReader,
    Clock,
    LogProblem,
    PlainSource,
    read_index_record,
    scan,
)
from .referee import RefereeState, referee_state
from .ssl_log_pb2 import Referee
from .worlds import field_from_geometry

CHECKPOINT_EVERY = 128
"""Records between two restart points of the sparse table."""

MAX_PROBLEMS = 200
"""Problems kept in full; past this they are only counted."""

WALK_CAREFULLY = 64
"""Records the careful walk reads past an irregular one before the fast walk takes over again."""

_BATCH = 1 << 14
_MAX_SPAN = 16 << 20

Progress = Callable[[int, int], None]
"""Called with (bytes done, bytes in all) while a log is indexed."""


@dataclass
class TrackerSource:
    """One tracker that published into the log (an autoref's, usually)."""

    uuid: str
    name: str
    seen: int = 0


@dataclass
class LogIndex:
    """What one pass over a log learnt.

    Attributes:
        path: The file.
        compressed: Whether it is a gzip stream.
        file_size: Bytes on disk.
        data_end: Offset where the records end (the index record, or the end of the data).
        start_ns: Receive time of the first record.
        end_ns: Latest receive time.
        counts: Records per message type.
        cp_offsets: Offsets of the restart points.
        cp_times: Receive times of the restart points (times never go back: a record older
            than one before it counts as the same time).
        cp_shifts: The receive clock's shift in force at each restart point (after a clock
            step, see :class:`~.records.Clock`).
        referee: ``(receive time, state)`` for every change of referee state.
        geometry: The field, from the first geometry packet, or None.
        trackers: Tracker sources by uuid.
        used_index_record: Whether the offsets of an index record were used.
        problems: What was read past, with byte offsets (the first :data:`MAX_PROBLEMS`).
        more_problems: How many more there were.
    """

    path: Path
    compressed: bool
    file_size: int
    data_end: int | None = None
    start_ns: int = 0
    end_ns: int = 0
    counts: Counter[int] = field(default_factory=Counter)
    cp_offsets: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cp_times: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cp_shifts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    referee: list[tuple[int, RefereeState]] = field(default_factory=list)
    geometry: FieldGeometry | None = None
    trackers: dict[str, TrackerSource] = field(default_factory=dict)
    used_index_record: bool = False
    problems: list[LogProblem] = field(default_factory=list)
    more_problems: int = 0

    def report(self, problem: LogProblem) -> None:
        if len(self.problems) < MAX_PROBLEMS:
            self.problems.append(problem)
        else:
            self.more_problems += 1


class _Builder:
    """Accumulates the index from records met in order."""

    def __init__(self, index: LogIndex) -> None:
        self.ix = index
        self.cp_off = array("q")
        self.cp_ts = array("q")
        self.cp_sh = array("q")
        self.clock = Clock()
        self.n_read = 0
        self.last_ts: int | None = None
        self.first_ts: int | None = None
        self.unknown_types: dict[int, list[int]] = {}
        self.unclassified: list[int] = []
        self._uuids: dict[bytes, TrackerSource] = {}
        self._last_referee: tuple[bytes, tuple[int, int]] | None = None

    def wants(self, mtype: int) -> bool:
        if mtype in (MESSAGE_REFEREE_2013, MESSAGE_UNKNOWN):
            return True
        if mtype == MESSAGE_VISION_2014:
            return self.ix.geometry is None
        return mtype == MESSAGE_VISION_TRACKER_2020

    def record(self, offset: int, ts: int, mtype: int, payload: bytes | None) -> None:
        """One record met by a scan."""
        ix = self.ix
        ix.counts[mtype] += 1
        if mtype not in READ_TYPES:
            if mtype != MESSAGE_BLANK:
                self.unknown_types.setdefault(mtype, [offset, 0])[1] += 1
            return
        if self.last_ts is None or ts > self.last_ts:
            self.last_ts = ts
        if self.first_ts is None:
            self.first_ts = ts
        if self.n_read % CHECKPOINT_EVERY == 0:
            self.cp_off.append(offset)
            self.cp_ts.append(self.last_ts)
            self.cp_sh.append(self.clock.shift)
        self.n_read += 1
        if payload is not None:
            self.payload(offset, self.last_ts, mtype, payload)

    def bulk(self, offs: np.ndarray, ts: np.ndarray, mtypes: np.ndarray) -> np.ndarray:
        """A batch of record headers at once; returns the records' times (never going back)."""
        ix = self.ix
        values, counts = np.unique(mtypes, return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist(), strict=True):
            ix.counts[v] += c
            if v not in READ_TYPES and v != MESSAGE_BLANK:
                first = int(offs[np.argmax(mtypes == v)])
                self.unknown_types.setdefault(v, [first, 0])[1] += c
        read = np.isin(mtypes, list(READ_TYPES))
        eff = ts.copy()
        r_ts = ts[read]
        if len(r_ts):
            if self.last_ts is not None:
                r_ts = np.maximum(r_ts, self.last_ts)
            r_ts = np.maximum.accumulate(r_ts)
            eff[read] = r_ts
            if self.first_ts is None:
                self.first_ts = int(ts[read][0])
            self.last_ts = int(r_ts[-1])
            r_offs = offs[read]
            k = (self.n_read + np.arange(len(r_offs))) % CHECKPOINT_EVERY == 0
            self.cp_off.extend(r_offs[k].tolist())
            self.cp_ts.extend(r_ts[k].tolist())
            self.cp_sh.extend([0] * int(k.sum()))
            self.n_read += len(r_offs)
        return eff

    def payload(self, offset: int, ts: int, mtype: int, payload: bytes) -> None:
        """What a record's payload tells the index (referee, geometry, tracker sources)."""
        ix = self.ix
        if mtype == MESSAGE_UNKNOWN:
            kind = classify_unknown(payload)
            if kind is None:
                self.unclassified.append(offset)
                return
            mtype = kind
        try:
            if mtype == MESSAGE_REFEREE_2013:
                self._referee(ts, parse_referee(payload))
            elif mtype == MESSAGE_VISION_2014 and ix.geometry is None:
                msg = parse_wrapper(payload)
                if msg.HasField("geometry") and msg.geometry.field.HasField("field_length"):
                    ix.geometry = field_from_geometry(msg.geometry.field)
            elif mtype == MESSAGE_VISION_TRACKER_2020:
                self._tracker(payload)
        except PayloadError as exc:
            ix.report(LogProblem(offset, f"{MESSAGE_NAMES[mtype]} record skipped: {exc}"))

    def _tracker(self, payload: bytes) -> None:
        # Every tracker packet counts for its source: the uuid (field 1, first as protobuf
        # writes it) is read off the bytes; a new one is parsed in full (for its name).
        if len(payload) > 2 and payload[0] == 0x0A and payload[1] < 0x80:
            key = payload[2 : 2 + payload[1]]
            src = self._uuids.get(key)
            if src is not None:
                src.seen += 1
                return
        trk = parse_tracker(payload)
        src = self.ix.trackers.get(trk.uuid)
        if src is None:
            src = self.ix.trackers[trk.uuid] = TrackerSource(trk.uuid, trk.source_name)
        src.seen += 1
        head = payload[2 : 2 + payload[1]] if len(payload) > 2 else b""
        if payload[:1] == b"\x0a" and payload[1] < 0x80 and head == trk.uuid.encode():
            self._uuids[head] = src

    def _referee(self, ts: int, msg: Referee) -> None:
        # The game controller sends ~10 packets a second, most saying nothing new: compare
        # them without their clocks (cheap) and build a state only when something changed.
        cards = (len(msg.yellow.yellow_card_times), len(msg.blue.yellow_card_times))
        msg.ClearField("packet_timestamp")
        msg.ClearField("stage_time_left")
        msg.ClearField("command_timestamp")
        msg.DiscardUnknownFields()  # game events, action timers, ...: not read
        for team in (msg.yellow, msg.blue):
            del team.yellow_card_times[:]
            team.ClearField("timeout_time")
        key = (msg.SerializeToString(deterministic=True), cards)
        if key == self._last_referee:
            return
        self._last_referee = key
        state = referee_state(msg, active_cards=cards)
        ref = self.ix.referee
        if not ref or ref[-1][1] != state:
            ref.append((ts, state))

    def finish(self) -> None:
        ix = self.ix
        for mtype, (first, n) in sorted(self.unknown_types.items()):
            ix.report(
                LogProblem(
                    first,
                    f"unknown message type {mtype}: {n} record{'s' if n > 1 else ''} skipped "
                    "(this is the first)",
                )
            )
        if self.unclassified:
            n = len(self.unclassified)
            ix.report(
                LogProblem(
                    self.unclassified[0],
                    f"{n} record{'s' if n > 1 else ''} of type 1 (unknown) that parse as no "
                    "known message: skipped (this is the first)",
                )
            )
        ix.cp_offsets = np.frombuffer(self.cp_off, dtype=np.int64).copy()
        ix.cp_times = np.frombuffer(self.cp_ts, dtype=np.int64).copy()
        ix.cp_shifts = np.frombuffer(self.cp_sh, dtype=np.int64).copy()
        ix.start_ns = self.first_ts or 0
        ix.end_ns = self.last_ts or ix.start_ns


def build_index(
    path: str | os.PathLike[str],
    source: PlainSource | GzipReader,
    *,
    progress: Progress | None = None,
) -> LogIndex:
    """Indexes the log open in ``source`` (positioned anywhere; its header already checked)."""
    p = Path(path)
    size = p.stat().st_size
    ix = LogIndex(p, isinstance(source, GzipReader), size)
    builder = _Builder(ix)
    if isinstance(source, PlainSource):
        found = read_index_record(source._fh, size)
        why = _from_offsets(source, builder, found, progress) if found is not None else None
        if found is not None and why is None:
            builder.finish()
            ix.used_index_record = True
            ix.data_end = found[0]
            return ix
        if found is not None:
            ix.report(LogProblem(found[0], f"the index record {why}: the file was scanned instead"))
            ix.counts.clear()
            ix.referee.clear()
            ix.geometry = None
            ix.trackers.clear()
            builder = _Builder(ix)
    reader = ByteReader(source, FILE_HEADER_SIZE)
    while True:
        last_end, stopped = _scan_fast(reader, builder, progress, size)
        if stopped is None:
            break
        # Something irregular at ``stopped``: the careful walk reports it and re-synchronises,
        # then the fast walk goes on from where it is.
        for walked, ev in enumerate(
            scan(
                source,
                want=builder.wants,
                problems=ix.report,
                start=stopped,
                clock=builder.clock,
                reader=reader,
            ),
            1,
        ):
            builder.record(ev.offset, ev.timestamp, ev.type, ev.payload)
            last_end = ev.offset + RECORD_HEADER_SIZE + ev.size
            if walked >= WALK_CAREFULLY:
                break
        else:
            break
        if progress is not None:
            progress(source.compressed_position, size)
    if isinstance(source, GzipReader) and source.error is not None:
        ix.report(LogProblem(source.error.offset, str(source.error)))
    builder.finish()
    ix.data_end = last_end
    if progress is not None:
        progress(size, size)
    return ix


_CHUNK = 4 << 20


def _scan_fast(
    reader: ByteReader, b: _Builder, progress: Progress | None, total: int
) -> tuple[int, int | None]:
    """Walks well-formed records from the reader's position, a chunk of the file at a time.

    The hot loop of indexing (millions of records): state lives in locals and is written
    back to the builder at the end.

    Returns:
        ``(end of the last record read, None)`` at the end of the file or the index record,
        or ``(end, offset)`` of the first record that is not well formed (cut short, an
        implausible header, a receive time out of line): :func:`~.records.scan` takes over
        there, with the reader positioned at it.
    """
    unpack = RECORD.unpack_from
    ix = b.ix
    counts: dict[int, int] = {}
    referee, unknown, vision, tracked = (
        MESSAGE_REFEREE_2013,
        MESSAGE_UNKNOWN,
        MESSAGE_VISION_2014,
        MESSAGE_VISION_TRACKER_2020,
    )
    read_types = READ_TYPES
    need_vision = ix.geometry is None
    clock = b.clock
    last = clock.last
    shift = clock.shift
    n_read = b.n_read
    cp_off, cp_ts, cp_sh = b.cp_off.append, b.cp_ts.append, b.cp_sh.append
    every = CHECKPOINT_EVERY
    back = BACK_NS
    base, i = reader.pos, 0  # buf[0] is at file offset base
    buf = reader.read(_CHUNK)
    next_report = 0
    try:
        while True:
            n = len(buf)
            if n - i < RECORD_HEADER_SIZE:
                more = reader.read(_CHUNK)
                if not more:
                    reader.unread(buf[i:])
                    return base + i, (base + i if n > i else None)
                buf = buf[i:] + more
                base, i = base + i, 0
                continue
            ts, mtype, size = unpack(buf, i)
            offset = base + i
            if mtype == MESSAGE_INDEX_2021 and 0 <= size <= MAX_PAYLOAD:
                reader.unread(buf[i:])
                return offset, None
            if size < 0 or size > MAX_PAYLOAD or mtype < 0 or mtype > 1000:
                reader.unread(buf[i:])
                return offset, offset
            timed = mtype in read_types
            if timed:
                eff = ts + shift
                if last is None:
                    if ts <= 0:
                        reader.unread(buf[i:])
                        return offset, offset
                elif eff - last >= back or last - eff >= back:
                    reader.unread(buf[i:])
                    return offset, offset
            end = i + RECORD_HEADER_SIZE + size
            wanted = mtype in (referee, unknown, tracked) or (mtype == vision and need_vision)
            if end > n:
                if wanted:  # the payload runs past the buffer: read the rest of it
                    more = reader.read(end - n + _CHUNK)
                    if len(more) < end - n:
                        reader.unread(buf[i:] + more)
                        return offset, offset
                    buf = buf[i:] + more
                    base, i, end = offset, 0, RECORD_HEADER_SIZE + size
                else:  # not needed: skip it, and start a new buffer after it
                    rest = end - n
                    got = reader.skip(rest)
                    if got < rest:
                        # Cut short: the careful walk reports it (from the header, read again).
                        reader.unread(buf[i:] + b"\0" * got)
                        return offset, offset
                    buf, base, end = b"", offset + RECORD_HEADER_SIZE + size, 0
            counts[mtype] = counts.get(mtype, 0) + 1
            if timed:
                if last is None:
                    b.first_ts = last = eff
                elif eff > last:
                    last = eff
                if n_read % every == 0:
                    cp_off(offset)
                    cp_ts(last)
                    cp_sh(shift)
                n_read += 1
                if wanted:
                    clock.last = b.last_ts = last
                    b.n_read = n_read
                    b.payload(offset, last, mtype, buf[i + RECORD_HEADER_SIZE : end])
                    need_vision = ix.geometry is None
            elif mtype != MESSAGE_BLANK:
                b.unknown_types.setdefault(mtype, [offset, 0])[1] += 1
            i = end
            if base >= next_report and progress is not None:
                progress(reader.source.compressed_position, total)
                next_report = base + _CHUNK
    finally:
        clock.last = b.last_ts = last
        b.n_read = n_read
        for k, v in counts.items():
            ix.counts[k] += v


def _from_offsets(
    source: PlainSource,
    builder: _Builder,
    found: tuple[int, int, int],
    progress: Progress | None,
) -> str | None:
    """Indexes through the index record's offsets; None, or why they do not fit the file.

    The offsets are checked as strictly as a scan checks records: in order, each header whole
    and of a plausible type and size, each record ending where the next begins, the receive
    times of the log's clock (none before 1970, no jump, none back by more than a tolerance).
    """
    idx_start, first_pos, count = found
    fh: BinaryIO = source._fh
    if count == 0:
        return None if idx_start == FILE_HEADER_SIZE else "lists no records"
    cols = np.arange(RECORD_HEADER_SIZE)
    read_types = np.array(sorted(READ_TYPES))
    for b0 in range(0, count, _BATCH):
        n = min(_BATCH, count - b0)
        fh.seek(first_pos + 8 * b0)
        raw = fh.read(8 * (n + 1) if b0 + n < count else 8 * n)
        offs = np.frombuffer(raw, dtype=">i8").astype(np.int64)
        nxt = int(offs[n]) if len(offs) > n else idx_start
        offs = offs[:n]
        if b0 == 0 and offs[0] != FILE_HEADER_SIZE:
            return "does not start at the first record"
        if (
            np.any(np.diff(offs) < RECORD_HEADER_SIZE)
            or nxt > idx_start
            or offs[-1] + RECORD_HEADER_SIZE > nxt
        ):
            return "lists offsets out of order or overlapping"
        lo, hi = int(offs[0]), nxt
        if hi - lo <= _MAX_SPAN:
            fh.seek(lo)
            buf = np.frombuffer(fh.read(hi - lo), dtype=np.uint8)
            if len(buf) < hi - lo:
                return "points past the end of the file"
            heads = buf[(offs - lo)[:, None] + cols]
        else:
            buf = None
            parts = []
            for o in offs:
                fh.seek(int(o))
                parts.append(fh.read(RECORD_HEADER_SIZE))
            joined = b"".join(parts)
            if len(joined) < n * RECORD_HEADER_SIZE:
                return "points past the end of the file"
            heads = np.frombuffer(joined, dtype=np.uint8).reshape(n, RECORD_HEADER_SIZE)
        ts = heads[:, :8].copy().view(">i8").ravel().astype(np.int64)
        mtypes = heads[:, 8:12].copy().view(">i4").ravel().astype(np.int64)
        sizes = heads[:, 12:16].copy().view(">i4").ravel().astype(np.int64)
        ends = np.append(offs[1:], nxt)
        if np.any(offs + RECORD_HEADER_SIZE + sizes != ends):
            return "does not match the records' sizes"
        if np.any((mtypes < 0) | (mtypes > 1000) | (mtypes == MESSAGE_INDEX_2021)):
            return "lists records of impossible types"
        timed = np.isin(mtypes, read_types)
        t = ts[timed]
        if len(t):
            prev = builder.last_ts
            if np.any(t <= 0):
                return "lists records with receive times before 1970"
            run = np.maximum.accumulate(t if prev is None else np.maximum(t, prev))
            before = np.concatenate(([run[0] if prev is None else prev], run[:-1]))
            if np.any(np.abs(t - before) >= BACK_NS):
                return "lists records whose receive times jump (a gap or damage)"
        eff = builder.bulk(offs, ts, mtypes)
        wanted = (
            (mtypes == MESSAGE_REFEREE_2013)
            | (mtypes == MESSAGE_UNKNOWN)
            | (mtypes == MESSAGE_VISION_TRACKER_2020)
        )
        if builder.ix.geometry is None:
            wanted |= mtypes == MESSAGE_VISION_2014  # until the first geometry packet
        for i in np.flatnonzero(wanted).tolist():
            mtype = int(mtypes[i])
            if not builder.wants(mtype):
                continue
            o, sz = int(offs[i]), int(sizes[i])
            if buf is not None:
                start = o - lo + RECORD_HEADER_SIZE
                payload = buf[start : start + sz].tobytes()
            else:
                fh.seek(o + RECORD_HEADER_SIZE)
                payload = fh.read(sz)
            builder.payload(o, int(eff[i]), mtype, payload)
        if progress is not None:
            progress(hi, source.size)
    return None


__all__ = ["INDEX_TRAILER", "LogIndex", "Progress", "TrackerSource", "build_index"]
