"""Pinned frames: what :meth:`Planner.step` decided on a few hundred fixed worlds.

The speed work on the analyzer, the rulebook and the solver must not change a single result.
This module builds the same frames every run (fixed seeds: the full-frame benchmark's worlds,
random legal worlds of both divisions for both teams, the shipped scenarios, the old playbook,
both cost models, with and without the rulebook) and turns each :class:`FrameResult` into plain
data, floats exact. ``tests/rules/test_frames_pinned.py`` compares them with
``tests/data/pinned_frames.json.gz``, written by this script from the code before the speed
work::

    python tests/rules/frames_fixture.py            # rewrite the fixture (only on purpose)
    python tests/rules/frames_fixture.py --check    # compare, print the first differences

Rewrite it only when a change of results is intended, and say so in the commit.
"""

from __future__ import annotations

import argparse
import dataclasses
import gzip
import json
import math
import random
import sys
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from rolecall.app.bench.frame import REFEREES, jitter, random_world, with_velocities
from rolecall.rules import load_playbook
from rolecall.rules.analyzer import DecisionState, _Frame
from rolecall.rules.errors import RuleError
from rolecall.rules.geometry import Vec
from rolecall.rules.planner import FrameResult, Planner
from rolecall.rules.playbook import Playbook
from rolecall.rules.scenario import NotAScenario, load_scenario
from rolecall.rules.shapes import Shape
from rolecall.rules.sslrules.inplay import BallInPlay, PlayState
from rolecall.rules.testing.sampling import sample_frames
from rolecall.rules.world import World

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "data" / "pinned_frames.json.gz"
OLD_PLAYBOOK = ROOT / "tests" / "data" / "old_playbook.yaml"


NOT_RECORDED = frozenset({"source", "at"})
"""Fields added after the recording (where a point comes from in the playbook): the pinned
comparison leaves them out and ``test_frames_pinned`` checks them against the playbooks."""


def canon(obj: Any) -> Any:
    """Plain JSON data for anything a frame holds (floats kept exact: ``repr`` round-trips)."""
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else repr(obj)
    if isinstance(obj, (np.floating, np.integer)):
        return canon(obj.item())
    if isinstance(obj, np.ndarray):
        return canon(obj.tolist())
    if isinstance(obj, Vec):
        return [canon(obj.x), canon(obj.y)]
    if isinstance(obj, Shape):
        return canon(obj.describe())
    if isinstance(obj, RuleError):
        return {"error": type(obj).__name__, "text": str(obj)}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            f.name: canon(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if f.name not in NOT_RECORDED
        }
    if isinstance(obj, dict):
        return [[canon(k), canon(v)] for k, v in obj.items()]  # order kept, keys any type
    if isinstance(obj, (list, tuple)):
        return [canon(v) for v in obj]
    if isinstance(obj, (set, frozenset)):
        return sorted(canon(v) for v in obj)
    raise TypeError(f"cannot pin {type(obj).__name__}")


def record(frame: FrameResult) -> dict[str, Any]:
    """Everything a frame decided, as plain data (the step's own timing left out)."""
    out = {f.name: getattr(frame, f.name) for f in dataclasses.fields(frame)}
    del out["elapsed_ms"]
    return {k: canon(v) for k, v in out.items()}


