"""The command line as coaches and CI use it: check, analyze."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from rolecall.rules import load_scenario

from tests.conftest import ROOT, SCENARIOS
from tests.support import rolecall


def test_check_passes_on_the_shipped_scenarios() -> None:
    r = rolecall("check", str(SCENARIOS))
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.strip().splitlines()
    n = 6 + 2 + 6 + 1  # six moments, Fig. 3 from both sides, six keyframes, the counter-press
    assert lines[-1] == f"{n} passed, 0 failed"
    assert "Traceback" not in r.stderr


def test_check_reports_each_failure_with_file_and_line(tmp_path: Path) -> None:
    text = (SCENARIOS / "fig6_moment_1.yaml").read_text()
    bad = text.replace("situation: defend_free_kick", "situation: stop").replace(
        "2: marker, 3: marker", "2: marker, 3: clearer"
    )
    (tmp_path / "bad.yaml").write_text(bad)
    (tmp_path / "good.yaml").write_text(text)
    (tmp_path / "broken.yaml").write_text("referee: stopp\nexpect: {situation: stop}\n")
    (tmp_path / "notes.yaml").write_text("ball: [0, 0]\n")  # no expect: not a test
    r = rolecall("check", str(tmp_path))
    assert r.returncode == 1
    out = r.stdout.strip().splitlines()
    assert out[-1] == "1 passed, 2 failed"
    lines = bad.splitlines()
    sit = next(i + 1 for i, s in enumerate(lines) if s.strip().startswith("situation:"))
    col = lines[sit - 1].index("situation:") + 1
    assert any(
        o.startswith(
            f"{tmp_path / 'bad.yaml'}:{sit}:{col}: situation: expected stop, got defend_free_kick"
        )
        for o in out
    ), out
    assert any("robot 3 expected clearer, got marker" in o for o in out)
    assert any(
        o.startswith(f"{tmp_path / 'broken.yaml'}:1:10: broken scenario")
        and "did you mean 'stop'" in o
        for o in out
    ), out
    assert len(out) == 4


def test_check_with_broken_rules_fails_with_the_location(tmp_path: Path) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text(
        "roles: {a: {color: '#000000'}}\nidle: a\n"
        "situations:\n  - name: x\n    when: bal.pos.x > 0\n"
    )
    r = rolecall("check", "--rules", str(rules), str(SCENARIOS / "fig6_moment_1.yaml"))
    assert r.returncode == 1
    assert f"{rules}:5:11: unknown name 'bal'" in r.stdout
    assert r.stdout.strip().splitlines()[-1] == "0 passed, 1 failed"
    assert "Traceback" not in r.stderr


def test_check_with_no_expectations_is_not_a_pass(tmp_path: Path) -> None:
    (tmp_path / "w.yaml").write_text("ball: [0, 0]\n")
    r = rolecall("check", str(tmp_path))
    assert r.returncode == 1
    assert r.stdout.strip().splitlines()[-1] == "0 passed, 0 failed"


def test_analyze_json_for_one_world() -> None:
    r = rolecall("analyze", str(SCENARIOS / "fig3_free_kick.yaml"), "--json")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["situation"] == "attack_free_kick"
    assert {t["role"] for t in rec["tasks"]} == {
        "ball_handler",
        "supporter",
        "attacker",
        "distractor",
        "defender",
    }
    assert set(rec["assignment"].values()) == {t["key"] for t in rec["tasks"]}
    assert rec["bottleneck"] <= rec["total"]
    them = json.loads(
        rolecall(
            "analyze", "--team", "them", str(SCENARIOS / "fig3_free_kick.yaml"), "--json"
        ).stdout
    )
    assert them["situation"] == "defend_free_kick"


def test_analyze_json_for_a_sequence_has_a_record_per_keyframe() -> None:
    r = rolecall("analyze", str(SCENARIOS / "fig6_sequence.yaml"), "--json")
    assert r.returncode == 0, r.stderr
    records = json.loads(r.stdout)
    assert [rec["t"] for rec in records] == [0.0, 1.5, 3.0, 4.5, 6.0, 7.5]
    assert all(rec["hysteresis"] in ("switched", "held", "steady") for rec in records)
    assert all(rec["optimal_bottleneck"] <= rec["bottleneck"] + 1e-12 for rec in records)
    assert records[0]["situation"] == "defend_free_kick" and records[-1]["situation"] == "attack"


def test_analyze_broken_scenario_is_a_message_not_a_traceback(tmp_path: Path) -> None:
    (tmp_path / "s.yaml").write_text("ball: [0, .nan]\n")
    r = rolecall("analyze", str(tmp_path / "s.yaml"), "--json")
    assert r.returncode == 1
    assert "s.yaml:1:11: ball y must be a finite number" in r.stderr
    assert "Traceback" not in r.stderr


def test_check_agrees_with_the_apps_playback_on_the_shipped_sequence() -> None:
    # The app plays sequences back at 30 frames a second, interpolating between keyframes;
    # hysteresis and decisions then see every world in between. The shipped play must pass
    # both ways, or the board would show other roles than the test pins.
    for step in ("0.1", str(1 / 30), str(1 / 60)):
        r = rolecall("check", "--step", step, str(SCENARIOS / "fig6_sequence.yaml"))
        assert r.returncode == 0, f"--step {step}:\n{r.stdout}{r.stderr}"


def test_the_sequence_is_the_six_moments() -> None:
    seq = load_scenario(SCENARIOS / "fig6_sequence.yaml")
    moments = [load_scenario(SCENARIOS / f"fig6_moment_{i}.yaml") for i in range(1, 7)]
    assert [k.world for k in seq.keyframes] == [m.world for m in moments]
    assert [k.expect[0].situation for k in seq.keyframes] == [
        m.expectations[0].situation for m in moments
    ]
    assert [k.expect[0].tasks for k in seq.keyframes] == [m.expectations[0].tasks for m in moments]


def test_serve_with_broken_rules_says_where_and_exits(tmp_path: Path) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text("roles: {a: {color: '#000000'}}\nidle: b\nsituations: []\n")
    r = rolecall("serve", "--rules", str(rules), "--port", "0")
    assert r.returncode == 1
    assert f"{rules}:2:7: unknown role 'b'" in r.stderr
    assert "Traceback" not in r.stderr


# --- the rule-writing loop: located run-time errors, failing analyze, rules named by scenarios

CORNER_RULES = """\
roles:
  keeper: {color: '#7f7f7f'}
  defender: {color: '#1f77b4'}
  marker: {color: '#9467bd'}
  idle: {color: '#bcbd22'}
