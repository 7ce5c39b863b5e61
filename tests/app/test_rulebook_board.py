"""The SSL rules on the board, without a browser: zones drawn, moved points, violations in red,
the panel's text, and whether the ball is in play as the board tracks it."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import rolecall.rules as rules
from rolecall.app.board.ball_in_play import PlayInfo, PlayTracker, play_markdown
from rolecall.app.board.history import Frame
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.panel.readout import analysis_markdown
from rolecall.app.panel.rulebook_readout import rulebook_markdown
from rolecall.app.scene.rulebook_layer import (
    COACH_RADIUS,
    CROSS_ARM,
    NO_ZONES,
    VIOLATION_RADIUS,
    ZoneGeometry,
    rulebook_drawing,
    zone_geometry,
)
from rolecall.app.server import App, serve
from rolecall.rules import Vec
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import BALL_CLEARANCE, THEIR_AREA_CLEARANCE
from rolecall.rules.testing.check import run_timeline

from tests.cases import CLOSE
from tests.cases import RULEBOOK_COLORS as COLORS


@pytest.fixture(scope="module")
def close() -> rules.Playbook:
    return rules.parse_playbook(CLOSE, filename="close.yaml")


@pytest.fixture(scope="module")
def shipped() -> rules.Playbook:
    return rules.load_playbook(None)


def frame_at(playbook: rules.Playbook, referee: str, **moves: Vec) -> Frame:
    s = Session(default_world("division_b"), playbook=playbook)
    s.set_referee(referee)
    for name, pos in moves.items():
        s.move(Entity.ball() if name == "ball" else Entity.parse(name.replace("_", " ")), pos)
    return s.step()


def in_triangles(p: Vec, verts: np.ndarray, faces: np.ndarray) -> bool:
    """Whether ``p`` lies in one of the mesh's triangles (seen from above)."""
    for a, b, c in faces:
        (ax, ay), (bx, by), (cx, cy) = verts[a, :2], verts[b, :2], verts[c, :2]
        d1 = (p.x - bx) * (ay - by) - (ax - bx) * (p.y - by)
        d2 = (p.x - cx) * (by - cy) - (bx - cx) * (p.y - cy)
        d3 = (p.x - ax) * (cy - ay) - (cx - ax) * (p.y - ay)
        if not ((d1 < 0 or d2 < 0 or d3 < 0) and (d1 > 0 or d2 > 0 or d3 > 0)):
            return True
    return False


# -- zones -------------------------------------------------------------------------------------


def test_a_stop_draws_the_ball_circle_and_both_defence_areas_rules(
    shipped: rules.Playbook,
) -> None:
    frame = frame_at(shipped, "stop", ball=Vec(1.0, 0.5))
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    g = d.zones
    assert g.rules == ("ball_distance", "their_defense_area", "our_defense_area", "field_margin")
    assert g.fill is not None
    verts, faces = g.fill
    ball, f = frame.world.ball.pos, frame.world.field
    # Filled: inside the ball circle, their defence area's band, our defence area.
    assert in_triangles(ball + Vec(0.3, 0.2), verts, faces)
    band = Vec(f.half_length - f.defense_depth - THEIR_AREA_CLEARANCE / 2, 0.0)
    assert in_triangles(band, verts, faces)
    assert in_triangles(Vec(-f.half_length + 0.3, 0.0), verts, faces)
    # Not filled: the grass elsewhere, and the field inside its margin (a keep-in rule).
    assert not in_triangles(ball + Vec(0.0, -0.7), verts, faces)
    assert not in_triangles(Vec(-1.0, -2.0), verts, faces)
    # The ball circle's outline is the rule's own line: 0.5 m from the ball.
    on_circle = [p for s in g.segments for p in s if abs(p.dist(ball) - BALL_CLEARANCE) < 1e-5]
    assert len(on_circle) >= 64
    # The margin's outline runs along the field's outer edge.
    xs = [p.x for s in g.segments for p in s]
    assert max(xs) == pytest.approx(f.half_length + f.boundary)


