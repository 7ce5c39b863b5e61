"""``rolecall lint`` for the board: the running rules linted in the background after each Apply.

Linting a playbook takes about 0.2 s (every definition, situation and task on a few hundred
sample worlds): far longer than a frame. :class:`LintRunner` waits for it on a thread of its
own, started when there is work and gone when there is none, so a drag never waits for it.
Only the newest rules count: rules applied while a lint runs are linted next, and the findings
of rules that no longer run are dropped, never shown.

The lint itself runs in a helper process at low priority (:class:`ProcessLint`, one per board
process, started on first use): Python threads share one interpreter lock, and a lint on a
thread beside the frame worker made the frames of a drag about three times slower, where the
helper costs them a few per cent (``python -m rolecall.app.bench.lint``). The helper gets the
rules' text and file name and answers with the findings as JSON; if it cannot be started, or
dies, the lint runs on the thread instead (same findings, slower frames meanwhile).

Why not :class:`concurrent.futures.ProcessPoolExecutor`: it would not do the job as well. On
Linux it forks by default, and forking the board (viser's asyncio loop, websocket and frame
threads, their locks) is unsafe; with ``spawn`` or ``forkserver`` each worker re-imports the
parent's ``__main__`` (``rolecall serve``'s command line). A worker that dies breaks the pool
for good (``BrokenProcessPool`` for every later call): it would have to be replaced here just
as the helper is restarted now, and the low priority and the findings cache would still be this
module's. The helper below is a plain ``python -m`` child with one JSON line each way.

Run as ``python -m rolecall.app.board.lint_runner`` this module is that helper.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO, Any

from ...rules import Playbook, parse_playbook
from ...rules.errors import Location
from ...rules.testing.lint import Finding, lint_playbook


@dataclass(frozen=True)
class LintResult:
    """The findings for one set of rules.

    Attributes:
        generation: Which submission this answers (see :meth:`LintRunner.submit`).
        playbook: The rules linted.
        findings: Errors first (by place in the file), then notes.
        context: What the caller passed with the rules (the page that applied them).
    """

    generation: int
    playbook: Playbook
    findings: list[Finding]
    context: Any = None

    @property
    def errors(self) -> int:
        return sum(f.is_error for f in self.findings)

    @property
    def notes(self) -> int:
        return len(self.findings) - self.errors


def lint_findings(playbook: Playbook) -> list[Finding]:
    """The lint's findings for ``playbook``; a lint that itself fails is one error finding."""
    try:
        return lint_playbook(playbook)
    except Exception as exc:  # the lint must never take the board down
        where = Location(playbook.filename, 1, 1)
        return [Finding(where, f"the lint itself failed: {type(exc).__name__}: {exc}")]


def finding_data(f: Finding) -> dict[str, Any]:
    """A finding as JSON-ready data (see :func:`finding_of`)."""
    loc = None if f.location is None else [f.location.file, f.location.line, f.location.column]
    return {
        "location": loc,
        "message": f.message,
        "severity": f.severity,
        "context": f.context,
        "first_world": f.first_world,
        "worlds": f.worlds,
    }


def finding_of(data: dict[str, Any]) -> Finding:
    """The finding :func:`finding_data` wrote."""
    loc = data["location"]
    return Finding(
        None if loc is None else Location(str(loc[0]), int(loc[1]), int(loc[2])),
        str(data["message"]),
        str(data["severity"]),
        data["context"],
        data["first_world"],
        int(data["worlds"]),
    )


def _renamed(findings: list[Finding], old: str, new: str) -> list[Finding]:
    """``findings`` of the file ``old`` as the same text's findings in the file ``new``."""
    if old == new:
        return list(findings)
    out = []
    for f in findings:
        loc = f.location
        if loc is not None and loc.file == old:
            loc = Location(new, loc.line, loc.column)
        out.append(Finding(loc, f.message, f.severity, f.context, f.first_world, f.worlds))
    return out


