"""Random access into a gzip file without unpacking it to disk.

A gzip stream can only be decompressed from its start. While a log is indexed (one pass from
the start), :class:`GzipReader` keeps a copy of the decompressor's state every
:data:`CHECKPOINT_SPAN` bytes of output (about 40 kB each: zlib's 32 kB window and its state).
A later jump restores the nearest checkpoint before the target and decompresses at most one
span forward, so memory stays small (a 2 GB log needs about 250 checkpoints, ~10 MB) and a jump
costs a few tens of milliseconds.
"""

from __future__ import annotations

import zlib
from bisect import bisect_right
from dataclasses import dataclass
from typing import BinaryIO

CHECKPOINT_SPAN = 8 << 20
"""Uncompressed bytes between two checkpoints."""

_IN_CHUNK = 16 << 10  # compressed bytes fed at a time: at most ~16 MB of output per call


@dataclass(frozen=True)
class _Checkpoint:
    out_pos: int  # uncompressed offset of the next byte the decompressor produces
    in_pos: int  # compressed offset of the next byte to feed it
    state: zlib._Decompress | None  # None: a fresh gzip member starts at in_pos


class GzipError(Exception):
    """The compressed stream is corrupt or ends early.

    Attributes:
        offset: Uncompressed offset where the readable data ends.
        compressed_offset: Byte of the ``.gz`` file where the problem was found.
    """

    def __init__(self, message: str, offset: int, compressed_offset: int) -> None:
        super().__init__(message)
        self.offset = offset
        self.compressed_offset = compressed_offset


class GzipReader:
    """A seekable reader of the uncompressed bytes of a gzip file (one or more members).

    Reading forward is plain streaming decompression; :meth:`seek` backwards (or far forward)
    restores a checkpoint. Checkpoints are made as the data is first read, so a first pass over
    the whole file (the log's indexing) makes every later jump cheap.

    Args:
        fh: The ``.gz`` file opened in binary mode (owned: :meth:`close` closes it).
    """

    def __init__(self, fh: BinaryIO) -> None:
        self._fh = fh
        self._points: list[_Checkpoint] = [_Checkpoint(0, 0, None)]
        self._out_keys: list[int] = [0]
        self._restore(self._points[0])
        self.error: GzipError | None = None

    # -- state ---------------------------------------------------------------------------------

    def _restore(self, cp: _Checkpoint) -> None:
        self._d = zlib.decompressobj(31) if cp.state is None else cp.state.copy()
        self._in_pos = cp.in_pos
        self._fh.seek(cp.in_pos)
        self._buf = b""  # decompressed, not yet returned
        self._buf_pos = 0  # index into _buf of the next byte to return
        self._pos = cp.out_pos  # uncompressed offset of _buf[_buf_pos]
        self._eof = False

    @property
    def compressed_position(self) -> int:
        """Compressed bytes consumed so far (for progress)."""
        return self._in_pos

    def tell(self) -> int:
        return self._pos

    def _fill(self) -> bool:
        """Decompresses more input; False at the end of the data."""
        while not self._eof:
            if self._d.eof:
                rest = self._d.unused_data
                start = self._in_pos - len(rest)
                if not rest:
                    rest = self._fh.read(_IN_CHUNK)
                    start = self._in_pos
                    self._in_pos += len(rest)
                if not rest:
                    self._eof = True
                    return False
                self._d = zlib.decompressobj(31)
                self._add_checkpoint(_Checkpoint(self._produced(), start, None))
                data = rest
            else:
                data = self._d.unconsumed_tail or self._fh.read(_IN_CHUNK)
                if not data:
                    self._eof = True
                    self.error = GzipError(
                        "the gzip stream ends early (truncated file?)",
                        self._produced(),
                        self._in_pos,
                    )
                    return False
                if not self._d.unconsumed_tail:
                    self._in_pos += len(data)
            try:
                out = self._d.decompress(data)
            except zlib.error as exc:
                self._eof = True
                self.error = GzipError(
                    f"corrupt gzip data ({exc})", self._produced(), self._in_pos - len(data)
                )
                return False
            if self._buf_pos >= len(self._buf):
                self._buf, self._buf_pos = out, 0
            else:
                self._buf = self._buf[self._buf_pos :] + out
                self._buf_pos = 0
            if not self._d.eof and not self._d.unconsumed_tail:
                produced = self._pos + len(self._buf) - self._buf_pos
                if produced - self._out_keys[-1] >= CHECKPOINT_SPAN:
                    self._add_checkpoint(_Checkpoint(produced, self._in_pos, self._d.copy()))
            if out:
                return True
        return False

    def _produced(self) -> int:
        return self._pos + len(self._buf) - self._buf_pos

    def _add_checkpoint(self, cp: _Checkpoint) -> None:
        if cp.out_pos > self._out_keys[-1]:
            self._points.append(cp)
            self._out_keys.append(cp.out_pos)

    # -- reading -------------------------------------------------------------------------------

    def read(self, n: int) -> bytes:
        """Up to ``n`` bytes from the current position (fewer only at the end of the data)."""
        have = len(self._buf) - self._buf_pos
        if have >= n:
            out = self._buf[self._buf_pos : self._buf_pos + n]
            self._buf_pos += n
            self._pos += n
            return out
        parts = [self._buf[self._buf_pos :]]
        self._pos += have
        self._buf, self._buf_pos = b"", 0
        need = n - have
        while need > 0 and self._fill():
            take = self._buf[:need]
            self._buf_pos = len(take)
            self._pos += len(take)
            need -= len(take)
            parts.append(take)
        return b"".join(parts)

    def skip(self, n: int) -> int:
        """Moves forward ``n`` bytes (decompressing them); returns how many were there."""
        done = 0
        while done < n:
            have = len(self._buf) - self._buf_pos
            if have == 0:
                if not self._fill():
                    break
                continue
            step = min(have, n - done)
            self._buf_pos += step
            self._pos += step
            done += step
        return done

    def seek(self, pos: int) -> None:
        """Moves to uncompressed offset ``pos`` (restoring a checkpoint when that is quicker)."""
        if pos == self._pos:
            return
        if self._pos < pos < self._pos + CHECKPOINT_SPAN:
            self.skip(pos - self._pos)
            return
        i = bisect_right(self._out_keys, pos) - 1
        cp = self._points[i]
        if not (cp.out_pos <= self._pos < pos):
            self._restore(cp)
        self.skip(pos - self._pos)

    @property
    def checkpoints(self) -> int:
        """How many restart points are kept."""
        return len(self._points)

    def close(self) -> None:
        self._fh.close()
