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

from ..board.history import Frame
from ..board.session import Session
from ..board.timeline import FRAME_LABEL, MethodSwitches, RoleLanes, role_lanes, score_series
from ..board.world_edits import TeamName
from .charts import Shape, SwapPlot
from .readout import TEAM_TITLES, score_text
from .widgets import Follower, TabActions, page, set_value

TIMELINE_PERIOD_S = 1.0
"""While frames keep coming (playback, a match, a drag) the charts redraw at most this often,
and once more as soon as the frames stop. Not for the server's sake: each chart update costs
the page about as much as drawing a board frame (measured in headless Chromium: at 4 updates a
second the board drew 2.7-3.3 new frames a second, at 1 a second 4.1, with no chart updates
4.4), and the board's frames are what a coach watches."""

IDLE_COLOR = "#999999"
"""Colour of a role the playbook does not list."""
COMPARE_COLOR = "#9467bd"
"""The compared method's switch markers (Compare with): purple, below minimax's green."""
LANE_WIDTH = 9.0
"""Thickness of a robot's lane in the role chart, CSS pixels."""


def scores_shape(x_label: str, unit: str, compare: str | None = None) -> Shape:
    """The score chart's options: x read as ``x_label``, scores in ``unit`` (m or s);
    ``compare``: one more marker series, where that method would have switched."""
    extra = (
        ()
        if compare is None
        else (
            viser.uplot.Series(
                label=f"switched ({compare})",
                scale="ev",
                stroke=COMPARE_COLOR,
                width=0,
                points=viser.uplot.Series_Points(show=True, size=7, fill=COMPARE_COLOR),
            ),
        )
    )
    return {
        "series": (
            viser.uplot.Series(label=x_label),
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
            *extra,
        ),
        "title": f"Bottleneck ({unit})",
        "bands": (viser.uplot.Band(series=(2, 1), fill="rgba(31,119,180,0.12)"),),
        # Markers live on their own fixed scale: NaN (no marker) must not reach an
        # auto-ranged scale, where uPlot would lose the range.
        "scales": {
            "x": viser.uplot.Scale(time=False),
            "y": viser.uplot.Scale(auto=True),
            "ev": viser.uplot.Scale(auto=False, range=(0.0, 1.0)),
        },
        "axes": (viser.uplot.Axis(label=x_label), viser.uplot.Axis()),
        "aspect": 1.6,
    }


def lanes_shape(lanes: RoleLanes, colors: dict[str, str]) -> Shape:
    """The role chart's options: one lane per robot (at y = its id), in each role's colour."""
    series = [viser.uplot.Series(label=lanes.x_label)] + [
        viser.uplot.Series(
            label=f"{rid}: {role}",
            stroke=colors.get(role, IDLE_COLOR),
            width=LANE_WIDTH,
            spanGaps=False,
        )
        for rid, role, _ in lanes.series
    ]
    lo, hi = min(lanes.robots), max(lanes.robots)
    return {
        "series": tuple(series),
        "title": "Role of each robot",
        "scales": {
            "x": viser.uplot.Scale(time=False),
            "y": viser.uplot.Scale(auto=False, range=(lo - 0.5, hi + 0.5)),
        },
        "axes": (
            viser.uplot.Axis(label=lanes.x_label),
            viser.uplot.Axis(label="robot", incrs=(1.0,), space=8, grid={"show": False}),
        ),
        "legend": viser.uplot.Legend(show=False),
        "aspect": max(1.2, 4.0 - 0.2 * len(lanes.robots)),
    }


