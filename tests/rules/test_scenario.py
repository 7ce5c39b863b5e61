"""Scenario files: the world model as coaches write it, and every error located."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from rolecall.rules import (
    RuleError,
    Vec,
    World,
    atomic_write,
    dump_scenario,
    load_scenario,
    parse_scenario,
)
from rolecall.rules.world import DIVISION_A, mirror_referee

GOOD = """\
field: division_b
referee: direct_free_them
us:   {color: yellow, keeper: 0, robots: {0: [-4.2, 0.0], 1: [-1.0, 1.2]}}
them:
  color: blue
  robots: {0: [0.5, -0.5], 3: {pos: [1, 1], vel: [0.5, 0]}, 4: {pos: [2, 0], available: false}}
ball: [0.3, -0.4]
expect:
  situation: defend_free_kick
  tasks: {ball_handler: 1, marker: 2}
  roles: {1: ball_handler}
"""


def test_reads_the_design_example() -> None:
    s = parse_scenario(GOOD, filename="free_kick.yaml")
    w = s.world
    assert w.referee == "direct_free_them"
    assert w.us.keeper_id == 0 and w.us.keeper is not None
    assert [r.id for r in w.us.field_players] == [1]
    assert w.them.robot(3).vel == Vec(0.5, 0)  # type: ignore[union-attr]
    assert [r.id for r in w.them.robots] == [0, 3], (
        "a robot that is not available is not on the field"
    )
    assert w.ball.pos == Vec(0.3, -0.4)
    assert s.expect == {
        "situation": "defend_free_kick",
        "tasks": {"ball_handler": 1, "marker": 2},
        "roles": {1: "ball_handler"},
    }


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("referee: stopp\n", (1, 10), "did you mean 'stop'"),
        ("ball: [.nan, 0]\n", (1, 8), "finite"),
        ("ball: [1, 2, 3]\n", (1, 7), "[x, y]"),
        ("us: {robots: {1: [0, 0], 1: [1, 1]}}\n", (1, 26), "duplicate key 1"),
        ("us:\n  robots:\n    2: [9.5, 0]\n", (3, 8), "outside the field boundary"),
        ("them: {colour: blue}\n", (1, 8), "did you mean 'color'"),
        ("us: {color: blue}\n", (1, 1), "both teams are blue"),
        ("us: {robots: {16: [0, 0]}}\n", (1, 15), "from 0 to 15"),
        ("field: division_c\n", (1, 8), "unknown field"),
        ("field: {length: -3}\n", (1, 17), "positive"),
        ("us: {robots: {1: {vel: [1, 0]}}}\n", (1, 18), "needs a position"),
        ("ball: [0, 0]\nframes:\n  - {t: 1}\n  - {t: 0.5}\n", (4, 5), "must increase"),
        ("expect: {tasks: {marker: two}}\n", (1, 26), "must be a number"),
        ("us: {robots: {1: [0, 0]\n", (2, 1), "YAML syntax error"),
    ],
)
def test_errors_name_file_line_and_column(text: str, where: tuple[int, int], words: str) -> None:
    with pytest.raises(RuleError) as info:
        parse_scenario(text, filename="coach.yaml")
    err = info.value
    assert err.location is not None
    assert (err.location.file, err.location.line, err.location.column) == ("coach.yaml", *where), (
        str(err)
    )
    assert words in str(err)
    assert str(err).startswith(f"coach.yaml:{where[0]}:{where[1]}: ")


def test_too_many_robots_for_the_division() -> None:
    robots = ", ".join(f"{i}: [{i * 0.5 - 3}, 0]" for i in range(7))
    with pytest.raises(RuleError, match="allows at most 6"):
        parse_scenario(f"us: {{robots: {{{robots}}}}}\n")
    assert (
        len(parse_scenario(f"field: division_a\nus: {{robots: {{{robots}}}}}\n").world.us.robots)
        == 7
    )


def test_yaml_is_loaded_safely() -> None:
    with pytest.raises(RuleError):
        parse_scenario("ball: !!python/object/apply:os.system ['echo hacked']\n")


def test_explicit_field_dimensions() -> None:
    w = parse_scenario("field: {base: division_a, length: 10, width: 7}\n").world
    assert (w.field.length, w.field.width, w.field.defense_width, w.field.max_robots) == (
        10,
        7,
        3.6,
        11,
    )


def test_mirroring_swaps_teams_and_referee() -> None:
    w = parse_scenario(GOOD).world
    m = w.mirrored()
    assert m.us.color == "blue" and m.them.color == "yellow"
    assert m.referee == "direct_free_us"
    assert m.ball.pos == Vec(-0.3, 0.4)
    assert m.them.robot(1).pos == Vec(1.0, -1.2)  # type: ignore[union-attr]
    assert m.mirrored() == w
    assert mirror_referee("stop") == "stop"


def test_dump_round_trips(tmp_path: Path) -> None:
    s = parse_scenario(GOOD)
    text = dump_scenario(s.world, expect=s.expect, name="a test")
    again = parse_scenario(text)
    assert again.world == s.world
    assert again.expect == s.expect
    w = World(field=DIVISION_A)
    assert parse_scenario(dump_scenario(w)).world.field == DIVISION_A


def test_sequence_carries_state_and_interpolates() -> None:
    text = """\
