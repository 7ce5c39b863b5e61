"""Definitions of the field alone: evaluated once per field, their work charged every frame.

A value definition whose expression reads only ``field`` and other such definitions
(:attr:`rules.playbook.Playbook.static_definitions`: ``r``, ``gap``, the defence areas and
goals as shapes, ...) gives the same value in every frame on the same field. The analyzer's
scope takes those values from here instead of evaluating them again, and charges the frame's
budget exactly the steps the evaluations would have spent:

* each value is recorded with the steps its own evaluation spends (``own``, not counting the
  definitions it reads) and the static definitions it reads, in order (``reads``); both follow
  from the value of ``field`` alone, so they are those of any frame on that field;
* asked for a static definition, the scope charges its ``own`` steps plus, recursively, those
  of every definition it reads that this frame has not evaluated yet (what evaluating it now
  would spend), and stores all those values: the same budget, the same names known after;
* when those steps might not fit in what is left of the budget, or a definition could not be
  recorded (it failed, or ran out of work on its own), the scope evaluates as always, so that
  limits and errors are exactly those of evaluating every frame.

Values are shared between frames, as they would be within one: rule values are never changed
in place (the library and the operators always build new lists).
"""

from __future__ import annotations

import contextlib
from typing import Any, NamedTuple

from .expr.budget import WORK_LIMIT, Budget
from .playbook import Definition, Playbook
from .world import FieldGeometry

__all__ = ["MAX_FIELDS", "StaticValue", "need", "static_values"]

MAX_FIELDS = 16
"""Fields remembered per playbook (a board edits one; the cache is dropped beyond this)."""


class StaticValue(NamedTuple):
    """What a static definition gives, and what evaluating it costs.

    Attributes:
        value: Its value.
        own: Steps of work its own evaluation spends (not those of the definitions it reads).
        reads: The static definitions its evaluation reads, in order of first reading.
    """

    value: Any
    own: int
    reads: tuple[str, ...]


def static_values(playbook: Playbook, field: FieldGeometry) -> dict[str, StaticValue | None]:
    """Every static definition of ``playbook`` on ``field`` (None: evaluate it each frame).

    Computed once per playbook and field, then remembered (:attr:`Playbook.static_cache`).
    """
    cache: dict[FieldGeometry, dict[str, StaticValue | None]] = playbook.static_cache
    values = cache.get(field)
    if values is None:
        values = _evaluate(playbook, field)
        if len(cache) >= MAX_FIELDS:
            cache.clear()
        cache[field] = values
    return values


def need(
    name: str, values: dict[str, StaticValue | None], known: dict[str, Any], plan: list[str]
) -> int | None:
    """Steps evaluating ``name`` now spends, given the names ``known`` this frame.

    Appends to ``plan`` the definitions that evaluation stores (those it reads that are not
    known yet, then ``name``), each once. None when one of them has no recorded value.
    """
    entry = values.get(name)
    if entry is None:
        return None
    total = entry.own
    for read in entry.reads:
        if read in known or read in plan:  # dict membership: no evaluation
            continue
        more = need(read, values, known, plan)
        if more is None:
            return None
        total += more
    plan.append(name)
    return total


class _Recorder(dict[str, Any]):
    """A scope holding ``field`` and the static definitions, recording what each one reads and
    spends (every compiled lookup reads a scope with ``scope[name]``)."""

    __slots__ = ("budget", "defs", "nested", "out", "reading", "static")

    def __init__(
        self, field: FieldGeometry, defs: dict[str, Definition], static: frozenset[str]
    ) -> None:
        super().__init__(field=field)
        self.budget = Budget(WORK_LIMIT)
        self.defs = defs
        self.static = static
        self.out: dict[str, StaticValue | None] = {}
        self.reading: list[list[str]] = []  # per definition being evaluated: what it read
        self.nested: list[int] = []  # per definition being evaluated: steps of those it read

    def __getitem__(self, key: str) -> Any:
        if self.reading and key in self.static:
            reads = self.reading[-1]
            if key not in reads:
                reads.append(key)
        return super().__getitem__(key)

    def __missing__(self, key: str) -> Any:
        if key not in self.static:
            raise KeyError(key)
        expr = self.defs[key].expr
        assert expr is not None
        self.out[key] = None  # until it is known to work
        self.reading.append([])
        self.nested.append(0)
        used = self.budget.used
        try:
            value = expr.fn(self)
        finally:
            reads = self.reading.pop()
            nested = self.nested.pop()
        spent = self.budget.used - used
        if self.nested:
            self.nested[-1] += spent
        self.out[key] = StaticValue(value, spent - nested, tuple(reads))
        self[key] = value
        return value


def _evaluate(playbook: Playbook, field: FieldGeometry) -> dict[str, StaticValue | None]:
    recorder = _Recorder(field, playbook.definition_index, playbook.static_definitions)
    for name in sorted(playbook.static_definitions):
        if name in recorder.out:
            continue
        recorder.budget = Budget(WORK_LIMIT)  # each on its own: none runs out for another
        with contextlib.suppress(Exception):  # a failing one is evaluated every frame
            recorder[name]
    return recorder.out
