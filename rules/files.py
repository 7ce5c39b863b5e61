"""Files rolecall writes and reads: atomically, regular files only, never a read-only one.

:func:`atomic_write` writes a temporary file beside the target, syncs it and renames it over
the target, so a reader (or a crash, or ``kill -9``) sees the old file or the new one, never
half of one. Its temporary files carry a recognisable name, ``.<name>.rolecall-<pid>-<random>.tmp``,
so that :func:`clean_stale_temps` can remove the ones a killed process left behind, and
nothing else.

Every file rolecall reads comes through here: :func:`read_text_file` and :func:`read_bytes_file`
(rules, scenarios, snapshots) and :func:`open_regular_file` (game logs, read as a stream) open
only regular files, never blocking on a named pipe, a device (``/dev/zero``) or a folder, and
refuse files above a size (:data:`MAX_TEXT_BYTES` by default for the text files).

:func:`create_new_file` is the one way to write into a folder someone else may have filled (the
board's test folder): a new plain file only, never through a symlink (a dangling one included),
whole or not at all.

Standard library only (no rolecall imports), so a test can load this module alone.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
from pathlib import Path
from typing import BinaryIO

MAX_TEXT_BYTES = 8 * 1024 * 1024
"""Largest rules file, scenario or snapshot read from disk (the shipped ones are under 40 kB)."""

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


def _open_regular(path: Path) -> int:
    """A descriptor on the regular file ``path``, opened without blocking, then blocking again.

    ``O_NONBLOCK`` makes opening a named pipe with no writer return at once (instead of waiting
    for one for ever); the file's type is then checked on the descriptor itself (no race with
    a swap of the name), and only a regular file is kept.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotRegularFile(path, f"is {_kind(st.st_mode)}; only regular files are read")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _read_regular(path: Path, max_bytes: int | None) -> bytes:
    """The bytes of a regular file, opened without blocking (a named pipe never hangs)."""
    fd = _open_regular(path)
    try:
        size = os.fstat(fd).st_size
        if max_bytes is not None and size > max_bytes:
            raise FileTooLarge(path, f"is {size:,} bytes; the limit is {max_bytes:,}", errno.EFBIG)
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


def read_bytes_file(
    path: str | os.PathLike[str], *, max_bytes: int | None = MAX_TEXT_BYTES
) -> bytes:
    """The bytes of the regular file ``path`` (at most ``max_bytes``; None: no limit).

    Raises:
        NotRegularFile: ``path`` is a named pipe, a folder, a device... (never blocks on it).
        FileTooLarge: The file has more than ``max_bytes`` bytes.
        OSError: It cannot be read (missing, no permission).
    """
    return _read_regular(Path(path), max_bytes)


def read_text_file(path: str | os.PathLike[str], *, max_bytes: int | None = MAX_TEXT_BYTES) -> str:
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


def open_regular_file(path: str | os.PathLike[str], *, buffering: int = -1) -> BinaryIO:
    """The regular file ``path`` opened for reading in binary (a stream, for large files).

    Raises:
        NotRegularFile: ``path`` is a named pipe, a folder, a device... (never blocks on it).
        OSError: It cannot be opened (missing, no permission).
    """
    fd = _open_regular(Path(path))
    try:
        return os.fdopen(fd, "rb", buffering=buffering)
    except BaseException:
        os.close(fd)
        raise


def read_failure(exc: OSError) -> str:
    """Why reading failed, in a few words: the refusal's reason, or the system's message."""
    if isinstance(exc, FileRefused):
        return exc.why
    return str(exc.strerror or exc)


def create_new_file(path: str | os.PathLike[str], text: str) -> Path:
    """Writes ``text`` as the new file ``path``: never over anything, never through a link.

    The folder is opened once (``O_DIRECTORY``) and everything happens relative to it: the text
    goes to a temporary file created there with ``O_CREAT | O_EXCL | O_NOFOLLOW``, is synced,
    and is then hard-linked to its name, which fails if anything at all has that name (a file,
    a folder, a symlink, a dangling one too): the file appears whole or not at all, and only
    inside the folder. Where a file system has no hard links, the name itself is created with
    ``O_EXCL | O_NOFOLLOW`` and written (still never through a link, nor over a file).

    Returns:
        The true path written: the folder's real path (symlinks resolved) and the name.

    Raises:
        FileExistsError: Something already has that name (the message names it).
        OSError: The folder cannot be opened or written.
    """
    p = Path(path)
    name = p.name
    if not name or name in (".", "..") or os.sep in name:
        raise FileRefused(p, "is not a plain file name")
    folder = p.parent
    dir_flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0)
    dfd = os.open(folder, dir_flags)
    true_path = Path(os.path.realpath(folder)) / name
    nofollow = getattr(os, "O_NOFOLLOW", 0)
    data = text.encode("utf-8")
    mode = _file_mode(true_path)
    try:
        if os.path.lexists(true_path):
            raise _exists(true_path)
        tmp_name = temp_path(p).name
        fd = os.open(tmp_name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | nofollow, 0o600, dir_fd=dfd)
        try:
            _write_all(fd, data)
            os.fchmod(fd, mode)
        finally:
            os.close(fd)
        try:
            os.link(tmp_name, name, src_dir_fd=dfd, dst_dir_fd=dfd, follow_symlinks=False)
        except FileExistsError:
            raise _exists(true_path) from None
        except OSError as exc:
            if exc.errno not in _NO_HARD_LINKS:
                raise
            _create_in_place(dfd, name, data, mode, true_path)
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp_name, dir_fd=dfd)
        with contextlib.suppress(OSError):
            os.fsync(dfd)
    finally:
        os.close(dfd)
    return true_path


_NO_HARD_LINKS = frozenset({errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EMLINK})
"""What ``link`` says on a file system without hard links (FAT, some network shares)."""


def _exists(path: Path) -> FileExistsError:
    what = "a symlink" if path.is_symlink() else "something"
    return FileExistsError(
        errno.EEXIST, f"{path} exists ({what} has that name): choose another name", str(path)
    )


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]
    os.fsync(fd)


def _create_in_place(dfd: int, name: str, data: bytes, mode: int, true_path: Path) -> None:
    """The fallback of :func:`create_new_file`: create the name exclusively and write it."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(name, flags, mode, dir_fd=dfd)
    except FileExistsError:
        raise _exists(true_path) from None
    try:
        _write_all(fd, data)
    except BaseException:
        os.close(fd)
        os.unlink(name, dir_fd=dfd)
        raise
    os.close(fd)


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
    "MAX_TEXT_BYTES",
    "TEMP_PATTERN",
    "FileRefused",
    "FileTooLarge",
    "NotRegularFile",
    "ReadOnlyFile",
    "atomic_write",
    "check_writable",
    "clean_stale_temps",
    "create_new_file",
    "open_regular_file",
    "read_bytes_file",
    "read_failure",
    "read_text_file",
    "temp_path",
]
