"""What the panel keeps in view: the failing line of the rules with its neighbours, and the
last result of *Save as test* or a cut (text only, no viser: tests check it headlessly).

viser's multi-line text input (a plain textarea in viser 1.1) has no line numbers and cannot
be scrolled from the server, so the line an error names is shown under the editor instead.
"""

from __future__ import annotations

from ...rules import RuleError

CONTEXT_LINES = 2
"""Lines shown before and after the failing one."""


def error_excerpt(text: str, err: RuleError, *, context: int = CONTEXT_LINES) -> str:
    """The failing line of ``text`` (the editor's rules) with ``context`` lines either side,
    numbered, the failing one marked ``>`` and its column with ``^``, as markdown; empty when
    the error names no line of ``text``."""
    loc = err.location
    lines = text.splitlines()
    if loc is None or not 1 <= loc.line <= len(lines):
        return ""
    first, last = max(1, loc.line - context), min(len(lines), loc.line + context)
    width = len(str(last))
    rows = []
    for n in range(first, last + 1):
        mark = ">" if n == loc.line else " "
        rows.append(f"{mark}{n:>{width}} | {lines[n - 1]}".rstrip())
        if n == loc.line:
            rows.append(f" {'':>{width}} | {' ' * max(loc.column - 1, 0)}^")
    body = "\n".join(rows).replace("```", "`\u200b``")  # a fence in the text cannot end ours
    return f"**Line {loc.line}, column {loc.column}:**\n\n```text\n{body}\n```"


def last_result(title: str, lines: list[str]) -> str:
    """The last *Save as test* or cut, kept in the panel until the next: its title and what
    the notice said (the file, the ``rolecall check`` command, what hysteresis held)."""
    return f"**Last: {title}**  \n" + "  \n".join(lines)


__all__ = ["CONTEXT_LINES", "error_excerpt", "last_result"]
