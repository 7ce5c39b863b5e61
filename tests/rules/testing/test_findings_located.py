"""Every SSL-rule violation names where to fix it in the playbook; audit's worst file fails a
plain check (issue 19, items 1, 2 and the field-margin message)."""

from __future__ import annotations

import json
from pathlib import Path

from rolecall.app.panel.rulebook_readout import rulebook_markdown
from rolecall.rules import Planner, load_scenario, parse_playbook, parse_scenario
from rolecall.rules.testing.check import run_scenario

from tests.support import rolecall

RULES = """roles:
  keeper: {color: "#111111"}
  marker: {color: "#222222"}
  idle: {color: "#333333"}
idle: idle
keeper: {role: keeper, at: "(field.our_goal.x + 0.1, 0)"}
define:
  near_ball: toward(ball.pos, (0, 0), 0.2)
situations:
  - name: defend
    when: referee == 'direct_free_them'
    tasks:
      - role: marker
        at: near_ball
  - name: play
    tasks:
      - role: marker
        at: (7, 0)
"""

WORLD = """field: division_b
referee: {referee}
us: {{color: yellow, keeper: 0, robots: {{0: [-4.3, 0], 1: [-1, 1]}}}}
them: {{color: blue, keeper: 0, robots: {{0: [4.3, 0], 1: [0.6, 0.2]}}}}
ball: [0.3, 0]
"""


def _files(tmp_path: Path, referee: str = "direct_free_them") -> Path:
    (tmp_path / "rules.yaml").write_text(RULES)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "rules: rules.yaml\n" + WORLD.format(referee=referee) + "expect:\n  legal: true\n"
    )
    return scenario


def test_check_names_the_tasks_at_and_its_definition_beside_the_scenarios_line(
    tmp_path: Path,
) -> None:
    r = rolecall("check", "s.yaml", cwd=tmp_path) if _files(tmp_path) else None
    assert r is not None and r.returncode == 1
    assert r.stdout.splitlines()[0] == (
        "s.yaml:8:3: illegal target (before legalisation): marker (robot 1) is 0.11 m from the "
        "ball; their free kick needs 0.5 m (0.39 m too far in) [ball_distance] "
        "(at: rules.yaml:14:13, from definition 'near_ball' (line 8))  [s.yaml]"
    )


def test_analyze_text_and_json_name_the_playbook_location(tmp_path: Path) -> None:
    _files(tmp_path)
    text = rolecall("analyze", "s.yaml", cwd=tmp_path).stdout
    assert (
        "  illegal (before legalisation): marker (robot 1) is 0.11 m from the ball; their free "
        "kick needs 0.5 m (0.39 m too far in) [ball_distance] (at: rules.yaml:14:13, from "
        "definition 'near_ball' (line 8))"
    ) in text.splitlines()
    data = json.loads(rolecall("analyze", "--json", "s.yaml", cwd=tmp_path).stdout)
    (v,) = data["violations"]
    assert v["at"] == {
        "file": "rules.yaml",
        "line": 14,
        "column": 13,
        "definitions": [{"name": "near_ball", "file": "rules.yaml", "line": 8, "column": 3}],
    }


def test_a_point_beyond_the_field_margin_is_too_far_out_at_its_own_line(tmp_path: Path) -> None:
    scenario = _files(tmp_path, referee="stop")
    rules = tmp_path / "rules.yaml"
    pb = parse_playbook(rules.read_text(), filename=str(rules))
    result = run_scenario(load_scenario(scenario), pb)[0]
    texts = [f.message for f in result.failures]
    assert texts == [
        "illegal target (before legalisation): marker (robot 1) is beyond the field margin "
        "(2.29 m too far out) [field_margin] (at: " + str(tmp_path / "rules.yaml") + ":18:13)"
    ]


def test_the_board_lists_where_to_fix_each_violation() -> None:
    pb = parse_playbook(RULES, filename="/x/rules.yaml")
    world = parse_scenario(WORLD.format(referee="direct_free_them")).world
    text = rulebook_markdown(Planner(pb).step(world))
    assert "| fix at |" in text
    assert "| 0.39 m | `rules.yaml:14:13` from `near_ball` line 8 |" in text


def test_the_keepers_violation_points_at_the_keepers_at() -> None:
    pb = parse_playbook(RULES.replace("field.our_goal.x + 0.1", "-2.5"), filename="r.yaml")
    world = parse_scenario(WORLD.format(referee="prepare_penalty_them")).world
    frame = Planner(pb).step(world)
    keeper = [v for v in frame.violations if v.robot == 0]
    assert keeper and all(str(v.at) == "r.yaml:6:29" for v in keeper)


def test_audit_writes_rules_relative_to_the_file_so_a_plain_check_fails(tmp_path: Path) -> None:
    (tmp_path / "rules.yaml").write_text(RULES)
    (tmp_path / "out").mkdir()
    r = rolecall(
        "audit", "--rules", "rules.yaml", "--worlds", "1", "-q", "-o", "out/w.yaml", cwd=tmp_path
    )
    assert r.returncode == 1
    assert r.stdout.splitlines()[-1] == (
        "worst example written to out/w.yaml (rolecall check out/w.yaml fails until it is legal)"
    )
    text = (tmp_path / "out" / "w.yaml").read_text()
    assert 'rules: "../rules.yaml"' in text.splitlines()
    n = text.count("\n#   ")
    assert f"Its points broke {n} rule{'' if n == 1 else 's'} here" in text
    assert "at: rules.yaml:" in r.stdout  # the report lists the playbook's places per rule
    check = rolecall("check", "out/w.yaml", cwd=tmp_path)
    assert check.returncode == 1 and "0 passed, 1 failed" in check.stdout


def test_a_clean_audit_says_it_wrote_nothing_and_names_the_stale_file(tmp_path: Path) -> None:
    (tmp_path / "audit-worst.yaml").write_text("# old\n")
    r = rolecall("audit", "--worlds", "1", "-q", cwd=tmp_path)  # the shipped playbook: clean
    assert r.stdout.splitlines()[-1] == (
        "no point broke a rule: no worst example written; audit-worst.yaml from an earlier "
        "audit is left as it was (delete it if it is stale)"
    ), r.stdout
    assert (tmp_path / "audit-worst.yaml").read_text() == "# old\n"
