"""*Save as test* saves what the coach saw: held roles, task keys, points and the rules file.

The board's case from the issue: hysteresis holds an assignment that is not the optimum of the
world on the board. A single-world test would expect the optimum (``rolecall check`` starts
each file with a fresh planner); the saved test must expect the roles shown, and ``rolecall
check`` must pass on it, and fail if it expected the optimum's roles instead.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.board.export import rounded
from rolecall.app.board.session import Entity, Session
from rolecall.app.cli import main as rolecall
from rolecall.app.server import App, serve
from rolecall.rules import Vec, dump_scenario, dump_sequence, load_scenario, parse_scenario
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.testing.check import run_scenario
from rolecall.rules.testing.expectations import expectation

from tests.cases import CLOSE_MARKER, DRAG, FIG6, HELD_STEP, WORLD

STATIC = Path(__file__).resolve().parents[2] / "static" / "scenarios"


def drag_until_held(move, step) -> None:  # type: ignore[no-untyped-def]
    """Drags robots 4 and 5 in small steps, one frame each, until hysteresis holds them."""
    for k in range(1, HELD_STEP + 1):
        u = k / 10
        for rid, (a, b) in DRAG.items():
            move(Entity.robot("us", rid), a + (b - a) * u)
        step()


@pytest.fixture
def held() -> Session:
    """A headless board on Fig. 6 where hysteresis holds robot 4 clearer, robot 5 defender."""
    scenario = load_scenario(FIG6)
    s = Session(scenario.world, playbook=rules.load_playbook(), scenario=scenario)
    s.step()
    drag_until_held(s.move, s.step)
    return s


def shown(s: Session) -> rules.FrameResult:
    assert s.last_frame is not None
    return s.last_frame.results["us"]


def test_the_board_holds_a_non_optimal_assignment(held: Session) -> None:
    r = shown(held)
    assert r.held
    assert (r.roles[4], r.roles[5]) == ("clearer", "defender")
    assert (r.optimal_assignment[4], r.optimal_assignment[5]) == ("defender", "clearer")
    # What the old Save as test wrote: the world alone, whose test expects the optimum.
    alone = rules.Planner(held.playbook).step(rounded(held.last_frame.world))  # type: ignore[union-attr]
    assert (alone.roles[4], alone.roles[5]) == ("defender", "clearer")


def test_the_held_note_names_the_tasks_when_the_roles_are_the_same(held: Session) -> None:
    """Two defenders held on each other's task: the note says which task, not 'defender
    (optimum: defender)'."""
    import dataclasses

    from rolecall.app.board.export import held_summary

    r = shown(held)
    keys = [t.key for t in r.tasks if t.role == r.roles[5]]
    assert len(keys) == 1
    other = dataclasses.replace(next(t for t in r.tasks if t.key == keys[0]), key="x.2")
    swapped = dataclasses.replace(
        r,
        tasks=(*r.tasks, other),
        assignment={**r.assignment, 5: keys[0], 1: "x.2"},
        optimal_assignment={**r.optimal_assignment, 5: "x.2", 1: keys[0]},
    )
    note = held_summary("us", swapped)
    assert note is not None
    assert f"robot 5 {r.roles[5]}, task {keys[0]} (optimum: task x.2)" in note, note
    assert "robot 4 clearer (optimum: defender)" in note


