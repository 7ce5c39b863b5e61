"""Helpers the tests share: waiting on a condition (never a fixed sleep).

Import them as ``from tests.support import wait_until``; test modules never import from one
another (shared texts live in :mod:`tests.cases`, the browser helpers in ``tests/e2e/viewer.py``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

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
