"""Positions inside an expression, mapped to the line and column of the coach's file.

Python's parser reports 1-based lines and 0-based *byte* columns inside the expression text; a
coach needs 1-based *character* columns in the YAML file. :class:`SourceMap` does the
arithmetic once for every compiler that needs a location.
"""

from __future__ import annotations

import ast
import bisect
import re

from ..errors import Location

__all__ = ["LINE_BREAK", "SourceMap"]

LINE_BREAK = re.compile(r"\r\n|\r|\n")


class SourceMap:
    """Maps positions in ``text`` (an expression starting at ``location``) to the file.

    Args:
        text: The expression as compiled.
        location: Where ``text`` starts in the file.
    """

    def __init__(self, text: str, location: Location) -> None:
        self.text = text
        self.location = location
        self.lines = LINE_BREAK.split(text)
        self.starts = [0]
        for m in LINE_BREAK.finditer(text):
            self.starts.append(m.end())

    def char_col(self, lineno: int, byte_col: int) -> int:
        """The 0-based character column of a 0-based byte column on expression line ``lineno``."""
        line = self.lines[lineno - 1] if 0 < lineno <= len(self.lines) else ""
        if line.isascii():
            return byte_col
        return len(line.encode("utf-8")[:byte_col].decode("utf-8", "ignore"))

    def at(self, lineno: int, col0: int) -> Location:
        """Location of 0-based character column ``col0`` on 1-based expression line ``lineno``."""
        return self.location.shifted(lineno - 1, col0 + 1)

    def file_line(self, lineno: int) -> int:
        """The file's line number of 1-based expression line ``lineno``."""
        return self.location.line + lineno - 1

    def loc(self, node: ast.AST) -> Location:
        """Where ``node`` starts."""
        lineno: int = getattr(node, "lineno", 1)
        return self.at(lineno, self.char_col(lineno, getattr(node, "col_offset", 0)))

    def offset(self, lineno: int, byte_col: int) -> int:
        """The character offset in ``text`` of a parser position."""
        return self.starts[lineno - 1] + self.char_col(lineno, byte_col)

    def at_offset(self, offset: int) -> Location:
        """Location of the character at ``offset`` in ``text``."""
        i = bisect.bisect_right(self.starts, offset) - 1
        return self.at(i + 1, offset - self.starts[i])

    def end_loc(self, node: ast.AST, back: int) -> Location:
        """Location ``back`` characters before the end of ``node``."""
        end = self.offset(node.end_lineno or 1, node.end_col_offset or 0)  # type: ignore[attr-defined]
        return self.at_offset(max(end - back, 0))

    def op_loc(self, left: ast.AST, right: ast.AST, symbol: str) -> Location:
        """Location of the operator token ``symbol`` between two operands."""
        start = self.offset(left.end_lineno or 1, left.end_col_offset or 0)  # type: ignore[attr-defined]
        stop = self.offset(right.lineno, right.col_offset)  # type: ignore[attr-defined]
        pattern = r"not\s+in" if symbol == "not in" else re.escape(symbol)
        m = re.compile(pattern).search(self.text, start, stop)
        return self.at_offset(m.start()) if m else self.loc(left)
