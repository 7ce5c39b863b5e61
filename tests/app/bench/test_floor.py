"""The frame's split (``rolecall bench``'s evaluator / library / rest table) measures real calls.

The library's share is the calls an analysis makes, recorded and replayed alone: the recorder
must catch them all, replay must redo the same work, and the library must be left as it was.
"""

from __future__ import annotations

import random
import sys
from collections.abc import Callable
from functools import partial
from types import FrameType

import pytest
from rolecall.app.bench import floor
from rolecall.app.bench.frame import random_world
from rolecall.app.bench.table import Cell
from rolecall.rules.analyzer import DecisionState, analyze
from rolecall.rules.expr.library import FUNCTIONS
from rolecall.rules.planner import Planner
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


def _library_calls(run: Callable[[], object]) -> list[str]:
    """The library functions ``run`` calls from outside the library, in order, as the
    interpreter sees them (``sys.setprofile``): independent of the recorder's wrappers. The
    special forms (map, filter, ...) are the evaluator's: the calls their items make count."""
    codes = {
        f.impl.__code__: name for name, f in FUNCTIONS.items() if not any(p.lazy for p in f.params)
    }
    seen: list[str] = []
    depth = [0]  # inside a library function: its own calls of others are its work

    def profile(frame: FrameType, event: str, arg: object) -> None:
        name = codes.get(frame.f_code)
        if name is None:
            return
        if event == "call":
            if depth[0] == 0:
                seen.append(name)
            depth[0] += 1
        elif event == "return":
            depth[0] -= 1

    sys.setprofile(profile)
    try:
        run()
    finally:
        sys.setprofile(None)
    return seen


def test_the_recorder_catches_every_library_call_the_analysis_makes() -> None:
    recorder, sink = floor.recording_playbook(None)
    plain = load_playbook()  # compiled outside: never records
    names = {f.impl: name for name, f in FUNCTIONS.items()}
    for seed, referee in enumerate(("stop", "direct_free_them", "normal_start")):
        world = random_world(random.Random(seed), referee)
        # the field's static definitions are evaluated once per playbook: both warmed first
        analyze(plain, world, state=DecisionState())
        floor.record(Planner(recorder), sink, [(world, None)])
        seen = _library_calls(partial(analyze, plain, world, state=DecisionState()))
        (calls,) = floor.record(Planner(recorder), sink, [(world, None)])
        recorded = [names[impl] for impl, _, _ in calls]
        assert recorded == seen, referee
        assert {"spread", "mark", "circle"} <= set(recorded)
        assert sink == []
    assert floor.record(Planner(plain), sink, [(world, None)]) == [[]]  # never wrapped


def test_replay_redoes_each_call_and_gives_what_the_analysis_got() -> None:
    recorder, sink = floor.recording_playbook(None)
    world = random_world(random.Random(3), "stop")
    (calls,) = floor.record(Planner(recorder), sink, [(world, None)])
    for impl, args, result in calls:
        assert impl(*args) == result
    made: list[int] = []
    fake: list[floor.Call] = [(made.append, (k,), None) for k in range(5)]
    assert isinstance(floor.replay(fake), float) and made == [0, 1, 2, 3, 4]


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
