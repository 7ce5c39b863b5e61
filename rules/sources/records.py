"""The framing of SSL game log files: header, records, the optional index record.

A log is ``SSL_LOG_FILE`` and a big-endian int32 version 1, then records until the end of
the file, each an int64 receive time (ns), an int32 message type and an int32 payload size
(big-endian), then the payload (protobuf). The whole file may be one gzip stream. This module
reads that framing and nothing else: payloads are handed on as bytes.
"""

from __future__ import annotations

import gzip
import os
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Protocol

import numpy as np

from ..files import open_regular_file, read_failure
from .gzseek import GzipReader

MAGIC = b"SSL_LOG_FILE"
VERSION = 1
HEADER = struct.Struct(">12si")
RECORD = struct.Struct(">qii")
FILE_HEADER_SIZE = HEADER.size  # 16
RECORD_HEADER_SIZE = RECORD.size  # 16
INDEX_MARKER = b"INDEXED"
INDEX_TRAILER = 8 + len(INDEX_MARKER)  # int64 length of the index record, then the marker

MESSAGE_BLANK = 0
MESSAGE_UNKNOWN = 1
MESSAGE_VISION_2010 = 2
MESSAGE_REFEREE_2013 = 3
MESSAGE_VISION_2014 = 4
MESSAGE_VISION_TRACKER_2020 = 5
MESSAGE_INDEX_2021 = 6

MESSAGE_NAMES = {
    MESSAGE_BLANK: "blank",
    MESSAGE_UNKNOWN: "unknown",
    MESSAGE_VISION_2010: "vision 2010",
    MESSAGE_REFEREE_2013: "referee",
    MESSAGE_VISION_2014: "vision",
    MESSAGE_VISION_TRACKER_2020: "tracker",
    MESSAGE_INDEX_2021: "index",
}

MAX_PAYLOAD = 64 << 20
"""A record announcing more than this is taken as a corrupt header (real ones are < 64 kB)."""

BACK_NS = 10**9
"""A receive time this far before or after the newest one is out of line (smaller steps back
are the recorder's interleaving and count as the newest time): it is kept only if the next
record agrees with it (a recording gap), else dropped as damage."""
JUMP_NS = 60 * 10**9
"""A recording gap this long or longer is reported."""
STEP_BACK_NS = 10 * 10**9
"""Records that go back less than this (and agree with each other) count as the newest time;
a longer step back is the recorder's clock being set: the times after it are shifted."""
MAX_GAP_NS = 30 * 60 * 10**9
"""The longest recording gap kept as it is; a longer jump (or one back) is a clock step: the
times after it are shifted to continue the log."""
_CONFIRM_WINDOW = 1 << 16
"""Most bytes examined at once when re-synchronising (the first look is 2 kB, then it doubles)."""
_READ_TYPES = frozenset({1, 2, 3, 4, 5})


class LogFormatError(Exception):
    """The file is not an SSL game log (or cannot be read at all)."""


@dataclass(frozen=True)
class LogProblem:
    """Something in the file that was read past.

    Attributes:
        offset: Byte offset of the record (in the uncompressed stream for ``.gz`` files).
        message: What was wrong and what the reader did about it.
    """

    offset: int
    message: str

    def __str__(self) -> str:
        return f"byte {self.offset}: {self.message}"


class ByteSource(Protocol):
    """Sequential reading with jumps: a plain file or a :class:`GzipReader`."""

    def read(self, n: int) -> bytes: ...

    def skip(self, n: int) -> int: ...

    def seek(self, pos: int) -> None: ...

    def tell(self) -> int: ...

    @property
    def compressed_position(self) -> int: ...

    def close(self) -> None: ...