idle: idle
keeper: {role: keeper, at: field.our_goal}
define:
  our_goal: field.our_goal
  gap: "'0.15'"
situations:
  - name: corner
    when: referee == 'direct_free_them'
    tasks:
      - role: defender
        at: toward(ball.pos, our_goal, gap)
      - role: marker
        for_each: them.field_players
        at: toward(it.pos, our_goal, 0.4)
  - name: open
    tasks:
      - role: defender
        at: defense_edge(ball.pos)
"""

CORNER_WORLD = """\
referee: direct_free_them
us: {keeper: 0, robots: {0: [-4.3, 0], 1: [-3, 1], 2: [-2, -1]}}
them: {robots: {1: [-1, 1]}}
ball: [-2, 2]
"""


def where(text: str, needle: str) -> str:
    """``line:column`` of the first ``needle`` in ``text``."""
    i = text.index(needle)
    return f"{text.count(chr(10), 0, i) + 1}:{i - text.rfind(chr(10), 0, i)}"


def test_check_prints_run_time_rule_errors_with_line_and_column(tmp_path: Path) -> None:
    rules = tmp_path / "corner.yaml"
    rules.write_text(CORNER_RULES)
    (tmp_path / "s.yaml").write_text(CORNER_WORLD + "expect: {situation: corner}\n")
    r = rolecall("check", "--rules", str(rules), str(tmp_path / "s.yaml"))
    assert r.returncode == 1
    at = where(CORNER_RULES, "gap)")
    assert f"{rules}:{at}: rule error: toward(): expected a number for 'd'" in r.stdout, r.stdout
    assert "situation 'corner', task 1 (defender)" in r.stdout


def test_analyze_fails_on_rule_errors_and_lists_the_failing_task(tmp_path: Path) -> None:
    rules = tmp_path / "corner.yaml"
    rules.write_text(CORNER_RULES)
    (tmp_path / "s.yaml").write_text(CORNER_WORLD)
    at = where(CORNER_RULES, "gap)")
    r = rolecall("analyze", "--rules", str(rules), str(tmp_path / "s.yaml"))
    assert r.returncode == 1
    assert (
        f"  failed: situation 'corner', task 1 (defender): {rules}:{at}: toward(): expected a "
        "number for 'd'"
    ) in r.stdout, r.stdout
    assert "rule errors in 1 of 1 frame" in r.stderr
    r = rolecall("analyze", "--rules", str(rules), str(tmp_path / "s.yaml"), "--json")
    assert r.returncode == 1
    rec = json.loads(r.stdout)
    assert rec["failed"] == [
        {
            "situation": "corner",
            "task": 1,
            "role": "defender",
            "item": None,
            "error": f"{rules}:{at}: toward(): expected a number for 'd', got string '0.15'",
        }
    ]
    assert [t["key"] for t in rec["tasks"]] == ["marker:1"], "the marker still runs"


def test_analyze_json_gives_the_optimum_when_hysteresis_holds_another() -> None:
    # The playbook before the rulebook holds its roles in frame 2 of the Fig. 6 play as it was
    # then (tests/data keeps both: the shipped ones no longer hold there).
    old = str(ROOT / "tests" / "data" / "old_playbook.yaml")
    play = ROOT / "tests" / "data" / "fig6_sequence_old.yaml"
    r = rolecall("analyze", "--rules", old, str(play), "--json")
    assert r.returncode == 0, r.stderr
    seq = load_scenario(play)
    held = [(i, rec) for i, rec in enumerate(json.loads(r.stdout)) if rec["hysteresis"] == "held"]
    assert held, "the Fig. 6 play holds its roles at least once"
    for i, rec in held:
        assert rec["optimal_assignment"] != rec["assignment"]
        assert set(rec["optimal_assignment"].values()) == set(rec["assignment"].values())
        world = seq.keyframes[i].world
        points = {t["key"]: t["point"] for t in rec["tasks"]}
        trips = []
        for rid, key in rec["optimal_assignment"].items():
            p = world.us.robot(int(rid)).pos  # type: ignore[union-attr]
            trips.append(((p.x - points[key][0]) ** 2 + (p.y - points[key][1]) ** 2) ** 0.5)
        # The optimum listed is the one scored: its longest trip and total are the optimal ones.
        assert abs(max(trips) - rec["optimal_bottleneck"]) < 1e-3
        assert abs(sum(trips) - rec["optimal_total"]) < 1e-3
        assert rec["optimal_total"] < rec["total"]
    steady = json.loads(
        rolecall("analyze", str(SCENARIOS / "fig3_free_kick.yaml"), "--json").stdout
    )
    assert steady["optimal_assignment"] == steady["assignment"]


def test_a_playbook_given_as_a_scenario_says_so_and_shows_rules(tmp_path: Path) -> None:
    rules = tmp_path / "corner.yaml"
    rules.write_text(CORNER_RULES)
    for args in (("check",), ("analyze",)):
        r = rolecall(*args, str(rules))
        assert r.returncode == 1
        out = r.stdout + r.stderr
        assert f"{rules}:1:1: " in out
        assert "looks like a rules file" in out and "unknown key" not in out
        assert f"--rules {rules}" in out


def test_a_scenario_given_as_rules_says_so(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(CORNER_WORLD)
    for args in (("check", "--rules", str(scenario), str(SCENARIOS)), ("lint", "--rules")):
        r = rolecall(*args, *(() if args[0] == "check" else (str(scenario),)))
        assert r.returncode == 1
        assert f"{scenario}:1:1: this looks like a scenario" in r.stdout, r.stdout
        assert "unknown key" not in r.stdout


def test_check_uses_the_rules_each_scenario_names_and_groups_by_them(tmp_path: Path) -> None:
    (tmp_path / "rules").mkdir()
    corner = tmp_path / "rules" / "corner.yaml"
    corner.write_text(CORNER_RULES.replace("'0.15'", "0.15"))
    tests = tmp_path / "tests"
    tests.mkdir()
    # The corner rules put their defender 0.15 m from the ball: an illegal frame, said so.
    named = (
        "rules: ../rules/corner.yaml\n"
        + CORNER_WORLD
        + "expect: {situation: corner, legal: false}\n"
    )
    (tests / "corner.yaml").write_text(named)
    (tests / "fig6.yaml").write_text((SCENARIOS / "fig6_moment_1.yaml").read_text())
    r = rolecall("check", str(tests))
    assert r.returncode == 0, r.stdout
    out = r.stdout.splitlines()
    assert out == [
        f"rules {corner}: 1 passed, 0 failed",
        "rules the shipped playbook: 1 passed, 0 failed",
        "2 passed, 0 failed",
    ], out
    # --rules overrides the key: the shipped playbook has no situation 'corner', an error with
    # a suggestion rather than a mismatch.
    r = rolecall("check", "--rules", str(ROOT / "rules/data/default_playbook.yaml"), str(tests))
    assert r.returncode == 1
    assert r.stdout.startswith(
        f"{tests / 'corner.yaml'}:{where(named, 'corner,')}: expect: unknown situation 'corner'"
    ), r.stdout
    assert "expected corner, got" not in r.stdout
    # A rules file that is not there: located at the scenario's rules: key.
    (tests / "corner.yaml").write_text(named.replace("../rules/", "../nowhere/"))
    r = rolecall("check", str(tests / "corner.yaml"))
    assert r.returncode == 1
    assert r.stdout.startswith(
        f"{tests / 'corner.yaml'}:1:8: broken rules: rules: '../nowhere/corner.yaml'"
    ), r.stdout


def test_analyze_uses_the_rules_the_scenario_names(tmp_path: Path) -> None:
    (tmp_path / "corner.yaml").write_text(CORNER_RULES.replace("'0.15'", "0.15"))
    (tmp_path / "s.yaml").write_text("rules: corner.yaml\n" + CORNER_WORLD)
    r = rolecall("analyze", str(tmp_path / "s.yaml"), "--json", cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["situation"] == "corner"


def test_check_step_runs_the_interpolated_worlds_too(tmp_path: Path) -> None:
    # A rule that divides by zero only when the ball is exactly at x = 0.5: between the two
    # keyframes (ball at 0, then 1), never on them.
    rules = tmp_path / "r.yaml"
    rules.write_text(
        CORNER_RULES.replace("'0.15'", "0.15").replace(
            "at: defense_edge(ball.pos)", "at: (-1 / (ball.pos.x - 0.5) / 100, 0)"
        )
    )
    seq = tmp_path / "seq.yaml"
    seq.write_text(
        "referee: normal_start\nus: {keeper: 0, robots: {0: [-4.3, 0], 1: [-3, 1]}}\n"
        "frames:\n  - {t: 0, ball: [0, 0]}\n"
        "  - {t: 1, ball: [1, 0], expect: {situation: open}}\n"
    )
    r = rolecall("check", "--rules", str(rules), str(seq))
    assert r.returncode == 0, r.stdout
    r = rolecall("check", "--rules", str(rules), "--step", "0.25", str(seq))
    assert r.returncode == 1
    at = where(rules.read_text(), "/ (ball.pos.x - 0.5)")
    assert f"{rules}:{at}: rule error: division by zero" in r.stdout, r.stdout
    assert "at t=0.50 s" in r.stdout
    r = rolecall("check", "--step", "0", str(seq))
    assert r.returncode == 2 and "more than 0 seconds" in r.stderr


def test_lint_the_shipped_playbook_is_clean() -> None:
    r = rolecall("lint")
    assert r.returncode == 0, r.stdout
    assert r.stdout.splitlines()[-1].startswith("0 errors, 0 notes (default_playbook.yaml on ")


def test_lint_reports_a_string_argument_with_line_and_column(tmp_path: Path) -> None:
    rules = tmp_path / "corner.yaml"
    rules.write_text(CORNER_RULES)
    r = rolecall("lint", "--rules", str(rules))
    assert r.returncode == 1
    lines = r.stdout.splitlines()
    at = where(CORNER_RULES, "gap)")
    assert lines[0].startswith(
        f"{rules}:{at}: toward(): expected a number for 'd', got string '0.15' "
        "(in situation 'corner', task 1 (defender); on "
    ), lines
    assert lines[-1].startswith("1 error, 0 notes")


def test_a_reader_that_goes_away_ends_the_output_quietly() -> None:
    import os

    scenarios = Path(__file__).resolve().parents[2] / "static" / "scenarios"
    read_end, write_end = os.pipe()
    os.close(read_end)  # like `| head -1` once it has its line: nobody reads any more
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "rolecall", "check", "-v", str(scenarios)],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    finally:
        os.close(write_end)
    assert "Traceback" not in proc.stderr and "BrokenPipeError" not in proc.stderr, proc.stderr
    assert proc.returncode == 141  # 128 + SIGPIPE, as the shell reports a reader gone
