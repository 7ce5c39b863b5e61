"""``rolecall serve --log``: a recorded match on the board, driven frame by frame.

The log is a synthetic match written by the tests in the official format (:mod:`.synth`:
referee commands on a one-minute cycle, a yellow card, four cameras). The board runs without
its frame worker: each test calls ``app.work()`` for one round, as the worker would.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.bench.playback import match_board
from rolecall.app.board.session import Entity
from rolecall.app.games.match_panel import match_status
from rolecall.app.games.match_source import MatchPlayer, cut_name
from rolecall.app.server import App, serve
from rolecall.rules import Vec
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.records import LogFormatError
from rolecall.rules.sources.synth import Synth, write_log
from rolecall.rules.testing.check import run_scenario

from tests.app.pages import open_page

DURATION = 70.0


@pytest.fixture(scope="module")
def match_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("logs") / "final.log.gz"
    write_log(path, Synth(duration=DURATION, cameras=2, switch_sides_at=60.0))
    return path


def board(match_log: Path, tmp_path: Path, **match: object) -> App:
    app: App = match_board(match_log, tmp_path, **match)
    return app


@pytest.fixture
def app(match_log: Path, tmp_path: Path) -> Iterator[App]:
    a = board(match_log, tmp_path, at=10.0)
    yield a
    a.stop()


def player(app: App) -> MatchPlayer:
    assert isinstance(app.source, MatchPlayer)
    return app.source


def same_robots(a: rules.World, b: rules.World) -> bool:
    pos = {(t, r.id): r.pos for t, team in (("us", a.us), ("them", a.them)) for r in team.robots}
    other = {(t, r.id): r.pos for t, team in (("us", b.us), ("them", b.them)) for r in team.robots}
    return pos.keys() == other.keys() and all(pos[k].dist(other[k]) < 1e-9 for k in pos)


def test_the_board_opens_on_the_match_with_its_commands(app: App, match_log: Path) -> None:
    p = player(app)
    assert p.status == "ready" and p.time == pytest.approx(10.0)
    with MatchLog.open(match_log) as log:
        expected = log.frame_at(10.0).world
        commands = log.commands()
    world = app.session.world
    assert same_robots(world, expected) and len(world.us.robots) == 11
    assert world.referee == "normal_start" and world.us.color == "yellow"
    assert [c.t for c in p.commands] == [c.t for c in commands]
    frame = app.session.last_frame
    assert frame is not None and set(frame.results) == {"us", "them"}  # both analyzers
    assert frame.time == pytest.approx(10.0)
    # the lead-in ran the planners up to the moment: the timeline holds 2 s of match
    times = [rec.time for rec in app.session.history]
    assert times[0] == pytest.approx(8.0) and times[-1] == pytest.approx(10.0)
    assert len(times) == 61
    text = match_status(p)
    assert "0:10.00" in text and "normal_start" in text and "Yellowstone" in text
    options = app.match_panel.command_options()  # type: ignore[attr-defined]
    assert "0:07.00 normal_start" in options and "0:53.00 direct_free_them" in options


def test_next_and_previous_command_jump_and_filter_by_kind(app: App) -> None:
    p = player(app)
    panel = app.match_panel  # type: ignore[attr-defined]
    panel.transport_action("command ▶")
    app.work()
    assert p.time == pytest.approx(25.0) and app.session.world.referee == "stop"
    set_kind(panel, "free kicks")
    panel.transport_action("command ▶")
    app.work()
    assert p.time == pytest.approx(32.0) and app.session.world.referee == "direct_free_us"
    panel.transport_action("command ▶")
    app.work()
    assert p.time == pytest.approx(53.0) and app.session.world.referee == "direct_free_them"
    panel.transport_action("◀ command")
    app.work()
    assert p.time == pytest.approx(32.0)
    assert panel.command.value == "0:32.00 direct_free_us"  # the list shows where we are
    assert all("free" in o for o in panel.command_options()[1:])
    set_kind(panel, "all")
    panel.jump_to("0:28.00 ball_placement_us")
    app.work()
    assert p.time == pytest.approx(28.0) and app.session.world.referee == "ball_placement_us"
    assert app.session.world.placement is not None


def set_kind(panel: object, kind: str) -> None:
    from rolecall.app.panel.widgets import set_value

    set_value(panel.kind, kind)  # type: ignore[attr-defined]


def test_play_runs_the_match_at_speed_and_every_frame_goes_through_the_planners(
    app: App,
) -> None:
    p = player(app)
    p.seek(30.0)
    app.work()
    analysed = p.frames_analysed
    start = len(app.session.history)
    p.play()
    app.work()
    assert p.playing
    for _ in range(15):  # half a second of wall time
        app.work(dt=1 / 30)
    assert p.time == pytest.approx(30.5)
    p.set_speed(4.0)
    for _ in range(15):
        app.work(dt=1 / 30)
    assert p.time == pytest.approx(32.5)
    # 30 frames a second of match time, each analysed once: 75 frames in 2.5 s
    assert len(app.session.history) - start == 75
    assert p.frames_analysed - analysed == 75 - 30  # the others were drawn (and analysed) too
    times = [rec.time for rec in app.session.history][start:]
    assert times == pytest.approx([30.0 + (k + 1) / 30 for k in range(75)])
    assert app.session.world.referee == "direct_free_us"  # 32 s: their free kick... ours
    p.pause()
    app.work(dt=1 / 30)
    assert p.time == pytest.approx(32.5) and not p.running


def test_playing_on_to_the_end_stops_there(match_log: Path, tmp_path: Path) -> None:
    app = board(match_log, tmp_path, at=DURATION - 0.5, rate=10.0)
    try:
        p = player(app)
        p.play()
        for _ in range(40):
            app.work(dt=0.05)
        assert not p.playing and p.time == pytest.approx(p.duration)
        p.play()  # from the start again
        app.work()
        assert p.time == pytest.approx(0.0) and p.playing
    finally:
        app.stop()


def test_a_drag_makes_a_what_if_copy_and_play_returns_to_the_match(
    app: App, match_log: Path
) -> None:
    p = player(app)
    p.play()
    app.work()
    app.work(dt=0.1)
    app.push_drag(Entity.ball(), Vec(-3.0, 1.0), begin=True, by=4)
    app.work(dt=0.1)  # the match moves on a frame, then the drag lands on it
    assert app.session.world.ball.pos == pytest.approx((-3.0, 1.0))
    t = p.time
    for _ in range(5):
        app.work(dt=0.1)
    assert p.what_if and not p.playing and p.time == t  # the match waits
    assert app.session.world.ball.pos == pytest.approx((-3.0, 1.0))
    assert "What-if" in match_status(p)
    assert app.session.last_frame is not None
    assert app.session.last_frame.world.ball.pos == pytest.approx((-3.0, 1.0))  # analysed
    p.play()
    app.work()
    assert not p.what_if and p.playing
    with MatchLog.open(match_log) as log:
        at_t = log.frame_at(t).world
    assert app.session.world.ball.pos.dist(at_t.ball.pos) < 1e-6  # the match, where it was
    app.work(dt=0.1)
    assert p.time == pytest.approx(t + 0.1)
    app.session.undo(by=None)  # the what-if is kept as an undo step
    assert app.session.world.ball.pos == pytest.approx((-3.0, 1.0))


def test_reset_brings_the_match_moment_back(app: App) -> None:
    shown = app.session.world
    app.session.move(Entity.robot("us", 3), Vec(0.0, 0.0), by=2)
    app.work()
    assert player(app).what_if
    app.session.reset_world(by=2)
    assert app.session.world == shown


def test_choosing_the_other_team_turns_the_field(app: App) -> None:
    p = player(app)
    yellow = app.session.world
    p.set_us("Bluebirds")  # a team name, as the log spells it
    app.work()
    blue = app.session.world
    assert p.color == "blue" and blue.us.color == "blue" and blue.them.color == "yellow"
    # blue defends vision's +x in the first half: seen from blue, the world turned half a turn
    assert blue.ball.pos == pytest.approx((-yellow.ball.pos.x, -yellow.ball.pos.y), abs=1e-9)
    y3 = yellow.us.robot(3)
    assert y3 is not None and blue.them.robot(3).pos == pytest.approx((-y3.pos.x, -y3.pos.y))  # type: ignore[union-attr]
    assert "Bluebirds" in match_status(p) and "+x" in match_status(p)
    with pytest.raises(ValueError, match="Tigers"):
        p.set_us("Tigers")
    # the second half: the teams swapped halves, blue now defends -x and is not turned
    p.seek(65.0)
    app.work()
    assert not p.defends_positive() and "−x" in match_status(p)
    assert app.session.world.referee == "prepare_kickoff_us"  # PREPARE_KICKOFF_BLUE


def test_cut_a_moment_and_a_stretch_into_the_test_folder(app: App, tmp_path: Path) -> None:
    panel = app.match_panel  # type: ignore[attr-defined]
    p = player(app)
    p.seek(53.5)
    app.work()
    moment = panel.save_cut(stretch=False)
    assert moment is not None and moment.parent == app.session.places.tests
    assert moment.name == cut_name(p.path, 53.5, None) == "cut_final_0m53s5.yaml"
    scenario = rules.load_scenario(moment)
    assert scenario.world.referee == "direct_free_them"
    written = rules.parse_scenario(rules.dump_scenario(app.session.world)).world
    assert same_robots(scenario.world, written)
    results = run_scenario(scenario, app.session.playbook)
    assert results and all(r.passed for r in results)
    set_length(panel, 2.0)
    stretch = panel.save_cut(stretch=True, name="their_free_kick")
    assert stretch is not None and stretch.name == "their_free_kick.yaml"
    seq = rules.load_scenario(stretch)
    assert len(seq.keyframes) == 9 and seq.duration == pytest.approx(2.0)
    results = run_scenario(seq, app.session.playbook)
    assert len(results) == 9 and all(r.passed for r in results)
    # a second cut of the same moment gets a new name; a name that exists is refused
    again = panel.save_cut(stretch=False)
    assert again is not None and again.name == "cut_final_0m53s5_2.yaml"
    # the last cut stays in the panel, with its check command, until the next
    assert panel.cut_result.content.startswith("**Last: Cut the moment**")
    assert str(again) in panel.cut_result.content and "rolecall check" in panel.cut_result.content
    assert panel.save_cut(stretch=True, name="their_free_kick") is None
    assert panel.cut_result.content.startswith("**Last: Cut not saved**")
    assert sorted(x.name for x in app.session.places.tests.iterdir()) == [
        "cut_final_0m53s5.yaml",
        "cut_final_0m53s5_2.yaml",
        "their_free_kick.yaml",
    ]
    # playing on after a cut reads on from where it was
    p.play()
    app.work()
    app.work(dt=0.5)
    assert p.time == pytest.approx(54.0)


def set_length(panel: object, seconds: float) -> None:
    from rolecall.app.panel.widgets import set_value

    set_value(panel.cut_length, seconds)  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "name", ["../x.yaml", "/tmp/x.yaml", "sub/x", ".hidden", "C:x.yaml", "x.py"]
)
def test_a_cut_name_that_is_not_a_plain_file_name_is_refused(app: App, name: str) -> None:
    panel = app.match_panel  # type: ignore[attr-defined]
    assert panel.save_cut(stretch=False, name=name) is None
    tests = app.session.places.tests
    assert not tests.exists() or list(tests.iterdir()) == []
    assert not (tests.parent / "x.yaml").exists() and not Path("/tmp/x.yaml").exists()


def test_a_cut_without_expect_is_a_plain_scenario(app: App) -> None:
    from rolecall.app.panel.widgets import set_value

    panel = app.match_panel  # type: ignore[attr-defined]
    set_value(panel.cut_expect, False)
    path = panel.save_cut(stretch=False)
    assert path is not None and "expect:" not in path.read_text()


def test_memory_follows_what_is_shown(app: App) -> None:
    """Once the timeline is full, playing on keeps the memory where it was: what is kept is
    the timeline's bounded frames and the frame shown, not what was played."""
    import gc
    import tracemalloc

    p = player(app)
    app.session.history.max_frames = 90  # a shorter timeline fills sooner (the default: 600)
    p.seek(2.0)
    app.work()
    p.set_speed(8.0)
    p.play()

    def play(rounds: int) -> int:
        for _ in range(rounds):
            app.work(dt=0.125)  # a second of match, 30 frames, per round
        gc.collect()
        return tracemalloc.get_traced_memory()[0]

    tracemalloc.start()
    try:
        full = play(4)  # 4 s of match: the timeline is full
        history = app.session.history
        assert len(history) == history.max_frames
        later = play(8)  # 240 frames more: keeping each (~5 kB) would add 1.2 MB
    finally:
        tracemalloc.stop()
    assert p.time == pytest.approx(14.0)
    assert len(history) == history.max_frames
    assert later - full < 500_000, f"{later - full} bytes more after 8 s more of match"