class PlainSource:
    """A plain (uncompressed) log file as a :class:`ByteSource`."""

    def __init__(self, fh: BinaryIO, size: int) -> None:
        self._fh = fh
        self.size = size

    def read(self, n: int) -> bytes:
        return self._fh.read(n)

    def skip(self, n: int) -> int:
        pos = self._fh.tell()
        end = min(pos + n, self.size)
        self._fh.seek(end)
        return end - pos

    def seek(self, pos: int) -> None:
        self._fh.seek(pos)

    def tell(self) -> int:
        return self._fh.tell()

    def read_at(self, pos: int, n: int) -> bytes:
        self._fh.seek(pos)
        return self._fh.read(n)

    @property
    def compressed_position(self) -> int:
        return self._fh.tell()

    @property
    def file(self) -> BinaryIO:
        """The open file (for a bulk read of the index record)."""
        return self._fh

    def close(self) -> None:
        self._fh.close()


def is_gzip(path: str | os.PathLike[str]) -> bool:
    """Whether the file starts with the gzip magic (whatever its name says)."""
    with open_regular_file(path) as fh:
        return fh.read(2) == b"\x1f\x8b"


def open_source(path: str | os.PathLike[str]) -> PlainSource | GzipReader:
    """Opens a log for reading: plain, or gzip (detected by its magic bytes, not its name).

    Raises:
        LogFormatError: The file cannot be opened or does not start like an SSL log.
    """
    p = Path(path)
    try:
        fh = open_regular_file(p, buffering=1 << 16)  # a pipe or a device is refused at once
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot open: {read_failure(exc)}") from None
    if fh.read(2) == b"\x1f\x8b":
        fh.seek(0)
        source: PlainSource | GzipReader = GzipReader(fh)
    else:
        fh.seek(0)
        source = PlainSource(fh, os.fstat(fh.fileno()).st_size)
    head = source.read(FILE_HEADER_SIZE)
    if isinstance(source, GzipReader) and source.error is not None:
        source.close()
        raise LogFormatError(f"{path}: {source.error}")
    if len(head) < FILE_HEADER_SIZE or not head.startswith(MAGIC):
        source.close()
        what = "a gzip file whose content" if isinstance(source, GzipReader) else "the file"
        raise LogFormatError(
            f"{path}: not an SSL game log ({what} does not start with {MAGIC.decode()})"
        )
    version = HEADER.unpack(head)[1]
    if version != VERSION:
        source.close()
        raise LogFormatError(f"{path}: unsupported SSL log version {version} (only 1 is known)")
    return source


def read_index_record(fh: BinaryIO, size: int) -> tuple[int, int, int] | None:
    """Finds the index record at the end of a plain log.

    Returns:
        ``(index_record_offset, first_offset_position, count)`` (the offsets are ``count``
        big-endian int64 starting at ``first_offset_position``), or None when the file has
        no (valid) index record.
    """
    if size < FILE_HEADER_SIZE + RECORD_HEADER_SIZE + INDEX_TRAILER:
        return None
    fh.seek(size - INDEX_TRAILER)
    tail = fh.read(INDEX_TRAILER)
    if tail[8:] != INDEX_MARKER:
        return None
    length = struct.unpack(">q", tail[:8])[0]
    start = size - length
    if not FILE_HEADER_SIZE <= start <= size - RECORD_HEADER_SIZE - INDEX_TRAILER:
        return None
    fh.seek(start)
    _ts, mtype, psize = RECORD.unpack(fh.read(RECORD_HEADER_SIZE))
    if mtype != MESSAGE_INDEX_2021 or psize != length - RECORD_HEADER_SIZE:
        return None
    n_bytes = psize - INDEX_TRAILER
    if n_bytes < 0 or n_bytes % 8:
        return None
    return start, start + RECORD_HEADER_SIZE, n_bytes // 8


@dataclass(slots=True)
class ScanEvent:
    """One record met by :func:`scan`: its offset, receive time, type and (maybe) payload.

    ``timestamp`` is the receive time on the log's clock (ns): the recorded one, shifted after a
    clock step (see :class:`Clock`); it may be up to :data:`BACK_NS` older than one before it.
    """

    offset: int
    timestamp: int
    type: int
    size: int
    payload: bytes | None


