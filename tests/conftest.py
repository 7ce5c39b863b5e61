"""Shared fixtures."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "static" / "scenarios"


@pytest.fixture(scope="session")
def playbook():  # type: ignore[no-untyped-def]
    from rolecall.rules import load_playbook

    return load_playbook()


def run_rolecall(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``python -m rolecall ARGS`` from the repository, its output captured, stdin closed (a
    command that blocks raises ``TimeoutExpired`` after ``timeout`` seconds)."""
    return subprocess.run(
        [sys.executable, "-m", "rolecall", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )


def record_notices(app: Any, monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, str]]:
    """The ``(title, body)`` of every notice ``app`` gives from now on (still shown)."""
    said: list[tuple[str, str]] = []
    notify = app.notices.notify

    def record(client: Any, title: str, body: str, **kw: Any) -> None:
        said.append((title, body))
        notify(client, title, body, **kw)

    monkeypatch.setattr(app.notices, "notify", record)
    return said
