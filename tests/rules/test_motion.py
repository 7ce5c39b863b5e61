"""Time-to-reach costs: the motion profile, the 2-D model, and ``assignment: {cost: time}``."""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest
from rolecall.assign import TIEBREAKS, exhaustive_assignment, minimax_assignment
from rolecall.rules import Planner, RuleError, load_playbook, load_scenario, parse_playbook
from rolecall.rules.motion import MotionLimits, stop_time, time_to_reach
from rolecall.rules.playbook import default_playbook_text
from rolecall.rules.scenario import parse_scenario
from rolecall.rules.testing.check import analyze_json, run_scenario

from tests.conftest import SCENARIOS

LIMITS = [(3.0, 3.0), (2.0, 5.0), (4.5, 1.5)]


def time_rules(extra: str = "motion: {max_speed: 3.0, max_acceleration: 3.0}") -> str:
    """The shipped playbook with its assignment section switched to ``cost: time``."""
    text = default_playbook_text()
    block = re.compile(r"^assignment:\n(?:[ \t]+.*\n)+", re.MULTILINE)
    assert block.search(text), "the shipped playbook has an assignment: section"
    lines = ["assignment:", "  tiebreak: sum", "  hysteresis: 0.1", "  cost: time"]
    lines += [f"  {line}" for line in extra.splitlines()]
    return block.sub("\n".join(lines) + "\n", text, count=1)


# ---------------------------------------------------------------------------------------------
# The 1-D profile


@pytest.mark.parametrize(("vmax", "amax"), LIMITS)
def test_from_rest_time_follows_the_closed_form(vmax: float, amax: float) -> None:
    """Triangular below V²/A (never reaches V), accelerate-cruise-brake beyond."""
    knee = vmax * vmax / amax
    tri = np.linspace(0.0, knee, 50)
    trap = np.linspace(knee, 20 * knee, 50)
    limits = MotionLimits(vmax, amax)
    for d, expected in ((tri, 2 * np.sqrt(tri / amax)), (trap, trap / vmax + vmax / amax)):
        got = time_to_reach(np.zeros((1, 2)), np.zeros((1, 2)), np.c_[d, np.zeros_like(d)], limits)
        np.testing.assert_allclose(got[0], expected, rtol=1e-12, atol=1e-12)
    # the same in any direction, and strictly growing with distance
    angle = np.linspace(0, 2 * np.pi, 7)
    d = np.linspace(0.01, 5 * knee, 40)
    for a in angle:
        pts = np.c_[d * np.cos(a), d * np.sin(a)] + [1.5, -2.0]
        got = time_to_reach([[1.5, -2.0]], [[0.0, 0.0]], pts, limits)[0]
        assert np.all(np.diff(got) > 0)
        np.testing.assert_allclose(
            got, np.where(d <= knee, 2 * np.sqrt(d / amax), d / vmax + vmax / amax), rtol=1e-12
        )


def test_at_rest_on_the_point_takes_no_time() -> None:
    assert time_to_reach([[1.0, 1.0]], [[0.0, 0.0]], [[1.0, 1.0]], MotionLimits()).item() == 0.0
    # moving through the point: brake (v/A), come back from the stop (v²/2A away)
    v, a = 2.0, 3.0
    back = 2 * math.sqrt(v * v / (2 * a) / a)
    got = time_to_reach([[1.0, 1.0]], [[0.0, v]], [[1.0, 1.0]], MotionLimits(3.0, a)).item()
    assert got == pytest.approx(v / a + back)


@pytest.mark.parametrize(("vmax", "amax"), LIMITS)
def test_profile_is_optimal_step_by_step(vmax: float, amax: float) -> None:
    """Bellman's principle: T(x) = dt + min over the controls of T(next state), to O(dt²).

    An independent check of the closed form: no control (full brake, coast, full throttle)
    can lower the remaining time faster than the clock runs, and the best one keeps pace.
    (Within the speed limit; above it the profile brakes at once, a separate rule below.)
    """
    rng = np.random.default_rng(12)
    s = rng.uniform(0, 6, 4000)
    u = rng.uniform(-vmax, vmax, 4000)
    dt = 1e-4
    t0 = stop_time(s, u, max_speed=vmax, max_acceleration=amax)
    nexts = []
    for acc in (-amax, 0.0, amax):
        u1 = u + acc * dt
        ok = np.abs(u1) <= vmax
        s1 = s - (u * dt + 0.5 * acc * dt * dt)  # s is the distance left
        t1 = stop_time(
            np.abs(s1), np.where(s1 >= 0, u1, -u1), max_speed=vmax, max_acceleration=amax
        )
        nexts.append(np.where(ok, t1, np.inf))
    best = np.min(nexts, axis=0) + dt
    assert np.all(best >= t0 - 1e-9), "a control beat the optimum"
    np.testing.assert_allclose(best, t0, atol=50 * dt * dt * max(1.0, amax))


