"""The board's state logic without a browser: editing, rules, planners, history, playback."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import pytest
import rolecall.rules as rules
from rolecall.app.board.places import Places, numbered, scenario_stem
from rolecall.app.board.session import (
    Entity,
    Session,
    default_world,
    expectation,
    moved,
    sanitized,
)
from rolecall.rules import Vec
from rolecall.rules.testing.check import check_paths, run_scenario

STATIC = Path(__file__).resolve().parents[3] / "static" / "scenarios"


@pytest.fixture
def playbook() -> rules.Playbook:
    return rules.load_playbook()


@pytest.fixture
def session(playbook: rules.Playbook) -> Session:
    return Session(default_world("division_b"), playbook=playbook)


@pytest.fixture
def fig6(playbook: rules.Playbook) -> Session:
    scenario = rules.load_scenario(STATIC / "fig6_sequence.yaml")
    return Session(scenario.world, playbook=playbook, scenario=scenario)


def test_drag_off_the_field_is_clamped_to_the_boundary(session: Session) -> None:
    f = session.world.field
    got = session.move(Entity.robot("us", 1), Vec(100.0, -100.0))
    assert got == Vec(f.half_length + f.boundary, -(f.half_width + f.boundary))
    assert session.world.us.robot(1).pos == got


def test_nan_never_reaches_the_world(session: Session) -> None:
    before = session.world
    assert session.move(Entity.ball(), Vec(math.nan, 0.0)) is None
    assert session.move(Entity.robot("them", 2), Vec(0.0, math.inf)) is None
    assert session.world == before
    assert moved(before, Entity.ball(), Vec(math.nan, 1.0)) == before
    bad = moved(before, Entity.ball(), Vec(1.0, 1.0))
    import dataclasses

    bad = dataclasses.replace(bad, ball=rules.Ball(Vec(math.nan, 2.0)))
    assert all(math.isfinite(v) for v in sanitized(bad).ball.pos)


def test_a_clean_world_is_shown_as_it_is_and_any_flaw_is_fixed() -> None:
    """A log's worlds are already clean: shown as they are. One flaw anywhere (a NaN, an
    infinity, a robot or ball beyond the run-off area, an orientation that is not finite) is
    fixed, and every other robot is kept as it was."""
    import dataclasses
    import random

    rng = random.Random(5)
    f = rules.DIVISION_A
    hx, hy = f.half_length + f.boundary, f.half_width + f.boundary
    flaws = [math.nan, math.inf, -math.inf]  # never finite; off the field by axis below
    for trial in range(300):

        def robots(color: str) -> rules.Team:
            rs = [
                rules.Robot(
                    i,
                    Vec(rng.uniform(-hx, hx), rng.uniform(-hy, hy)),
                    Vec(rng.uniform(-3, 3), rng.uniform(-3, 3)),
                    orientation=rng.choice([None, rng.uniform(-3.2, 3.2)]),
                )
                for i in range(11)
            ]
            return rules.Team(color, 0, tuple(rs))

        w = rules.World(
            field=f,
            us=robots("yellow"),
            them=robots("blue"),
            ball=rules.Ball(Vec(rng.uniform(-hx, hx), rng.uniform(-hy, hy))),
        )
        assert sanitized(w) is w  # clean: as it is
        if trial % 3 == 0:  # a flaw in a robot's position, velocity or orientation
            team = rng.choice(["us", "them"])
            t = getattr(w, team)
            k = rng.randrange(11)
            r = t.all_robots[k]
            what = rng.choice(["x", "y", "vx", "orientation"])
            off = {"x": [hx + 0.5, -hx - 2.0], "y": [hy + 0.01, -hy - 1.0]}.get(what, [])
            bad = rng.choice([*off, *flaws])
            r = {
                "x": dataclasses.replace(r, pos=Vec(bad, r.pos.y)),
                "y": dataclasses.replace(r, pos=Vec(r.pos.x, bad)),
                "vx": dataclasses.replace(r, vel=Vec(bad, 0.0)),
                "orientation": dataclasses.replace(r, orientation=bad),
            }[what]
            robots_now = list(t.all_robots)
            robots_now[k] = r
            w = dataclasses.replace(
                w, **{team: dataclasses.replace(t, all_robots=tuple(robots_now))}
            )
        elif trial % 3 == 1:  # a flaw in the ball
            w = dataclasses.replace(w, ball=rules.Ball(Vec(rng.choice([*flaws, hx + 1.0]), 0.0)))
        else:
            continue
        got = sanitized(w)
        assert got is not w
        for team in (got.us, got.them):
            for r in team.all_robots:
                assert -hx <= r.pos.x <= hx and -hy <= r.pos.y <= hy
                assert math.isfinite(r.vel.x) and math.isfinite(r.vel.y)
                assert r.orientation is None or math.isfinite(r.orientation)
        assert -hx <= got.ball.pos.x <= hx and math.isfinite(got.ball.pos.y)
        assert sanitized(got) is got  # fixed once, clean after
        # what had no flaw is kept as it was
        same = [
            (a, b)
            for ta, tb in ((w.us, got.us), (w.them, got.them))
            for a, b in zip(ta.all_robots, tb.all_robots, strict=True)
        ]
        flawed = sum(1 for a, b in same if a != b)
        assert flawed <= 1


def test_moving_a_robot_that_does_not_exist_is_refused(session: Session) -> None:
    assert session.move(Entity.robot("us", 15), Vec(0.0, 0.0)) is None


def test_add_robots_up_to_max_then_remove(session: Session) -> None:
    session.remove_robot("us", 3)
    assert session.world.us.robot(3) is None
    assert session.add_robot("us") == 3  # lowest free id
    assert session.add_robot("us") is None  # 6 is the division B maximum
    assert len(session.world.us.all_robots) == session.world.field.max_robots
    assert not session.remove_robot("us", 14)


def test_take_out_and_put_back(session: Session) -> None:
    session.set_available("them", 2, False)
    assert not session.world.them.robot(2).available
    assert 2 not in [r.id for r in session.world.them.robots]
    frame = session.step()
    assert 2 not in frame.results["them"].roles
    session.set_available("them", 2, True)
    assert session.world.them.robot(2).available


def test_undo_redo_world_edits(session: Session) -> None:
    start = session.world
    session.move(Entity.ball(), Vec(1.0, 1.0))
    session.set_referee("direct_free_them")
    assert session.undo() and session.world.referee == start.referee
    assert session.undo() and session.world == start
    assert not session.undo()
    assert session.redo() and session.world.ball.pos == Vec(1.0, 1.0)
    session.move(Entity.ball(), Vec(2.0, 0.0))
    assert not session.redo()  # a new edit clears redo


def test_a_drag_is_one_undo_step(session: Session) -> None:
    start = session.world
    session.checkpoint()
    for x in (0.2, 0.4, 0.6):
        session.move(Entity.ball(), Vec(x, 0.0), record=False)
    assert session.undo() and session.world == start


def test_unknown_referee_command_is_refused(session: Session) -> None:
    with pytest.raises(ValueError):
        session.set_referee("kick_everyone")


def test_division_switch_drops_extra_robots_and_clamps(playbook: rules.Playbook) -> None:
    s = Session(default_world("division_a"), playbook=playbook)
    assert len(s.world.us.all_robots) == 11
    s.set_field("division_b")
    assert len(s.world.us.all_robots) == 6
    assert all(s.world.field.contains(r.pos, margin=0.31) for r in s.world.them.all_robots)


def test_step_runs_both_planners_and_records_history(fig6: Session) -> None:
    frame = fig6.step()
    assert set(frame.results) == {"us", "them"}
    assert frame.results["us"].situation == "defend_free_kick"
    assert frame.errors == ()
    assert len(fig6.history) == 1 and fig6.last_frame is frame
    fig6.step()
    assert [f.index for f in fig6.history] == [0, 1]


def test_broken_rules_keep_the_last_good_ones(session: Session) -> None:
    good = session.playbook
    err = session.apply_rules(good.text.replace("roles:", "roles: [", 1))
    assert isinstance(err, rules.RuleError)
    assert err.location is not None and err.location.line >= 1
    assert str(err).startswith(f"{session.rules_path}:")  # the editor edits the rules file
    assert session.playbook is good
    assert session.step().results["us"].situation is not None
    assert session.apply_rules(good.text) is None
    assert session.playbook is not good


def test_runtime_rule_error_is_reported_and_the_frame_still_draws(session: Session) -> None:
    text = session.playbook.text.replace(
        "  at: keeper_spot", "  at: (1 / (ball.pos.x - ball.pos.x), 0)", 1
    )
    assert text != session.playbook.text
    assert session.apply_rules(text) is None
    frame = session.step()
    assert frame.errors, "a division by zero must show as a rule error"
    assert "us" in frame.results


def file_session(path: Path, text: str) -> Session:
    path.write_text(text, encoding="utf-8")
    return Session(default_world(), playbook=rules.load_playbook(path), rules_path=path)


def test_rules_file_is_watched(tmp_path: Path, playbook: rules.Playbook) -> None:
    path = tmp_path / "rules.yaml"
    s = file_session(path, playbook.text)
    assert s.rules_path == path and s.rules.watched and s.rules.saved
    assert s.rules_file_changed() is None
    changed = playbook.text.replace("hysteresis: 0.15", "hysteresis: 0.4")
    path.write_text(changed, encoding="utf-8")
    os.utime(path, (1, 1))
    assert s.rules_file_changed() == changed
    assert s.rules_file_changed() is None  # seen once
    assert s.playbook.margin == pytest.approx(0.15)  # the caller decides whether to apply
    assert s.reload_rules(changed) is None
    assert s.margin == pytest.approx(0.4) and s.rules.saved
    os.utime(path, (2, 2))
    assert s.rules_file_changed() is None  # touched, same text: nothing new


def test_rules_not_from_the_file_are_unsaved_and_the_file_is_still_followed(
    tmp_path: Path, playbook: rules.Playbook
) -> None:
    path = tmp_path / "rules.yaml"
    s = file_session(path, playbook.text)
    uploaded = playbook.text + "\n# uploaded\n"
    assert s.apply_rules(uploaded, source="upload up.yaml", filename="up.yaml") is None
    assert not s.rules.saved and s.rules.source == "upload up.yaml"
    path.write_text(playbook.text + "\n# touched\n", encoding="utf-8")
    os.utime(path, (3, 3))
    assert s.rules_file_changed() is not None  # reported: the caller keeps the unsaved rules
    assert s.playbook.filename == "up.yaml"


def test_shipped_rules_save_to_playbook_yaml_and_are_followed_after(
    tmp_path: Path, playbook: rules.Playbook
) -> None:
    places = Places(rules_file=tmp_path / "playbook.yaml", tests=tmp_path / "scenarios")
    s = Session(default_world(), playbook=playbook, places=places)
    assert s.rules.saved and not s.rules.watched and s.rules_file_changed() is None
    assert s.save_rules(playbook.text) is None
    assert places.rules_file.read_text(encoding="utf-8") == playbook.text
    assert s.rules.watched and s.rules.saved
    assert not places.tests.exists(), "the test folder is made when a test is saved"


def test_save_rules_keeps_the_original_as_backup(tmp_path: Path, playbook: rules.Playbook) -> None:
    path = tmp_path / "mine.yaml"
    bak = tmp_path / "mine.yaml.bak"
    path.write_text("old", encoding="utf-8")
    session = Session(default_world(), playbook=playbook, rules_path=path)
    first = session.playbook.text
    second = first + "\n# second save\n"
    assert session.save_rules(first) is None
    assert path.read_text(encoding="utf-8") == first
    assert bak.read_text(encoding="utf-8") == "old"
    assert session.save_rules(second) is None
    assert path.read_text(encoding="utf-8") == second
    assert bak.read_text(encoding="utf-8") == "old"  # still the file the session started with
    os.utime(path, (1, 1))
    assert session.save_rules(second) is None
    assert path.stat().st_mtime == 1  # unchanged text: nothing written
    assert session.save_rules("roles: [") is not None
    assert path.read_text(encoding="utf-8") == second  # broken rules not saved


def test_margin_and_hysteresis_reach_the_planners(session: Session) -> None:
    assert session.margin == pytest.approx(session.playbook.margin)
    session.margin = 0.7
    session.hysteresis = False
    for team in ("us", "them"):
        assert session.planner(team).margin == pytest.approx(0.7)
        assert session.planner(team).hysteresis is False
    assert session.margin == pytest.approx(0.7) and session.hysteresis is False
    with pytest.raises(ValueError):
        session.margin = math.nan


def test_new_rules_bring_their_own_margin(session: Session) -> None:
    session.margin = 0.7
    text = session.playbook.text.replace("hysteresis: 0.15", "hysteresis: 0.3")
    assert text != session.playbook.text
    assert session.apply_rules(text) is None
    assert session.margin == pytest.approx(0.3)
    assert all(session.planner(t).margin == pytest.approx(0.3) for t in ("us", "them"))
    assert all(session.planner(t).margin_override is None for t in ("us", "them"))


def test_exported_test_passes_rolecall_check(tmp_path: Path, fig6: Session) -> None:
    fig6.move(Entity.ball(), Vec(-1.0, -0.5))
    exported = fig6.export_test()
    assert exported.reproduces and exported.passes and exported.keyframes == 1
    places = Places.of(None, tmp_path)
    names = numbered(scenario_stem(exported.situation))
    path = places.save_test(exported.text, names=names)
    scenario = rules.load_scenario(path)
    results = run_scenario(scenario, fig6.playbook)
    assert results and all(r.passed for r in results), [str(f) for r in results for f in r.failures]
    assert (
        places.save_test(exported.text, names=numbered(scenario_stem(exported.situation))) != path
    )


@pytest.mark.parametrize("x", [0.0004, -0.0004])
def test_exported_test_next_to_a_decision_boundary_passes(
    tmp_path: Path, session: Session, x: float
) -> None:
    # The ball 0.4 mm from the halfway line: the file rounds it onto the line, so the
    # expectation must be the one for the rounded world the file holds.
    session.set_referee("normal_start")
    session.move(Entity.ball(), Vec(x, 1.0))
    exported = session.export_test()
    text, exp = exported.text, exported.expectations["us"]
    path = tmp_path / "boundary.yaml"
    path.write_text(text, encoding="utf-8")
    assert rules.load_scenario(path).world.ball.pos == Vec(0.0, 1.0)
    results, skipped = check_paths([path], session.playbook)
    assert results and not skipped
    assert all(r.passed for r in results), [str(f) for r in results for f in r.failures]
    assert f"situation: {exp['situation']}" in text


def test_expectation_counts_kept_tasks(fig6: Session) -> None:
    result = fig6.step().results["us"]
    exp = expectation(result)
    assert exp["tasks"] == result.role_counts()
    assert exp["roles"].keys() == result.roles.keys()
    for rid, want in exp["roles"].items():  # the task key, or the role of a robot without one
        assert want == result.assignment.get(rid, result.roles[rid]) or rid not in result.agents


def test_sequence_playback_interpolates(fig6: Session) -> None:
    assert fig6.has_sequence and fig6.duration == pytest.approx(7.5)
    fig6.seek(0.75)
    kf0, kf1 = fig6.scenario.keyframes[0].world, fig6.scenario.keyframes[1].world
    mid = (kf0.ball.pos + kf1.ball.pos) * 0.5
    assert fig6.world.ball.pos.dist(mid) < 1e-6
    fig6.play()
    assert fig6.tick(1.0)
    assert fig6.playback.time == pytest.approx(1.75)
    fig6.set_playback(loop=False)
    fig6.tick(100.0)
    assert fig6.playback.time == pytest.approx(7.5) and not fig6.playback.playing
    fig6.seek(math.nan)  # ignored
    assert fig6.playback.time == pytest.approx(7.5)


SHORT_SEQUENCE = """
field: division_b
frames:
  - t: 0
    referee: normal_start
    ball: [0, 0]
    us: {color: yellow, keeper: 0, robots: {0: [-4, 0], 1: [-2, 1], 2: [-2, -1]}}
    them: {color: blue, keeper: 0, robots: {0: [4, 0], 1: [2, 1], 2: [2, -1]}}
  - t: 5
    ball: [1, 1]
    us: {robots: {0: [-4, 0], 1: [-1, 1], 2: [-1, -1]}}
    them: {robots: {0: [4, 0], 1: [1, 1], 2: [1, -1]}}
