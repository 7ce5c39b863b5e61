"""Files rolecall writes and reads: atomically, regular files only, never a read-only one.

:func:`atomic_write` writes a temporary file beside the target, syncs it and renames it over
the target, so a reader (or a crash, or ``kill -9``) sees the old file or the new one, never
half of one. Its temporary files carry a recognisable name, ``.<name>.rolecall-<pid>-<random>.tmp``,
so that :func:`clean_stale_temps` can remove the ones a killed process left behind, and
nothing else. :func:`read_text_file` reads only regular files, never blocking on a named pipe,
and refuses files above a size.

Standard library only (no rolecall imports), so a test can load this module alone.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import stat
from pathlib import Path

TEMP_PATTERN = re.compile(r"^\.(?P<name>.+)\.rolecall-(?P<pid>\d+)-[0-9a-f]{8}\.tmp$")
"""Names of rolecall's temporary files; nothing else is ever cleaned."""


class FileRefused(OSError):
    """A file rolecall will not write or read; ``str`` says which file and why."""

    def __init__(self, path: str | os.PathLike[str], why: str, code: int = errno.EPERM) -> None:
        super().__init__(code, why, str(path))
        self.path = Path(path)
        self.why = why

    def __str__(self) -> str:
        return f"{self.path}: {self.why}"


class NotRegularFile(FileRefused):
    """The path is a named pipe, a device, a folder or a socket: only regular files are used."""


class ReadOnlyFile(FileRefused):
    """The file is read-only (no write permission): it is not overwritten."""


class FileTooLarge(FileRefused):
    """The file is larger than the limit given."""


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def check_writable(path: str | os.PathLike[str]) -> Path:
    """The file :func:`atomic_write` would replace for ``path``, if it may replace it.

    A symlink is followed (the file it points to is the one replaced). A file that does not
    exist yet may be written.

    Raises:
        NotRegularFile: It exists and is not a regular file (a named pipe, a folder, ...).
        ReadOnlyFile: It exists and has no write permission (for root too: a file someone made
            read-only is not overwritten just because renaming over it would work).
    """
    p = Path(path)
    if p.is_symlink():
        p = p.resolve()
    try:
        st = os.stat(p)
    except FileNotFoundError:
        return p
    if not stat.S_ISREG(st.st_mode):
        raise NotRegularFile(p, f"is {_kind(st.st_mode)}; only regular files are written")
    if not st.st_mode & 0o222 or not os.access(p, os.W_OK):
        raise ReadOnlyFile(p, "is read-only; it was not overwritten", errno.EACCES)
    return p


def atomic_write(
    path: str | os.PathLike[str], text: str, *, backup: bool = False, make_folder: bool = True
) -> None:
    """Writes ``text`` to ``path`` atomically: a temporary file in the same folder, then rename.

    Readers see the old file or the new one, never a half-written one, and a process killed
    at any moment leaves the old or the new file plus at most a temporary file that
    :func:`clean_stale_temps` recognises. A symlink is followed (the file it points to is
    replaced, the link stays), and the file keeps its permissions.

    Args:
        path: Destination.
        text: UTF-8 text.
        backup: Keep the version being replaced as ``<name>.bak`` (one backup, itself
            written atomically; ``path`` never goes missing).
        make_folder: Create missing folders on the way (False: a missing folder is an error).

    Raises:
        NotRegularFile: ``path`` is a named pipe, a folder, a device...
        ReadOnlyFile: ``path`` is read-only.
        OSError: The folder cannot be written (the message names it).
    """
    p = check_writable(path)
    if make_folder:
        p.parent.mkdir(parents=True, exist_ok=True)
    mode = _file_mode(p)
    temps: list[Path] = []
    try:
        if backup and p.exists():
            bak = p.with_name(p.name + ".bak")
            temps.append(_write_temp(bak, _read_regular(p, None), mode))
            os.replace(temps[-1], bak)
            temps.pop()
        temps.append(_write_temp(p, text.encode("utf-8"), mode))
        os.replace(temps[-1], p)
        temps.pop()
        _sync_folder(p.parent)
    finally:
        for tmp in temps:
            tmp.unlink(missing_ok=True)


def _file_mode(p: Path) -> int:
    """The permissions ``p`` has, or those a new file gets under the current umask."""
    try:
        return p.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def temp_path(target: Path) -> Path:
    """A fresh temporary name beside ``target`` that :data:`TEMP_PATTERN` recognises."""
    return target.with_name(f".{target.name}.rolecall-{os.getpid()}-{secrets.token_hex(4)}.tmp")


def _write_temp(target: Path, data: bytes, mode: int) -> Path:
    """A synced temporary file beside ``target`` holding ``data``; returns its path."""
    for _ in range(100):
        tmp = temp_path(target)
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        break
    else:  # pragma: no cover - 100 collisions of 32 random bits
        raise FileExistsError(errno.EEXIST, "no free temporary name", str(target.parent))
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return tmp


def _sync_folder(folder: Path) -> None:
    """Makes a rename in ``folder`` durable (where the system allows opening folders)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _read_regular(path: Path, max_bytes: int | None) -> bytes:
    """The bytes of a regular file, opened without blocking (a named pipe never hangs)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotRegularFile(path, f"is {_kind(st.st_mode)}; only regular files are read")
        if max_bytes is not None and st.st_size > max_bytes:
            raise FileTooLarge(
                path, f"is {st.st_size:,} bytes; the limit is {max_bytes:,}", errno.EFBIG
            )
        chunks: list[bytes] = []
        total = 0
        while chunk := os.read(fd, 1 << 20):
            chunks.append(chunk)
            total += len(chunk)
            if max_bytes is not None and total > max_bytes:
                raise FileTooLarge(path, f"grew past the limit of {max_bytes:,} bytes", errno.EFBIG)
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_text_file(path: str | os.PathLike[str], *, max_bytes: int | None = None) -> str:
    """The UTF-8 text of the regular file ``path`` (at most ``max_bytes`` bytes).

    Raises:
        NotRegularFile: ``path`` is a named pipe, a folder, a device... (never blocks on it).
        FileTooLarge: The file has more than ``max_bytes`` bytes.
        FileRefused: The file is not UTF-8 text.
        OSError: It cannot be read (missing, no permission).
    """
    p = Path(path)
    data = _read_regular(p, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileRefused(p, f"is not UTF-8 text (byte {exc.start})", errno.EILSEQ) from None


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return False  # called before this process writes: a file with its pid is older
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's live process
    except OSError:
        return True  # cannot tell: keep the file
    return True


def clean_stale_temps(folder: str | os.PathLike[str]) -> list[Path]:
    """Removes the temporary files a killed rolecall left in ``folder``; returns them.

    Only regular files named like :data:`TEMP_PATTERN` whose process is gone are removed
    (another running board's files stay). Call it before this process writes in ``folder``.
    A folder that does not exist or cannot be listed has nothing to clean.
    """
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = TEMP_PATTERN.match(entry.name)
        if m is None or not entry.is_file(follow_symlinks=False):
            continue
        if _running(int(m.group("pid"))):
            continue
        try:
            os.unlink(entry.path)
        except OSError:
            continue
        removed.append(Path(entry.path))
    return sorted(removed)


__all__ = [
    "TEMP_PATTERN",
    "FileRefused",
    "FileTooLarge",
    "NotRegularFile",
    "ReadOnlyFile",
    "atomic_write",
    "check_writable",
    "clean_stale_temps",
    "read_text_file",
    "temp_path",
]
