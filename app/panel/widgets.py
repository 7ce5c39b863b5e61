"""Small helpers for viser GUI handles shared by the panel's tabs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import viser

from .notices import Notices


@dataclass(frozen=True)
class TabActions:
    """What a tab asks of the app (the tabs never import the server).

    Attributes:
        request_frame: Asks for a new frame after an edit; ``fit_camera=True`` also fits every
            camera to the field once that frame is drawn.
        reset_camera: Brings one page's camera (None: every page's) back to top-down.
        notices: Notifications for the pages.
    """

    request_frame: Callable[..., None]
    reset_camera: Callable[[viser.ClientHandle | None], None]
    notices: Notices


def page(event: viser.GuiEvent[Any]) -> int | None:
    """The id of the page (client) a GUI event came from."""
    return None if event.client is None else event.client.client_id


def set_value(handle: Any, value: Any) -> None:
    """Sets a GUI input's value (viser's setter; mypy sees the property as read-only)."""
    setattr(handle, "value", value)  # noqa: B010


class Follower:
    """Writes values the session changed to controls, never over a coach's newer choice.

    A control shows the session's value (the referee command, the sequence time). Comparing
    with the control instead would write an older frame's value over a choice the coach just
    made and the session has not seen yet: a value is written only when it changed since
    this follower last wrote it.
    """

    def __init__(self, *handles: Any) -> None:
        self._shown: dict[int, Any] = {id(h): h.value for h in handles}

    def show(self, handle: Any, value: Any) -> None:
        if self._shown.get(id(handle)) != value:
            self._shown[id(handle)] = value
            set_value(handle, value)


__all__ = ["Follower", "TabActions", "page", "set_value"]
