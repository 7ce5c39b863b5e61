"""Timeline data: what hysteresis did over the recorded frames (pure; arrays for uPlot)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .history import FrameRecord, records_of
from .world_edits import TeamName


@dataclass(frozen=True)
class ScoreSeries:
    """Per-frame scores of one team's planner.

    Attributes:
        x: Frame numbers.
        optimal: Bottleneck of the optimal assignment in each frame.
        held: Bottleneck of the assignment actually used (hysteresis may keep an older one).
        band: ``optimal + margin``: the held bottleneck stays below it unless the planner switches.
        switched: 0.95 where the assignment switched, NaN elsewhere (markers on a 0-1 scale).
        held_back: 0.85 where hysteresis kept the old pairing over a better one, else NaN.
    """

    x: np.ndarray
    optimal: np.ndarray
    held: np.ndarray
    band: np.ndarray
    switched: np.ndarray
    held_back: np.ndarray

    @property
    def switch_count(self) -> int:
        return int(np.count_nonzero(~np.isnan(self.switched)))

    @property
    def held_count(self) -> int:
        return int(np.count_nonzero(~np.isnan(self.held_back)))


def _f(v: float) -> float:
    return v if np.isfinite(v) else float("nan")


def score_series(frames: Iterable[FrameRecord], team: TeamName, margin: float) -> ScoreSeries:
    """Scores of ``team`` over ``frames`` (frames without a result for ``team`` are skipped)."""
    rows = records_of(frames, team)
    n = len(rows)
    x = np.array([i for i, _ in rows], dtype=np.float64)
    optimal = np.array([_f(r.optimal_bottleneck) for _, r in rows], dtype=np.float64)
    held = np.array([_f(r.bottleneck) for _, r in rows], dtype=np.float64)
    switched = np.full(n, np.nan)
    held_back = np.full(n, np.nan)
    for k, (_, r) in enumerate(rows):
        if r.switched:
            switched[k] = 0.95
        if r.held:
            held_back[k] = 0.85
    # Scores must be finite for uPlot's auto range (a frame without tasks scores 0).
    optimal = np.nan_to_num(optimal, nan=0.0)
    held = np.nan_to_num(held, nan=0.0)
    return ScoreSeries(x, optimal, held, optimal + margin, switched, held_back)


@dataclass(frozen=True)
class RoleSeries:
    """Each robot's role over time as a role index (``roles[i]``); NaN when the robot had none.

    Attributes:
        x: Frame numbers.
        roles: Role names; the y value ``i`` means ``roles[i]``.
        robots: Robot ids, one series each.
        values: ``len(robots)`` arrays of role indices.
        changes: Number of role changes per robot.
    """

    x: np.ndarray
    roles: list[str]
    robots: list[int]
    values: list[np.ndarray]
    changes: dict[int, int]


def role_series(
    frames: Iterable[FrameRecord], team: TeamName, role_order: Sequence[str]
) -> RoleSeries:
    """Roles of ``team``'s robots over ``frames``, with roles numbered in ``role_order``."""
    rows = records_of(frames, team)
    roles = list(role_order)
    for _, r in rows:
        for name in r.roles.values():
            if name not in roles:
                roles.append(name)
    index = {name: i for i, name in enumerate(roles)}
    robots = sorted({int(rid) for _, r in rows for rid in r.roles})
    x = np.array([i for i, _ in rows], dtype=np.float64)
    values = []
    changes: dict[int, int] = {}
    for rid in robots:
        v = np.array(
            [float(index[r.roles[rid]]) if rid in r.roles else np.nan for _, r in rows],
            dtype=np.float64,
        )
        values.append(v)
        finite = v[~np.isnan(v)]
        changes[rid] = int(np.count_nonzero(np.diff(finite))) if len(finite) > 1 else 0
    return RoleSeries(x, roles, robots, values, changes)
