"""Worlds from outside the board: what a match log or the live feed gives the frame worker.

A source shows its worlds through :meth:`Session.show_source` (no undo step) on the app's
frame worker, which calls :meth:`WorldSource.advance` every round. The coach's edits (a drag,
a referee pick) make a *what-if* copy: the source notices that the board no longer shows its
world and stops replacing it until the coach plays, seeks or resumes.
"""

from __future__ import annotations

from typing import Protocol

from ...rules import Ball, Team, World
from ...rules.world import DIVISION_A, FieldGeometry


class WorldSource(Protocol):
    """What the app's frame worker needs of a match log or a live feed."""

    @property
    def running(self) -> bool:
        """Whether the worker should come round every playback period (not only on events)."""
        ...

    def advance(self, dt: float) -> bool:
        """Takes pending requests, moves ``dt`` wall seconds on; whether the world changed."""
        ...

    def close(self) -> None:
        """Releases files and sockets (after the worker stopped)."""
        ...


def waiting_world(field: FieldGeometry = DIVISION_A) -> World:
    """The empty field shown until a log is indexed or the feed sends its first frame."""
    return World(field=field, referee="halt", us=Team("yellow"), them=Team("blue"), ball=Ball())


__all__ = ["WorldSource", "waiting_world"]
