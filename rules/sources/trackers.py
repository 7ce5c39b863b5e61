"""One tracker source at a time: which of the trackers that published is read.

At RoboCup several autorefs publish on the tracker port (and into the log) at once; their
frames must never be mixed (each is a jump). Every reader takes one source by its ``uuid``:
the one asked for by name (``--tracker NAME``: its ``source_name`` or its ``uuid``), else the
one that sent most packets (over the whole log; over the first second of a live feed).
"""

from __future__ import annotations

from collections.abc import Mapping

from .logindex import TrackerSource

TRACKER_OPTION_HELP = (
    "which tracker, by source name or uuid, when several published "
    "(default: the one that sent most packets)"
)
"""The help text of every command's ``--tracker NAME`` (analyze, cut, serve, report)."""


def choose_tracker(
    sources: Mapping[str, TrackerSource], wanted: str | None, *, where: str = "the log"
) -> TrackerSource | None:
    """The tracker source to read: ``wanted`` (source name or uuid), else the most packets.

    Raises:
        ValueError: ``wanted`` names no source (the message lists those there are).
    """
    if wanted is not None:
        matches = [s for s in sources.values() if wanted in (s.uuid, s.name)]
        if not matches:
            known = ", ".join(describe(s) for s in sources.values())
            raise ValueError(
                f"no tracker {wanted!r} in {where}" + (f" (it has: {known})" if known else "")
            )
        return max(matches, key=lambda s: s.seen)
    if not sources:
        return None
    return max(sources.values(), key=lambda s: (s.seen, s.uuid))


def describe(source: TrackerSource) -> str:
    """``name (uuid, N packets)``, for messages and panels."""
    name = source.name or "unnamed"
    return f"{name} ({source.uuid}, {source.seen} packets)"


def tracker_line(chosen: TrackerSource | None, sources: Mapping[str, TrackerSource]) -> str:
    """What a reader tells the user about the tracker it reads (empty without one)."""
    if chosen is None:
        return ""
    text = chosen.name or chosen.uuid
    others = [s for s in sources.values() if s.uuid != chosen.uuid]
    if others:
        names = ", ".join(describe(s) for s in others)
        text += f"; {len(others)} other tracker{'s' if len(others) > 1 else ''} ignored: {names}"
    return text


__all__ = ["TRACKER_OPTION_HELP", "choose_tracker", "describe", "tracker_line"]
