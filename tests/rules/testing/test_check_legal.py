"""rolecall check judges every frame by the SSL rules; rolecall audit tables a playbook's faults."""

from __future__ import annotations

from pathlib import Path

import pytest
from rolecall.app.board.session import expectation
from rolecall.rules import Planner, RuleError, load_playbook, parse_playbook, parse_scenario
from rolecall.rules.testing.audit import AuditReport, audit, format_report, worst_scenario
from rolecall.rules.testing.check import run_scenario
from rolecall.rules.testing.sampling import sample_frames

from tests.cases import CLOSE_MARKER, WORLD
from tests.conftest import ROOT
from tests.support import rolecall


def test_check_fails_an_illegal_frame_naming_line_rule_robot_and_distance(tmp_path: Path) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text(CLOSE_MARKER)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(WORLD + "expect:\n  situation: defend\n")
    r = rolecall("check", "--rules", str(rules), str(scenario))
    assert r.returncode == 1
    line = r.stdout.splitlines()[0]
    assert line.startswith(
        f"{scenario}:7:3: illegal target (before legalisation): marker:1 (robot 1)"
    )
    assert "0.00 m from the ball" in line and "[ball_distance]" in line
    assert r.stdout.strip().endswith("0 passed, 1 failed")


def test_legal_false_says_the_scenario_means_an_illegal_frame(tmp_path: Path) -> None:
    pb = parse_playbook(CLOSE_MARKER, filename="rules.yaml")
    illegal = parse_scenario(WORLD + "expect:\n  legal: false\n", filename="s.yaml")
    assert [r.passed for r in run_scenario(illegal, pb)] == [True]
    legal_world = WORLD.replace("1: [0.6, 0.2]}", "1: [2.0, 1.0]}")
    said = parse_scenario(
        legal_world + "expect:\n  situation: defend\n  legal: false\n", filename="t.yaml"
    )
    (result,) = run_scenario(said, pb)
    (failure,) = result.failures
    assert str(failure) == (
        "t.yaml:8:3: legal: expected an illegal frame (legal: false), but no point breaks a rule"
    )
    assert run_scenario(parse_scenario(legal_world + "expect:\n  legal: true\n"), pb)[0].passed
    with pytest.raises(RuleError, match=r"expect\.legal must be true or false"):
        parse_scenario(WORLD + "expect:\n  legal: sometimes\n")


def test_check_judges_before_legalisation_even_with_legalisation_on(tmp_path: Path) -> None:
    pb = parse_playbook(CLOSE_MARKER, filename="rules.yaml")
    frame = Planner(pb).step(parse_scenario(WORLD).world)
    assert frame.unresolved == []  # the robot is sent to a legal point ...
    assert [v.rule for v in frame.violations] == ["ball_distance"]  # ... the rules still fail
    assert expectation(frame)["legal"] is False  # so "Save as test" says so
    assert "legal" not in expectation(Planner(load_playbook()).step(parse_scenario(WORLD).world))


def test_audit_tables_violations_per_rule_and_command_and_writes_the_worst(
    tmp_path: Path,
) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text(CLOSE_MARKER)
    out = tmp_path / "worst.yaml"
    r = rolecall("audit", "--rules", str(rules), "--worlds", "4", "-q", "-o", str(out))
    assert r.returncode == 1, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("Audit of ") and "192 random legal worlds" in lines[0]
    rows = [ln.split() for ln in lines if ln.startswith("ball_distance ")]
    assert any(row[1] == "direct_free_them" for row in rows)
    assert any(
        ln.startswith("  our_defense_area") or ln.startswith("  ball_distance") for ln in lines
    )
    assert f"worst example written to {out}" in r.stdout
    # the worst example is a scenario that fails until the rules are fixed
    check = rolecall("check", "--rules", str(rules), str(out))
    assert check.returncode == 1 and "illegal target (before legalisation)" in check.stdout


def test_audit_of_the_shipped_playbook_is_clean_and_writes_nothing(tmp_path: Path) -> None:
    r = rolecall("audit", "--worlds", "2", "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "total: 0 violations in 0 of 96 worlds (0%)" in r.stdout
    assert list(tmp_path.iterdir()) == []


def test_audit_writes_to_the_current_folder_by_default(tmp_path: Path) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text(CLOSE_MARKER)
    r = rolecall("audit", "--rules", "rules.yaml", "--worlds", "2", cwd=tmp_path)
    assert r.returncode == 1
    assert (tmp_path / "audit-worst.yaml").exists()
    assert "audit:" in r.stderr  # progress on stderr
    assert "worst example written to audit-worst.yaml (rolecall check audit-worst.yaml" in r.stdout


def test_the_worst_normal_start_after_a_kick_off_is_written_as_a_sequence() -> None:
    pb = load_playbook(ROOT / "tests" / "data" / "old_playbook.yaml")
    case = "normal_start after prepare_kickoff_them"
    sample = next(s for s in sample_frames(3, 2, ["division_b"]) if s.case == case)
    frame = Planner(pb).step(sample.world, play=sample.play)
    assert frame.violations  # the old playbook leaves the kick-off positions at the normal start
    report = AuditReport(worlds=1, worst=(sample, frame), seed=3)
    text = worst_scenario(report, rules="old.yaml")
    assert text is not None and "# Rules: old.yaml." in text and "frames:" in text
    scenario = parse_scenario(text, filename="worst.yaml")
    assert [kf.world.referee for kf in scenario.keyframes] == [
        "prepare_kickoff_them",
        "normal_start",
    ]
    (result,) = run_scenario(scenario, pb)
    assert len(result.failures) == min(len(frame.violations), 9)
    (shipped,) = run_scenario(scenario, load_playbook())  # the shipped playbook holds the line
    assert [f.message for f in shipped.failures] == [
        "situation: expected defend_own_half, got kickoff_them"
    ]


def test_the_audit_counts_the_old_playbooks_faults() -> None:
    pb = load_playbook(ROOT / "tests" / "data" / "old_playbook.yaml")
    report = audit(pb, per_command=1, divisions=["division_b"])
    assert report.worlds == 24 and report.violations > 0
    text = format_report(report, name="old")
    assert text.startswith("Audit of old on 24 random legal worlds") and "per rule:" in text
    assert report.per_rule()
