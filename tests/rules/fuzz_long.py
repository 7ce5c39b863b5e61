"""The long fuzz campaign, the hostile files' timings and the work budget's calibration.

Run from the repository root (not collected by pytest)::

    python tests/rules/fuzz_long.py                      # 20,000 inputs per target (minutes)
    python tests/rules/fuzz_long.py --examples 2000      # a shorter campaign
    python tests/rules/fuzz_long.py --hostile            # each hostile file: load, frames, steps
    python tests/rules/fuzz_long.py --calibrate          # time per step of the slowest work
    python tests/rules/fuzz_long.py --sources            # mutated game logs and live packets

The campaign runs the checks of ``tests/rules/test_fuzz.py`` (nothing but RuleError comes out of
the loaders, the compiler and the evaluator) on many more inputs, with a fresh random seed
each run, and prints how many inputs each target got, how they ended, the slowest input and
the process's peak memory. It exits 1 on the first input that breaks a property, printing it.
"""

from __future__ import annotations

import argparse
import contextlib
import resource
import statistics
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "rules"))
sys.path.insert(0, str(ROOT / "tests" / "rules" / "sources"))

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from test_fuzz import (  # noqa: E402
    ESCAPES,
    PLAYBOOK_TEXT,
    SCENARIO_TEXTS,
    check_expression,
    check_playbook,
    check_scenario,
    check_yaml,
    expressions,
    mutations,
    token_soup,
    yaml_soup,
)


