"""Definitions of the field alone are evaluated once per field, and every frame is charged and
answered exactly as if they were evaluated again (rules/statics.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from rolecall.rules import analyzer
from rolecall.rules.analyzer import DecisionState, _Frame, analyze
from rolecall.rules.expr.budget import WORK_LIMIT, Budget
from rolecall.rules.playbook import Playbook, load_playbook, parse_playbook
from rolecall.rules.statics import static_values
from rolecall.rules.testing.sampling import sample_frames
from rolecall.rules.world import DIVISION_A, DIVISION_B

ROOT = Path(__file__).resolve().parents[2]
OLD = ROOT / "tests" / "data" / "old_playbook.yaml"


def _without_statics(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(analyzer, "static_values", lambda playbook, field: None)


def _frame(book: Playbook, sample, statics: bool, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    with monkeypatch.context() as m:
        if not statics:
            _without_statics(m)
        frame = _Frame(book, sample.world, DecisionState(), sample.play)
        frame.run()
    return frame


def test_the_shipped_playbooks_field_definitions_are_the_shapes_and_sizes() -> None:
    book = load_playbook()
    assert {"r", "gap", "our_area", "their_band", "walls", "goals"} <= book.static_definitions
    assert "ball_circle" not in book.static_definitions  # reads the ball
    assert "keep_out" not in book.static_definitions  # reads rules_for and the ball


@pytest.mark.parametrize("path", [None, OLD])
def test_frames_charge_and_answer_as_if_every_definition_were_evaluated(
    path: Path | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    book = load_playbook(None if path is None else str(path))
    for sample in sample_frames(seed=5, per_command=2):
        cached = _frame(book, sample, True, monkeypatch)
        fresh = _frame(book, sample, False, monkeypatch)
        assert cached.scope.budget.used == fresh.scope.budget.used, sample.case
        assert cached.raw == fresh.raw and cached.keeper == fresh.keeper
        assert sorted(cached.scope) == sorted(fresh.scope)  # the same names known after
        assert [str(e) for e in cached.errors] == [str(e) for e in fresh.errors]


STATIC_RULES = """
roles: {a: {color: "#111111"}, idle: {color: "#222222"}}
idle: idle
define:
  posts: field.our_goal_posts + field.their_goal_posts
  wide: "map(range(200), to=(it * field.length / 200, 0))"
  burn: "map(range(1000), to=ball.pos.x + it)"
  bad: 1 / (field.length - field.length)
  uses_bad: bad + 1
situations:
  - name: all
    tasks:
      - role: a
        at: wide[3] if burn[0] >= 0 else posts[0]
"""


def test_a_frame_that_runs_out_of_work_fails_exactly_as_before(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """'burn' leaves less than 'wide' costs: the frame must stop with the same error."""
    book = parse_playbook(STATIC_RULES)
    assert {"posts", "wide", "bad", "uses_bad"} <= book.static_definitions
    sample = sample_frames(seed=1, per_command=1)[0]
    whole = _frame(book, sample, True, monkeypatch).scope.budget.used  # what a frame costs
    errors = set()
    for limit in (WORK_LIMIT, whole + 1, whole, whole - 1, *range(whole - 2000, whole, 97)):
        monkeypatch.setattr(analyzer, "Budget", lambda limit=limit: Budget(limit))
        got = [analyze(book, sample.world) for _ in range(2)]
        with monkeypatch.context() as m:
            _without_statics(m)
            want = analyze(book, sample.world)
        for a in got:
            assert [str(e) for e in a.errors] == [str(e) for e in want.errors]
            assert a.tasks == want.tasks
        errors |= {str(e).split(" did ")[0] for e in want.errors}
    # the sweep ran out in the dynamic definition, in the static one, and not at all
    assert any("'burn'" in e for e in errors) and any("'wide'" in e for e in errors)


def test_a_failing_field_definition_fails_every_frame_with_its_message() -> None:
    book = parse_playbook(
        STATIC_RULES.replace("at: wide[3] if burn[0] >= 0 else posts[0]", "at: (uses_bad, 0)")
    )
    values = static_values(book, DIVISION_B)
    assert values["bad"] is None and values["uses_bad"] is None
    assert values["posts"] is not None and values["posts"].value[0] == DIVISION_B.our_goal_posts[0]
    world = sample_frames(seed=1, per_command=1, divisions=["division_b"])[0].world
    for _ in range(2):
        errors = [str(e) for e in analyze(book, world).errors]
        assert errors == ["<editor>:8:10: division by zero (in situation 'all', task 1 (a))"]


def test_values_are_kept_per_field() -> None:
    book = load_playbook()
    a, b = static_values(book, DIVISION_A), static_values(book, DIVISION_B)
    assert a is static_values(book, DIVISION_A)  # once per field
    assert a["gap"] is not None and b["gap"] is not None
    our_a, our_b = a["our_area"], b["our_area"]
    assert our_a is not None and our_b is not None and our_a.value != our_b.value
