"""Undo and redo of world edits on a board shared by several pages, your own edits first.

An edit is kept as the parts of the world it changed (the ball, the referee command, the
field, one robot, ...), each with its value before and after, and with the page that made it.
Undoing an edit puts back only its parts, so a page's undo takes back its own edit without
taking back what another page did since. :meth:`UndoHistory.undo` takes the page's newest
edit first and, when it has none left, the board's newest.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from ...rules import World
from .world_edits import TEAMS, team_of, with_team

UNDO_LENGTH = 200
"""Edits kept for undo."""

Part = tuple[Hashable, ...]
"""A part of a world: ``("ball",)``, ``("referee",)``, ``("robot", "us", 3)``, ..."""

_ABSENT: Any = object()
"""The value of a part the world does not have (a robot not on the field)."""

Editor = int | None
"""Who made an edit: a page's client id, or None (the command line, a test, the board)."""


def world_parts(world: World) -> dict[Part, Any]:
    """``world`` taken apart into the pieces an edit changes."""
    parts: dict[Part, Any] = {
        ("field",): world.field,
        ("referee",): world.referee,
        ("ball",): world.ball,
        ("placement",): world.placement,
    }
    for team in TEAMS:
        t = team_of(world, team)
        parts[("team", team)] = replace(t, all_robots=())
        for r in t.all_robots:
            parts[("robot", team, r.id)] = r
    return parts


def assembled(parts: Mapping[Part, Any]) -> World:
    """The world made of ``parts`` (the inverse of :func:`world_parts`)."""
    world = World(
        field=parts[("field",)],
        referee=parts[("referee",)],
        ball=parts[("ball",)],
        placement=parts[("placement",)],
    )
    for team in TEAMS:
        robots = sorted(
            (v for k, v in parts.items() if k[0] == "robot" and k[1] == team),
            key=lambda r: r.id,
        )
        world = with_team(world, team, replace(parts[("team", team)], all_robots=tuple(robots)))
    return world


def changes(before: World, after: World) -> tuple[dict[Part, Any], dict[Part, Any]]:
    """The parts that differ: their values in ``before`` and in ``after``."""
    a, b = world_parts(before), world_parts(after)
    keys = [k for k in a.keys() | b.keys() if a.get(k, _ABSENT) != b.get(k, _ABSENT)]
    return {k: a.get(k, _ABSENT) for k in keys}, {k: b.get(k, _ABSENT) for k in keys}


def patched(world: World, values: Mapping[Part, Any]) -> World:
    """``world`` with ``values`` put in (an absent value removes the part)."""
    parts = world_parts(world)
    for k, v in values.items():
        if v is _ABSENT:
            parts.pop(k, None)
        else:
            parts[k] = v
    return assembled(parts)


@dataclass
class Edit:
    """One undo step.

    Attributes:
        by: The page that made it.
        label: What it did, for notices ("moved the ball").
        before: Values of the changed parts before the edit.
        after: Values of the changed parts after it.
        undone_by: On the redo stack: the page that undid it.
    """

    by: Editor
    label: str
    before: dict[Part, Any] = field(default_factory=dict)
    after: dict[Part, Any] = field(default_factory=dict)
    undone_by: Editor = None


class UndoHistory:
    """The board's undo and redo stacks, shared by every page.

    Args:
        limit: Edits kept for undo (the oldest are forgotten).
    """

    def __init__(self, limit: int = UNDO_LENGTH) -> None:
        self.limit = limit
        self._undo: list[Edit] = []
        self._redo: list[Edit] = []
        self._open: dict[Editor, Edit] = {}

    def record(self, before: World, after: World, *, by: Editor, label: str) -> None:
        """Remembers the edit from ``before`` to ``after`` (nothing if they are equal)."""
        self._open.pop(by, None)
        b, a = changes(before, after)
        if b:
            self._push(Edit(by, label, b, a))

    def record_all(self, before: World, after: World, *, by: Editor, label: str) -> None:
        """Like :meth:`record`, but undo brings back all of ``before`` (playback took over)."""
        self._open.pop(by, None)
        if before != after:
            self._push(Edit(by, label, world_parts(before), world_parts(after)))

    def begin(self, *, by: Editor, label: str) -> None:
        """Opens an edit that :meth:`extend` grows (a drag: one undo step for many moves)."""
        edit = Edit(by, label)
        self._push(edit)
        self._open[by] = edit

    def extend(self, before: World, after: World, *, by: Editor) -> bool:
        """Adds a change to ``by``'s open edit; False (nothing kept) when none is open."""
        edit = self._open.get(by)
        if edit is None:
            return False
        b, a = changes(before, after)
        for k, v in b.items():
            edit.before.setdefault(k, v)
        edit.after.update(a)
        return True

    def _push(self, edit: Edit) -> None:
        self._undo.append(edit)
        del self._undo[: -self.limit]
        self._redo = [e for e in self._redo if e.undone_by != edit.by]

    def _take(self, stack: list[Edit], mine: Any) -> Edit | None:
        for i in range(len(stack) - 1, -1, -1):
            if mine(stack[i]) and stack[i].before:
                return stack.pop(i)
        for i in range(len(stack) - 1, -1, -1):
            if stack[i].before:
                return stack.pop(i)
        stack.clear()  # only empty edits (drags that never moved) are left
        return None

    def undo(self, world: World, *, by: Editor) -> tuple[World, Edit] | None:
        """``world`` with ``by``'s newest edit taken back (else the newest of anyone's)."""
        self._open.clear()
        edit = self._take(self._undo, lambda e: e.by == by)
        if edit is None:
            return None
        edit.undone_by = by
        self._redo.append(edit)
        return patched(world, edit.before), edit

    def redo(self, world: World, *, by: Editor) -> tuple[World, Edit] | None:
        """``world`` with the newest edit ``by`` undid made again (else the newest undone)."""
        self._open.clear()
        edit = self._take(self._redo, lambda e: e.undone_by == by)
        if edit is None:
            return None
        self._undo.append(edit)
        return patched(world, edit.after), edit

    @property
    def can_undo(self) -> bool:
        return any(e.before for e in self._undo)

    @property
    def can_redo(self) -> bool:
        return any(e.before for e in self._redo)


__all__ = ["UNDO_LENGTH", "Edit", "UndoHistory", "assembled", "changes", "patched", "world_parts"]