def test_kick_off_penalty_and_placement_zones(shipped: rules.Playbook) -> None:
    kick = rulebook_drawing(frame_at(shipped, "prepare_kickoff_them"), view=("us",), role_colors={})
    assert {"kickoff_half", "centre_circle", "ball_distance"} <= set(kick.zones.rules)
    assert kick.zones.fill is not None
    verts, faces = kick.zones.fill
    assert in_triangles(Vec(2.0, 1.0), verts, faces)  # their half
    assert not in_triangles(Vec(-2.0, 1.0), verts, faces)  # ours stays clear
    pen = frame_at(shipped, "prepare_penalty_them")
    d = rulebook_drawing(pen, view=("us",), role_colors={})
    assert {"penalty_line", "keeper_on_line"} <= set(d.zones.rules)
    assert d.zones.fill is not None
    ball_x = pen.world.ball.pos.x
    assert in_triangles(Vec(ball_x + 0.9, 0.0), d.zones.fill[0], d.zones.fill[1])
    assert not in_triangles(Vec(ball_x + 1.1, 0.0), d.zones.fill[0], d.zones.fill[1])
    place = frame_at(shipped, "ball_placement_them")
    assert "placement_corridor" in rulebook_drawing(place, view=("us",), role_colors={}).zones.rules


def test_halt_zones_and_the_goals_are_not_drawn(shipped: rules.Playbook) -> None:
    halt = frame_at(shipped, "halt")
    assert {z.rule for z in halt.results["us"].zones} == {"halt"}  # each robot's own place
    assert rulebook_drawing(halt, view=("us",), role_colors={}).zones.rules == ()
    stop = frame_at(shipped, "stop")
    assert "goal" in {z.rule for z in stop.results["us"].zones}
    assert "goal" not in rulebook_drawing(stop, view=("us",), role_colors={}).zones.rules


def test_the_same_zones_give_the_same_geometry_and_a_moved_ball_new(
    shipped: rules.Playbook,
) -> None:
    a = frame_at(shipped, "stop", ball=Vec(1.0, 0.5))
    b = frame_at(shipped, "stop", ball=Vec(1.0, 0.5))
    c = frame_at(shipped, "stop", ball=Vec(1.2, 0.5))
    ga = rulebook_drawing(a, view=("us",), role_colors={}).zones
    assert rulebook_drawing(b, view=("us",), role_colors={}).zones is ga  # cached
    assert rulebook_drawing(c, view=("us",), role_colors={}).zones is not ga
    # In open play the zones do not follow the ball: one geometry for every frame.
    p = frame_at(shipped, "force_start", ball=Vec(1.0, 0.5))
    q = frame_at(shipped, "force_start", ball=Vec(-2.0, 1.5))
    assert (
        rulebook_drawing(p, view=("us",), role_colors={}).zones
        is rulebook_drawing(q, view=("us",), role_colors={}).zones
    )


def test_their_zones_are_drawn_in_world_coordinates_and_only_outlined_beside_ours(
    shipped: rules.Playbook,
) -> None:
    frame = frame_at(shipped, "direct_free_them", ball=Vec(1.0, 0.5))
    f = frame.world.field
    theirs = rulebook_drawing(frame, view=("them",), role_colors={}).zones
    # For them it is their own free kick: 0.2 m from our defence area, no ball circle.
    assert set(theirs.rules) == {"their_defense_area", "our_defense_area", "field_margin"}
    assert theirs.fill is not None
    verts, faces = theirs.fill
    assert in_triangles(Vec(-f.half_length + f.defense_depth + 0.1, 0.0), verts, faces)
    assert not in_triangles(Vec(1.0 + 0.3, 0.5), verts, faces)  # no ball circle for them
    both = rulebook_drawing(frame, view=("us", "them"), role_colors={}).zones
    ours = rulebook_drawing(frame, view=("us",), role_colors={}).zones
    assert both.fill is not None and ours.fill is not None
    assert np.array_equal(both.fill[1], ours.fill[1])  # theirs add no fill ...
    assert len(both.outline) > len(ours.outline)  # ... only dashed outlines


def test_zones_off_draws_no_zones_but_still_the_violations(close: rules.Playbook) -> None:
    frame = frame_at(close, "stop")
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS, zones=False)
    assert d.zones is NO_ZONES
    assert d.violations == [Vec(-0.2, 0.0)]


def test_geometry_of_no_zones_is_empty() -> None:
    g = zone_geometry(rules.FIELD_PRESETS["division_b"], ())
    assert isinstance(g, ZoneGeometry) and g.rules == () and g.fill is None and not g.segments
    assert g.outline[:, :, 2].max() < -1  # one segment under the grass


# -- moved points and violations -----------------------------------------------------------------


