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

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from ...rules.analyzer import DecisionState, analyze
from ...rules.geometry import Vec
from ...rules.planner import Planner
from ...rules.playbook import Playbook, load_playbook
from ...rules.world import DIVISION_A, Ball, Robot, Team, World
from .solver import field_costs
from .table import Table, print_tables, render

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


def lsa_matrices(rng: random.Random, count: int, *, n: int = 11) -> list[NDArray[np.float64]]:
    """``count`` field-like ``n`` × ``n`` distances (the solver table's :func:`.field_costs`)."""
    gen = np.random.default_rng(rng.randrange(2**32))
    return [field_costs(n, n, gen) for _ in range(count)]


LSA_BATCH = 8
"""Plain LSA calls timed after each frame (each on a new matrix); their mean is one sample."""


def lsa_sample(mats: list[NDArray[np.float64]]) -> float:
    """Mean seconds per plain ``linear_sum_assignment`` call over ``mats``, called in turn."""
    t0 = time.perf_counter()
    for c in mats:
        linear_sum_assignment(c)
    return (time.perf_counter() - t0) / len(mats)


LSA_NOTE = (
    f"LSA = one plain 11x11 scipy linear_sum_assignment on field distances, timed between the "
    f"frames of the same run ({LSA_BATCH} calls on new matrices after each frame, their mean one "
    "sample; the first call finds the caches as the frame left them); x LSA = frame median / "
    "LSA median (issue 22's goal: <= 100)."
)


def measure_cost_models(playbook: Playbook, *, frames: int = 400, seed: int = 7) -> Table:
    """Full frame under ``cost: distance`` and ``cost: time`` on the same moving worlds.

    Returns:
        A row per referee situation: distance frame µs (median), time frame µs (median and p90),
        the plain 11 × 11 LSA µs timed beside them, and the ratios.
    """
    timed = replace(playbook, cost="time")
    table = Table(
        "Full frame by cost model, default playbook, Division A, 11 a side, every robot moving"
        " (up to 2 m/s)",
        {
            "situation (referee)": "",
            "distance": "µs",
            "time": "µs",
            "time p90": "µs",
            "LSA": "µs",
            "time/dist": "x",
            "time x LSA": "x",
            "of 1 ms": "%",
        },
        notes=[
            "time = cost: time (rules/motion.py: time to stop on each task point, 3 m/s, "
            "3 m/s²), same worlds, interleaved in one run.",
            LSA_NOTE.replace("frame median", "time frame median"),
        ],
    )
    for referee in REFEREES:
        rng = random.Random(seed)
        worlds = [with_velocities(random_world(rng, referee), rng)]
        for _ in range(frames - 1):
            worlds.append(jitter(worlds[-1], rng, 0.02))
        mats = lsa_matrices(rng, frames * LSA_BATCH)
        samples: dict[str, list[float]] = {"distance": [], "time": [], "lsa": []}
        planners = {"distance": Planner(playbook), "time": Planner(timed)}
        for k, w in enumerate(worlds):  # interleaved: the same machine load
            for name, planner in planners.items():
                t0 = time.perf_counter()
                planner.step(w)
                samples[name].append(time.perf_counter() - t0)
            samples["lsa"].append(lsa_sample(mats[k * LSA_BATCH : (k + 1) * LSA_BATCH]))
        t_time = sorted(samples["time"])
        dist = statistics.median(samples["distance"]) * 1e6
        tm = statistics.median(t_time) * 1e6
        lsa = statistics.median(samples["lsa"]) * 1e6
        table.add(
            {
                "situation (referee)": referee,
                "distance": dist,
                "time": tm,
                "time p90": t_time[int(0.9 * len(t_time))] * 1e6,
                "LSA": lsa,
                "time/dist": tm / dist,
                "time x LSA": tm / lsa,
                "of 1 ms": tm / 1000,
            }
        )
    return table


_FORMATS: dict[str, str] = {
    "LSA": ".1f",
    "time/dist": ".2f",
    "x LSA": ".0f",
    "time x LSA": ".0f",
    "of 1 ms": ".0%",
}


