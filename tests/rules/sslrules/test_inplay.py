"""Ball in play: the set piece's rules hold until the ball moves 5 cm or the timeout passes."""

from __future__ import annotations

from dataclasses import replace

import pytest
from rolecall.rules import (
    DIVISION_A,
    DIVISION_B,
    Ball,
    Planner,
    RuleError,
    Vec,
    World,
    parse_playbook,
    parse_scenario,
)
from rolecall.rules.sslrules.inplay import BallInPlay, PlayState
from rolecall.rules.testing.check import play_states


def at(referee: str, ball: tuple[float, float] = (0.0, 0.0), field=DIVISION_B) -> World:  # type: ignore[no-untyped-def]
    return World(field=field, referee=referee, ball=Ball(Vec(*ball)))


def run(frames: list[tuple[float, World]]) -> list[PlayState]:
    tracker = BallInPlay()
    return [tracker.update(w, t) for t, w in frames]


def test_force_start_is_in_play_at_once() -> None:
    (s,) = run([(0.0, at("force_start"))])
    assert s.in_play and s.reason == "force start"


def test_kick_off_positions_hold_after_the_normal_start_until_the_ball_moves() -> None:
    states = run(
        [
            (0.0, at("prepare_kickoff_them")),
            (1.0, at("normal_start")),
            (2.0, at("normal_start", (0.04, 0.0))),  # 4 cm: not yet
            (2.1, at("normal_start", (0.06, 0.0))),  # 6 cm: in play
            (2.2, at("normal_start", (0.0, 0.0))),  # and it stays in play
        ]
    )
    assert [s.rules_for for s in states] == [
        "prepare_kickoff_them",
        "prepare_kickoff_them",
        "prepare_kickoff_them",
        None,
        None,
    ]
    assert [s.started for s in states[:2]] == [False, True]
    assert states[3].reason == "ball moved 0.06 m"


def test_kick_off_in_play_after_ten_seconds() -> None:
    states = run(
        [
            (0.0, at("prepare_kickoff_us")),
            (5.0, at("normal_start")),
            (14.9, at("normal_start")),
            (15.0, at("normal_start")),
        ]
    )
    assert [s.in_play for s in states] == [False, False, False, True]
    assert states[-1].reason == "10 s passed"


@pytest.mark.parametrize(("field", "timeout"), [(DIVISION_A, 5.0), (DIVISION_B, 10.0)])
def test_free_kick_timeout_by_division(field, timeout: float) -> None:  # type: ignore[no-untyped-def]
    states = run(
        [
            (0.0, at("direct_free_them", (1.0, 1.0), field)),
            (timeout - 0.1, at("direct_free_them", (1.0, 1.0), field)),
            (timeout, at("direct_free_them", (1.0, 1.0), field)),
        ]
    )
    assert [s.in_play for s in states] == [False, False, True]


def test_a_penalty_waits_for_the_ball_however_long() -> None:
    states = run(
        [
            (0.0, at("prepare_penalty_them", (1.5, 0.0))),
            (1.0, at("normal_start", (1.5, 0.0))),
            (60.0, at("normal_start", (1.5, 0.0))),
            (61.0, at("normal_start", (1.4, 0.0))),
        ]
    )
    assert [s.rules_for for s in states] == ["prepare_penalty_them"] * 3 + [None]


def test_a_normal_start_without_a_kick_off_is_in_play_and_stop_never_is() -> None:
    assert run([(0.0, at("normal_start"))])[0].in_play
    states = run([(0.0, at("stop")), (100.0, at("stop", (3.0, 0.0)))])
    assert [s.rules_for for s in states] == ["stop", "stop"]


def test_a_new_command_starts_over_and_time_going_back_restarts() -> None:
    tracker = BallInPlay()
    tracker.update(at("prepare_kickoff_them"), 0.0)
    assert tracker.update(at("normal_start"), 1.0).rules_for == "prepare_kickoff_them"
    # a scrub back to before the kick-off: the tracker forgets it, as if starting here
    assert tracker.update(at("normal_start"), 0.5).in_play
    tracker.update(at("direct_free_us", (1.0, 0.0)), 2.0)
    assert tracker.update(at("direct_free_us", (1.2, 0.0)), 2.1).in_play
    assert tracker.update(at("stop", (1.2, 0.0)), 2.2).rules_for == "stop"


