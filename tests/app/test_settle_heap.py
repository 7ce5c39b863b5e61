"""The long-running board sets what it loaded aside from the garbage collector (issue 22: at
60 Hz a full collection of everything the process holds is several frames late)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import urllib.request
from pathlib import Path

import pytest
from rolecall.app import server


def test_serve_settles_the_heap_once_the_board_is_loaded(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    calls: list[str] = []

    def settle() -> None:
        calls.append("settled")

    def sleep(_: float) -> None:  # the coach presses Ctrl-C at once
        calls.append("served")
        raise KeyboardInterrupt

    monkeypatch.setattr(server, "settle_heap", settle)
    monkeypatch.setattr(server.time, "sleep", sleep)
    app = server.serve(port=0, tests=tmp_path / "tests", worker=False)  # block=True
    assert calls == ["settled", "served"]  # loaded, settled, then served until interrupted
    assert app.session.playbook is not None


def test_a_settled_heap_leaves_the_collector_only_what_came_after() -> None:
    """In a process of its own: what it freezes stays frozen for the process's life."""
    code = textwrap.dedent(
        """
        import gc, weakref
        from rolecall.app.server import settle_heap

        class Node:
            pass

        loop = Node(); loop.me = loop  # garbage in a cycle, before the board settles
        gone = weakref.ref(loop)
        del loop
        kept = [Node() for _ in range(10_000)]  # what the board loaded
        settle_heap()
        assert gone() is None, "the cycle was collected before the freeze"
        frozen = gc.get_freeze_count()
        later = [Node() for _ in range(100)]  # the frames that come after
        gc.collect()
        tracked = len(gc.get_objects())
        assert frozen > 10_000 and tracked < frozen / 10, (frozen, tracked)
        print("ok", frozen, tracked)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0 and done.stdout.startswith("ok"), done.stderr


def test_a_ctrl_c_while_the_heap_settles_stops_the_board_as_any_other(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The collection takes a moment under load: a coach's Ctrl-C can land in it (CI's
    install test sends one as soon as the page answers)."""

    def interrupted() -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(server, "settle_heap", interrupted)
    try:
        app = server.serve(port=0, tests=tmp_path / "tests", worker=False)
    except KeyboardInterrupt:  # the command would end in a traceback and exit code 130
        pytest.fail("a Ctrl-C while the heap settled escaped serve()")
    with pytest.raises(OSError):  # and it stopped: the port no longer answers
        urllib.request.urlopen(app.url, timeout=5)
