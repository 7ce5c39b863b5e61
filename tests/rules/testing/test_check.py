"""Headless rule tests: the expect: keys a coach writes, checked against the rules' names."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rolecall.rules import parse_playbook, parse_scenario
from rolecall.rules.testing.check import check_paths, run_scenario, validate_expectations

from tests.conftest import ROOT, SCENARIOS

SWAP_RULES = """\
roles:
  keeper: {color: '#7f7f7f'}
  up: {color: '#1f77b4'}
  down: {color: '#d62728'}
  marker: {color: '#9467bd'}
  idle: {color: '#bcbd22'}
idle: idle
keeper:
  role: keeper
  at: (field.our_goal.x + 0.1, 0)
assignment: {hysteresis: 0.5}
situations:
  - name: swap
    tasks:
      - {role: up, at: [0, 1]}
      - {role: down, at: [0, -1]}
      - {role: marker, for_each: them.robots, at: "it.pos - (0.3, 0)"}
"""

# Robots 1 and 2 cross: at t=1 the optimum (swap) is better by 0.2 m (bottleneck) and 0.4 m
# (total), less than the 0.5 m margin: held. At t=2 it is better by far more: switched.
SWAP_SEQ = """\
us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 0.9], 2: [0, -0.9], 3: [2.5, -1.5]}}
them: {robots: {4: [3, -2]}}
frames:
  - t: 0
    expect: {roles: {1: up, 2: down, 3: "marker:4"}, points: {3: [2.7, -2]}}
  - t: 1
    us: {robots: {1: [0, -0.1], 2: [0, 0.1]}}
    expect: {held: true, roles: {1: up}}
  - t: 2
    us: {robots: {1: [0, -0.8], 2: [0, 0.8]}}
    expect: {switched: true, roles: {1: down}}
