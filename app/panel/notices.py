"""Notifications on the board's pages: results of a coach's action, errors, other pages' edits.

Error notifications stay until closed; each has a topic (``"rules"``, ``"files"``, ...) and
:meth:`Notices.clear_errors` takes a topic's stale ones away, on every page, once it is
resolved (a successful *Apply* after a broken one clears the rules errors).
"""

from __future__ import annotations

import threading

import viser


class Notices:
    """Notifications for the pages connected to ``server``.

    Args:
        server: The viser server whose clients are notified.
    """

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._lock = threading.Lock()
        self._errors: list[tuple[int, str, viser.NotificationHandle]] = []

    def _clients(self, client: viser.ClientHandle | None) -> list[viser.ClientHandle]:
        return [client] if client is not None else list(self.server.get_clients().values())

    def notify(
        self,
        client: viser.ClientHandle | None,
        title: str,
        body: str,
        *,
        error: bool = False,
        topic: str = "board",
    ) -> None:
        """Shows a notification to ``client`` (or to every page).

        Errors stay until closed or cleared (by ``topic``); other notices close by themselves.
        """
        for c in self._clients(client):
            handle = c.add_notification(
                title,
                body,
                color="red" if error else "green",
                auto_close_seconds=None if error else 4.0,
            )
            if error:
                with self._lock:
                    self._errors.append((c.client_id, topic, handle))

    def clear_errors(self, topic: str) -> int:
        """Removes ``topic``'s error notifications from every page; returns how many."""
        with self._lock:
            gone = [h for _, t, h in self._errors if t == topic]
            self._errors = [e for e in self._errors if e[1] != topic]
        for h in gone:
            h.remove()
        return len(gone)

    def forget(self, client_id: int) -> None:
        """Drops what is kept for a page that left."""
        with self._lock:
            self._errors = [e for e in self._errors if e[0] != client_id]

    def errors_shown(self, topic: str | None = None) -> int:
        """Error notifications still shown (of ``topic``, or all)."""
        with self._lock:
            return sum(topic is None or t == topic for _, t, _ in self._errors)


__all__ = ["Notices"]