us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 0]}}
ball: [0, 0]
frames:
  - {t: 0, referee: stop}
  - {t: 2, us: {robots: {1: [2, 1]}}, ball: [1, 0]}
  - {t: 3, referee: normal_start, us: {robots: {1: ~}}}
"""
    s = parse_scenario(text)
    assert s.duration == 3
    mid = s.world_at(1.0)
    assert mid.us.robot(1).pos == Vec(1.0, 0.5)  # type: ignore[union-attr]
    assert mid.ball.pos == Vec(0.5, 0)
    assert mid.referee == "stop", "discrete state follows the earlier keyframe"
    assert s.world_at(-5).us.robot(1).pos == Vec(0, 0)  # type: ignore[union-attr]
    assert s.keyframes[2].world.us.robot(1) is None, "a robot can leave in a later keyframe"
    assert s.keyframes[1].world.us.robot(0).pos == Vec(-4, 0)  # type: ignore[union-attr]
    assert s.world_at(10).referee == "normal_start"


def test_atomic_write_keeps_one_backup(tmp_path: Path) -> None:
    target = tmp_path / "rules.yaml"
    atomic_write(target, "one\n", backup=True)
    assert not (tmp_path / "rules.yaml.bak").exists()
    atomic_write(target, "two\n", backup=True)
    atomic_write(target, "three\n", backup=True)
    assert target.read_text() == "three\n"
    assert (tmp_path / "rules.yaml.bak").read_text() == "two\n"
    assert sorted(os.listdir(tmp_path)) == ["rules.yaml", "rules.yaml.bak"], (
        "no temporary files left"
    )


def test_unreadable_file_is_a_located_error(tmp_path: Path) -> None:
    with pytest.raises(RuleError, match="cannot read"):
        load_scenario(tmp_path / "missing.yaml")


def test_sequence_expectations_belong_to_keyframes() -> None:
    with pytest.raises(RuleError, match="inside the frames") as info:
        parse_scenario("expect: {situation: stop}\nframes:\n  - {t: 0}\n", filename="s.yaml")
    assert info.value.location is not None and info.value.location.line == 1


def test_dropped_must_be_a_whole_count() -> None:
    with pytest.raises(RuleError, match="whole number"):
        parse_scenario("expect: {dropped: 1.5}\n")
    with pytest.raises(RuleError, match="whole number"):
        parse_scenario("expect: {dropped: -1}\n")


def test_atomic_write_keeps_permissions_and_follows_symlinks(tmp_path: Path) -> None:
    real = tmp_path / "real.yaml"
    real.write_text("old\n")
    real.chmod(0o640)
    link = tmp_path / "link.yaml"
    link.symlink_to(real)
    atomic_write(link, "new\n", backup=True)
    assert link.is_symlink(), "the coach's symlink stays a symlink"
    assert real.read_text() == "new\n"
    assert (real.stat().st_mode & 0o777) == 0o640
    assert (tmp_path / "real.yaml.bak").read_text() == "old\n"
    fresh = tmp_path / "fresh.yaml"
    atomic_write(fresh, "x\n")
    umask = os.umask(0)
    os.umask(umask)
    assert (fresh.stat().st_mode & 0o777) == 0o666 & ~umask


# --- richer expectations, scenarios that name their rules

SEQ = """\
us: {keeper: 0, robots: {0: [-4, 0], 1: [0, 0]}}
frames:
  - {t: 0, expect: {held: false}}
  - {t: 1, expect: {switched: true}}
