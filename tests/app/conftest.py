"""A board for the server tests: the shipped playbook in a temporary folder, no frame worker."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.server import App, serve


@pytest.fixture
def quiet_board(tmp_path: Path) -> Iterator[App]:
    """A running board on a free port whose frames only the test draws."""
    (tmp_path / "playbook.yaml").write_text(rules.default_playbook_text())
    app = serve(
        rules=tmp_path / "playbook.yaml",
        tests=tmp_path / "tests",
        port=0,
        block=False,
        worker=False,
    )
    yield app
    app.stop()
