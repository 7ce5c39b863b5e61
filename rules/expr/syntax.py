"""Syntax errors in a rule expression, said the way a coach can act on them.

Python's parser speaks of itself (``invalid syntax``, ``unterminated string literal (detected
at line 1)``): its line numbers count from the start of the expression, not of the file, and
``=`` where ``==`` was meant is just "invalid syntax". :func:`syntax_error` turns its
SyntaxError into a :class:`RuleError` at the right file line and column, with the fix.
"""

from __future__ import annotations

import io
import re
import tokenize

from ..errors import RuleError
from .sourcemap import SourceMap

__all__ = ["STATEMENT", "syntax_error"]

STATEMENT = re.compile(
    r"\s*(import|from|def|class|return|del|global|nonlocal|assert|raise|try|while|for|with|pass|"
    r"break|continue)\b"
)
"""An expression that starts like a Python statement."""

_DETECTED = re.compile(r"\s*\(detected at line \d+\)")
_ON_LINE = re.compile(r"\bon line (\d+)")
_EQUALS_FIXES = {">": "'>='", "<": "'<='", "!": "'!='"}


def syntax_error(e: SyntaxError, source: SourceMap) -> RuleError:
    """The located RuleError for the SyntaxError ``e`` raised while parsing ``source.text``."""
    lineno = e.lineno or 1
    col = max((e.offset or 1) - 1, 0)
    equals = _misplaced_equals(source.text)
    if equals is not None:
        (eq_line, eq_col), message = equals
        return RuleError(f"syntax error: {message}", source.at(eq_line, eq_col))
    msg = (e.msg or "invalid syntax").replace(" or ':='", "")
    # Line numbers inside the message count from the expression's start: the file's instead.
    msg = _DETECTED.sub("", msg)
    msg = _ON_LINE.sub(lambda m: f"on line {source.file_line(int(m.group(1)))}", msg)
    if msg.startswith("unterminated string literal"):
        msg = "this quote is never closed (strings end with the same quote they start with)"
    elif msg.startswith("unterminated triple-quoted string"):
        msg = "this triple quote is never closed"
    elif msg.endswith("was never closed"):
        msg = f"{msg}: add the closing bracket"
    return RuleError(f"syntax error: {msg}", source.at(lineno, col))


def _misplaced_equals(text: str) -> tuple[tuple[int, int], str] | None:
    """Where a single ``=`` stands that is not a keyword argument's, and what was meant.

    ``referee = 'stop'`` meant ``==``; ``a => b`` meant ``>=``. Returns the (1-based line,
    0-based column) of the ``=`` and the message, or None (also when the text cannot even be
    split into tokens: the parser's own message is better then).
    """
    try:
        tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
    except (tokenize.TokenError, SyntaxError, IndentationError):
        return None
    brackets: list[bool] = []  # for each open bracket: is it a call's "("?
    previous: tokenize.TokenInfo | None = None
    before_previous: tokenize.TokenInfo | None = None
    for i, tok in enumerate(tokens):
        if tok.type == tokenize.OP:
            if tok.string in "([{":
                call = tok.string == "(" and previous is not None and previous.type == tokenize.NAME
                brackets.append(call)
            elif tok.string in ")]}" and brackets:
                brackets.pop()
            elif tok.string == "=":
                keyword = (
                    bool(brackets)
                    and brackets[-1]
                    and previous is not None
                    and previous.type == tokenize.NAME
                    and before_previous is not None
                    and before_previous.string in ("(", ",")
                )
                if not keyword:
                    nxt = tokens[i + 1] if i + 1 < len(tokens) else None
                    if nxt is not None and nxt.string in _EQUALS_FIXES and nxt.start == tok.end:
                        fix = _EQUALS_FIXES[nxt.string]
                        return tok.start, f"'={nxt.string}' is not an operator; did you mean {fix}?"
                    return tok.start, (
                        "'=' cannot be used in an expression; did you mean '==' (is equal to)?"
                    )
        if tok.type not in (tokenize.NL, tokenize.NEWLINE, tokenize.COMMENT):
            before_previous, previous = previous, tok
    return None
