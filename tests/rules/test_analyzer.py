"""The game analyzer and the planner on real situations."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from rolecall.app.bench.frame import jitter, random_world
from rolecall.rules import (
    DIVISION_A,
    DIVISION_B,
    REFEREE_COMMANDS,
    Ball,
    DecisionState,
    Planner,
    Robot,
    Team,
    Vec,
    World,
    analyze,
    load_scenario,
    parse_playbook,
)
from rolecall.rules.expr.budget import WORK_LIMIT, WorkLimitError

from tests.conftest import SCENARIOS

RULES = """\
roles:
  ball_handler: {color: "#d62728"}
  marker: {color: "#9467bd"}
  defender: {color: "#1f77b4"}
  idle: {color: "#bcbd22"}
idle: idle
define:
  threats:
    rank: them.field_players
    by: dist(it, field.our_goal)
    margin: 0.3
  side:
    choose: {left: -ball.pos.y, right: ball.pos.y}
    margin: 0.2
  broken: 1 / (ball.pos.x - ball.pos.x)
situations:
  - name: broken_when
    when: broken > 1
    tasks: []
  - name: play
    tasks:
      - role: ball_handler
        at: ball.pos
      - role: marker
        for_each: threats[:2]
        at: toward(it.pos, field.our_goal, 0.3)
      - role: defender
        at: (0, broken)
      - role: defender
        at: defense_edge(ball.pos)
"""


def world(
    us: dict[int, tuple[float, float]],
    them: dict[int, tuple[float, float]],
    ball: tuple[float, float],
    referee: str = "normal_start",
    field=DIVISION_B,
) -> World:  # type: ignore[no-untyped-def]
    return World(
        field=field,
        referee=referee,
        us=Team("yellow", 0, tuple(Robot(i, Vec(*p)) for i, p in us.items())),
        them=Team("blue", 0, tuple(Robot(i, Vec(*p)) for i, p in them.items())),
        ball=Ball(Vec(*ball)),
    )


W = world(
    {0: (-4.3, 0), 1: (-1, 0), 2: (-2, 1), 3: (-2, -1), 4: (-3, 0)},
    {0: (4.3, 0), 1: (-1.5, 1.5), 2: (-2.5, -1.0), 3: (1, 1)},
    (-0.5, 0.2),
)


def test_runtime_error_is_reported_and_the_rest_still_runs() -> None:
    pb = parse_playbook(RULES, filename="coach.yaml")
    a = analyze(pb, W)
    assert a.situation == "play", "a failing when is reported and the next situation is tried"
    keys = [t.key for t in a.tasks]
    assert keys == ["ball_handler", "marker:2", "marker:1", "defender.2"]
    messages = [str(e) for e in a.errors]
    assert len(messages) == 1, "one root cause, used twice, is reported once per frame"
    assert "coach.yaml:" in messages[0] and "division by zero" in messages[0]
    assert "situation 'broken_when'" in messages[0]
    err = a.errors[0]
    assert err.location is not None and (err.location.line, err.location.column) == (15, 13), (
        "at the '/'"
    )


def test_for_each_keys_follow_the_opponent_not_the_rank() -> None:
    pb = parse_playbook(RULES)
    state = DecisionState()
    first = {t.key: t.point for t in analyze(pb, W, state=state).tasks}
    assert {"marker:1", "marker:2"} <= set(first)
    # Opponent 3 comes close to our goal: it takes a marker from the one further away.
    moved = replace(
        W,
        them=replace(
            W.them,
            all_robots=tuple(
                replace(r, pos=Vec(-3.5, 0.5)) if r.id == 3 else r for r in W.them.all_robots
            ),
        ),
    )
    keys = [t.key for t in analyze(pb, moved, state=state).tasks]
    assert "marker:3" in keys and "marker:2" in keys and "marker:1" not in keys


def test_threat_ranking_has_hysteresis() -> None:
    pb = parse_playbook(RULES)
    state = DecisionState()
    # two opponents almost equally far from our goal, the first ranked first
    base = world({0: (-4.3, 0), 1: (-1, 0), 2: (-2, 1)}, {1: (-2.0, 1.0), 2: (-2.0, -1.1)}, (0, 0))
    ranks = []
    for dy in (0.0, 0.05, 0.1, 0.15, 0.2, 1.0):  # opponent 1 drifts away
        w = replace(
            base,
            them=replace(
                base.them,
                all_robots=tuple(
                    replace(r, pos=Vec(-2.0, 1.0 + dy)) if r.id == 1 else r
                    for r in base.them.all_robots
                ),
            ),
        )
        ranks.append(analyze(pb, w, state=state).tasks[1].key)
    assert ranks[:5] == ["marker:1"] * 5, (
        "a lead smaller than the 0.3 m margin does not flip the ranking"
    )
    assert ranks[5] == "marker:2"


def test_a_millimetre_of_noise_never_flips_a_decision(playbook) -> None:  # type: ignore[no-untyped-def]
    state = DecisionState()
    rng = random.Random(3)
    ball_y = 0.0  # ball exactly on the centre line of the field: the worst case for "side"
    seen = set()
    for _ in range(300):
        w = world(
            {0: (-4.3, 0), 1: (-1, 0.4), 2: (-2, 1)},
            {1: (1.0, 0.3)},
            (0.2 + rng.uniform(-0.001, 0.001), ball_y + rng.uniform(-0.001, 0.001)),
        )
        a = analyze(playbook, w, state=state)
        seen.add((a.decisions["ball_side"], a.decisions["possession"], a.decisions["ball_half"]))
    assert len(seen) == 1, seen


@pytest.mark.parametrize("referee", REFEREE_COMMANDS)
@pytest.mark.parametrize("field", [DIVISION_A, DIVISION_B], ids=["A", "B"])
def test_every_referee_command_and_team_size_works(playbook, referee: str, field) -> None:  # type: ignore[no-untyped-def]
    rng = random.Random(hash(referee) & 0xFFFF)
    for n in range(1, field.max_robots + 1):
        w = random_world(rng, referee, n=n)
        w = replace(
            w,
            field=field,
            us=_fit(w.us, field),
            them=_fit(w.them, field),
            ball=Ball(field.clamp(w.ball.pos)),
        )
        for team in ("us", "them"):
            frame = Planner(playbook, team=team).step(w)
            assert frame.errors == [], [str(e) for e in frame.errors]
            assert frame.situation is not None
            mine = w.us if team == "us" else w.them
            players = [r.id for r in mine.field_players]
            assert len(frame.tasks) <= len(players)
            assert set(frame.assignment) <= set(players)
            assert len(frame.assignment) == len(frame.tasks), "every kept task gets a robot"
            assert set(frame.roles) == {r.id for r in mine.robots}
            assert frame.roles.get(0) == "keeper", (
                "the keeper keeps its own task, outside the assignment"
            )
            idle = [rid for rid in players if rid not in frame.assignment]
            assert all(frame.roles[rid] == playbook.idle_role for rid in idle)
            if referee in ("halt", "timeout_us", "timeout_them"):
                assert frame.tasks == []
            elif n == 1:
                assert frame.tasks == [] and frame.dropped, (
                    "fewer robots than tasks: drop from the end"
                )


def _fit(team: Team, field) -> Team:  # type: ignore[no-untyped-def]
    return replace(
        team, all_robots=tuple(replace(r, pos=field.clamp(r.pos)) for r in team.all_robots)
    )


def test_dropped_tasks_come_from_the_end(playbook) -> None:  # type: ignore[no-untyped-def]
    s = load_scenario(SCENARIOS / "fig6_moment_1.yaml")
    full = Planner(playbook).step(s.world)
    for keep in range(1, 6):
        ids = [r.id for r in s.world.us.field_players][:keep]
        w = replace(
            s.world,
            us=replace(
                s.world.us,
                all_robots=tuple(r for r in s.world.us.all_robots if r.id in ids or r.id == 0),
            ),
        )
        frame = Planner(playbook).step(w)
        assert [t.key for t in frame.tasks] == [t.key for t in full.tasks][:keep]
        assert [t.key for t in frame.dropped] == [t.key for t in full.tasks + full.dropped][keep:]


def test_robot_out_of_play_gets_nothing(playbook) -> None:  # type: ignore[no-untyped-def]
    s = load_scenario(SCENARIOS / "fig6_moment_1.yaml")
    w = s.world
    out = replace(
        w,
        us=replace(
            w.us,
            all_robots=tuple(
                replace(r, available=False) if r.id == 1 else r for r in w.us.all_robots
            ),
        ),
    )
    frame = Planner(playbook).step(out)
    assert 1 not in frame.roles and 1 not in frame.assignment
    assert len(frame.dropped) == len(Planner(playbook).step(w).dropped) + 1


def test_their_analyzer_equals_ours_on_the_mirrored_world(playbook) -> None:  # type: ignore[no-untyped-def]
    s = load_scenario(SCENARIOS / "fig3_free_kick.yaml")
    theirs = Planner(playbook, team="them").step(s.world)
    mirrored = Planner(playbook).step(s.world.mirrored())
    assert theirs.situation == mirrored.situation == "defend_free_kick"
    assert theirs.assignment == mirrored.assignment
    for t, m in zip(theirs.tasks, mirrored.tasks, strict=True):
        assert t.point == Vec(-m.point.x, -m.point.y), (
            "their points come back in the world's coordinates"
        )
    wall = next(t for t in theirs.tasks if t.role == "ball_handler")
    ball = s.world.ball.pos
    assert wall.point.x > ball.x, (
        "blue defends positive x: its wall stands between the ball and that goal"
    )
    assert abs(wall.point.dist(ball) - 0.65) < 1e-9


def test_hysteresis_holds_roles_while_robots_jitter(playbook) -> None:  # type: ignore[no-untyped-def]
    rng = random.Random(11)
    w = random_world(rng, "normal_start")
    steady, flicker = Planner(playbook), Planner(playbook)
    flicker.hysteresis = False
    changes = {"on": 0, "off": 0}
    last: dict[str, dict[int, str]] = {}
    for _ in range(200):
        w = jitter(w, rng, 0.01)
        for name, p in (("on", steady), ("off", flicker)):
            f = p.step(w)
            if name in last and f.assignment != last[name]:
                changes[name] += 1
            last[name] = f.assignment
    assert changes["on"] <= changes["off"]
    assert changes["on"] < 10, changes


def test_the_papers_task_sets(playbook) -> None:  # type: ignore[no-untyped-def]
    """Fig. 6 starts with 1 BH, 1 clearer, 2 markers, 1 defender and ends with 1 BH, 2 support
    attackers, 2 defenders; Fig. 3's free kick gives yellow a BH, two attackers/supporters and a
    distractor, and blue a BH as wall and two markers."""

    def counts(name: str, team: str = "us") -> dict[str, int]:
        return (
            Planner(playbook, team=team).step(load_scenario(SCENARIOS / name).world).role_counts()
        )

    assert counts("fig6_moment_1.yaml") == {
        "ball_handler": 1,
        "clearer": 1,
        "marker": 2,
        "defender": 1,
    }
    assert counts("fig6_moment_6.yaml") == {"ball_handler": 1, "supporter": 2, "defender": 2}
    yellow = counts("fig3_free_kick.yaml")
    assert yellow["ball_handler"] == 1 and yellow["distractor"] == 1
    assert yellow.get("supporter", 0) + yellow.get("attacker", 0) == 2
    blue = counts("fig3_free_kick.yaml", team="them")
    assert blue["ball_handler"] == 1 and blue["marker"] == 2


HEAVY = """\
roles:
  a: {color: "#000000"}
