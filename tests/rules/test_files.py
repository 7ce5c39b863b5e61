"""Writing files under faults: read-only files, named pipes, kill -9 in the middle of a save."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import rolecall.rules as rules
from rolecall.rules import files
from rolecall.rules.files import (
    TEMP_PATTERN,
    FileTooLarge,
    NotRegularFile,
    ReadOnlyFile,
    atomic_write,
    clean_stale_temps,
    read_text_file,
    temp_path,
)


def finishes(fn: Callable[[], Any], seconds: float = 10.0) -> Any:
    """Runs ``fn`` on a thread; fails (instead of hanging the suite) if it blocks."""
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["value"] = fn()
        except BaseException as exc:
            out["error"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"{fn} blocked for {seconds} s"
    if "error" in out:
        raise out["error"]
    return out.get("value")


def test_atomic_write_has_one_home() -> None:
    import rolecall.rules.scenario as scenario

    assert rules.atomic_write is files.atomic_write
    assert not hasattr(scenario, "atomic_write")  # the old re-export is gone


def test_a_read_only_file_is_not_overwritten(tmp_path: Path) -> None:
    target = tmp_path / "rules.yaml"
    target.write_text("old\n")
    target.chmod(0o444)
    with pytest.raises(ReadOnlyFile, match="read-only") as info:
        atomic_write(target, "new\n", backup=True)
    assert str(target) in str(info.value)
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rules.yaml"], "no .bak, no temp"


def test_a_named_pipe_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "rules.yaml"
    os.mkfifo(fifo)
    with pytest.raises(NotRegularFile, match="named pipe"):
        finishes(lambda: atomic_write(fifo, "x\n", backup=True))
    with pytest.raises(NotRegularFile, match="named pipe"):
        finishes(lambda: read_text_file(fifo))
    link = tmp_path / "link.yaml"
    link.symlink_to(fifo)
    with pytest.raises(NotRegularFile):
        finishes(lambda: atomic_write(link, "x\n"))
    with pytest.raises(NotRegularFile, match="folder"):
        atomic_write(tmp_path, "x\n")


def test_read_text_file_limits_size_and_wants_utf8(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    p.write_bytes(b"a" * 101)
    assert read_text_file(p, max_bytes=101) == "a" * 101
    with pytest.raises(FileTooLarge, match="101 bytes; the limit is 100"):
        read_text_file(p, max_bytes=100)
    p.write_bytes(b"\xff\xfe")
    with pytest.raises(files.FileRefused, match="not UTF-8"):
        read_text_file(p)


def test_a_missing_folder_is_an_error_when_asked(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        atomic_write(tmp_path / "no" / "x.yaml", "x\n", make_folder=False)
    assert not (tmp_path / "no").exists()


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_only_our_stale_temporary_files_are_cleaned(tmp_path: Path) -> None:
    target = tmp_path / "playbook.yaml"
    name = temp_path(target).name
    assert TEMP_PATTERN.match(name), name
    stale = tmp_path / f".playbook.yaml.rolecall-{dead_pid()}-0123abcd.tmp"
    mine = tmp_path / f".playbook.yaml.rolecall-{os.getpid()}-89abcdef.tmp"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".playbook.yaml.rolecall-{sleeper.pid}-00000000.tmp"
        others = [
            tmp_path / ".playbook.yaml.tmp",
            tmp_path / "notes.rolecall-1-00000000.tmp",
            tmp_path / f".x.rolecall-{dead_pid()}-nothex00.tmp",
        ]
        for p in [stale, mine, live, *others]:
            p.write_text("x")
        folder_like = tmp_path / f".d.rolecall-{dead_pid()}-00000000.tmp"
        folder_like.mkdir()
        assert clean_stale_temps(tmp_path) == sorted([stale, mine])
        assert live.exists() and folder_like.is_dir()
        assert all(p.exists() for p in others)
    finally:
        sleeper.kill()
        sleeper.wait()
    assert clean_stale_temps(tmp_path / "missing") == []


WRITER = r"""
import importlib.util, sys
from pathlib import Path
spec = importlib.util.spec_from_file_location("rolecall_files", sys.argv[1])
files = importlib.util.module_from_spec(spec)
spec.loader.exec_module(files)
target = Path(sys.argv[2])
versions = [Path(p).read_text(encoding="utf-8") for p in sys.argv[3:]]
print("ready", flush=True)
i = 0
while True:
    files.atomic_write(target, versions[i % len(versions)], backup=True)
    i += 1
"""


def test_kill_9_during_saves_loses_nothing_and_start_up_cleans_up(tmp_path: Path) -> None:
    """A writer saving 2 MB playbooks in a loop is killed with SIGKILL, 12 times, at random
    moments. After every kill the file and its .bak each hold one whole version; the
    temporary files the kills left are exactly what clean_stale_temps removes."""
    work = tmp_path / "rules"
    work.mkdir()
    source = tmp_path / "versions"
    source.mkdir()
    versions = []
    for k in range(3):
        body = "".join(f"# version {k} line {i:07d}\n" for i in range(80_000))
        versions.append(f"name: version {k}\n" + body)
        (source / f"v{k}.yaml").write_text(versions[-1], encoding="utf-8")
    target = work / "playbook.yaml"
    target.write_text(versions[0], encoding="utf-8")
    rng = random.Random(20240601)
    left_behind = 0
    kills = 12
    for _ in range(kills):
        proc = subprocess.Popen(
            [
                sys.executable,
                "-c",
                WRITER,
                files.__file__,
                str(target),
                *[str(source / f"v{k}.yaml") for k in range(3)],
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.01, 0.12))  # where in the save loop the kill lands
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        assert proc.returncode == -signal.SIGKILL
        assert target.read_text(encoding="utf-8") in versions, "the rules file is whole"
        bak = work / "playbook.yaml.bak"
        if bak.exists():
            assert bak.read_text(encoding="utf-8") in versions, "the backup is whole"
        temps = [p for p in work.iterdir() if TEMP_PATTERN.match(p.name)]
        left_behind += len(temps)
        assert clean_stale_temps(work) == sorted(temps)
        assert sorted(p.name for p in work.iterdir()) in (
            ["playbook.yaml"],
            ["playbook.yaml", "playbook.yaml.bak"],
        )
    assert left_behind >= 1, "no kill landed inside a save: the test did not test anything"
