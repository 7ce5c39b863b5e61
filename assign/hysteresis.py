"""Hysteresis for minimax role assignment: keep the current pairing unless clearly beaten.

Every frame :meth:`Hysteresis.update` receives the agent ids, the task keys and the cost matrix
(rows = agents in the given order, columns = tasks). The switching rule, exactly:

1. **Optimum.** ``opt = minimax_assignment(cost, tiebreak=tiebreak)``.
2. **Still-valid pairs.** A pair held from the previous frame is still valid iff its agent and
   its task are both present this frame and their cost is finite (not ``+inf``).
3. **Held candidate.** Keep every still-valid pair and fill the remaining agents and tasks
   optimally: ``minimax_assignment`` (same tie-break) on the sub-matrix of the leftover agents ×
   leftover tasks. Vanished tasks or agents, new agents and new tasks are therefore re-filled at
   once, without waiting for the margin. If that fill is infeasible the held candidate does
   not exist and the optimum is taken.
4. **Scores.** An assignment scores ``(bottleneck, total)``: its largest cost and its sum
   (``math.fsum``, so equal multisets of costs give bit-identical totals).
5. **Switch** to the optimum iff ``held.bottleneck - opt.bottleneck > margin`` **or**
   ``held.total - opt.total > margin`` (strict: an improvement of exactly ``margin`` holds).
   The second clause stops robots that are not the bottleneck from staying swapped forever.
   Otherwise execute the held candidate. Equal scores (an optimum that flips between
   equally good answers, as ties let it) never switch, even with ``margin = 0``.
6. With ``enabled = False`` the optimum is always executed (this shows the flicker).

With ``method`` set (one of :data:`assign.methods.METHODS`), that method replaces
``minimax_assignment`` in steps 1 and 3 (the optimum and the fill), under the same rule: how
another team's assigner would behave under the same hysteresis, for comparisons.

Both candidates have ``min(m, n)`` pairs, so their totals are comparable. ``margin`` is in cost
units (metres for distance costs, seconds for time-to-reach costs). If the whole frame is
infeasible, ``minimax_assignment``'s ``ValueError`` propagates and the held state is left
unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .methods import solve, validate_method
from .solver import (
    PreparedCost,
    minimax_assignment,
    minimax_prepared,
    prepare_cost,
    validate_tiebreak,
)

__all__ = ["Hysteresis", "HysteresisStep"]


@dataclass(frozen=True, init=False)
class HysteresisStep:
    """What :meth:`Hysteresis.update` decided for one frame.

    Attributes:
        assignment: Agent → task to execute this frame.
        optimal: The frame's optimum (``minimax_assignment`` with the tie-break).
        bottleneck: Largest cost of ``assignment``.
        total: Sum of the costs of ``assignment``.
        optimal_bottleneck: Largest cost of ``optimal``.
        optimal_total: Sum of the costs of ``optimal``.
        switched: Previously held, still-valid pairs were given up for the optimum.
        held: The optimum differed from what was executed and the margin held it back.
        refilled: Agents (in input order) paired anew because they had no still-valid pair:
            their task or their own previous pair vanished, became forbidden, or they are new.
    """

    assignment: dict[Hashable, Hashable]
    optimal: dict[Hashable, Hashable]
    bottleneck: float
    total: float
    optimal_bottleneck: float
    optimal_total: float
    switched: bool
    held: bool
    refilled: tuple[Hashable, ...]

    def __init__(
        self,
        assignment: dict[Hashable, Hashable],
        optimal: dict[Hashable, Hashable],
        bottleneck: float,
        total: float,
        optimal_bottleneck: float,
        optimal_total: float,
        switched: bool,
        held: bool,
        refilled: tuple[Hashable, ...],
    ) -> None:
        # Frozen: each field is set once, here, through __dict__ (what the generated
        # __init__ does with object.__setattr__, at a third of the cost: frames make many).
        d = self.__dict__
        d["assignment"] = assignment
        d["optimal"] = optimal
        d["bottleneck"] = bottleneck
        d["total"] = total
        d["optimal_bottleneck"] = optimal_bottleneck
        d["optimal_total"] = optimal_total
        d["switched"] = switched
        d["held"] = held
        d["refilled"] = refilled


def _score(values: list[Any]) -> tuple[float, float]:
    """``(bottleneck, total)`` of an assignment's costs: :func:`assignment_cost`'s rule."""
    if not values:
        return 0.0, 0.0
    return float(max(values)), math.fsum(values)


def _hint(present: list[tuple[int, int]], m: int, n: int) -> tuple[range, list[int]] | None:
    """The held pairs as the solver's hint ``(rows, cols)`` when they pair every agent (and
    there are at least as many tasks): then they are probably this frame's optimum too, which
    one integer solve proves (:func:`assign.solver.minimax_prepared`; never a different answer).
    """
    if len(present) != m or m > n or m == 0:
        return None
    by_row = dict(present)
    return range(m), [by_row[i] for i in range(m)]


def _check_unique(ids: list[Hashable], what: str) -> dict[Hashable, int]:
    index = {key: i for i, key in enumerate(ids)}
    if len(index) == len(ids):
        return index
    index = {}  # a duplicate: find the first, for the message
    for i, key in enumerate(ids):
        if key in index:
            raise ValueError(f"duplicate {what} id {key!r} (positions {index[key]} and {i})")
        index[key] = i
    return index


class Hysteresis:
    """Stateful assigner that keeps its pairing unless the optimum beats it by a margin.

    See the module docstring for the exact switching rule.

    Args:
        margin: Required improvement, in cost units, finite and ``>= 0``.
        tiebreak: Tie-break of :func:`assign.minimax_assignment`.
        enabled: ``False`` executes the optimum every frame.
        method: An assignment method of :mod:`assign.methods` instead of
            ``minimax_assignment`` (``tiebreak`` is then unused); None = minimax.

    Example:
        >>> h = Hysteresis(margin=0.5)
        >>> h.update(["r1", "r2"], ["a", "b"], [[1.0, 2.0], [2.0, 1.0]]).assignment
        {'r1': 'a', 'r2': 'b'}
        >>> h.update(["r1", "r2"], ["a", "b"], [[1.2, 1.0], [1.0, 1.2]]).held
        True
    """

    def __init__(
        self,
        *,
        margin: float = 0.0,
        tiebreak: str = "sum",
        enabled: bool = True,
        method: str | None = None,
    ) -> None:
        self.margin = margin
        self.tiebreak = tiebreak
        self.enabled = enabled
        self._method = None if method is None else validate_method(method)
        self._current: dict[Hashable, Hashable] = {}
        self._ids: dict[str, tuple[list[Hashable], dict[Hashable, int]]] = {}

    @property
    def margin(self) -> float:
        """Required improvement in cost units (finite, ``>= 0``)."""
        return self._margin

    @margin.setter
    def margin(self, value: float) -> None:
        try:
            margin = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"margin must be a number, got {value!r}") from None
        if not math.isfinite(margin) or margin < 0.0:
            raise ValueError(f"margin must be finite and >= 0, got {value!r}")
        self._margin = margin

    @property
    def tiebreak(self) -> str:
        """Tie-break passed to :func:`assign.minimax_assignment`."""
        return self._tiebreak

    @tiebreak.setter
    def tiebreak(self, value: str) -> None:
        self._tiebreak = validate_tiebreak(value)

    @property
    def enabled(self) -> bool:
        """``False`` = always execute the optimum."""
        return self._enabled

    @enabled.setter
    def enabled(self, value: bool) -> None:
        self._enabled = bool(value)

    @property
    def method(self) -> str | None:
        """The :mod:`assign.methods` method used instead of minimax, or None."""
        return self._method

    @property
    def current(self) -> dict[Hashable, Hashable]:
        """Agent → task held now (a copy)."""
        return dict(self._current)

    def reset(self) -> None:
        """Forget the held pairing; the next update takes the optimum."""
        self._current = {}

    def update(
        self,
        agents: Sequence[Hashable],
        tasks: Sequence[Hashable],
        cost: ArrayLike,
        *,
        optimum: tuple[Sequence[int], Sequence[int]] | None = None,
    ) -> HysteresisStep:
        """Decide this frame's assignment and remember it.

        Args:
            agents: Unique agent ids, in the order of ``cost``'s rows.
            tasks: Unique task keys, in the order of ``cost``'s columns.
            cost: ``len(agents) × len(tasks)`` matrix; ``+inf`` forbids a pair.
            optimum: This frame's optimum ``(rows, cols)`` when the caller has already
                solved ``cost`` with this object's method (or tie-break): it is not solved
                again. The caller vouches for it; nothing checks it.

        Returns:
            The frame's :class:`HysteresisStep`.

        Raises:
            ValueError: Duplicate ids, a cost matrix of the wrong shape or with invalid
                entries, or no feasible assignment at all.
        """
        agent_list, task_list = list(agents), list(tasks)
        agent_index = self._index(agent_list, "agent")
        task_index = self._index(task_list, "task")
        m, n = len(agent_list), len(task_list)
        prepared = self._prepared(cost, m, n)
        c = prepared.exact

        present: list[tuple[int, int]] = []  # held pairs whose agent and task are both here
        for agent, task in self._current.items():
            i, j = agent_index.get(agent), task_index.get(task)
            if i is not None and j is not None:
                present.append((i, j))
        if optimum is not None:
            row_list, col_list = [int(i) for i in optimum[0]], [int(j) for j in optimum[1]]
        else:
            if self._method is None:
                rows, cols = minimax_prepared(
                    prepared, tiebreak=self._tiebreak, hint=_hint(present, m, n)
                )
            else:
                rows, cols = solve(self._method, c)
            row_list, col_list = rows.tolist(), cols.tolist()
        cl = c.tolist()  # the costs as Python numbers: what assignment_cost reads, at once
        opt_b, opt_t = _score([cl[i][j] for i, j in zip(row_list, col_list, strict=True)])
        optimal = {agent_list[i]: task_list[j] for i, j in zip(row_list, col_list, strict=True)}

        kept = {i: j for i, j in present if cl[i][j] < math.inf}
        held_pairs = self._held_candidate(c, kept)

        # The steady state: the held candidate is the optimum itself (taking it switches nothing
        # and is what holding would give), so its scores need no second look.
        steady = row_list == sorted(row_list) and held_pairs == dict(
            zip(row_list, col_list, strict=True)
        )  # (in row order, as holding gives it)
        if held_pairs is None or not self._enabled or steady:
            take_optimum = True
        else:
            held_b, held_t = _score([cl[i][j] for i, j in held_pairs.items()])
            take_optimum = held_b - opt_b > self._margin or held_t - opt_t > self._margin

        if take_optimum:
            assignment = optimal
            bottleneck, total = opt_b, opt_t
            switched = any(optimal.get(agent_list[i]) != task_list[j] for i, j in kept.items())
            held = False
        else:
            assert held_pairs is not None
            order = sorted(held_pairs)
            assignment = {agent_list[i]: task_list[held_pairs[i]] for i in order}
            bottleneck, total = held_b, held_t
            switched = False
            held = assignment != optimal

        refilled = tuple(
            agent_list[i] for i in range(m) if i not in kept and agent_list[i] in assignment
        )
        self._current = dict(assignment)
        return HysteresisStep(
            assignment=dict(assignment),
            optimal=optimal,
            bottleneck=bottleneck,
            total=total,
            optimal_bottleneck=opt_b,
            optimal_total=opt_t,
            switched=switched,
            held=held,
            refilled=refilled,
        )

    def _index(self, ids: list[Hashable], what: str) -> dict[Hashable, int]:
        """:func:`_check_unique`, remembered for the ids of the last frame (usually the same)."""
        last = self._ids.get(what)
        if last is not None and last[0] == ids:
            return last[1]
        index = _check_unique(ids, what)
        self._ids[what] = (ids, index)
        return index

    @staticmethod
    def _prepared(cost: ArrayLike, m: int, n: int) -> PreparedCost:
        """:func:`assign.solver.prepare_cost` with the shape ``(m, n)``: entries checked first,
        then the shape, then feasibility (an empty ``m × 0`` or ``0 × n`` frame is valid)."""
        if (m == 0 or n == 0) and np.size(np.asarray(cost)) == 0:
            return prepare_cost(np.zeros((m, n)))
        return prepare_cost(cost, shape=(m, n), what=" = (len(agents), len(tasks))")

    def _held_candidate(
        self, c: NDArray[np.float64], kept: dict[int, int]
    ) -> dict[int, int] | None:
        """Still-valid pairs plus an optimal fill of the rest; ``None`` if that is infeasible."""
        m, n = c.shape
        pairs = dict(kept)
        if len(kept) == m or len(kept) == n:  # every agent or every task kept: nothing to fill
            return pairs
        used = set(kept.values())
        free_rows = [i for i in range(m) if i not in kept]
        free_cols = [j for j in range(n) if j not in used]
        if free_rows and free_cols:
            try:
                sub = c[np.ix_(free_rows, free_cols)]
                if self._method is None:
                    r, k = minimax_assignment(sub, tiebreak=self._tiebreak)
                else:
                    r, k = solve(self._method, sub)
            except ValueError:
                return None
            for i, j in zip(r.tolist(), k.tolist(), strict=True):
                pairs[free_rows[i]] = free_cols[j]
        return pairs
