"""Ghost lines: another assignment method's answer drawn faintly beside minimax's.

The Analysis read-out's *Compare with* choice names a method of :mod:`rolecall.assign.methods`
(``sum``, ``greedy``, ...). For every analysed team on the board, that method solves the same
tasks and cost matrix as the frame's minimax (:func:`rules.review.compare.method_answer`), and a
thin, pale, dashed line joins each robot to the task point the method would send it to. Where
the method agrees with minimax the ghost runs along the role line; where it differs the coach
sees who would go where instead. One scene node, made once and updated in place.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import viser

from ...rules import FrameResult, Vec, World
from ...rules.review.compare import MethodAnswer, method_answer
from ..board.session import Frame, TeamName, team_of

GHOST_RGB = (236, 236, 255)
"""Pale, almost white: quieter than any role colour, visible on the grass."""
GHOST_WIDTH = 0.012
"""Metres: a third of our role lines."""
Z_GHOSTS = 0.017
"""Between the role lines' dark casing and the role lines themselves."""
GHOST_DASH, GHOST_GAP = 0.06, 0.06
HIDDEN = np.array([[[0.0, 0.0, -10.0], [0.0, 0.0, -10.0]]], np.float32)

Segment = tuple[Vec, Vec]


@dataclass(frozen=True)
class Ghosts:
    """What the ghost layer draws for one frame (pure: tests check it without a browser).

    Attributes:
        method: The method drawn, or None (nothing drawn).
        answers: Its answer per analysed team.
        segments: Robot → task point, one per assigned robot of every team (not dashed yet).
    """

    method: str | None
    answers: dict[TeamName, MethodAnswer]
    segments: list[Segment]


def ghosts_for(frame: Frame, method: str | None, view: Iterable[TeamName]) -> Ghosts:
    """The method's answer for every viewed team of ``frame`` and the segments to draw."""
    if method is None:
        return Ghosts(None, {}, [])
    answers: dict[TeamName, MethodAnswer] = {}
    segments: list[Segment] = []
    for team in view:
        result = frame.results.get(team)
        if result is None:
            continue
        answer = method_answer(result, method)
        answers[team] = answer
        segments += _segments(frame.world, team, result, answer)
    return Ghosts(method, answers, segments)


def _segments(
    world: World, team: TeamName, result: FrameResult, answer: MethodAnswer
) -> list[Segment]:
    robots = {r.id: r for r in team_of(world, team).all_robots}
    points = {t.key: t.point for t in result.tasks}
    return [
        (robots[rid].pos, points[key])
        for rid, key in sorted(answer.assignment.items())
        if rid in robots and key in points
    ]


def _dashed(segments: list[Segment]) -> np.ndarray:
    """``(k, 2, 3)`` points of the segments cut into dashes at ``Z_GHOSTS``."""
    out: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
    for a, b in segments:
        d = b - a
        length = d.norm
        if length == 0.0:
            continue
        u = d * (1.0 / length)
        s = 0.0
        while s < length:
            e = min(s + GHOST_DASH, length)
            p, q = a + u * s, a + u * e
            out.append(((p.x, p.y, Z_GHOSTS), (q.x, q.y, Z_GHOSTS)))
            s = e + GHOST_GAP
    return np.array(out, np.float32) if out else HIDDEN


class GhostLayer:
    """The ghost lines' scene node (create once; :meth:`update` inside ``server.atomic()``).

    Attributes:
        method: The method to draw (None: none); the panel's *Compare with* sets it.
        last: What the last update drew.
    """

    def __init__(self, scene: viser.SceneApi) -> None:
        self.method: str | None = None
        self.last = Ghosts(None, {}, [])
        self.node = scene.add_line_segments(
            "/analysis/ghosts", HIDDEN, GHOST_RGB, thickness=GHOST_WIDTH, visible=False
        )

    def update(self, frame: Frame, view: Iterable[TeamName]) -> Ghosts:
        """Draws the chosen method's answer for ``frame`` (hides the layer when none)."""
        ghosts = ghosts_for(frame, self.method, view)
        if ghosts.segments or self.last.segments:  # nothing to send while none is chosen
            self.node.points = _dashed(ghosts.segments)
            self.node.visible = bool(ghosts.segments)
        self.last = ghosts
        return ghosts


__all__ = ["GHOST_RGB", "GhostLayer", "Ghosts", "ghosts_for"]
