"""The full-frame benchmark: analyze + cost matrix + assign + hysteresis, 11 a side.

Run with ``rolecall bench`` (after the solver tables) or ``python -m rules.bench``.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from dataclasses import replace

from .analyzer import DecisionState, analyze
from .geometry import Vec
from .planner import Planner
from .playbook import Playbook, load_playbook
from .world import DIVISION_A, Ball, Robot, Team, World

REFEREES = ("normal_start", "direct_free_them", "direct_free_us", "stop", "prepare_kickoff_them")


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


def measure(
    playbook: Playbook, *, frames: int = 400, seed: int = 7
) -> list[tuple[str, float, float, float]]:
    """Median and 90th-percentile µs per frame for each referee situation.

    Returns:
        Rows ``(referee, analyze µs, full frame µs median, full frame µs p90)``.
    """
    rows = []
    for referee in REFEREES:
        rng = random.Random(seed)
        worlds = [random_world(rng, referee)]
        for _ in range(frames - 1):
            worlds.append(jitter(worlds[-1], rng, 0.02))
        state = DecisionState()
        t_an = []
        for w in worlds:
            t0 = time.perf_counter()
            analyze(playbook, w, state=state)
            t_an.append(time.perf_counter() - t0)
        planner = Planner(playbook)
        t_full = []
        for w in worlds:
            t0 = time.perf_counter()
            planner.step(w)
            t_full.append(time.perf_counter() - t0)
        t_full.sort()
        rows.append(
            (
                referee,
                statistics.median(t_an) * 1e6,
                statistics.median(t_full) * 1e6,
                t_full[int(0.9 * len(t_full))] * 1e6,
            )
        )
    return rows


def format_table(rows: list[tuple[str, float, float, float]]) -> str:
    lines = [
        "Full frame, default playbook, Division A, 11 robots a side (keeper outside assignment)",
        f"{'situation (referee)':<24}{'analyze µs':>12}{'frame µs':>12}"
        f"{'frame p90 µs':>14}{'of 1 ms':>9}",
    ]
    for referee, an, full, p90 in rows:
        lines.append(f"{referee:<24}{an:>12.0f}{full:>12.0f}{p90:>14.0f}{full / 1000:>9.0%}")
    lines.append("frame = analyze + cost matrix + minimax assignment + hysteresis (Planner.step).")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rules.bench", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=400, help="frames per situation (default 400)"
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    args = parser.parse_args(argv)
    print(format_table(measure(load_playbook(args.rules), frames=args.frames)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
