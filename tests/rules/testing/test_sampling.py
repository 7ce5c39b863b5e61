"""Random legal worlds: every command, both divisions, the rulebook obeyed by the opponents."""

from __future__ import annotations

import itertools

import pytest
from rolecall.rules import REFEREE_COMMANDS
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import Target, check
from rolecall.rules.testing.sampling import cases, penalty_mark, sample_frames, sample_worlds
from rolecall.rules.world import BALL_RADIUS, ROBOT_RADIUS

SAMPLES = sample_frames(seed=5, per_command=6)


def test_the_same_seed_gives_the_same_worlds_and_more_keeps_the_first() -> None:
    again = sample_frames(seed=5, per_command=6)
    assert [s.world for s in again] == [s.world for s in SAMPLES]
    more = sample_frames(seed=5, per_command=7)
    for division in ("division_a", "division_b"):
        first = [s.world for s in SAMPLES if (s.case, s.division) == ("stop", division)]
        longer = [s.world for s in more if (s.case, s.division) == ("stop", division)]
        assert len(first) == 6 and longer[:6] == first
    assert [s.world for s in sample_frames(seed=6, per_command=6)] != [s.world for s in SAMPLES]


def test_every_command_and_division_is_sampled() -> None:
    worlds = sample_worlds(seed=1, per_command=3)
    assert len(worlds) == len(REFEREE_COMMANDS) * 2 * 3
    assert {(w.field.name, w.referee) for w in worlds} == set(
        itertools.product(("division_a", "division_b"), REFEREE_COMMANDS)
    )
    labels = {c.label for c in cases()}
    assert "normal_start after prepare_kickoff_them" in labels
    assert "direct_free_them (ball in play)" in labels
    assert {s.case for s in SAMPLES} == labels
    only_b = sample_worlds(seed=1, per_command=2, divisions=["division_b"], commands=["stop"])
    assert [w.field.name for w in only_b] == ["division_b"] * 2
    with pytest.raises(ValueError, match="unknown division 'division_c'"):
        sample_worlds(divisions=["division_c"])


def test_the_opponents_stand_where_the_rulebook_lets_them() -> None:
    for s in SAMPLES:
        them_world = s.world.mirrored()
        their_play = s.play.mirrored()
        targets = [
            Target(r.pos, r.id, f"them{r.id}", r.id == them_world.us.keeper_id)
            for r in them_world.us.robots
        ]
        if their_play.rules_for == "halt":
            continue  # at halt nobody moves: where they stand is where they stand
        vs = check(them_world, targets, their_play)
        assert vs == [], (s.case, s.division, [v.message for v in vs])


def test_nobody_overlaps_and_nobody_touches_the_ball() -> None:
    for s in SAMPLES:
        robots = s.world.us.robots + s.world.them.robots
        for a, b in itertools.combinations(robots, 2):
            assert a.pos.dist(b.pos) >= 2 * ROBOT_RADIUS
        for r in robots:
            assert r.pos.dist(s.world.ball.pos) >= ROBOT_RADIUS + BALL_RADIUS


def test_our_robots_obey_the_rules_that_always_hold() -> None:
    in_play = PlayState.of("normal_start")
    for s in SAMPLES:
        targets = [Target(r.pos, r.id, None, r.id == 0) for r in s.world.us.robots]
        assert check(s.world, targets, in_play, spacing=False) == [], s.case


def test_the_ball_is_where_the_command_puts_it() -> None:
    for s in SAMPLES:
        w, f = s.world, s.world.field
        positions = s.play.rules_for or s.case.split(" ")[0]
        if "kickoff" in positions:
            assert w.ball.pos == (0.0, 0.0)
        elif positions == "prepare_penalty_them":  # 8 m (A) or 6 m (B) from our goal
            assert w.ball.pos == penalty_mark(f, ours=False)
            assert w.ball.pos.x == {"division_a": 2.0, "division_b": 1.5}[f.name]
        elif positions == "prepare_penalty_us":
            assert w.ball.pos == penalty_mark(f, ours=True)
        elif "free" in positions:
            p = w.ball.pos
            assert abs(p.x) <= f.half_length - 0.2 and abs(p.y) <= f.half_width - 0.2
        if positions.startswith("ball_placement"):
            assert w.placement is not None
        else:
            assert w.placement is None


def test_teams_are_full_or_short_of_a_card_or_two() -> None:
    counts = {(s.division, len(s.world.us.robots)) for s in SAMPLES}
    assert ("division_a", 11) in counts and ("division_b", 6) in counts
    assert all(n >= (9 if d == "division_a" else 4) for d, n in counts)
