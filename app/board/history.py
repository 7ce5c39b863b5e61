"""Frames and the timeline's history: what each frame decided, kept in bounded memory.

A :class:`Frame` holds everything one frame computed (the board draws the last one). The
timeline does not need all of it: :class:`History` keeps a compact :class:`FrameRecord` per
frame (scores, roles, and the cost matrices that let the hysteresis be replayed with another
margin at once), bounded both by the number of frames and by their size in bytes, whatever
the frames hold: task keys are kept as fixed-size numbers, dropped tasks and messages not at
all.
"""

from __future__ import annotations

import sys
from collections import deque
from collections.abc import Hashable, Iterable, Iterator, Mapping
from dataclasses import dataclass, replace

import numpy as np

from ...rules import FrameResult, Planner, World
from ...rules.sslrules.inplay import PlayState
from .world_edits import TeamName

HISTORY_LENGTH = 600
"""Frames the timeline keeps at most."""
HISTORY_BYTES = 32 * 1024 * 1024
"""Bytes the timeline's records may take at most, estimated per record (see ``nbytes``)."""


@dataclass(frozen=True)
class Frame:
    """One processed frame: the world and what each analysed team's planner made of it.

    Attributes:
        index: Running frame number.
        time: Sequence time in seconds (0 when not playing a sequence).
        world: The (sanitised) world that was analysed.
        results: The planner's result per analysed team (``"us"``/``"them"``).
        errors: Run-time rule errors and planner failures, as text with file:line:col.
        analysis_ms: Time spent in the planners.
    """

    index: int
    time: float
    world: World
    results: Mapping[TeamName, FrameResult]
    errors: tuple[str, ...]
    analysis_ms: float


@dataclass(frozen=True)
class TeamRecord:
    """What one team's planner decided in one frame, in the timeline's compact form.

    Attributes:
        agents: Ids of the robots the assigner saw (rows of ``cost``).
        tasks: Task identities (columns of ``cost``): a fixed-size number per task key, so
            that a key of any length costs 8 bytes and hysteresis can still follow it.
        task_roles: The role of each task.
        cost: The frame's cost matrix, ``len(agents) × len(tasks)``.
        fixed_roles: Roles outside the assignment (the keeper's).
        idle_role: Role of a robot the assigner left without a task.
        roles: Robot id → role as the board showed it.
        optimal_bottleneck: Bottleneck of the frame's optimum.
        bottleneck: Bottleneck of the assignment executed.
        switched: The assignment switched to the optimum.
        held: Hysteresis kept the current pairs over a better optimum.
        cost_unit: Unit of the scores and the cost matrix: ``"m"``, or ``"s"`` under
            ``cost: time``.
    """

    agents: tuple[int, ...]
    tasks: tuple[int, ...]
    task_roles: tuple[str, ...]
    cost: np.ndarray
    fixed_roles: Mapping[int, str]
    idle_role: str
    roles: Mapping[int, str]
    optimal_bottleneck: float
    bottleneck: float
    switched: bool
    held: bool
    cost_unit: str = "m"

    @property
    def nbytes(self) -> int:
        """Estimated memory of this record (arrays, tuples, dict entries and strings)."""
        strings = sum(sys.getsizeof(s) for s in {*self.task_roles, *self.roles.values()})
        strings += sum(sys.getsizeof(s) for s in self.fixed_roles.values())
        entries = len(self.agents) + len(self.tasks) + len(self.task_roles)
        entries += 3 * (len(self.roles) + len(self.fixed_roles))
        return 400 + int(self.cost.nbytes) + 8 * entries + strings + sys.getsizeof(self.idle_role)


@dataclass(frozen=True)
class FrameRecord:
    """One frame in the timeline.

    Attributes:
        index: The frame's running number.
        time: Sequence time in seconds.
        world: The world analysed (its size is counted in ``nbytes``).
        teams: Per analysed team, what its planner decided.
        play: Whose position rules held (the ball in play or not, from our point of view), as
            the board tracked it; None when no planner reported it.
    """

    index: int
    time: float
    world: World
    teams: Mapping[TeamName, TeamRecord]
    play: PlayState | None = None

    @property
    def nbytes(self) -> int:
        robots = len(self.world.us.all_robots) + len(self.world.them.all_robots)
        return 600 + 240 * robots + sum(t.nbytes for t in self.teams.values())


def task_identity(key: str) -> int:
    """A fixed-size stand-in for a task key (stable within the process; keys of any length)."""
    return hash(key)


def team_record(result: FrameResult, idle_role: str) -> TeamRecord:
    """The compact record of one planner result."""
    agents = tuple(int(a) for a in result.agents)
    cost = result.cost if result.cost is not None else np.zeros((len(agents), len(result.tasks)))
    return TeamRecord(
        agents=agents,
        tasks=tuple(task_identity(t.key) for t in result.tasks),
        task_roles=tuple(sys.intern(t.role) for t in result.tasks),
        cost=np.array(cost, dtype=np.float64, copy=True),
        fixed_roles={int(r): sys.intern(v) for r, v in result.roles.items() if r not in agents},
        idle_role=sys.intern(idle_role),
        roles={int(r): sys.intern(v) for r, v in result.roles.items()},
        optimal_bottleneck=float(result.optimal_bottleneck),
        bottleneck=float(result.bottleneck),
        switched=bool(result.switched),
        held=bool(result.held),
        cost_unit=sys.intern(result.cost_unit),
    )


