"""The *Live* panel of ``rolecall serve --live``: what the feed receives, pause and resume, us.

It sits above the tabs and drives a :class:`~.live_source.LivePlayer`; the player calls
:meth:`LivePanel.refresh` after every round of the frame worker.
"""

from __future__ import annotations

from typing import Any

import viser

from ..panel.widgets import Follower, TabActions
from .live_source import LiveOptions, LivePlayer
from .match_panel import PANEL_ORDER


def live_status(player: LivePlayer, options: LiveOptions | None = None) -> str:
    """The panel's read-out (markdown): live or what-if, packets, the newest frame's age."""
    feed = player.feed
    st = feed.stats
    lines = []
    if player.what_if:
        lines.append("**What-if**: the board shows your edit; *resume* returns to the game")
    elif player.paused:
        lines.append("**Paused**: *resume* returns to the game")
    else:
        lines.append("**Live**")
    age = player.age()
    counts = f"vision {st.vision} · tracker {st.tracker} · referee {st.referee} packets"
    if st.refused:
        why = ", ".join(f"{n} {r}" for r, n in sorted(st.reasons.items(), key=lambda x: -x[1]))
        counts += f" · **{st.refused} refused**" + (f" ({why})" if why else "")
    lines.append(counts)
    source = feed.tracker_source
    if source is not None:
        uuid, name = source
        n = st.other_trackers
        other = f" · {n} packets of other trackers ignored" if n else ""
        lines.append(f"Tracker **{name or uuid}** (`{uuid}`){other}")
    if st.restarts:
        lines.append(f"Tracking restarted {st.restarts}× (the vision clock changed)")
    if age is None:
        where = ", ".join(f"{k} {e}" for k, e in (options.endpoints() if options else []))
        lines.append("Waiting for the first frame" + (f" on {where}" if where else ""))
    else:
        lines.append(f"newest frame {age:.1f} s ago" + (" (**no data**)" if age > 2.0 else ""))
        frame = feed.latest()
        if frame is not None and frame.referee is not None:
            names = {c: frame.referee.team(c).name for c in ("yellow", "blue")}
            us, them = player.us, "blue" if player.us == "yellow" else "yellow"
            lines.append(
                f"{names[us] or us} {frame.referee.team(us).score} : "
                f"{frame.referee.team(them).score} {names[them] or them}"
            )
    side = "+x" if player.defends_positive() else "−x"
    lines.append(f"Us: **{player.us}**, defending vision's {side} goal: drawn on the left")
    if st.problems:
        lines.append(f"last refused: {st.problems[-1]}")
    if st.notices:
        lines.append(f"last notice: {st.notices[-1]}")
    return "  \n".join(lines)


class LivePanel:
    """The *Live* folder (see the module's text).

    Args:
        gui: The server's GUI.
        player: The live game.
        actions: Callbacks into the app.
        options: Where the feed listens (for the read-out).
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        player: LivePlayer,
        actions: TabActions,
        options: LiveOptions | None = None,
    ) -> None:
        self.player = player
        self.actions = actions
        self.options = options
        self.folder = gui.add_folder("Live", order=PANEL_ORDER)
        with self.folder:
            self.status = gui.add_markdown(live_status(player, options))
            self.buttons = gui.add_button_group("Game", ("pause", "resume"))
            self.us = gui.add_dropdown(
                "Us",
                ("yellow", "blue"),
                initial_value=player.us,
                hint="our colour: the board is seen from its side",
            )
        self._follow = Follower(self.us)
        self._bind()
        player.observers.append(self.refresh)

    def _bind(self) -> None:
        p = self.player

        @self.buttons.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            if self.buttons.value == "pause":
                p.pause()
            else:
                p.resume()

        @self.us.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                p.set_us(self.us.value)

    def refresh(self) -> None:
        """Follows the player (the worker, every round)."""
        self.status.content = live_status(self.player, self.options)
        self._follow.show(self.us, self.player.us)


def attach_live(app: Any, options: LiveOptions) -> LivePlayer:
    """Shows the live game on ``app``'s board: the feed started, the panel made.

    Raises:
        OSError: A socket cannot be bound (the message names the address).
    """
    player = LivePlayer(app.session, options.feed(), request_frame=app.request_frame, wake=app.wake)
    player.start()
    actions = TabActions(
        request_frame=app.request_frame, reset_camera=app.reset_camera, notices=app.notices
    )
    app.live_panel = LivePanel(app.server.gui, player, actions, options)
    app.source = player
    return player


__all__ = ["LivePanel", "attach_live", "live_status"]
