"""The frozen records a frame makes by the dozen write their fields themselves (faster than
the generated __init__): each must still take exactly its fields, in order, with the same
defaults, and stay frozen, equal by value and hashable."""

from __future__ import annotations

import dataclasses
import inspect

import pytest
from rolecall.assign.hysteresis import HysteresisStep
from rolecall.rules.analyzer import TaskInfo
from rolecall.rules.geometry import Vec
from rolecall.rules.legal import Move
from rolecall.rules.shapes import Both, Box, Capsule, Disc, HalfPlane, Outside
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import Target, Violation, Zone
from rolecall.rules.world import Ball, Robot, Team, World

RECORDS = [Both, Box, Capsule, Disc, HalfPlane, Outside, Move, Zone, Target, Violation]
RECORDS += [TaskInfo, HysteresisStep, PlayState, Robot, Team, Ball, World]


@pytest.mark.parametrize("cls", RECORDS, ids=lambda c: c.__name__)
def test_the_constructor_takes_the_fields_with_their_defaults(cls: type) -> None:
    params = list(inspect.signature(cls.__init__).parameters.values())[1:]
    fields = [f for f in dataclasses.fields(cls) if f.init]
    assert [p.name for p in params] == [f.name for f in fields]
    for p, f in zip(params, fields, strict=True):
        missing = p.default is inspect.Parameter.empty
        assert missing == (f.default is dataclasses.MISSING), f.name
        if not missing:
            assert p.default == f.default, f.name


def test_records_stay_frozen_equal_by_value_and_rebuildable() -> None:
    disc = Disc(1.0, 2.0, 0.5)
    assert disc == Disc(cx=1.0, cy=2.0, radius=0.5) and hash(disc) == hash(Disc(1.0, 2.0, 0.5))
    with pytest.raises(dataclasses.FrozenInstanceError):
        disc.cx = 3.0  # type: ignore[misc]
    move = Move("marker:3", Vec(0.0, 0.0), Vec(1.0, 0.0), ("ball_distance",))
    assert move.robot is None and move.found is True
    assert dataclasses.replace(move, robot=4) == Move(
        "marker:3", Vec(0.0, 0.0), Vec(1.0, 0.0), ("ball_distance",), 4, True
    )
    assert Box(0.0, 1.0, 0.0, 1.0).radius == 0.0
    assert repr(TaskInfo("k", "r", Vec(0.0, 1.0), 2)) == (
        "TaskInfo(key='k', role='r', point=Vec(x=0.0, y=1.0), priority=2)"
    )


def test_world_records_stay_frozen_and_replace_recomputes_a_teams_available_robots() -> None:
    out = Robot(2, Vec(1.0, 0.0), available=False)
    team = Team("blue", 1, (Robot(1, Vec(0.0, 0.0)), out))
    assert [r.id for r in team.robots] == [1]
    back = dataclasses.replace(team, all_robots=(Robot(1, Vec(0.0, 0.0)), Robot(2, Vec(1, 0))))
    assert [r.id for r in back.robots] == [1, 2]  # derived from the new robots, not copied
    world = World(us=team, ball=Ball(Vec(0.5, 0.5)))
    assert world == World(us=team, ball=Ball(Vec(0.5, 0.5))) and hash(world) == hash(
        World(us=team, ball=Ball(Vec(0.5, 0.5)))
    )
    assert world.them == Team("blue") == World().them and world.placement is None
    for record, name in ((out, "pos"), (team, "color"), (world.ball, "vel"), (world, "us")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(record, name, None)
    assert world.mirrored().mirrored() == world
