"""The rules the board runs and the file they come from and are saved to.

:class:`RulesFile` knows the running rules (playbook and text), the watched file (its path
and the mtime last seen), the file *Save* writes, and which files already have their
``.bak``. It parses, reads and writes; it never touches planners:
:class:`~rolecall.app.session.Session` swaps the planners' rules when :meth:`RulesFile.apply`
succeeds.
"""

from __future__ import annotations

from pathlib import Path

from ..rules import Playbook, atomic_write, parse_playbook

DEFAULT_SAVE = Path("playbook.yaml")
"""Where *Save* writes when the board runs the shipped playbook."""


def mtime(path: Path | None) -> float | None:
    """``path``'s modification time, None if it has none (missing, unreadable)."""
    if path is None:
        return None
    try:
        return path.stat().st_mtime
    except OSError:
        return None


class RulesFile:
    """The running rules and their file.

    Args:
        playbook: The rules running at start.
        path: The rules file they were loaded from (watched), None for the shipped playbook.
    """

    def __init__(self, playbook: Playbook, *, path: Path | None = None) -> None:
        self.playbook = playbook
        self.text = playbook.text
        self.path = path
        self.save_path: Path = path if path is not None else DEFAULT_SAVE
        self.mtime = mtime(path)
        self._backed_up: set[Path] = set()

    def parse(self, text: str, *, filename: str | None = None) -> Playbook:
        """Compiles ``text`` (``RuleError`` with file:line:col when it is broken)."""
        name = filename or (str(self.path) if self.path else "<editor>")
        return parse_playbook(text, filename=name)

    def apply(self, playbook: Playbook, text: str, *, filename: str | None = None) -> None:
        """Makes ``playbook`` (compiled from ``text``) the running rules.

        Rules from another file than the watched one (an upload) stop the watching: the old
        file must not silently replace them when it changes.
        """
        if filename is not None and filename != str(self.path):
            self.path = None
        self.playbook = playbook
        self.text = text

    def save(self, text: str, path: Path) -> None:
        """Writes ``text`` to ``path`` atomically and watches it from now on.

        The first save to a path keeps the file it replaces as ``<name>.bak`` (the original,
        which later saves keep). Text equal to the file writes nothing.

        Raises:
            OSError: The file cannot be written.
        """
        try:
            unchanged = path.read_text(encoding="utf-8") == text
        except OSError:
            unchanged = False
        if not unchanged:
            key = path.resolve()
            atomic_write(path, text, backup=key not in self._backed_up)
            self._backed_up.add(key)
        self.path = path
        self.mtime = mtime(path)

    def changed_on_disk(self) -> str | None:
        """The watched file's text if it changed on disk since it was last read.

        Returns:
            None if the file did not change (or holds the running rules), else its new text,
            which is not applied: the caller decides (the coach may have unsaved edits).

        Raises:
            OSError: The file changed but cannot be read.
        """
        path = self.path
        if path is None:
            return None
        m = mtime(path)
        if m is None or m == self.mtime:
            return None
        text = self.read(path)
        return None if text == self.text else text

    def read(self, path: Path) -> str:
        """The text of the rules file ``path``, remembered as seen (``OSError`` if unreadable)."""
        self.mtime = mtime(path)
        return path.read_text(encoding="utf-8")


__all__ = ["DEFAULT_SAVE", "RulesFile", "mtime"]
