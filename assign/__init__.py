"""Exact minimax role assignment, the methods teams use beside it, its exhaustive oracle,
hysteresis and a benchmark.

Pure numpy/scipy: nothing here knows about soccer, YAML or the web app.
"""

from __future__ import annotations

from .exhaustive import count_orderings, exhaustive_assignment
from .hysteresis import Hysteresis, HysteresisStep
from .methods import METHODS, solve
from .solver import (
    TIEBREAKS,
    PreparedCost,
    assignment_cost,
    least_sum_assignment,
    minimax_assignment,
    minimax_prepared,
    prepare_cost,
    validate_cost,
)

__all__ = [
    "METHODS",
    "TIEBREAKS",
    "Hysteresis",
    "HysteresisStep",
    "PreparedCost",
    "assignment_cost",
    "count_orderings",
    "exhaustive_assignment",
    "least_sum_assignment",
    "minimax_assignment",
    "minimax_prepared",
    "prepare_cost",
    "solve",
    "validate_cost",
]
