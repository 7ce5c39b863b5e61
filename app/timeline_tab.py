"""The *Timeline* tab: margin and hysteresis, the score and role charts, sequence playback.

It owns its controls and charts, edits the session through its locked methods and draws
from the session's :class:`~.history.History`. Rebuilding the charts costs more than the rest
of a frame, so :meth:`TimelineTab.update` redraws them at most every ``TIMELINE_PERIOD_S``
and marks a skipped redraw stale: the app draws it once the frames stop.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import viser
import viser.uplot

from .history import Frame
from .readout import TEAM_TITLES
from .session import Session
from .timeline import role_series, score_series
from .widgets import Follower, TabActions, page, set_value
from .world_edits import TeamName

TIMELINE_PERIOD_S = 0.25
"""The timeline redraws at most this often: rebuilding it costs more than the rest of a frame."""

ROBOT_PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
    "#393b79",
    "#637939",
)


class TimelineTab:
    """Controls and charts of the *Timeline* tab (create it inside the tab's ``with`` block).

    Args:
        gui: The server's GUI.
        tab: The tab itself (charts whose series change are made again inside it).
        session: The board's state.
        actions: Callbacks into the app.
    """

    def __init__(
        self, gui: viser.GuiApi, tab: viser.GuiTabHandle, session: Session, actions: TabActions
    ) -> None:
        self.gui = gui
        self.tab = tab
        self.session = session
        self.actions = actions
        s = session
        self.margin = gui.add_slider(
            "Margin (m)", min=0.0, max=2.0, step=0.01, initial_value=round(s.margin, 2)
        )
        self.hysteresis = gui.add_checkbox("Hysteresis", initial_value=s.hysteresis)
        self.scores_plot = gui.add_uplot(
            (np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)),
            (
                viser.uplot.Series(label="frame"),
                viser.uplot.Series(label="optimal", stroke="#1f77b4", width=1.5),
                viser.uplot.Series(label="optimal+margin", stroke="#9ecae1", width=1),
                viser.uplot.Series(label="held", stroke="#d62728", width=2),
                viser.uplot.Series(
                    label="switched",
                    scale="ev",
                    stroke="#2ca02c",
                    width=0,
                    points=viser.uplot.Series_Points(show=True, size=8, fill="#2ca02c"),
                ),
                viser.uplot.Series(
                    label="held back",
                    scale="ev",
                    stroke="#ff7f0e",
                    width=0,
                    points=viser.uplot.Series_Points(show=True, size=6, fill="#ff7f0e"),
                ),
            ),
            title="Bottleneck (m)",
            bands=(viser.uplot.Band(series=(2, 1), fill="rgba(31,119,180,0.12)"),),
            # Markers live on their own fixed scale: NaN (no marker) must not reach an
            # auto-ranged scale, where uPlot would lose the range.
            scales={
                "x": viser.uplot.Scale(time=False),
                "y": viser.uplot.Scale(auto=True),
                "ev": viser.uplot.Scale(auto=False, range=(0.0, 1.0)),
            },
            aspect=1.6,
        )
        self.roles_plot: viser.GuiUplotHandle | None = None
        self._roles_plot_robots: tuple[int, ...] = ()
        self._drawn_at = -math.inf
        self.stale = False
        self.text = gui.add_markdown("")
        self.playback = gui.add_button_group("Sequence", ("play", "pause", "step"))
        self.time = gui.add_slider(
            "Time (s)",
            min=0.0,
            max=max(s.duration, 0.1),
            step=0.05,
            initial_value=0.0,
            disabled=not s.has_sequence,
        )
        self.speed = gui.add_slider(
            "Speed", min=0.1, max=4.0, step=0.1, initial_value=s.playback.speed
        )
        self.simulate = gui.add_checkbox("Simulate our robots", initial_value=s.playback.simulate)
        self.robot_speed = gui.add_slider(
            "Robot speed (m/s)", min=0.2, max=4.0, step=0.1, initial_value=s.playback.robot_speed
        )
        self._follow = Follower(self.time)
        self._bind()

    def _bind(self) -> None:
        s, act = self.session, self.actions

        @self.margin.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.margin = float(self.margin.value)
                act.request_frame()

        @self.hysteresis.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.hysteresis = bool(self.hysteresis.value)
                act.request_frame()

        @self.playback.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.playback_action(self.playback.value, by=page(event))

        @self.time.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.seek(float(self.time.value), by=page(event))
                act.request_frame()

        @self.speed.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(speed=float(self.speed.value))

        @self.simulate.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(simulate=bool(self.simulate.value))
            act.request_frame()

        @self.robot_speed.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(robot_speed=float(self.robot_speed.value))

    def playback_action(self, action: str, *, by: int | None = None) -> None:
        """``play``, ``pause`` or ``step`` (a tenth of a second, times the speed)."""
        s = self.session
        if action == "play":
            s.play(by=by)
        elif action == "pause":
            s.pause()
        elif action == "step":
            s.step_playback(0.1, by=by)
        else:
            raise ValueError(f"unknown playback action {action!r}")
        self.actions.request_frame()

    def follow_rules(self) -> None:
        """The margin slider shows the running rules' margin (new rules bring their own)."""
        set_value(self.margin, round(self.session.margin, 2))

    # -- per frame --------------------------------------------------------------------------

    def update(self, frame: Frame) -> None:
        """Follows ``frame``; redraws the charts at most every ``TIMELINE_PERIOD_S``.

        Call inside ``atomic()``.
        """
        s = self.session
        duration = max(s.duration, 0.1)
        if self.time.max != duration:
            self.time.max = duration
        if self.time.disabled != (not s.has_sequence):
            self.time.disabled = not s.has_sequence
        if s.has_sequence:
            self._follow.show(self.time, round(s.playback.time, 2))
        self.stale = True
        if time.monotonic() - self._drawn_at >= TIMELINE_PERIOD_S:
            self.redraw()

    def redraw(self) -> None:
        """Redraws the charts from the session's history (call inside ``atomic()``)."""
        self._drawn_at = time.monotonic()
        self.stale = False
        s = self.session
        team: TeamName = s.view_teams[0]
        frames = list(s.history)
        sc = score_series(frames, team, s.margin)
        if len(sc.x) >= 2:
            self.scores_plot.data = (sc.x, sc.optimal, sc.band, sc.held, sc.switched, sc.held_back)
        rs = role_series(frames, team, list(s.playbook.roles))
        if len(rs.x) >= 2 and rs.robots:
            robots = tuple(rs.robots)
            if self.roles_plot is None or robots != self._roles_plot_robots:
                if self.roles_plot is not None:
                    self.roles_plot.remove()
                series = [viser.uplot.Series(label="frame")] + [
                    viser.uplot.Series(
                        label=f"robot {rid}",
                        stroke=ROBOT_PALETTE[i % len(ROBOT_PALETTE)],
                        width=1.5,
                    )
                    for i, rid in enumerate(robots)
                ]
                with self.tab:
                    self.roles_plot = self.gui.add_uplot(
                        (rs.x, *rs.values),
                        tuple(series),
                        title="Role index per robot",
                        scales={
                            "x": viser.uplot.Scale(time=False),
                            "y": viser.uplot.Scale(auto=False, range=(-0.5, len(rs.roles) - 0.5)),
                        },
                        aspect=1.6,
                        order=self.text.order - 0.01,
                    )
                self._roles_plot_robots = robots
            else:
                self.roles_plot.data = (rs.x, *rs.values)
        legend = " · ".join(f"{i} {name}" for i, name in enumerate(rs.roles))
        self.text.content = (
            f"Team shown: **{TEAM_TITLES[team]}** · last {len(frames)} frames · "
            f"{sc.switch_count} switches · {sc.held_count} held back · "
            f"{sum(rs.changes.values())} role changes  \nRole index: {legend}"
        )


__all__ = ["TIMELINE_PERIOD_S", "TimelineTab"]