def test_above_the_speed_limit_the_robot_brakes_to_it_first() -> None:
    v, a = 2.0, 4.0
    for s, u in ((5.0, 3.0), (5.0, -3.0), (0.5, 3.0)):
        got = stop_time(s, u, max_speed=v, max_acceleration=a)
        if u > 0 and u * u / (2 * a) <= s:  # room to brake to the limit, then go on from it
            rest = stop_time(s - (u * u - v * v) / (2 * a), v, max_speed=v, max_acceleration=a)
            assert got == pytest.approx((u - v) / a + rest)
        else:  # moving away, or overshooting: brake to rest, then come back from rest
            back = abs(s - u * abs(u) / (2 * a))
            rest = stop_time(back, 0.0, max_speed=v, max_acceleration=a)
            assert got == pytest.approx(abs(u) / a + rest)


def test_zero_limits_and_broadcasting() -> None:
    assert stop_time(0.0, 0.0, max_speed=0.0, max_acceleration=0.0) == 0.0
    assert stop_time(1.0, 0.0, max_speed=0.0, max_acceleration=3.0) == math.inf
    got = stop_time([[1.0], [4.0]], [0.0, 1.0], max_speed=3.0, max_acceleration=3.0)
    assert got.shape == (2, 2)


# ---------------------------------------------------------------------------------------------
# The 2-D model


def test_moving_toward_beats_closer_moving_away() -> None:
    limits = MotionLimits(3.0, 3.0)
    robots = [[-2.0, 0.0], [1.0, 0.0]]  # 2 m and 1 m from the point (0, 0)
    vel = [[2.5, 0.0], [2.5, 0.0]]  # the far one charging at it, the near one leaving it
    t = time_to_reach(robots, vel, [[0.0, 0.0]], limits)[:, 0]
    assert t[0] < t[1]
    at_rest = time_to_reach(robots, np.zeros((2, 2)), [[0.0, 0.0]], limits)[:, 0]
    assert at_rest[1] < at_rest[0]  # standing still, the nearer robot is first
    assert t[0] < at_rest[0] and at_rest[1] < t[1]  # moving toward helps, moving away costs


def test_sideways_speed_costs_time_and_is_symmetric() -> None:
    limits = MotionLimits(3.0, 3.0)
    base = time_to_reach([[0.0, 0.0]], [[0.0, 0.0]], [[2.0, 0.0]], limits).item()
    side = [time_to_reach([[0.0, 0.0]], [[0.0, w]], [[2.0, 0.0]], limits).item() for w in (1, 2)]
    assert base < side[0] < side[1]
    mirrored = time_to_reach([[0.0, 0.0]], [[0.0, -2.0]], [[2.0, 0.0]], limits).item()
    assert mirrored == pytest.approx(side[1], rel=1e-12)


def _best_split(dist, along, across, limits: MotionLimits, splits: int = 1500):  # type: ignore[no-untyped-def]
    """Reference: the least time over a fine grid of splits, from the public 1-D profile."""
    alpha = np.linspace(0.0, np.pi / 2, splits)[:, None]
    c, s = np.cos(alpha), np.sin(alpha)
    v, a = limits.max_speed, limits.max_acceleration
    t_along = stop_time(dist[None], along[None], max_speed=v * c, max_acceleration=a * c)
    t_across = stop_time(0.0, -across[None], max_speed=v * s, max_acceleration=a * s)
    return np.maximum(t_along, t_across).min(axis=0)


