"""Who may use the board: same-origin pages only, and the token when it is shared.

viser serves the page and the websocket on one port through the ``websockets`` library, and
passes viser's own page server as that library's ``process_request`` hook, which runs for
every request before the handshake. viser has no option for a check of its own, so
:func:`install` wraps that hook on the ``websockets.asyncio.server.Server`` viser started
(found as the one object holding viser's event loop): a request is checked first and then
handed to viser unchanged. Nothing of viser is forked or patched; if the server cannot be
found the board refuses to start (it never runs unguarded), and a page that connected before
the check was in place is disconnected (it reconnects through the check).

The checks (:func:`refusal`), as Jupyter does them:

- the ``Host`` must be the board's own name when it listens on loopback (a foreign name is a
  DNS-rebinding page);
- a websocket's ``Origin`` must be the board's own address (``http://<Host>``): a page on
  another site that opens ``ws://127.0.0.1:8080`` is refused, and so is a client sending none;
- with a token (required off loopback), every request must carry it: the URL's ``?token=``
  once, after which the page keeps it in a cookie for its assets and its websocket.

Pages cannot ask viser for a public share link (:func:`no_share_links`). Uploads are limited
too (:func:`limit_uploads`): a file larger than ``MAX_UPLOAD`` is dropped
as its transfer starts, or as soon as its parts add up to more, before anything parses it;
all unfinished uploads of a page, and of the board, share one :class:`UploadBudget`.
"""

from __future__ import annotations

import gc
import hmac
import http
import ipaddress
import logging
import os
import re
import secrets
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from http.cookies import CookieError, SimpleCookie
from typing import Any
from urllib.parse import parse_qs, urlsplit

import viser
import websockets.asyncio.server as ws_server
from websockets.http11 import Request, Response

from ..rules.files import FileRefused, read_text_file

MAX_UPLOAD = 1024 * 1024
"""Largest file a page may upload (1 MB)."""

LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})


def is_loopback(host: str) -> bool:
    """Whether binding ``host`` serves this machine only."""
    if host.strip("[]") in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def valid_token(token: str) -> str:
    """``token`` if it is 8 to 128 URL-safe characters (``ValueError`` otherwise)."""
    if not re.fullmatch(r"[A-Za-z0-9_-]{8,128}", token):
        raise ValueError("a token is 8 to 128 characters: letters, digits, '-' and '_'")
    return token


TOKEN_ENV = "ROLECALL_TOKEN"
"""The environment variable ``rolecall serve`` takes its token from (when no option gives one)."""


def chosen_token(
    token: str | None, token_file: str | os.PathLike[str] | None, environ: Mapping[str, str]
) -> str | None:
    """The token a start of the board was given, or None for none.

    ``--token`` shows in the process list to every local user, so the token can come from a
    file (``--token-file``: its first line) or from ``ROLECALL_TOKEN`` instead; an option wins
    over the variable. The token is checked by :func:`valid_token`.

    Raises:
        ValueError: Both options are given, the file cannot be read, or the token is invalid
            (the message names where it came from).
    """
    if token is not None and token_file is not None:
        raise ValueError("give --token or --token-file, not both")
    if token_file is not None:
        try:
            text = read_text_file(token_file, max_bytes=4096)
        except OSError as exc:
            why = exc.why if isinstance(exc, FileRefused) else (exc.strerror or str(exc))
            raise ValueError(f"--token-file {token_file}: {why}") from None
        line = text.strip().splitlines()[0].strip() if text.strip() else ""
        return _checked(line, f"--token-file {token_file}")
    if token is not None:
        return _checked(token, "--token")
    env = environ.get(TOKEN_ENV, "").strip()
    return _checked(env, TOKEN_ENV) if env else None


def _checked(token: str, where: str) -> str:
    try:
        return valid_token(token)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def new_token() -> str:
    """A random token for one start of the board (URL-safe, 128 bits)."""
    return secrets.token_urlsafe(16)


