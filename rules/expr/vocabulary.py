"""The known words a rule compares strings against, checked when the rules load.

``referee in ['direct_free_them', 'indirect_freekick_them']`` used to load and silently never
match. A :class:`Vocabulary` is the set of strings a value can take (the referee commands, a
decision's options, the team colours, what ``side()`` gives); the compiler checks every string
literal compared with such a value (``==``, ``!=``, ``in``, ``not in``) or passed to a
parameter with choices, and refuses an unknown one with a suggestion.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass

from ..errors import Location, RuleError, did_you_mean
from ..world import FIELD_PRESETS, REFEREE_COMMANDS, TEAM_COLORS

__all__ = ["ATTRIBUTE_WORDS", "REFEREE", "Vocabulary", "string_literals"]


@dataclass(frozen=True)
class Vocabulary:
    """The strings a value can take.

    Attributes:
        what: What a member is, for the message: ``a referee command``.
        values: The members, in the order to list them.
    """

    what: str
    values: tuple[str, ...]

    def check(self, word: str, loc: Location) -> None:
        """Raises a located RuleError, with a suggestion, if ``word`` is not a member."""
        if word in self.values:
            return
        raise RuleError(
            f"{word!r} is not {self.what}{did_you_mean(word, self.values)}; expected one of: "
            + ", ".join(self.values),
            loc,
        )


REFEREE = Vocabulary("a referee command", REFEREE_COMMANDS)
"""What ``referee`` can be."""

ATTRIBUTE_WORDS: dict[str, Vocabulary] = {
    "color": Vocabulary("a team colour", TEAM_COLORS),
    "name": Vocabulary("a field name", (*FIELD_PRESETS, "custom")),
}
"""The attributes of world objects that hold one of a few strings (``us.color``)."""


def string_literals(node: ast.AST) -> Iterator[tuple[str, ast.AST]]:
    """The string constants ``node`` is made of (itself, or the items of a list literal),
    each with its node."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        yield node.value, node
    elif isinstance(node, ast.List | ast.Tuple):
        for e in node.elts:
            yield from string_literals(e)
