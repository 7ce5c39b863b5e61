"""Velocities on the board: a shift-drag sets them, arrows show them, undo and files keep them.

The app runs without its frame worker: the tests queue what viser's shift-drag handler queues
(``App.push_velocity``) and draw frames themselves (``app.process()``).
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import SimpleNamespace

import pytest
import rolecall.rules as rules
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.board.velocity import (
    ARROW_SECONDS,
    HEAD_ANGLE,
    HEAD_LENGTH,
    MIN_ARROW_SPEED,
    arrow,
    velocity_from_pointer,
    velocity_of,
    with_velocity,
)
from rolecall.app.server import App, serve
from rolecall.rules import Vec
from rolecall.rules.testing.check import run_scenario
from rolecall.rules.world import MAX_BALL_SPEED, MAX_ROBOT_SPEED, ROBOT_RADIUS

SCENARIOS = Path(__file__).resolve().parents[3] / "static" / "scenarios"
US3 = Entity.robot("us", 3)


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    scenario = tmp_path / "world.yaml"
    scenario.write_text(rules.dump_scenario(default_world("division_b")), encoding="utf-8")
    a = serve(
        rules=rules_file,
        scenario=scenario,
        tests=tmp_path / "tests",
        port=0,
        block=False,
        worker=False,
    )
    a.process()
    yield a
    a.stop()


# -- pure pieces -------------------------------------------------------------------------------


def test_the_arrow_tip_follows_the_pointer() -> None:
    center = Vec(1.0, -1.0)
    v = velocity_from_pointer(US3, center, Vec(2.0, -0.5))
    assert v == pytest.approx((1.0 / ARROW_SECONDS, 0.5 / ARROW_SECONDS))
    segs = arrow(center, v, ROBOT_RADIUS)  # type: ignore[arg-type]
    shaft_start, tip = segs[0]
    assert tip == pytest.approx((2.0, -0.5))  # where the pointer was let go
    assert shaft_start.dist(center) == pytest.approx(ROBOT_RADIUS)  # from the robot's edge
    assert len(segs) == 3  # shaft and a two-stroke head
    for a, b in segs[1:]:
        assert a == tip and b.dist(tip) > 0 and b.dist(center) < tip.dist(center)


@pytest.mark.parametrize(
    ("vx", "vy"), [(2.0, 0.0), (-1.5, 0.0), (0.0, 3.0), (0.0, -0.4), (1.2, -2.1), (0.15, 0.05)]
)
def test_the_arrow_head_is_two_equal_strokes_either_side_of_the_shaft(vx: float, vy: float) -> None:
    """Along an axis too, the head's strokes are as long as each other, HEAD_ANGLE either side
    of the way back along the shaft, and the shaft starts at the piece's edge."""
    center = Vec(0.4, -0.3)
    (start, tip), (a1, b1), (a2, b2) = arrow(center, Vec(vx, vy), ROBOT_RADIUS)
    speed = math.hypot(vx, vy)
    assert tip == pytest.approx((0.4 + vx * ARROW_SECONDS, -0.3 + vy * ARROW_SECONDS))
    assert a1 == a2 == tip
    head = min(HEAD_LENGTH, speed * ARROW_SECONDS / 3)
    back = math.atan2(-vy, -vx)
    turns = []
    for b in (b1, b2):
        assert b.dist(tip) == pytest.approx(head)
        turn = math.atan2(b.y - tip.y, b.x - tip.x) - back
        turns.append(math.remainder(turn, 2 * math.pi))
    assert sorted(turns) == pytest.approx([-HEAD_ANGLE, HEAD_ANGLE])
    assert start.dist(center) == pytest.approx(min(ROBOT_RADIUS, speed * ARROW_SECONDS / 2))


def test_back_on_the_piece_means_standing_still_and_speeds_are_capped() -> None:
    center = Vec(0.0, 0.0)
    assert velocity_from_pointer(US3, center, Vec(0.05, 0.02)) == (0.0, 0.0)
    assert velocity_from_pointer(Entity.ball(), center, Vec(0.05, 0.0)) == (0.0, 0.0)
    far = velocity_from_pointer(US3, center, Vec(30.0, 0.0))
    assert far is not None and far.norm == pytest.approx(MAX_ROBOT_SPEED)
    kick = velocity_from_pointer(Entity.ball(), center, Vec(0.0, 30.0))
    assert kick is not None and kick.norm == pytest.approx(MAX_BALL_SPEED)
    assert velocity_from_pointer(US3, center, Vec(math.nan, 0.0)) is None
    assert arrow(center, Vec(MIN_ARROW_SPEED / 2, 0.0), ROBOT_RADIUS) == []  # noise: no arrow