class ProcessLint:
    """Lints in a helper process, so that the lint never holds the frames' interpreter lock.

    Call it with a playbook; it returns the findings. One helper serves every call (they are
    taken one at a time); it starts on the first call and ends with this process (its input
    closes). When it cannot start or breaks, :func:`lint_findings` runs here instead.

    The findings of the last ``CACHE_SIZE`` rules texts are kept: the same text gives the same
    findings (their locations name the file the rules come from), so Apply of unchanged rules,
    or a second board on the same playbook, answers at once.
    """

    CACHE_SIZE = 16

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._proc: subprocess.Popen[str] | None = None
        self._cache: dict[str, tuple[str, list[Finding]]] = {}
        self.broken: str | None = None
        """Why the helper is not used (None: it is), e.g. it could not be started."""
        self.runs = 0
        """Lints run (not answered from the cache)."""

    def _helper(self) -> subprocess.Popen[str]:
        proc = self._proc
        if proc is None or proc.poll() is not None:
            env = dict(os.environ, PYTHONIOENCODING="utf-8", PYTHONUNBUFFERED="1")
            proc = subprocess.Popen(
                [sys.executable, "-m", "rolecall.app.board.lint_runner"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
                encoding="utf-8",
                env=env,
            )
            self._proc = proc
        return proc

    def __call__(self, playbook: Playbook) -> list[Finding]:
        with self._lock:
            cached = self._cache.get(playbook.text)
            if cached is not None:
                return _renamed(cached[1], cached[0], playbook.filename)
            findings = self.lint_uncached(playbook)
            self._cache[playbook.text] = (playbook.filename, findings)
            while len(self._cache) > self.CACHE_SIZE:
                del self._cache[next(iter(self._cache))]
            return findings

    def lint_uncached(self, playbook: Playbook) -> list[Finding]:
        """Lints ``playbook`` in the helper (started if need be), past the cache."""
        self.runs += 1
        if self.broken is None:
            try:
                proc = self._helper()
                assert proc.stdin is not None and proc.stdout is not None
                request = {"text": playbook.text, "filename": playbook.filename}
                proc.stdin.write(json.dumps(request) + "\n")
                proc.stdin.flush()
                line = proc.stdout.readline()
                if not line:
                    raise EOFError("the lint helper ended")
                answer = json.loads(line)
                if "findings" in answer:
                    return [finding_of(d) for d in answer["findings"]]
                where = Location(playbook.filename, 1, 1)
                return [Finding(where, f"the lint itself failed: {answer['error']}")]
            except (OSError, EOFError, ValueError, KeyError, TypeError) as exc:
                self.broken = f"{type(exc).__name__}: {exc}"
                self.end()
                print(
                    f"rolecall: the lint helper process failed ({self.broken}); the board lints "
                    "on a thread from now on (drags may be slower while it runs)",
                    file=sys.stderr,
                    flush=True,
                )
        return lint_findings(playbook)

    def end(self) -> None:
        """Ends the helper process (the next lint starts a new one)."""
        proc, self._proc = self._proc, None
        if proc is not None:
            try:
                proc.kill()
                proc.wait(timeout=5)
            except OSError:
                pass


SHARED_LINT = ProcessLint()
"""The helper process every board of this process lints with.

Process-wide on purpose, measured: starting a helper and its first lint costs 9.4-10.4 s of
CPU on the 2-core CI machine (three runs, ``ProcessLint()(load_playbook())``), against ~0.2 s
for a lint in a running helper; one helper per board would pay that for every board a process
opens (the tests open 36), and the cache of findings is shared by all of them. A board that
wants its own passes ``lint=ProcessLint()`` to :class:`LintRunner`."""


def serve_lint(stdin: IO[str], stdout: IO[str]) -> None:
    """The helper's loop: one JSON request per line in, one JSON answer per line out.

    A request is ``{"text", "filename"}`` (the rules); the answer ``{"findings": [...]}`` or,
    when the rules do not even load or the lint fails, ``{"error": "..."}``.
    """
    for line in stdin:
        try:
            request = json.loads(line)
            playbook = parse_playbook(request["text"], filename=request["filename"])
            answer: dict[str, Any] = {
                "findings": [finding_data(f) for f in lint_playbook(playbook)]
            }
        except Exception as exc:  # answered, never raised: the board is waiting
            answer = {"error": f"{type(exc).__name__}: {exc}"}
        stdout.write(json.dumps(answer) + "\n")
        stdout.flush()


class LintRunner:
    """Lints the newest submitted rules on a background thread and reports each result.

    Args:
        on_done: Called on the lint thread with the :class:`LintResult` of the newest rules;
            never for rules that were replaced while they were linted.
        lint: The lint (default: :data:`SHARED_LINT`, the helper process).
    """

    def __init__(
        self,
        on_done: Callable[[LintResult], None],
        *,
        lint: Callable[[Playbook], list[Finding]] = SHARED_LINT,
    ) -> None:
        self._on_done = on_done
        self._lint = lint
        self._cond = threading.Condition()
        self._pending: tuple[int, Playbook, Any] | None = None
        self._generation = 0
        self._running = False
        self._closed = False
        self.last: LintResult | None = None
        """The newest result delivered."""

    @property
    def generation(self) -> int:
        """The newest submission's number."""
        return self._generation

    def submit(self, playbook: Playbook, *, context: Any = None) -> int:
        """Queues ``playbook`` for linting (replacing any queued one); returns its number."""
        with self._cond:
            self._generation += 1
            if self._closed:
                return self._generation
            self._pending = (self._generation, playbook, context)
            if not self._running:
                self._running = True
                threading.Thread(target=self._run, name="rolecall-lint", daemon=True).start()
            return self._generation

    def _run(self) -> None:
        while True:
            with self._cond:
                job = self._pending
                self._pending = None
                if job is None:
                    self._running = False
                    self._cond.notify_all()
                    return
            generation, playbook, context = job
            result = LintResult(generation, playbook, self._lint(playbook), context)
            # Delivered under the lock: close() returns only once no delivery is under way.
            with self._cond:
                if self._closed:
                    self._running = False
                    self._cond.notify_all()
                    return
                if generation != self._generation:
                    continue  # newer rules arrived meanwhile: lint those instead
                try:
                    self._on_done(result)
                except Exception:  # showing findings must not stop the lint for later rules
                    traceback.print_exc()
                self.last = result
                self._cond.notify_all()

    def close(self) -> None:
        """Stops linting: nothing queued runs, and nothing is delivered after this returns
        (a lint under way finishes on its own and is dropped)."""
        with self._cond:
            self._closed = True
            self._pending = None

    def wait(self, timeout: float = 30.0) -> bool:
        """Blocks until the newest submission's result was delivered (tests); False on timeout."""
        with self._cond:
            return self._cond.wait_for(
                lambda: (
                    self._generation == 0
                    or (
                        not self._running
                        and self.last is not None
                        and self.last.generation == self._generation
                    )
                ),
                timeout=timeout,
            )


__all__ = [
    "SHARED_LINT",
    "LintResult",
    "LintRunner",
    "ProcessLint",
    "finding_data",
    "finding_of",
    "lint_findings",
    "serve_lint",
]


def _helper_main() -> int:
    """The helper process: low priority, and quiet when the board has gone (its pipes close)."""
    if hasattr(os, "nice"):  # background work: the board's frames come first
        os.nice(10)
    try:
        serve_lint(sys.stdin, sys.stdout)
    except (BrokenPipeError, KeyboardInterrupt):
        # The board ended while a lint ran: nobody to answer. Keep the exit quiet too.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


if __name__ == "__main__":
    raise SystemExit(_helper_main())
