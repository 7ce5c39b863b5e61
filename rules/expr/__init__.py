"""A small, safe expression language for the coach's YAML rules.

Expressions are a subset of Python's expression syntax. :func:`compile_expr` uses
:func:`ast.parse` purely as a parser, checks every node against a whitelist and compiles the tree
into nested closures (:mod:`rules.expr.compiler`); nothing is ever passed to ``eval``/``exec``, and
an
expression can reach only the values in its scope, the attributes whitelisted by ``EXPR_ATTRS``
on the world types (plus ``x``/``y`` on :class:`Vec`) and the functions in
:data:`rules.expr.library.FUNCTIONS`.

Values: numbers (bool is a separate type), strings, ``true``/``false``/``none``, :class:`Vec`,
lists and world objects. ``(a, b)`` with two numbers is a Vec. Work is bounded: lists and
strings at most 10,000 items, text at most 5,000 characters, nesting at most 100 levels, ``**``
exponents at most 64, and every evaluation spends from its frame's
:class:`rules.expr.budget.Budget`.

The modules behind it: :mod:`rules.expr.compiler` (the core: dispatch and constant folding) and
its node handlers :mod:`rules.expr.compile_values`, :mod:`rules.expr.compile_operators` and
:mod:`rules.expr.compile_calls`; :mod:`rules.expr.operators` and :mod:`rules.expr.calls` (what the
closures
run), :mod:`rules.expr.sourcemap` (positions), :mod:`rules.expr.syntax` (syntax errors in a coach's
words), :mod:`rules.expr.vocabulary` (known words), :mod:`rules.expr.scopes` and
:mod:`rules.expr.budget`.
"""

from __future__ import annotations

import ast
import warnings
from collections.abc import Collection, Mapping, Sequence
from typing import Any

from ..errors import EvalError, Location, RuleError
from .budget import ITEM_STEPS, WORK_LIMIT, Budget
from .compile_calls import HANDLERS as CALL_NODES
from .compile_operators import HANDLERS as OPERATOR_NODES
from .compile_values import HANDLERS as VALUE_NODES
from .compiler import MAX_DEPTH, Compiled, Compiler, Handler
from .library import FunctionError, type_name
from .scopes import BudgetScope, ItScope, bind_it, frame_budget
from .sourcemap import SourceMap
from .syntax import STATEMENT, syntax_error
from .vocabulary import Vocabulary

__all__ = [
    "MAX_DEPTH",
    "MAX_TEXT",
    "WORK_LIMIT",
    "Expr",
    "bind_it",
    "compile_expr",
    "frame_budget",
    "is_constant",
]

MAX_TEXT = 5000
"""Longest expression text, in characters."""
HANDLERS: dict[type, Handler] = {**VALUE_NODES, **OPERATOR_NODES, **CALL_NODES}
"""Every node type the language allows, and the function that compiles it."""