def campaign(
    name: str, strategy: st.SearchStrategy[Any], check: Callable[[Any], str], n: int
) -> None:
    counts: Counter[str] = Counter()
    slowest: list[Any] = [0.0, None]

    @settings(
        max_examples=n,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(strategy)
    def run(value: Any) -> None:
        t0 = time.perf_counter()
        counts[check(value)] += 1
        dt = time.perf_counter() - t0
        if dt > slowest[0]:
            slowest[0], slowest[1] = dt, value

    t0 = time.perf_counter()
    run()
    total = sum(counts.values())
    print(
        f"{name:<34}{total:>8,} inputs  {counts['ok']:>7,} ok  {counts['error']:>7,} RuleError"
        f"  slowest {slowest[0] * 1000:6.1f} ms  ({time.perf_counter() - t0:5.0f} s)"
    )
    if slowest[1] is not None:
        # Timed again: a pause of the machine shows as a slowest input that re-runs fast.
        again = []
        for _ in range(3):
            t1 = time.perf_counter()
            check(slowest[1])
            again.append(time.perf_counter() - t1)
        print(f"{'':<34}slowest input, re-run {min(again) * 1000:.1f} ms: {repr(slowest[1])[:100]}")


def fuzz(n: int) -> None:
    print(f"Fuzz campaign, {n:,} inputs asked per target (hypothesis, fresh seed)")
    campaign("YAML loader: character soup", yaml_soup, check_yaml, n)
    campaign(
        "YAML loader: mutated files", mutations([*SCENARIO_TEXTS, PLAYBOOK_TEXT], 10), check_yaml, n
    )
    campaign("playbook loader + a frame", mutations(PLAYBOOK_TEXT), check_playbook, n // 4)
    campaign("scenario loader", mutations(SCENARIO_TEXTS, 8), check_scenario, n)
    campaign("expressions: generated", expressions(), check_expression, n)
    campaign("expressions: token soup", token_soup, check_expression, n)
    campaign("expressions: any text", st.text(max_size=80), check_expression, n)
    print(f"sandbox escape attempts refused: {len(ESCAPES)} (tests/rules/test_fuzz.py)")


def hostile() -> None:
    from rolecall.rules import RuleError, load_playbook, load_scenario
    from rolecall.rules.analyzer import DecisionState, _Frame

    folder = ROOT / "tests" / "hostile"
    sequence = load_scenario(folder / "ball_crosses_halfway.scenario.yaml")
    print(f"{'hostile file':<36}{'load ms':>9}{'frame ms':>10}{'steps':>10}  outcome")
    for path in sorted(folder.glob("*.yaml")):
        if path.name == "ball_crosses_halfway.scenario.yaml":
            continue
        t0 = time.perf_counter()
        try:
            if path.name.endswith(".scenario.yaml"):
                load_scenario(path)
            else:
                pb = load_playbook(path)
        except RuleError as exc:
            load = (time.perf_counter() - t0) * 1000
            print(f"{path.name:<36}{load:>9.1f}{'-':>10}{'-':>10}  load error: {exc.message[:60]}")
            continue
        load = (time.perf_counter() - t0) * 1000
        times, steps, outcome = [], 0, "ran"
        state = DecisionState()
        for kf in sequence.keyframes * 3:  # the ball crosses halfway six times
            frame = _Frame(pb, kf.world, state)
            t0 = time.perf_counter()
            try:
                frame.run()
            except RuleError as exc:
                outcome = f"stopped: {exc.message[:60]}"
            times.append((time.perf_counter() - t0) * 1000)
            steps = max(steps, frame.scope.budget.used)
            if outcome == "ran" and frame.errors:
                outcome = f"error: {frame.errors[0].message[:60]}"
        print(f"{path.name:<36}{load:>9.1f}{max(times):>10.1f}{steps:>10,}  {outcome}")
    print("frame ms = the slowest of 12 frames, analysis only (the solver sees 16 tasks at most)")


CALIBRATION = {
    "arithmetic in nested special forms": (
        "map(range(1000), to=map(range(1000), to=(it * 2 + 1) / 3 - it ** 2 + abs(it - 5)))"
    ),
    "distances over robots": "map(range(1000), to=map(us.robots + them.robots, to=dist(it, ball)))",
    "nearest()": "map(range(1000), to=map(range(100), to=nearest(us.robots, ball.pos)))",
    "count(where=)": "map(range(1000), to=count(range(1000), where=it > 3))",
    "lists compared item by item": "map(range(1000), to=nested == nested2)",
    "strings compared": "map(range(1000), to=map(ss, to=it < s))",
    "min(by=)": "map(range(1000), to=min(xs, by=it))",
    "map(to=it)": "map(range(1000), to=map(range(1000), to=it))",
    "filter(where=)": "map(range(1000), to=filter(xs, where=it > 5000))",
    "in (numbers)": "map(range(1000), to=-1 in xs)",
    "slices": "map(range(1000), to=xs[::-1])",
    "lists joined": "map(range(1000), to=half + half)",
    "sorted(by=)": "map(range(100), to=sorted(xs, by=-it))",
    "sum()": "map(range(1000), to=sum(xs))",
    "range()": "map(range(1000), to=map(range(1000), to=range(1000)))",
    "strings joined": "map(range(1000), to=map(range(100), to=s + s))",
    "sorted()": "map(range(1000), to=len(sorted(xs)))",
    "in (text)": "map(range(1000), to=map(range(100), to='y' in s))",
}


def calibrate() -> None:
    from rolecall.rules.errors import Location
    from rolecall.rules.expr import compile_expr
    from rolecall.rules.expr.budget import WORK_LIMIT, Budget
    from rolecall.rules.expr.scopes import BudgetScope
    from test_fuzz import WORLD

    names: dict[str, Any] = WORLD.expression_names()
    names.update(
        xs=list(range(10_000)),
        half=list(range(5000)),
        s="x" * 5000,
        ss=["x" * 5000] * 1000,
        nested=[list(range(1000))] * 10,
        nested2=[list(range(1000)) for _ in range(10)],
    )
    rows = []
    for what, text in CALIBRATION.items():
        e = compile_expr(text, location=Location("calibrate", 1, 1), names=set(names))
        per_step = []
        for _ in range(5):
            budget = Budget(WORK_LIMIT)
            t0 = time.perf_counter()
            with contextlib.suppress(RuleError):
                e(BudgetScope(names, budget))
            per_step.append((time.perf_counter() - t0) / max(budget.used, 1))
        rows.append((min(per_step), statistics.median(per_step), what))
    print(f"{'kind of work':<38}{'ns/step best':>13}{'median':>8}{'frame at the limit':>20}")
    for best, median, what in sorted(rows, reverse=True):
        print(
            f"{what:<38}{best * 1e9:>13.0f}{median * 1e9:>8.0f}{best * WORK_LIMIT * 1000:>17.1f} ms"
        )
    print(f"limit: {WORK_LIMIT:,} steps a frame; 'frame at the limit' = best ns/step x the limit")


from rolecall.rules import RuleError  # noqa: E402


def sources(n: int) -> None:
    """The checks of ``tests/rules/sources/test_fuzz_sources.py`` on ``n`` logs and ``20 n`` live
    packets."""
    import random
    import tempfile

    from test_fuzz_sources import live_campaign, log_campaign

    seed = random.SystemRandom().randrange(2**32)
    print(f"Game logs and live packets, seed {seed}")
    times: list[float] = []
    last = [time.perf_counter()]

    def tick(_outcome: str) -> None:
        now = time.perf_counter()
        times.append(now - last[0])
        last[0] = now

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="rolecall-fuzz-") as tmp:
        outcomes = log_campaign(n, seed, Path(tmp), report=tick)
    wall = time.perf_counter() - t0
    print(
        f"{'mutated logs (3 s, 2 cameras, tracker)':<40}{n:>7,} logs  "
        + "  ".join(f"{v:,} {k}" for k, v in sorted(outcomes.items()))
        + f"  median {statistics.median(times) * 1000:.0f} ms, slowest {max(times) * 1000:.0f} ms"
        f"  ({wall:.0f} s)"
    )
    t0 = time.perf_counter()
    refused, restarts = live_campaign(20 * n, seed)
    wall = time.perf_counter() - t0
    print(
        f"{'mutated live packets (vision, tracker)':<40}{40 * n:>7,} packets  {refused:,} refused"
        f"  {restarts} restarts  {wall / (40 * n) * 1e6:.0f} µs per packet  ({wall:.0f} s)"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=20_000, help="inputs per target")
    parser.add_argument("--hostile", action="store_true", help="time the hostile files")
    parser.add_argument("--calibrate", action="store_true", help="time per step of work")
    parser.add_argument(
        "--sources", action="store_true", help="mutated game logs and live packets (--examples)"
    )
    args = parser.parse_args()
    if args.hostile:
        hostile()
    if args.calibrate:
        calibrate()
    if args.sources:
        sources(args.examples)
    if not (args.hostile or args.calibrate or args.sources):
        fuzz(args.examples)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1000
    print(f"peak memory of this process: {peak:.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