def frame_record(frame: Frame, idle_roles: Mapping[TeamName, str]) -> FrameRecord:
    """The compact record of ``frame`` (``idle_roles``: each team's idle role then)."""
    teams = {
        team: team_record(result, idle_roles.get(team, "idle"))
        for team, result in frame.results.items()
    }
    play = next((r.play for r in frame.results.values() if r.play is not None), None)
    return FrameRecord(frame.index, frame.time, frame.world, teams, play)


class History:
    """The timeline's frames, oldest first, bounded by count and by estimated size.

    Args:
        max_frames: Frames kept at most.
        max_bytes: Total ``nbytes`` of the kept records at most; the oldest go first.
    """

    def __init__(self, *, max_frames: int = HISTORY_LENGTH, max_bytes: int = HISTORY_BYTES):
        if max_frames < 1 or max_bytes < 1:
            raise ValueError("the history needs room for at least one frame")
        self.max_frames = max_frames
        self.max_bytes = max_bytes
        self._records: deque[FrameRecord] = deque()
        self._nbytes = 0

    def append(self, record: FrameRecord) -> None:
        """Adds ``record``, dropping the oldest records while over either bound."""
        self._records.append(record)
        self._nbytes += record.nbytes
        while self._records and (
            len(self._records) > self.max_frames or self._nbytes > self.max_bytes
        ):
            self._nbytes -= self._records.popleft().nbytes

    def replace_last(self, record: FrameRecord) -> None:
        """Puts ``record`` in the newest record's place (appends to an empty history)."""
        if self._records:
            self._nbytes -= self._records.pop().nbytes
        self.append(record)

    def clear(self) -> None:
        self._records.clear()
        self._nbytes = 0

    @property
    def nbytes(self) -> int:
        """Estimated memory the kept records take."""
        return self._nbytes

    def replace_team(self, team: TeamName, records: Iterable[TeamRecord | None]) -> None:
        """Replaces ``team``'s part of every kept record (after a replay), oldest first."""
        new: deque[FrameRecord] = deque()
        for rec, tr in zip(self._records, records, strict=True):
            new.append(rec if tr is None else replace(rec, teams={**rec.teams, team: tr}))
        self._records = new
        self._nbytes = sum(r.nbytes for r in new)

    def __iter__(self) -> Iterator[FrameRecord]:
        return iter(tuple(self._records))

    def __len__(self) -> int:
        return len(self._records)

    def __getitem__(self, i: int) -> FrameRecord:
        return self._records[i]


def replay(
    history: History,
    team: TeamName,
    planner: Planner,
    keys: Iterable[Hashable] = (),
) -> int:
    """Re-runs ``planner``'s assignment hysteresis over ``team``'s recorded cost matrices.

    The planner's current margin and hysteresis switch apply; the records' held bottleneck,
    switches and roles are rewritten to what those settings decide, and the planner ends
    holding what the last frame held, so the next live frame continues from there.

    Args:
        history: The recorded frames.
        team: Whose records.
        planner: The team's planner (left holding the last frame's pairs).
        keys: The task keys the next live frame will use (the last frame's): the records keep
            a number per key (:func:`task_identity`), and the planner must end up holding the
            keys themselves, or the next frame would find none of its pairs held.

    Returns:
        The number of frames replayed.
    """
    named = {task_identity(str(k)): k for k in keys}
    rows = [rec.teams.get(team) for rec in history]

    def tasks_of(r: TeamRecord) -> tuple[Hashable, ...]:
        return tuple(named.get(i, i) for i in r.tasks)

    steps = iter(planner.replay([(r.agents, tasks_of(r), r.cost) for r in rows if r is not None]))
    new: list[TeamRecord | None] = []
    for r in rows:
        if r is None:
            new.append(None)
            continue
        step = next(steps)
        role_of = dict(zip(tasks_of(r), r.task_roles, strict=True))
        roles: dict[int, str] = dict(r.fixed_roles)
        for rid in r.agents:
            task = step.assignment.get(rid)
            roles[rid] = r.idle_role if task is None else role_of[task]
        new.append(
            replace(
                r,
                roles=dict(sorted(roles.items())),
                bottleneck=float(step.bottleneck),
                optimal_bottleneck=float(step.optimal_bottleneck),
                switched=bool(step.switched),
                held=bool(step.held),
            )
        )
    history.replace_team(team, new)
    return sum(r is not None for r in rows)


def records_of(frames: Iterable[FrameRecord], team: TeamName) -> list[tuple[int, TeamRecord]]:
    """``(frame index, team record)`` for the frames with a result for ``team``."""
    return [(f.index, f.teams[team]) for f in frames if team in f.teams]


__all__ = [
    "HISTORY_BYTES",
    "HISTORY_LENGTH",
    "Frame",
    "FrameRecord",
    "History",
    "TeamRecord",
    "frame_record",
    "records_of",
    "replay",
    "team_record",
]
