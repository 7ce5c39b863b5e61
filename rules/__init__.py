"""rolecall's game analyzer: world model, YAML playbooks, safe expressions, headless tests.

The core (world, geometry, shapes, motion, playbook, statics, analyzer, legalisation, planner,
ranking, scenario files, YAML with locations, errors, files) and five sub-packages:

- :mod:`.expr`: the safe expression language and its function library;
- :mod:`.sslrules`: the league's rules (zones per command, ball in play);
- :mod:`.testing`: ``check``, the pytest plugin, ``lint``, ``audit``, snapshots as tests;
- :mod:`.review`: a match run through the planner (``analyze --log``, ``cut``);
- :mod:`.sources`: SSL game logs, the live feed, the log writer (world and geometry only).

Depends on :mod:`rolecall.assign` only; knows nothing of the browser app.
"""

from __future__ import annotations

from .analyzer import Analysis, DecisionState, TaskInfo, analyze
from .errors import EvalError, Location, RuleError
from .files import atomic_write, clean_stale_temps, read_text_file
from .geometry import Vec
from .planner import FrameResult, Planner
from .playbook import Playbook, Role, default_playbook_text, load_playbook, parse_playbook
from .scenario import (
    Expectation,
    Keyframe,
    Scenario,
    dump_scenario,
    dump_sequence,
    load_scenario,
    parse_scenario,
)
from .world import (
    DIVISION_A,
    DIVISION_B,
    FIELD_PRESETS,
    REFEREE_COMMANDS,
    Ball,
    FieldGeometry,
    Robot,
    Team,
    World,
)

__all__ = [
    "DIVISION_A",
    "DIVISION_B",
    "FIELD_PRESETS",
    "REFEREE_COMMANDS",
    "Analysis",
    "Ball",
    "DecisionState",
    "EvalError",
    "Expectation",
    "FieldGeometry",
    "FrameResult",
    "Keyframe",
    "Location",
    "Planner",
    "Playbook",
    "Robot",
    "Role",
    "RuleError",
    "Scenario",
    "TaskInfo",
    "Team",
    "Vec",
    "World",
    "analyze",
    "atomic_write",
    "clean_stale_temps",
    "default_playbook_text",
    "dump_scenario",
    "dump_sequence",
    "load_playbook",
    "load_scenario",
    "parse_playbook",
    "parse_scenario",
    "read_text_file",
]
