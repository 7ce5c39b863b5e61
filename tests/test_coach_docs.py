"""What rules/README.md tells coaches about the field, the keeper, defense_edge and minimax."""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numpy as np
import pytest
from rolecall.assign import minimax_assignment
from rolecall.rules import (
    DIVISION_A,
    DIVISION_B,
    Location,
    Planner,
    Vec,
    load_playbook,
    parse_playbook,
    parse_scenario,
)
from rolecall.rules.expr import compile_expr
from rolecall.rules.testing.check import run_scenario
from rolecall.rules.world import FieldGeometry
from scipy.optimize import linear_sum_assignment

from tests.conftest import ROOT

DOC = (ROOT / "rules" / "README.md").read_text(encoding="utf-8")
LOC = Location("test", 1, 1)


def ev(text: str, **scope: object) -> object:
    return compile_expr(text, location=LOC, names=set(scope))(scope)


def section(title: str) -> str:
    start = DOC.index(title)
    end = DOC.find("\n## ", start + 1)
    return DOC[start : end if end > 0 else len(DOC)]


def test_the_field_table_is_what_field_gives() -> None:
    rows = re.findall(r"^\| `field\.(\w+)` \| ([^|]+) \| ([^|]+) \|", DOC, flags=re.M)
    assert len(rows) >= 16
    for name, a, b in rows:
        for f, cell in ((DIVISION_A, a), (DIVISION_B, b)):
            got = ev(f"field.{name}", field=f)
            want = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", cell)]
            if isinstance(got, Vec):
                assert (got.x, got.y) == pytest.approx(tuple(want)), (name, f.name)
            else:
                assert [got] == pytest.approx(want), (name, f.name)
    documented = {n for n, _, _ in rows}
    attrs = FieldGeometry.EXPR_ATTRS - {"name", "our_goal_posts", "their_goal_posts"}
    assert documented == attrs, "every number field gives is in the table"
    assert "`(-6, -0.9)` and `(-6, 0.9)`" in DOC
    assert ev("field.our_goal_posts", field=DIVISION_A) == [Vec(-6, -0.9), Vec(-6, 0.9)]


OUT = """\
field: division_b
referee: normal_start
us:
  keeper: 0
  robots: {0: {pos: [-4.4, 0], available: false}, 1: [-3.8, 1], 2: [-1, 0], 3: [0, 1]}
them: {robots: {1: [1, 1]}}
ball: [0.5, 0]
"""


def test_us_count_counts_the_keeper_and_not_robots_out_of_play() -> None:
    us = parse_scenario(OUT).world.us
    assert ev("us.count", us=us) == 3
    assert ev("len(us.all_robots)", us=us) == 4
    back = replace(us, all_robots=tuple(replace(r, available=True) for r in us.all_robots))
    assert ev("us.count", us=back) == 4
    assert ev("len(us.field_players)", us=back) == 3


def test_a_field_player_stands_in_when_the_keeper_is_out() -> None:
    world = parse_scenario(OUT).world
    planner = Planner(load_playbook())
    frame = planner.step(world)
    assert frame.stand_in_keeper == 1, "robot 1 is nearest our goal"
    assert frame.roles[1] == "keeper"
    assert 0 not in frame.roles
    assert frame.keeper_task is not None and frame.targets[1] == frame.keeper_task.point
    assert 1 not in frame.assignment and set(frame.assignment) == {2, 3}
    assert frame.keeper_task.point.x < -4.3, "the stand-in guards the goal"
    # It keeps the job while it is available, even when another robot comes nearer the goal.
    nearer = replace(
        world,
        us=replace(
            world.us,
            all_robots=tuple(
                replace(r, pos=Vec(-4.3, -0.2)) if r.id == 2 else r for r in world.us.all_robots
            ),
        ),
    )
    assert planner.step(nearer).stand_in_keeper == 1
    # The keeper comes back: it is the keeper again, and robot 1 plays.
    back = replace(
        world,
        us=replace(
            world.us, all_robots=tuple(replace(r, available=True) for r in world.us.all_robots)
        ),
    )
    frame = planner.step(back)
    assert frame.stand_in_keeper is None and frame.roles[0] == "keeper"
    assert frame.roles[1] != "keeper"
    # keeper: ~ plays without a keeper: nobody stands in.
    none = replace(world, us=replace(world.us, keeper_id=None))
    frame = Planner(load_playbook()).step(none)
    assert frame.stand_in_keeper is None and "keeper" not in frame.roles.values()


