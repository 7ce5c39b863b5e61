"""The work budget of one frame: the single place where rule expressions pay for their work.

Every scope an expression is evaluated in carries a :class:`Budget` (the analyzer gives each
frame one; :class:`rules.expr.Expr` gives a stand-alone call its own). Whatever does work spends
from it *before* doing the work, so nothing runs past the limit.
"""

from __future__ import annotations

from ..errors import EvalError, Location

__all__ = [
    "CHARS_PER_STEP",
    "COPIES_PER_STEP",
    "ITEM_STEPS",
    "WORK_LIMIT",
    "Budget",
    "WorkLimitError",
    "char_steps",
    "copy_steps",
    "sort_steps",
]

WORK_LIMIT = 200_000
"""Steps of work one frame may do. A step is about what evaluating one node of an expression
costs: each node evaluated, each item a function or an operator visits, eight comparisons of a
sort, eight list items or 64 string characters built or copied. The slowest steps measured
take about 0.2 µs on the project's machine, so a frame stays under about 50 ms (see
``tests/rules/fuzz_long.py --calibrate``)."""
COPIES_PER_STEP = 8
"""List items built or copied (by Python's own C code) that cost one step."""
CHARS_PER_STEP = 64
"""String characters built or searched that cost one step."""
ITEM_STEPS = 2
"""What binding ``it`` to one item costs, beyond the expressions then evaluated."""


class WorkLimitError(EvalError):
    """The frame's work budget ran out: the frame stops, the rules stay loaded."""


class Budget:
    """Steps of work left this frame, and what is being evaluated (for the message).

    Attributes:
        limit: Steps the frame started with.
        left: Steps left; negative once the budget ran out.
        owner: What is running: ``str(owner)`` names it in the error, e.g. ``definition
            'threats' (line 71)``, or a ``(text, Location)`` pair (the line is added); an
            object, so that naming costs nothing until needed.
        where: Where ``owner`` is in the file: the error's place when the spending code
            gave none.
    """

    __slots__ = ("left", "limit", "owner", "where")

    def __init__(self, limit: int = WORK_LIMIT) -> None:
        self.limit = limit
        self.left = limit
        self.owner: object = "the expression"
        self.where: Location | None = None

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
        owner = self.owner
        if isinstance(owner, tuple):  # (what, where it starts): named with its line
            what, start = owner
            owner = f"{what} (line {start.line})" if start is not None else what
        return WorkLimitError(
            f"{owner} did more than {self.limit:,} steps of work this frame (the limit "
            "that keeps every frame fast: see 'Limits' in rules/README.md)",
            loc or self.where,
        )


def copy_steps(n: int) -> int:
    """Steps of work charged for building or copying a list of ``n`` items."""
    return n // COPIES_PER_STEP


def char_steps(n: int) -> int:
    """Steps of work charged for building or searching ``n`` characters of text."""
    return n // CHARS_PER_STEP


def sort_steps(n: int) -> int:
    """Steps of work charged for sorting ``n`` items: n log2(n) comparisons, eight to a step
    (a comparison inside Python's sort costs an eighth of an evaluated node), plus n."""
    return n * max(n.bit_length(), 1) // 8 + n
