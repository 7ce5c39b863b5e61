"""Writing SSL game logs in the official format (for synthetic matches, tests and benchmarks)."""

from __future__ import annotations

import os
import struct
from types import TracebackType
from typing import BinaryIO

from google.protobuf.message import Message

from .records import (
    INDEX_MARKER,
    MAGIC,
    MESSAGE_INDEX_2021,
    RECORD,
    RECORD_HEADER_SIZE,
    VERSION,
    open_plain_or_gzip_for_writing,
)


class LogWriter:
    """Writes a log: the header, then one record per :meth:`write`, then optionally the index.

    A name ending in ``.gz`` writes one gzip stream over the whole file, as the league's
    recorders do.

    Args:
        path: Where to write.
        index: Append the index record (type 6) on :meth:`close`, as ``ssl-go-tools``' indexer
            does (offsets of every record, the record's length, then ``INDEXED``).
    """

    def __init__(self, path: str | os.PathLike[str], *, index: bool = False) -> None:
        self._fh: BinaryIO = open_plain_or_gzip_for_writing(path)
        self._fh.write(MAGIC + struct.pack(">i", VERSION))
        self._pos = len(MAGIC) + 4
        self._index = index
        self._offsets: list[int] = []

    @property
    def position(self) -> int:
        """Offset (uncompressed) where the next record starts."""
        return self._pos

    def write(self, timestamp_ns: int, message_type: int, payload: bytes | Message) -> int:
        """Appends one record; returns its offset.

        Args:
            timestamp_ns: Receive time in nanoseconds.
            message_type: The record's type (see ``records.MESSAGE_*``).
            payload: Bytes, or a protobuf message to serialise.
        """
        data = payload if isinstance(payload, bytes) else payload.SerializeToString()
        offset = self._pos
        self._fh.write(RECORD.pack(timestamp_ns, message_type, len(data)))
        self._fh.write(data)
        self._offsets.append(offset)
        self._pos += RECORD_HEADER_SIZE + len(data)
        return offset

    def write_raw(self, data: bytes) -> None:
        """Appends bytes as they are (for damaged files in tests)."""
        self._fh.write(data)
        self._pos += len(data)

    def close(self) -> None:
        """Writes the index record if asked, and closes the file."""
        if self._fh.closed:
            return
        if self._index:
            body = struct.pack(f">{len(self._offsets)}q", *self._offsets)
            trailer_len = 8 + len(INDEX_MARKER)
            length = RECORD_HEADER_SIZE + len(body) + trailer_len
            self._fh.write(RECORD.pack(0, MESSAGE_INDEX_2021, len(body) + trailer_len))
            self._fh.write(body + struct.pack(">q", length) + INDEX_MARKER)
        self._fh.close()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
