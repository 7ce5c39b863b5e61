"""The full-frame benchmark: analyze + cost matrix + assign + hysteresis, 11 a side.

Run with ``rolecall bench`` (after the solver tables) or ``python -m rolecall.app.bench.frame``.
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import time
from dataclasses import replace

from ...rules.analyzer import DecisionState, analyze
from ...rules.geometry import Vec
from ...rules.planner import Planner
from ...rules.playbook import Playbook, load_playbook
from ...rules.world import DIVISION_A, Ball, Robot, Team, World

REFEREES = (
    "normal_start",
    "direct_free_them",
    "direct_free_us",
    "stop",
    "prepare_kickoff_them",
    "prepare_penalty_them",
    "ball_placement_them",
)


def random_world(rng: random.Random, referee: str, *, n: int = 11) -> World:
    """A Division A world with ``n`` robots a side placed uniformly, keepers in their goals."""
    f = DIVISION_A

    def team(color: str, sign: float) -> Team:
        robots = [Robot(0, Vec(sign * (f.half_length - 0.2), 0.0))]
        for i in range(1, n):
            robots.append(
                Robot(
                    i,
                    Vec(
                        rng.uniform(-f.half_length, f.half_length),
                        rng.uniform(-f.half_width, f.half_width),
                    ),
                )
            )
        return Team(color, 0, tuple(robots))

    ball = Ball(Vec(rng.uniform(-4, 4), rng.uniform(-3, 3)))
    return World(field=f, referee=referee, us=team("yellow", -1), them=team("blue", 1), ball=ball)


def jitter(world: World, rng: random.Random, step: float) -> World:
    """Every robot and the ball moved by up to ``step`` metres (a frame of play)."""

    def move(p: Vec) -> Vec:
        return world.field.clamp(
            Vec(p.x + rng.uniform(-step, step), p.y + rng.uniform(-step, step))
        )

    def team(t: Team) -> Team:
        return replace(t, all_robots=tuple(replace(r, pos=move(r.pos)) for r in t.all_robots))

    return replace(world, us=team(world.us), them=team(world.them), ball=Ball(move(world.ball.pos)))


def with_velocities(world: World, rng: random.Random, *, top: float = 2.0) -> World:
    """Every robot given a random velocity of at most ``top`` m/s (uniform over the disc)."""

    def vel() -> Vec:
        r, a = top * math.sqrt(rng.random()), rng.uniform(0.0, 2.0 * math.pi)
        return Vec(r * math.cos(a), r * math.sin(a))

    def team(t: Team) -> Team:
        return replace(t, all_robots=tuple(replace(r, vel=vel()) for r in t.all_robots))

    return replace(world, us=team(world.us), them=team(world.them))


def measure_cost_models(
    playbook: Playbook, *, frames: int = 400, seed: int = 7
) -> list[tuple[str, float, float, float]]:
    """Full frame under ``cost: distance`` and ``cost: time`` on the same moving worlds.

    Returns:
        Rows ``(referee, distance frame µs median, time frame µs median, time frame µs p90)``.
    """
    timed = replace(playbook, cost="time")
    rows = []
    for referee in REFEREES:
        rng = random.Random(seed)
        worlds = [with_velocities(random_world(rng, referee), rng)]
        for _ in range(frames - 1):
            worlds.append(jitter(worlds[-1], rng, 0.02))
        samples: dict[str, list[float]] = {"distance": [], "time": []}
        planners = {"distance": Planner(playbook), "time": Planner(timed)}
        for w in worlds:  # interleaved, so both see the same machine load
            for name, planner in planners.items():
                t0 = time.perf_counter()
                planner.step(w)
                samples[name].append(time.perf_counter() - t0)
        t_time = sorted(samples["time"])
        rows.append(
            (
                referee,
                statistics.median(samples["distance"]) * 1e6,
                statistics.median(t_time) * 1e6,
                t_time[int(0.9 * len(t_time))] * 1e6,
            )
        )
    return rows


def format_cost_models(rows: list[tuple[str, float, float, float]]) -> str:
    lines = [
        "Full frame by cost model, default playbook, Division A, 11 a side, every robot moving"
        " (up to 2 m/s)",
        f"{'situation (referee)':<24}{'distance µs':>13}{'time µs':>10}{'time p90 µs':>13}"
        f"{'time/dist':>11}{'of 1 ms':>9}",
    ]
    for referee, dist, tm, p90 in rows:
        lines.append(
            f"{referee:<24}{dist:>13.0f}{tm:>10.0f}{p90:>13.0f}{tm / dist:>11.2f}{tm / 1000:>9.0%}"
        )
    lines.append(
        "time = cost: time (rules/motion.py: time to stop on each task point, 3 m/s, 3 m/s²), "
        "same worlds, interleaved in one run."
    )
    return "\n".join(lines)


def measure(
    playbook: Playbook, *, frames: int = 400, seed: int = 7
) -> list[tuple[str, float, float, float, float, float]]:
    """Median and 90th-percentile µs per frame for each referee situation.

    The frames with and without the rulebook (:mod:`rules.sslrules.rulebook`: zones, judging the
    coach's points, moving illegal ones, holding spots) alternate on the same worlds.

    Returns:
        Rows ``(referee, analyze µs, frame µs without the rulebook, frame µs with it (median),
        frame µs with it (p90), the rulebook's µs (median of the per-frame differences))``.
    """
    rows = []
    for referee in REFEREES:
        rng = random.Random(seed)
        worlds = [random_world(rng, referee)]
        for _ in range(frames - 1):
            worlds.append(jitter(worlds[-1], rng, 0.02))
        if referee.startswith("ball_placement"):  # a placement point across the field
            worlds = [replace(w, placement=Vec(-w.ball.pos.x, w.ball.pos.y)) for w in worlds]
        state = DecisionState()
        planner = Planner(playbook)
        bare = Planner(playbook, rulebook=False)
        t_an, t_full, t_bare, t_rule = [], [], [], []
        for w in worlds:  # the three alternate, so that the machine's load hits them alike
            t0 = time.perf_counter()
            analyze(playbook, w, state=state)
            t1 = time.perf_counter()
            bare.step(w)
            t2 = time.perf_counter()
            planner.step(w)
            t3 = time.perf_counter()
            t_an.append(t1 - t0)
            t_bare.append(t2 - t1)
            t_full.append(t3 - t2)
            t_rule.append((t3 - t2) - (t2 - t1))
        t_full.sort()
        rows.append(
            (
                referee,
                statistics.median(t_an) * 1e6,
                statistics.median(t_bare) * 1e6,
                statistics.median(t_full) * 1e6,
                t_full[int(0.9 * len(t_full))] * 1e6,
                statistics.median(t_rule) * 1e6,
            )
        )
    return rows


def format_table(rows: list[tuple[str, float, float, float, float, float]]) -> str:
    lines = [
        "Full frame, default playbook, Division A, 11 robots a side (keeper outside assignment)",
        f"{'situation (referee)':<24}{'analyze µs':>12}{'no rulebook':>13}{'frame µs':>10}"
        f"{'frame p90 µs':>14}{'rulebook µs':>13}{'of 1 ms':>9}",
    ]
    for referee, an, bare, full, p90, rule in rows:
        lines.append(
            f"{referee:<24}{an:>12.0f}{bare:>13.0f}{full:>10.0f}{p90:>14.0f}"
            f"{rule:>13.0f}{full / 1000:>9.0%}"
        )
    lines.append(
        "frame = analyze + legal points (rulebook) + cost matrix + minimax assignment + "
        "hysteresis + judging (Planner.step); no rulebook = the same frame without the rulebook; "
        "rulebook = median per-frame difference. The three alternate on the same worlds."
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.frame", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=400, help="frames per situation (default 400)"
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    args = parser.parse_args(argv)
    playbook = load_playbook(args.rules)
    print(format_table(measure(playbook, frames=args.frames)))
    print()
    print(format_cost_models(measure_cost_models(playbook, frames=args.frames)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