def _runs() -> Iterator[tuple[str, Planner, list[Any]]]:
    """(label, planner, [(world, play)...]) for every pinned run; each run is one sequence."""
    shipped = load_playbook()
    old = load_playbook(str(OLD_PLAYBOOK))
    timed = replace(shipped, cost="time")
    for referee in REFEREES:  # the benchmark's worlds: jittered play, one planner each
        rng = random.Random(f"pinned:{referee}")
        worlds = [random_world(rng, referee)]
        for _ in range(24):
            worlds.append(jitter(worlds[-1], rng, 0.05))
        if referee.startswith("ball_placement"):
            worlds = [replace(w, placement=Vec(-w.ball.pos.x, w.ball.pos.y)) for w in worlds]
        pairs = [(w, None) for w in worlds]
        yield f"bench {referee}", Planner(shipped), pairs
        yield f"bench {referee} them", Planner(shipped, team="them"), pairs[:10]
        yield f"bench {referee} no rulebook", Planner(shipped, rulebook=False), pairs[:8]
        yield f"bench {referee} old playbook", Planner(old), pairs[:8]
        moving = [(with_velocities(w, rng), None) for w in worlds[:12]]
        yield f"bench {referee} cost time", Planner(timed), moving
        yield f"bench {referee} cost time them", Planner(timed, team="them"), moving[:6]
    samples = sample_frames(seed=20, per_command=2)
    for team in ("us", "them"):
        for book, name in ((shipped, "shipped"), (old, "old")):
            chosen = samples if book is shipped else samples[::3]
            yield (
                f"samples {name} {team}",
                Planner(book, team=team),
                [(s.world, s.play) for s in chosen],
            )
    for path in sorted((ROOT / "static" / "scenarios").glob("*.yaml")):
        try:
            sc = load_scenario(path)
        except NotAScenario:  # a rules file beside the scenarios
            continue
        book = shipped if sc.rules_path is None else load_playbook(str(sc.rules_path))
        if sc.is_sequence:
            tracker = BallInPlay()
            pairs = []
            for i in range(0, int(sc.duration * 10) + 1):
                w = sc.world_at(i / 10)
                pairs.append((w, tracker.update(w, t=i / 10)))
        else:
            pairs = [(sc.world, None)]
        yield f"scenario {path.name}", Planner(book), pairs


def _budget_used(playbook: Playbook, world: World, play: PlayState | None) -> int:
    """Steps of work the analyzer charged for one frame (the budget's semantics, pinned)."""
    frame = _Frame(playbook, world, DecisionState(), play)
    frame.run()
    return frame.scope.budget.used


def frames() -> list[dict[str, Any]]:
    """Every pinned frame, in order, each with the run it belongs to; then the work each
    sampled world charged to the budget."""
    out = []
    for label, planner, pairs in _runs():
        for i, (world, play) in enumerate(pairs):
            out.append({"run": label, "index": i, **record(planner.step(world, play=play))})
    books = {"shipped": load_playbook(), "old": load_playbook(str(OLD_PLAYBOOK))}
    for name, book in books.items():
        for i, s in enumerate(sample_frames(seed=21, per_command=2)):
            used = _budget_used(book, s.world, s.play)
            out.append({"run": f"budget {name}", "index": i, "used": used})
    return out


def load() -> list[dict[str, Any]]:
    with gzip.open(FIXTURE, "rt", encoding="utf-8") as f:
        data: list[dict[str, Any]] = json.load(f)
    return data


def differences(expected: list[dict[str, Any]], got: list[dict[str, Any]]) -> list[str]:
    """One line per differing field (``run #index field``), empty when identical."""
    lines = []
    if len(expected) != len(got):
        lines.append(f"{len(got)} frames, expected {len(expected)}")
    for e, g in zip(expected, got, strict=False):
        for key in e.keys() | g.keys():
            if e.get(key) != g.get(key):
                lines.append(
                    f"{e['run']} #{e['index']} {key}: expected {e.get(key)!r:.300}, "
                    f"got {g.get(key)!r:.300}"
                )
    return lines


def _same_json(data: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``data`` as it reads back from JSON (tuples become lists)."""
    out: list[dict[str, Any]] = json.loads(json.dumps(data))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    got = _same_json(frames())
    if args.check:
        diff = differences(load(), got)
        print("\n".join(diff[:40]) or f"{len(got)} frames identical")
        return 1 if diff else 0
    FIXTURE.parent.mkdir(parents=True, exist_ok=True)
    with gzip.GzipFile(FIXTURE, "wb", mtime=0) as f:
        f.write(json.dumps(got, separators=(",", ":")).encode("utf-8"))
    print(f"wrote {len(got)} frames to {FIXTURE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["FIXTURE", "canon", "differences", "frames", "load", "record"]
