"""The scopes compiled expressions read names from; every one carries the frame's budget.

A compiled closure is called with a scope that has a ``budget`` attribute (a
:class:`rules.expr.budget.Budget`): the analyzer's frame scope, an :class:`ItScope` inside a special
form or a ``for_each``, or a :class:`BudgetScope` around a plain mapping.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from .budget import Budget

__all__ = ["BudgetScope", "ItScope", "bind_it", "frame_budget"]


class ItScope(Mapping[str, Any]):
    """The scope inside a special form: ``it`` is the item, everything else comes from outside.

    ``root`` is the first scope up the chain that is not an ``ItScope``: every name but ``it``
    comes from there (inner items hide outer ones), so compiled lookups read it directly.
    """

    __slots__ = ("budget", "item", "parent", "root")

    def __init__(self, parent: Mapping[str, Any], item: Any, budget: Budget) -> None:
        self.parent = parent
        self.item = item
        self.budget = budget
        self.root: Mapping[str, Any] = parent.root if type(parent) is ItScope else parent

    def __getitem__(self, key: str) -> Any:
        if key == "it":
            return self.item
        return self.parent[key]

    def __iter__(self) -> Iterator[str]:
        yield "it"
        yield from (k for k in self.parent if k != "it")

    def __len__(self) -> int:
        return sum(1 for _ in self)


class BudgetScope(Mapping[str, Any]):
    """A plain mapping of names, with a budget of its own (for a stand-alone evaluation)."""

    __slots__ = ("budget", "names")

    def __init__(self, names: Mapping[str, Any], budget: Budget) -> None:
        self.names = names
        self.budget = budget

    def __getitem__(self, key: str) -> Any:
        return self.names[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)


def frame_budget(scope: Mapping[str, Any]) -> Budget:
    """The budget ``scope`` carries for its frame, or a fresh one when it has none."""
    budget = getattr(scope, "budget", None)
    return budget if type(budget) is Budget else Budget()


def bind_it(scope: Mapping[str, Any], item: Any) -> ItScope:
    """``scope`` with ``it`` bound to ``item``, sharing the scope's budget.

    Spends nothing: whoever evaluates expressions per item pays for the items (the
    analyzer's ``for_each``: :attr:`rules.playbook.TaskSpec.item_steps` each).
    """
    return ItScope(scope, item, frame_budget(scope))
