"""The one builder of ``expect:`` blocks: what a frame the planner decided pins as a test.

*Save as test* (``app/board/export.py``), ``rolecall cut`` (:mod:`..review.cut`),
``rolecall import-snapshot`` (:mod:`.snapshots`) and ``rolecall audit``'s worst world
(:mod:`.audit`) all pin a frame through :func:`expectation`, and every writer writes the block
with :func:`~rolecall.rules.scenario.dump_scenario` / ``dump_sequence``. A robot with a task is
pinned by its task key (``marker:1``, the task marking opponent 1), a robot without one by its
role; ``rolecall check`` reads either (a file written before task keys, role names only, still
reads the same).
"""

from __future__ import annotations

from collections import Counter
from typing import Any

from ..planner import FrameResult
from ..scenario import DEFAULT_TOLERANCE

TEST_TOLERANCE = DEFAULT_TOLERANCE
"""The ``tolerance:`` a pinned ``points:`` block is checked with (metres)."""


def task_of(result: FrameResult, rid: int) -> str:
    """What ``expect: roles:`` pins for robot ``rid``: its task key, or its role if it has none.

    The keeper's task key is the keeper task's (``rolecall check`` reads it the same way).
    """
    key = result.assignment.get(rid)
    if key is None and result.keeper_task is not None and rid in result.targets:
        key = result.keeper_task.key
    return key if key is not None else result.roles[rid]


def expectation(
    result: FrameResult,
    *,
    team: str = "us",
    decision: bool = True,
    points: bool = False,
    held: bool | None = None,
    legal: bool | None = None,
) -> dict[str, Any]:
    """The ``expect:`` block pinning ``result``, as plain data for the scenario writer.

    Args:
        result: The frame to pin.
        team: Whose analyzer it is (``team: them`` is written for the other side).
        decision: Pin the decision: ``tasks`` (kept tasks per role) and ``roles`` (robot id →
            task key, or role for a robot without a task). False: the situation only (with
            ``legal``), as the audit's worst world pins it.
        points: Also pin every target point (``points:``, ``tolerance:``).
        held: Pin whether hysteresis held the roles (sequences only); None: not pinned.
        legal: Pin ``legal:`` as given; None: ``legal: false`` when the rules' own points
            break an SSL rule (judged before the rulebook moves them), so that the test says
            so and ``check`` passes it, else nothing (``true`` is the default).

    Returns:
        ``team`` (when not ``us``), ``situation``, then what is pinned, in the writer's form.
    """
    block: dict[str, Any] = {}
    if team != "us":
        block["team"] = team
    if result.situation is not None:
        block["situation"] = result.situation
    if decision:
        block["tasks"] = dict(sorted(Counter(t.role for t in result.tasks).items()))
        block["roles"] = {int(rid): task_of(result, rid) for rid in sorted(result.roles)}
    if points and result.targets:
        block["points"] = {
            int(rid): [p.x, p.y] for rid, p in sorted(result.targets.items()) if rid in result.roles
        }
        block["tolerance"] = TEST_TOLERANCE
    if held is not None:
        block["held"] = held
    if legal is not None:
        block["legal"] = legal
    elif not result.legal:
        block["legal"] = False
    return block


__all__ = ["TEST_TOLERANCE", "expectation", "task_of"]
