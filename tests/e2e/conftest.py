"""Fixtures for the browser tests: headless Debian Chromium driven by Python playwright.

Without Chromium or playwright these tests skip (install: ``apt-get install chromium`` and
``pip install playwright``); with ``CI=true`` they fail instead, so CI never skips silently.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rolecall.app.bench.chromium import CHROMIUM, CHROMIUM_ARGS, chromium_path

INSTALL_HINT = (
    "browser tests need Chromium and playwright: "
    "`apt-get install chromium` and `pip install playwright`"
)


def _missing() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed; " + INSTALL_HINT
    if chromium_path() is None:
        return f"no Chromium at {CHROMIUM}; " + INSTALL_HINT
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    reason = _missing()
    if reason is not None:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(reason + " (CI=true: browser tests must run)")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:  # the benches' Chromium, with the same flags
        b = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def board(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """A running board on a free port with a copy of the default playbook and a known world."""
    from rolecall.app.board.session import default_world
    from rolecall.app.server import serve
    from rolecall.rules import default_playbook_text, dump_scenario

    folder: Path = tmp_path_factory.mktemp("board")
    rules_file = folder / "playbook.yaml"
    rules_text = default_playbook_text()
    rules_file.write_text(rules_text, encoding="utf-8")
    scenario_file = folder / "world.yaml"
    scenario_file.write_text(dump_scenario(default_world("division_b")), encoding="utf-8")
    app = serve(
        rules=rules_file,
        scenario=scenario_file,
        tests=folder / "tests",
        port=free_port(),
        block=False,
    )
    try:
        yield app
    finally:
        app.stop()