"""
EDITS = {
    "move": lambda s: s.move(Entity.ball(), Vec(-2.0, 1.0), record=False),
    "availability": lambda s: s.set_available("us", 1, False),
    "add robot": lambda s: s.add_robot("them"),
    "remove robot": lambda s: s.remove_robot("them", 2),
    "referee": lambda s: s.set_referee("halt"),
    "division": lambda s: s.set_field("division_a"),
    "scrub": lambda s: s.seek(3.0),
}


@pytest.mark.parametrize("edit", EDITS)
def test_an_edit_during_playback_pauses_it_and_survives_the_next_tick(
    playbook: rules.Playbook, edit: str
) -> None:
    scenario = rules.parse_scenario(SHORT_SEQUENCE)
    s = Session(scenario.world, playbook=playbook, scenario=scenario)
    s.play()
    s.tick(0.1)
    before = s.world
    EDITS[edit](s)
    edited = s.world
    assert edited != before
    assert not s.playback.playing
    assert not s.tick(0.1)
    assert s.world == edited


def test_a_scrub_after_a_paused_drag_keeps_the_drag_as_an_undo_step(fig6: Session) -> None:
    fig6.seek(1.0)
    fig6.checkpoint()  # what a drag does
    fig6.move(Entity.ball(), Vec(-2.0, 1.0), record=False)
    dragged = fig6.world
    fig6.seek(2.0)
    assert fig6.world != dragged
    assert fig6.undo() and fig6.world == dragged
    # Playing from an edited world keeps it too.
    fig6.play()
    fig6.tick(0.5)
    assert fig6.undo() and fig6.world == dragged


def test_simulate_drives_our_robots_to_their_targets(fig6: Session) -> None:
    frame = fig6.step()
    targets = frame.results["us"].targets
    fig6.set_playback(simulate=True, robot_speed=1.0)
    fig6.play()
    before = {r.id: r.pos for r in fig6.world.us.all_robots}
    fig6.tick(0.1)
    for r in fig6.world.us.all_robots:
        if r.id in targets and before[r.id].dist(targets[r.id]) > 0.2:
            assert r.pos.dist(targets[r.id]) < before[r.id].dist(targets[r.id])
            assert r.pos.dist(before[r.id]) <= 0.1 + 1e-9


def test_view_modes(session: Session) -> None:
    session.set_view("both")
    assert session.view_teams == ("us", "them")
    with pytest.raises(ValueError):
        session.set_view("nobody")


def test_entity_labels_round_trip() -> None:
    for e in (Entity.ball(), Entity.robot("us", 3), Entity.robot("them", 0)):
        assert Entity.parse(e.label) == e
    with pytest.raises(ValueError):
        Entity.parse("referee 1")


def test_play_step_load_scenario_and_reset(fig6: Session) -> None:
    fig6.seek(fig6.duration)
    fig6.play()
    assert fig6.playback.playing and fig6.playback.time == 0.0
    fig6.step_playback(0.5)
    assert not fig6.playback.playing and fig6.playback.time == pytest.approx(0.5)
    fig6.step()
    fig6.load_scenario(rules.parse_scenario(rules.dump_scenario(default_world("division_a"))))
    assert fig6.world.field.name == "division_a" and not fig6.has_sequence
    assert len(fig6.history) == 0
    fig6.move(Entity.ball(), Vec(1.0, 1.0))
    fig6.reset_world()
    assert fig6.world.ball.pos == Vec(0.0, 0.0)


def test_hysteresis_off_never_holds_and_switches_at_least_as_often(
    playbook: rules.Playbook,
) -> None:
    from rolecall.app.board.timeline import score_series

    scenario = rules.load_scenario(STATIC / "fig6_sequence.yaml")
    counts = {}
    for on in (True, False):
        s = Session(scenario.world, playbook=playbook, scenario=scenario)
        s.hysteresis = on
        for k in range(151):
            s.seek(k * 0.05)
            s.step()
        sc = score_series(s.history, "us", s.margin)
        counts[on] = (sc.switch_count, sc.held_count)
    assert counts[True][1] > 0 and counts[False][1] == 0
    assert counts[False][0] >= counts[True][0]


# -- the timeline: replayed at once, bounded ---------------------------------------------------


def played(
    playbook: rules.Playbook, *, hysteresis: bool = True, margin: float | None = None
) -> Session:
    scenario = rules.load_scenario(STATIC / "fig6_sequence.yaml")
    s = Session(scenario.world, playbook=playbook, scenario=scenario)
    s.hysteresis = hysteresis
    if margin is not None:
        s.margin = margin
    for k in range(151):
        s.seek(k * 0.05)
        s.step()
    return s


def decided(s: Session, team: str = "us") -> list[tuple[Any, ...]]:
    return [
        (r.teams[team].roles, r.teams[team].bottleneck, r.teams[team].switched, r.teams[team].held)
        for r in s.history
    ]


@pytest.mark.parametrize(("hysteresis", "margin"), [(False, None), (True, 0.5), (True, 0.0)])
def test_changing_the_hysteresis_redecides_the_history_at_once(
    playbook: rules.Playbook, hysteresis: bool, margin: float | None
) -> None:
    s = played(playbook)
    frames = len(s.history)
    if margin is not None:
        s.margin = margin
    s.hysteresis = hysteresis
    assert len(s.history) == frames, "no new frame was needed"
    fresh = played(playbook, hysteresis=hysteresis, margin=margin)
    for team in ("us", "them"):
        assert decided(s, team) == decided(fresh, team), "as if it had run so from the start"
    # The planners carry on from the replay: the next frame continues the timeline shown.
    assert s.step().results["us"].roles == fresh.step().results["us"].roles


def test_hysteresis_off_in_the_replay_never_holds(playbook: rules.Playbook) -> None:
    from rolecall.app.board.timeline import score_series

    s = played(playbook)
    on = score_series(s.history, "us", s.margin)
    s.hysteresis = False
    off = score_series(s.history, "us", s.margin)
    assert on.held_count > 0 and off.held_count == 0
    assert off.switch_count >= on.switch_count
    s.hysteresis = True
    back = score_series(s.history, "us", s.margin)
    assert (back.held_count, back.switch_count) == (on.held_count, on.switch_count)


def test_reset_clears_the_history(fig6: Session) -> None:
    for k in range(5):
        fig6.seek(k * 0.5)
        fig6.step()
    fig6.move(Entity.ball(), Vec(1.0, 1.0))
    fig6.reset_world()
    assert len(fig6.history) == 0 and fig6.world == fig6.scenario.world  # type: ignore[union-attr]
    assert fig6.undo(), "the world it left stays an undo step"


def test_the_history_is_bounded_by_size() -> None:
    from rolecall.app.board.history import History

    h = History(max_frames=1000, max_bytes=50_000)
    s = played(rules.load_playbook())
    records = list(s.history)
    for rec in records:
        h.append(rec)
    assert h.nbytes <= 50_000 and 0 < len(h) < len(records)
    assert list(h)[-1] is records[-1], "the newest frames are kept"
    assert h.nbytes == sum(r.nbytes for r in h)


def test_frames_that_hold_a_lot_keep_the_history_small(playbook: rules.Playbook) -> None:
    """Whatever a frame holds (the issue's frames held 197 MB of task keys), the timeline
    keeps a small record: task keys as numbers, dropped tasks and messages not at all.

    The rules now bound keys and tasks; this builds frames past those bounds (100 kB keys,
    2,000 dropped tasks with 1 kB keys, long messages: ~4 MB per frame and team) and checks
    that the memory held after 20 of them grows by far less than one frame.
    """
    import tracemalloc
    from dataclasses import replace

    from rolecall.app.board.history import History, frame_record
    from rolecall.rules import TaskInfo

    s = Session(default_world("division_a"), playbook=playbook)
    base = s.step()

    def heavy(k: int) -> Any:
        results = {}
        for team, r in base.results.items():
            tasks = [replace(t, key=f"{t.key}:{k}:" + "k" * 100_000) for t in r.tasks]
            dropped = [
                TaskInfo(f"{i}:" + "d" * 1000, "marker", Vec(0.0, 0.0), 99) for i in range(2000)
            ]
            assignment = {
                rid: tasks[[t.key for t in r.tasks].index(key)].key
                for rid, key in r.assignment.items()
            }
            results[team] = replace(r, tasks=tasks, dropped=dropped, assignment=assignment)
        return replace(base, index=k, results=results, errors=("e" * 100_000,))

    history = History()
    idle = {"us": "idle", "them": "idle"}
    size = sum(len(t.key) for r in heavy(0).results.values() for t in (*r.tasks, *r.dropped))
    assert size > 4_000_000
    tracemalloc.start()
    try:
        history.append(frame_record(heavy(0), idle))
        before = tracemalloc.get_traced_memory()[0]
        for k in range(1, 21):
            history.append(frame_record(heavy(k), idle))
        grown = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert grown < 500_000, f"{grown:,} bytes kept for 20 frames of {size:,} bytes of keys"
    assert history.nbytes < 300_000 and len(history) == 21
    roles = [rec.teams["us"].roles for rec in history]
    assert all(r == base.results["us"].roles for r in roles), "the roles shown are kept"


# -- two pages on one board --------------------------------------------------------------------


def test_undo_takes_back_your_own_edits_first(session: Session) -> None:
    start = session.world
    session.set_referee("halt", by=1)  # page 1
    session.move(Entity.ball(), Vec(1.0, 1.0), by=2)  # page 2, later
    assert session.undo(by=1)
    assert session.world.referee == start.referee, "page 1's own edit is undone"
    assert session.world.ball.pos == Vec(1.0, 1.0), "page 2's later edit stays"
    assert session.last_edit is not None and session.last_edit.by == 1
    assert session.redo(by=1) and session.world.referee == "halt"
    assert session.undo(by=3), "a page without edits of its own undoes the newest"
    assert session.world.referee == start.referee and session.world.ball.pos == Vec(1.0, 1.0)
    assert session.undo(by=3) and session.world == start


def test_a_drag_by_another_page_is_one_undo_step_of_theirs(session: Session) -> None:
    start = session.world
    session.checkpoint(by=2, label="moved the ball")
    for x in (0.2, 0.4, 0.6):
        session.move(Entity.ball(), Vec(x, 0.0), record=False, by=2)
    session.set_referee("halt", by=1)
    assert session.undo(by=2)
    assert session.world.ball.pos == start.ball.pos and session.world.referee == "halt"


def test_edits_say_who_made_them(session: Session) -> None:
    n = session.edit_count
    assert session.remove_robot("them", 5, by=4)
    assert session.add_robot("them", by=4) == 5
    assert session.edit_count == n + 2
    assert session.last_edit is not None
    assert (session.last_edit.by, session.last_edit.label) == (4, "added them 5")
    assert session.add_robot("them", by=4) is None and session.edit_count == n + 2


def test_playback_settings_go_through_the_session(fig6: Session) -> None:
    fig6.set_playback(speed=2.0, simulate=True, robot_speed=0.5, loop=False)
    pb = fig6.playback
    assert (pb.speed, pb.simulate, pb.robot_speed, pb.loop) == (2.0, True, 0.5, False)
    for bad in (math.nan, math.inf, 0.0, -1.0, 1e9):
        with pytest.raises(ValueError):
            fig6.set_playback(speed=bad)
    assert fig6.playback.speed == 2.0
    fig6.play()
    assert fig6.playback.playing
    fig6.pause()
    assert not fig6.playback.playing and not fig6.tick(1.0)


def test_a_sliders_many_updates_replay_the_history_once(
    playbook: rules.Playbook, monkeypatch: pytest.MonkeyPatch
) -> None:
    import rolecall.app.board.session as session_module

    s = played(playbook)
    calls: list[str] = []
    real = session_module.replay

    def counting(history: Any, team: Any, planner: Any, keys: Any = ()) -> int:
        calls.append(team)
        return real(history, team, planner, keys)

    monkeypatch.setattr(session_module, "replay", counting)
    for k in range(10):  # a slider dragged: many updates before the next frame
        s.margin = 0.05 * k
    assert calls == []
    assert len(s.history) == 151 and sorted(calls) == ["them", "us"]
    s.step()
    assert sorted(calls) == ["them", "us"], "decided once"


def test_after_a_margin_change_the_next_frame_keeps_holding(fig6: Session) -> None:
    # Robots 4 and 5 dragged past each other: hysteresis holds 4 clearer, 5 defender.
    fig6.step()
    for k in range(1, 9):
        u = k / 10
        fig6.move(Entity.robot("us", 4), Vec(-2.9, 0.6) + (Vec(-3.25, 0.5) - Vec(-2.9, 0.6)) * u)
        fig6.move(Entity.robot("us", 5), Vec(-3.4, 0.4) + (Vec(-2.95, 0.62) - Vec(-3.4, 0.4)) * u)
        if k == 7:
            held = fig6.step().results["us"]
            assert held.held and held.roles[4] == "clearer"
            fig6.margin = 1.0  # the timeline is decided again from the recorded costs
            continue
    after = fig6.step().results["us"]
    assert after.held, "the replay leaves the planner holding the shown pairs, by task key"
    assert (after.roles[4], after.roles[5]) == ("clearer", "defender")
    assert fig6.history[-1].teams["us"].held


class _Silent(Exception):
    """An exception whose text is empty."""


def test_a_planner_failure_without_a_message_is_still_said(
    session: Session, monkeypatch: pytest.MonkeyPatch
) -> None:
    def fail(world: Any, **_: Any) -> Any:
        raise _Silent()

    monkeypatch.setattr(session.planner("them"), "step", fail)
    frame = session.step()
    assert "them" not in frame.results and "us" in frame.results
    assert frame.errors == ("them: _Silent",)
