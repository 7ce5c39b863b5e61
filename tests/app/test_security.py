"""The board driven as an attacker would: over real HTTP and websocket connections.

Each test starts a board on a free port and talks to it with the ``websockets`` client viser
itself depends on, speaking viser's protocol (msgpack messages; the server's windows are
zstd-compressed): a foreign ``Origin``, no ``Origin``, a DNS-rebinding ``Host``, a missing or
wrong token, path traversal in every box, and uploads over the limit. A test waits for the
board's answer (the handshake's status, or the notification the page gets) and then checks
what is on disk.
"""

from __future__ import annotations

import http.client
from collections.abc import Iterator
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.guard import MAX_UPLOAD
from rolecall.app.server import App, serve
from websockets.exceptions import InvalidStatus

from tests.app.pages import open_page, own_origin
from tests.support import wait_until


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "rules").mkdir()
    (tmp_path / "rules" / "playbook.yaml").write_text(rules.default_playbook_text())
    return tmp_path


@pytest.fixture
def board(folder: Path) -> Iterator[App]:
    app = serve(
        rules=folder / "rules" / "playbook.yaml",
        tests=folder / "tests",
        port=0,
        block=False,
        worker=False,
    )
    yield app
    app.stop()


def refused(app: App, *, origin: str | None, host: str | None = None, **headers: str) -> int:
    """The HTTP status a websocket handshake got (it must be refused)."""
    with pytest.raises(InvalidStatus) as info:
        open_page(app, origin=origin, host=host, **headers)
    return int(info.value.response.status_code)


def files_under(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file()}


# -- who may connect ---------------------------------------------------------------------------


def test_the_boards_own_page_connects(board: App) -> None:
    page = open_page(board)
    assert "Playbook" in page.uuids
    wait_until(lambda: board.presence.pages, "the page to join")
    page.close()


def test_a_foreign_origin_is_refused(board: App) -> None:
    assert refused(board, origin="http://evil.example") == 403
    assert refused(board, origin=f"http://evil.example:{board.port}") == 403
    assert refused(board, origin=f"http://127.0.0.1:{board.port + 1}") == 403
    assert refused(board, origin="null") == 403  # a sandboxed iframe or a file: page


def test_a_websocket_without_origin_is_refused(board: App) -> None:
    assert refused(board, origin=None) == 403


def test_a_dns_rebinding_host_is_refused(board: App) -> None:
    # A page of evil.example whose name now resolves to 127.0.0.1: Origin and Host agree.
    host = f"evil.example:{board.port}"
    assert refused(board, origin=f"http://{host}", host="evil.example") == 403
    conn = http.client.HTTPConnection("127.0.0.1", board.port, timeout=10)
    conn.request("GET", "/", headers={"Host": host})
    assert conn.getresponse().status == 403
    page = open_page(board, origin=f"http://localhost:{board.port}", host="localhost")
    wait_until(lambda: board.presence.pages, "the page to join")  # its own names are served
    page.close()


def test_nothing_is_handled_from_a_refused_page(board: App, folder: Path) -> None:
    before = files_under(folder)
    text = board.session.rules_text
    with pytest.raises(InvalidStatus):
        open_page(board, origin="http://evil.example")
    assert board.server.get_clients() == {}
    assert board.session.rules_text == text and files_under(folder) == before


@pytest.fixture
def shared_board(folder: Path) -> Iterator[App]:
    """A board as ``--host 0.0.0.0`` serves it: a token is required."""
    app = serve(
        rules=folder / "rules" / "playbook.yaml",
        tests=folder / "tests",
        host="0.0.0.0",
        port=0,
        block=False,
        worker=False,
    )
    yield app
    app.stop()


def http_get(app: App, path: str, **headers: str) -> http.client.HTTPResponse:
    conn = http.client.HTTPConnection("127.0.0.1", app.port, timeout=10)
    conn.request("GET", path, headers=headers)
    return conn.getresponse()


