"""Every command-line loader refuses a named pipe, a device, a folder and an over-large file at
once, in one line, without a traceback (one safe reader: ``rolecall.rules.files``)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Any

import pytest
from rolecall.rules import files

from tests.conftest import SCENARIOS, run_rolecall

HANG = 60
"""Seconds after which a command counts as blocked (a pipe read blocks for ever)."""


def rolecall(*args: str) -> subprocess.CompletedProcess[str]:
    return run_rolecall(*args, timeout=HANG)  # TimeoutExpired if it blocks on the input


@pytest.fixture
def pipes(tmp_path: Path) -> dict[str, Path]:
    if not hasattr(os, "mkfifo"):
        pytest.skip("no named pipes on this system")
    made = {}
    for name in ("rules.yaml", "scenario.yaml", "snapshot.json", "match.log"):
        os.mkfifo(tmp_path / name)
        made[name] = tmp_path / name
    return made


LOADERS = {
    "check --rules": (["check", "--rules", "{rules}", str(SCENARIOS)], "rules file"),
    "lint --rules": (["lint", "--rules", "{rules}"], "rules file"),
    "audit --rules": (["audit", "--rules", "{rules}", "--quiet"], "rules file"),
    "check": (["check", "{scenario}"], "scenario"),
    "analyze": (["analyze", "{scenario}"], "scenario"),
    "analyze --rules": (
        ["analyze", "--rules", "{rules}", str(SCENARIOS / "fig6_moment_1.yaml")],
        "rules file",
    ),
    "analyze --log": (["analyze", "--log", "{log}"], "cannot open"),
    "cut": (["cut", "--log", "{log}", "--at", "1", "-o", "{out}"], "cannot open"),
    "import-snapshot": (["import-snapshot", "{snapshot}", "-o", "{out}"], "snapshot"),
    "serve --rules": (["serve", "--rules", "{rules}", "--port", "0"], "rules file"),
    "serve --scenario": (["serve", "--scenario", "{scenario}", "--port", "0"], "scenario"),
    "serve --log": (["serve", "--log", "{log}", "--port", "0"], "cannot open"),
}


@pytest.mark.parametrize("command", list(LOADERS))
def test_every_loader_refuses_a_named_pipe_with_one_line(
    command: str, pipes: dict[str, Path], tmp_path: Path
) -> None:
    template, what = LOADERS[command]
    names = {k.partition(".")[0]: str(v) for k, v in pipes.items()}
    names = names | {"log": names["match"], "out": str(tmp_path / "out.yaml")}
    args = [a.format(**names) for a in template]
    r = rolecall(*args)  # raises TimeoutExpired if the command blocks on the pipe
    out = r.stdout + r.stderr
    assert r.returncode != 0, out
    assert "is a named pipe; only regular files are read" in out
    assert what in out
    assert "Traceback" not in out
    assert not (tmp_path / "out.yaml").exists()  # nothing written from a refused input


def test_check_refuses_a_device_and_a_folder_and_an_over_large_file(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:  # sparse: nothing is really written
        fh.truncate(files.MAX_TEXT_BYTES + 1)
    r = rolecall("check", "/dev/zero", str(big))
    out = r.stdout + r.stderr
    assert r.returncode == 1
    assert "/dev/zero:1:1: broken scenario: cannot read scenario: is a device" in out
    assert (
        f"{big}:1:1: broken scenario: cannot read scenario: is {files.MAX_TEXT_BYTES + 1:,}" in out
    )
    assert "Traceback" not in out and "MemoryError" not in out
    r = rolecall("analyze", str(tmp_path))
    assert r.returncode == 1
    assert f"{tmp_path}:1:1: cannot read scenario: is a folder" in r.stderr
    assert "Traceback" not in r.stderr


def test_the_log_reader_refuses_a_device_before_reading() -> None:
    r = rolecall("analyze", "--log", "/dev/zero")
    assert r.returncode != 0
    assert "/dev/zero: cannot open: is a device; only regular files are read" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "read",
    [files.read_text_file, files.read_bytes_file, files.open_regular_file],
    ids=["text", "bytes", "stream"],
)
def test_the_reader_refuses_without_blocking(read: Any, pipes: dict[str, Path]) -> None:
    for path, kind in ((pipes["rules.yaml"], "a named pipe"), (Path("/dev/zero"), "a device")):
        with pytest.raises(files.NotRegularFile, match=f"is {kind}; only regular files are read"):
            read(path)


def test_the_reader_reads_a_regular_file_whole(tmp_path: Path) -> None:
    p = tmp_path / "a.yaml"
    p.write_bytes(b"x: 1\n" * 1000)
    assert files.read_bytes_file(p) == b"x: 1\n" * 1000
    assert files.read_text_file(p) == "x: 1\n" * 1000
    with files.open_regular_file(p) as fh:
        assert fh.read(5) == b"x: 1\n"
    with pytest.raises(files.FileTooLarge, match="is 5,000 bytes; the limit is 4,999"):
        files.read_bytes_file(p, max_bytes=4999)
