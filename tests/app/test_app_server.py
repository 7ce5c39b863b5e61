"""The app without a browser: scene geometry, panel text, frames and file actions.

Every test gets a board of its own without the frame worker, and draws frames itself
(``app.process()``, ``app.work()``): nothing waits on a clock or another thread.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import rolecall.rules as rules
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.board.timeline import role_lanes, score_series
from rolecall.app.panel.readout import analysis_markdown, role_legend
from rolecall.app.panel.widgets import set_value
from rolecall.app.scene.field import (
    field_segments,
    goal_segments,
    hex_to_rgb,
    overlay_for,
    to_points,
    top_down_camera,
)
from rolecall.app.server import (
    DEFAULT_SCENARIO,
    OPENING_TIME,
    App,
    build_session,
    field_point,
    serve,
)
from rolecall.rules import FIELD_PRESETS, Vec
from rolecall.rules.testing.check import run_scenario

from tests.app.pages import open_page
from tests.support import wait_until


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    """A board of its own, on a copy of the shipped playbook, without the frame worker."""
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    a = serve(rules=rules_file, tests=tmp_path / "tests", port=0, block=False, worker=False)
    assert a.process() is not None  # the first frame was requested
    yield a
    a.stop()


def settle(app: App) -> None:
    """Draws a frame now."""
    app.process(force=True)


# -- pure pieces -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["division_a", "division_b"])
def test_field_markings_are_to_scale(name: str) -> None:
    f = FIELD_PRESETS[name]
    segs = field_segments(f)
    xs = [p.x for s in segs for p in s]
    ys = [p.y for s in segs for p in s]
    assert max(xs) == pytest.approx(f.length / 2) and min(xs) == pytest.approx(-f.length / 2)
    assert max(ys) == pytest.approx(f.width / 2)
    radius = max(math.hypot(p.x, p.y) for s in segs[5:53] for p in s)
    assert radius == pytest.approx(f.center_radius)
    gx = max(p.x for s in goal_segments(f) for p in s)
    assert gx == pytest.approx(f.length / 2 + f.goal_depth)
    arr = to_points(segs, 0.0)
    assert arr.shape == (len(segs), 2, 3) and arr.dtype == np.float32


def test_camera_looks_down_on_the_whole_field() -> None:
    pos, look = top_down_camera(FIELD_PRESETS["division_a"])
    assert pos[2] > 10 and abs(pos[1]) < 0.1 and look[2] == 0.0


def test_hex_colors_to_rgb_with_a_grey_fallback() -> None:
    assert hex_to_rgb("#ff8000") == (255, 128, 0)
    assert hex_to_rgb("nonsense") == (150, 150, 150)


def test_field_point_brings_the_pointer_to_the_field_plane() -> None:
    # Top-down: unchanged.
    assert field_point((1.0, 2.0, 0.1), (0.0, 0.0, 10.0), 0.1) == pytest.approx(Vec(1.0, 2.0))
    # A tilted camera: the ray through the pointer hits the plane further along.
    p = field_point((1.0, 0.0, 1.0), (0.0, 0.0, 2.0), 0.0)
    assert p == pytest.approx(Vec(2.0, 0.0))
    assert field_point((math.nan, 0.0, 0.0), None, 0.0) is None


def test_overlay_and_markdown_from_a_real_frame() -> None:
    scenario = rules.load_scenario(
        Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig6_sequence.yaml"
    )
    pb = rules.load_playbook()
    s = Session(scenario.world, playbook=pb, scenario=scenario)
    frame = s.step()
    result = frame.results["us"]
    colors = {n: r.color for n, r in pb.roles.items()}
    ov = overlay_for(frame.world, "us", result, colors)
    assert len(ov.lines) == len(result.targets)
    assert ov.roles == result.roles
    assert set(ov.idle).isdisjoint(result.targets)
    md = analysis_markdown(frame, view=("us",), role_colors=colors, frame_ms=3.0)
    assert "defend_free_kick" in md and "frame 3.0 ms" in md
    for rid, role in result.roles.items():
        assert f"| {rid} |" in md and role in md
    assert "keeper" in role_legend(pb.roles)


def test_rule_errors_come_first_in_the_read_out() -> None:
    """A task that fails at run time leaves robots idle: the reason is read first, not last."""
    scenario = rules.load_scenario(
        Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig6_sequence.yaml"
    )
    text = rules.default_playbook_text().replace(
        # a string where a number belongs, found when it runs (a literal is refused at load)
        "toward(ball.pos, our_goal, 0.65)",
        "toward(ball.pos, our_goal, side(field.center))",
        1,
    )
    assert "side(field.center)" in text
    pb = rules.parse_playbook(text, filename="playbook.yaml")
    s = Session(scenario.world, playbook=pb, scenario=scenario)
    s.set_view("both")
    frame = s.step()
    assert frame.results["us"].situation == "defend_free_kick" and frame.errors
    colors = {n: r.color for n, r in pb.roles.items()}
    md = analysis_markdown(frame, view=("us", "them"), role_colors=colors)
    assert "expected a number for 'd'" in md and "playbook.yaml:" in md
    assert md.index("Rule errors") < md.index("**Ours** situation"), md


def test_timeline_series() -> None:
    scenario = rules.load_scenario(
        Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig6_sequence.yaml"
    )
    pb = rules.load_playbook()
    s = Session(scenario.world, playbook=pb, scenario=scenario)
    for k in range(16):
        s.seek(k * 0.5)
        s.step()
    frames = list(s.history)
    sc = score_series(frames, "us", 0.15)
    assert len(sc.x) == 16
    assert sc.x_label == "time (s)" and list(sc.x) == pytest.approx([k * 0.5 for k in range(16)])
    assert np.all(sc.band == pytest.approx(sc.optimal + 0.15))
    assert np.all(sc.held[~np.isnan(sc.held)] >= sc.optimal[~np.isnan(sc.held)] - 1e-9)
    lanes = role_lanes(frames, "us")
    assert lanes.x_label == "time (s)" and list(lanes.x) == list(sc.x)
    assert lanes.robots == sorted(r.id for r in scenario.world.us.robots)
    assert sum(lanes.changes.values()) > 0
    # One lane per robot, at y = its id, one series per role it had: every frame's role is
    # drawn in that role's series, and a series holds a frame only for its own role or the
    # frame where the robot's next role starts.
    for k, rec in enumerate(frames):
        roles = rec.teams["us"].roles
        before = frames[k - 1].teams["us"].roles if k else {}
        for rid, role, values in lanes.series:
            if roles.get(rid) == role:
                assert values[k] == rid
            elif not np.isnan(values[k]):
                assert before.get(rid) == role and values[k] == rid
    assert {(rid, role) for rid, role, _ in lanes.series} == {
        (rid, role) for rec in frames for rid, role in rec.teams["us"].roles.items()
    }
    # Played back to the start again, the sequence's clock runs back: frame numbers then.
    s.seek(0.0)
    s.step()
    assert score_series(list(s.history), "us", 0.15).x_label == "frame"


def test_the_timeline_numbers_frames_of_edits_on_a_still_board() -> None:
    s = Session(default_world(), playbook=rules.load_playbook())
    for k in range(4):
        s.move(Entity("ball"), Vec(0.2 * k, 0.1))
        s.step()
    sc = score_series(list(s.history), "us", 0.15)
    assert sc.x_label == "frame" and list(sc.x) == [f.index for f in s.history]


def test_build_session_defaults_to_the_shipped_playbook_and_fig6() -> None:
    s = build_session()
    assert s.playbook.text == rules.default_playbook_text() and not s.rules.watched
    assert s.scenario is not None and s.scenario.path == DEFAULT_SCENARIO
    # It opens mid-move (robots away from their targets, so the role lines show).
    assert s.has_sequence and s.playback.time == OPENING_TIME and not s.playback.playing
    result = s.step().results["us"]
    assert sum(s.world.us.robot(r).pos.dist(p) for r, p in result.targets.items()) > 3.0
    assert s.rules_path == Path("playbook.yaml").absolute()
    assert s.places.tests == Path("scenarios").absolute()


def test_broken_start_up_files_raise_rule_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("roles: [", encoding="utf-8")
    with pytest.raises(rules.RuleError) as err:
        build_session(rules=bad)
    assert str(err.value).startswith(f"{bad}:")
    with pytest.raises(rules.RuleError) as err:
        build_session(scenario=bad)
    assert str(err.value).startswith(f"{bad}:")
    with pytest.raises(rules.RuleError, match="cannot read scenario"):
        build_session(scenario=tmp_path / "missing.yaml")
    with pytest.raises(rules.RuleError, match="cannot read rules file"):
        serve(rules=tmp_path / "missing.yaml", port=0, block=False)


# -- the running app ---------------------------------------------------------------------------


def test_server_side_drag_moves_and_reanalyses(app: App) -> None:
    n = app.session.last_frame.index  # type: ignore[union-attr]
    app.push_drag(Entity.ball(), Vec(-3.0, 1.0), begin=True)
    frame = app.process()
    assert frame is not None and frame.index == n + 1
    assert app.session.world.ball.pos == Vec(-3.0, 1.0)
    assert frame.world.ball.pos == Vec(-3.0, 1.0)
    assert app.frame_ms is not None and app.latency_ms is not None
    assert f"Frame {frame.index}:" in app.panels.status.content
    assert app.session.undo() and app.session.world.ball.pos != Vec(-3.0, 1.0)


def test_drag_events_are_coalesced_into_one_frame(app: App) -> None:
    before = app.frames_drawn
    for k in range(200):
        app.push_drag(Entity.robot("us", 1), Vec(-2.0 + k * 0.005, 0.5), begin=k == 0)
    frame = app.process()
    assert frame is not None and app.frames_drawn == before + 1  # no backlog: one frame
    assert app.session.world.us.robot(1).pos == pytest.approx(Vec(-2.0 + 199 * 0.005, 0.5))
    assert app.process() is None  # nothing left pending
    assert app.session.undo() and app.session.world.us.robot(1).pos != Vec(-1.005, 0.5)


def test_nothing_pending_draws_nothing(app: App) -> None:
    before = app.frames_drawn
    assert app.process() is None and app.work() is None
    assert app.frames_drawn == before


def test_robot_count_changes_create_and_remove_nodes(app: App) -> None:
    s = app.session
    s.remove_robot("them", 5)
    settle(app)
    assert Entity.robot("them", 5) not in app.scene.robots
    assert s.add_robot("them") == 5
    settle(app)
    assert Entity.robot("them", 5) in app.scene.robots


def test_board_tab_actions(app: App) -> None:
    board, s = app.panels.board, app.session
    board.select(Entity.robot("us", 2))
    assert board.selected() == Entity.robot("us", 2)
    board.toggle_selected()
    assert not s.world.us.robot(2).available
    frame = app.process()
    assert frame is not None and 2 not in frame.results["us"].roles
    assert "us 2 out" not in board.robot.options and "us 2" in board.robot.options
    board.edit_action("undo")
    assert s.world.us.robot(2).available
    board.edit_action("redo")
    assert not s.world.us.robot(2).available
    full = s.world.field.max_robots
    while len(s.world.them.all_robots) < full:
        assert board.add("them") is not None
    assert board.add("them") is None  # the team is full: a notice, nothing added
    with pytest.raises(ValueError):
        board.edit_action("explode")


def test_apply_broken_rules_keeps_last_good(app: App) -> None:
    good = app.session.playbook
    err = app.panels.rules.apply("roles: [")
    assert err is not None and str(err).count(":") >= 3
    assert app.session.playbook is good
    assert "Not applied" in app.panels.rules.status.content
    assert app.panels.rules.apply(good.text) is None
    assert "Not applied" not in app.panels.rules.status.content


def test_save_as_test_writes_a_passing_scenario(app: App) -> None:
    tests = app.session.places.tests
    assert not tests.exists()
    path = app.panels.rules.save_test()
    assert path is not None and path.parent == tests and path.is_absolute()
    results = run_scenario(rules.load_scenario(path), app.session.playbook)
    assert results and all(r.passed for r in results)
    named = app.panels.rules.save_test("corner kick")
    assert named == tests / "corner kick.yaml"
    assert app.panels.rules.save_test("corner kick") is None  # never overwrites a test


def test_check_hint_names_the_rules_only_when_they_are_saved(app: App, tmp_path: Path) -> None:
    tab, s, test = app.panels.rules, app.session, tmp_path / "t.yaml"
    saved = s.rules_path
    assert saved.read_text(encoding="utf-8") == s.playbook.text
    assert tab.check_hint(test) == f"run: rolecall check --rules {saved} {test}"
    unsaved = s.playbook.text.replace("hysteresis: 0.15", "hysteresis: 0.2")
    assert unsaved != s.playbook.text and tab.apply(unsaved) is None
    assert tab.check_hint(test).startswith("the rules that run are not saved: save them first")


def test_check_hint_for_the_shipped_playbook() -> None:
    a = serve(port=0, block=False, worker=False)
    try:
        test = Path("t.yaml")
        assert not a.session.rules.watched
        assert a.panels.rules.check_hint(test) == f"run: rolecall check {test}"
    finally:
        a.stop()


def test_upload_scenario_text(app: App) -> None:
    text = rules.dump_scenario(default_world("division_a"))
    assert app.panels.rules.load_scenario_text(text, "uploaded.yaml")
    settle(app)
    assert app.session.world.field.name == "division_a"
    assert len(app.scene.robots) == 22
    assert not app.panels.rules.load_scenario_text("field: [", "bad.yaml")


def test_division_a_eleven_a_side_drag_reports_frame_times(app: App) -> None:
    """The whole drag-to-redraw path for Division A, 11 a side (speed: see the benchmarks)."""
    app.panels.rules.load_scenario_text(rules.dump_scenario(default_world("division_a")), "a.yaml")
    settle(app)
    times = []
    for k in range(30):
        app.push_drag(Entity.ball(), Vec(-4.0 + k * 0.25, math.sin(k) * 2.0), begin=k == 0)
        assert app.process() is not None
        assert app.frame_ms is not None and app.latency_ms is not None
        times.append(app.frame_ms)
    assert app.session.world.ball.pos == Vec(-4.0 + 29 * 0.25, math.sin(29) * 2.0)
    assert len(app.scene.robots) == 22 and f"frame {times[-1]:.1f} ms" in app.panels.status.content


def test_view_both_teams(app: App) -> None:
    app.set_view("both")
    assert app.process() is not None
    assert app.scene.analysis_lines["them"].visible
    assert "Theirs" in app.panels.status.content
    assert app.panels.board.view.value == "both"
    app.set_view("ours")
    app.process()
    assert not app.scene.analysis_lines["them"].visible


def test_a_nan_drag_is_ignored_end_to_end(app: App) -> None:
    before = app.session.world.ball.pos
    app.push_drag(Entity.ball(), Vec(math.nan, 0.0))
    app.process()
    assert app.session.world.ball.pos == before


def touch(path: Path, text: str, ahead: float) -> None:
    """Writes ``path`` with an mtime ``ahead`` seconds in the future (a sure mtime change)."""
    path.write_text(text, encoding="utf-8")
    os.utime(path, (time.time() + ahead, time.time() + ahead))


def with_margin(text: str, margin: float) -> str:
    changed = text.replace("hysteresis: 0.15", f"hysteresis: {margin}")
    assert changed != text
    return changed


def test_rules_file_change_is_reloaded_by_the_worker_round(app: App) -> None:
    path = app.session.rules_path
    assert path is not None
    changed = with_margin(path.read_text(encoding="utf-8"), 0.25)
    touch(path, changed, 5)
    app.work(now=1e9)  # a worker round that is due to look at the file
    assert app.panels.rules.editor.value == changed
    assert app.session.playbook.margin == pytest.approx(0.25)
    touch(path, "roles: [", 10)
    app.work(now=1e9 + 0.5)  # not due yet: the file is not read
    assert app.session.rules_file_changed() is not None  # it did change
    touch(path, "roles: [", 15)
    app.work(now=1e9 + 2)
    assert app.session.playbook.margin == pytest.approx(0.25)  # broken file: last good rules
    assert app.panels.rules.editor.value == changed


def test_rules_file_change_keeps_unsaved_editor_text(app: App) -> None:
    tab, s, path = app.panels.rules, app.session, app.session.rules_path
    assert path is not None
    running = s.playbook
    mine = s.rules_text + "\n# the coach's unsaved work\n"
    set_value(tab.editor, mine)
    touch(path, with_margin(s.rules_text, 0.35), 5)
    tab.poll()
    assert tab.editor.value == mine and s.playbook is running
    tab.reload()  # the coach asks for the file
    assert tab.editor.value == path.read_text(encoding="utf-8")
    assert s.playbook.margin == pytest.approx(0.35)


def test_margin_slider_follows_reloaded_rules(app: App) -> None:
    s, path = app.session, app.session.rules_path
    assert path is not None
    s.margin = 0.8  # the coach moved the slider
    touch(path, with_margin(s.rules_text, 0.45), 5)
    app.panels.rules.poll()
    assert s.margin == pytest.approx(0.45)
    assert app.panels.timeline.margin.value == pytest.approx(0.45)


def test_uploaded_rules_are_not_replaced_by_the_old_file(app: App) -> None:
    tab, s, path = app.panels.rules, app.session, app.session.rules_path
    assert path is not None
    uploaded = with_margin(s.rules_text, 0.9)
    set_value(tab.editor, uploaded)
    assert tab.apply(uploaded, filename="up.yaml") is None
    touch(path, s.rules_text + "\n# touched\n", 5)
    tab.poll()
    assert s.playbook.margin == pytest.approx(0.9) and tab.editor.value == uploaded


def test_camera_is_fitted_to_the_new_field(app: App) -> None:
    def camera_fits(name: str) -> bool:
        want = top_down_camera(FIELD_PRESETS[name])[0]
        got = tuple(app.server.initial_camera.position)
        return bool(np.allclose(got, want, atol=1e-6))

    app.session.set_field("division_a")  # what the division dropdown does
    app.request_frame(fit_camera=True)
    app.process()
    assert camera_fits("division_a")
    assert app.panels.rules.load_scenario_text(
        rules.dump_scenario(default_world("division_b")), "b.yaml"
    )
    app.process()
    assert camera_fits("division_b")


def test_timeline_redraws_at_most_every_period_and_once_the_frames_stop(
    app: App, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A period far longer than the test: a slow machine cannot make the second frame "late".
    monkeypatch.setattr("rolecall.app.panel.timeline_tab.TIMELINE_PERIOD_S", 3600.0)
    tl = app.panels.timeline
    app.process(force=True)
    drawn = tl._drawn_at
    app.push_drag(Entity.ball(), Vec(-1.0, 0.5), begin=True)
    app.process()
    assert tl._drawn_at == drawn and tl.stale
    assert app.process() is None  # nothing pending: the skipped timeline is drawn now
    assert not tl.stale and tl._drawn_at > drawn
    assert f"last {len(app.session.history)} frames" in tl.text.content


def test_a_frame_does_not_overwrite_the_coachs_new_choice(app: App) -> None:
    board, tl, s = app.panels.board, app.panels.timeline, app.session
    assert s.world.referee != "halt"
    set_value(board.referee, "halt")  # the coach's pick, before its callback reached the session
    set_value(tl.time, 4.0)
    app.process(force=True)  # a frame of the world without it
    assert board.referee.value == "halt" and tl.time.value == 4.0
    s.seek(1.0)  # changes of the session's own do reach the controls
    s.set_referee("stop")
    app.process(force=True)
    assert board.referee.value == "stop" and tl.time.value == 1.0


def test_playback_is_driven_frame_by_frame(app: App) -> None:
    s, tl = app.session, app.panels.timeline
    assert s.has_sequence
    s.seek(0.0)  # the default board opens mid-move
    tl.playback_action("play")
    assert s.playback.playing
    first = app.tick(0.5)
    assert first is not None and first.time == pytest.approx(0.5)
    second = app.tick(0.25)
    assert second is not None and second.time == pytest.approx(0.75)
    assert second.world != first.world
    tl.playback_action("pause")
    assert app.process() is not None  # the frame the pause asked for
    assert app.tick(0.5) is None  # paused: nothing moves, nothing is drawn
    tl.playback_action("step")
    assert s.playback.time == pytest.approx(0.85) and not s.playback.playing


def run_now(coroutine: Any) -> None:
    """Runs a coroutine that never awaits (the drag handler only stores the pointer).

    Not ``asyncio.run``: a browser test's event loop may be running in this thread.
    """
    try:
        coroutine.send(None)
    except StopIteration:
        return
    raise AssertionError("the drag handler awaited something")


def test_drag_handler_follows_the_pointer_without_overshoot(app: App) -> None:
    """viser's drag events as DESIGN.md describes them: ``start_position`` moves with the node
    and the final ``end`` repeats the last pointer. Adding ``end - start`` would overshoot."""
    ball = Entity.ball()
    app.session.move(ball, Vec(0.0, 0.0))
    app.process(force=True)
    grab = np.array([0.05, 0.03, 0.015])  # off-centre, on the halo
    client = SimpleNamespace(camera=SimpleNamespace(position=(0.0, 0.0, 12.0)))

    def event(phase: str, pointer: np.ndarray) -> Any:
        node = app.session.world.ball.pos
        live_start = (node.x + grab[0], node.y + grab[1], grab[2])
        return SimpleNamespace(
            client_id=1,
            client=client,
            phase=phase,
            start_position=live_start,
            end_position=tuple(pointer),
        )

    pointers = [grab + np.array([0.5 * k, -0.25 * k, 0.0]) for k in range(1, 5)]
    run_now(app._on_drag(ball, event("start", grab)))
    app.process()
    for pointer in pointers:
        run_now(app._on_drag(ball, event("update", pointer)))
        app.process()
    run_now(app._on_drag(ball, event("end", pointers[-1])))
    app.process()
    assert app.session.world.ball.pos.dist(Vec(2.0, -1.0)) < 1e-9
    assert app.session.undo(by=1) and app.session.world.ball.pos == Vec(0.0, 0.0)


def test_clicking_a_robot_selects_it(app: App) -> None:
    app.scene.on_select(Entity.robot("them", 2))  # type: ignore[misc]
    assert app.panels.board.selected() == Entity.robot("them", 2)


def test_the_worker_thread_draws_and_stops(tmp_path: Path) -> None:
    """The one test with the real worker: it draws the first frame and stops cleanly."""
    a = serve(port=0, block=False)
    try:
        assert a.wait_frame(1)
    finally:
        a.stop()
    assert a._worker is not None and not a._worker.is_alive()


# -- saves under faults ------------------------------------------------------------------------


def edited(app: App, margin: float) -> str:
    text = with_margin(app.session.rules_text, margin)
    set_value(app.panels.rules.editor, text)
    return text


def test_a_read_only_rules_file_is_refused_and_the_board_says_what_runs(app: App) -> None:
    tab, s, path = app.panels.rules, app.session, app.session.rules_path
    on_disk = path.read_text(encoding="utf-8")
    path.chmod(0o444)
    text = edited(app, 0.55)
    assert tab.save(text) is not None
    assert path.read_text(encoding="utf-8") == on_disk, "the read-only file is not overwritten"
    assert not path.with_name(path.name + ".bak").exists()
    assert tab.editor.value == text, "the coach's text stays"
    assert s.margin == pytest.approx(0.55), "the edited rules run"
    assert "**not saved**" in tab.status.content and "read-only" in tab.status.content
    assert f"`{path}` holds other rules" in tab.status.content
    assert app.notices.errors_shown("rules") == 0  # no page connected; nothing to show
    # The file is still the one followed: an edit on disk is noticed, and not applied over
    # the unsaved rules that run.
    path.chmod(0o644)
    touch(path, with_margin(on_disk, 0.65), 5)
    tab.poll()
    assert s.margin == pytest.approx(0.55) and tab.editor.value == text
    assert tab.save(text) is None and path.read_text(encoding="utf-8") == text
    assert "as saved" in tab.status.content and "Last save failed" not in tab.status.content


def test_saving_to_a_named_pipe_returns_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "playbook.yaml"
    real = tmp_path / "real.yaml"
    real.write_text(rules.default_playbook_text(), encoding="utf-8")
    a = serve(rules=real, tests=tmp_path / "t", port=0, block=False, worker=False)
    try:
        real.unlink()
        os.mkfifo(real)  # the rules file became a named pipe while the board ran
        t0 = time.monotonic()
        assert a.panels.rules.save(a.session.rules_text + "\n# x\n") is not None
        a.panels.rules.poll()  # following the file does not block on it either
        assert time.monotonic() - t0 < 5
        assert "named pipe" in a.panels.rules.status.content
    finally:
        a.stop()
    assert not fifo.exists()


def test_start_up_removes_the_temporary_files_a_killed_board_left(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rules_file = tmp_path / "playbook.yaml"
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    tests = tmp_path / "tests"
    tests.mkdir()
    stale = [
        tmp_path / f".playbook.yaml.rolecall-{os.getpid()}-0123abcd.tmp",
        tests / f".test_x_1.yaml.rolecall-{os.getpid()}-89abcdef.tmp",
    ]
    kept = tmp_path / ".playbook.yaml.swp"
    for p in [*stale, kept]:
        p.write_text("x")
    a = serve(rules=rules_file, tests=tests, port=0, block=False, worker=False)
    a.stop()
    assert not any(p.exists() for p in stale) and kept.exists()
    assert "removed 2 temporary files a killed board left" in capsys.readouterr().out


# -- two pages on one board (real websocket pages, no browser) ---------------------------------


def test_each_page_sees_who_is_on_the_board(app: App) -> None:
    one = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "page 1 to join")
    wait_until(lambda: "you (page 1) only" in one.text(), "page 1's line")
    two = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 2, "page 2 to join")
    wait_until(lambda: "**page 1 (you)** · page 2" in one.text(), "page 1 to see page 2")
    wait_until(lambda: "page 1 · **page 2 (you)**" in two.text(), "page 2 to see page 1")
    two.close()
    wait_until(lambda: "you (page 1) only" in one.text(), "page 1 to see page 2 leave")
    one.close()


def test_another_pages_edit_is_announced_and_undo_takes_back_your_own(app: App) -> None:
    one, two = open_page(app), open_page(app)
    wait_until(lambda: len(app.presence.pages) == 2, "both pages")
    s = app.session
    start = s.world.referee
    one.set("Referee", "halt")
    wait_until(lambda: s.world.referee == "halt", "page 1's edit")
    app.process()
    two.set("Division", "division_a")
    wait_until(lambda: s.world.field.name == "division_a", "page 2's edit")
    app.process()
    assert "page 2: field: division_a" in one.note("Edited on another page")
    assert "page 1: referee: halt" in two.note("Edited on another page")
    assert not [b for t, b in one.notes if "page 1:" in b], "no notice of your own edits"
    one.click("Edit", "undo")
    wait_until(lambda: s.world.referee == start, "page 1's undo")
    assert s.world.field.name == "division_a", "page 2's later edit stays"
    one.close()
    two.close()


def test_a_new_rule_error_replaces_the_one_it_makes_stale(app: App) -> None:
    """Two broken Applies in a row: the page shows the second error only, not both."""
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    page.set("Playbook", "roles: [")
    wait_until(lambda: app.panels.rules.editor.value == "roles: [", "the broken text")
    page.click("Rules", "apply")
    first = page.note("Rules not applied")
    assert "YAML" in first
    seen = len(page.notes)
    broken = app.session.rules_text.replace("role: keeper", "role: goalie_x", 1)
    page.set("Playbook", broken)
    wait_until(lambda: app.panels.rules.editor.value == broken, "the second broken text")
    page.click("Rules", "apply")
    assert "unknown role 'goalie_x'" in page.note("Rules not applied", since=seen)
    wait_until(lambda: page.removed_notes >= 1, "the first error to be removed")
    assert app.notices.errors_shown("rules") == 1
    page.close()


def test_stale_rule_errors_clear_after_a_good_apply(app: App) -> None:
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    good = app.session.rules_text
    page.set("Playbook", "roles: [")
    wait_until(lambda: app.panels.rules.editor.value == "roles: [", "the broken text")
    page.click("Rules", "apply")
    assert "playbook.yaml:" in page.note("Rules not applied")
    assert app.notices.errors_shown("rules") == 1
    page.set("Playbook", good + "\n# fixed\n")
    wait_until(lambda: app.panels.rules.editor.value.endswith("# fixed\n"), "the fixed text")
    page.click("Rules", "apply")
    page.note("Rules applied")
    wait_until(lambda: page.removed_notes >= 1, "the stale error to be removed")
    assert app.notices.errors_shown("rules") == 0
    page.close()


def test_rules_with_time_costs_show_seconds(app: App) -> None:
    text = (Path(__file__).resolve().parents[2] / "static" / "scenarios").joinpath(
        "counter_press_rules.yaml"
    )
    assert app.panels.rules.apply(text.read_text(encoding="utf-8")) is None
    assert app.session.playbook.cost_unit == "s"
    assert app.panels.timeline.margin.label == "Margin (s)"
    assert app.panels.timeline.scores_plot.title == "Bottleneck (s)"
    frame = app.process()
    assert frame is not None
    assert f"bottleneck {frame.results['us'].bottleneck:.2f} s" in app.panels.status.content
    assert app.panels.rules.apply(rules.default_playbook_text()) is None
    assert app.panels.timeline.margin.label == "Margin (m)"


def test_compacted_role_lanes_draw_the_same_stretches_from_fewer_points() -> None:
    scenario = rules.load_scenario(
        Path(__file__).resolve().parents[2] / "static" / "scenarios" / "fig6_sequence.yaml"
    )
    s = Session(scenario.world, playbook=rules.load_playbook(), scenario=scenario)
    for k in range(120):
        s.seek(k * 0.1)
        s.step()
    lanes = role_lanes(list(s.history), "us")
    small = lanes.compacted()
    assert len(small.x) < len(lanes.x) / 2  # roles change far less often than frames

    def stretches(x: np.ndarray, v: np.ndarray) -> list[tuple[float, float, float]]:
        """(start x, end x, y) of each run of drawn points, as uPlot draws them."""
        runs, start = [], None
        for k in range(len(v) + 1):
            on = k < len(v) and not np.isnan(v[k])
            if on and start is None:
                start = k
            if not on and start is not None:
                assert np.all(v[start:k] == v[start]), "a lane is flat within a stretch"
                runs.append((float(x[start]), float(x[k - 1]), float(v[start])))
                start = None
        return runs

    assert [(r, role) for r, role, _ in small.series] == [(r, role) for r, role, _ in lanes.series]
    for (_, _, big), (_, _, few) in zip(lanes.series, small.series, strict=True):
        assert stretches(small.x, few) == stretches(lanes.x, big)