idle: a
define:
  busy:
    rank: range(1000)
    by: count(range(1000), where=it > 3)
    margin: 0
situations:
  - name: x
    tasks:
      - role: a
        for_each: range(1000)
        at: (count(range(1000), where=it > 1), 0)
"""


def test_a_frame_has_a_bounded_amount_of_work() -> None:
    """for_each items, ranked items and by=/where= items share one budget per frame."""
    pb = parse_playbook(HEAVY, filename="heavy.yaml")
    a = analyze(pb, W)
    (err,) = a.errors
    assert isinstance(err, WorkLimitError)
    assert err.message.startswith(
        f"definition 'busy' (line 5) did more than {WORK_LIMIT:,} steps of work this frame"
    )
    assert err.location is not None and err.location.file == "heavy.yaml"
    assert a.tasks == () and a.dropped == (), "a frame that ran out of budget stops"


def test_ranking_items_without_identity_works() -> None:
    text = RULES.replace("rank: them.field_players", "rank: '[[1], [2]]'").replace(
        "by: dist(it, field.our_goal)", "by: it[0]"
    )
    text = text.replace("for_each: threats[:2]", "for_each: them.field_players")
    a = analyze(parse_playbook(text), W)
    assert not [e for e in a.errors if "rank" in str(e)]


def test_mirroring_makes_no_negative_zero() -> None:
    w = world({0: (-4.3, 0.0)}, {1: (0.0, 1.0)}, (0.0, 0.0))
    m = w.mirrored()
    assert str(m.ball.pos) == "Vec(x=0.0, y=0.0)"
    assert str(m.us.robot(1).pos.x) == "0.0"  # type: ignore[union-attr]


def test_noise_at_the_ball_does_not_make_markers_flicker(playbook) -> None:  # type: ignore[no-untyped-def]
    """An opponent 0.35 m from the ball, jittering by a millimetre, must not swap the markers."""
    planner = Planner(playbook)
    changes, last = 0, None
    for i in range(20):
        d = 0.001 if i % 2 else -0.001
        w = world(
            {0: (-4.3, 0), 1: (-2, 1), 2: (-2, -1), 3: (-1, 0.5), 4: (-3, 0), 5: (0.5, -1.5)},
            {0: (4.3, 0), 1: (-3.35 - d, 0.0), 2: (-1.5, 1.5), 3: (-1.0, -2), 4: (0, 2)},
            (-3.0, 0),
            referee="stop",
        )
        frame = planner.step(w)
        if last is not None and frame.assignment != last:
            changes += 1
        last = frame.assignment
    assert changes == 0


# --- hostile rules: bounded work, bounded results, located errors ------------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from rolecall.rules.analyzer import MAX_ERRORS, MAX_KEY, MAX_TASKS  # noqa: E402
from rolecall.rules.ranking import hysteresis_order  # noqa: E402


def insertion_order(start: list[int], metric: list[float], margin: float) -> list[int]:
    """The rule as it was first written (O(n²)): the reference for the fast one."""
    order = list(start)
    for a in range(1, len(order)):
        j = a
        while j > 0 and metric[order[j]] < metric[order[j - 1]] - margin:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    return order


@settings(max_examples=300, deadline=None)
@given(
    metric=st.lists(
        st.one_of(
            st.floats(-10, 10, allow_nan=False),
            st.integers(-3, 3).map(lambda i: i * 0.1),  # many ties
        ),
        max_size=40,
    ),
    margin=st.one_of(st.just(0.0), st.just(0.1), st.floats(0, 5, allow_nan=False)),
    seed=st.integers(0, 2**32 - 1),
)
def test_ranking_with_a_margin_is_exactly_the_insertion_rule(
    metric: list[float], margin: float, seed: int
) -> None:
    start = list(range(len(metric)))
    random.Random(seed).shuffle(start)
    assert hysteresis_order(start, metric, margin) == insertion_order(start, metric, margin)


@settings(max_examples=300, deadline=None)
@given(
    metric=st.lists(st.floats(0, 10, allow_nan=False), max_size=40),
    noise=st.floats(0, 1, allow_nan=False),
    margin=st.one_of(st.just(0.0), st.just(0.3), st.floats(0, 2, allow_nan=False)),
    seed=st.integers(0, 2**32 - 1),
)
def test_a_ranking_that_barely_changes_is_still_exactly_the_insertion_rule(
    metric: list[float], noise: float, margin: float, seed: int
) -> None:
    # The frame-to-frame case: last frame's order, the metrics moved a little since (where
    # nobody overtakes, the order is returned as it came; a single overtake sorts).
    rng = random.Random(seed)
    start = sorted(range(len(metric)), key=metric.__getitem__)
    moved = [m + rng.uniform(-noise, noise) for m in metric]
    assert hysteresis_order(start, moved, margin) == insertion_order(start, moved, margin)


def _ranked_as_written(
    previous: list[object], ids: list[object], metric: list[float], margin: float
) -> list[int]:
    """The rank rule of rules/README.md, step by step: last frame's order (newcomers after, by
    metric), then the insertion rule with the margin."""
    where = {key: i for i, key in enumerate(previous)}
    last = [where.get(key, len(where)) for key in ids]
    start = sorted(range(len(ids)), key=metric.__getitem__)
    start.sort(key=last.__getitem__)
    return insertion_order(start, metric, margin)


@pytest.mark.parametrize(
    "items", ["them.field_players", "them.field_players + them.field_players[:2]"]
)
def test_a_ranking_follows_its_rule_frame_after_frame(items: str) -> None:
    # Still frames (the order is last frame's), small moves and overtakes, and a list that
    # holds the same robot twice (its two entries share an identity).
    text = (
        "roles:\n  a: {color: '#000000'}\nidle: a\ndefine:\n  order:\n"
        f"    rank: {items}\n    by: dist(it, ball.pos)\n    margin: 0.3\n"
        "situations:\n  - name: s\n    tasks:\n      - role: a\n        at: order[0].pos\n"
    )
    pb = parse_playbook(text)
    state = DecisionState()
    rng = random.Random(5)
    w = random_world(rng, "normal_start")
    previous: list[object] = []
    for frame in range(300):
        if frame % 3:  # two frames in three something moves; every third is still
            w = jitter(w, rng, 0.3 if frame % 7 == 0 else 0.02)
        robots = list(w.them.field_players)
        robots += robots[:2] if "+" in items else []
        ids: list[object] = [("id", r.id) for r in robots]
        metric = [r.pos.dist(w.ball.pos) for r in robots]
        want = [ids[i] for i in _ranked_as_written(previous, ids, metric, 0.3)]
        a = analyze(pb, w, state=state)
        assert not a.errors
        assert state.orders["order"] == want, f"frame {frame}"
        previous = want


def test_a_ranking_that_lists_a_robot_twice_keeps_its_rule_on_a_still_frame() -> None:
    # Robots 1 and 2 equally far from the ball, listed 1, 2, 1: the first frame keeps that
    # order (a tie), and on the same world again the rule moves robot 1's first entry behind
    # its second (both are remembered where the second one stood).
    text = (
        "roles:\n  a: {color: '#000000'}\nidle: a\ndefine:\n  order:\n"
        "    rank: '[them.robots[0], them.robots[1], them.robots[0]]'\n"
        "    by: dist(it, ball.pos)\n    margin: 0.3\n"
        "situations:\n  - name: s\n    tasks:\n      - role: a\n        at: order[0].pos\n"
    )
    w = world({0: (-4.3, 0.0)}, {1: (1.0, 1.0), 2: (1.0, -1.0)}, (0.0, 0.0))
    pb, state = parse_playbook(text), DecisionState()
    ids: list[object] = [("id", 1), ("id", 2), ("id", 1)]
    previous: list[object] = []
    for _ in range(3):
        analyze(pb, w, state=state)
        want = [ids[i] for i in _ranked_as_written(previous, ids, [2**0.5] * 3, 0.3)]
        assert state.orders["order"] == want
        previous = want
    assert previous == [("id", 2), ("id", 1), ("id", 1)]


TEN_K = " + ".join(["range(1000)"] * 10)
FLIP = f"""\
roles:
  a: {{color: "#000000"}}
idle: a
define:
  items: {TEN_K}
  order:
    rank: items
    by: it * sign(ball.pos.x)
    margin: 0.5
situations:
  - name: s
    tasks:
      - role: a
        for_each: order[:3]
        at: (it / 1000, 0)
"""


def test_a_ten_thousand_item_ranking_that_flips_fits_in_a_frame() -> None:
    """It took 7 s a frame (insertion sort); now it is O(n log n) and within the budget."""
    pb = parse_playbook(FLIP)
    state = DecisionState()
    right = replace(W, ball=Ball(Vec(1.0, 0.0)))
    left = replace(W, ball=Ball(Vec(-1.0, 0.0)))
    a = analyze(pb, right, state=state)
    assert not a.errors and [t.point.x for t in a.tasks] == [0.0, 0.0, 0.0]
    b = analyze(pb, left, state=state)  # the order flips: largest first
    assert not b.errors and [t.point.x for t in b.tasks] == [0.999, 0.999, 0.999]


def test_the_frame_after_a_budget_error_runs_the_same_rules_again() -> None:
    text = FLIP.replace("  order:\n", "  order:\n").replace(
        "        for_each: order[:3]", "        for_each: order[:3] if ball.pos.y > 0 else [1]"
    )
    text = text.replace("by: it * sign(ball.pos.x)", "by: count(items, where=it > 0)")
    pb = parse_playbook(text)
    a = analyze(pb, W)
    assert [type(e) for e in a.errors] == [WorkLimitError] and a.tasks == ()
    assert "definition 'order' (line 6)" in a.errors[0].message
    again = analyze(pb, W)  # same rules, same located error, every frame
    assert [str(e) for e in again.errors] == [str(e) for e in a.errors]


MANY = """\
roles:
  a: {color: "#000000"}