"""


def run(seq: str, rules: str = SWAP_RULES) -> list[list[str]]:
    results = run_scenario(
        parse_scenario(seq, filename="seq.yaml"), parse_playbook(rules, filename="r.yaml")
    )
    return [[str(f) for f in r.failures] for r in results]


def test_task_keys_points_held_and_switched_pass_when_they_hold() -> None:
    assert run(SWAP_SEQ) == [[], [], []]


def test_each_new_key_fails_with_what_differed() -> None:
    seq = (
        SWAP_SEQ.replace('3: "marker:4"}', '3: "marker:5"}')
        .replace("[2.7, -2]", "[2.7, -1.8]")
        .replace("held: true", "switched: true")
        .replace("switched: true, roles: {1: down}", "held: true, roles: {1: down}")
    )
    assert run(seq) == [
        [
            "seq.yaml:5:38: roles: robot 3 expected marker:5, got marker:4 (a marker)",
            "seq.yaml:5:63: points: robot 3 is sent to (2.700, -2.000), expected (2.700, -1.800) "
            "within 0.05 m; 0.200 m off",
        ],
        ["seq.yaml:8:14: switched: expected true, but the roles were held, not switched"],
        ["seq.yaml:11:14: held: expected true, but the roles were switched, not held"],
    ]


def test_points_tolerance_and_idle_robots() -> None:
    seq = SWAP_SEQ.replace("points: {3: [2.7, -2]}", "points: {3: [2.7, -1.9]}, tolerance: 0.15")
    assert run(seq)[0] == []
    one = (
        "us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 0.9], 2: [0, -0.9], 5: [1, 1]}}\n"
        "expect: {points: {5: [0, 0], 9: [0, 0]}}\n"
    )
    got = run(one)[0]
    assert any("robot 5 has no task point (idle)" in f for f in got), got
    assert any("robot 9 is not on the field" in f for f in got), got


def test_keeper_task_key_and_role_both_work() -> None:
    seq = "us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 1]}}\nexpect: {roles: {0: keeper}}\n"
    assert run(seq) == [[]]
    rules = SWAP_RULES.replace("  role: keeper\n", "  role: keeper\n  name: goalie\n")
    assert run(seq.replace("0: keeper", "0: goalie"), rules) == [[]]


@pytest.mark.parametrize(
    ("expect", "where", "words"),
    [
        ("{situation: swapp}", (2, 21), "unknown situation 'swapp' (did you mean 'swap'?)"),
        ("{tasks: {upp: 1}}", (2, 18), "unknown role 'upp' (did you mean 'up'?)"),
        ("{roles: {1: dwn}}", (2, 21), "unknown role or task 'dwn' (did you mean 'down'?)"),
        ('{roles: {1: "markr:4"}}', (2, 21), "unknown role or task 'markr:4'"),
        ('{roles: {1: "up:4"}}', (2, 21), "unknown role or task 'up:4'"),
    ],
)
def test_unknown_names_in_expect_are_errors_with_suggestions(
    expect: str, where: tuple[int, int], words: str
) -> None:
    text = f"us: {{keeper: 0, robots: {{0: [-4, 0], 1: [0, 1]}}}}\nexpect: {expect}\n"
    scenario = parse_scenario(text, filename="s.yaml")
    playbook = parse_playbook(SWAP_RULES, filename="r.yaml")
    errors = validate_expectations(scenario, playbook)
    assert len(errors) == 1
    loc = errors[0].location
    assert loc is not None and (loc.line, loc.column) == where, str(errors[0])
    assert words in errors[0].message
    (result,) = run_scenario(scenario, playbook)
    assert [f.kind for f in result.failures] == ["error"], "an error, not a mismatch"
    assert str(result.failures[0]).startswith(f"s.yaml:{where[0]}:{where[1]}: expect")


def test_task_keys_of_every_kind_are_known() -> None:
    text = (
        "us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 1]}}\n"
        'expect: {roles: {1: "marker:7", 0: keeper}}\n'
    )
    rules = SWAP_RULES.replace(
        "      - {role: down, at: [0, -1]}",
        "      - {role: down, at: [0, -1]}\n      - {role: down, at: [0, -2]}",
    )
    pb = parse_playbook(rules)
    assert validate_expectations(parse_scenario(text), pb) == []
    two = text.replace('"marker:7"', "down.2")
    assert validate_expectations(parse_scenario(two), pb) == []


def test_check_paths_skips_rules_files_found_in_folders(tmp_path: Path) -> None:
    (tmp_path / "corner.yaml").write_text(SWAP_RULES)
    (tmp_path / "s.yaml").write_text("rules: corner.yaml\n" + SWAP_SEQ)
    results, skipped = check_paths([tmp_path])
    assert [r.passed for r in results] == [True, True, True]
    assert {r.rules for r in results} == {str(tmp_path / "corner.yaml")}
    assert skipped == [str(tmp_path / "corner.yaml")]
    results, _ = check_paths([tmp_path / "corner.yaml"])
    assert "looks like a rules file" in str(results[0].failures[0])


def test_the_pytest_plugin_honours_the_rules_key(tmp_path: Path) -> None:
    (tmp_path / "rules").mkdir()
    (tmp_path / "rules" / "swap.yaml").write_text(SWAP_RULES)
    (tmp_path / "named.yaml").write_text("rules: rules/swap.yaml\n" + SWAP_SEQ)
    (tmp_path / "fig6.yaml").write_text((SCENARIOS / "fig6_moment_1.yaml").read_text())
    (tmp_path / "typo.yaml").write_text(
        "rules: rules/swap.yaml\nus: {keeper: 0, robots: {0: [-4, 0]}}\n"
        "expect: {situation: swapp}\n"
    )

    def pytest_run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [
                sys.executable,
                "-m",
                "pytest",
                "-p",
                "rolecall.rules.testing.pytest_plugin",
                "-q",
                *args,
            ],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )

    r = pytest_run("-p", "no:cacheprovider", "named.yaml", "fig6.yaml")
    assert r.returncode == 0, r.stdout
    assert "4 passed" in r.stdout
    r = pytest_run("-p", "no:cacheprovider", "typo.yaml")
    assert r.returncode == 1
    assert "typo.yaml:3:21: expect: unknown situation 'swapp' (did you mean 'swap'?)" in r.stdout
    # --rolecall-rules overrides the key: the shipped playbook knows no role 'up'.
    shipped = str(ROOT / "rules" / "data" / "default_playbook.yaml")
    r = pytest_run("-p", "no:cacheprovider", "--rolecall-rules", shipped, "named.yaml")
    assert r.returncode == 1
    assert "unknown role or task 'up'" in r.stdout