def test_a_coach_point_in_the_ball_circle_is_ringed_red_and_its_move_drawn(
    close: rules.Playbook,
) -> None:
    frame = frame_at(close, "stop")
    result = frame.results["us"]
    move = result.moves["ball_handler"]
    assert move.moved and move.rules == ("ball_distance",)
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    assert d.violations == [move.coach]
    # A cross on the point in a dashed ring: a mark, not a robot's outline.
    radii = {round(p.dist(move.coach), 6) for s in d.violation_rings for p in s}
    assert radii == {VIOLATION_RADIUS, CROSS_ARM}
    # The coach's point: a faint ring, joined to the legal point (drawn solid with the tasks).
    assert (move.coach, move.point) in d.moves
    ring_radii = {round(p.dist(move.coach), 6) for s in d.moves[:-1] for p in s}
    assert ring_radii == {COACH_RADIUS}
    handler = (214, 39, 40)
    assert all(c != handler for c in d.move_colors)  # faint: not the role's full colour
    assert all(
        math.dist(c, (34, 102, 58)) < math.dist(handler, (34, 102, 58)) for c in d.move_colors
    )
    # The legal point is where the task marker and the robot's line go.
    assert result.tasks[0].point == move.point
    assert result.targets[move.robot] == move.point


def test_an_idle_robot_in_the_ball_circle_gets_a_holding_spot_drawn(
    close: rules.Playbook,
) -> None:
    # Robot 2 stands by the ball handler's legal point and takes the task; 1 has none.
    frame = frame_at(close, "stop", us_2=Vec(-0.7, 0.0), us_1=Vec(0.4, 0.3))
    result = frame.results["us"]
    m = result.holding[1]
    assert m.moved and m.rules == ("ball_distance",)
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    robot = frame.world.us.robot(1)
    assert robot is not None and robot.pos == Vec(0.4, 0.3)
    assert (robot.pos, m.point) in d.moves and d.holding == [m.point]
    assert m.point.dist(frame.world.ball.pos) >= BALL_CLEARANCE + 0.09 - 1e-9
    assert robot.pos in d.violations  # its place breaks the rule: ringed red
    assert "| `idle` | 1 |" in rulebook_markdown(result)


def test_the_panel_names_rule_robot_task_and_distance(close: rules.Playbook) -> None:
    frame = frame_at(close, "stop")
    text = rulebook_markdown(frame.results["us"])
    assert "Zones (stop): 0.5 m from the ball, 0.2 m from their defence area" in text
    assert "**1 point breaks an SSL rule**" in text
    assert "| **0.5 m from the ball** | 5 | `ball_handler` | 0.39 m |" in text
    assert "| `ball_handler` | 5 | 0.39 m | 0.5 m from the ball |" in text
    full = analysis_markdown(
        frame, view=("us",), role_colors=COLORS, play=PlayInfo(PlayState.of("stop"))
    )
    assert full.startswith("**Stop**: restrictions until the next command.")
    assert text in full


def test_their_read_out_names_the_areas_as_the_coach_does(shipped: rules.Playbook) -> None:
    """Under *Theirs*, "their defence area" must still mean the opponents' (at +x), as in
    the heading "Zones (their free kick)", not the analysed team's opponents' (ours)."""
    s = Session(default_world("division_b"), playbook=shipped)
    s.set_view("both")
    s.set_referee("direct_free_them")
    frame = s.step()
    ours = rulebook_markdown(frame.results["us"])
    theirs = rulebook_markdown(frame.results["them"])
    assert ours.startswith("Zones (their free kick): 0.5 m from the ball, ")
    assert "0.2 m from their defence area" in ours and "outside our defence area" in ours
    assert theirs.startswith("Zones (their free kick): ")
    assert "0.2 m from our defence area" in theirs, theirs
    assert "outside their defence area" in theirs, theirs


def test_a_legal_frame_says_so(shipped: rules.Playbook) -> None:
    text = rulebook_markdown(frame_at(shipped, "direct_free_them").results["us"])
    assert "Every point keeps the SSL rules." in text and "breaks" not in text


# -- the layer sends only what changed ----------------------------------------------------------


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    rules_file = tmp_path / "close.yaml"
    rules_file.write_text(CLOSE, encoding="utf-8")
    a = serve(rules=rules_file, tests=tmp_path / "tests", port=0, block=False, worker=False)
    assert a.process() is not None
    yield a
    a.stop()


def test_an_unchanged_frame_sends_no_rulebook_layer(app: App) -> None:
    app.session.set_referee("stop")
    app.process(force=True)
    assert app.rulebook.last is not None and app.rulebook.last.violations
    sent = app.rulebook.sends
    app.process(force=True)  # the same world again
    assert app.rulebook.sends == sent
    app.session.move(Entity.ball(), Vec(0.5, 0.5))
    app.process(force=True)
    assert app.rulebook.sends > sent  # the ball circle and the ring moved
    fill = app.rulebook.fill.vertices[:, :2]
    ball = app.session.world.ball.pos
    assert np.isclose(np.hypot(fill[:, 0] - ball.x, fill[:, 1] - ball.y), 0.5).any()