idle: a
situations:
  - name: s
    tasks:
      - role: a
        for_each: ITEMS
        KEY
        at: (0, 0)
"""


def test_a_frame_makes_a_bounded_number_of_tasks() -> None:
    pb = parse_playbook(MANY.replace("ITEMS", TEN_K).replace("KEY", ""), filename="m.yaml")
    a = analyze(pb, W)
    (err,) = a.errors
    assert f"made more than {MAX_TASKS:,} tasks this frame" in err.message
    assert err.location is not None and (err.location.line, err.location.column) == (8, 19)
    assert a.tasks == ()


@pytest.mark.parametrize(
    ("key", "words"),
    [
        ("'x' + 1", "cannot add string and number"),  # a broken key: its own error
        ("[it, it]", "key: must give a number or a short text"),
        (f"'{'k' * (MAX_KEY + 1)}'", f"a task key is an id of at most {MAX_KEY} characters"),
    ],
)
def test_task_keys_are_short_ids(key: str, words: str) -> None:
    text = MANY.replace("ITEMS", "range(3)").replace("KEY", f'key: "{key}"')
    a = analyze(parse_playbook(text, filename="k.yaml"), W)
    assert a.errors and words in a.errors[0].message
    assert a.errors[0].location is not None and a.errors[0].location.line == 9


def test_task_keys_may_be_numbers_names_and_truth_values() -> None:
    text = MANY.replace("ITEMS", "\"[1.0, 'left', true]\"").replace("KEY", "key: it")
    a = analyze(parse_playbook(text), W)
    assert not a.errors and [t.key for t in a.tasks] == ["a:1", "a:left", "a:true"]


@pytest.mark.parametrize(
    ("at", "words"),
    [
        ("(ball.pos.x * 1e300 + 1e300, 0)", "more than 1000 m from the centre spot"),
        ("(0, 1001 + ball.pos.x * 0)", "more than 1000 m from the centre spot"),
        ("side(ball.pos)", "at: must give a point (x, y), got string"),  # 'here': a load error
        ("[1, 2, 3]", "at: must give a point (x, y), got list of 3 items"),
    ],
)
def test_absurd_points_are_located_errors_that_never_reach_the_solver(at: str, words: str) -> None:
    text = MANY.replace("        for_each: ITEMS\n        KEY\n", "").replace("(0, 0)", f'"{at}"')
    pb = parse_playbook(text, filename="p.yaml")
    frame = Planner(pb).step(W)  # the solver never sees the point
    assert frame.tasks == [] and len(frame.errors) == 1
    assert words in frame.errors[0].message and frame.errors[0].location.line == 8


def test_a_frame_keeps_a_bounded_number_of_errors() -> None:
    text = MANY.replace("ITEMS", "range(1000)").replace("KEY", "").replace("(0, 0)", "(it, [][it])")
    a = analyze(parse_playbook(text), W)
    assert len(a.errors) == MAX_ERRORS + 1
    assert a.errors[-1].message == f"... and {1000 - MAX_ERRORS:,} more errors this frame"


def test_running_out_of_memory_is_a_message_not_an_empty_error(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from rolecall.rules import analyzer

    def hungry(self: object, d: object) -> object:
        raise MemoryError

    monkeypatch.setattr(analyzer.Scope, "_evaluate", hungry)
    a = analyze(parse_playbook(RULES, filename="r.yaml"), W)
    (err,) = a.errors
    assert "ran out of memory" in err.message and "definition 'threats' (line 8)" in err.message
    assert str(err).startswith("r.yaml:")
