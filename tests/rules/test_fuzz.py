"""Fuzzing the loaders and the expression language: nothing but RuleError, never a hang.

Hypothesis feeds the YAML loader, the playbook loader, the scenario loader and the expression
compiler and evaluator with broken, mutated and generated input. Whatever comes in, the only
exception that may come out is :class:`RuleError` (with a location where there is one), every
evaluation stays inside the frame's work budget, and memory does not run away. The campaign
here is sized for CI (well under a minute); ``python tests/rules/fuzz_long.py`` runs the same checks
with many more inputs and prints the figures.
"""

from __future__ import annotations

import random
import resource
import string
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rolecall.rules import Planner, RuleError, World, parse_playbook, parse_scenario
from rolecall.rules.errors import EvalError, Location
from rolecall.rules.expr import compile_expr
from rolecall.rules.expr.budget import Budget
from rolecall.rules.expr.library import FUNCTIONS
from rolecall.rules.expr.scopes import BudgetScope
from rolecall.rules.geometry import Vec
from rolecall.rules.playbook import default_playbook_text
from rolecall.rules.world import DIVISION_A, WORLD_NAMES, Ball, Robot, Team
from rolecall.rules.yamlsrc import parse_yaml

ROOT = Path(__file__).resolve().parents[2]
SCENARIO_TEXTS = [p.read_text() for p in sorted((ROOT / "static" / "scenarios").glob("*.yaml"))]
PLAYBOOK_TEXT = default_playbook_text()
LOC = Location("fuzz.yaml", 3, 7)
FAST = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)


def world() -> World:
    us = Team("yellow", 0, tuple(Robot(i, Vec(-0.5 * i - 1, 0.3 * i - 1.5)) for i in range(11)))
    them = Team("blue", 0, tuple(Robot(i, Vec(0.5 * i + 1, 1.5 - 0.3 * i)) for i in range(11)))
    return World(field=DIVISION_A, us=us, them=them, ball=Ball(Vec(0.4, -0.2)))


WORLD = world()


# --- the properties: what every input must satisfy --------------------------------------------


def only_rule_errors(fn: Callable[[], Any]) -> str:
    """Runs ``fn``; returns ``ok`` or ``error`` (a RuleError), letting anything else fail."""
    try:
        fn()
    except RuleError as exc:
        assert exc.message, "an error always says what is wrong"
        return "error"
    return "ok"


def check_yaml(text: str) -> str:
    return only_rule_errors(lambda: parse_yaml(text, filename="fuzz.yaml"))


def check_playbook(text: str) -> str:
    """Loads ``text``; if it loads, runs a frame for both teams (run-time errors collected)."""

    def run() -> None:
        pb = parse_playbook(text, filename="fuzz.yaml")
        for team in ("us", "them"):
            frame = Planner(pb, team=team).step(WORLD)
            assert all(isinstance(e, RuleError) and e.message for e in frame.errors)

    return only_rule_errors(run)


def check_scenario(text: str) -> str:
    return only_rule_errors(lambda: parse_scenario(text, filename="fuzz.yaml"))


NAMES = frozenset(WORLD_NAMES) | {"xs", "s", "it"}


def check_expression(text: str) -> str:
    """Compiles ``text``; if it compiles, evaluates it inside a bounded budget."""

    def run() -> None:
        e = compile_expr(text, location=LOC, names=NAMES)
        budget = Budget()
        scope = BudgetScope(
            {**WORLD.expression_names(), "xs": list(range(50)), "s": "abc", "it": 3}, budget
        )
        try:
            e(scope)
        except EvalError as exc:
            assert exc.location is not None, "a run-time error points at the expression"
            raise
        assert budget.left >= 0 or budget.exhausted

    return only_rule_errors(run)


# --- the inputs --------------------------------------------------------------------------------


