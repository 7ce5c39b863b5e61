"""Time to reach: how long a robot needs to stop on a point, from where it is and how it moves.

The cost model behind ``assignment: {cost: time}`` (see ``rules/README.md``). Pure numpy, one
call for the whole robots × points matrix.

The profile (bang-bang / trapezoidal, as TIGERs' and UBC's trajectory planners use). In one
dimension, with speed limit ``V`` and acceleration limit ``A`` (the same for speeding up and
braking), the fastest way from distance ``s`` and speed ``u`` (toward the point) to rest on the
point is: brake to 0 first if moving away, or if the point is closer than the stopping
distance ``u²/2A`` (then come back); brake to ``V`` if faster than ``V``; then accelerate at
``A``, cruise at ``V`` if the distance allows, and brake at ``A`` to stop exactly on the point.
From rest that is ``2·sqrt(s/A)`` while ``s <= V²/A`` (triangular: the robot never reaches
``V``) and ``s/V + V/A`` beyond (trapezoidal: accelerate, cruise, brake).

In two dimensions (the model, stated). The motion is split along the straight line to the point
and across it. The robot's velocity has a component ``u`` along the line (positive toward the
point) and ``w`` across it, which must be cancelled (the robot brakes sideways and comes back to
the line). The limits are shared between the two axes as TIGERs' 2-D bang-bang trajectories do:
``V cos α, A cos α`` along and ``V sin α, A sin α`` across, so the combined speed and
acceleration never exceed ``V`` and ``A`` (speeds above a limit are only ever reduced). For one
``α`` the time is the larger of the two 1-D times (the along time grows with ``α``, the across
time shrinks). The model takes the least over 16 values of ``α`` (``0, π/32, ..., 15π/32``) and
one more, interpolated where the two times cross. Every time is therefore that of a trajectory
the robot can fly within its limits: an upper bound on the time-optimal 2-D trajectory, exact
for a robot at rest or moving along the line (``α = 0``). On random field situations it is
within 0.5 % of the best ``α`` for 99 % of the pairs (at most about 5 %; ``tests/test_motion.py``
measures it). Obstacles, rotation and the robot's shape are
ignored, as in the distance model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MAX_ACCELERATION", "MAX_SPEED", "MotionLimits", "stop_time", "time_to_reach"]

MAX_SPEED: Final = 10.0
"""Largest ``max_speed`` accepted, m/s (SSL robots drive at most 3-5 m/s)."""
MAX_ACCELERATION: Final = 50.0
"""Largest ``max_acceleration`` accepted, m/s²."""

_SPLITS: Final = 16  # α = 0, π/32, ..., 15π/32: the splits between along and across
_SIN: Final = np.sin(np.pi / 2 * np.arange(_SPLITS) / _SPLITS).reshape(-1, 1, 1)
_COS: Final = np.sqrt(1.0 - _SIN**2)
_SQRT2: Final = math.sqrt(2.0)


@dataclass(frozen=True)
class MotionLimits:
    """A team's declared robot limits.

    Attributes:
        max_speed: Top speed, m/s (``0 < max_speed <= 10``).
        max_acceleration: Largest acceleration and braking, m/s² (``0 < ... <= 50``).
    """

    max_speed: float = 3.0
    max_acceleration: float = 3.0

    def __post_init__(self) -> None:
        for name, value, top in (
            ("max_speed", self.max_speed, MAX_SPEED),
            ("max_acceleration", self.max_acceleration, MAX_ACCELERATION),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= top):
                raise ValueError(f"{name} must be a number in (0, {top:g}], got {value!r}")


def stop_time(
    distance: ArrayLike, speed: ArrayLike, *, max_speed: ArrayLike, max_acceleration: ArrayLike
) -> NDArray[np.float64]:
    """Least time to come to rest on a point in one dimension (the module's profile), seconds.

    Args:
        distance: How far the point is, metres (``>= 0``).
        speed: Velocity toward the point, m/s (negative: moving away).
        max_speed: Speed limit ``V`` (``>= 0``; 0 means the axis cannot move).
        max_acceleration: Acceleration and braking limit ``A`` (``>= 0``).

    Returns:
        The times, broadcast over the arguments; ``inf`` where a zero limit makes the point
        unreachable, 0 where the robot is already at rest on it.
    """
    s = np.asarray(distance, dtype=np.float64)
    u = np.asarray(speed, dtype=np.float64)
    v = np.asarray(max_speed, dtype=np.float64)
    a = np.asarray(max_acceleration, dtype=np.float64)
    ok = (v > 0.0) & (a > 0.0)
    safe_v, safe_a = np.where(ok, v, 1.0), np.where(ok, a, 1.0)
    t = _stop_time(s, u, safe_v, safe_a, 1.0 / safe_a)
    return np.where(ok, t, np.where((s == 0.0) & (u == 0.0), 0.0, np.inf))


def _stop_time(
    s: NDArray[np.float64],
    u: NDArray[np.float64],
    v: NDArray[np.float64] | float,
    a: NDArray[np.float64] | float,
    inv_a: NDArray[np.float64] | float,
) -> NDArray[np.float64]:
    """:func:`stop_time` for positive limits (``inv_a = 1 / a``), with few array operations.

    Two candidates, one chosen. *Brake first* (moving away, or the point inside the stopping
    distance ``u²/2A``): brake to rest in ``|u|/A``, which leaves the robot at rest
    ``s_b = |s - u|u|/2A|`` from the point. *Go*: brake to ``u' = min(u, V)`` if faster,
    leaving ``s' = s - (u² - u'²)/2A``; then the time is
    ``(2 min(peak, V) - u')/A + max(0, s' - (2V² - u'²)/2A)/V`` with
    ``peak = sqrt(A s' + u'²/2)`` (triangular when ``peak <= V``, else the cruise term).
    """
    half_inv_a = 0.5 * inv_a
    uu = u * np.abs(u)
    sb = s - uu * half_inv_a  # < 0 exactly when the point is inside the stopping distance
    brake = (u < 0.0) | (sb < 0.0)
    # brake first: at rest |sb| away
    sb = np.abs(sb)
    t_brake = (np.abs(u) + 2.0 * np.minimum(np.sqrt(a * sb), v)) * inv_a + np.maximum(
        sb - v * v * inv_a, 0.0
    ) / v
    # go: u' = min(u, V)
    u1 = np.minimum(u, v)
    s1 = s - (u * u - u1 * u1) * half_inv_a
    peak = np.sqrt(np.maximum(a * s1 + 0.5 * u1 * u1, 0.0))
    t_go = (u - 2.0 * u1 + 2.0 * np.minimum(peak, v)) * inv_a + np.maximum(
        s1 - (2.0 * v * v - u1 * u1) * half_inv_a, 0.0
    ) / v
    return np.where(brake, t_brake, t_go)


def time_to_reach(
    positions: ArrayLike,
    velocities: ArrayLike,
    targets: ArrayLike,
    limits: MotionLimits,
) -> NDArray[np.float64]:
    """Seconds each robot needs to stop on each target point (the module's 2-D model).

    Args:
        positions: ``(m, 2)`` robot positions, metres.
        velocities: ``(m, 2)`` robot velocities, m/s.
        targets: ``(n, 2)`` points, metres.
        limits: The robots' declared speed and acceleration.

    Returns:
        ``(m, n)`` matrix of times in seconds (finite, ``>= 0``).

    Raises:
        ValueError: On wrong shapes or non-finite inputs.

    Example:
        >>> time_to_reach([[0, 0]], [[0, 0]], [[3, 0]], MotionLimits(3.0, 3.0)).round(3)
        array([[2.]])
    """
    p = _points(positions, "positions")
    vel = _points(velocities, "velocities")
    t = _points(targets, "targets")
    if vel.shape != p.shape:
        raise ValueError(f"velocities have shape {vel.shape}, positions {p.shape}")
    dx = t[None, :, 0] - p[:, None, 0]
    dy = t[None, :, 1] - p[:, None, 1]
    dist = np.hypot(dx, dy)
    vx, vy = vel[:, None, 0], vel[:, None, 1]
    # unit vector to the target; on the target itself, along the robot's own motion
    here = dist == 0.0
    if here.any():
        speed = np.hypot(vx, vy)
        moving = speed > 0.0
        inv = 1.0 / np.where(moving, speed, 1.0)
        ex = np.where(here, np.where(moving, vx * inv, 1.0), dx / np.where(here, 1.0, dist))
        ey = np.where(here, np.where(moving, vy * inv, 0.0), dy / np.where(here, 1.0, dist))
    else:
        ex, ey = dx / dist, dy / dist
    along = vx * ex + vy * ey
    across = np.abs(vx * ey - vy * ex)
    vmax, amax = limits.max_speed, limits.max_acceleration
    if not across.any():  # at rest or moving along the line: alpha = 0, the plain profile
        return _stop_time(dist, along, vmax, amax, 1.0 / amax)
    # along the line: every split (cos > 0); across it: the splits with sin > 0 (sin = 0, no
    # sideways acceleration, only serves pairs with nothing to cancel)
    w = across
    t_along = _stop_time(dist, along, vmax * _COS, amax * _COS, 1.0 / (amax * _COS))
    t_across = _across_time(w, vmax * _SIN[1:], 1.0 / (amax * _SIN[1:]))
    gap = t_along[1:] - t_across  # increasing with the split: along slower, across faster
    best = np.maximum(t_along[1:], t_across).min(axis=0)
    # refine: where the two times cross between two splits, interpolate the split linearly
    k = np.minimum((gap < 0.0).sum(axis=0), _SPLITS - 2)  # first split with gap >= 0
    k0 = np.maximum(k - 1, 0)
    g0 = np.take_along_axis(gap, k0[None], axis=0)[0]
    g1 = np.take_along_axis(gap, k[None], axis=0)[0]
    sines = _SIN[1:, 0, 0]
    s0, s1 = sines[k0], sines[k]
    frac = np.clip(-g0 / np.where(g1 > g0, g1 - g0, 1.0), 0.0, 1.0)
    sin = np.where(k > 0, s0 + (s1 - s0) * frac, s1)
    cos = np.sqrt(1.0 - sin * sin)
    refined = np.maximum(
        _stop_time(dist, along, vmax * cos, amax * cos, 1.0 / (amax * cos)),
        _across_time(w, vmax * sin, 1.0 / (amax * sin)),
    )
    best = np.minimum(best, refined)
    return np.where(w > 0.0, best, np.minimum(best, t_along[0]))


def _across_time(
    w: NDArray[np.float64], v: NDArray[np.float64], inv_a: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``stop_time(0, -w)`` for positive limits: cancel a sideways speed ``w`` and come back.

    Braking takes ``w/A`` and drifts ``d = w²/2A``; coming back from rest takes ``2 sqrt(d/A)
    = sqrt(2) w/A`` while ``d <= V²/A`` (i.e. ``w <= sqrt(2) V``), else ``d/V + V/A``.
    """
    back = np.where(w * w <= 2.0 * v * v, _SQRT2 * w * inv_a, (0.5 * w * w / v + v) * inv_a)
    return w * inv_a + back


def _points(x: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2:
        arr = arr.reshape(0, 2) if arr.size == 0 else arr
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"{what} must have shape (k, 2), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite")
    return arr
