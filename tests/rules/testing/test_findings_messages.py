"""Messages that send a coach to the right place (issue 19, items 4 and 6)."""

from __future__ import annotations

from pathlib import Path

import pytest
from rolecall.rules import RuleError, parse_scenario

from tests.support import rolecall

RULES = """roles:
  keeper: {color: "#111111"}
  idle: {color: "#333333"}
idle: idle
situations:
  - name: play
    tasks: []
"""


def test_a_missing_rules_file_is_located_in_the_scenario_with_did_you_mean(
    tmp_path: Path,
) -> None:
    (tmp_path / "base_rules.yaml").write_text(RULES)
    (tmp_path / "s.yaml").write_text(
        "rules: base_rule.yaml\nus: {robots: {0: [-1, 0]}}\nexpect: {situation: play}\n"
    )
    r = rolecall("analyze", "s.yaml", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == (
        "error: s.yaml:1:8: rules: 'base_rule.yaml' (base_rule.yaml): no such file "
        "(did you mean 'base_rules.yaml'?)"
    )
    r = rolecall("check", "s.yaml", cwd=tmp_path)
    assert r.stdout.splitlines()[0] == (
        "s.yaml:1:8: broken rules: rules: 'base_rule.yaml' (base_rule.yaml): cannot read rules "
        "file: No such file or directory (did you mean 'base_rules.yaml'?)  [s.yaml]"
    )


def test_the_extra_robot_is_reported_at_its_own_line() -> None:
    robots = "\n".join(f"    {i}: [-{i % 4 + 0.5}, {i // 4}]" for i in range(7))
    text = f"field: division_b\nus:\n  keeper: 0\n  robots:\n{robots}\n"
    with pytest.raises(RuleError) as info:
        parse_scenario(text, filename="seven.yaml")
    assert str(info.value) == (
        "seven.yaml:11:5: us has 7 robots; division_b allows at most 6 (robot 6 is one too many)"
    )


def test_check_skips_a_playbook_a_glob_names_as_the_folder_walk_does(tmp_path: Path) -> None:
    (tmp_path / "corner.yaml").write_text(RULES)
    (tmp_path / "s.yaml").write_text(
        "rules: corner.yaml\nus: {robots: {0: [-1, 0]}}\nexpect: {situation: play}\n"
    )
    by_name = rolecall("check", "corner.yaml", "s.yaml", cwd=tmp_path)
    assert by_name.returncode == 0, by_name.stdout
    assert by_name.stdout.splitlines() == [
        "corner.yaml:1:1: skipped: this looks like a rules file (a playbook: it has roles: and "
        "idle:), not a scenario; give it with --rules: rolecall check --rules corner.yaml "
        "SCENARIO.yaml (or rolecall serve --rules corner.yaml)",
        "1 passed, 0 failed",
    ]
    folder = rolecall("check", ".", cwd=tmp_path)
    assert folder.returncode == 0 and folder.stdout.splitlines() == ["1 passed, 0 failed"]
    twice = rolecall("check", "corner.yaml", "corner.yaml", "s.yaml", cwd=tmp_path)
    assert twice.stdout.count("skipped:") == 1
