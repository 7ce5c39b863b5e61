"""``rolecall bench`` runs every table: each bench module the command names is found and called."""

from __future__ import annotations

import pytest
from rolecall.app import cli
from rolecall.app.bench import board, compare, floor, frame, logs, solver


def test_rolecall_bench_calls_every_table(monkeypatch: pytest.MonkeyPatch) -> None:
    called: list[str] = []
    for module in (solver, frame, floor, board, logs, compare):
        name = module.__name__.rpartition(".")[2]
        monkeypatch.setattr(module, "main", lambda argv=None, name=name: called.append(name) or 0)
    assert cli.main(["bench", "--quick"]) == 0
    assert called == ["solver", "frame", "floor", "board", "logs", "compare"]