@dataclass
class Clock:
    """The log's receive clock as a walk has met it.

    Attributes:
        last: The newest receive time so far (ns, shifted), or None before the first record.
        shift: Added to recorded receive times (after a clock step: the log continues).
    """

    last: int | None = None
    shift: int = 0

    def in_line(self, ts: int) -> bool:
        """Whether a recorded time fits the clock (no jump, at most :data:`BACK_NS` back)."""
        last = self.last
        if last is None:
            return ts > 0
        eff = ts + self.shift
        return last - eff < BACK_NS and eff - last < BACK_NS


class ByteReader:
    """Sequential reading of a :class:`ByteSource` with bytes pushed back (never seeking back).

    Args:
        source: The file.
        start: Offset to read from (the source is moved there once).
    """

    def __init__(self, source: ByteSource, start: int) -> None:
        self.source = source
        source.seek(start)
        self._back = b""
        self.pos = start

    def read(self, n: int) -> bytes:
        back = self._back
        if back:
            if len(back) >= n:
                self._back = back[n:]
                out = back[:n]
            else:
                self._back = b""
                out = back + self.source.read(n - len(back))
        else:
            out = self.source.read(n)
        self.pos += len(out)
        return out

    def skip(self, n: int) -> int:
        back = self._back
        done = 0
        if back:
            done = min(n, len(back))
            self._back = back[done:]
            n -= done
        if n:
            done += self.source.skip(n)
        self.pos += done
        return done

    def unread(self, data: bytes) -> None:
        """Puts ``data`` back: the next read returns it first."""
        if data:
            self._back = data + self._back
            self.pos -= len(data)


def scan(
    source: ByteSource,
    *,
    want: Callable[[int], bool],
    problems: Callable[[LogProblem], None],
    start: int = FILE_HEADER_SIZE,
    end: int | None = None,
    clock: Clock | None = None,
    reader: ByteReader | None = None,
) -> Iterator[ScanEvent]:
    """Walks the records from ``start``, yielding each one; payloads only where ``want(type)``.

    Never raises for bad data; every problem is reported with its byte offset:

    - a corrupt record header: the walk re-synchronises on the next place where two plausible
      records follow each other (searched in bulk, at a cost that grows with the bytes skipped);
    - a record cut short by the end of the file: dropped;
    - a receive time out of line with the log's (:class:`Clock`): if the next record agrees
      with it, a recording gap (kept up to :data:`MAX_GAP_NS`, reported from :data:`JUMP_NS`;
      a clock step beyond, after which times are shifted to continue the log); if not, a
      damaged record, dropped;
    - the index record (type 6) ends the walk.

    Args:
        source: Positioned anywhere; the walk seeks to ``start``.
        want: Whether the payload of a record of this type is needed.
        problems: Receives every problem found.
        start: Offset of the first record header.
        end: Stop at this offset (exclusive), e.g. where the index record starts.
        clock: The clock as of ``start`` (updated as the walk goes).
        reader: Read through this (positioned at ``start``) instead of seeking ``source``.
    """
    rd = reader if reader is not None else ByteReader(source, start)
    ck = clock if clock is not None else Clock()
    pos = rd.pos
    read_types = _READ_TYPES
    back = BACK_NS
    while end is None or pos < end:
        head = rd.read(RECORD_HEADER_SIZE)
        if not head:
            return
        if len(head) < RECORD_HEADER_SIZE:
            problems(
                LogProblem(pos, f"the file ends inside a record header ({len(head)} of 16 bytes)")
            )
            return
        ts, mtype, size = RECORD.unpack(head)
        if mtype == MESSAGE_INDEX_2021 and 0 <= size <= MAX_PAYLOAD:
            rd.unread(head)
            return  # the index record is the last one (its time is 0: not a receive time)
        timed = mtype in read_types
        if size < 0 or size > MAX_PAYLOAD or mtype < 0 or mtype > 1000 or (timed and ts <= 0):
            found = _resync(rd, head, pos, ck, end)
            if found is None:
                problems(
                    LogProblem(
                        pos,
                        f"corrupt record header (type {mtype}, size {size}); no valid record "
                        "follows: the rest of the file is not read",
                    )
                )
                return
            problems(
                LogProblem(
                    pos,
                    f"corrupt record header (type {mtype}, size {size}); "
                    f"skipped {found - pos} bytes to the next valid record",
                )
            )
            pos = found
            continue
        eff = ts + ck.shift
        last = ck.last  # Clock.in_line, inline (once per record)
        if timed and (ts <= 0 if last is None else not (-back < last - eff < back)):
            payload = rd.read(size)
            if len(payload) < size:
                problems(_truncated(pos, mtype, size, len(payload)))
                return
            nxt = rd.read(RECORD_HEADER_SIZE)
            rd.unread(nxt)
            if not _confirmed(nxt, ts, ck):
                problems(
                    LogProblem(
                        pos,
                        f"{MESSAGE_NAMES.get(mtype, 'record')} record {_offset_text(eff, ck)}: "
                        "dropped as damaged",
                    )
                )
                pos += RECORD_HEADER_SIZE + size
                continue
            eff = _step(pos, eff, ck, problems)
            yield ScanEvent(pos, eff, mtype, size, payload if want(mtype) else None)
            pos += RECORD_HEADER_SIZE + size
            continue
        if timed and (ck.last is None or eff > ck.last):
            ck.last = eff
        if want(mtype):
            payload = rd.read(size)
            if len(payload) < size:
                problems(_truncated(pos, mtype, size, len(payload)))
                return
            yield ScanEvent(pos, eff, mtype, size, payload)
        else:
            got = rd.skip(size)
            if got < size:
                problems(_truncated(pos, mtype, size, got))
                return
            yield ScanEvent(pos, eff, mtype, size, None)
        pos += RECORD_HEADER_SIZE + size


