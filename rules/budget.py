"""The work budget of one frame: the single place where rule expressions pay for their work.

Every scope an expression is evaluated in carries a :class:`Budget` (the analyzer gives each
frame one; :class:`rules.expr.Expr` gives a stand-alone call its own). Whatever does work spends
from it *before* doing the work, so nothing runs past the limit.
"""

from __future__ import annotations

from .errors import EvalError, Location

__all__ = ["WORK_LIMIT", "Budget", "WorkLimitError"]

WORK_LIMIT = 200_000
"""Steps of work one frame may do."""


class WorkLimitError(EvalError):
    """The frame's work budget ran out: the frame stops, the rules stay loaded."""


class Budget:
    """Steps of work left this frame, and what is being evaluated (for the message).

    Attributes:
        limit: Steps the frame started with.
        left: Steps left; negative once the budget ran out.
        owner: What is running, e.g. ``definition 'threats' (line 71)``, named in the error.
    """

    __slots__ = ("left", "limit", "owner")

    def __init__(self, limit: int = WORK_LIMIT) -> None:
        self.limit = limit
        self.left = limit
        self.owner = "the expression"

    @property
    def used(self) -> int:
        """Steps spent so far."""
        return self.limit - self.left

    @property
    def exhausted(self) -> bool:
        return self.left < 0

    def spend(self, steps: int, loc: Location | None = None) -> None:
        """Pays for ``steps`` steps of work about to be done at ``loc``.

        Raises:
            WorkLimitError: When the frame's budget is spent (and on every later call).
        """
        self.left -= steps
        if self.left < 0:
            raise self.error(loc)

    def error(self, loc: Location | None = None) -> WorkLimitError:
        """The error that says the budget ran out, and while running what."""
        return WorkLimitError(
            f"too much work this frame (more than {self.limit:,} items) in {self.owner}", loc
        )
