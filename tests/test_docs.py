"""The docs match the behaviour: their examples load and run, every function is listed."""

from __future__ import annotations

import argparse
import re

import pytest
from rolecall.app.cli import build_parser
from rolecall.rules import Planner, RuleError, parse_playbook, parse_scenario
from rolecall.rules.expr.library import FUNCTIONS
from rolecall.rules.testing.check import compare

from tests.conftest import ROOT

DOC = (ROOT / "rules" / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```yaml\n(.*?)```", DOC, flags=re.S)


def test_the_complete_playbook_example_runs() -> None:
    pb = parse_playbook(BLOCKS[0], filename="rules/README.md")
    scenario = parse_scenario(BLOCKS[1], filename="rules/README.md")
    frame = Planner(pb).step(scenario.world)
    assert frame.errors == []
    assert frame.situation == "defend_free_kick" == scenario.expectations[0].situation
    assert frame.roles[0] == "keeper"
    assert compare(frame, scenario.expectations[0]) == [], "the example scenario passes as a test"


def test_every_function_is_documented() -> None:
    for name, fn in FUNCTIONS.items():
        assert f"`{fn.signature}`" in DOC, f"{name} is missing from rules/README.md"


def test_the_documented_error_format_is_what_coaches_get() -> None:
    text = BLOCKS[0].replace("role: marker", "role: markr")
    with pytest.raises(RuleError) as info:
        parse_playbook(text, filename="my.yaml")
    pattern = r"my\.yaml:\d+:\d+: unknown role 'markr' \(did you mean 'marker'\?\)"
    assert re.match(pattern, str(info.value))


def test_every_command_line_option_is_in_the_readme_table() -> None:
    """Each option of each subcommand appears in a row of the README's *Command line* table."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    table = readme.split("## Command line")[1].split("\n## ")[0]
    subparsers = next(
        a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)
    )
    missing = []
    for name, sub in subparsers.choices.items():
        cells = [
            re.split(r"(?<!\\)\|", line)[1]
            for line in table.splitlines()
            if f"`rolecall {name}" in line
        ]
        assert cells, f"no row for rolecall {name}"
        for action in sub._actions:
            options = [o for o in action.option_strings if o not in ("-h", "--help")]
            written = (
                re.search(re.escape(o) + r"(?![\w-])", cell) for o in options for cell in cells
            )
            if options and not any(written):
                missing.append(f"rolecall {name} {options[-1]}")
    assert not missing, f"not in the README's command table: {missing}"
