"""The hostile files of issue 8, through the command line: each is a located message, quickly.

Every file in ``tests/hostile/`` reproduces a playbook or scenario that froze, exhausted or
crashed the board. Through ``rolecall analyze`` and ``rolecall check`` each must give a message
with file:line:column and never a Python traceback. How long each takes is measured and shown
(``pytest -s``), not asserted; ``python tests/rules/fuzz_long.py --hostile`` prints the table.
"""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rolecall.app.cli import main

from tests.conftest import ROOT

HOSTILE = ROOT / "tests" / "hostile"
SEQUENCE = HOSTILE / "ball_crosses_halfway.scenario.yaml"
# A world and an expectation that names nothing the hostile rules lack, so that check runs them.
WITH_EXPECT_TEXT = (
    "field: division_b\nreferee: normal_start\n"
    "us: {color: yellow, keeper: 0, robots: {0: [-4.2, 0], 1: [-1, 1], 2: [-1, -1]}}\n"
    "them: {color: blue, robots: {0: [4, 0], 1: [1, 0]}}\nball: [0.5, 0.2]\nexpect: {dropped: 0}\n"
)

# file -> (line, words): where the located message points and what it says.
PLAYBOOKS: dict[str, tuple[int, str]] = {
    "rank_flip_three.yaml": (15, "definition 'second' (line 13) did more than 200,000 steps"),
    "sorted_many.yaml": (8, "definition 'threats' (line 8) did more than 200,000 steps"),
    "sorted_definitions.yaml": (0, "did more than 200,000 steps of work this frame"),
    "map_long_strings.yaml": (11, "definition 'words' (line 11) did more than 200,000 steps"),
    "for_each_long_keys.yaml": (16, "a task key is an id of at most 64 characters"),
    "for_each_many_tasks.yaml": (11, "made more than 256 tasks this frame"),
    "huge_point_runtime.yaml": (10, "more than 1000 m from the centre spot"),
    "huge_point.yaml": (10, "more than 1000 m from the centre spot"),
    "huge_point_pair.yaml": (10, "must be between -1000 and 1000"),
    "digits_4301.yaml": (2, "cannot read this number (4,301 characters long)"),
    "huge_int_hysteresis.yaml": (7, "must be a finite number, got a number of 401 digits"),
    "huge_hysteresis.yaml": (7, "assignment.hysteresis must be at most 1000 metres"),
    "yaml_tag_mapping.yaml": (2, "YAML tags like"),
    "yaml_tag_sequence.yaml": (5, "YAML tags like"),
}
SCENARIO_FILES: dict[str, tuple[int, str]] = {
    "huge_field.scenario.yaml": (2, "field.length (metres) must be between -1000 and 1000"),
    "huge_int_ball.scenario.yaml": (6, "ball x must be a finite number"),
    "digits_4301.scenario.yaml": (6, "cannot read this number"),
    "huge_velocity.scenario.yaml": (4, "robot 0 vel x must be between -1000 and 1000"),
}
LOCATED = re.compile(r"(?P<file>[^\s:]+\.yaml):(?P<line>\d+):(?P<col>\d+): ")


def run(*args: str) -> tuple[int, str, float]:
    """``rolecall ARGS`` in this process: exit code, everything printed, seconds taken."""
    out = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        code = main(list(args))
    return code, out.getvalue(), time.perf_counter() - t0


def located(text: str, name: str, line: int, words: str) -> None:
    """``text`` holds ``words`` in a message located in ``name`` (at ``line`` unless 0)."""
    assert "Traceback" not in text, text
    hits = [
        m
        for m in LOCATED.finditer(text)
        if Path(m["file"]).name == name and (line == 0 or int(m["line"]) == line)
    ]
    assert hits, f"no message located at {name}:{line}: in\n{text}"
    assert words in text, text


def test_every_hostile_file_is_listed() -> None:
    files = {p.name for p in HOSTILE.glob("*.yaml")} - {SEQUENCE.name, "rank_flip.yaml"}
    assert files == set(PLAYBOOKS) | set(SCENARIO_FILES)


@pytest.mark.parametrize("name", sorted(PLAYBOOKS))
def test_a_hostile_playbook_is_a_located_message_from_analyze(name: str) -> None:
    line, words = PLAYBOOKS[name]
    code, text, seconds = run("analyze", "--rules", str(HOSTILE / name), str(SEQUENCE))
    print(f"{name}: analyze {seconds * 1000:.0f} ms for 4 frames")
    assert code != 0 or "error:" in text
    located(text, name, line, words)


@pytest.mark.parametrize("name", sorted(PLAYBOOKS))
def test_a_hostile_playbook_is_a_located_message_from_check(name: str, tmp_path: Path) -> None:
    _, words = PLAYBOOKS[name]
    scenario = tmp_path / "world.yaml"
    scenario.write_text(WITH_EXPECT_TEXT)
    code, text, _ = run("check", "--rules", str(HOSTILE / name), str(scenario))
    assert code == 1
    assert "Traceback" not in text and words in text, text
    assert re.search(rf"{re.escape(name)}:\d+", text), text


@pytest.mark.parametrize("name", sorted(SCENARIO_FILES))
def test_a_hostile_scenario_is_a_located_message(name: str) -> None:
    line, words = SCENARIO_FILES[name]
    code, text, _ = run("analyze", str(HOSTILE / name))
    assert code == 1
    located(text, name, line, words)
    code, text, _ = run("check", str(HOSTILE / name))
    assert code == 1 and "Traceback" not in text and words in text
    assert f"{name}:{line}:" in text


def test_the_flipping_ranking_of_ten_thousand_items_just_works() -> None:
    """7 s a frame before (insertion sort); now O(n log n), well inside the frame budget."""
    code, text, seconds = run(
        "analyze", "--json", "--rules", str(HOSTILE / "rank_flip.yaml"), str(SEQUENCE)
    )
    print(f"rank_flip.yaml: {seconds * 1000:.0f} ms for 4 frames")
    assert code == 0 and '"errors": []' in text and "Traceback" not in text


def test_the_real_command_line_prints_no_traceback_either() -> None:
    """One file through ``python -m rolecall``, as a coach runs it."""
    for name in ("yaml_tag_mapping.yaml", "sorted_many.yaml"):
        command = ["analyze", "--rules", str(HOSTILE / name), str(SEQUENCE)]
        r = subprocess.run(
            [sys.executable, "-m", "rolecall", *command],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert "Traceback" not in r.stdout + r.stderr
        located(r.stdout + r.stderr, name, PLAYBOOKS[name][0], PLAYBOOKS[name][1])