def test_model_is_close_to_the_best_split_and_never_below_it() -> None:
    """Sound (every time is flyable) and within the documented error of the best split."""
    rng = np.random.default_rng(4)
    limits = MotionLimits(3.0, 3.0)
    p = rng.uniform(-6, 6, (200, 2))
    v = rng.uniform(-3.5, 3.5, (200, 2))
    t = rng.uniform(-6, 6, (8, 2))
    got = time_to_reach(p, v, t, limits)
    d = t[None] - p[:, None]
    dist = np.hypot(d[..., 0], d[..., 1])
    e = d / dist[..., None]
    along = (v[:, None] * e).sum(axis=2)
    across = np.abs(v[:, None, 0] * e[..., 1] - v[:, None, 1] * e[..., 0])
    ref = _best_split(dist.ravel(), along.ravel(), across.ravel(), limits).reshape(got.shape)
    excess = got / ref - 1
    assert excess.min() > -1e-3  # the reference grid is fine but finite
    assert np.quantile(excess, 0.99) < 0.005 and excess.max() < 0.06, (excess.max(), excess.mean())


def test_validation() -> None:
    for bad in ({"max_speed": 0.0}, {"max_speed": 11.0}, {"max_acceleration": math.nan}):
        with pytest.raises(ValueError, match="must be a number in"):
            MotionLimits(**bad)
    with pytest.raises(ValueError, match="finite"):
        time_to_reach([[math.nan, 0.0]], [[0.0, 0.0]], [[1.0, 0.0]], MotionLimits())
    with pytest.raises(ValueError, match="shape"):
        time_to_reach([[0.0, 0.0]], [[0.0, 0.0], [1.0, 1.0]], [[1.0, 0.0]], MotionLimits())
    assert time_to_reach(
        np.zeros((0, 2)), np.zeros((0, 2)), [[1.0, 0.0]], MotionLimits()
    ).shape == (
        0,
        1,
    )


@pytest.mark.parametrize("tiebreak", TIEBREAKS)
def test_exhaustive_oracle_agrees_on_time_costs(tiebreak: str) -> None:
    rng = np.random.default_rng(1200 + TIEBREAKS.index(tiebreak))
    limits = MotionLimits(3.0, 2.5)
    for _ in range(150):
        m, n = (int(x) for x in rng.integers(1, 7, 2))
        cost = time_to_reach(
            rng.uniform(-4.5, 4.5, (m, 2)),
            rng.uniform(-3, 3, (m, 2)) * (rng.random((m, 1)) < 0.7),
            rng.uniform(-4.5, 4.5, (n, 2)),
            limits,
        )
        got, want = (
            minimax_assignment(cost, tiebreak=tiebreak),
            exhaustive_assignment(cost, tiebreak=tiebreak),
        )
        squares = tiebreak == "sum_squares"
        if tiebreak in ("sum", "sum_squares"):
            assert _score(cost, got, squares) == _score(cost, want, squares)
        elif tiebreak == "lexicographic":
            assert sorted(cost[got].tolist()) == sorted(cost[want].tolist())
        else:
            assert _score(cost, got, squares)[0] == _score(cost, want, squares)[0]


def _score(
    cost: np.ndarray, rc: tuple[np.ndarray, np.ndarray], squares: bool
) -> tuple[Fraction, Fraction]:
    """Bottleneck and tie-break sum of an assignment, as exact rationals."""
    vals = [Fraction(x) for x in cost[rc].tolist()]
    return max(vals), sum(v * v for v in vals) if squares else sum(vals)


# ---------------------------------------------------------------------------------------------
# The playbook's assignment section and the planner


def test_playbook_declares_cost_and_motion() -> None:
    pb = parse_playbook(
        time_rules("motion:\n  us: {max_speed: 2.5}\n  them: {max_acceleration: 4}")
    )
    assert pb.cost == "time" and pb.cost_unit == "s" and pb.margin == 0.1
    assert pb.motion["us"] == MotionLimits(2.5, 3.0)
    assert pb.motion["them"] == MotionLimits(3.0, 4.0)
    both = parse_playbook(time_rules("motion: {max_speed: 2.0, max_acceleration: 2.0}"))
    assert both.motion["us"] == both.motion["them"] == MotionLimits(2.0, 2.0)
    shipped = load_playbook()
    assert shipped.cost == "distance" and shipped.cost_unit == "m"


