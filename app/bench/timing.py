"""Timing a bench step: wall and cpu seconds of one call that returns how many things it did."""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["timed"]


def timed(fn: Callable[[], int]) -> tuple[int, float, float]:
    """``fn()``'s count, then the wall seconds and this process's cpu seconds it took."""
    w0, c0 = time.perf_counter(), time.process_time()
    n = fn()
    return n, time.perf_counter() - w0, time.process_time() - c0
