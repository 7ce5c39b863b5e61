"""Errors that point at the place in a coach's file that caused them."""

from __future__ import annotations

import difflib
import os
from collections.abc import Collection
from dataclasses import dataclass

from .files import MAX_TEXT_BYTES, read_failure, read_text_file


@dataclass(frozen=True)
class Location:
    """A place in a source file; ``line`` and ``column`` are 1-based.

    Attributes:
        file: The file name as the coach knows it (a path, or ``<editor>``).
        line: 1-based line number.
        column: 1-based column number.
    """

    file: str
    line: int
    column: int

    def shifted(self, line_offset: int, column: int) -> Location:
        """Returns a location ``line_offset`` lines below this one, at ``column``.

        Used to map a position inside an expression string onto the YAML file: on the
        expression's first line the column is relative to this location's column.
        """
        if line_offset == 0:
            return Location(self.file, self.line, self.column + column - 1)
        return Location(self.file, self.line + line_offset, column)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class RuleError(Exception):
    """A problem in a rules or scenario file, at a known place where there is one.

    ``str(error)`` reads ``file:line:column: message`` so that editors can jump to it.
    """

    def __init__(self, message: str, location: Location | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.location = location

    def __str__(self) -> str:
        if self.location is None:
            return self.message
        return f"{self.location}: {self.message}"


class EvalError(RuleError):
    """A rule expression failed while running (division by zero, bad index, wrong type).

    Attributes:
        context: Where the analyzer was when it failed, e.g. ``situation 'kickoff', task 2``.
    """

    def __init__(
        self, message: str, location: Location | None = None, context: str | None = None
    ) -> None:
        super().__init__(message, location)
        self.context = context

    def with_context(self, context: str) -> EvalError:
        """Returns a copy of this error that says where in the playbook it happened."""
        return type(self)(self.message, self.location, context)

    def __str__(self) -> str:
        text = super().__str__()
        return f"{text} (in {self.context})" if self.context else text


def did_you_mean(name: str, known: Collection[object]) -> str:
    """`` (did you mean 'x'?)`` for the known name closest to ``name``, or an empty string."""
    close = difflib.get_close_matches(name, [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def hint(name: str, known: Collection[str], label: str = "known") -> str:
    """:func:`did_you_mean`, or the list of known names when there is no close one and few.

    Tuples keep their order in the list; other collections are sorted.
    """
    candidates = list(known) if isinstance(known, tuple) else sorted(known)
    close = did_you_mean(name, candidates)
    if close:
        return close
    if candidates and len(candidates) <= 12:
        return f" ({label}: {', '.join(candidates)})"
    return ""


def read_source(
    path: str | os.PathLike[str], what: str, *, max_bytes: int | None = MAX_TEXT_BYTES
) -> str:
    """The text of the file a loader reads (rules, scenario, snapshot), through the safe reader.

    A named pipe, a device, a folder, a file over ``max_bytes``, a missing or unreadable file
    and text that is not UTF-8 are refused in one line (:func:`~.files.read_text_file`).

    Args:
        path: The file.
        what: What it is, for the message (``rules file``, ``scenario``, ``snapshot``).
        max_bytes: The size limit.

    Raises:
        RuleError: ``cannot read <what>: <why>`` at the file's first line.
    """
    try:
        return read_text_file(path, max_bytes=max_bytes)
    except OSError as exc:
        raise RuleError(
            f"cannot read {what}: {read_failure(exc)}", Location(str(path), 1, 1)
        ) from None


@dataclass(frozen=True)
class PointSource:
    """Where in the playbook a task's point comes from: its ``at:`` and the definitions it uses.

    Built once per task line when the playbook loads; every task and violation of a frame
    carries a reference to it (no text is built per frame).

    Attributes:
        at: Where the task's ``at:`` expression is.
        definitions: The definitions ``at:`` reads, in file order: (name, where it is defined).
    """

    at: Location
    definitions: tuple[tuple[str, Location], ...] = ()

    def __str__(self) -> str:
        """``playbook.yaml:275:9`` and, when the point comes from definitions, where they are:
        ``playbook.yaml:275:9, from definition 'spot' (line 120)``."""
        if not self.definitions:
            return str(self.at)
        defs = ", ".join(f"{n!r} (line {loc.line})" for n, loc in self.definitions)
        word = "definition" if len(self.definitions) == 1 else "definitions"
        return f"{self.at}, from {word} {defs}"

    def describe(self) -> dict[str, object]:
        """JSON-ready data: ``{"file", "line", "column", "definitions": [{"name", "file",
        "line", "column"}]}``."""
        return {
            "file": self.at.file,
            "line": self.at.line,
            "column": self.at.column,
            "definitions": [
                {"name": n, "file": loc.file, "line": loc.line, "column": loc.column}
                for n, loc in self.definitions
            ],
        }
