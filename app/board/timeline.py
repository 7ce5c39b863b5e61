"""Timeline data: what hysteresis did over the recorded frames (pure; arrays for uPlot)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ...assign import Hysteresis
from .history import FrameRecord, records_of
from .world_edits import TeamName

FRAME_LABEL = "frame"
TIME_LABEL = "time (s)"


@dataclass(frozen=True)
class ScoreSeries:
    """Per-frame scores of one team's planner.

    Attributes:
        x: Seconds or frame numbers (see :func:`frame_axis`).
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
    x_label: str = FRAME_LABEL

    @property
    def switch_count(self) -> int:
        return int(np.count_nonzero(~np.isnan(self.switched)))

    @property
    def held_count(self) -> int:
        return int(np.count_nonzero(~np.isnan(self.held_back)))


def frame_axis(frames: Sequence[FrameRecord]) -> tuple[np.ndarray, str]:
    """The x values of ``frames`` and their axis label.

    Seconds (the sequence's, the match's or the live feed's clock: the Time slider's numbers)
    when the frames' times run forward over a span; frame numbers otherwise (edits on a still
    board all share one time). The charts pass :func:`current_run`, so a sequence that looped
    shows its latest loop in seconds.
    """
    times = np.array([f.time for f in frames], dtype=np.float64)
    if len(times) >= 2 and np.all(np.isfinite(times)):
        steps = np.diff(times)
        if np.all(steps >= 0.0) and times[-1] > times[0]:
            return times, TIME_LABEL
    return np.array([f.index for f in frames], dtype=np.float64), FRAME_LABEL


def current_run(frames: Sequence[FrameRecord]) -> list[FrameRecord]:
    """The frames since the clock last ran back (a sequence that looped, a seek back, a log
    cut): one run of time, so no chart line joins the end of one loop to the start of the next.
    """
    times = [f.time for f in frames]
    start = 0
    for k in range(1, len(times)):
        if times[k] < times[k - 1]:
            start = k
    return list(frames[start:])


def _f(v: float) -> float:
    return v if np.isfinite(v) else float("nan")


def score_series(frames: Iterable[FrameRecord], team: TeamName, margin: float) -> ScoreSeries:
    """Scores of ``team`` over ``frames`` (frames without a result for ``team`` are skipped)."""
    frames = current_run([f for f in frames if team in f.teams])
    rows = records_of(frames, team)
    n = len(rows)
    x, x_label = frame_axis(frames)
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
    return ScoreSeries(x, optimal, held, optimal + margin, switched, held_back, x_label)


@dataclass(frozen=True)
class RoleLanes:
    """Each robot's roles over time: one lane per robot, drawn in the colour of its role.

    A lane is made of one series per (robot, role): the robot's id where it had that role,
    NaN elsewhere. A series also holds the frame where the robot's next role starts, so
    that every stretch, even one frame long, is drawn up to where the next one begins.

    Attributes:
        x: Seconds or frame numbers (see :func:`frame_axis`).
        robots: Robot ids (each lane sits at y = its id).
        series: ``(robot id, role, values)`` per series, ordered by robot then role.
        changes: Number of role changes per robot.
    """

    x: np.ndarray
    robots: list[int]
    series: list[tuple[int, str, np.ndarray]]
    changes: dict[int, int]
    x_label: str = FRAME_LABEL

    @property
    def roles(self) -> list[str]:
        """The roles that appear, in order of first appearance in ``series``."""
        return list(dict.fromkeys(role for _, role, _ in self.series))

    def compacted(self) -> RoleLanes:
        """The same lanes drawn from the frames where a role changes, and no others.

        A lane is flat between changes, so the chart loses nothing: every stretch still runs
        from its first frame to where the next begins. What goes to the page is a few points
        per change instead of one per frame for each of the lanes' series (the page redraws
        the chart while the board plays, and its cost grows with the points).
        """
        n = len(self.x)
        if n <= 2 or not self.series:
            return self
        values = np.stack([v for _, _, v in self.series])
        shown = ~np.isnan(values)
        # A frame is kept where any series starts or stops, and the frame before it (so a
        # stretch's last frame and the next one's first are both drawn), with both ends.
        edge = np.any(shown[:, 1:] != shown[:, :-1], axis=0)
        keep = np.zeros(n, dtype=bool)
        keep[0] = keep[-1] = True
        keep[1:] |= edge
        keep[:-1] |= edge
        if keep.all():
            return self
        series = [(rid, role, v[keep]) for rid, role, v in self.series]
        return RoleLanes(self.x[keep], self.robots, series, self.changes, self.x_label)


