"""Why each robot got its task: its cost in the playbook's unit, and under ``cost: time`` its
arrival time and speed profile (:mod:`rules.motion`); the bottleneck pair marked.

Read from a frame's recorded cost matrix (``FrameResult.cost``, robots × tasks), so the numbers
are the ones the assigner saw.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .motion import MotionLimits, speed_profile
from .planner import FrameResult
from .world import World

BOTTLENECK_TOLERANCE = 1e-9
"""A pair whose cost is this close to the frame's bottleneck is the bottleneck pair."""


@dataclass(frozen=True)
class RobotCost:
    """One assigned robot's share of the assignment.

    Attributes:
        robot: The robot's id.
        key: Its task key.
        role: The task's role.
        cost: Its cost in ``unit`` (metres; seconds to stop on the point under ``cost: time``).
        unit: ``m`` or ``s``.
        distance: Straight-line distance to the task point, metres (None when the world is
            not known and the cost is a time).
        bottleneck: This pair is the longest trip (the one the assigner minimised).
        profile: Under ``cost: time``: how the robot gets there (see
            :func:`rules.motion.speed_profile`); None under ``cost: distance``.
    """

    robot: int
    key: str
    role: str
    cost: float
    unit: str
    distance: float | None
    bottleneck: bool
    profile: str | None = None

    @property
    def text(self) -> str:
        """What ``rolecall analyze`` prints after the robot's task (see :func:`cost_text`)."""
        return cost_text(self.describe())

    def describe(self) -> dict[str, Any]:
        """JSON-ready data (``arrival`` and ``profile`` are None under ``cost: distance``)."""
        return {
            "robot": self.robot,
            "key": self.key,
            "role": self.role,
            "cost": round(self.cost, 6),
            "unit": self.unit,
            "distance": None if self.distance is None else round(self.distance, 6),
            "arrival": round(self.cost, 6) if self.unit == "s" else None,
            "profile": self.profile,
            "bottleneck": self.bottleneck,
        }


def cost_text(d: dict[str, Any]) -> str:
    """One robot's cost from :meth:`RobotCost.describe`'s data, as ``analyze`` prints it:
    ``cost 2.10 m`` or ``arrives in 1.20 s (2.10 m; from rest: up to 2.5 m/s, brake)``,
    then `` · bottleneck`` for the bottleneck pair."""
    if d["unit"] == "s":
        how = [f"{d['distance']:.2f} m"] if d["distance"] is not None else []
        how += [d["profile"]] if d["profile"] else []
        out = f"arrives in {d['cost']:.2f} s" + (f" ({'; '.join(how)})" if how else "")
    else:
        out = f"cost {d['cost']:.2f} m"
    return out + (" · bottleneck" if d["bottleneck"] else "")


def robot_costs(
    frame: FrameResult, world: World | None = None, limits: MotionLimits | None = None
) -> list[RobotCost]:
    """Each assigned robot's cost, by robot id (the keeper, outside the assignment, is not).

    Args:
        frame: The frame (its ``cost`` matrix and ``agents``).
        world: The world the frame was decided on (in the frame's coordinates: the one given
            to :meth:`Planner.step`), for distances and profiles; None: distances from the
            cost under ``cost: distance``, and no profile.
        limits: The analysed team's motion limits (the playbook's ``motion[team]``), for the
            profile under ``cost: time``.
    """
    cost = frame.cost
    if cost is None or not frame.assignment:
        return []
    rows = {rid: i for i, rid in enumerate(frame.agents)}
    tasks = {t.key: (j, t) for j, t in enumerate(frame.tasks)}
    team = None if world is None else (world.us if frame.team == "us" else world.them)
    out = []
    for rid, key in sorted(frame.assignment.items()):
        if rid not in rows or key not in tasks:
            continue
        j, task = tasks[key]
        c = float(cost[rows[rid], j])
        robot = None if team is None else team.robot(rid)
        dist: float | None = c if frame.cost_unit == "m" else None
        if robot is not None:
            dist = robot.pos.dist(task.point)
        profile = None
        if frame.cost_unit == "s" and robot is not None and limits is not None:
            profile = speed_profile(
                (robot.pos.x, robot.pos.y),
                (robot.vel.x, robot.vel.y),
                (task.point.x, task.point.y),
                limits,
            )
        top = abs(c - frame.bottleneck) <= BOTTLENECK_TOLERANCE
        out.append(RobotCost(rid, key, task.role, c, frame.cost_unit, dist, top, profile))
    return out
