"""The frame's split (``rolecall bench``'s evaluator / library / rest table) measures real calls.

The library's share is the calls an analysis makes, recorded and replayed alone: the recorder
must catch them all, replay must redo the same work, and the library must be left as it was.
"""

from __future__ import annotations

import random

import pytest
from rolecall.app.bench import floor
from rolecall.app.bench.frame import random_world
from rolecall.app.bench.table import Cell
from rolecall.rules.analyzer import DecisionState, analyze
from rolecall.rules.expr.library import FUNCTIONS
from rolecall.rules.playbook import load_playbook, parse_playbook


def test_recording_leaves_the_library_as_it_was_even_when_the_block_fails() -> None:
    before = dict(FUNCTIONS)
    sink: list[list[floor.Call]] = []
    with pytest.raises(RuntimeError), floor.recording(sink):
        assert FUNCTIONS["mark"] is not before["mark"]  # wrapped inside
        assert FUNCTIONS["map"] is before["map"]  # a special form: the evaluator's, untouched
        raise RuntimeError("the block failed")
    assert before == FUNCTIONS
    assert all(FUNCTIONS[name] is f for name, f in before.items())


def test_the_recorded_calls_are_the_analysis_library_calls_and_replay_redoes_them() -> None:
    sink: list[list[floor.Call]] = []
    with floor.recording(sink):
        recorder = load_playbook()
    plain = load_playbook()  # compiled outside: never records
    world = random_world(random.Random(3), "stop")
    sink.append([])
    a = analyze(recorder, world, state=DecisionState())
    calls = sink.pop()
    assert a.tasks == analyze(plain, world, state=DecisionState()).tasks  # the same analysis
    names = {f.name for f in FUNCTIONS.values() for impl, _, _ in calls if impl is f.impl}
    assert {"spread", "mark", "circle"} <= names  # the stop situation's library work
    assert sink == []
    sink.append([])
    analyze(plain, world, state=DecisionState())
    assert sink.pop() == []
    for impl, args, result in calls:  # replayed, each call gives what it gave in the analysis
        assert impl(*args) == result
    assert floor.replay(calls) > 0.0


def test_a_playbook_that_calls_no_library_function_has_no_library_share() -> None:
    text = """
name: arithmetic only
roles:
  defender: {color: "#1f77b4"}
  idle: {color: "#bcbd22"}
idle: idle
define:
  x: ball.pos.x * 0.5 - 1
situations:
  - name: all
    tasks:
      - role: defender
        at: (x, 0)
"""
    sink: list[list[floor.Call]] = []
    with floor.recording(sink):
        recorder = parse_playbook(text, filename="arith.yaml")
    sink.append([])
    a = analyze(recorder, random_world(random.Random(1), "stop"), state=DecisionState())
    assert [t.role for t in a.tasks] == ["defender"]
    assert sink.pop() == []


def test_too_few_frames_to_time_are_refused_at_the_door(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ValueError, match="warm-up"):
        floor.measure(frames=floor.WARMUP)
    with pytest.raises(SystemExit) as exit_:
        floor.main(["--frames", str(floor.WARMUP)])
    assert exit_.value.code == 2 and "--frames must be more than" in capsys.readouterr().err


def test_the_log_verdict_needs_every_team_at_the_goal_and_quotes_their_cells() -> None:
    def rows(ours: float, theirs: float) -> list[dict[str, Cell]]:
        return [
            {"analysis": "our team", "floor vs real time": ours},
            {"analysis": "their team", "floor vs real time": theirs},
        ]

    assert floor.reach_verdict(rows(40.0, 41.0)).endswith(
        "our team 40.0x, their team 41.0x: within reach."
    )
    assert floor.reach_verdict(rows(39.9, 80.0)).endswith(": out of reach.")
    assert "40x real time" in floor.reach_verdict(rows(1.0, 1.0))