def test_a_frame_may_state_it() -> None:
    tracker = BallInPlay()
    tracker.update(at("direct_free_them", (1.0, 1.0)), 0.0)
    s = tracker.update(at("direct_free_them", (1.0, 1.0)), 0.1, ball_in_play=True)
    assert s.in_play and s.reason == "stated by the scenario"
    with pytest.raises(ValueError, match="only a free kick"):
        BallInPlay().update(at("stop"), 0.0, ball_in_play=True)
    with pytest.raises(ValueError, match="prepare_kickoff"):
        BallInPlay().update(at("normal_start"), 0.0, ball_in_play=False)


def test_the_state_of_a_world_seen_alone() -> None:
    assert PlayState.of("direct_free_them").rules_for == "direct_free_them"
    assert PlayState.of("direct_free_them", ball_in_play=True).in_play
    assert PlayState.of("normal_start").in_play
    assert PlayState.of("prepare_penalty_us").mirrored().rules_for == "prepare_penalty_them"
    with pytest.raises(ValueError):
        PlayState.of("prepare_kickoff_us", ball_in_play=True)


SEQ = """
field: division_b
frames:
  - t: 0
    referee: prepare_kickoff_them
    ball: [0, 0]
  - t: 1
    referee: normal_start
  - t: 2
    ball: [0.3, 0]
  - t: 3
    referee: direct_free_us
    ball: [1, 1]
    ball_in_play: true
"""


def test_scenarios_track_it_through_keyframes_and_may_state_it() -> None:
    states = play_states(parse_scenario(SEQ, filename="seq.yaml"))
    assert [s.rules_for for s in states] == [
        "prepare_kickoff_them",
        "prepare_kickoff_them",
        None,
        None,
    ]
    one = parse_scenario("referee: direct_free_them\nball: [1, 1]\nball_in_play: true\n")
    assert one.ball_in_play is True and play_states(one)[0].in_play
    assert (
        play_states(parse_scenario("referee: direct_free_them\n"))[0].rules_for
        == "direct_free_them"
    )


def test_a_statement_that_contradicts_the_command_is_a_located_load_error() -> None:
    with pytest.raises(RuleError) as info:
        parse_scenario("referee: stop\nball_in_play: true\n", filename="s.yaml")
    assert str(info.value).startswith("s.yaml:2:") and "only a free kick" in str(info.value)
    bad = "frames:\n  - t: 0\n    referee: stop\n  - t: 1\n    referee: normal_start\n"
    bad += "    ball_in_play: false\n"
    with pytest.raises(RuleError) as info:
        parse_scenario(bad, filename="seq.yaml")
    assert str(info.value).startswith("seq.yaml:6:") and "prepare_kickoff" in str(info.value)
    # after a kick-off, the normal start may say the ball has not moved yet
    fine = SEQ.replace("    ball_in_play: true", "    ball_in_play: false").replace(
        "direct_free_us", "normal_start"
    )
    assert play_states(parse_scenario(fine))[-1].rules_for == "prepare_kickoff_them"
    with pytest.raises(RuleError, match="must be true or false"):
        parse_scenario("referee: stop\nball_in_play: maybe\n")


PLAYBOOK = """
roles:
  waiter: {color: "#111111"}
  idle: {color: "#222222"}
idle: idle
situations:
  - name: wait
    when: rules_for == 'prepare_kickoff_them'
    tasks: [{role: waiter, at: "(-1, 0)"}]
  - name: taken
    when: referee == 'direct_free_them' and ball_in_play
    tasks: [{role: waiter, at: "(-2, 0)"}]
  - name: play
    tasks: []
"""


def test_expressions_read_ball_in_play_and_rules_for() -> None:
    pb = parse_playbook(PLAYBOOK)
    w = replace(at("normal_start"), us=replace(at("x").us))
    pending = PlayState("normal_start", "prepare_kickoff_them", True)
    assert Planner(pb).step(w, play=pending).situation == "wait"
    assert Planner(pb).step(w).situation == "play"
    fk = at("direct_free_them", (1.0, 1.0))
    assert Planner(pb).step(fk).situation == "play"
    assert (
        Planner(pb).step(fk, play=PlayState.of("direct_free_them", ball_in_play=True)).situation
        == "taken"
    )
    # the other team's planner sees the state from its side
    them = Planner(pb, team="them").step(
        at("normal_start"), play=PlayState("normal_start", "prepare_kickoff_us", True)
    )
    assert them.situation == "wait"