def format_cost_models(table: Table) -> str:
    """The cost-model table as text."""
    return render(table, _FORMATS)


def situation(
    referee: str, *, frames: int, seed: int
) -> tuple[list[World], list[NDArray[np.float64]]]:
    """A situation's worlds (a random one, then each jittered from the one before, 2 cm a
    frame; at a ball placement the point across the field) and the field-like 11 × 11
    matrices its plain LSA samples solve (:data:`LSA_BATCH` a frame)."""
    rng = random.Random(seed)
    worlds = [random_world(rng, referee)]
    for _ in range(frames - 1):
        worlds.append(jitter(worlds[-1], rng, 0.02))
    if referee.startswith("ball_placement"):  # a placement point across the field
        worlds = [replace(w, placement=Vec(-w.ball.pos.x, w.ball.pos.y)) for w in worlds]
    return worlds, lsa_matrices(rng, frames * LSA_BATCH)


def measure(playbook: Playbook, *, frames: int = 400, seed: int = 7) -> Table:
    """Median and 90th-percentile µs per frame for each referee situation.

    The frames with and without the rulebook (:mod:`rules.sslrules.rulebook`: zones, judging the
    coach's points, moving illegal ones, holding spots) and a plain 11 × 11 LSA call alternate on
    the same worlds.

    Returns:
        A row per referee situation: analyze µs, frame µs without the rulebook, frame µs with it
        (median and p90), the rulebook's µs (median of the per-frame differences), the LSA µs and
        the frame as a multiple of it.
    """
    table = Table(
        "Full frame, default playbook, Division A, 11 robots a side (keeper outside assignment)",
        {
            "situation (referee)": "",
            "analyze": "µs",
            "no rulebook": "µs",
            "frame": "µs",
            "frame p90": "µs",
            "rulebook": "µs",
            "LSA": "µs",
            "x LSA": "x",
            "of 1 ms": "%",
        },
        notes=[
            "frame = analyze + legal points (rulebook) + cost matrix + minimax assignment + "
            "hysteresis + judging (Planner.step); no rulebook = the same frame without the "
            "rulebook; rulebook = median per-frame difference. The three alternate on the same "
            "worlds.",
            LSA_NOTE,
        ],
    )
    for referee in REFEREES:
        worlds, mats = situation(referee, frames=frames, seed=seed)
        state = DecisionState()
        planner = Planner(playbook)
        bare = Planner(playbook, rulebook=False)
        t_an, t_full, t_bare, t_rule, t_lsa = [], [], [], [], []
        for k, w in enumerate(worlds):  # alternating: the machine's load hits them alike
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
            t_lsa.append(lsa_sample(mats[k * LSA_BATCH : (k + 1) * LSA_BATCH]))
        t_full.sort()
        full = statistics.median(t_full) * 1e6
        lsa = statistics.median(t_lsa) * 1e6
        table.add(
            {
                "situation (referee)": referee,
                "analyze": statistics.median(t_an) * 1e6,
                "no rulebook": statistics.median(t_bare) * 1e6,
                "frame": full,
                "frame p90": t_full[int(0.9 * len(t_full))] * 1e6,
                "rulebook": statistics.median(t_rule) * 1e6,
                "LSA": lsa,
                "x LSA": full / lsa,
                "of 1 ms": full / 1000,
            }
        )
    return table


def format_table(table: Table) -> str:
    """The full-frame table as text."""
    return render(table, _FORMATS)


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """Both tables (the full frame, by cost model), keyed as ``rolecall bench --json`` has them."""
    args = _parser().parse_args(argv)
    playbook = load_playbook(args.rules)
    return {
        "frame": measure(playbook, frames=args.frames),
        "frame_cost_models": measure_cost_models(playbook, frames=args.frames),
    }


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.frame", description=__doc__)
    parser.add_argument(
        "--frames", type=int, default=400, help="frames per situation (default 400)"
    )
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the tables as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print both tables (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    formats = {"frame": format_table, "frame_cost_models": format_cost_models}
    return print_tables(tables(argv), formats, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
