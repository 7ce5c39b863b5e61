"""``rolecall lint`` for the board: the running rules linted in the background after each Apply.

Linting a playbook takes about 0.2 s (every definition, situation and task on a few hundred
sample worlds): far longer than a frame. :class:`LintRunner` runs it on a thread of its own,
started when there is work and gone when there is none, so a drag never waits for it. Only
the newest rules count: rules applied while a lint runs are linted next, and the findings of
rules that no longer run are dropped, never shown.
"""

from __future__ import annotations

import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..rules import Playbook
from ..rules.errors import Location
from ..rules.lint import Finding, lint_playbook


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


class LintRunner:
    """Lints the newest submitted rules on a background thread and reports each result.

    Args:
        on_done: Called on the lint thread with the :class:`LintResult` of the newest rules;
            never for rules that were replaced while they were linted.
        lint: The lint (default :func:`lint_findings`).
    """

    def __init__(
        self,
        on_done: Callable[[LintResult], None],
        *,
        lint: Callable[[Playbook], list[Finding]] = lint_findings,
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


__all__ = ["LintResult", "LintRunner", "lint_findings"]
