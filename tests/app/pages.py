"""A page without a browser: a websocket client speaking viser's protocol (tests only).

Used by the security tests (as an attacker) and the two-pages tests (as a second coach).
"""

from __future__ import annotations

import socket
import threading
import time
from typing import Any

import msgspec
import viser
import zstandard
from rolecall.app.server import App
from viser import _messages
from websockets.sync.client import ClientConnection, connect

from tests.support import wait_until

PROTOCOL = f"viser-v{viser.__version__}"


class Page:
    """A websocket client that speaks viser's protocol without a browser.

    It reads the server's messages on a thread, keeps each GUI element's uuid by label and
    every notification shown, and sends what a page sends (camera, value updates, clicks,
    uploads), or anything else.
    """

    def __init__(self, ws: ClientConnection) -> None:
        self.ws = ws
        self.uuids: dict[str, str] = {}
        self.notes: list[tuple[str, str]] = []
        self.markdown: dict[str, str] = {}
        self.removed_notes = 0
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.send(
            _messages.ViewerCameraMessage(
                wxyz=(1.0, 0.0, 0.0, 0.0),
                position=(0.0, 0.0, 10.0),
                fov=0.5,
                near=0.01,
                far=100.0,
                image_height=800,
                image_width=1280,
                look_at=(0.0, 0.0, 0.0),
                up_direction=(0.0, 0.0, 1.0),
            )
        )
        wait_until(lambda: "Save as test" in self.uuids, "the panel to arrive")

    def _read(self) -> None:
        dctx = zstandard.ZstdDecompressor()
        while True:
            try:
                raw = self.ws.recv()
            except Exception:
                return
            assert isinstance(raw, bytes)
            n = int.from_bytes(raw[:8], "little")
            c = int.from_bytes(raw[8:16], "little")
            window = msgspec.msgpack.decode(dctx.decompress(raw[16 : 16 + c], max_output_size=n))
            for m in window["messages"]:
                if m["type"] == "RemoveNotificationMessage":
                    self.removed_notes += 1
                if m["type"] == "GuiUpdateMessage":
                    for key in ("content", "_markdown"):
                        if key in m["updates"]:
                            self.markdown[m["uuid"]] = m["updates"][key]
                props = m.get("props")
                if not isinstance(props, dict):
                    continue
                if m["type"] in ("NotificationShowMessage", "NotificationUpdateMessage"):
                    self.notes.append((props["title"], props["body"]))
                elif "label" in props and "uuid" in m:
                    self.uuids[props["label"]] = m["uuid"]
                for key in ("content", "_markdown"):
                    if key in props and "uuid" in m:
                        self.markdown[m["uuid"]] = props[key]

    def send(self, message: Any) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set(self, label: str, value: Any) -> None:
        self.send(_messages.GuiUpdateMessage(self.uuids[label], {"value": value}))

    def click(self, label: str, value: Any = True) -> None:
        self.set(label, value)

    def upload(
        self,
        label: str,
        name: str,
        content: bytes,
        *,
        declared: int | None = None,
        parts_sent: int | None = None,
    ) -> None:
        """Uploads ``content`` in viser's 512 KB parts, declaring ``declared`` bytes.

        ``parts_sent``: send only that many parts (an upload left unfinished)."""
        chunk = 512 * 1024
        parts = [content[i : i + chunk] for i in range(0, len(content), chunk)]
        transfer = f"t-{time.monotonic_ns()}"
        self.send(
            _messages.FileTransferStartUpload(
                source_component_uuid=self.uuids[label],
                transfer_uuid=transfer,
                filename=name,
                mime_type="text/yaml",
                part_count=len(parts),
                size_bytes=len(content) if declared is None else declared,
            )
        )
        for i, part in enumerate(parts[:parts_sent]):
            self.send(_messages.FileTransferPart(self.uuids[label], transfer, i, part))

    def text(self) -> str:
        """Everything the page's markdown shows now."""
        return "\n".join(self.markdown.values())

    def close(self) -> None:
        self.ws.close()
        self._reader.join(timeout=5)

    def note(self, title: str, since: int = 0) -> str:
        """Waits for a notification titled ``title`` (after the first ``since``); its body."""
        found = wait_until(
            lambda: [b for t, b in self.notes[since:] if t == title], f"notice {title!r}"
        )
        return str(found[0])


def own_origin(app: App) -> str:
    return f"http://127.0.0.1:{app.port}"


def open_page(
    app: App, *, origin: str | None = "own", host: str | None = None, **headers: str
) -> Page:
    """A page connected to ``app`` (``host``: the name it uses for the board)."""
    sock = socket.create_connection(("127.0.0.1", app.port), timeout=10)
    ws = connect(
        f"ws://{host or '127.0.0.1'}:{app.port}",
        sock=sock,
        origin=own_origin(app) if origin == "own" else origin,  # type: ignore[arg-type]
        subprotocols=[PROTOCOL],  # type: ignore[list-item]
        additional_headers=headers or None,
        open_timeout=10,
    )
    return Page(ws)
