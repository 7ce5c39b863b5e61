"""Exact minimax role assignment, its exhaustive oracle, hysteresis and a benchmark.

Pure numpy/scipy: nothing here knows about soccer, YAML or the web app.
"""

from __future__ import annotations

from .exhaustive import count_orderings, exhaustive_assignment
from .hysteresis import Hysteresis, HysteresisStep
from .solver import TIEBREAKS, assignment_cost, minimax_assignment, validate_cost

__all__ = [
    "TIEBREAKS",
    "Hysteresis",
    "HysteresisStep",
    "assignment_cost",
    "count_orderings",
    "exhaustive_assignment",
    "minimax_assignment",
    "validate_cost",
]