def test_the_documented_assignment_section_loads() -> None:
    doc = (SCENARIOS.parent.parent / "rules" / "README.md").read_text(encoding="utf-8")
    found = re.search(r"```yaml\n(assignment:\n  tiebreak: sum\n  cost: time .*?)```", doc, re.S)
    assert found, "rules/README.md documents the assignment section with cost: time"
    section = re.compile(r"^assignment:\n(?:[ \t]+.*\n)+", re.MULTILINE)
    pb = parse_playbook(section.sub(lambda _: found.group(1), default_playbook_text(), count=1))
    assert pb.cost == "time" and pb.margin == 0.1
    assert pb.motion == {"us": MotionLimits(3.0, 3.0), "them": MotionLimits(2.5, 2.5)}


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        ("motion: {max_speed: 0}", r"assignment\.motion\.max_speed must be above 0"),
        ("motion: {us: {max_speed: 12}}", r"at most 10 m/s, got 12"),
        ("motion: {us: {max_accel: 3}}", "max_accel"),
        ("motion: {ours: {max_speed: 3}}", "ours"),
        ("motion: {max_speed: fast}", "must be a number"),
    ],
)
def test_motion_errors_are_located(extra: str, words: str) -> None:
    text = time_rules(extra)
    line = text.splitlines().index(f"  {extra}") + 1
    with pytest.raises(RuleError, match=words) as info:
        parse_playbook(text, filename="t.yaml")
    assert str(info.value).startswith(f"t.yaml:{line}:"), str(info.value)


def test_cost_errors_are_located() -> None:
    text = default_playbook_text().replace("  tiebreak: sum", "  cost: tme\n  tiebreak: sum", 1)
    line = text.splitlines().index("  cost: tme") + 1
    where = rf"t\.yaml:{line}:9: assignment\.cost .* \(did you mean 'time'\?\)"
    with pytest.raises(RuleError, match=where):
        parse_playbook(text, filename="t.yaml")
    text = time_rules().replace("hysteresis: 0.1", "hysteresis: 5000")
    with pytest.raises(RuleError, match="at most 1000 seconds"):
        parse_playbook(text)


def test_planner_minimises_the_latest_arrival() -> None:
    world = parse_scenario(
        "field: division_b\nreferee: normal_start\n"
        "us: {keeper: 0, robots: {0: [-4.3, 0], 1: {pos: [-2, 0], vel: [2.5, 0]},"
        " 2: {pos: [1, 0], vel: [2.5, 0]}}}\n"
        "them: {robots: {0: [4.3, 0]}}\nball: [0, 0]\n"
    ).world
    frame = Planner(parse_playbook(time_rules())).step(world)
    assert frame.cost_unit == "s"
    cost = time_to_reach(
        [[-2, 0], [1, 0]],
        [[2.5, 0], [2.5, 0]],
        [[t.point.x, t.point.y] for t in frame.tasks],
        MotionLimits(),
    )
    rows, cols = minimax_assignment(cost)
    assert frame.bottleneck == pytest.approx(cost[rows, cols].max())
    assert Planner(load_playbook()).step(world).cost_unit == "m"


def test_each_team_uses_its_own_limits() -> None:
    world = load_scenario(SCENARIOS / "fig6_moment_1.yaml").world
    slow = parse_playbook(
        time_rules("motion:\n  us: {max_speed: 3, max_acceleration: 3}\n  them: {max_speed: 1}")
    )
    fast = parse_playbook(time_rules("motion: {max_speed: 3, max_acceleration: 3}"))
    us = [Planner(pb).step(world).bottleneck for pb in (slow, fast)]
    them = [Planner(pb, team="them").step(world).bottleneck for pb in (slow, fast)]
    assert us[0] == us[1]
    assert them[0] > them[1]


def test_analyze_json_names_the_unit() -> None:
    scenario = load_scenario(SCENARIOS / "fig6_moment_1.yaml")
    assert json.loads(analyze_json(scenario, load_playbook()))["cost_unit"] == "m"
    record = json.loads(analyze_json(scenario, parse_playbook(time_rules())))
    assert record["cost_unit"] == "s" and 0 < record["bottleneck"] < 5


