"""The command line as coaches and CI use it: check, analyze."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from rolecall.rules import load_scenario

from tests.conftest import ROOT, SCENARIOS


def rolecall(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "rolecall", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_check_passes_on_the_shipped_scenarios() -> None:
    r = rolecall("check", str(SCENARIOS))
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.strip().splitlines()
    n = 6 + 2 + 6  # six moments, Fig. 3 from both sides, six keyframes of the sequence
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
    line_of = {s: i + 1 for i, s in enumerate(bad.splitlines())}
    sit = next(n for s, n in line_of.items() if s.strip().startswith("situation:"))
    assert any(
        o.startswith(
            f"{tmp_path / 'bad.yaml'}:{sit}: situation: expected stop, got defend_free_kick"
        )
        for o in out
    ), out
    assert any("robot 3 expected clearer, got marker" in o for o in out)
    assert any(
        o.startswith(f"{tmp_path / 'broken.yaml'}:1: broken scenario")
        and "did you mean 'stop'" in o
        for o in out
    )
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