def test_saved_test_expects_the_roles_shown_and_check_passes(
    held: Session, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    exported = held.export_test(tmp_path)
    assert exported.reproduces and exported.passes
    assert exported.keyframes == 2, "the frame that chose the roles, then the one shown"
    exp = exported.expectations["us"]
    assert exp["roles"][4] == "clearer" and exp["roles"][5] == "defender"
    assert exp["roles"][2] == "marker:2" and exp["roles"][3] == "marker:3", "task keys"
    assert exp["held"] is True
    targets = shown(held).targets
    assert exp["points"].keys() == targets.keys()
    for rid, (x, y) in exp["points"].items():
        assert targets[rid].dist(Vec(x, y)) < 0.001
    assert exp["tolerance"] == pytest.approx(0.05)
    assert exported.held == (
        "Ours: hysteresis held robot 4 clearer (optimum: defender), "
        "robot 5 defender (optimum: clearer)",
    )
    path = tmp_path / "held.yaml"
    path.write_text(exported.text, encoding="utf-8")
    scenario = load_scenario(path)
    assert scenario.is_sequence and scenario.rules is None  # the shipped playbook: no rules:
    results = run_scenario(scenario, held.playbook)
    assert [r.passed for r in results] == [True], [str(f) for r in results for f in r.failures]
    assert rolecall(["check", str(path)]) == 0
    assert capsys.readouterr().out.strip().endswith("1 passed, 0 failed")


def test_the_saved_test_fails_if_it_expected_the_optimum(
    held: Session, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = held.export_test(tmp_path).text
    swapped = text.replace("4: clearer, 5: defender", "4: defender, 5: clearer")
    assert swapped != text
    path = tmp_path / "optimum.yaml"
    path.write_text(swapped, encoding="utf-8")
    assert rolecall(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "roles: robot 4 expected defender, got clearer" in out
    assert "0 passed, 1 failed" in out
    # And the held: pin fails on a board that did not hold (the last keyframe alone).
    scenario = load_scenario(path)
    alone = parse_scenario(
        dump_scenario(scenario.keyframes[-1].world, expect={"roles": {4: "clearer"}})
    )
    assert not all(r.passed for r in run_scenario(alone, held.playbook))


def test_the_first_keyframe_is_the_boards_frame_that_chose_the_roles(held: Session) -> None:
    exported = held.export_test()
    scenario = parse_scenario(exported.text)
    first, last = scenario.keyframes
    records = {rec.index: rec for rec in held.history}
    match = re.search(
        r"frame (\d+) on the board: where the roles held later were chosen", exported.text
    )
    assert match is not None
    chosen = records[int(match.group(1))]
    assert not chosen.teams["us"].held
    assert first.world == rounded(chosen.world)
    assert last.world == rounded(held.last_frame.world)  # type: ignore[union-attr]


def test_both_teams_shown_are_both_pinned(held: Session, tmp_path: Path) -> None:
    held.set_view("both")
    held.step()
    exported = held.export_test(tmp_path)
    assert exported.reproduces and exported.passes
    assert set(exported.expectations) == {"us", "them"}
    assert exported.expectations["them"]["team"] == "them"
    theirs = held.last_frame.results["them"]  # type: ignore[union-attr]
    assert exported.expectations["them"]["roles"].keys() == theirs.roles.keys()
    scenario = parse_scenario(exported.text)
    assert [e.team for e in scenario.keyframes[-1].expect] == ["us", "them"]
    assert all(r.passed for r in run_scenario(scenario, held.playbook))


def test_without_the_timeline_the_robots_on_their_tasks_make_the_state(held: Session) -> None:
    # The timeline was cleared (or has forgotten the frames), the planner still holds.
    held.clear_history()
    held.step()
    assert shown(held).held
    exported = held.export_test()
    assert exported.reproduces and exported.passes and exported.keyframes == 2
    first = parse_scenario(exported.text).keyframes[0].world
    for rid, target in shown(held).targets.items():
        robot = first.us.robot(rid)
        assert robot is not None and robot.pos.dist(target) < 0.001
    assert "the robots on the task points they hold" in exported.text


def test_a_board_margin_check_cannot_reproduce_is_said(held: Session) -> None:
    held.margin = 1.5  # the slider, not the rules: check runs the rules' 0.15 m
    for k in range(8, 11):  # the swap now beats the held pairs by more than 0.15 m
        u = k / 10
        for rid, (a, b) in DRAG.items():
            held.move(Entity.robot("us", rid), a + (b - a) * u)
        held.step()
    assert shown(held).held
    held.clear_history()  # and no frame of the timeline would help
    held.step()
    exported = held.export_test()
    assert not exported.reproduces
    assert any("the board's margin is 1.50 m" in n for n in exported.notes)
    assert exported.passes, "the file expects what rolecall check decides"


def test_an_unchanged_board_saves_one_world(tmp_path: Path) -> None:
    scenario = load_scenario(FIG6)
    s = Session(scenario.world, playbook=rules.load_playbook(), scenario=scenario)
    s.step()
    exported = s.export_test(tmp_path)
    assert exported.keyframes == 1 and exported.reproduces and exported.passes
    assert "held" not in exported.expectations["us"]  # held: is for sequences
    assert parse_scenario(exported.text).keyframes == ()


def test_expectation_pins_task_keys_and_points() -> None:
    scenario = load_scenario(FIG6)
    frame = rules.Planner(rules.load_playbook()).step(scenario.world)
    exp = expectation(frame, points=True, held=False)
    assert exp["roles"] == {0: "keeper", 1: "ball_handler", 2: "marker:2", 3: "marker:3",
                            4: "clearer", 5: "defender"}  # fmt: skip
    assert exp["points"].keys() == frame.targets.keys()
    assert exp["held"] is False


# -- the rules file a test names -----------------------------------------------------------------


@pytest.fixture
def app(tmp_path: Path) -> Iterator[App]:
    """A board on Fig. 6 with a copy of the shipped playbook as its rules file."""
    rules_file = tmp_path / "rules" / "playbook.yaml"
    rules_file.parent.mkdir()
    rules_file.write_text(rules.default_playbook_text(), encoding="utf-8")
    a = serve(
        rules=rules_file, scenario=FIG6, tests=tmp_path / "tests", port=0, block=False, worker=False
    )
    a.process()
    yield a
    a.stop()


def drag_on_the_board(app: App) -> None:
    """The coach drags 4 and 5 on the board: one drawn frame per pointer position."""
    drag_until_held(lambda e, p: app.push_drag(e, p), app.process)
    assert app.session.last_frame is not None and app.session.last_frame.results["us"].held


def test_save_as_test_names_the_rules_it_was_made_with(
    app: App, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drag_on_the_board(app)
    path = app.panels.rules.save_test("held")
    assert path == tmp_path / "tests" / "held.yaml"
    scenario = load_scenario(path)
    assert scenario.rules == "../rules/playbook.yaml"
    assert scenario.rules_path is not None
    assert scenario.rules_path.resolve() == (tmp_path / "rules" / "playbook.yaml").resolve()
    capsys.readouterr()
    assert rolecall(["check", str(path)]) == 0  # no --rules: the file names them
    assert capsys.readouterr().out.strip().endswith("1 passed, 0 failed")
    assert app.panels.rules.check_hint(path, names_rules=True) == f"run: rolecall check {path}"


def test_the_named_rules_are_the_ones_checked(app: App, tmp_path: Path) -> None:
    # Rules with a bigger margin hold longer: the test made with them needs them.
    tab, s = app.panels.rules, app.session
    wide = s.rules_text.replace("hysteresis: 0.15", "hysteresis: 0.6")
    assert wide != s.rules_text and tab.save(wide) is None
    drag_until_held(lambda e, p: app.push_drag(e, p), app.process)
    for k in range(8, 10):
        u = k / 10
        for rid, (a, b) in DRAG.items():
            app.push_drag(Entity.robot("us", rid), a + (b - a) * u)
        app.process()
    assert s.last_frame is not None and s.last_frame.results["us"].held
    path = tab.save_test("wide")
    assert path is not None
    assert rolecall(["check", str(path)]) == 0
    # The same file checked with the shipped playbook's 0.15 m would not hold.
    shipped = rules.load_playbook()
    assert not all(r.passed for r in run_scenario(load_scenario(path), shipped))


def test_unsaved_rules_are_not_pretended(app: App, tmp_path: Path) -> None:
    tab, s = app.panels.rules, app.session
    edited = s.rules_text.replace("hysteresis: 0.15", "hysteresis: 0.16")
    assert tab.apply(edited) is None and not s.rules.saved
    app.process()
    exported = s.export_test()
    assert exported.rules is None
    assert "rules:" not in exported.text.split("frames:")[0]
    assert any("not saved in any file" in n for n in exported.notes)
    path = tab.save_test("unsaved")
    assert path is not None and "rules:" not in path.read_text(encoding="utf-8").split("\n")[0]
    assert tab.check_hint(path).startswith("the rules that run are not saved: save them first")


def test_the_shipped_playbook_names_no_rules(tmp_path: Path) -> None:
    a = serve(scenario=FIG6, tests=tmp_path / "t", port=0, block=False, worker=False)
    try:
        a.process()
        path = a.panels.rules.save_test()
        assert path is not None and load_scenario(path).rules is None
    finally:
        a.stop()


# -- the sequence writer -------------------------------------------------------------------------


def test_dump_sequence_writes_every_keyframe_whole() -> None:
    sc = load_scenario(FIG6)
    w0, w1, w2 = (kf.world for kf in sc.keyframes[:3])
    r = w1.us.all_robots
    w1 = replace(
        w1,
        us=replace(
            w1.us, all_robots=(*r[:2], replace(r[2], vel=Vec(1, 0), available=False), *r[3:])
        ),
    )
    w2 = replace(w2, us=replace(w2.us, all_robots=w2.us.all_robots[:-1]), placement=Vec(1, 1))
    w3 = replace(
        sc.keyframes[3].world, us=replace(sc.keyframes[3].world.us, all_robots=w2.us.all_robots)
    )
    text = dump_sequence(
        [(0.0, w0, "start"), (1.5, w1, None), (3.0, w2, 'a "quoted" note'), (4.0, w3, None)],
        expect={3: [{"roles": {1: "marker:1"}, "held": True}, {"team": "them", "switched": False}]},
        name="t",
        rules="../r.yaml",
    )
    back = parse_scenario(text)
    assert [kf.world for kf in back.keyframes] == [w0, w1, w2, w3]  # nothing inherited
    assert [kf.t for kf in back.keyframes] == [0.0, 1.5, 3.0, 4.0]
    assert back.rules == "../r.yaml" and back.name == "t"
    us, them = back.keyframes[3].expect
    assert us.roles == {1: "marker:1"} and us.held is True
    assert them.team == "them" and them.switched is False


@pytest.mark.parametrize(
    "frames, message",
    [([], "at least one keyframe"), ("times", "increase"), ("fields", "one field")],
)
def test_dump_sequence_refuses_what_a_sequence_cannot_hold(frames, message) -> None:  # type: ignore[no-untyped-def]
    w = load_scenario(FIG6).world
    if frames == "times":
        frames = [(1.0, w, None), (1.0, w, None)]
    elif frames == "fields":
        frames = [(0.0, w, None), (1.0, replace(w, field=rules.FIELD_PRESETS["division_a"]), None)]
    with pytest.raises(ValueError, match=message):
        dump_sequence(frames)


# -- the ball in play ------------------------------------------------------------------------------


def test_play_statements_keep_the_boards_set_piece() -> None:
    from rolecall.app.board.export import play_statements

    w = load_scenario(FIG6).world  # their free kick
    moved = replace(w, ball=replace(w.ball, pos=w.ball.pos + Vec(0.2, 0.0)))
    # check alone would put the ball in play once it moved 5 cm; the board had not.
    assert play_statements([("", w, None), ("", moved, None)]) == {1: False}
    assert play_statements([("", w, None), ("", w, None)]) == {}
    kickoff = replace(w, referee="prepare_kickoff_us")
    start = replace(w, referee="normal_start")
    # After a kick-off command check keeps its positions at the normal start; so did the
    # board here (its tracked state), and nothing needs stating ...
    held_kickoff = PlayState("normal_start", "prepare_kickoff_us", True)
    assert play_statements([("", kickoff, None), ("", start, held_kickoff)]) == {}
    # ... but a board that saw the normal start alone had the ball in play.
    assert play_statements([("", kickoff, None), ("", start, None)]) == {1: True}


def test_a_free_kick_the_coach_declared_taken_is_saved_in_play(held: Session) -> None:
    held.declare_ball_in_play(True)
    held.step()
    assert shown(held).play is not None and shown(held).play.in_play
    exported = held.export_test()
    assert exported.reproduces and exported.passes
    assert "ball_in_play: true" in exported.text
    stated = exported.text.replace("ball_in_play: true", "ball_in_play: false")
    assert not all(r.passed for r in run_scenario(parse_scenario(stated), held.playbook))


def test_a_ball_dragged_during_the_free_kick_is_saved_as_the_board_saw_it(held: Session) -> None:
    held.move(Entity.ball(), held.world.ball.pos + Vec(0.0, -0.1))
    held.step()
    assert shown(held).held
    exported = held.export_test()
    assert exported.reproduces and exported.passes and exported.keyframes == 2
    # check alone would call the free kick taken (the ball moved 10 cm): the file says not.
    assert "    ball_in_play: false\n" in exported.text
    unstated = parse_scenario(exported.text.replace("    ball_in_play: false\n", ""))
    failures = [str(f) for r in run_scenario(unstated, held.playbook) for f in r.failures]
    assert any("situation: expected defend_free_kick, got defend_own_half" in f for f in failures)


def test_a_frame_whose_rules_break_an_ssl_rule_is_saved_legal_false(tmp_path: Path) -> None:
    playbook = rules.parse_playbook(CLOSE_MARKER, filename="close.yaml")
    s = Session(parse_scenario(WORLD).world, playbook=playbook)
    s.step()
    assert not shown(s).legal
    exported = s.export_test(tmp_path)
    assert exported.expectations["us"]["legal"] is False
    assert exported.passes, "check fails an illegal frame unless the test says legal: false"
    legal = rules.Planner(rules.load_playbook()).step(parse_scenario(WORLD).world)
    assert "legal" not in expectation(legal)