def test_analyze_text_names_the_unit() -> None:
    import subprocess
    import sys

    path = str(SCENARIOS / "counter_press_moving.yaml")  # names its rules: cost: time
    out = subprocess.run(
        [sys.executable, "-m", "rolecall", "analyze", path],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert re.search(r"bottleneck 1\.75\d s  total \d+\.\d+ s", out.stdout), out.stdout


def test_counter_press_scenario() -> None:
    """The shipped scenario: by time the charging robot presses; by distance the nearest turns."""
    scenario = load_scenario(SCENARIOS / "counter_press_moving.yaml")
    assert scenario.rules_path is not None
    rules = load_playbook(scenario.rules_path)
    assert rules.cost == "time"
    results = run_scenario(scenario, rules)
    assert results and all(r.passed for r in results), [r.failures for r in results]
    by_time = Planner(rules).step(scenario.world)
    by_distance = Planner(replace(rules, cost="distance")).step(scenario.world)
    assert by_time.roles[2] == "ball_handler" and by_time.roles[3] == "supporter"
    assert by_distance.roles[3] == "ball_handler" and by_distance.roles[2] == "marker"
    # the distance answer, timed: its latest arrival is later than the time answer's
    players = scenario.world.us.field_players
    ids, keys = [r.id for r in players], [t.key for t in by_time.tasks]
    cost = time_to_reach(
        [tuple(r.pos) for r in players],
        [tuple(r.vel) for r in players],
        [tuple(t.point) for t in by_time.tasks],
        rules.motion["us"],
    )
    late = max(cost[ids.index(r), keys.index(k)] for r, k in by_distance.assignment.items())
    assert by_time.bottleneck == pytest.approx(1.75, abs=0.01) and late > 2.5


# ---------------------------------------------------------------------------------------------
# Velocities in scenario files


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("us: {robots: {1: {pos: [0, 0], vel: [11, 0]}}}\n", "robot 1 vel .* at most 10 m/s"),
        ("ball: {pos: [0, 0], vel: [15, 16]}\n", "ball vel .* 21.9 m/s; it must be at most 20"),
        ("ball: {pos: [0, 0], vel: [.inf, 0]}\n", "finite"),
        ("us: {robots: {1: {pos: [0, 0], vel: [1, .nan]}}}\n", "finite"),
    ],
)
def test_velocities_are_validated(text: str, words: str) -> None:
    with pytest.raises(RuleError, match=words):
        parse_scenario(text, filename="v.yaml")


def test_velocities_are_read() -> None:
    s = parse_scenario(
        "us: {robots: {1: {pos: [0, 0], vel: [3, 4]}}}\nball: {pos: [1, 0], vel: [6, -1]}\n"
    )
    assert tuple(s.world.us.robot(1).vel) == (3.0, 4.0)  # type: ignore[union-attr]
    assert tuple(s.world.ball.vel) == (6.0, -1.0)


def test_bench_times_both_cost_models_on_the_same_worlds() -> None:
    from rolecall.app.bench import frame as bench

    rows = bench.measure_cost_models(load_playbook(), frames=3).rows
    assert [r["situation (referee)"] for r in rows] == list(bench.REFEREES)
    assert all(r["distance"] > 0 and 0 < r["time"] <= r["time p90"] for r in rows)  # type: ignore[operator]
    table = bench.format_cost_models(bench.measure_cost_models(load_playbook(), frames=3))
    assert "distance µs" in table and "time µs" in table and "normal_start" in table


def test_hysteresis_margin_is_in_seconds_under_time() -> None:
    rules = parse_playbook(
        "roles: {a: {color: '#111111'}, b: {color: '#222222'}, idle: {color: '#333333'}}\n"
        "idle: idle\nassignment: {cost: time, hysteresis: 0}\n"
        "situations:\n  - name: play\n    tasks:\n"
        "      - {role: a, at: [1, 0]}\n      - {role: b, at: [-1, 0]}\n"
    )
    start = "field: division_b\nus: {robots: {1: [0.9, 0], 2: [-0.9, 0]}}\n"
    # both robots near the middle, each running toward the other's task
    later = (
        "field: division_b\n"
        "us: {robots: {1: {pos: [0.05, 0], vel: [-1.5, 0]}, 2: {pos: [-0.05, 0], vel: [1.5, 0]}}}\n"
    )
    w0, w1 = parse_scenario(start).world, parse_scenario(later).world
    cost = time_to_reach(
        [[0.05, 0], [-0.05, 0]], [[-1.5, 0], [1.5, 0]], [[1, 0], [-1, 0]], MotionLimits()
    )
    gain = cost[0, 0] - cost[0, 1]  # seconds the swap saves each robot: the bottleneck's gain
    assert 0.2 < gain < 1.5  # and the total gains twice that: hold above 2 gain, switch below
    for margin, switched in ((gain * 2.1, False), (gain * 1.9, True)):
        planner = Planner(rules)
        planner.margin = margin  # seconds
        assert planner.step(w0).assignment == {1: "a", 2: "b"}
        frame = planner.step(w1)
        assert frame.switched is switched and frame.held is not switched
        assert frame.assignment == ({1: "b", 2: "a"} if switched else {1: "a", 2: "b"})
