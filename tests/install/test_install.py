"""rolecall installs like a well-behaved package: one import name, from a wheel or editable.

These tests build the project the way a user gets it and start the board from an empty folder,
in a fresh virtual environment: the wheel holds nothing but ``rolecall`` at its top level, and
``rolecall serve`` answers HTTP on its port and stops cleanly on Ctrl-C, for a wheel install
and for an editable one (``pip install -e .``, what the README's Development section says).
They are marked ``install`` (``-m "not install"`` skips them); one venv is shared, and pip's
cache makes the dependencies a local copy rather than a download.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
import venv
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.install

PIP_TIMEOUT_S = 600


@dataclass(frozen=True)
class Env:
    """A fresh virtual environment and a copy of the project's source to build from."""

    root: Path
    src: Path
    wheel: Path

    @property
    def bin(self) -> Path:
        return self.root / ("Scripts" if os.name == "nt" else "bin")

    @property
    def python(self) -> str:
        return str(self.bin / "python")

    def pip(self, *args: str) -> None:
        run([self.python, "-m", "pip", "--disable-pip-version-check", "-q", *args])


def run(cmd: list[str], **kwargs: object) -> subprocess.CompletedProcess[str]:
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=PIP_TIMEOUT_S, **kwargs)  # type: ignore[call-overload]
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr}"
    return r  # type: ignore[no-any-return]


def copy_source(dest: Path) -> Path:
    """The files git knows (committed or not, but not ignored): what a clean clone builds."""
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"],
        cwd=ROOT,
        capture_output=True,
        check=False,
    )
    if listed.returncode != 0:
        shutil.copytree(
            ROOT, dest, ignore=shutil.ignore_patterns(".git", ".venv*", "build", "*.egg-info")
        )
        return dest
    for name in filter(None, listed.stdout.decode().split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    return dest


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Env]:
    base = tmp_path_factory.mktemp("install")
    src = copy_source(base / "src")
    dist = base / "dist"
    run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(dist), str(src)])
    (wheel,) = dist.glob("rolecall-*.whl")
    venv.create(base / "venv", with_pip=True)
    yield Env(base / "venv", src, wheel)


def top_level_names(wheel: Path) -> set[str]:
    with zipfile.ZipFile(wheel) as z:
        return {n.split("/")[0] for n in z.namelist() if not n.split("/")[0].endswith(".dist-info")}


def serve_answers(env: Env, *args: str) -> str:
    """Starts the board from an empty folder, fetches its page, stops it with Ctrl-C.

    Returns what the command printed (for the assertions' messages).
    """
    cwd = env.root.parent / f"elsewhere-{time.monotonic_ns()}"
    cwd.mkdir()
    proc = subprocess.Popen(
        [*args, "serve", "--port", "0"],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    out: list[str] = []
    try:
        assert proc.stdout is not None
        url = None
        deadline = time.monotonic() + 60
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            out.append(line)
            m = re.search(r"rolecall board at (http://\S+)", line)
            url = m.group(1) if m else None
        assert url is not None, "no URL printed:\n" + "".join(out)
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200
            assert b"<html" in page.read(4096).lower()
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=20)
        rest = proc.stdout.read()
        out.append(rest)
        assert code == 0, f"exit code {code}:\n" + "".join(out)
        assert "Traceback" not in rest, "".join(out)
        assert list(cwd.iterdir()) == [], "serving wrote into the folder it was started from"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return "".join(out)


def test_wheel_holds_one_top_level_package(env: Env) -> None:
    assert top_level_names(env.wheel) == {"rolecall"}
    with zipfile.ZipFile(env.wheel) as z:
        names = set(z.namelist())
    for data in (
        "rolecall/rules/data/default_playbook.yaml",
        "rolecall/static/scenarios/fig6_sequence.yaml",
        "rolecall/__main__.py",
        "rolecall/rules/sources/ssl_log_pb2.py",
        "rolecall/rules/sources/ssl_log.proto",
    ):
        assert data in names
    assert not any(n.startswith("rolecall/tests/") for n in names)


def test_wheel_install_serves_from_any_folder(env: Env) -> None:
    env.pip("install", str(env.wheel))
    serve_answers(env, str(env.bin / "rolecall"))


def test_zipped_install_reads_its_data(env: Env) -> None:
    # A wheel is a zip archive: imported from it directly, there is no file-system path to
    # the package data, so this is what importlib.resources must cope with.
    env.pip("install", str(env.wheel))
    code = (
        "import rolecall, rolecall.app.server as s, rolecall.rules as r;"
        "assert '.whl' in rolecall.__file__, rolecall.__file__;"
        "pb = r.load_playbook(); sc = s.default_scenario();"
        "print(len(pb.roles), len(sc.keyframes))"
    )
    r = run([env.python, "-c", code], env={**os.environ, "PYTHONPATH": str(env.wheel)})
    roles, frames = map(int, r.stdout.split())
    assert roles >= 7 and frames >= 2


def test_editable_install_serves_from_any_folder(env: Env) -> None:
    env.pip("install", "-e", str(env.src))
    serve_answers(env, str(env.bin / "rolecall"))
    serve_answers(env, env.python, "-m", "rolecall")
    # Editable means the source folder is what runs.
    r = run([env.python, "-c", "import rolecall.rules as r; print(r.__file__)"], cwd=env.root)
    assert Path(r.stdout.strip()).resolve().is_relative_to(env.src.resolve())