@dataclass(frozen=True)
class Access:
    """What a request must show to be served.

    Attributes:
        port: The board's port.
        loopback: The board listens on this machine only: the Host must be a loopback name.
        token: The token every request must carry, or None.
    """

    port: int
    loopback: bool
    token: str | None

    @property
    def cookie(self) -> str:
        """Name of the cookie that keeps the token (per port: cookies ignore ports)."""
        return f"rolecall-token-{self.port}"


def _host_name(host: str) -> str:
    """``host`` (a Host header or an URL's netloc) without its port, brackets removed."""
    h = host.strip().lower()
    if h.startswith("["):
        return h[1:].partition("]")[0]
    return h.rpartition(":")[0] if h.count(":") == 1 else h


def request_token(access: Access, path: str, headers: Any) -> tuple[str | None, bool]:
    """The token a request carries and whether it came in the URL (else from the cookie)."""
    query = parse_qs(urlsplit(path).query)
    if "token" in query:
        return query["token"][0], True
    jar = SimpleCookie()
    for value in headers.get_all("Cookie") if hasattr(headers, "get_all") else []:
        try:
            jar.load(value)
        except CookieError:
            continue
    morsel = jar.get(access.cookie)
    return (None if morsel is None else morsel.value), False


def _single(headers: Any, name: str) -> tuple[str | None, bool]:
    """The value of header ``name`` and whether it appears at most once."""
    values = headers.get_all(name) if hasattr(headers, "get_all") else [headers.get(name)]
    values = [v for v in values if v is not None]
    return (values[0] if values else None), len(values) <= 1


def refusal(access: Access, path: str, headers: Any) -> tuple[http.HTTPStatus, str] | None:
    """Why a request must be refused (status, message), or None to serve it."""
    host, one_host = _single(headers, "Host")
    origin, one_origin = _single(headers, "Origin")
    if not host or not one_host or not one_origin:
        return (
            http.HTTPStatus.BAD_REQUEST,
            "rolecall: the request must name one Host (and at most one Origin).\n",
        )
    if access.loopback and _host_name(host) not in LOOPBACK_NAMES:
        return (
            http.HTTPStatus.FORBIDDEN,
            f"rolecall: this board answers as localhost only, not as {host!r}.\n",
        )
    if (headers.get("Upgrade") or "").lower() == "websocket":
        expected = {f"http://{host.lower()}", f"https://{host.lower()}"}
        if origin is None or origin.lower().rstrip("/") not in expected:
            return (
                http.HTTPStatus.FORBIDDEN,
                f"rolecall: websocket from origin {origin!r} refused; "
                f"only the board's own page ({sorted(expected)[0]}) may connect.\n",
            )
    if access.token is not None:
        token, _ = request_token(access, path, headers)
        if token is None or not hmac.compare_digest(token.encode(), access.token.encode()):
            return (
                http.HTTPStatus.FORBIDDEN,
                "rolecall: this board needs its token: open the URL with ?token=... that "
                "`rolecall serve` printed.\n",
            )
    return None


ProcessRequest = Callable[[ws_server.ServerConnection, Request], Any]


def guarded(
    access: Access,
    inner: ProcessRequest | None,
    checked: weakref.WeakSet[ws_server.ServerConnection] | None = None,
) -> ProcessRequest:
    """``inner`` (viser's page server) behind the checks of :func:`refusal`.

    A page request that brings a valid token in its URL gets it back as a cookie, which its
    assets and its websocket then carry. Connections that passed go into ``checked``.
    """

    def process_request(connection: ws_server.ServerConnection, request: Request) -> Any:
        why = refusal(access, request.path, request.headers)
        if why is not None:
            status, text = why
            connection.logger.info("refused %s: %s", request.path.partition("?")[0], text.strip())
            return connection.respond(status, text)
        if checked is not None:
            checked.add(connection)
        response = inner(connection, request) if inner is not None else None
        if access.token is not None and isinstance(response, Response):
            token, in_url = request_token(access, request.path, request.headers)
            if in_url and token == access.token:
                response.headers["Set-Cookie"] = (
                    f"{access.cookie}={access.token}; Path=/; HttpOnly; SameSite=Strict"
                )
        return response

    process_request.rolecall_guard = True  # type: ignore[attr-defined]
    return process_request