class TimelineTab:
    """Controls and charts of the *Timeline* tab (create it inside the tab's ``with`` block).

    Args:
        gui: The server's GUI.
        tab: The tab itself (the role chart is made inside it once there are lanes).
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
        unit = s.playbook.cost_unit
        self.margin = gui.add_slider(
            f"Margin ({unit})", min=0.0, max=2.0, step=0.01, initial_value=round(s.margin, 2)
        )
        self.hysteresis = gui.add_checkbox("Hysteresis", initial_value=s.hysteresis)
        self._scores = SwapPlot(
            gui,
            (np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)),
            scores_shape(FRAME_LABEL, unit),
        )
        self._roles: SwapPlot | None = None
        self.compare_method: str | None = None
        """The method *Compare with* names (the panel sets it): its switches are marked too."""
        self._compare = MethodSwitches()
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
        self.loop = gui.add_checkbox(
            "Loop", initial_value=s.playback.loop, hint="Start again at the end (off: stop there)"
        )
        self.simulate = gui.add_checkbox("Simulate our robots", initial_value=s.playback.simulate)
        self.robot_speed = gui.add_slider(
            "Robot speed (m/s)", min=0.2, max=4.0, step=0.1, initial_value=s.playback.robot_speed
        )
        self._follow = Follower(self.time)
        self._bind()

    @property
    def scores_plot(self) -> viser.GuiUplotHandle:
        """The score chart the page shows."""
        return self._scores.handle

    @property
    def roles_plot(self) -> viser.GuiUplotHandle | None:
        """The role chart the page shows (None before the first lanes)."""
        return None if self._roles is None else self._roles.handle

    def _bind(self) -> None:
        s, act = self.session, self.actions

        @self.margin.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                self.set_hysteresis(margin=float(self.margin.value), by=page(event))

        @self.hysteresis.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                self.set_hysteresis(on=bool(self.hysteresis.value), by=page(event))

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

        @self.loop.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(loop=bool(self.loop.value))

        @self.simulate.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(simulate=bool(self.simulate.value))
            act.request_frame()

        @self.robot_speed.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.set_playback(robot_speed=float(self.robot_speed.value))

    def set_hysteresis(
        self, *, margin: float | None = None, on: bool | None = None, by: int | None = None
    ) -> None:
        """Changes the margin or the switch: the shown history is decided again at once."""
        s = self.session
        if margin is not None:
            s.margin = margin
            s.note_edit(f"margin {margin:.2f} {s.playbook.cost_unit}", by=by)
        if on is not None:
            s.hysteresis = on
            s.note_edit(f"hysteresis {'on' if on else 'off'}", by=by)
        self._drawn_at = -math.inf  # the next frame redraws the charts, whatever the period
        self.actions.request_frame()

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
        """The margin slider shows the running rules' margin and cost unit (m or s)."""
        unit = self.session.playbook.cost_unit
        set_value(self.margin, round(self.session.margin, 2))
        if self.margin.label != f"Margin ({unit})":
            self.margin.label = f"Margin ({unit})"
            self._scores.reshape(title=f"Bottleneck ({unit})")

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
        rows = [f.teams[team] for f in frames if team in f.teams]
        unit = rows[-1].cost_unit if rows else s.playbook.cost_unit
        # One chart, one unit: frames scored in another unit (before new rules with another
        # cost:) are not plotted, and the text says so.
        scored = [f for f in frames if team in f.teams and f.teams[team].cost_unit == unit]
        other = len(rows) - len(scored)
        sc = score_series(scored, team, s.margin)
        method = self.compare_method
        shape = scores_shape(sc.x_label, unit, method)
        theirs = (
            None
            if method is None
            else self._compare.series(scored, team, method, s.margin, enabled=s.hysteresis)
        )
        if len(sc.x) >= 2:
            data: tuple[np.ndarray, ...] = (
                sc.x,
                sc.optimal,
                sc.band,
                sc.held,
                sc.switched,
                sc.held_back,
            )
            if theirs is not None:
                data = (*data, theirs)
            self._scores.show(data, shape)
        elif shape != self._scores.shape:
            self._scores.reshape(**shape)
        lanes = role_lanes(frames, team)
        colors = {name: role.color for name, role in s.playbook.roles.items()}
        if len(lanes.x) >= 2 and lanes.series:
            self._draw_lanes(lanes.compacted(), colors)
        legend = " ".join(
            f'<span style="color:{colors.get(role, IDLE_COLOR)}">■</span> {role}'
            for role in lanes.roles
        )
        now = ""
        if rows:
            last = rows[-1]
            now = (
                f"bottleneck {score_text(last.bottleneck, unit)} "
                f"(optimum {score_text(last.optimal_bottleneck, unit)}, "
                f"margin {s.margin:.2f} {s.playbook.cost_unit}) · "
            )
        skipped = (
            f" · {other} earlier frame{'' if other == 1 else 's'} scored in another unit "
            "not plotted"
            if other
            else ""
        )
        compared = (
            "" if theirs is None else f" ({method}: {int(np.count_nonzero(~np.isnan(theirs)))})"
        )
        self.text.content = (
            f"Team shown: **{TEAM_TITLES[team]}** · last {len(frames)} frames · {now}"
            f"{sc.switch_count} switches{compared} · {sc.held_count} held back · "
            f"{sum(lanes.changes.values())} role changes{skipped}  \n{legend}"
        )

    def _draw_lanes(self, lanes: RoleLanes, colors: dict[str, str]) -> None:
        """The role chart: one lane per robot (at y = its id), in the colour of each role."""
        data = (lanes.x, *(v for _, _, v in lanes.series))
        shape = lanes_shape(lanes, colors)
        if self._roles is None:
            with self.tab:
                self._roles = SwapPlot(
                    self.gui, data, shape, order=self.text.order - 0.01, shown=False
                )
        self._roles.show(data, shape)


__all__ = ["TIMELINE_PERIOD_S", "TimelineTab"]