def test_indexing_shows_progress_and_the_board_answers_meanwhile(
    match_log: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The index is built on a thread: the page is served at once, shows how far it got, and
    the board draws frames while the log is read."""
    reached = threading.Event()
    release = threading.Event()
    real_open = MatchLog.open

    def slow_open(path: object, *, progress: object = None, **kw: object) -> MatchLog:
        progress(40, 100)  # type: ignore[operator]
        reached.set()
        assert release.wait(10)
        return real_open(path, progress=progress, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(MatchLog, "open", staticmethod(slow_open))
    app = serve(tests=tmp_path / "t", port=0, block=False, worker=False, log=match_log)
    try:
        p = player(app)
        assert reached.wait(10)
        assert p.status == "indexing" and p.running
        app.work()
        assert "Indexing **final.log.gz**: 40%" in app.match_panel.status.content  # type: ignore[attr-defined]
        assert app.match_panel.progress.value == 40.0  # type: ignore[attr-defined]
        app.push_drag(Entity.ball(), Vec(1.0, 1.0), begin=True)
        assert app.process() is not None  # the board is not frozen
        release.set()
        assert p.wait_ready()
        app.work()
        assert p.status == "ready" and len(app.session.world.us.robots) > 0
        assert not app.match_panel.progress.visible  # type: ignore[attr-defined]
    finally:
        release.set()
        app.stop()


def test_a_file_that_is_no_log_is_refused_before_serving(tmp_path: Path) -> None:
    bad = tmp_path / "notes.log"
    bad.write_text("not a log\n")
    with pytest.raises(LogFormatError, match="not an SSL game log"):
        serve(port=0, block=False, worker=False, log=bad)
    with pytest.raises(LogFormatError, match="cannot open"):
        serve(port=0, block=False, worker=False, log=tmp_path / "missing.log")


def test_an_unknown_team_name_is_said_and_yellow_shown(match_log: Path, tmp_path: Path) -> None:
    app = board(match_log, tmp_path, us="TIGERs")
    try:
        p = player(app)
        assert p.color == "yellow" and p.error is not None
        assert "TIGERs" in p.error and "Bluebirds" in p.error
        assert "TIGERs" in match_status(p)
    finally:
        app.stop()


def test_cut_names_are_plain_file_names() -> None:
    name = cut_name(Path("2024-07-20 final.log.gz"), 751.5, None)
    assert name == "cut_2024_07_20_final_12m31s5.yaml"
    assert cut_name(Path("a.log"), 5.0, 9.25) == "cut_a_0m05s0_to_0m09s2.yaml"
    assert cut_name(Path("....log"), 0.0, None) == "cut_match_0m00s0.yaml"


def test_a_log_that_fails_while_indexing_says_why_on_the_page(
    match_log: Path, tmp_path: Path
) -> None:
    """The synthetic log has no tracker packets: asking for them fails after the page is up."""
    app = serve(
        tests=tmp_path / "t",
        port=0,
        block=False,
        worker=False,
        log=match_log,
        match={"source": "tracker"},
    )
    page = open_page(app)
    try:
        p = player(app)
        assert not p.wait_ready()
        app.work()
        assert p.status == "failed" and not p.running
        status = app.match_panel.status.content  # type: ignore[attr-defined]
        assert "could not be opened" in status and "holds no tracker packets" in status
        assert "holds no tracker packets" in page.note("Log not opened")
        assert app.process(force=True) is not None  # the board still works
    finally:
        page.close()
        app.stop()


def test_serve_log_on_the_command_line_refuses_a_file_that_is_no_log(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from rolecall.app.cli import main

    bad = tmp_path / "notes.log"
    bad.write_text("hello\n")
    assert main(["serve", "--log", str(bad), "--port", "0"]) == 1
    assert "not an SSL game log" in capsys.readouterr().err


def test_the_ball_in_play_is_tracked_in_match_time(app: App) -> None:
    """The log's own times reach the ball-in-play tracker: their free kick starts at 53 s, the
    ball is in play once it has moved 5 cm in the match; a coach's drag is not a kick."""
    p = player(app)
    p.seek(53.0)
    app.work()
    info = app.session.play_tracker.info
    assert info is not None and not info.state.in_play
    assert info.state.rules_for == "direct_free_them" and info.since == pytest.approx(53.0)
    app.push_drag(Entity.ball(), app.session.world.ball.pos + Vec(1.0, 0.0), begin=True)
    app.process()
    info = app.session.play_tracker.info
    assert info is not None and not info.state.in_play  # a what-if drag: not taken
    p.play()
    app.work()
    for _ in range(3):
        app.work(dt=0.1)  # the synthetic ball rolls on at about 0.5 m/s
    info = app.session.play_tracker.info
    assert info is not None and info.state.in_play and "moved" in info.state.reason
    p.seek(53.0)  # a jump starts the tracking afresh, from the lead-in
    app.work()
    info = app.session.play_tracker.info
    assert info is not None and not info.state.in_play and info.since == pytest.approx(53.0)


def test_the_timeline_reads_in_match_time(app: App) -> None:
    p = player(app)
    p.seek(30.0)
    app.work()
    p.play()
    for _ in range(30):  # one second of the match
        app.work(dt=1 / 30)
    p.pause()
    tl = app.panels.timeline
    tl.redraw()
    times = [rec.time for rec in app.session.history]
    assert times[-1] == pytest.approx(31.0)
    assert tl.scores_plot.axes[0].get("label") == "time (s)"
    x = tl.scores_plot.data[0]
    assert list(x) == pytest.approx(times)  # seconds of the match, not frame numbers
    assert tl.roles_plot is not None and tl.roles_plot.data[0][-1] == pytest.approx(31.0)


def test_a_cut_tells_a_check_command_that_runs(
    match_log: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """On the shipped playbook there is no rules file: the notice must not name one."""
    from rolecall.app.cli import main as rolecall

    monkeypatch.chdir(tmp_path)  # Save would write ./playbook.yaml, which does not exist
    app = serve(tests=tmp_path / "t", port=0, block=False, worker=False, log=match_log)
    try:
        assert isinstance(app.source, MatchPlayer) and app.source.wait_ready()
        app.work()
        said: list[str] = []
        monkeypatch.setattr(app.notices, "notify", lambda c, title, body, **k: said.append(body))
        player(app).seek(53.5)
        app.work()
        cut = app.match_panel.save_cut(stretch=False)  # type: ignore[attr-defined]
        assert cut is not None
        (body,) = said
        command = body.split("run: ", 1)[1].rstrip(")").split()
        assert command[:2] == ["rolecall", "check"] and command[-1] == str(cut), body
        assert rolecall(command[1:]) == 0, body
    finally:
        app.stop()
