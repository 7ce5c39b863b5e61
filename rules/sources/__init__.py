"""Official SSL game logs and live SSL-Vision / game-controller feeds, as rolecall worlds.

Imports the core's world, geometry and safe file reader (:mod:`rolecall.rules.files`) only:
nothing here runs the analyzer or the planner.

- :class:`MatchLog` opens a ``.log`` or ``.log.gz`` (indexing it once, with progress) and reads
  worlds at any time, for either team (:mod:`.match`);
- :class:`CameraMerger` / :class:`TrackerView` merge vision into one view, :func:`build_world`
  turns a view and a referee state into a world seen by one team; the live listener uses the
  same code (:mod:`.vision`, :mod:`.worlds`, :mod:`.live`);
- :class:`LogWriter` writes logs in the official format; :mod:`.synth` makes synthetic matches.
- :mod:`.sumatra` reads TIGERs Sumatra snapshots' JSON as a world (hostile JSON refused before
  it is parsed).

The protobuf messages are generated from ``ssl_log.proto`` (see its header to regenerate).
"""

from __future__ import annotations

from .logindex import LogIndex, TrackerSource
from .match import CommandEvent, LogFrame, MatchLog, open_log
from .records import LogFormatError, LogProblem
from .referee import RefereeState, TeamState, command_for
from .vision import CameraMerger, Seen, TrackerView, VisionSnapshot
from .worlds import build_world, field_from_geometry
from .writer import LogWriter

__all__ = [
    "CameraMerger",
    "CommandEvent",
    "LogFormatError",
    "LogFrame",
    "LogIndex",
    "LogProblem",
    "LogWriter",
    "MatchLog",
    "RefereeState",
    "Seen",
    "TeamState",
    "TrackerSource",
    "TrackerView",
    "VisionSnapshot",
    "build_world",
    "command_for",
    "field_from_geometry",
    "open_log",
]
