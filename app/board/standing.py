"""Robots standing where the command forbids, judged once per round for everything that shows
them.

The board shows such a robot twice: a solid red ring on the field (the scene's rulebook layer)
and a line in the read-out (*In a zone now*). :func:`standing_in` judges each team in view once
(:func:`rolecall.rules.planner.standing_robots`, a pure function) and the round hands the same
answer to both, so they always name the same robots.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from ...rules.planner import standing_robots
from ...rules.sslrules.rulebook import Violation
from .history import Frame
from .world_edits import TeamName

Standing = Mapping[TeamName, tuple[Violation, ...]]
"""Per analysed team in view, its robots standing in a zone of its command now (world frame)."""


def standing_in(frame: Frame, view: Iterable[TeamName]) -> dict[TeamName, tuple[Violation, ...]]:
    """The robots of each team in ``view`` (and analysed in ``frame``) that stand in a zone of
    their command now, in the world's frame; a team without the rulebook has none.

    Args:
        frame: The frame the round draws.
        view: The teams whose analysis it draws.
    """
    results = frame.results
    return {
        team: tuple(standing_robots(frame.world, results[team]))
        for team in dict.fromkeys(view)
        if team in results
    }


__all__ = ["Standing", "standing_in"]
