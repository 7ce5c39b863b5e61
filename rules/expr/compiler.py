"""The expression compiler's core: a whitelisted Python syntax tree in, nested closures out.

A :class:`Compiler` dispatches each node to its handler (a :data:`Handler`, given when it is
made: :mod:`rules.expr.compile_values` for constants, names, attributes, items and lists,
:mod:`rules.expr.compile_operators` for operators and conditions, :mod:`rules.expr.calls` for
calls);
any other node is refused with a message saying what to write instead. Sub-trees whose parts
are all constants are folded at compile time. Locations come from
:class:`rules.expr.sourcemap.SourceMap`.
"""

from __future__ import annotations

import ast
from collections.abc import Callable, Mapping
from typing import Any

from ..errors import EvalError, Location, RuleError
from ..geometry import Vec
from ..world import EXPOSED_TYPES
from .budget import Budget
from .calls import Fn
from .library import (
    FunctionError,
    show,
    type_name,
)
from .scopes import BudgetScope
from .sourcemap import SourceMap
from .vocabulary import Vocabulary

__all__ = [
    "ATTRS",
    "CONSTANT_NAMES",
    "MAX_DEPTH",
    "Compiled",
    "Compiler",
    "Handler",
    "attr_message",
    "constant",
]

MAX_DEPTH = 100
"""Deepest allowed nesting of the syntax tree."""

ATTRS: dict[type, frozenset[str]] = {t: t.EXPR_ATTRS for t in EXPOSED_TYPES}  # type: ignore[attr-defined]
"""The attributes expressions may read, per world type (plus ``x``/``y`` on Vec)."""
CONSTANT_NAMES: dict[str, Any] = {"true": True, "false": False, "none": None}

_NO_COMPREHENSIONS = "comprehensions are not allowed; use map(xs, to=...) or filter(xs, where=...)"
DISALLOWED: dict[type, str] = {
    ast.Lambda: "lambda is not allowed; use by=, where= or to= with 'it' instead",
    ast.ListComp: _NO_COMPREHENSIONS,
    ast.SetComp: _NO_COMPREHENSIONS,
    ast.DictComp: _NO_COMPREHENSIONS,
    ast.GeneratorExp: _NO_COMPREHENSIONS,
    ast.NamedExpr: "':=' is not allowed; put the value in a named definition instead",
    ast.Starred: "'*' unpacking is not allowed",
    ast.JoinedStr: "f-strings are not allowed",
    ast.Dict: "dictionaries ({...}) are not allowed; use a list [...]",
    ast.Set: "sets ({...}) are not allowed; use a list [...]",
    ast.Await: "'await' is not allowed",
    ast.Yield: "'yield' is not allowed",
    ast.YieldFrom: "'yield' is not allowed",
}
"""Syntax the language refuses, with what to write instead."""


class Compiled:
    """A compiled node: its closure, its value when it is a compile-time constant, and the
    strings it can give when they are known (a :class:`Vocabulary`).

    ``name`` is the name a plain name lookup reads and ``path`` the name and attribute steps
    of a chain such as ``ball.pos.x`` (None for any other node), so that the nodes around them
    can read the scope themselves instead of calling one closure per node.
    """

    __slots__ = ("const", "fn", "name", "path", "value", "vocab")

    def __init__(
        self,
        fn: Fn,
        const: bool = False,
        value: Any = None,
        vocab: Vocabulary | None = None,
        name: str | None = None,
    ) -> None:
        self.fn = fn
        self.const = const
        self.value = value
        self.vocab = vocab
        self.name = name
        self.path: tuple[str, Location, tuple[Any, ...]] | None = None


Handler = Callable[["Compiler", Any, int, bool], Compiled]
"""Compiles one kind of node: (compiler, node, depth, whether ``it`` is bound) -> Compiled."""


def constant(value: Any) -> Compiled:
    """A compiled constant (its closure's ``constant`` attribute says so)."""

    def const(scope: Mapping[str, Any]) -> Any:
        return value

    const.constant = True  # type: ignore[attr-defined]
    return Compiled(const, True, value)


def attr_message(obj: Any, attr: str) -> str:
    """Why ``obj`` has no attribute ``attr``, listing those it has."""
    t = type(obj)
    if t is Vec:
        return f"Vec has no attribute '{attr}' (has: x, y)"
    allowed = ATTRS.get(t)
    if allowed is not None:
        return f"{t.__name__} has no attribute '{attr}' (has: {', '.join(sorted(allowed))})"
    return f"{type_name(obj)} has no attribute '{attr}' ({show(obj)} has no attributes)"


class Compiler:
    """Compiles one expression's syntax tree.

    Args:
        source: Positions of the expression's text in the file.
        names: Names the expression may read.
        handlers: Node type -> the function that compiles it; other nodes are refused.
        fold_budget: What constant folding may spend (shared by a file's expressions, so
            loading is bounded too); past it, constants are computed at run time instead.
        vocabularies: Name -> the strings its value can take (``referee``, a decision), so
            that comparing it with an unknown string literal is a load error.

    Attributes:
        free: The names the compiled expression reads (filled in while compiling).
        size: Nodes compiled that run at run time (folded constants cost nothing): the steps
            one evaluation costs.
    """

    def __init__(
        self,
        source: SourceMap,
        names: frozenset[str],
        handlers: Mapping[type, Handler],
        fold_budget: Budget | None = None,
        vocabularies: Mapping[str, Vocabulary] | None = None,
    ) -> None:
        self.source = source
        self.names = names
        self.handlers = handlers
        self.vocabularies = vocabularies or {}
        self.free: set[str] = set()
        self.size = 0
        self._fold_scope = BudgetScope({}, fold_budget or Budget())

    def loc(self, node: ast.AST) -> Location:
        return self.source.loc(node)

    def error(self, message: str, where: ast.AST | Location) -> RuleError:
        return RuleError(message, where if isinstance(where, Location) else self.loc(where))

    def compile(self, node: ast.AST, depth: int, bound: bool) -> Compiled:
        """Compiles ``node``; ``bound`` tells whether ``it`` is defined here."""
        if depth > MAX_DEPTH:
            raise self.error(
                f"the expression nests too deeply (more than {MAX_DEPTH} levels)", node
            )
        handler = self.handlers.get(type(node))
        if handler is None:
            message = DISALLOWED.get(type(node), f"{type(node).__name__} is not allowed here")
            raise self.error(message, node)
        result = handler(self, node, depth + 1, bound)
        if not result.const:
            self.size += 1
        return result

    def fold(self, fn: Fn, parts: list[Compiled]) -> Compiled:
        """Folds ``fn`` to a constant when all its parts are constants and it evaluates cleanly."""
        if all(p.const for p in parts):
            try:
                return constant(fn(self._fold_scope))
            except (EvalError, FunctionError):
                pass
        return Compiled(fn)