def _offset_text(eff: int, ck: Clock) -> str:
    assert ck.last is not None
    if eff <= 0 and ck.last > 0:
        return "with a receive time before 1970"
    d = (eff - ck.last) / 1e9
    return f"{abs(d):.6g} s {'after' if d > 0 else 'before'} the one before it"


def _confirmed(nxt: bytes, ts: int, ck: Clock) -> bool:
    """Whether the record header ``nxt`` agrees with an out-of-line time ``ts``."""
    if len(nxt) < RECORD_HEADER_SIZE or ts <= 0:
        return False
    ts2, mtype2, size2 = RECORD.unpack(nxt)
    if mtype2 not in _READ_TYPES or not 0 <= size2 <= MAX_PAYLOAD:
        return False
    return ts - ts2 < BACK_NS and ts2 - ts < BACK_NS


def _step(pos: int, eff: int, ck: Clock, problems: Callable[[LogProblem], None]) -> int:
    """A confirmed jump of the clock at ``pos``: a gap kept, or a step the walk shifts out."""
    assert ck.last is not None
    d = eff - ck.last
    if 0 < d <= MAX_GAP_NS:
        if d >= JUMP_NS:
            problems(LogProblem(pos, f"recording gap: no record for {d / 1e9:.1f} s"))
        ck.last = eff
        return eff
    if -STEP_BACK_NS < d <= 0:
        problems(
            LogProblem(pos, f"receive times go back {-d / 1e9:.3g} s: counted as the newest time")
        )
        return ck.last
    ck.shift -= d
    where = "back" if d < 0 else "forward"
    problems(
        LogProblem(
            pos,
            f"the receive clock jumps {where} by {abs(d) / 1e9:.6g} s: the times after it are "
            "shifted to continue the log",
        )
    )
    return ck.last


def _truncated(pos: int, mtype: int, size: int, got: int) -> LogProblem:
    name = MESSAGE_NAMES.get(mtype, f"type {mtype}")
    return LogProblem(
        pos, f"truncated last record ({name}: {got} of {size} payload bytes); ignored"
    )