def test_off_loopback_a_token_is_made_printed_and_the_warning_says_why(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    app = serve(rules=folder / "rules" / "playbook.yaml", host="0.0.0.0", port=0, block=False)
    try:
        token = app.access.token
        assert token is not None and len(token) >= 16
        assert app.url.endswith(f"/?token={token}")
        out, err = capsys.readouterr()
        assert f"rolecall board at {app.url}" in out
        assert "anyone who has this URL can edit the board and save the rules" in err
        assert str(folder / "rules" / "playbook.yaml") in err
    finally:
        app.stop()
    again = serve(rules=folder / "rules" / "playbook.yaml", host="0.0.0.0", port=0, block=False)
    try:
        assert again.access.token not in (None, token), "a new token per start"
    finally:
        again.stop()


def test_a_token_given_is_required_on_loopback_too(folder: Path) -> None:
    app = serve(
        rules=folder / "rules" / "playbook.yaml", port=0, block=False, token="coach-team-42"
    )
    try:
        assert app.url.endswith("/?token=coach-team-42")
        assert http_get(app, "/").status == 403
        assert http_get(app, "/?token=coach-team-42").status == 200
    finally:
        app.stop()
    with pytest.raises(ValueError, match="8 to 128"):
        serve(port=0, block=False, token="short")


def test_without_the_token_page_and_websocket_are_refused(shared_board: App) -> None:
    assert http_get(shared_board, "/").status == 403
    assert http_get(shared_board, "/?token=wrong-token-123").status == 403
    assert refused(shared_board, origin=own_origin(shared_board)) == 403
    wrong = f"{shared_board.access.cookie}=wrong-token-123"
    assert refused(shared_board, origin=own_origin(shared_board), Cookie=wrong) == 403


def test_the_token_url_gives_the_page_a_cookie_its_websocket_brings(shared_board: App) -> None:
    token = shared_board.access.token
    page = http_get(shared_board, f"/?token={token}")
    assert page.status == 200 and b"<html" in page.read(4096).lower()
    cookie = page.getheader("Set-Cookie") or ""
    assert cookie.startswith(f"{shared_board.access.cookie}={token};")
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
    ws = open_page(shared_board, Cookie=cookie.split(";")[0])
    assert "Playbook" in ws.uuids
    wait_until(lambda: shared_board.presence.pages, "the page to join")
    ws.close()


def test_a_page_cannot_open_a_public_share_link(board: App) -> None:
    from viser import _messages

    assert _messages.ShareUrlRequest not in board.server._websock_server._incoming_handlers
    page = open_page(board)
    page.send(_messages.ShareUrlRequest())
    page.set("Test name", "sync")  # a message after it: when it is handled, so was the request
    wait_until(lambda: board.panels.rules.test_name.value == "sync", "the next message")
    assert board.server._share_tunnel is None
    page.close()


# -- what a connected page may write -----------------------------------------------------------

TRAVERSALS = [
    "../escaped",
    "../../escaped.yaml",
    "/tmp/escaped.yaml",
    "sub/escaped.yaml",
    "..\\escaped.yaml",
    "C:\\escaped.yaml",
    "C:escaped.yaml",
    "~/.bashrc",
    ".bashrc",
    "..",
    "escaped.sh",
    "x\x00.yaml",
]


@pytest.mark.parametrize("name", TRAVERSALS)
def test_a_test_name_that_is_a_path_is_refused_with_a_notice(
    board: App, folder: Path, name: str
) -> None:
    page = open_page(board)
    before = files_under(folder)
    page.set("Test name", name)
    page.click("Save as test")
    body = page.note("Test not saved")
    assert repr(name) in body or "name" in body
    assert files_under(folder) == before, "nothing written anywhere"
    assert not (folder / "tests").exists(), "no folder created"
    assert not (folder / "escaped.yaml").exists() and not (folder.parent / "escaped").exists()


def test_a_plain_test_name_is_written_in_the_test_folder_only(board: App, folder: Path) -> None:
    page = open_page(board)
    page.set("Test name", "corner")
    page.click("Save as test")
    body = page.note("Test saved")
    written = folder / "tests" / "corner.yaml"
    assert str(written) in body  # the absolute path
    assert files_under(folder) == {folder / "rules" / "playbook.yaml", written}


def test_every_box_with_a_path_writes_nothing_but_the_rules_file(board: App, folder: Path) -> None:
    """Paths in every text box and dropdown, then every button that writes or loads."""
    page = open_page(board)
    evil = str(folder.parent / "evil.yaml")
    for label in ("Test name", "Analyzer shown", "Referee", "Division", "Robot"):
        page.set(label, evil)
    playbook = board.session.rules_text.replace("hysteresis: 0.15", "hysteresis: 0.2")
    page.set("Playbook", playbook)
    n = len(page.notes)
    page.click("Rules", "save")
    assert page.note("Rules saved", since=n) == str(folder / "rules" / "playbook.yaml")
    page.click("Save as test")
    page.note("Test not saved", since=n)
    page.upload("Upload rules", "../../evil.yaml", playbook.encode())
    page.note("Rules applied", since=n)
    page.upload(
        "Upload scenario", "/etc/evil.yaml", rules.dump_scenario(board.session.world).encode()
    )
    page.note("Scenario loaded", since=n)
    assert not Path(evil).exists()
    assert files_under(folder) == {
        folder / "rules" / "playbook.yaml",
        folder / "rules" / "playbook.yaml.bak",
    }
    assert (folder / "rules" / "playbook.yaml").read_text(encoding="utf-8") == playbook


# -- uploads -----------------------------------------------------------------------------------


def big_playbook() -> bytes:
    text = rules.default_playbook_text()
    return (text + "\n# " + "x" * (MAX_UPLOAD + 10) + "\n").encode()


def test_an_upload_over_the_limit_is_refused_before_parsing(board: App) -> None:
    page = open_page(board)
    running = board.session.playbook
    editor = board.panels.rules.editor.value
    page.upload("Upload rules", "big.yaml", big_playbook())
    body = page.note("Upload refused")
    assert "big.yaml" in body and f"{MAX_UPLOAD:,}" in body
    assert board.session.playbook is running and board.panels.rules.editor.value == editor


def test_an_upload_that_lies_about_its_size_is_dropped_as_it_arrives(board: App) -> None:
    page = open_page(board)
    running = board.session.playbook
    page.upload("Upload scenario", "liar.yaml", big_playbook() * 4, declared=100)
    body = page.note("Upload refused")
    assert "liar.yaml" in body
    assert board.session.playbook is running
    assert board.server.gui._current_file_upload_states == {}, "its parts are not kept"


def test_an_upload_at_the_limit_is_read(board: App) -> None:
    page = open_page(board)
    text = rules.default_playbook_text().replace("hysteresis: 0.15", "hysteresis: 0.3")
    page.upload("Upload rules", "mine.yaml", text.encode())
    page.note("Rules applied")
    assert board.session.margin == pytest.approx(0.3)