def test_the_zones_box_hides_the_zones(app: App) -> None:
    app.session.set_referee("stop")
    app.process(force=True)
    assert len(app.rulebook.outline.points) > 10
    board = app.panels.board
    from rolecall.app.panel.widgets import set_value

    set_value(board.show_zones, False)
    app.process(force=True)
    assert app.rulebook.outline.points[:, :, 2].max() < -1  # hidden under the grass
    assert app.rulebook.violations.points[:, :, 2].min() > 0  # the red ring stays


# -- ball in play ------------------------------------------------------------------------------


def test_dragging_the_ball_at_their_free_kick_does_not_take_it(shipped: rules.Playbook) -> None:
    s = Session(default_world("division_b"), playbook=shipped)
    s.set_referee("direct_free_them")
    s.step()
    s.move(Entity.ball(), Vec(1.0, 1.0))
    frame = s.step()
    play = frame.results["us"].play
    assert play is not None and not play.in_play and play.rules_for == "direct_free_them"
    info = s.play_tracker.info
    assert info is not None and info.can_declare and info.timeout == 10.0


def test_the_coach_declares_the_ball_in_play_and_takes_it_back(shipped: rules.Playbook) -> None:
    s = Session(default_world("division_b"), playbook=shipped)
    s.set_referee("direct_free_them")
    s.step()
    s.declare_ball_in_play(True)
    frame = s.step()
    play = frame.results["us"].play
    assert play is not None and play.in_play and play.reason == "stated by the coach"
    assert frame.results["us"].zones and "ball_distance" not in {
        z.rule for z in frame.results["us"].zones
    }
    assert s.play_tracker.info is not None and s.play_tracker.info.declared
    assert "**Ball in play** (stated by the coach)" in play_markdown(s.play_tracker.info)
    s.declare_ball_in_play(False)
    again = s.step().results["us"].play
    assert again is not None and again.rules_for == "direct_free_them"
    # A declaration lasts until the command changes.
    s.declare_ball_in_play(True)
    s.step()
    s.set_referee("stop")
    s.step()
    s.set_referee("direct_free_them")
    last = s.step().results["us"].play
    assert last is not None and not last.in_play


def test_the_ball_cannot_be_declared_in_play_at_stop(shipped: rules.Playbook) -> None:
    s = Session(default_world("division_b"), playbook=shipped)
    s.set_referee("stop")
    s.step()
    info = s.play_tracker.info
    assert info is not None and not info.can_change
    s.declare_ball_in_play(True)  # the board's box is disabled; the session drops it
    play = s.step().results["us"].play
    assert play is not None and play.rules_for == "stop"


SEQUENCE = """
name: their free kick is taken
field: division_b
frames:
  - t: 0
    referee: direct_free_them
    ball: [1.0, 0.0]
    us: {color: yellow, keeper: 0, robots: {0: [-4.2, 0], 1: [-1, 0.5], 2: [-1, -0.5]}}
    them: {color: blue, keeper: 0, robots: {0: [4.2, 0], 1: [1.2, 0]}}
  - t: 2
    ball: [1.0, 0.0]
  - t: 3
    ball: [0.0, 0.0]
  - t: 5
    referee: stop
    ball: [0.0, 0.0]
"""


def states(s: Session, times: list[float]) -> list[PlayState]:
    out = []
    for t in times:
        s.seek(t)
        play = s.step().results["us"].play
        assert play is not None
        out.append(play)
    return out


def test_playback_tracks_the_ball_as_rolecall_check_does(shipped: rules.Playbook) -> None:
    scen = rules.parse_scenario(SEQUENCE, filename="kick.yaml")
    s = Session(scen.world, playbook=shipped, scenario=scen)
    times = [0.0, 1.0, 2.0, 2.1, 2.5, 3.0, 4.0, 5.0]
    got = states(s, times)
    assert [p.in_play for p in got] == [False, False, False, True, True, True, True, False]
    assert got[3].reason == "ball moved 0.10 m"  # at 2.1 s, 10 cm from where it was
    # The keyframes agree with `rolecall check`'s tracking of the same file.
    check = {t: f.play for t, i, f in run_timeline(scen, shipped) if i is not None}
    for t, p in zip(times, got, strict=True):
        if t in check:
            assert check[t] is not None and p.in_play == check[t].in_play, t
    # A scrub back starts from the first keyframe again: the kick is not yet taken at 1 s.
    back = states(s, [1.0])[0]
    assert not back.in_play


