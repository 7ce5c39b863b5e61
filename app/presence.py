"""Several pages on one board: who is connected, and what the others just changed.

The board is shared on purpose (a whiteboard for a coaching team): every page sees the same
world and rules. Each page gets a line at the top of its panel naming the pages connected
("page 1 (you) · page 2"), and a short notice when another page edits the board ("page 2:
moved the ball"). A page's notice about one editor is updated in place while that editor
keeps going, so a drag or a series of clicks makes one notice, not a stream.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import viser

from .board.session import Session

ANNOUNCE_S = 8.0
"""How long a notice about another page's edit stays; edits within it update the notice."""


@dataclass
class _Notice:
    handle: viser.NotificationHandle
    shown_at: float


class Presence:
    """The pages connected to ``server`` and the notices of their edits.

    Args:
        server: The viser server.
        session: The shared board (its ``last_edit`` says who changed what).
        order: Where the "on this board" line goes in the panel (viser's element order).
    """

    def __init__(self, server: viser.ViserServer, session: Session, *, order: float) -> None:
        self.server = server
        self.session = session
        self.order = order
        self._lock = threading.Lock()
        self._names: dict[int, str] = {}
        self._lines: dict[int, viser.GuiMarkdownHandle] = {}
        self._notices: dict[tuple[int, int], _Notice] = {}
        self._count = 0
        self._announced = session.edit_count

    def name(self, client_id: int | None) -> str:
        """How the board calls a page (``page 2``)."""
        if client_id is None:
            return "the board"
        return self._names.get(client_id, f"page {client_id + 1}")

    @property
    def pages(self) -> dict[int, str]:
        """Client id → name of the pages connected, in the order they came."""
        with self._lock:
            return dict(self._names)

    def line(self, client_id: int) -> str:
        """The "on this board" line as page ``client_id`` reads it."""
        names = self.pages
        if len(names) <= 1:
            return f"<small>On this board: you ({self.name(client_id)}) only.</small>"
        parts = [f"**{n} (you)**" if cid == client_id else n for cid, n in names.items()]
        return (
            f"<small>On this board: {' · '.join(parts)}: edits are shared, "
            "undo takes back your own first.</small>"
        )

    def joined(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._count += 1
            self._names[client.client_id] = f"page {self._count}"
        line = client.gui.add_markdown("", order=self.order)
        with self._lock:
            self._lines[client.client_id] = line
        self.refresh()

    def left(self, client_id: int) -> None:
        with self._lock:
            self._names.pop(client_id, None)
            self._lines.pop(client_id, None)
            for key in [k for k in self._notices if client_id in k]:
                del self._notices[key]
        self.refresh()

    def refresh(self) -> None:
        """Rewrites every page's "on this board" line."""
        with self._lock:
            lines = dict(self._lines)
        for cid, handle in lines.items():
            handle.content = self.line(cid)

    def announce_edits(self) -> str | None:
        """Tells the other pages about the session's newest edit, once; returns the text."""
        s = self.session
        edit = s.last_edit
        if edit is None or s.edit_count == self._announced:
            return None
        self._announced = s.edit_count
        if edit.by is None:
            return None
        text = f"{self.name(edit.by)}: {edit.label}"
        now = time.monotonic()
        for cid, client in self.server.get_clients().items():
            if cid == edit.by:
                continue
            key = (cid, edit.by)
            with self._lock:
                notice = self._notices.get(key)
            if notice is not None and now - notice.shown_at < ANNOUNCE_S:
                notice.handle.body = text
                continue
            handle = client.add_notification(
                "Edited on another page", text, color="blue", auto_close_seconds=ANNOUNCE_S
            )
            with self._lock:
                self._notices[key] = _Notice(handle, now)
        return text


__all__ = ["ANNOUNCE_S", "Presence"]