def mutate(text: str, rng: random.Random, edits: int) -> str:
    """``text`` with ``edits`` random edits: characters, tokens or whole lines."""
    pieces = [
        "",
        " ",
        "  ",
        "\n",
        "\t",
        ":",
        ": ",
        "-",
        "- ",
        "[",
        "]",
        "{",
        "}",
        "(",
        ")",
        ",",
        "'",
        '"',
        "#",
        "&a",
        "*a",
        "!!python/object/apply:os.system",
        "!!binary",
        "<<: ",
        "~",
        "1e400",
        "9" * 5000,
        "-1",
        "0",
        "nan",
        ".inf",
        "\x07",
        "\u00e9",
        "=",
        "==",
        "it",
        "__class__",
        "referee",
        "ball.pos",
        "range(1000)",
        "sorted(",
        "for_each: ",
        "rank: ",
        "choose: ",
        "when: ",
        "at: ",
        "tasks: []",
        "\u200b",
        "\ufeff",
    ]
    out = text
    for _ in range(edits):
        kind = rng.randrange(5)
        if not out:
            out = rng.choice(pieces)
            continue
        i = rng.randrange(len(out) + 1)
        if kind == 0:  # insert a token
            out = out[:i] + rng.choice(pieces) + out[i:]
        elif kind == 1:  # delete a span
            j = min(len(out), i + rng.randrange(1, 40))
            out = out[:i] + out[j:]
        elif kind == 2:  # replace one character
            out = out[:i] + rng.choice(string.printable) + out[i + 1 :]
        else:  # duplicate, drop or move a line
            lines = out.split("\n")
            a = rng.randrange(len(lines))
            if kind == 3:
                lines.insert(rng.randrange(len(lines) + 1), lines[a])
            else:
                lines.pop(a)
            out = "\n".join(lines)
    return out


def mutations(base: list[str] | str, most: int = 6) -> st.SearchStrategy[str]:
    texts = [base] if isinstance(base, str) else base
    return st.builds(
        lambda t, seed, n: mutate(t, random.Random(seed), n),
        st.sampled_from(texts),
        st.integers(0, 2**32 - 1),
        st.integers(1, most),
    )


YAML_ALPHABET = st.sampled_from(list(" \n\t-:[]{},'\"#&*!|>?%@`~.0123456789abcxyz_=<\\\x07é"))
yaml_soup = st.text(YAML_ALPHABET, max_size=200)

ATOMS = [
    "1",
    "0",
    "-2.5",
    "1e308",
    "10 ** 64",
    "true",
    "false",
    "none",
    "'stop'",
    "''",
    "(1, 2)",
    "[1, 2, 3]",
    "[]",
    "xs",
    "s",
    "it",
    "ball",
    "ball.pos",
    "ball.pos.x",
    "us.robots",
    "them.field_players",
    "field",
    "field.our_goal",
    "referee",
    "placement",
    "range(1000)",
]
BINARY = [
    "+",
    "-",
    "*",
    "/",
    "//",
    "%",
    "**",
    "==",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "and",
    "or",
    "in",
    "not in",
]


def _call(f: str, args: list[str]) -> str:
    spec = FUNCTIONS[f]
    lazy = [p.name for p in spec.params if p.lazy]
    extra = [f"{name}={args[-1]}" for name in lazy[:1]] if lazy and args else []
    return f"{f}({', '.join(args[:2] + extra)})"


def expressions() -> st.SearchStrategy[str]:
    """Well-formed expressions of the language (types mixed at random, so many fail)."""
    return st.recursive(
        st.sampled_from(ATOMS),
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from(BINARY), inner).map(
                lambda t: f"({t[0]} {t[1]} {t[2]})"
            ),
            st.tuples(st.sampled_from(["-", "not "]), inner).map(lambda t: f"{t[0]}{t[1]}"),
            st.tuples(inner, inner).map(lambda t: f"{t[0]}[{t[1]}]"),
            st.tuples(inner, inner, inner).map(lambda t: f"({t[0]} if {t[1]} else {t[2]})"),
            st.tuples(inner, st.sampled_from(["x", "y", "pos", "id", "robots", "count"])).map(
                lambda t: f"{t[0]}.{t[1]}"
            ),
            st.tuples(st.sampled_from(sorted(FUNCTIONS)), st.lists(inner, max_size=3)).map(
                lambda t: _call(*t)
            ),
            st.lists(inner, max_size=4).map(lambda xs: "[" + ", ".join(xs) + "]"),
        ),
        max_leaves=12,
    )


TOKENS = (
    ATOMS
    + BINARY
    + sorted(FUNCTIONS)
    + list("()[],.:=")
    + [
        "lambda",
        "import",
        "__class__",
        "_x",
        "it",
        "by=",
        "where=",
        "to=",
        "'",
        '"',
        "\\",
        "\n",
        "**",
        "@",
        "~",
        "{",
        "}",
        "f'",
        "b'x'",
        "1j",
        "...",
        ":=",
        "yield",
        "await",
        "\u00e9",
    ]
)
token_soup = st.lists(st.sampled_from(TOKENS), max_size=30).map(" ".join)


# --- the campaign ------------------------------------------------------------------------------


@pytest.fixture(scope="module", autouse=True)
def memory_stays_bounded() -> Any:
    """The whole module's inputs together may not make the process grow by 500 MB."""
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    yield
    grown_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kb < 500_000, f"the fuzz inputs grew the process by {grown_kb / 1000:.0f} MB"