class Expr:
    """A compiled rule expression; call it with a scope to evaluate it.

    Attributes:
        text: The expression as written.
        location: Where the text starts in the rules file.
        names: Free names the expression reads from its scope (not function names, not an ``it``
            bound by a special form; ``field`` when a field function is used and ``field`` was
            among the allowed names).
        constant: True when the value was computed at compile time (no names referenced).
        value: That value when ``constant``, else None.
        fn: The compiled closure (see :meth:`located`).
        size: The steps of work one evaluation costs (its nodes that run), before lists,
            strings, sorts and special-form items, which are charged as they happen.
        vocab: The strings its value can take, when they are known (e.g. ``referee``).
    """

    __slots__ = ("_fn", "constant", "fn", "location", "names", "size", "text", "value", "vocab")

    def __init__(
        self,
        text: str,
        location: Location,
        names: frozenset[str],
        compiled: Compiled,
        size: int = 1,
    ) -> None:
        self.text = text
        self.location = location
        self.names = names
        self._fn = compiled.fn
        self.fn = compiled.fn
        """The compiled closure itself, for callers whose scope carries a budget and that
        turn its exceptions into located errors with :meth:`located` (as :meth:`__call__`
        does): one call less per evaluation."""
        self.constant = compiled.const
        self.value = compiled.value if compiled.const else None
        self.size = max(size, 1)
        self.vocab = compiled.vocab

    def __call__(self, scope: Mapping[str, Any]) -> Any:
        """Evaluates the expression; ``scope[name]`` is read for each name used.

        The work inside (lists and strings built, sorts, special-form items) is charged to
        the budget ``scope`` carries (``scope.budget``, e.g. the analyzer's frame); a scope
        without one gets a fresh budget for this call. The evaluation itself costs ``size``
        steps, which the caller pays: the analyzer pays each expression once a frame up front
        and again for each item it evaluates it on (:meth:`each` pays for its items).

        Raises:
            EvalError: On any failure, located at the failing node; a
                :class:`rules.expr.budget.WorkLimitError` when the budget runs out.
        """
        if not hasattr(scope, "budget"):  # a plain mapping: this call gets a budget of its own
            scope = BudgetScope(scope, Budget())
        try:
            return self._fn(scope)
        except EvalError:
            raise
        except Exception as e:
            raise self._located(e) from None

    def each(self, scope: Mapping[str, Any], items: Sequence[Any]) -> list[Any]:
        """The expression's value for every item, with ``it`` bound to the item.

        Pays for all the items at once (:data:`rules.expr.budget.ITEM_STEPS` and the size of the
        expression each), from the budget ``scope`` carries.

        Raises:
            EvalError: The first failure, located; a WorkLimitError if the budget runs out.
        """
        budget = getattr(scope, "budget", None)
        if type(budget) is not Budget:
            budget = Budget()
            scope = BudgetScope(scope, budget)
        fn = self._fn
        try:
            budget.spend(len(items) * (self.size + ITEM_STEPS), self.location)
            inner = ItScope(scope, None, budget)  # one scope, rebound per item (as calls.py)
            out = []
            for it in items:
                inner.item = it
                out.append(fn(inner))
            return out
        except Exception as e:
            raise self._located(e) from None

    def located(self, e: Exception) -> EvalError:
        """The EvalError to raise for an exception from evaluating this expression."""
        return self._located(e)

    def _located(self, e: Exception) -> EvalError:
        """The EvalError to raise for an exception from evaluating this expression."""
        if isinstance(e, EvalError):
            return e
        if isinstance(e, MemoryError):
            return EvalError(
                "ran out of memory evaluating this expression (it builds too much)",
                self.location,
            )
        if isinstance(e, RuleError):
            return EvalError(e.message, e.location or self.location)
        if isinstance(e, FunctionError):
            return EvalError(e.message, self.location)
        if isinstance(e, RecursionError):
            return EvalError("the expression nests too deeply to evaluate", self.location)
        return EvalError(f"internal error while evaluating: {type(e).__name__}: {e}", self.location)

    def __repr__(self) -> str:
        return f"Expr({self.text!r} at {self.location})"


def is_constant(expr: Expr) -> bool:
    """Whether ``expr`` was folded to a constant at compile time (see :attr:`Expr.value`)."""
    return expr.constant


def compile_expr(
    text: str,
    *,
    location: Location,
    names: Collection[str],
    fold_budget: Budget | None = None,
    vocabularies: Mapping[str, Vocabulary] | None = None,
) -> Expr:
    """Parses and compiles a rule expression.

    Args:
        text: The expression as written in the rules file.
        location: Where ``text`` starts in the file.
        names: Names the expression may read (world names, definitions, ``it`` where bound).
        fold_budget: What folding constants at compile time may spend; share one across a
            file to bound its loading (default: a fresh budget for this expression).
        vocabularies: Name -> the strings its value can take; a string literal compared with
            it (``referee == 'stopp'``) is then a load error with a suggestion.

    Returns:
        The compiled expression.

    Raises:
        RuleError: For syntax errors, disallowed syntax, unknown names or functions and bad
            arguments, located at the offending token.
    """
    if not isinstance(text, str):
        raise RuleError(f"expected an expression (text), got {type_name(text)}", location)
    if len(text) > MAX_TEXT:
        raise RuleError(
            f"the expression is too long ({len(text):,} characters; at most {MAX_TEXT:,})",
            location,
        )
    source = SourceMap(text, location)
    compiler = Compiler(source, frozenset(names), HANDLERS, fold_budget, vocabularies)
    if not text.strip():
        raise RuleError("expected an expression, got nothing", location)
    m = STATEMENT.match(text)
    if m:
        raise compiler.error(
            f"'{m.group(1)}' statements are not allowed; write an expression",
            source.at(1, m.start(1)),
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tree = ast.parse(text, mode="eval")
    except SyntaxError as e:
        raise syntax_error(e, source) from None
    except (ValueError, RecursionError, MemoryError) as e:
        raise RuleError(f"cannot parse the expression: {e}", location) from None
    compiled = compiler.compile(tree.body, 1, False)
    return Expr(text, location, frozenset(compiler.free), compiled, compiler.size)