def test_the_stand_in_keeper_works_for_their_analyzer_too() -> None:
    # The same world seen by the other team: their keeper 0 out, their robot 1 nearest their goal.
    world = parse_scenario(OUT).world.mirrored()
    frame = Planner(load_playbook(), team="them").step(world)
    assert frame.stand_in_keeper == 1 and frame.roles[1] == "keeper"
    assert frame.targets[1].x > 4.3, "in their goal, in the world's coordinates"


@pytest.mark.parametrize("f", [DIVISION_A, DIVISION_B], ids=lambda f: f.name)
def test_defense_edge_of_their_area_is_the_mirror_of_ours(f: FieldGeometry) -> None:
    rng = np.random.default_rng(7)
    points = rng.uniform([-f.half_length, -f.half_width], [f.half_length, f.half_width], (50, 2))
    for x, y in points.tolist():
        for margin in (0.0, 0.2):
            ours = ev(f"defense_edge(({-x!r}, {y!r}), {margin})", field=f)
            theirs = ev(f"defense_edge(({x!r}, {y!r}), {margin}, side='theirs')", field=f)
            assert isinstance(ours, Vec) and theirs == Vec(-ours.x, ours.y)
    front = ev("defense_edge((0, 0), side='theirs')", field=f)
    assert front == Vec(f.half_length - f.defense_depth, 0.0)
    assert ev("in_defense_area(defense_edge((0, 1), side='theirs'), side='theirs')", field=f)


WALL_RULES = """\
roles:
  ball_handler: {color: '#d62728'}
  defender: {color: '#1f77b4'}
  idle: {color: '#bcbd22'}
idle: idle
situations:
  - name: defend_free_kick
    when: referee == 'direct_free_them'
    tasks:
      - role: ball_handler
        at: toward(ball.pos, field.our_goal, 0.65)
      - role: defender
        at: defense_edge(ball.pos, margin=0.1)
"""


def test_the_minimax_worked_example_holds() -> None:
    text = section("## Why minimax can send the far robot to the wall")
    (block,) = re.findall(r"```yaml\n(.*?)```", text, flags=re.S)
    scenario = parse_scenario(block, filename="rules/README.md")
    playbook = parse_playbook(WALL_RULES)
    assert all(r.passed for r in run_scenario(scenario, playbook)), [
        str(f) for r in run_scenario(scenario, playbook) for f in r.failures
    ]
    # The numbers in the table.
    robots = [Vec(-2.5, 0), Vec(-2, 2.5)]
    wall, defend = Vec(-2, 0), Vec(-3.4, 0)
    cost = np.array([[r.dist(wall), r.dist(defend)] for r in robots])
    near_to_wall = (cost[0, 0], cost[1, 1])
    far_to_wall = (cost[0, 1], cost[1, 0])
    for (a, b), longest, total in ((near_to_wall, 2.87, 3.37), (far_to_wall, 2.50, 3.40)):
        assert round(max(a, b), 2) == longest and round(a + b, 2) == total
        assert re.search(rf"\*?\*?{longest:.2f} m\*?\*? \| {total:.2f} m \|", text)
    assert math.isclose(cost[1, 1], math.sqrt(8.21))
    # Minimax sends the far robot (row 1) to the wall (column 0); minimum total does not.
    rows, cols = minimax_assignment(cost)
    assert dict(zip(rows.tolist(), cols.tolist(), strict=True)) == {0: 1, 1: 0}
    rows, cols = linear_sum_assignment(cost)
    assert dict(zip(rows.tolist(), cols.tolist(), strict=True)) == {0: 0, 1: 1}
