"""Shared fixtures."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "static" / "scenarios"


@pytest.fixture(scope="session")
def playbook():  # type: ignore[no-untyped-def]
    from rolecall.rules import load_playbook

    return load_playbook()
