"""The Rules tab: the lint after Apply, uploads of snapshots and scenarios, the scenario's own
rules at start, scores in the rules' cost unit.

Boards of their own, without the frame worker (frames are drawn with ``app.process()``); the
lint runs on its own thread, and the tests wait for its result (``linter.wait()``).
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import pytest
import rolecall.rules as rules
from rolecall.app.board.lint_runner import (
    LintResult,
    LintRunner,
    ProcessLint,
    finding_data,
    finding_of,
    serve_lint,
)
from rolecall.app.board.session import Entity
from rolecall.app.panel.readout import finding_line, lint_markdown
from rolecall.app.panel.rules_tab import looks_like_scenario
from rolecall.app.server import App, build_session, serve
from rolecall.rules import RuleError
from rolecall.rules.testing.lint import Finding, lint_playbook

from tests.app.pages import open_page
from tests.support import wait_until

STATIC = Path(__file__).resolve().parents[3] / "static" / "scenarios"
SHIPPED = rules.default_playbook_text()
# A string where a number belongs that only shows when it runs (a literal '0.15' is refused at
# load: tests/rules/expr/test_findings_types.py).
BAD = (
    "      - role: defender\n        at: toward(ball.pos, our_goal, side(field.center + (0, 1)))\n"
)


def with_string_argument() -> tuple[str, int, int]:
    """The shipped playbook with a string where a number belongs; its line and column."""
    start = SHIPPED.index("  - name: attack\n")
    end = SHIPPED.index("\n", SHIPPED.index("    tasks:", start)) + 1
    text = SHIPPED[:end] + BAD + SHIPPED[end:]
    i = text.index("side(field.center")
    return text, text.count("\n", 0, i) + 1, i - text.rfind("\n", 0, i)


# -- the lint on Apply -------------------------------------------------------------------------


LINT_S = 180.0
"""How long a test waits for a lint: the helper process starts once, and the machine may be
busy (the lint takes 0.2 to 3 s)."""


def linted(tab: Any, before: int) -> None:
    """Waits until the lint of rules submitted after generation ``before`` was shown."""
    wait_until(lambda: tab.linter.generation > before, "the lint to be asked for")
    assert tab.linter.wait(LINT_S), "the lint to finish"


def test_the_rules_at_start_are_linted(app: App) -> None:
    tab = app.panels.rules
    assert tab.linter.wait(LINT_S)
    assert tab.lint_view.content.startswith("<small>Lint: clean")


def test_apply_lists_the_lint_findings_and_a_clean_apply_clears_them(app: App) -> None:
    tab = app.panels.rules
    assert tab.linter.wait(LINT_S)
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    text, line, col = with_string_argument()
    page.set("Playbook", text)
    wait_until(lambda: tab.editor.value == text, "the edited text")
    before = tab.linter.generation
    page.click("Rules", "apply")
    page.note("Rules applied")  # the rules load: the mistake shows only when they run
    linted(tab, before)
    body = page.note("Lint: 1 error, 0 notes")
    assert f"playbook.yaml:{line}:{col}: toward(): expected a number for 'd'" in body
    shown = tab.lint_view.content
    assert "**Lint: 1 error, 0 notes**" in shown
    assert f"playbook.yaml:{line}:{col}: toward(): expected a number" in shown
    assert "situation 'attack', task 1 (defender)" in shown
    assert app.notices.errors_shown("lint") == 1
    removed = page.removed_notes
    page.set("Playbook", SHIPPED)
    wait_until(lambda: tab.editor.value == SHIPPED, "the fixed text")
    before = tab.linter.generation
    page.click("Rules", "apply")
    linted(tab, before)
    assert "Lint: clean" in tab.lint_view.content
    wait_until(lambda: page.removed_notes > removed, "the stale lint notice to go")
    assert app.notices.errors_shown("lint") == 0
    page.close()


def test_a_broken_apply_keeps_the_running_rules_findings(app: App) -> None:
    tab = app.panels.rules
    text, line, _ = with_string_argument()
    assert tab.apply(text) is None and tab.linter.wait(LINT_S)
    assert tab.apply("roles: [") is not None  # not applied: the lint is about the running rules
    assert tab.linter.wait(LINT_S)
    assert f"playbook.yaml:{line}:" in tab.lint_view.content


def test_a_drag_never_waits_for_the_lint(app: App) -> None:
    tab = app.panels.rules
    assert tab.linter.wait(LINT_S)
    started, release = threading.Event(), threading.Event()

    def slow_lint(playbook: rules.Playbook) -> list[Finding]:
        started.set()
        release.wait(10)
        return []

    tab.linter = LintRunner(tab._lint_done, lint=slow_lint)
    assert tab.apply(SHIPPED.replace("hysteresis: 0.15", "hysteresis: 0.2")) is None
    assert started.wait(10), "the lint runs"
    # The lint is still running: frames are drawn all the same.
    app.push_drag(Entity.ball(), rules.Vec(1.0, 0.5))
    frame = app.process()
    assert frame is not None and frame.world.ball.pos == rules.Vec(1.0, 0.5)
    assert "Lint: running" in tab.lint_view.content
    release.set()
    assert tab.linter.wait(LINT_S)
    assert "Lint: clean" in tab.lint_view.content


def test_only_the_newest_rules_findings_are_shown() -> None:
    gate = threading.Event()
    linted: list[str] = []
    delivered: list[LintResult] = []

    def lint(playbook: rules.Playbook) -> list[Finding]:
        linted.append(playbook.filename)
        gate.wait(10)
        return [Finding(None, f"about {playbook.filename}")]

    runner = LintRunner(delivered.append, lint=lint)
    a, b, c = (rules.parse_playbook(SHIPPED, filename=n) for n in ("a", "b", "c"))
    runner.submit(a)
    wait_until(lambda: linted == ["a"], "the first lint to start")
    runner.submit(b)
    runner.submit(c)  # b is replaced before it runs; a finishes after both arrived
    gate.set()
    assert runner.wait()
    assert linted == ["a", "c"]
    assert [r.playbook.filename for r in delivered] == ["c"]


def test_a_closed_runner_delivers_nothing() -> None:
    delivered: list[LintResult] = []
    runner = LintRunner(delivered.append, lint=lambda p: [])
    runner.close()
    runner.submit(rules.load_playbook())
    assert not runner.wait(timeout=0.3)
    assert delivered == []


def test_the_helper_process_finds_what_the_lint_finds() -> None:
    text, line, col = with_string_argument()
    here = lint_playbook(rules.parse_playbook(text, filename="/a/coach.yaml"))
    helper = ProcessLint()
    try:
        got = helper(rules.parse_playbook(text, filename="/a/coach.yaml"))
        assert got == here and got[0].location == rules.Location("/a/coach.yaml", line, col)
        assert helper.broken is None and helper.runs == 1
        # The same text from another file: answered at once, located in that file.
        again = helper(rules.parse_playbook(text, filename="/b/other.yaml"))
        assert helper.runs == 1
        assert again[0].location == rules.Location("/b/other.yaml", line, col)
        assert [f.message for f in again] == [f.message for f in here]
    finally:
        helper.end()


def test_a_helper_that_cannot_start_leaves_the_lint_on_a_thread(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    helper = ProcessLint()

    def no_python() -> Any:
        raise OSError("no python here")

    monkeypatch.setattr(helper, "_helper", no_python)
    text, _, _ = with_string_argument()
    pb = rules.parse_playbook(text, filename="coach.yaml")
    assert helper(pb) == lint_playbook(pb)
    assert helper.broken == "OSError: no python here"
    assert "the lint helper process failed (OSError: no python here)" in capsys.readouterr().err


def test_the_helper_answers_a_broken_request_without_dying() -> None:
    import io

    out = io.StringIO()
    good = json.dumps({"text": SHIPPED, "filename": "p.yaml"})
    serve_lint(io.StringIO('{"text": "roles: [", "filename": "x.yaml"}\n' + good + "\n"), out)
    first, second = (json.loads(line) for line in out.getvalue().splitlines())
    assert first["error"].startswith("RuleError: x.yaml:1:")
    assert second == {"findings": []}
    f = Finding(rules.Location("a.yaml", 2, 3), "m", "note", "ctx", "world", 4)
    assert finding_of(json.loads(json.dumps(finding_data(f)))) == f


def test_the_helper_ends_quietly_when_the_board_goes_mid_lint() -> None:
    import subprocess
    import sys

    helper = subprocess.Popen(
        [sys.executable, "-m", "rolecall.app.board.lint_runner"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert helper.stdin is not None and helper.stdout is not None and helper.stderr is not None
    helper.stdin.write(json.dumps({"text": SHIPPED, "filename": "p.yaml"}) + "\n")
    helper.stdin.flush()
    helper.stdout.close()  # the board is gone before the answer
    helper.stdin.close()
    assert helper.wait(LINT_S) == 0
    assert helper.stderr.read() == ""


def test_the_lint_benchmark_measures_the_three_ways() -> None:
    from rolecall.app.bench.lint import measure, report

    times = measure(frames=2, rounds=1)
    assert {k: len(v) for k, v in times.items()} == {
        "no lint": 2,
        "lint on a thread": 2,
        "lint in the helper process": 2,
    }
    table = report(times)
    assert table.count("\n") == 4 and "| no lint |" in table and "1.00x |" in table


def test_lint_markdown_escapes_and_limits() -> None:
    loc = rules.Location("/x/coach.yaml", 3, 7)
    findings = [Finding(loc, "bad `x` *here*", context="situation 'a', when")] * 14
    text = lint_markdown(findings)
    assert text.startswith("**Lint: 14 errors, 0 notes**")
    assert "coach.yaml:3:7: bad \\`x\\` \\*here\\*" in text
    assert text.count("\n- ") == 13 and "… and 2 more" in text
    assert finding_line(findings[0]) == "coach.yaml:3:7: bad `x` *here* (in situation 'a', when)"
    assert lint_markdown(None) == "<small>Lint: running…</small>"
    # every markdown special character stays literal: no link, table, heading, tag or emphasis
    odd = lint_markdown([Finding(loc, r"[a](b) | #h <b> _u_ \ ok")])
    assert r"coach.yaml:3:7: \[a\](b) \| \#h \<b\> \_u\_ \\ ok" in odd


# -- uploads: scenarios and Sumatra snapshots ----------------------------------------------------


def snapshot(**extra: object) -> str:
    """A small Sumatra snapshot (hand-made: the TIGERs files stay out of the repository)."""
    bots = [
        {"id": {"number": 0, "color": "YELLOW"}, "obj": {"pos": [-5900.0, 0.0, 0.0]}},
        {"id": {"number": 1, "color": "YELLOW"}, "obj": {"pos": [-2000.0, 1000.0, 0.0]}},
        {"id": {"number": 2, "color": "YELLOW"}, "obj": {"pos": [-1500.0, -800.0, 0.0]}},
        {"id": {"number": 0, "color": "BLUE"}, "obj": {"pos": [5900.0, 0.0, 3.1]}},
        {"id": {"number": 4, "color": "BLUE"}, "obj": {"pos": [-1000.0, 500.0, 0.0]}},
    ]
    return json.dumps({"ball": {"pos": [-500.0, 200.0, 0.0]}, "bots": bots, **extra})


def test_a_sumatra_snapshot_uploads_as_a_scenario(app: App) -> None:
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    page.upload("Upload scenario", "corner.json", snapshot(command="DIRECT_FREE_BLUE").encode())
    body = page.note("Scenario loaded")
    assert "corner.json (a Sumatra snapshot on division_a, us yellow" in body
    w = app.session.world
    assert w.field.name == "division_a" and w.referee == "direct_free_them"
    assert w.us.robot(1) is not None and w.us.robot(1).pos == rules.Vec(-2.0, 1.0)  # type: ignore[union-attr]
    assert w.them.robot(4) is not None
    frame = app.process()
    assert frame is not None and frame.results["us"].situation is not None
    page.close()


def test_a_snapshot_or_scenario_given_to_upload_rules_loads_as_a_scenario(app: App) -> None:
    tab = app.panels.rules
    before = tab.editor.value
    assert tab.upload("s.json", snapshot().encode()) is None
    assert app.session.world.field.name == "division_a"
    scenario = (STATIC / "fig3_free_kick.yaml").read_text(encoding="utf-8")
    assert tab.upload("fig3.yaml", scenario.encode()) is None
    assert app.session.scenario is not None and app.session.scenario.path == "fig3.yaml"
    assert tab.editor.value == before, "the editor keeps the coach's rules"
    assert app.session.rules_text == before


def test_a_broken_snapshot_is_refused_with_its_reason(app: App) -> None:
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    world = app.session.world
    bad = snapshot().replace("-2000.0, 1000.0", "-9000.0, 1000.0")
    page.upload("Upload scenario", "far.json", bad.encode())
    assert "bots[1] (yellow 1)" in page.note("Snapshot not loaded")
    assert app.session.world == world
    page.close()


@pytest.mark.parametrize(
    ("text", "scenario"),
    [
        (SHIPPED, False),
        ("roles: [", False),
        ("referee: stop\nus: {robots: {1: [0, 0]}}\n", True),
        ("referee: stopp\nus: {robots: {1: [0, 0]}}\n", True),  # broken, but a scenario
        (snapshot(), True),
    ],
)
def test_uploads_tell_scenarios_from_rules(text: str, scenario: bool) -> None:
    assert looks_like_scenario(text) is scenario


def test_a_scenario_upload_that_names_rules_says_the_board_keeps_its_own(app: App) -> None:
    page = open_page(app)
    wait_until(lambda: len(app.presence.pages) == 1, "the page")
    text = (STATIC / "counter_press_moving.yaml").read_bytes()
    page.upload("Upload scenario", "counter.yaml", text)
    body = page.note("Scenario loaded")
    assert "it names the rules counter_press_rules.yaml: the board keeps running" in body
    assert app.session.playbook.cost_unit == "m"
    page.close()


# -- serve --scenario: the scenario's own rules -----------------------------------------------


def test_serve_scenario_runs_the_rules_it_names(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = STATIC / "counter_press_moving.yaml"
    s = build_session(scenario=scenario, tests=tmp_path)
    assert s.playbook.cost_unit == "s", "counter_press_rules.yaml: cost: time"
    assert s.rules_path == (STATIC / "counter_press_rules.yaml").absolute()
    assert s.rules.origin == f"named by {scenario}'s rules: key"
    a = serve(scenario=scenario, tests=tmp_path, port=0, block=False, worker=False)
    try:
        out = capsys.readouterr().out
        assert f"rules: {s.rules_path} (named by {scenario}'s rules: key; Save writes it)" in out
    finally:
        a.stop()


def test_rules_override_the_scenarios(tmp_path: Path) -> None:
    rules_file = tmp_path / "mine.yaml"
    rules_file.write_text(SHIPPED, encoding="utf-8")
    s = build_session(rules=rules_file, scenario=STATIC / "counter_press_moving.yaml")
    assert s.rules_path == rules_file.absolute() and s.playbook.cost_unit == "m"
    assert s.rules.origin == "--rules"


def test_a_scenario_naming_a_missing_rules_file_is_refused_at_its_key(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text("rules: ../nowhere.yaml\nreferee: stop\n", encoding="utf-8")
    with pytest.raises(RuleError) as info:
        build_session(scenario=scenario)
    assert str(info.value).startswith(f"{scenario}:1:8: rules: '../nowhere.yaml' names ")


def test_the_start_line_names_the_shipped_playbook(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    a = serve(port=0, block=False, worker=False)
    try:
        out = capsys.readouterr().out
        assert f"rules: the shipped playbook (Save writes {tmp_path / 'playbook.yaml'})" in out
    finally:
        a.stop()


# -- scores in the rules' cost unit ----------------------------------------------------------


def test_the_timeline_labels_scores_in_the_rules_unit(app: App) -> None:
    tl = app.panels.timeline
    for _ in range(3):
        app.process(force=True)
    tl.redraw()
    assert tl.scores_plot.title == "Bottleneck (m)"
    assert " m (optimum " in tl.text.content and "margin 0.15 m" in tl.text.content
    timed = (STATIC / "counter_press_rules.yaml").read_text(encoding="utf-8")
    assert app.panels.rules.apply(timed) is None
    for _ in range(3):
        frame = app.process(force=True)
    assert frame is not None and frame.results["us"].cost_unit == "s"
    tl.redraw()
    assert tl.scores_plot.title == "Bottleneck (s)"
    text = tl.text.content
    assert f"bottleneck {frame.results['us'].bottleneck:.2f} s" in text
    assert "margin 0.10 s" in text
    assert "earlier frames scored in another unit not plotted" in text
    x = tl.scores_plot.data[0]
    assert len(x) == 3, "only the frames scored in seconds are plotted"
