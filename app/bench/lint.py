"""What the lint after Apply costs a drag: frame times with no lint, a lint on a thread, and a
lint in the helper process (how the board runs it), measured in one process, interleaved.

Run ``python -m rolecall.app.bench.lint [--frames N] [--rounds R]``. Each round draws ``N``
drag frames (the ball moved, the planners run, the scene and panel redrawn, no browser) three
ways: with nothing else running; while :func:`~.lint_runner.lint_findings` lints the running
rules over and over on a thread; while the helper process (:class:`~.lint_runner.ProcessLint`)
does. The ratios are against the frames without a lint of the same run.
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time
from collections.abc import Callable

from ...rules import Playbook, Vec
from ..board.lint_runner import ProcessLint, lint_findings
from ..board.world_edits import Entity
from ..server import App, serve


def _frames(app: App, n: int) -> list[float]:
    out = []
    for k in range(n):
        app.push_drag(Entity.ball(), Vec(-1.0 + 0.01 * (k % 50), 0.3))
        t0 = time.perf_counter()
        app.process()
        out.append((time.perf_counter() - t0) * 1000.0)
    return out


def _busy(lint: Callable[[Playbook], object], playbook: Playbook, stop: threading.Event) -> None:
    while not stop.is_set():
        lint(playbook)


def measure(frames: int = 25, rounds: int = 4) -> dict[str, list[float]]:
    """Frame times (ms) per way, ``frames × rounds`` each, the ways interleaved per round."""
    app = serve(port=0, block=False, worker=False)
    helper = ProcessLint()
    try:
        playbook = app.session.playbook
        helper.lint_uncached(playbook)  # start the helper first: its start-up is not a drag's cost
        _frames(app, 10)
        ways: dict[str, Callable[[Playbook], object] | None] = {
            "no lint": None,
            "lint on a thread": lint_findings,
            "lint in the helper process": helper.lint_uncached,
        }
        out: dict[str, list[float]] = {name: [] for name in ways}
        for _ in range(rounds):
            for name, lint in ways.items():
                if lint is None:
                    out[name] += _frames(app, frames)
                    continue
                stop = threading.Event()
                worker = threading.Thread(target=_busy, args=(lint, playbook, stop))
                worker.start()
                time.sleep(0.1)
                out[name] += _frames(app, frames)
                stop.set()
                worker.join()
        return out
    finally:
        helper.end()
        app.stop()


def report(times: dict[str, list[float]]) -> str:
    """The table: median and 90th percentile per way, and the median's ratio to no lint."""
    base = statistics.median(times["no lint"])
    lines = [
        "| drag frame (server) | median ms | p90 ms | median vs no lint |",
        "|---|---|---|---|",
    ]
    for name, v in times.items():
        s = sorted(v)
        med = statistics.median(s)
        p90 = s[min(len(s) - 1, int(len(s) * 0.9))]
        lines.append(f"| {name} | {med:.1f} | {p90:.1f} | {med / base:.2f}x |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=25, help="frames per way and round")
    parser.add_argument("--rounds", type=int, default=4, help="rounds")
    args = parser.parse_args(argv)
    print(report(measure(args.frames, args.rounds)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