def test_with_velocity_changes_one_piece_only() -> None:
    w = default_world("division_b")
    moved = with_velocity(w, US3, Vec(1.0, 2.0))
    assert velocity_of(moved, US3) == (1.0, 2.0)
    assert moved.us.robot(3).pos == w.us.robot(3).pos  # type: ignore[union-attr]
    assert [r.vel for r in moved.us.all_robots if r.id != 3] == [(0, 0)] * 5
    assert moved.them == w.them and moved.ball == w.ball
    assert with_velocity(w, US3, Vec(math.inf, 0.0)) == w
    assert velocity_of(w, Entity.robot("us", 9)) is None


# -- the board ---------------------------------------------------------------------------------


def aim(app: App, entity: Entity, points: list[Vec]) -> None:
    """A shift-drag from ``entity`` through ``points``, one frame per pointer event."""
    for i, p in enumerate(points):
        center = app.session.world.ball.pos if entity.kind == "ball" else None
        if center is None:
            assert entity.team is not None and entity.id is not None
            team = app.session.world.us if entity.team == "us" else app.session.world.them
            center = team.robot(entity.id).pos  # type: ignore[union-attr]
        vel = velocity_from_pointer(entity, center, p)
        assert vel is not None
        app.push_velocity(entity, vel, begin=i == 0, by=7)
        app.process()


def test_a_shift_drag_sets_a_velocity_shown_as_an_arrow_and_undone_in_one_step(app: App) -> None:
    s = app.session
    start = s.world
    pos = start.us.robot(3).pos  # type: ignore[union-attr]
    aim(app, US3, [pos + Vec(0.3, 0.0), pos + Vec(0.6, 0.3), pos + Vec(0.8, 0.4)])
    robot = s.world.us.robot(3)
    assert robot is not None and robot.pos == pos  # the robot stays where it is
    assert robot.vel == pytest.approx((0.8 / ARROW_SECONDS, 0.4 / ARROW_SECONDS))
    drawn = app.scene.last
    assert drawn is not None
    tips = [b for a, b in drawn.arrows if a.dist(pos) == pytest.approx(ROBOT_RADIUS)]
    assert tips == [pytest.approx((pos.x + 0.8, pos.y + 0.4))]
    assert s.last_edit is not None and s.last_edit.label == "set the velocity of us 3"
    assert s.undo(by=7) and s.world == start  # the whole drag is one step
    app.process(force=True)
    assert app.scene.last is not None and app.scene.last.arrows == []
    assert s.redo(by=7) and s.world.us.robot(3).vel == robot.vel  # type: ignore[union-attr]


def test_the_ball_gets_a_velocity_too(app: App) -> None:
    ball = app.session.world.ball.pos
    aim(app, Entity.ball(), [ball + Vec(0.0, 1.5)])
    assert app.session.world.ball.vel == pytest.approx((0.0, 3.0))
    assert app.scene.last is not None and len(app.scene.last.arrows) == 3


def test_velocities_survive_save_as_test_and_scenario_export(app: App, tmp_path: Path) -> None:
    s = app.session
    s.set_velocity(US3, Vec(1.25, -0.5))
    s.set_velocity(Entity.ball(), Vec(-2.0, 0.75))
    exported = rules.parse_scenario(s.scenario_yaml())
    assert exported.world.us.robot(3).vel == pytest.approx((1.25, -0.5))  # type: ignore[union-attr]
    assert exported.world.ball.vel == pytest.approx((-2.0, 0.75))
    path = app.panels.rules.save_test("moving")
    assert path is not None
    saved = rules.load_scenario(path)
    assert saved.world.us.robot(3).vel == pytest.approx((1.25, -0.5))  # type: ignore[union-attr]
    assert saved.world.ball.vel == pytest.approx((-2.0, 0.75))
    results = run_scenario(saved, s.playbook)
    assert results and all(r.passed for r in results)


def test_a_refused_velocity_changes_nothing(app: App) -> None:
    s = app.session
    before = s.world
    assert s.set_velocity(US3, Vec(math.nan, 1.0)) is None
    assert s.set_velocity(Entity.robot("them", 12), Vec(1.0, 1.0)) is None
    assert s.world == before and not s.can_undo