def _be(a: np.ndarray, k: int, n: int) -> np.ndarray:
    """Big-endian int32 at every offset ``k .. k + n - 1`` of the byte array ``a``."""
    return (
        (a[k : k + n].astype(np.int64) << 24)
        | (a[k + 1 : k + 1 + n].astype(np.int64) << 16)
        | (a[k + 2 : k + 2 + n].astype(np.int64) << 8)
        | a[k + 3 : k + 3 + n].astype(np.int64)
    )


def _headers(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time, type, size) of a record header at every offset of ``a`` that has 16 bytes."""
    n = len(a) - RECORD_HEADER_SIZE + 1
    hi = _be(a, 0, n)
    hi = np.where(hi >= 1 << 31, hi - (1 << 32), hi)
    ts = (hi << 32) | _be(a, 4, n)
    mt = _be(a, 8, n)
    size = _be(a, 12, n)
    size = np.where(size >= 1 << 31, size - (1 << 32), size)
    return ts, mt, size


def _resync(rd: ByteReader, head: bytes, pos: int, ck: Clock, end: int | None) -> int | None:
    """Finds the next offset after ``pos`` where two plausible records follow each other.

    The search reads forward a window at a time and examines every offset of it at once
    (numpy), so it costs about the bytes it skips. On success the reader is positioned at the
    offset found (nothing is read twice from the source).
    """
    data = head[1:]
    base = pos + 1
    eof = False
    window = 2048
    while True:
        if not eof:
            more = rd.read(window)
            eof = len(more) < window
            data += more
            window = min(2 * window, _CONFIRM_WINDOW)
        found = _find_header(data, base, ck, end, eof)
        if found is not None:
            rd.unread(data[found - base :])
            return found
        if eof or (end is not None and base + len(data) >= end):
            return None
        # Keep what a header found later could still need: a header and a small payload.
        keep = min(len(data), 2 * RECORD_HEADER_SIZE + 4096)
        base += len(data) - keep
        data = data[-keep:]


def _find_header(data: bytes, base: int, ck: Clock, end: int | None, eof: bool) -> int | None:
    if len(data) < RECORD_HEADER_SIZE:
        return base + len(data) if eof and not data else None
    a = np.frombuffer(data, dtype=np.uint8)
    ts, mt, size = _headers(a)
    n = len(ts)
    eff = ts + ck.shift
    last = ck.last
    in_line = ts > 0 if last is None else (last - eff < JUMP_NS) & (eff - last < JUMP_NS)
    timed = (mt >= 1) & (mt <= 5)
    # Only a record with a time can start the pair: a blank header (all zeros, say) proves little.
    ok = timed & (size >= 0) & (size <= MAX_PAYLOAD) & in_line
    idx = np.flatnonzero(ok)
    if end is not None:
        idx = idx[base + idx < end]
    if not len(idx):
        return None
    nxt = idx + RECORD_HEADER_SIZE + size[idx]
    inside = nxt < n
    j = np.where(inside, nxt, 0)
    agree = (
        inside
        & (((mt[j] >= 0) & (mt[j] <= 6)) & (size[j] >= 0) & (size[j] <= MAX_PAYLOAD))
        & (~timed[j] | ((ts[idx] - ts[j] < BACK_NS) & (ts[j] - ts[idx] < BACK_NS)))
    )
    at_end = nxt == len(data) if eof else np.zeros(len(idx), bool)
    if end is not None:
        at_end |= base + nxt == end
    good = np.flatnonzero(agree | at_end)
    if not len(good):
        return None
    return base + int(idx[good[0]])


def open_plain_or_gzip_for_writing(path: str | os.PathLike[str]) -> BinaryIO:
    """A binary file for writing; gzip-compressed when the name ends in ``.gz``."""
    if str(path).endswith(".gz"):
        return gzip.open(path, "wb", compresslevel=6)  # type: ignore[return-value]
    return open(path, "wb")
