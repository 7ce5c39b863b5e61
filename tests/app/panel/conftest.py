"""The panel tests' board: the shared quiet board with its first frame drawn."""

from __future__ import annotations

import pytest
from rolecall.app.server import App


@pytest.fixture
def app(quiet_board: App) -> App:
    """A running board (the shipped playbook, no frame worker) that has drawn a frame."""
    quiet_board.process()
    return quiet_board
