"""Advice a robot cannot follow or a coach would not pick, counted per frame.

The rulebook judges whether a frame's points break an SSL rule; this module counts what is
legal but wrong (``rolecall audit`` tables it beside the violations, the property tests
require none of it from the shipped playbook):

* **inside an opponent**: a target closer than two robot radii (0.18 m, centre to centre) to
  an opponent robot: the robot would have to push the opponent to get there;
* **behind our goal line**: a field player's target whose centre is behind our goal line
  although the ball is not there (the keeper may stand in its goal mouth; our placer fetches
  a ball behind the line);
* **outside the lines**: a field player's target whose robot stands partly outside the field
  lines (its centre closer than a robot radius to a line, or beyond it) although the ball is
  not there (not within :data:`BALL_NEAR` of the target): legal inside the field margin, but
  only sensible where the ball is.

Targets are the keeper's and every assigned robot's (``FrameResult.targets``) and the holding
spots of robots without a task that had to move.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..geometry import Vec
from ..planner import FrameResult
from ..world import ROBOT_RADIUS, World

BALL_NEAR = 1.0
"""A target this close to the ball (metres) may stand partly outside the lines: it is where the
ball is (a ball handler behind a ball on the line, a wall at a free kick in a corner)."""
BLOCK_DISTANCE = 2 * ROBOT_RADIUS
"""A target closer than this to an opponent's centre is inside it (the two robots overlap)."""


@dataclass(frozen=True)
class Oddity:
    """One odd target.

    Attributes:
        kind: ``inside_opponent``, ``behind_goal_line`` or ``outside_lines``.
        robot: The robot sent there.
        key: Its task key (the idle role for a holding spot).
        point: The target.
        distance: For ``inside_opponent``, the distance to the opponent's centre; for the others how
            far beyond the line the robot's centre (``behind_goal_line``) or edge
            (``outside_lines``) is.
        other: For ``inside_opponent``, the opponent's id.
    """

    kind: str
    robot: int
    key: str
    point: Vec
    distance: float
    other: int | None = None


KINDS = ("inside_opponent", "behind_goal_line", "outside_lines")


def oddities(world: World, frame: FrameResult) -> list[Oddity]:
    """The odd targets of one frame (``world`` as given to :meth:`Planner.step`)."""
    seen = world.for_team(frame.team)  # the analysed team defends negative x here
    f = seen.field
    flip = -1.0 if frame.team == "them" else 1.0
    keeper = seen.us.keeper_id if frame.stand_in_keeper is None else frame.stand_in_keeper
    spots: list[tuple[int, str, Vec]] = []
    for rid, p in frame.targets.items():
        spots.append((rid, frame.assignment.get(rid, "keeper"), Vec(p.x * flip, p.y * flip)))
    for rid, m in frame.holding.items():
        if m.moved:
            spots.append((rid, m.key, Vec(m.point.x * flip, m.point.y * flip)))
    opponents = [(r.id, r.pos) for r in seen.them.robots]
    ball = seen.ball.pos
    hl, hw, r = f.half_length, f.half_width, ROBOT_RADIUS
    out: list[Oddity] = []
    for rid, key, p in spots:
        for oid, q in opponents:
            d = p.dist(q)
            if d < BLOCK_DISTANCE - 1e-9:
                out.append(Oddity("inside_opponent", rid, key, p, d, oid))
        if rid == keeper:
            continue
        if p.x < -hl - 1e-9 and p.dist(ball) > BALL_NEAR:
            out.append(Oddity("behind_goal_line", rid, key, p, -hl - p.x))
        beyond = max(abs(p.x) - (hl - r), abs(p.y) - (hw - r))
        if beyond > 1e-9 and p.dist(ball) > BALL_NEAR:
            out.append(Oddity("outside_lines", rid, key, p, beyond))
    return out


__all__ = ["BALL_NEAR", "BLOCK_DISTANCE", "KINDS", "Oddity", "oddities"]