def test_with_time_costs_the_velocity_set_on_the_board_decides_who_presses(tmp_path: Path) -> None:
    """The counter-press scenario: robot 2 charging at the loose ball presses; stopped by a
    shift-drag back onto itself, the closer robot 3 presses instead."""
    scenario = rules.load_scenario(SCENARIOS / "counter_press_moving.yaml")
    playbook = rules.load_playbook(SCENARIOS / "counter_press_rules.yaml")
    assert playbook.cost_unit == "s"
    s = Session(scenario.world, playbook=playbook)
    assert s.step().results["us"].roles[2] == "ball_handler"
    two = Entity.robot("us", 2)
    pos = s.world.us.robot(2).pos  # type: ignore[union-attr]
    stop = velocity_from_pointer(two, pos, pos + Vec(0.02, 0.0))
    assert stop == (0.0, 0.0)
    s.set_velocity(two, stop)
    s.set_velocity(Entity.robot("us", 3), Vec(0.0, 0.0))
    s.reset_planners()
    roles = s.step().results["us"].roles
    assert roles[3] == "ball_handler" and roles[2] != "ball_handler"
    assert s.undo() and s.undo()
    s.reset_planners()
    assert s.step().results["us"].roles[2] == "ball_handler"


def test_the_scene_binds_a_shift_drag_and_routes_it_to_the_velocity(app: App) -> None:
    """viser reports the modifier per drag binding; the board registers shift on the pieces."""
    bindings = app.scene.pieces._impl.drag_cb
    assert {(b.button, b.modifier) for b in bindings} == {("left", None), ("left", "shift")}
    pos = app.session.world.us.robot(3).pos  # type: ignore[union-attr]
    index = next(i for i, e in enumerate(app.scene._entities) if e == US3)
    shift = next(b for b in bindings if b.modifier == "shift")
    client = SimpleNamespace(camera=SimpleNamespace(position=(0.0, 0.0, 10.0)))

    def run(coroutine: object) -> None:  # on a thread of its own: a loop may run in this one
        with ThreadPoolExecutor(1) as pool:
            pool.submit(asyncio.run, coroutine).result()  # type: ignore[arg-type]

    for phase, end in (("start", pos + Vec(0.2, 0.0)), ("end", pos + Vec(0.5, 0.0))):
        event = SimpleNamespace(
            client=client,
            client_id=3,
            phase=phase,
            instance_index=index,
            start_position=(pos.x, pos.y, 0.1),
            end_position=(end.x, end.y, 0.1),
        )
        run(shift.callback(event))  # type: ignore[arg-type]
    app.process()
    assert app.session.world.us.robot(3).vel == pytest.approx((1.0, 0.0))  # type: ignore[union-attr]
    assert app.session.world.us.robot(3).pos == pos  # type: ignore[union-attr]


def test_on_a_touch_screen_the_board_tab_box_makes_plain_drags_set_velocities(app: App) -> None:
    """No shift key on a tablet: *Drag sets velocity* routes the plain drag to the velocity."""
    from rolecall.app.panel.widgets import set_value

    bindings = app.scene.pieces._impl.drag_cb
    plain = next(b for b in bindings if b.modifier is None)
    pos = app.session.world.us.robot(3).pos  # type: ignore[union-attr]
    index = next(i for i, e in enumerate(app.scene._entities) if e == US3)
    client = SimpleNamespace(camera=SimpleNamespace(position=(0.0, 0.0, 10.0)))

    def drag(to: Vec) -> None:
        for phase, end in (("start", pos + (to - pos) * 0.5), ("end", to)):
            event = SimpleNamespace(
                client=client,
                client_id=3,
                phase=phase,
                instance_index=index,
                start_position=(pos.x, pos.y, 0.1),
                end_position=(end.x, end.y, 0.1),
            )
            with ThreadPoolExecutor(1) as pool:
                pool.submit(asyncio.run, plain.callback(event)).result()  # type: ignore[arg-type]
        app.process()

    set_value(app.panels.board.velocity_drags, True)
    drag(pos + Vec(0.0, -0.4))
    robot = app.session.world.us.robot(3)
    assert robot is not None and robot.pos == pos and robot.vel == pytest.approx((0.0, -0.8))
    set_value(app.panels.board.velocity_drags, False)
    drag(pos + Vec(0.0, -0.4))  # a plain drag moves it again
    robot = app.session.world.us.robot(3)
    assert robot is not None and robot.pos == pytest.approx((pos.x, pos.y - 0.4))
    assert robot.vel == pytest.approx((0.0, -0.8))  # and it keeps its velocity
