"""The side panel: the analysis read-out and roles legend above three tabs.

Each tab is its own module that owns its controls (:mod:`.board_tab`, :mod:`.rules_tab`,
:mod:`.timeline_tab`) and edits the session through its locked methods; what they need from
the app comes in as callbacks (:class:`~.widgets.TabActions`), so nothing here imports the
server. The text shown is built by the pure functions of :mod:`.readout`.
"""

from __future__ import annotations

from collections.abc import Mapping

import viser

from ..board.history import Frame
from ..board.session import Session
from ..scene.field import PANEL_WIDTH
from .board_tab import BoardTab
from .readout import analysis_markdown, role_legend
from .rules_tab import RulesTab
from .timeline_tab import TimelineTab
from .widgets import TabActions


class Panels:
    """The side panel of the board.

    Args:
        gui: The server's GUI.
        session: The board's state.
        actions: Callbacks into the app.

    Attributes:
        status: The analysis read-out (markdown).
        legend: The roles legend (markdown).
        board: The *Board* tab.
        rules: The *Rules* tab.
        timeline: The *Timeline* tab.
        top: viser order of a line above everything else (the pages on the board).
    """

    def __init__(self, gui: viser.GuiApi, session: Session, actions: TabActions) -> None:
        self.session = session
        gui.configure_theme(control_width="large", dark_mode=False, show_share_button=False)
        # Docked beside the canvas (not floating over it), narrow enough to leave the field 2/3
        # of a 1280 px window; the tabs come first so the board controls are on screen.
        gui.main_panel.dock_right()
        gui.main_panel.set_width(PANEL_WIDTH)
        # viser orders elements by a global counter from 1: 0 is above everything.
        self.top = 0.0
        with gui.add_folder("Analysis", order=1e6 + 1):
            self.status = gui.add_markdown("Starting…")
        with gui.add_folder("Roles", order=1e6):
            self.legend = gui.add_markdown(role_legend(session.playbook.roles))
        tabs = gui.add_tab_group()
        with tabs.add_tab("Board"):
            self.board = BoardTab(gui, session, actions)
        with tabs.add_tab("Rules"):
            self.rules = RulesTab(gui, session, actions, on_rules_changed=self.rules_changed)
        timeline = tabs.add_tab("Timeline")
        with timeline:
            self.timeline = TimelineTab(gui, timeline, session, actions)

    def rules_changed(self) -> None:
        """New rules run: the legend and the margin slider follow them."""
        self.legend.content = role_legend(self.session.playbook.roles)
        self.timeline.follow_rules()

    def update(self, frame: Frame) -> None:
        """Refreshes the tabs for ``frame`` (call inside ``atomic()``)."""
        self.board.update(frame)
        self.timeline.update(frame)

    def show_status(
        self,
        frame: Frame,
        *,
        role_colors: Mapping[str, str],
        frame_ms: float | None,
        latency_ms: float | None,
    ) -> None:
        """Shows the analysis read-out of ``frame`` with its timing."""
        self.status.content = analysis_markdown(
            frame,
            view=self.session.view_teams,
            role_colors=role_colors,
            frame_ms=frame_ms,
            latency_ms=latency_ms,
            play=self.session.play_tracker.info,
            motion=self.session.playbook.motion,
        )


__all__ = ["Panels"]
