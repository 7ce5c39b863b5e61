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
within 0.5 % of the best ``α`` for 99 % of the pairs (at most about 5 %;
``tests/rules/test_motion.py`` measures it). Obstacles, rotation and the robot's shape are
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
_SIN: Final = np.sin(np.pi / 2 * np.arange(_SPLITS) / _SPLITS).reshape(-1, 1)
_SIN_FLAT: Final = _SIN[1:, 0]  # the splits with sin > 0
# By k, the number of splits before the crossing (0..15): the interpolation's ends
# _SIN_FLAT[max(k - 1, 0)] and _SIN_FLAT[min(k, 14)], and whether k is strictly inside.
_SIN_LO: Final = _SIN_FLAT[np.maximum(np.arange(_SPLITS) - 1, 0)]
_SIN_HI: Final = _SIN_FLAT[np.minimum(np.arange(_SPLITS), _SPLITS - 2)]
_INSIDE: Final = (np.arange(_SPLITS) > 0) & (np.arange(_SPLITS) < _SPLITS - 1)
_COS: Final = np.sqrt(1.0 - _SIN**2)
_INV_COS: Final = 1.0 / _COS
_INV_SIN: Final = 1.0 / _SIN[1:]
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
    args = [np.asarray(x, dtype=np.float64) for x in (distance, speed, max_speed, max_acceleration)]
    shape = np.broadcast_shapes(*(x.shape for x in args))
    s, u, v, a = (np.broadcast_to(x, shape).ravel() for x in args)
    ok = (v > 0.0) & (a > 0.0)
    safe_v, safe_a = np.where(ok, v, 1.0), np.where(ok, a, 1.0)
    t = _stop_time(s, u, safe_v, safe_a, 1.0 / safe_a)
    return np.where(ok, t, np.where((s == 0.0) & (u == 0.0), 0.0, np.inf)).reshape(shape)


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
    The limits broadcast against ``s`` and ``u`` (a column of splits gives a grid).
    """
    half_inv_a = 0.5 * inv_a
    au = np.abs(u)
    sb = u * au  # then s - u|u|/2A: < 0 exactly when the point is inside the stopping distance
    sb *= half_inv_a
    np.subtract(s, sb, out=sb)
    brake = sb < 0.0
    brake |= u < 0.0
    # brake first: then at rest |sb| away
    np.abs(sb, out=sb)
    knee = v * v * inv_a  # distance from rest to rest at which the top speed is just reached
    t_brake = sb * inv_a
    np.sqrt(t_brake, out=t_brake)
    np.minimum(t_brake, v * inv_a, out=t_brake)
    t_brake *= 2.0
    au *= inv_a
    t_brake += au
    sb -= knee
    np.maximum(sb, 0.0, out=sb)
    sb /= v
    t_brake += sb
    # go: u' = min(u, V)
    u1 = np.minimum(u, v)
    h = u1 * u1
    h *= half_inv_a  # u'²/2A
    s1 = u * u
    s1 *= half_inv_a
    s1 -= h
    np.subtract(s, s1, out=s1)  # s' = s - (u² - u'²)/2A
    peak = s1 * a
    sb = np.multiply(a, h, out=sb)  # a * h (sb's room is free again)
    peak += sb
    np.maximum(peak, 0.0, out=peak)
    np.sqrt(peak, out=peak)
    np.minimum(peak, v, out=peak)
    peak -= u1
    peak *= 2.0
    peak += u
    peak *= inv_a
    s1 -= knee
    s1 += h
    np.maximum(s1, 0.0, out=s1)
    s1 /= v
    peak += s1
    return np.where(brake, t_brake, peak)


def _across_time(
    w: NDArray[np.float64], v: NDArray[np.float64] | float, inv_a: NDArray[np.float64] | float
) -> NDArray[np.float64]:
    """``stop_time(0, -w)`` for positive limits: cancel a sideways speed ``w`` and come back.

    Braking takes ``w/A`` and drifts ``d = w²/2A``; coming back from rest takes ``2 sqrt(d/A)
    = sqrt(2) w/A`` while ``d <= V²/A`` (``w <= sqrt(2) V``), else ``d/V + V/A``, which exceeds
    the former by ``(w - sqrt(2) V)²/2AV``: so the time is
    ``((1 + sqrt(2)) w + max(0, w - sqrt(2) V)²/2V) / A``, without a branch.
    """
    over = w - _SQRT2 * v
    np.maximum(over, 0.0, out=over)
    over *= over
    over /= 2.0 * v
    over += (1.0 + _SQRT2) * w
    over *= inv_a
    return over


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
    m, n = p.shape[0], t.shape[0]
    # points as complex numbers x + iy: the offset d, its length, and the velocity in the
    # frame of the line to the target, conj(d) v / |d| = along + i across
    zp, zt, zv = (np.ascontiguousarray(x).view(np.complex128)[:, 0] for x in (p, t, vel))
    d = (zt[None, :] - zp[:, None]).ravel()
    dist = np.abs(d)
    v = np.repeat(zv, n)
    if not dist.all():  # on the target itself: the line is the robot's own direction of motion
        here = dist == 0.0
        speed = np.abs(v)
        d = np.where(here, np.where(speed > 0.0, v, 1.0), d)
        q = np.conj(d) * v / np.abs(d)
    else:
        q = np.conj(d) * v  # not in place: numpy's in-place complex product rounds otherwise
        with np.errstate(invalid="ignore"):  # NaN input: reported below, on the result
            q /= dist
    along = q.real
    w = np.abs(q.imag)
    vmax, amax = limits.max_speed, limits.max_acceleration
    if not w.any():  # at rest or moving along the line: alpha = 0, the plain profile
        out = _stop_time(dist, along, vmax, amax, 1.0 / amax)
    else:
        out = _split_time(dist, along, w, vmax, amax)
    if not np.isfinite(out).all():
        raise ValueError("positions, velocities and targets must be finite")
    return out.reshape(m, n)


def _split_time(
    dist: NDArray[np.float64],
    along: NDArray[np.float64],
    w: NDArray[np.float64],
    vmax: float,
    amax: float,
) -> NDArray[np.float64]:
    """The least time over the splits ``α`` of the grid and one interpolated (flat arrays)."""
    # Limits scaled by c = cos α (or sin α) give the same time as the full limits on
    # distances and speeds divided by c (scale the trajectory by c), so every split is an
    # evaluation with scalar limits. Along: every split of the grid (cos > 0); across: the
    # splits with sin > 0 (sin = 0, no sideways acceleration, only serves pairs with nothing
    # to cancel).
    inv_a = 1.0 / amax
    # The split alpha = 0 (row 0) only serves pairs with nothing to cancel (w = 0): when
    # every pair has some, it is left out (the result is then ``best`` itself).
    at_rest = not w.all()
    inv_cos = _INV_COS if at_rest else _INV_COS[1:]
    t_along = _stop_time(dist * inv_cos, along * inv_cos, vmax, amax, inv_a)
    t_turning = t_along[1:] if at_rest else t_along  # the splits with sin > 0
    t_across = _across_time(w * _INV_SIN, vmax, inv_a)
    gap = t_turning - t_across  # grows with the split: along slower, across faster
    best = np.maximum(t_turning, t_across).min(axis=0)
    # refine: interpolate the split linearly where the two times cross (gap changes sign)
    neg = gap < 0.0
    k = neg.sum(axis=0)  # splits before the crossing
    g0 = np.where(neg, gap, -np.inf).max(axis=0)  # last negative gap (-inf: none)
    g1 = np.where(neg, np.inf, gap).min(axis=0)  # first non-negative gap (inf: none)
    inside = _INSIDE[k]  # 0 < k < _SPLITS - 1
    lo = _SIN_LO[k]  # _SIN_FLAT[max(k - 1, 0)]
    hi = _SIN_HI[k]  # _SIN_FLAT[min(k, _SPLITS - 2)]
    frac = np.ones_like(g0)  # -g0 / (g1 - g0) where inside, else 1
    np.divide(np.negative(g0), np.subtract(g1, g0), out=frac, where=inside)
    sin = lo + (hi - lo) * frac
    inv_cos = 1.0 / np.sqrt(1.0 - sin * sin)
    refined = _stop_time(dist * inv_cos, along * inv_cos, vmax, amax, inv_a)
    np.maximum(refined, _across_time(w / sin, vmax, inv_a), out=refined)
    np.minimum(best, refined, out=best)
    if not at_rest:
        return best
    return np.where(w > 0.0, best, np.minimum(best, t_along[0]))


def _points(x: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.size == 0:
        arr = arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{what} must have shape (k, 2), got {arr.shape}")
    return arr


def speed_profile(
    position: tuple[float, float],
    velocity: tuple[float, float],
    target: tuple[float, float],
    limits: MotionLimits,
) -> str:
    """The module's 1-D profile along the line to ``target``, in a coach's words.

    What the robot does on the way (the along-the-line part of :func:`time_to_reach`; a
    sideways speed it must cancel is named too), e.g. ``from rest: up to 3.0 m/s, cruise
    2.00 m, brake`` or ``brakes first (moving away at 1.0 m/s), then up to 2.1 m/s, brake``.

    Example:
        >>> speed_profile((0, 0), (0, 0), (5, 0), MotionLimits(3.0, 3.0))
        'from rest: up to 3.0 m/s, cruise 2.00 m, brake'
        >>> speed_profile((0, 0), (0, 0), (1, 0), MotionLimits(3.0, 3.0))
        'from rest: up to 1.7 m/s, brake'
    """
    dx, dy = target[0] - position[0], target[1] - position[1]
    s = math.hypot(dx, dy)
    vx, vy = velocity
    if s < 1e-9:
        u, w = math.hypot(vx, vy), 0.0
        if u < 1e-9:
            return "already there, at rest"
        s = 0.0
    else:
        u = (vx * dx + vy * dy) / s
        w = abs(vx * dy - vy * dx) / s
    vmax, a = limits.max_speed, limits.max_acceleration
    parts: list[str] = []
    if abs(u) < 1e-9:
        head = "from rest" if w < 1e-9 else ""  # moving only across the line
    elif u < 0.0 or s < u * u / (2 * a):
        why = f"moving away at {-u:.1f} m/s" if u < 0 else f"too fast to stop at {u:.1f} m/s"
        parts.append(f"brakes first ({why}), comes back")
        s, u = abs(s - u * abs(u) / (2 * a)), 0.0
        head = ""
    else:
        head = f"moving at {u:.1f} m/s toward it"
        if u > vmax:
            s -= (u * u - vmax * vmax) / (2 * a)
            u = vmax
            parts.append(f"slows to {vmax:.1f} m/s")
    peak = math.sqrt(a * s + u * u / 2)
    if peak <= vmax:
        parts.append(f"up to {peak:.1f} m/s, brake")
    else:
        cruise = s - (2 * vmax * vmax - u * u) / (2 * a)
        parts.append(f"up to {vmax:.1f} m/s, cruise {max(cruise, 0.0):.2f} m, brake")
    if w > 0.05:
        parts.append(f"cancels {w:.1f} m/s sideways")
    return (f"{head}: " if head else "") + ", ".join(parts)