def websocket_server(server: viser.ViserServer) -> ws_server.Server:
    """The ``websockets`` server viser started for ``server`` (the one holding its loop)."""
    loop = server._websock_server._background_event_loop
    found = [o for o in gc.get_referrers(loop) if isinstance(o, ws_server.Server)]
    if len(found) != 1:
        raise RuntimeError(
            f"found {len(found)} websocket servers on viser's event loop, expected 1: "
            "cannot install the origin and token checks, so the board does not start"
        )
    return found[0]


def install(server: viser.ViserServer, access: Access) -> None:
    """Puts the checks in front of every request ``server`` receives from now on.

    A websocket that did not pass them (one that connected in the instant between viser's
    start and this call) is closed before any of its messages is handled: viser runs its
    connect callbacks before it reads from a connection.
    """
    ws = websocket_server(server)
    quiet_handshake_errors(ws)
    if getattr(ws.process_request, "rolecall_guard", False):
        return
    checked: weakref.WeakSet[ws_server.ServerConnection] = weakref.WeakSet()
    ws.process_request = guarded(access, ws.process_request, checked)
    infra = server._websock_server

    async def backstop(client: Any) -> None:
        connection = infra._live_connections.get(client.client_id)
        if connection is not None and connection not in checked:
            await connection.close(1008, "not checked by rolecall")

    infra.on_client_connect(backstop)
    infra.disconnect_all_clients()
    no_share_links(server)


