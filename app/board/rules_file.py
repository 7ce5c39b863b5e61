"""The rules the board runs, and the one file it reads them from and saves them to.

:class:`RulesFile` knows the running rules (playbook, text, where they came from), the rules
file (its path, fixed at start; the mtime last seen; the text it held when last read or
written; whether its ``.bak`` was made), and whether the running rules are saved. It parses,
reads and writes; it never touches planners: :class:`~rolecall.app.board.session.Session` swaps
the planners' rules after :meth:`RulesFile.apply`.

Faults are never silent: a read-only file, a named pipe or a full disk make :meth:`save`
raise with the reason, the rules that were applied keep running, and :meth:`status` says
that they are not the ones in the file.
"""

from __future__ import annotations

from pathlib import Path

from ...rules import Playbook, atomic_write, default_playbook_text, parse_playbook, read_text_file
from ...rules.files import check_writable

MAX_RULES_BYTES = 1024 * 1024
"""Largest rules file or upload the board reads (1 MB; playbooks are a few KB)."""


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
        path: The rules file (absolute): the one *Save* writes and the board follows.
        from_file: Whether ``playbook`` was loaded from ``path`` (``--rules``); False for the
            shipped playbook, whose file is followed only once the board has saved it.

    Attributes:
        playbook: The running rules.
        text: Their text.
        source: Where they came from: the file's name, ``"the shipped playbook"``,
            ``"the editor"`` or an upload's name.
        path: The rules file.
        watched: Whether changes of the file on disk are followed.
        saved_text: What the file held when the board last read or wrote it (None: never).
        save_error: Why the last save failed (None after a good one).
        origin: How the command line chose the rules: ``"--rules"``, ``"named by X's rules:
            key"`` (``serve --scenario X``), or ``"shipped"``.
    """

    def __init__(self, playbook: Playbook, *, path: Path, from_file: bool) -> None:
        self.playbook = playbook
        self.text = playbook.text
        self.path = path
        self.watched = from_file
        self.saved_text: str | None = playbook.text if from_file else None
        self.source = path.name if from_file else "the shipped playbook"
        self.mtime = mtime(path) if from_file else None
        self.save_error: str | None = None
        self.origin = "--rules" if from_file else "shipped"
        self._backed_up = False

    def describe(self) -> str:
        """Which rules run and where *Save* writes them, for the start-up line."""
        if not self.watched and self.saved_text is None:
            return f"the shipped playbook (Save writes {self.path})"
        if self.saved:
            return f"{self.path} ({self.origin}; Save writes it)"
        return f"{self.source}, not saved (Save writes {self.path})"

    @property
    def saved(self) -> bool:
        """Whether the running rules are the file's (or the shipped ones, unchanged)."""
        if self.saved_text is None:
            return self.text == default_playbook_text()
        return self.text == self.saved_text

    def parse(self, text: str, *, filename: str | None = None) -> Playbook:
        """Compiles ``text`` (``RuleError`` with file:line:col when it is broken)."""
        return parse_playbook(text, filename=filename or str(self.path))

    def apply(self, playbook: Playbook, text: str, *, source: str = "the editor") -> None:
        """Makes ``playbook`` (compiled from ``text``) the running rules."""
        self.playbook = playbook
        self.text = text
        self.source = source

    def check_save(self) -> None:
        """Raises the reason the rules file cannot be written, if there is one (``OSError``)."""
        check_writable(self.path)
        if not self.path.parent.is_dir():
            raise FileNotFoundError(f"the rules file's folder {self.path.parent} does not exist")

    def save(self, text: str) -> bool:
        """Writes ``text`` to the rules file atomically and follows the file from now on.

        The board's first save keeps the file it replaces as ``<name>.bak`` (the original,
        which later saves keep). Text equal to the file writes nothing.

        Returns:
            Whether the file was written (False: it already held ``text``).

        Raises:
            OSError: The file cannot be written: read-only, not a regular file (a named pipe
                is never opened), its folder missing or full. ``save_error`` keeps the reason.
        """
        try:
            self.check_save()
            try:
                unchanged = read_text_file(self.path, max_bytes=MAX_RULES_BYTES) == text
            except FileNotFoundError:
                unchanged = False
            except OSError:
                unchanged = False  # unreadable or too large: it is replaced
            if not unchanged:
                atomic_write(self.path, text, backup=not self._backed_up, make_folder=False)
                self._backed_up = True
        except OSError as exc:
            self.save_error = str(exc)
            raise
        self.save_error = None
        self.saved_text = text
        self.watched = True
        self.mtime = mtime(self.path)
        if text == self.text:
            self.source = self.path.name
        return not unchanged

    def changed_on_disk(self) -> str | None:
        """The rules file's text if it changed on disk since the board last read it.

        Returns:
            None if the file is not followed, did not change, or holds what the board last
            read or wrote; else its new text, which is not applied: the caller decides (the
            coach may have unsaved edits, see :attr:`saved`).

        Raises:
            OSError: The file changed but cannot be read (the message says why).
        """
        if not self.watched:
            return None
        m = mtime(self.path)
        if m is None or m == self.mtime:
            return None
        self.mtime = m
        text = read_text_file(self.path, max_bytes=MAX_RULES_BYTES)
        return None if text == self.saved_text else text

    def read(self) -> str:
        """The rules file's text, remembered as seen (``OSError`` if it cannot be read)."""
        self.mtime = mtime(self.path)
        return read_text_file(self.path, max_bytes=MAX_RULES_BYTES)

    def loaded(self, playbook: Playbook, text: str) -> None:
        """``text``, read from the rules file, runs now (a reload)."""
        self.apply(playbook, text, source=self.path.name)
        self.saved_text = text
        self.watched = True


def check_hint(rules: RulesFile, test: Path, *, names_rules: bool = False) -> str:
    """How to run ``test`` with ``rolecall check`` against the rules that run now.

    ``names_rules``: the test names its rules file (``rules:``), so no ``--rules`` is needed.
    The shipped playbook, unchanged, needs no ``--rules`` either (its Save path may not exist);
    rules not saved must be saved first.
    """
    if not rules.saved:
        return (
            "the rules that run are not saved: save them first, "
            f"then run: rolecall check --rules {rules.path} {test}"
        )
    if names_rules or rules.saved_text is None:
        return f"run: rolecall check {test}"
    return f"run: rolecall check --rules {rules.path} {test}"


__all__ = ["MAX_RULES_BYTES", "RulesFile", "check_hint", "mtime"]