def role_lanes(frames: Iterable[FrameRecord], team: TeamName) -> RoleLanes:
    """The role lanes of ``team``'s robots over ``frames``."""
    frames = current_run([f for f in frames if team in f.teams])
    rows = records_of(frames, team)
    n = len(rows)
    x, x_label = frame_axis(frames)
    robots = sorted({int(rid) for rid in set().union(*(r.roles for _, r in rows))})
    series: list[tuple[int, str, np.ndarray]] = []
    changes: dict[int, int] = {}
    for rid in robots:
        held = [r.roles.get(rid) for _, r in rows]
        order = [role for role in dict.fromkeys(held) if role is not None]  # first seen first
        code: dict[str | None, int] = {role: i for i, role in enumerate(order)}
        code[None] = -1
        codes = np.fromiter(map(code.__getitem__, held), dtype=np.intp, count=n)
        # A stretch also covers the frame where the robot's next role starts (not where it
        # has none), so that a stretch of one frame still draws up to the next.
        after = np.full(n, -1, dtype=np.intp)
        after[1:] = np.where((codes[1:] >= 0) & (codes[1:] != codes[:-1]), codes[:-1], -1)
        for i, role in enumerate(order):
            v = np.full(n, np.nan)
            v[(codes == i) | (after == i)] = rid
            series.append((rid, role, v))
        shown = codes[codes >= 0]
        changes[rid] = int(np.count_nonzero(shown[1:] != shown[:-1]))
    return RoleLanes(x, robots, series, changes, x_label)


SWITCH_MARK = 0.75
"""Where another method's switch markers sit on the score chart's 0-1 event scale."""


class MethodSwitches:
    """Another assignment method's switches over the recorded frames (the Timeline's
    *Compare with* markers), under the same margin, computed once per frame.

    Each frame's recorded agents, tasks and cost matrix run through an
    :class:`rolecall.assign.Hysteresis` with that method, in frame order, so the markers say
    where a team running that method would have switched. Frames already seen keep their
    answer; a new method, margin, team or switch starts again from the oldest frame shown.
    """

    def __init__(self) -> None:
        self._key: tuple[object, ...] | None = None
        self._flags: dict[int, bool] = {}
        self._last = -1
        self._hysteresis: Hysteresis | None = None

    def series(
        self,
        frames: Sequence[FrameRecord],
        team: TeamName,
        method: str,
        margin: float,
        *,
        enabled: bool = True,
    ) -> np.ndarray:
        """:data:`SWITCH_MARK` where ``method`` switched, NaN elsewhere (one per frame with a
        result for ``team``, as :func:`score_series`)."""
        rows = records_of(frames, team)
        key = (team, method, margin, enabled)
        seen = all(i in self._flags for i, _ in rows if i <= self._last)
        if key != self._key or not seen or self._hysteresis is None:
            self._key = key
            self._flags = {}
            self._last = -1
            self._hysteresis = Hysteresis(margin=margin, method=method, enabled=enabled)
        h = self._hysteresis
        for i, r in rows:
            if i > self._last:
                step = h.update(r.agents, r.tasks, r.cost)
                self._flags[i] = step.switched
                self._last = i
        keep = {i for i, _ in rows}
        self._flags = {i: v for i, v in self._flags.items() if i in keep}
        out = np.full(len(rows), np.nan)
        for k, (i, _) in enumerate(rows):
            if self._flags.get(i):
                out[k] = SWITCH_MARK
        return out
