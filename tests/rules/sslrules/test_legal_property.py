"""The shipped playbook breaks no SSL rule on random legal worlds (judged before legalisation),
sends no robot into an opponent (no target within 0.20 m of one, before legalisation or after)
and picks no odd point (behind our goal line, outside the lines away from the ball).

Thousands of worlds per division from :mod:`rules.testing.sampling` (every referee command, the
normal
start after each kick-off and penalty, free kicks already taken; a fixed seed), for both teams'
analyzers, plus hypothesis searching for a world that breaks it: our robots anywhere the
always-rules allow, including the edge cases hypothesis favours.
"""

from __future__ import annotations

import itertools
import random
from collections import Counter
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rolecall.rules import Planner, Robot, Vec, World, load_playbook
from rolecall.rules.sslrules.inplay import PlayState
from rolecall.rules.sslrules.rulebook import FIELD, SPACING, zones
from rolecall.rules.testing.oddities import oddities
from rolecall.rules.testing.sampling import DIVISIONS, Sample, cases, sample_frame, sample_frames
from rolecall.rules.world import BALL_RADIUS, FIELD_PRESETS, ROBOT_RADIUS

SEED = 20260709
PER_CASE = 70  # x 24 cases = 1,680 worlds per division, judged for both teams

PLAYBOOK = load_playbook()
SAMPLES = sample_frames(SEED, PER_CASE)


def _judge(s: Sample, team: str) -> list[str]:
    frame = Planner(PLAYBOOK, team=team).step(s.world, play=s.play)
    problems = [f"{s.division} {s.case} ({team}): {v.message}" for v in frame.violations]
    problems += [f"{s.division} {s.case} ({team}): rule error {e}" for e in frame.errors]
    # Clear of opponents by construction (not by the safety net), and no odd points.
    problems += [f"{s.division} {s.case} ({team}): blocked {v.message}" for v in frame.blocked]
    problems += [f"{s.division} {s.case} ({team}): {o}" for o in oddities(s.world, frame)]
    return problems


def test_thousands_of_worlds_per_division_every_command() -> None:
    per_division = Counter(s.division for s in SAMPLES)
    assert per_division == {d: PER_CASE * len(cases()) for d in DIVISIONS}
    assert {s.case for s in SAMPLES} == {c.label for c in cases()}


@pytest.mark.parametrize("team", ["us", "them"])
@pytest.mark.parametrize("division", DIVISIONS)
def test_the_shipped_playbook_breaks_no_rule_on_random_legal_worlds(
    division: str, team: str
) -> None:
    problems = [p for s in SAMPLES if s.division == division for p in _judge(s, team)]
    assert problems == [], f"{len(problems)} violations, e.g. " + "\n".join(problems[:10])


@st.composite
def worlds(draw: st.DrawFn) -> tuple[World, PlayState, str]:
    """A sampled world whose own robots hypothesis places anywhere the always-rules allow."""
    division = draw(st.sampled_from(DIVISIONS))
    case = draw(st.sampled_from(cases()))
    seed = draw(st.integers(0, 2**32 - 1))
    sample = sample_frame(seed, division, case)
    f = FIELD_PRESETS[division]
    hx = f.half_length + f.boundary - ROBOT_RADIUS
    hy = f.half_width + f.boundary - ROBOT_RADIUS
    n = draw(st.integers(1, f.max_robots - 1))
    always = [
        z
        for z in zones(sample.world, PlayState.of("normal_start"))
        if FIELD in z.who and z.robot is None
    ]
    keeper = sample.world.us.keeper
    taken = [r.pos for r in sample.world.them.robots] + ([keeper.pos] if keeper else [])
    robots = [keeper] if keeper else []
    for i in range(1, n + 1):
        p = Vec(
            draw(st.floats(-hx, hx, allow_nan=False)), draw(st.floats(-hy, hy, allow_nan=False))
        )
        clear = all(p.dist(q) >= SPACING for q in taken)
        clear = clear and p.dist(sample.world.ball.pos) >= ROBOT_RADIUS + BALL_RADIUS
        if clear and not any(z.contains(p) for z in always):
            robots.append(Robot(i, p))
            taken.append(p)
    us = replace(sample.world.us, all_robots=tuple(r for r in robots if r is not None))
    return replace(sample.world, us=us), sample.play, f"{division} {sample.case}"


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,  # the same examples every run, in CI too
    suppress_health_check=[HealthCheck.too_slow],
)
@given(worlds())
def test_hypothesis_finds_no_world_where_the_shipped_playbook_breaks_a_rule(
    case: tuple[World, PlayState, str],
) -> None:
    world, play, label = case
    frame = Planner(PLAYBOOK).step(world, play=play)
    assert frame.errors == [], (label, [str(e) for e in frame.errors])
    assert frame.violations == [], (label, [v.message for v in frame.violations])
    assert frame.unresolved == []
    assert frame.blocked == [], (label, [v.message for v in frame.blocked])
    assert oddities(world, frame) == [], label


def test_the_old_playbook_fails_the_same_test() -> None:
    """The property is not vacuous: the playbook before the rulebook breaks it at once."""
    from tests.conftest import ROOT

    old = load_playbook(ROOT / "tests" / "data" / "old_playbook.yaml")
    rng = random.Random(SEED)
    some = rng.sample(SAMPLES, 200)
    broken = Counter(
        v.rule for s in some for v in Planner(old).step(s.world, play=s.play).violations
    )
    assert broken["ball_distance"] and broken["our_defense_area"] and broken["robot_overlap"]
    assert broken["keeper_on_line"] or broken["placement_corridor"]


def test_every_sampled_keeper_and_field_player_is_judged() -> None:
    """Nobody escapes the judgement: every available robot has a target or a holding spot."""
    for s in itertools.islice(SAMPLES, 0, None, 37):
        frame = Planner(PLAYBOOK).step(s.world, play=s.play)
        judged = set(frame.targets) | set(frame.holding)
        assert judged == {r.id for r in s.world.us.robots}, s.case
