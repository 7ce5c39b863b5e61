"""The Timeline's role lanes, worked out with arrays, draw what the rule says frame by frame:
each robot's lane holds its id where it had the role, and a stretch reaches the frame where
the robot's next role starts (not a frame where it has none)."""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass

import numpy as np
import pytest
from rolecall.app.board.timeline import current_run, role_lanes

ROLES = ("defender", "marker", "supporter", "attacker", None)


@dataclass
class Record:
    roles: dict[int, str]


@dataclass
class FrameStub:
    index: int
    time: float
    teams: dict[str, Record]


def plain_lanes(
    frames: list[FrameStub], team: str
) -> tuple[list[int], list[tuple[int, str, list[float]]], dict[int, int]]:
    """The rule, one frame and one robot at a time."""
    rows = [f.teams[team] for f in current_run([f for f in frames if team in f.teams])]
    n = len(rows)
    robots = sorted({rid for r in rows for rid in r.roles})
    series: list[tuple[int, str, list[float]]] = []
    changes: dict[int, int] = {}
    for rid in robots:
        held = [r.roles.get(rid) for r in rows]
        lane: dict[str, list[float]] = {}
        for k, role in enumerate(held):
            if role is None:
                continue
            if role not in lane:
                lane[role] = [float("nan")] * n
            lane[role][k] = rid
            if k and held[k - 1] is not None and held[k - 1] != role:
                lane[held[k - 1]][k] = rid
        series += [(rid, role, values) for role, values in lane.items()]
        shown = [role for role in held if role is not None]
        changes[rid] = sum(a != b for a, b in itertools.pairwise(shown))
    return robots, series, changes


def history(rng: random.Random) -> list[FrameStub]:
    robots = rng.sample(range(12), rng.randint(0, 7))
    now = {rid: rng.choice(ROLES) for rid in robots}
    frames, t = [], 0.0
    for k in range(rng.randint(0, 60)):
        for rid in robots:
            if rng.random() < 0.25:
                now[rid] = rng.choice(ROLES)
        t = t - 1.0 if rng.random() < 0.05 else t + 1 / 60  # now and then the clock runs back
        roles = {rid: role for rid, role in now.items() if role is not None}
        teams = {"us": Record(roles)} if rng.random() < 0.95 else {}
        frames.append(FrameStub(k, t, teams))
    return frames


@pytest.mark.parametrize("seed", range(4))
def test_lanes_follow_the_rule_frame_by_frame(seed: int) -> None:
    rng = random.Random(seed)
    for _ in range(400):
        frames = history(rng)
        lanes = role_lanes(frames, "us")  # type: ignore[arg-type]
        robots, series, changes = plain_lanes(frames, "us")
        assert lanes.robots == robots and lanes.changes == changes
        assert [(rid, role) for rid, role, _ in lanes.series] == [(r, s) for r, s, _ in series]
        for (_, _, got), (_, _, want) in zip(lanes.series, series, strict=True):
            assert np.array_equal(got, np.array(want), equal_nan=True)
