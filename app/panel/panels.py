"""The side panel: the analysis read-out and roles legend above three tabs.

Each tab is its own module that owns its controls (:mod:`.board_tab`, :mod:`.rules_tab`,
:mod:`.timeline_tab`) and edits the session through its locked methods; what they need from
the app comes in as callbacks (:class:`~.widgets.TabActions`), so nothing here imports the
server. The text shown is built by the pure functions of :mod:`.readout`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import viser

from ...assign.methods import METHODS
from ..board.history import Frame
from ..board.session import Session
from ..board.standing import Standing
from ..board.world_edits import TeamName
from ..scene.field import PANEL_WIDTH
from ..scene.ghosts import ghosts_for
from .board_tab import BoardTab
from .readout import analysis_markdown, role_legend
from .rules_tab import RulesTab
from .timeline_tab import TimelineTab
from .widgets import TabActions

NO_COMPARISON = "none"
"""The *Compare with* choice that draws no ghost lines."""


def compare_answers(frame: Frame, method: str | None, view: Any) -> Mapping[str, Any] | None:
    """The compared method's answer per viewed team (None when nothing is compared)."""
    return None if method is None else ghosts_for(frame, method, view).answers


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
            self.compare_with = gui.add_dropdown(
                "Compare with",
                (NO_COMPARISON, *METHODS[1:]),
                initial_value=NO_COMPARISON,
                hint="Draw another assignment method's answer as faint lines beside minimax's, "
                "with its bottleneck and total (rolecall compare measures them over a match)",
            )
            self.status = gui.add_markdown("Starting…")

        @self.compare_with.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            actions.request_frame()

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

    @property
    def compare_method(self) -> str | None:
        """The method *Compare with* names, or None."""
        value = str(self.compare_with.value)
        return None if value == NO_COMPARISON else value

    def rules_changed(self) -> None:
        """New rules run: the legend and the margin slider follow them."""
        self.legend.content = role_legend(self.session.playbook.roles)
        self.timeline.follow_rules()

    def update(self, frame: Frame) -> None:
        """Refreshes the tabs for ``frame`` (call inside ``atomic()``)."""
        self.board.update(frame)
        if self.timeline.compare_method != self.compare_method:
            self.timeline.compare_method = self.compare_method
            self.timeline.stale = True
            self.timeline.redraw()  # a new chart shape at once, not after the period
        self.timeline.update(frame)

    def show_status(
        self,
        frame: Frame,
        *,
        role_colors: Mapping[str, str],
        frame_ms: float | None,
        latency_ms: float | None,
        view: Sequence[TeamName],
        standing: Standing,
    ) -> None:
        """Shows the analysis read-out of ``frame`` with its timing, for the teams in ``view``
        and the robots the round found standing in a zone (``standing``, the board's rings')."""
        self.status.content = analysis_markdown(
            frame,
            view=view,
            role_colors=role_colors,
            frame_ms=frame_ms,
            latency_ms=latency_ms,
            play=self.session.play_tracker.info,
            compare=compare_answers(frame, self.compare_method, view),
            motion=self.session.playbook.motion,
            standing=standing,
        )


__all__ = ["Panels"]
