"""The long-running board sets what it loaded aside from the garbage collector (issue 22: at
60 Hz a full collection of everything the process holds is several frames late)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import urllib.request
from pathlib import Path

import pytest
from rolecall.app import server


def test_serve_settles_the_heap_once_the_board_is_loaded(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    calls: list[str] = []
    before = signal.getsignal(signal.SIGINT)

    def coach(url: str) -> None:  # looks at the page, then presses Ctrl-C
        with urllib.request.urlopen(url, timeout=30) as page:
            calls.append(f"served {page.status}")
        os.kill(os.getpid(), signal.SIGINT)

    def settle() -> None:
        calls.append("settled")
        printed = capsys.readouterr().out
        url = re.search(r"rolecall board at (\S+)", printed)
        assert url is not None, printed
        threading.Thread(target=coach, args=(url.group(1),), daemon=True).start()

    monkeypatch.setattr(server, "settle_heap", settle)
    app = server.serve(port=0, tests=tmp_path / "tests", worker=False)  # block=True
    assert calls == ["settled", "served 200"]  # loaded, settled, served until Ctrl-C
    assert signal.getsignal(signal.SIGINT) is before  # pytest's own Ctrl-C is back
    with pytest.raises(OSError):  # and it stopped: the port no longer answers
        urllib.request.urlopen(app.url, timeout=5)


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


def test_a_ctrl_c_that_lands_in_a_finalizer_still_stops_the_board(tmp_path: Path) -> None:
    """CI's install test presses Ctrl-C as soon as the page answers, while the heap settles.
    A ``KeyboardInterrupt`` raised inside a finalizer the collector runs is printed as
    "Exception ignored" and lost; the board must stop all the same (it served on, once)."""
    code = textwrap.dedent(
        """
        import gc, os, signal
        from rolecall.app.server import serve

        class CtrlCInFinalizer:
            def __del__(self):
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(10_000):  # Python looks at signals between instructions
                    pass

        gc.disable()  # the collection settle_heap runs is the one that finds it
        loop = CtrlCInFinalizer(); loop.me = loop; del loop
        serve(port=0, worker=False)
        print("stopped", flush=True)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        check=False,
    )
    assert done.returncode == 0 and "stopped" in done.stdout, done.stdout + done.stderr


def test_sigterm_stops_the_board_as_ctrl_c_does(tmp_path: Path) -> None:
    """A service manager (systemd, docker stop) sends SIGTERM: the board stops cleanly."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "rolecall", "serve", "--port", "0"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        assert proc.stdout is not None
        out = []
        for line in proc.stdout:
            out.append(line)
            if "rolecall board at" in line:
                break
        assert out and "rolecall board at" in out[-1], "".join(out)
        proc.send_signal(signal.SIGTERM)
        code = proc.wait(timeout=60)
        out.append(proc.stdout.read())
        assert code == 0, "".join(out)
        assert "Server stopped" in out[-1] and "Traceback" not in out[-1], "".join(out)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_a_blocking_board_off_the_main_thread_is_refused_before_it_serves(
    tmp_path: Path,
) -> None:
    errors: list[BaseException] = []

    def run() -> None:
        try:
            server.serve(port=0, tests=tmp_path / "tests", worker=False)
        except BaseException as exc:
            errors.append(exc)

    t = threading.Thread(target=run)
    t.start()
    t.join(timeout=60)
    assert not t.is_alive(), "serve(block=True) on a thread served on"
    assert len(errors) == 1 and isinstance(errors[0], ValueError), errors
    assert "main thread" in str(errors[0])
    assert not (tmp_path / "tests").exists()