@FAST
@given(yaml_soup)
def test_yaml_soup_is_yaml_or_a_rule_error(text: str) -> None:
    check_yaml(text)


@FAST
@given(mutations([*SCENARIO_TEXTS, PLAYBOOK_TEXT], most=10))
def test_mutated_yaml_is_yaml_or_a_rule_error(text: str) -> None:
    check_yaml(text)


@settings(FAST, max_examples=60)
@given(mutations(PLAYBOOK_TEXT))
def test_mutated_playbooks_load_and_run_or_give_a_rule_error(text: str) -> None:
    check_playbook(text)


@FAST
@given(mutations(SCENARIO_TEXTS, most=8))
def test_mutated_scenarios_load_or_give_a_rule_error(text: str) -> None:
    check_scenario(text)


@settings(FAST, max_examples=300)
@given(expressions())
def test_generated_expressions_evaluate_or_give_a_rule_error(text: str) -> None:
    check_expression(text)


@settings(FAST, max_examples=300)
@given(token_soup)
def test_token_soup_is_an_expression_or_a_rule_error(text: str) -> None:
    check_expression(text)


@FAST
@given(st.text(max_size=60))
def test_any_text_is_an_expression_or_a_rule_error(text: str) -> None:
    check_expression(text)


def test_the_mutation_campaign_reaches_both_outcomes() -> None:
    """The fuzzer is not just feeding errors: some mutated playbooks still load and run."""
    rng = random.Random(1)
    outcomes = {check_playbook(mutate(PLAYBOOK_TEXT, rng, 1)) for _ in range(40)}
    assert outcomes == {"ok", "error"}


# --- sandbox escapes: every way out that we know of is refused -----------------------------------

ESCAPES = [
    "__import__('os')",
    "__import__('os').system('echo pwned')",
    "__builtins__",
    "__builtins__['eval']('1')",
    "eval('1 + 1')",
    "exec('x = 1')",
    "compile('1', 'x', 'eval')",
    "open('/etc/passwd')",
    "getattr(ball, 'pos')",
    "setattr(ball, 'pos', 1)",
    "globals()",
    "locals()",
    "vars(ball)",
    "dir(ball)",
    "type(ball)",
    "breakpoint()",
    "help()",
    "input()",
    "print(1)",
    "().__class__",
    "().__class__.__bases__[0].__subclasses__()",
    "[].__class__.__mro__",
    "''.__class__.__mro__[1].__subclasses__()",
    "ball.__class__",
    "ball.__dict__",
    "ball.pos.__class__.__bases__",
    "ball.pos._asdict()",
    "ball.pos._replace(x=1)",
    "ball.pos.__getitem__(0)",
    "field.__dataclass_fields__",
    "field.contains(ball.pos)",
    "field.clamp",
    "us.robot(1)",
    "us.mirrored()",
    "us.all_robots[0].mirrored",
    "us._available",
    "us.__init__",
    "ball.pos.x.real",
    "ball.pos.x.__class__",
    "referee.upper()",
    "referee.__len__",
    "'{0.__class__}'.format(ball)",
    "f'{ball.__class__}'",
    "xs['__class__']",
    "xs.__getitem__",
    "(lambda: 1)()",
    "[x for x in xs]",
    "{x: 1 for x in xs}",
    "(x := 1)",
    "import os",
    "from os import system",
    "\uff3f\uff3fimport\uff3f\uff3f('os')",  # fullwidth underscores: Python reads __import__
    "ball.\uff3f\uff3fclass\uff3f\uff3f",
    "min(xs, by=it.__class__)",
    "sorted(xs, by=__import__('os'))",
    "map(xs, to=it.__class__.__bases__)",
    "filter(us.robots, where=it.__dict__)",
    "min(**{'a': 1})",
    "max(*xs)",
    "abs.__code__",
    "len.__self__",
    "FUNCTIONS",
    "Vec(1, 2)",
    "math.pi",
    "os",
    "sys.modules",
    "true.__class__.__subclasses__()",
    "none.__class__",
    "yield 1",
    "await ball",
    "ball.pos @ ball.pos",
    "b'\\x00'",
]


@pytest.mark.parametrize("text", ESCAPES)
def test_every_known_escape_is_refused(text: str) -> None:
    """Each attempt is a RuleError at load or at run time: no code runs, no object leaks."""
    scope = {**WORLD.expression_names(), "xs": [1, 2], "it": 1}
    with pytest.raises(RuleError) as info:
        compile_expr(text, location=LOC, names=NAMES)(scope)
    assert info.value.message and info.value.location is not None


def test_there_are_more_escape_attempts_than_the_probe_tried() -> None:
    assert len(ESCAPES) >= 44 and len(set(ESCAPES)) == len(ESCAPES)
