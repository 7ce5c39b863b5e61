"""Where the board may write: the rules file and the test folder its command line named.

Nothing a page sends is ever used as a path. A page may name a test file, and only a plain
file name is taken (:func:`safe_file_name`): a separator, ``..``, a drive, an absolute path,
a hidden name or another suffix than ``.yaml`` is refused with a message that says why.

Every file written into the test folder (*Save as test*, the match panel's *Cut*) is a new
plain file (:meth:`Places.save_test`, through :func:`~rolecall.rules.files.create_new_file`):
never over a file, never through a symlink (a dangling one planted in a cloned folder too),
whole or not at all; an auto-chosen name skips every name already taken.
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath, PureWindowsPath

from ...rules.files import clean_stale_temps, create_new_file

DEFAULT_RULES_FILE = Path("playbook.yaml")
"""Where *Save* writes when the board runs the shipped playbook (in the folder it started in)."""
DEFAULT_TESTS = Path("scenarios")
"""The test folder when the command line names none."""
MAX_NAME = 120
"""Longest test file name accepted."""
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


class NameRefused(ValueError):
    """A file name a page gave that is not a plain ``.yaml`` name; ``str`` says why."""


def safe_file_name(name: str, *, suffix: str = ".yaml") -> str:
    """``name`` if it is a plain file name (``suffix`` added when it has none).

    Raises:
        NameRefused: ``name`` has a path separator, ``..``, a drive or is absolute, is hidden,
            has control characters, is too long, or ends in another suffix.
    """
    n = name.strip()
    if not n:
        raise NameRefused("the name is empty")
    if "/" in n or "\\" in n or (os.altsep and os.altsep in n):
        raise NameRefused(f"{name!r} is a path: give a file name only, without / or \\")
    if ".." in n:
        raise NameRefused(f"{name!r} contains '..': give a plain file name")
    if PureWindowsPath(n).drive or ":" in n:
        raise NameRefused(f"{name!r} contains ':' (a drive on Windows): give a plain file name")
    if PurePosixPath(n).is_absolute() or PureWindowsPath(n).is_absolute():
        raise NameRefused(f"{name!r} is an absolute path: give a file name only")
    if _CONTROL.search(n):
        raise NameRefused(f"{name!r} contains control characters")
    if n.startswith("."):
        raise NameRefused(f"{name!r} is a hidden name: start it with a letter or digit")
    if len(n) > MAX_NAME:
        raise NameRefused(f"the name is longer than {MAX_NAME} characters")
    ext = PurePosixPath(n).suffix.lower()
    if ext in ("", ".") or not re.fullmatch(r"\.[a-z0-9]{1,8}", ext):
        n = n.rstrip(".") + suffix
    elif ext not in (suffix, ".yml"):
        raise NameRefused(f"{name!r} ends in {ext}: a test is a {suffix} file")
    return n


@dataclass(frozen=True)
class Places:
    """The two places the board writes (absolute paths, fixed at start).

    Attributes:
        rules_file: The rules file: ``--rules``, or ``./playbook.yaml`` for the shipped one.
        tests: The test folder: ``--tests``, or ``./scenarios``.
    """

    rules_file: Path
    tests: Path

    @staticmethod
    def of(rules: Path | None, tests: Path | None) -> Places:
        """The places for a command line's ``--rules`` and ``--tests`` (made absolute now)."""
        return Places(
            rules_file=(rules if rules is not None else DEFAULT_RULES_FILE).absolute(),
            tests=(tests if tests is not None else DEFAULT_TESTS).absolute(),
        )

    def test_file(self, name: str) -> Path:
        """The test file called ``name`` in the test folder (``NameRefused`` for a non-name)."""
        return self.tests / safe_file_name(name)

    def make_test_folder(self) -> Path:
        """Creates the test folder if it is missing (never its parents) and returns it.

        Raises:
            OSError: Its parent folder does not exist or cannot be written (says which).
        """
        if not self.tests.parent.is_dir():
            raise FileNotFoundError(
                f"the test folder's parent {self.tests.parent} does not exist "
                "(rolecall serve --tests names the test folder)"
            )
        self.tests.mkdir(exist_ok=True)
        return self.tests

    def save_test(self, text: str, name: str = "", *, names: Iterable[str] = ()) -> Path:
        """Writes ``text`` as a new test file in the test folder; returns its true path.

        Args:
            text: The file's text.
            name: A plain file name the coach gave (:func:`safe_file_name`); empty: the first
                free one of ``names``.
            names: Names to try in turn when ``name`` is empty (see :func:`numbered`). A name
                anything has already (a file, a folder, a symlink, a dangling one) is skipped.

        Raises:
            NameRefused: ``name`` is not a plain ``.yaml`` file name.
            FileExistsError: Something has the name given (or every candidate is taken).
            OSError: The test folder cannot be made or written.
        """
        if name.strip():
            path = self.test_file(name)
            self.make_test_folder()
            return create_new_file(path, text)
        folder = self.make_test_folder()
        for candidate in itertools.islice(names, MAX_CANDIDATES):
            try:
                return create_new_file(folder / safe_file_name(candidate), text)
            except FileExistsError:
                continue
        raise FileExistsError(f"no free test file name in {folder}")

    def clean(self) -> list[Path]:
        """Removes the temporary files a killed board left where it writes; returns them."""
        folders = {self.rules_file.parent, self.rules_file.resolve().parent, self.tests}
        return [p for folder in sorted(folders) for p in clean_stale_temps(folder)]


MAX_CANDIDATES = 10_000
"""How many auto-chosen names :meth:`Places.save_test` tries before it gives up."""


def numbered(stem: str, *, first: int = 1, bare: bool = False) -> Iterator[str]:
    """``<stem>_<first>.yaml``, ``<stem>_<first + 1>.yaml``, ... (``bare``: ``<stem>.yaml``
    first): the names :meth:`Places.save_test` tries."""
    if bare:
        yield f"{stem}.yaml"
    for n in itertools.count(first):
        yield f"{stem}_{n}.yaml"


def scenario_stem(situation: str | None) -> str:
    """``test_<situation>``, the stem of an exported test's name (``test_world`` without one)."""
    return "test_" + "".join(c if c.isalnum() or c == "_" else "_" for c in (situation or "world"))


__all__ = [
    "DEFAULT_RULES_FILE",
    "DEFAULT_TESTS",
    "MAX_CANDIDATES",
    "NameRefused",
    "Places",
    "numbered",
    "safe_file_name",
    "scenario_stem",
]
