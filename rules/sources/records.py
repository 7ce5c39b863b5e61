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

_RESYNC_WINDOW = 1 << 20
MAX_TIME_JUMP_NS = 24 * 3600 * 10**9
"""A receive time this far from the one before marks a corrupt header."""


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


@dataclass
class ScanEvent:
    """One record met by :func:`scan`: its offset, receive time, type and (maybe) payload."""

    offset: int
    timestamp: int
    type: int
    size: int
    payload: bytes | None


def scan(
    source: ByteSource,
    *,
    want: Callable[[int], bool],
    problems: Callable[[LogProblem], None],
    start: int = FILE_HEADER_SIZE,
    end: int | None = None,
) -> Iterator[ScanEvent]:
    """Walks the records from ``start``, yielding each one; payloads only where ``want(type)``.

    Never raises for bad data: a corrupt record header is reported and the walk re-synchronises
    on the next plausible header (within 1 MB); a record cut short by the end of the file is
    reported and dropped; the index record (type 6) ends the walk.

    Args:
        source: Positioned anywhere; the walk seeks to ``start``.
        want: Whether the payload of a record of this type is needed.
        problems: Receives every problem found.
        start: Offset of the first record header.
        end: Stop at this offset (exclusive), e.g. where the index record starts.
    """
    source.seek(start)
    pos = start
    last_ts: int | None = None
    while end is None or pos < end:
        head = source.read(RECORD_HEADER_SIZE)
        if not head:
            return
        if len(head) < RECORD_HEADER_SIZE:
            problems(
                LogProblem(pos, f"the file ends inside a record header ({len(head)} of 16 bytes)")
            )
            return
        ts, mtype, size = RECORD.unpack(head)
        if mtype == MESSAGE_INDEX_2021 and 0 <= size <= MAX_PAYLOAD:
            return  # the index record is the last one (its time is 0: not a receive time)
        if not _plausible(ts, mtype, size, last_ts):
            found = _resync(source, pos, last_ts, end)
            if found is None:
                problems(
                    LogProblem(
                        pos,
                        f"corrupt record header (type {mtype}, size {size}); no valid record "
                        "follows within 1 MB: the rest of the file is not read",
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
            source.seek(pos)
            continue
        last_ts = ts
        if want(mtype):
            payload = source.read(size)
            if len(payload) < size:
                problems(_truncated(pos, mtype, size, len(payload)))
                return
            yield ScanEvent(pos, ts, mtype, size, payload)
        else:
            got = source.skip(size)
            if got < size:
                problems(_truncated(pos, mtype, size, got))
                return
            yield ScanEvent(pos, ts, mtype, size, None)
        pos += RECORD_HEADER_SIZE + size


def _truncated(pos: int, mtype: int, size: int, got: int) -> LogProblem:
    name = MESSAGE_NAMES.get(mtype, f"type {mtype}")
    return LogProblem(
        pos, f"truncated last record ({name}: {got} of {size} payload bytes); ignored"
    )


def _plausible(ts: int, mtype: int, size: int, last_ts: int | None) -> bool:
    if size < 0 or size > MAX_PAYLOAD or mtype < 0 or mtype > 1000:
        return False
    return last_ts is None or abs(ts - last_ts) < MAX_TIME_JUMP_NS


def _resync(source: ByteSource, pos: int, last_ts: int | None, end: int | None) -> int | None:
    """The offset of the next position after ``pos`` where two plausible records follow."""
    source.seek(pos + 1)
    window = source.read(_RESYNC_WINDOW + 2 * RECORD_HEADER_SIZE)
    known = set(MESSAGE_NAMES) - {MESSAGE_INDEX_2021}
    for i in range(len(window) - RECORD_HEADER_SIZE + 1):
        ts, mtype, size = RECORD.unpack_from(window, i)
        if mtype not in known or not _plausible(ts, mtype, size, last_ts):
            continue
        if last_ts is None and ts <= 0:
            continue
        nxt = i + RECORD_HEADER_SIZE + size
        candidate = pos + 1 + i
        if end is not None and candidate >= end:
            return None
        if nxt + RECORD_HEADER_SIZE <= len(window):
            ts2, mtype2, size2 = RECORD.unpack_from(window, nxt)
            if mtype2 in MESSAGE_NAMES and _plausible(ts2, mtype2, size2, ts):
                return candidate
        elif nxt == len(window) or (end is not None and pos + 1 + nxt == end):
            return candidate
    return None


def open_plain_or_gzip_for_writing(path: str | os.PathLike[str]) -> BinaryIO:
    """A binary file for writing; gzip-compressed when the name ends in ``.gz``."""
    if str(path).endswith(".gz"):
        return gzip.open(path, "wb", compresslevel=6)  # type: ignore[return-value]
    return open(path, "wb")