"""


def test_expect_reads_task_keys_points_and_tolerance() -> None:
    s = parse_scenario(
        'expect: {roles: {1: "marker:3", 0: keeper}, points: {1: [0.5, -1]}, tolerance: 0.1}\n'
    )
    exp = s.expectations[0]
    assert exp.roles == {1: "marker:3", 0: "keeper"}
    assert exp.points == {1: Vec(0.5, -1)}
    assert exp.tolerance == 0.1 and exp.point_tolerance == 0.1
    assert parse_scenario("expect: {points: {1: [0, 0]}}\n").expectations[0].point_tolerance == 0.05


def test_held_and_switched_belong_to_sequence_frames() -> None:
    s = parse_scenario(SEQ)
    assert [(k.expect[0].held, k.expect[0].switched) for k in s.keyframes] == [
        (False, None),
        (None, True),
    ]


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("expect: {held: true}\n", (1, 10), "belongs in a keyframe"),
        ("expect: {tolerance: 0.1}\n", (1, 10), "add points:"),
        ("expect: {points: {1: [0, 0]}, tolerance: 0}\n", (1, 42), "more than 0"),
        ("expect: {points: {1: [0, 0, 1]}}\n", (1, 22), "[x, y]"),
        ("expect: {points: {x: [0, 0]}}\n", (1, 19), "whole number"),
        ("frames:\n  - {expect: {held: yes please}}\n", (2, 21), "true or false"),
        ("frames:\n  - {expect: {held: true, switched: true}}\n", (2, 27), "cannot both"),
        ("rules: ''\n", (1, 8), "must name a rules file"),
        ("rules: [a.yaml]\n", (1, 8), "must be text"),
        ("roles: {a: {color: '#000000'}}\nidle: a\n", (1, 1), "looks like a rules file"),
    ],
)
def test_new_expect_keys_errors_are_located(text: str, where: tuple[int, int], words: str) -> None:
    with pytest.raises(RuleError) as info:
        parse_scenario(text, filename="coach.yaml")
    loc = info.value.location
    assert loc is not None and (loc.line, loc.column) == where, str(info.value)
    assert words in str(info.value)


def test_a_playbook_as_scenario_shows_the_rules_form() -> None:
    with pytest.raises(RuleError) as info:
        parse_scenario("name: x\nroles: {}\nsituations: []\n", filename="corner.yaml")
    msg = str(info.value)
    assert msg.startswith("corner.yaml:2:1: this looks like a rules file")
    assert "rolecall check --rules corner.yaml SCENARIO.yaml" in msg
    assert "unknown key" not in msg


def test_a_scenario_names_its_rules_relative_to_itself(tmp_path: Path) -> None:
    (tmp_path / "tests").mkdir()
    path = tmp_path / "tests" / "s.yaml"
    path.write_text("rules: ../corner.yaml\nball: [0, 0]\n")
    s = load_scenario(path)
    assert s.rules == "../corner.yaml"
    assert s.rules_path == tmp_path / "tests" / ".." / "corner.yaml"
    assert s.rules_loc is not None and (s.rules_loc.line, s.rules_loc.column) == (1, 8)
    assert parse_scenario("rules: /abs/r.yaml\n").rules_path == Path("/abs/r.yaml")
    assert parse_scenario("ball: [0, 0]\n").rules_path is None


def test_dump_writes_the_new_keys_and_rules_and_they_read_back() -> None:
    s = parse_scenario(GOOD)
    block = {
        "situation": "defend_free_kick",
        "roles": {1: "marker:3", 0: "keeper", 2: "defender.2"},
        "points": {1: [0.5, -1.25]},
        "tolerance": 0.1,
    }
    text = dump_scenario(s.world, expect=block, rules="../corner.yaml")
    assert 'rules: "../corner.yaml"' in text
    assert 'roles: {0: keeper, 1: "marker:3", 2: defender.2}' in text
    again = parse_scenario(text)
    assert again.rules == "../corner.yaml"
    assert again.expect == block