def test_an_edit_during_playback_is_not_a_kick(shipped: rules.Playbook) -> None:
    scen = rules.parse_scenario(SEQUENCE, filename="kick.yaml")
    s = Session(scen.world, playbook=shipped, scenario=scen)
    states(s, [1.0])
    s.move(Entity.ball(), Vec(2.0, 1.0))  # paused at 1 s, the coach moves the ball
    play = s.step().results["us"].play
    assert play is not None and not play.in_play
    s.step_playback(0.5)  # back to the sequence: still before the kick
    play = s.step().results["us"].play
    assert play is not None and not play.in_play


def test_a_log_feeds_its_own_times() -> None:
    """The hook for log replay and the live feed: ``Session.step(t=...)``."""
    world = default_world("division_b")
    tracker = PlayTracker()
    from dataclasses import replace

    kick = replace(world, referee="prepare_kickoff_them", ball=rules.Ball(Vec(0.0, 0.0)))
    start = replace(kick, referee="normal_start")
    assert tracker.update(kick, 10.0).rules_for == "prepare_kickoff_them"
    assert tracker.update(start, 10.5).rules_for == "prepare_kickoff_them"
    info = tracker.info
    assert info is not None and info.timeout == 10.0 and info.left == 10.0
    tracker.update(start, 14.5)
    assert tracker.info is not None and tracker.info.left == pytest.approx(6.0)
    assert "(6.0 s left)" in play_markdown(tracker.info)
    moved = replace(start, ball=rules.Ball(Vec(0.06, 0.0)))
    assert tracker.update(moved, 14.6).in_play
    assert tracker.update(kick, 3.0).rules_for == "prepare_kickoff_them"  # a jump back


def test_session_step_takes_the_time_of_a_log(shipped: rules.Playbook) -> None:
    s = Session(default_world("division_b"), playbook=shipped)
    s.set_referee("direct_free_them")
    assert s.step(t=100.0).time == 100.0
    s.set_referee("direct_free_them")
    play = s.step(t=111.0).results["us"].play
    assert play is not None and play.in_play and play.reason == "10 s passed"


@pytest.mark.parametrize(
    ("command", "started", "text"),
    [
        ("halt", False, "**Halt**: nobody moves."),
        ("timeout_them", False, "**Their timeout**: no position rules."),
        (
            "prepare_penalty_them",
            False,
            "until the normal start, then until the ball moves 0.05 m.",
        ),
        ("ball_placement_them", False, "**Their ball placement**: restrictions until the next"),
    ],
)
def test_play_lines(command: str, started: bool, text: str) -> None:
    assert text in play_markdown(PlayInfo(PlayState(command, command, started)))


def test_the_board_tab_box_follows_the_state(app: App) -> None:
    board = app.panels.board
    app.session.set_referee("stop")
    app.process(force=True)
    assert board.ball_in_play.disabled and not board.ball_in_play.value
    app.session.set_referee("direct_free_them")
    app.process(force=True)
    assert not board.ball_in_play.disabled and not board.ball_in_play.value
    app.session.declare_ball_in_play(True)
    app.process(force=True)
    assert board.ball_in_play.value and not board.ball_in_play.disabled
    app.session.set_referee("force_start")
    app.process(force=True)
    assert board.ball_in_play.value and board.ball_in_play.disabled


def test_the_board_benchmark_runs_and_a_still_ball_sends_nothing(shipped: rules.Playbook) -> None:
    from rolecall.app.bench import board as board_bench

    rows = {label: sends for label, _, _, _, sends in board_bench.measure(shipped, frames=4)}
    assert rows["stop, all moving"] == 1.0  # the ball circle moves every frame
    assert rows["stop, ball still"] == 0.25  # the first frame only
    assert rows["normal_start, all moving"] == 0.25  # open play: the zones never move
    assert "zones sent" in board_bench.format_table([("x", 1.0, 0.5, 0.1, 0.0)])


def test_ball_in_play_measures_from_where_the_ball_was_put_by_hand() -> None:
    from dataclasses import replace

    from rolecall.rules.sslrules.inplay import BallInPlay

    world = replace(default_world("division_b"), referee="direct_free_them")
    t = BallInPlay()
    assert not t.update(world, 0.0).in_play and t.since == 0.0
    dragged = replace(world, ball=rules.Ball(Vec(1.0, 0.0)))
    t.moved_by_hand(dragged)
    assert not t.update(dragged, 1.0).in_play  # a metre away, but put there
    kicked = replace(world, ball=rules.Ball(Vec(1.06, 0.0)))
    assert t.update(kicked, 1.1).reason == "ball moved 0.06 m"
    again = BallInPlay()
    again.update(world, 0.0)
    said = again.update(world, 0.5, ball_in_play=True, stated_by="the coach")
    assert said.in_play and said.reason == "stated by the coach"