class OneLineHandshakeErrors(logging.Filter):
    """Turns a failed opening handshake's traceback into one line naming the peer.

    A port scan (connect, then close) or anything that is not HTTP makes ``websockets`` log
    "opening handshake failed" with a 30-line chained traceback; nothing went wrong on the
    board, so one line says who and what instead. viser hides these lines only after its
    first page request, which is why the board filters them itself.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        if record.msg != "opening handshake failed" or not record.exc_info:
            return True
        exc: BaseException | None = record.exc_info[1]
        reasons: list[str] = []
        while exc is not None and len(reasons) < 3:
            reasons.append(str(exc))
            exc = exc.__cause__
        connection = getattr(record, "websocket", None)
        peer = getattr(connection, "remote_address", None)
        who = f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) and len(peer) >= 2 else "a peer"
        record.msg = "rolecall: a connection from %s sent no valid request (%s)"
        record.args = (who, "; ".join(r for r in reasons if r) or "closed")
        record.exc_info = None
        record.exc_text = None
        return True


def quiet_handshake_errors(ws: ws_server.Server) -> None:
    """Logs each failed opening handshake of ``ws`` in one line (see
    :class:`OneLineHandshakeErrors`); adding it twice adds it once."""
    logger = getattr(ws.logger, "logger", ws.logger)
    if isinstance(logger, logging.Logger) and not any(
        isinstance(f, OneLineHandshakeErrors) for f in logger.filters
    ):
        logger.addFilter(OneLineHandshakeErrors())


def no_share_links(server: viser.ViserServer) -> None:
    """Stops pages from asking viser for a public share link (a tunnel to share.viser.studio).

    A share link would put the board on the internet; the board is shared on the network it
    listens on, behind its token. The panel hides the button too.
    """
    from viser import _messages

    server._websock_server.unregister_handler(_messages.ShareUrlRequest)


@dataclass(frozen=True)
class UploadBudget:
    """How much unfinished upload the board keeps in memory, per page and in all.

    viser keeps every part of a file until the last one arrives. One file is capped at
    ``MAX_UPLOAD``, and these caps hold over all the transfers still under way: a page that
    opens many uploads and never finishes them holds at most ``page_bytes`` (the board at most
    ``server_bytes``, whatever the number of pages); what a page held is freed when it goes.

    Attributes:
        page_bytes: Bytes of unfinished uploads one page may hold.
        page_count: Unfinished uploads one page may have open.
        server_bytes: Bytes of unfinished uploads all pages together may hold.
        server_count: Unfinished uploads all pages together may have open.
    """

    page_bytes: int = 2 * MAX_UPLOAD
    page_count: int = 4
    server_bytes: int = 16 * MAX_UPLOAD
    server_count: int = 32


def upload_charge(state: Any) -> int:
    """The bytes an unfinished upload counts for: what it declared or what came, the larger."""
    return max(int(state.get("total_bytes", 0)), int(state.get("transferred_bytes", 0)))


def over_budget(states: dict[str, Any], client_id: int, budget: UploadBudget) -> str | None:
    """Why the unfinished uploads ``states`` (viser's, by transfer) are over ``budget`` for
    the page ``client_id`` or for the board, or None while they fit."""
    page = [s for s in states.values() if s.get("client_id") == client_id]
    if len(page) > budget.page_count:
        return f"a page may have {budget.page_count} uploads under way at once"
    if sum(upload_charge(s) for s in page) > budget.page_bytes:
        return f"a page's unfinished uploads may hold {budget.page_bytes:,} bytes in all"
    if len(states) > budget.server_count:
        return f"the board takes {budget.server_count} uploads under way at once"
    if sum(upload_charge(s) for s in states.values()) > budget.server_bytes:
        return f"the board's unfinished uploads may hold {budget.server_bytes:,} bytes in all"
    return None


def limit_uploads(
    server: viser.ViserServer,
    on_refused: Callable[[int, str, str], None],
    *,
    max_bytes: int = MAX_UPLOAD,
    budget: UploadBudget | None = None,
) -> None:
    """Drops uploads over ``max_bytes`` or over the ``budget`` while they arrive.

    ``on_refused(client_id, file name, why)`` is called once per refused upload. viser
    buffers upload parts until the whole file is in; these handlers run after viser's own for
    each message and take a refused transfer out of its buffers, so its remaining parts are
    ignored and nothing of it reaches an ``on_upload`` callback. A transfer that sends more
    than it declared is refused as soon as it does. viser drops a page's unfinished uploads
    when the page disconnects, which frees its share of the budget.
    """
    from viser import _messages  # viser's wire messages: the upload is not in its public API

    states: dict[str, Any] = server.gui._current_file_upload_states
    limits = budget if budget is not None else UploadBudget()

    def drop(client_id: int, uuid: str, why: str) -> None:
        state = states.pop(uuid, None)
        if state is not None:
            on_refused(client_id, str(state.get("filename", "")), why)

    def too_large(size: int) -> str:
        return f"it is {size:,} bytes; the limit is {max_bytes:,}"

    def on_start(client_id: int, message: Any) -> None:
        if message.transfer_uuid not in states:
            return
        if message.size_bytes > max_bytes:
            drop(client_id, message.transfer_uuid, too_large(int(message.size_bytes)))
            return
        why = over_budget(states, client_id, limits)
        if why is not None:
            drop(client_id, message.transfer_uuid, why)

    def on_part(client_id: int, message: Any) -> None:
        state = states.get(message.transfer_uuid)
        if state is None:
            return
        came, declared = int(state["transferred_bytes"]), int(state["total_bytes"])
        if came > max_bytes:
            drop(client_id, message.transfer_uuid, too_large(came))
        elif came > declared:
            why = f"it sent {came:,} bytes after declaring {declared:,}"
            drop(client_id, message.transfer_uuid, why)

    ws = server._websock_server
    ws.register_handler(_messages.FileTransferStartUpload, on_start)
    ws.register_handler(_messages.FileTransferPart, on_part)


__all__ = [
    "MAX_UPLOAD",
    "TOKEN_ENV",
    "Access",
    "OneLineHandshakeErrors",
    "UploadBudget",
    "chosen_token",
    "guarded",
    "install",
    "is_loopback",
    "limit_uploads",
    "new_token",
    "no_share_links",
    "over_budget",
    "quiet_handshake_errors",
    "refusal",
    "upload_charge",
    "valid_token",
    "websocket_server",
]
