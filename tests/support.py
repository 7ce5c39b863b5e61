"""Helpers the tests share: waiting on a condition (never a fixed sleep).

Import them as ``from tests.support import wait_until``; test modules never import from one
another (shared texts live in :mod:`tests.cases`, the browser helpers in ``tests/e2e/viewer.py``).
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent

POLL = 0.02  # seconds between two looks at the condition


def poll(cond: Callable[[], Any], timeout: float) -> Any:
    """The first true value ``cond()`` gives within ``timeout`` seconds, or the last false one."""
    deadline = time.monotonic() + timeout
    while True:
        value = cond()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(POLL)


def wait_until(
    cond: Callable[[], Any], what: str | Callable[[], str] = "condition", timeout: float = 20.0
) -> Any:
    """Polls ``cond`` until it is true and returns its value.

    Args:
        cond: The condition; called every 20 ms.
        what: What is awaited (text, or a callable giving it), for the timeout's message.
        timeout: Seconds before giving up.

    Raises:
        AssertionError: ``cond`` stayed false for ``timeout`` seconds.
    """
    value = poll(cond, timeout)
    if not value:
        raise AssertionError(f"timed out waiting for {what() if callable(what) else what}")
    return value


def wait_for(cond: Callable[[], Any], timeout: float = 10.0) -> bool:
    """Whether ``cond`` became true within ``timeout`` seconds (for ``assert wait_for(...)``)."""
    return bool(poll(cond, timeout))


def rolecall(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    """``python -m rolecall ARGS`` in a fresh process (text output captured, 2 minutes at most)."""
    return subprocess.run(
        [sys.executable, "-m", "rolecall", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )
