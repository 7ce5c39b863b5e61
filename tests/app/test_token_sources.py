"""The board's token from a file or the environment, kept out of the process list (issue 23).

``--token`` is readable by every local user in the process list; ``--token-file PATH`` and
``ROLECALL_TOKEN`` give the same token without showing it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from rolecall.app.cli import main
from rolecall.app.guard import TOKEN_ENV, chosen_token

TOKEN = "team-secret-1234"


def test_the_token_comes_from_the_option_the_file_or_the_environment(tmp_path: Path) -> None:
    file = tmp_path / "token"
    file.write_text(TOKEN + "\n", encoding="utf-8")
    assert chosen_token(None, file, {}) == TOKEN
    assert chosen_token(None, None, {TOKEN_ENV: TOKEN}) == TOKEN
    assert chosen_token("other-token-99", None, {TOKEN_ENV: TOKEN}) == "other-token-99"
    assert chosen_token(None, file, {TOKEN_ENV: "from-the-env-1"}) == TOKEN  # an option wins
    assert chosen_token(None, None, {}) is None
    assert chosen_token(None, None, {TOKEN_ENV: "  "}) is None  # set but empty: none


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("both", "give --token or --token-file, not both"),
        ("missing", "--token-file {file}: No such file or directory"),
        ("folder", "--token-file {file}: is a folder"),
        ("pipe", "--token-file {file}: is a named pipe"),
        ("short", "--token-file {file}: a token is 8 to 128 characters"),
        ("empty", "--token-file {file}: a token is 8 to 128 characters"),
        ("env", f"{TOKEN_ENV}: a token is 8 to 128 characters"),
    ],
)
def test_a_bad_token_source_is_refused_with_a_message(
    tmp_path: Path, setup: str, message: str
) -> None:
    file = tmp_path / "token"
    token, environ = None, {}
    if setup == "both":
        token = TOKEN
        file.write_text(TOKEN)
    elif setup == "folder":
        file.mkdir()
    elif setup == "pipe":
        os.mkfifo(file)
    elif setup == "short":
        file.write_text("abc\n")
    elif setup == "empty":
        file.write_text("\n\n")
    elif setup == "env":
        environ = {TOKEN_ENV: "no spaces allowed"}
    with pytest.raises(ValueError) as info:
        chosen_token(token, None if setup == "env" else file, environ)
    assert message.format(file=file) in str(info.value)


def test_serve_says_what_is_wrong_with_the_token_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nope"
    assert main(["serve", "--port", "0", "--token-file", str(missing)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"error: --token-file {missing}: ") and "Traceback" not in err


@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs /proc")
@pytest.mark.parametrize("source", ["file", "env"])
def test_a_board_started_with_a_hidden_token_uses_it_and_the_process_list_does_not_show_it(
    tmp_path: Path, source: str
) -> None:
    file = tmp_path / "token"
    file.write_text(TOKEN + "\n", encoding="utf-8")
    args = [sys.executable, "-m", "rolecall", "serve", "--port", "0", "--tests", str(tmp_path)]
    env = {k: v for k, v in os.environ.items() if k != TOKEN_ENV}
    if source == "file":
        args += ["--token-file", str(file)]
    else:
        env[TOKEN_ENV] = TOKEN
    proc = subprocess.Popen(
        args, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        url = ""
        for _ in range(40):  # viser's banner comes first
            line = proc.stdout.readline()
            if not line or line.startswith("rolecall board at http://"):
                url = line
                break
        assert f"?token={TOKEN}" in url, url
        cmdline = Path(f"/proc/{proc.pid}/cmdline").read_bytes().decode()
        assert TOKEN not in cmdline
    finally:
        proc.terminate()
        proc.wait(timeout=20)
