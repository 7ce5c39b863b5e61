"""A literal of the wrong kind is refused when the rules load, wherever it is (issue 19,
item 3): a string where a point belongs, library parameters with their types."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rolecall.rules import RuleError, parse_playbook
from rolecall.rules.expr.library import FUNCTIONS, REQUIRED, FunctionError
from rolecall.rules.expr.param_types import KINDS, LIST, NUMBER, POINT, TEXT, VEC
from rolecall.rules.geometry import Vec
from rolecall.rules.world import DIVISION_B

HEAD = """roles:
  keeper: {color: "#111111"}
  attacker: {color: "#222222"}
  idle: {color: "#333333"}
idle: idle
situations:
  - name: play
    when: referee == 'halt'
    tasks:
      - role: attacker
"""


def load_error(task: str) -> str:
    with pytest.raises(RuleError) as info:
        parse_playbook(HEAD + task + "  - name: rest\n    tasks: []\n", filename="r.yaml")
    return str(info.value)


def test_a_string_where_a_point_belongs_is_a_load_error_with_the_hint() -> None:
    assert load_error("""        at: "'(1, 2)'"\n""") == (
        "r.yaml:11:14: at: (the task's point) must be a point (Vec, robot or ball), got string "
        "'(1, 2)' (remove the inner quotes: (1, 2))"
    )
    assert load_error("        at: 3\n") == (
        "r.yaml:11:13: at: (the task's point) must be a point (Vec, robot or ball), got number 3"
    )


def test_check_refuses_it_even_when_no_scenario_reaches_the_task(tmp_path: Path) -> None:
    (tmp_path / "r.yaml").write_text(
        HEAD + """        at: "'(1, 2)'"\n  - name: rest\n    tasks: []\n"""
    )
    (tmp_path / "s.yaml").write_text(
        "rules: r.yaml\nreferee: stop\nus: {robots: {0: [-1, 0]}}\nexpect: {situation: rest}\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "rolecall", "check", "s.yaml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 1
    assert "r.yaml:11:14: broken rules: at: (the task's point) must be a point" in r.stdout
    assert "(remove the inner quotes: (1, 2))" in r.stdout


def test_library_parameters_are_typed_at_load() -> None:
    at = "        at: {}\n"
    assert load_error(at.format("\"dist('(1, 2)', ball)\"")) == (
        "r.yaml:11:19: dist(): expected a point (Vec, robot or ball) for 'a', got string "
        "'(1, 2)' (remove the inner quotes: (1, 2))"
    )
    assert load_error(at.format("\"toward(ball.pos, (0, 0), '0.5')\"")) == (
        "r.yaml:11:39: toward(): expected a number for 'd', got string '0.5' (remove the inner "
        "quotes: 0.5)"
    )
    assert load_error(at.format('"toward(ball.pos, [1, 2], 0.5)"')) == (
        "r.yaml:11:31: toward(): expected a point (Vec, robot or ball) for 'b', got list of 2 items"
    )
    assert load_error(at.format('"rotate(ball.pos, (1, 0))"')) == (
        "r.yaml:11:31: rotate(): expected a number for 'rad', got Vec(1, 0)"
    )
    assert load_error("        at: ball.pos\n        for_each: \"'them.robots'\"\n") == (
        "r.yaml:12:20: for_each: must be a list, got string 'them.robots' (remove the inner "
        "quotes: them.robots)"
    )


GOOD: dict[str, object] = {NUMBER: 1.0, POINT: Vec(1, 0.5), VEC: Vec(1, 0.5), LIST: [Vec(0, 0)]}
WRONG: dict[str, object] = {NUMBER: "1", POINT: "x", VEC: 1.0, LIST: 1.0}


@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_declared_type_is_what_the_function_refuses_at_run_time(name: str) -> None:
    # The table says what the functions check: given a value of another kind for one declared
    # parameter (valid ones for the rest), the function itself refuses it, naming it.
    f = FUNCTIONS[name]
    kinds = KINDS[name]
    for param, kind in kinds.items():
        if kind == TEXT:
            assert param in f.choices  # its words are checked at load already
            continue
        args: list[object] = []
        for p in f.params:
            k = kinds.get(p.name)
            value = GOOD.get(k, "ours") if k is not None else p.default
            if p.name == param:
                value = WRONG[kind]
            args.append([value] if f.varargs and p is f.params[0] else value)
        if any(a is REQUIRED for a in args):
            continue  # a parameter of several kinds is required: nothing to stand in
        extra = [DIVISION_B] if f.needs_field else []
        with pytest.raises(FunctionError) as info:
            f.impl(*extra, *args)
        assert param in info.value.message, (name, param, info.value.message)


def test_a_when_known_at_load_must_be_true_or_false() -> None:
    text = HEAD.replace("when: referee == 'halt'", "when: \"'referee == halt'\"")
    with pytest.raises(RuleError) as info:
        parse_playbook(text + "        at: ball.pos\n", filename="r.yaml")
    assert str(info.value) == (
        "r.yaml:8:12: when: must be true or false, got string 'referee == halt' (remove the "
        "inner quotes: referee == halt)"
    )
