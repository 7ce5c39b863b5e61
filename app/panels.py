"""The side panel: analysis read-out, board controls, rules editor, timeline and playback.

Text shown in the panel is built by pure functions (:func:`analysis_markdown`, ...) so tests
can check it without a browser. :class:`Panels` owns the viser GUI handles; every callback
only edits the session through the app and asks the worker for a new frame.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import viser
import viser.uplot

from ..rules import FIELD_PRESETS, REFEREE_COMMANDS, FrameResult, Playbook, Role, RuleError, World
from .scene import PANEL_WIDTH
from .session import TEAMS, VIEW_MODES, Entity, Frame, TeamName, entities
from .timeline import role_series, score_series

if TYPE_CHECKING:
    from .server import App

TEAM_TITLES = {"us": "Ours", "them": "Theirs"}
TIMELINE_PERIOD_S = 0.25
"""The timeline redraws at most this often: rebuilding it costs more than the rest of a frame."""


def _m(v: float) -> str:
    return f"{v:.2f} m" if math.isfinite(v) else "–"


def role_legend(roles: Mapping[str, Role]) -> str:
    """Markdown legend: a coloured swatch, name and description per role."""
    lines = []
    for name, role in roles.items():
        lines.append(
            f'<span style="color:{role.color}">■</span> **{name}** {role.description}'.rstrip()
        )
    return "  \n".join(lines)


def team_markdown(team: TeamName, result: FrameResult, role_colors: Mapping[str, str]) -> str:
    """One team's read-out: situation, robot → role, tasks, dropped tasks and scores."""
    out = [f"**{TEAM_TITLES[team]}** situation: `{result.situation or 'none'}`"]
    out.append(
        f"bottleneck {_m(result.bottleneck)} (optimum {_m(result.optimal_bottleneck)}), "
        f"total {_m(result.total)} (optimum {_m(result.optimal_total)})"
        + (" · switched" if result.switched else "")
        + (" · held" if result.held else "")
    )
    who = {key: rid for rid, key in result.assignment.items()}
    rows = ["| robot | role | task |", "|---|---|---|"]
    for rid, role in sorted(result.roles.items()):
        key = result.assignment.get(rid)
        color = role_colors.get(role, "#999999")
        rows.append(f'| {rid} | <span style="color:{color}">■</span> {role} | {key or "–"} |')
    out.append("\n".join(rows))
    task_lines = []
    for t in result.tasks:
        robot = who.get(t.key)
        task_lines.append(
            f"{t.priority}. `{t.key}` ({t.role}) at ({t.point.x:.2f}, {t.point.y:.2f})"
            + (f" ← robot {robot}" if robot is not None else "")
        )
    if task_lines:
        out.append("Tasks:  \n" + "  \n".join(task_lines))
    if result.dropped:
        out.append(
            "Dropped (not enough robots): " + ", ".join(f"`{t.key}`" for t in result.dropped)
        )
    return "\n\n".join(out)


def analysis_markdown(
    frame: Frame | None,
    *,
    view: Sequence[TeamName],
    role_colors: Mapping[str, str],
    frame_ms: float | None = None,
    latency_ms: float | None = None,
) -> str:
    """The analysis read-out for ``frame`` (what the panel shows; also asserted by tests)."""
    if frame is None:
        return "Waiting for the first frame…"
    parts = []
    for team in view:
        result = frame.results.get(team)
        if result is not None:
            parts.append(team_markdown(team, result, role_colors))
    if frame.errors:
        parts.append("**Rule errors**  \n" + "  \n".join(f"`{e}`" for e in frame.errors))
    timing = f"analysis {frame.analysis_ms:.1f} ms"
    if frame_ms is not None:
        timing = f"frame {frame_ms:.1f} ms · " + timing
    if latency_ms is not None:
        timing += f" · drag-to-redraw {latency_ms:.1f} ms"
    parts.append(f"<small>Frame {frame.index}: {timing}</small>")
    return "\n\n".join(parts)


EDITOR_CSS = """<style>
textarea { min-height: 30em !important; font-family: ui-monospace, Menlo, Consolas, monospace
  !important; font-size: 11.5px !important; line-height: 1.35 !important; white-space: pre
  !important; overflow-x: auto !important; tab-size: 2; }
</style>"""


def rules_status(playbook: Playbook, error: RuleError | None) -> str:
    """The line under the editor: which rules run, and the last error in full."""
    running = f"Running `{playbook.filename}` ({len(playbook.roles)} roles)."
    if error is None:
        return running
    return f"**Not applied:** `{error}`  \n{running} (the last good rules keep running)"


def set_value(handle: Any, value: Any) -> None:
    """Sets a GUI input's value (viser's setter; mypy sees the property as read-only)."""
    setattr(handle, "value", value)  # noqa: B010


def robot_options(world: World) -> tuple[str, ...]:
    return tuple(e.label for e in entities(world) if e.kind == "robot") or ("none",)


class Panels:
    """GUI handles of the side panel.

    Args:
        app: The running app (session, scene, worker).
    """

    def __init__(self, app: App) -> None:
        self.app = app
        gui = app.server.gui
        s = app.session
        gui.configure_theme(control_width="large", dark_mode=False)
        gui.main_panel.set_width(PANEL_WIDTH)  # the rules editor needs the room
        with gui.add_folder("Analysis"):
            self.status = gui.add_markdown("Starting…")
        with gui.add_folder("Roles"):
            self.legend = gui.add_markdown(role_legend(s.playbook.roles))
        tabs = gui.add_tab_group()
        with tabs.add_tab("Board"):
            self.reset_view = gui.add_button("Reset view")
            self.view = gui.add_dropdown(
                "Analyzer shown",
                tuple(VIEW_MODES),
                initial_value=s.view,
                hint="ours, theirs, or both (Fig. 3)",
            )
            self.referee = gui.add_dropdown(
                "Referee", REFEREE_COMMANDS, initial_value=s.world.referee
            )
            self.division = gui.add_dropdown(
                "Division",
                tuple(FIELD_PRESETS),
                initial_value=s.world.field.name
                if s.world.field.name in FIELD_PRESETS
                else "division_b",
            )
            self.robot = gui.add_dropdown("Robot", robot_options(s.world))
            self.toggle_out = gui.add_button("Take out / put back")
            self.remove = gui.add_button("Remove robot")
            self.add_robot = gui.add_button_group("Add robot", ("ours", "theirs"))
            self.edit = gui.add_button_group("Edit", ("undo", "redo", "reset"))
        with tabs.add_tab("Rules"):
            # viser's multi-line text is a small textarea: make it an editor-sized, monospaced one.
            gui.add_html(EDITOR_CSS)
            self.editor = gui.add_text("Playbook", s.rules_text, multiline=True)
            self.rules_status = gui.add_markdown(rules_status(s.playbook, None))
            self.rules_buttons = gui.add_button_group(
                "Rules", ("apply", "save", "reload", "download")
            )
            self.rules_path = gui.add_text("Save to", str(s.save_path))
            self.upload_rules = gui.add_upload_button("Upload rules", mime_type="*/*")
            self.upload_scenario = gui.add_upload_button("Upload scenario", mime_type="*/*")
            self.download_scenario = gui.add_button("Download scenario")
            self.test_folder = gui.add_text("Test folder", "./scenarios")
            self.save_test = gui.add_button("Save as test")
        self.timeline_tab = tabs.add_tab("Timeline")
        with self.timeline_tab:
            self.margin = gui.add_slider(
                "Margin (m)", min=0.0, max=2.0, step=0.01, initial_value=s.margin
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
            self._timeline_at = -math.inf
            self.timeline_stale = False
            self._roles_plot_robots: tuple[int, ...] = ()
            self.timeline_text = gui.add_markdown("")
            self.playback = gui.add_button_group("Sequence", ("play", "pause", "step"))
            self.time = gui.add_slider(
                "Time (s)",
                min=0.0,
                max=max(s.duration, 0.1),
                step=0.05,
                initial_value=0.0,
                disabled=not s.has_sequence,
            )
            self.speed = gui.add_slider("Speed", min=0.1, max=4.0, step=0.1, initial_value=1.0)
            self.simulate = gui.add_checkbox("Simulate our robots", initial_value=False)
            self.robot_speed = gui.add_slider(
                "Robot speed (m/s)", min=0.2, max=4.0, step=0.1, initial_value=1.5
            )
        # What the panel last wrote to each control that follows the session (see _show).
        self._shown: dict[int, Any] = {
            id(h): h.value for h in (self.referee, self.division, self.time)
        }
        self._bind()

    # -- wiring -----------------------------------------------------------------------------

    def _bind(self) -> None:
        app, s = self.app, self.app.session

        @self.reset_view.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            app.scene.reset_camera(None if event.client is None else [event.client])

        @self.view.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_view(self.view.value)
                app.request_frame()

        @self.referee.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_referee(self.referee.value)
                app.request_frame()

        @self.division.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_field(self.division.value)
                app.request_frame(fit_camera=True)

        @self.toggle_out.on_click
        def _(_: viser.GuiEvent[Any]) -> None:
            entity = self.selected()
            if entity is None or entity.team is None or entity.id is None:
                return
            robot = (s.world.us if entity.team == "us" else s.world.them).robot(entity.id)
            if robot is not None:
                s.set_available(entity.team, entity.id, not robot.available)
                app.request_frame()

        @self.remove.on_click
        def _(_: viser.GuiEvent[Any]) -> None:
            entity = self.selected()
            if entity is not None and entity.team is not None and entity.id is not None:
                s.remove_robot(entity.team, entity.id)
                app.request_frame()

        @self.add_robot.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            team: TeamName = "us" if self.add_robot.value == "ours" else "them"
            rid = s.add_robot(team)
            if rid is None:
                app.notify(
                    event.client,
                    "Team full",
                    f"At most {s.world.field.max_robots} robots per team.",
                )
            else:
                self.robot.options = robot_options(s.world)
                set_value(self.robot, Entity.robot(team, rid).label)
            app.request_frame()

        @self.edit.on_click
        def _(_: viser.GuiEvent[Any]) -> None:
            {"undo": s.undo, "redo": s.redo, "reset": s.reset_world}[self.edit.value]()
            app.request_frame()

        @self.rules_buttons.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            action = self.rules_buttons.value
            if action == "apply":
                app.apply_rules(self.editor.value, client=event.client)
            elif action == "save":
                app.save_rules(self.editor.value, Path(self.rules_path.value), client=event.client)
            elif action == "reload":
                app.reload_rules(client=event.client)
            elif event.client is not None:
                name = Path(self.rules_path.value).name or "playbook.yaml"
                event.client.send_file_download(name, self.editor.value.encode("utf-8"))

        @self.upload_rules.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_rules.value
            text = f.content.decode("utf-8", errors="replace")
            set_value(self.editor, text)
            app.apply_rules(text, client=event.client, filename=f.name or "<upload>")

        @self.upload_scenario.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_scenario.value
            app.load_scenario_text(
                f.content.decode("utf-8", errors="replace"),
                f.name or "<upload>",
                client=event.client,
            )

        @self.download_scenario.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                event.client.send_file_download("scenario.yaml", s.scenario_yaml().encode("utf-8"))

        @self.save_test.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            app.save_test(Path(self.test_folder.value), client=event.client)

        @self.margin.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.margin = float(self.margin.value)
                app.request_frame()

        @self.hysteresis.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.hysteresis = bool(self.hysteresis.value)
                app.request_frame()

        @self.playback.on_click
        def _(_: viser.GuiEvent[Any]) -> None:
            action = self.playback.value
            if action == "play":
                s.play()
            elif action == "pause":
                s.playback.playing = False
            else:
                s.step_playback(0.1)
            app.request_frame()

        @self.time.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.seek(float(self.time.value))
                app.request_frame()

        @self.speed.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.playback.speed = float(self.speed.value)

        @self.simulate.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.playback.simulate = bool(self.simulate.value)
            app.request_frame()

        @self.robot_speed.on_update
        def _(_: viser.GuiEvent[Any]) -> None:
            s.playback.robot_speed = float(self.robot_speed.value)

    def select(self, entity: Entity) -> None:
        """Shows ``entity`` in the robot dropdown (a click on a robot)."""
        if entity.label in self.robot.options:
            set_value(self.robot, entity.label)

    def selected(self) -> Entity | None:
        try:
            return Entity.parse(self.robot.value)
        except ValueError:
            return None

    # -- per frame --------------------------------------------------------------------------

    def update(self, frame: Frame) -> None:
        """Refreshes the controls, and the timeline at most every ``TIMELINE_PERIOD_S``.

        A skipped timeline is marked stale: the worker draws it once the frames stop.
        Call inside ``atomic()``.
        """
        s = self.app.session
        options = robot_options(frame.world)
        if tuple(self.robot.options) != options:
            current = self.robot.value
            self.robot.options = options
            if current in options:
                set_value(self.robot, current)
        self._show(self.referee, frame.world.referee)
        if frame.world.field.name in FIELD_PRESETS:
            self._show(self.division, frame.world.field.name)
        if s.has_sequence:
            self._show(self.time, round(s.playback.time, 2))
        self.timeline_stale = True
        if time.monotonic() - self._timeline_at >= TIMELINE_PERIOD_S:
            self.update_timeline()

    def _show(self, handle: Any, value: Any) -> None:
        """Writes ``value`` to a control only when it changed since the panel last wrote it.

        Comparing with the control instead would write an older frame's value over a choice
        the coach just made and the session has not seen yet.
        """
        if self._shown.get(id(handle)) != value:
            self._shown[id(handle)] = value
            set_value(handle, value)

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
            view=self.app.session.view_teams,
            role_colors=role_colors,
            frame_ms=frame_ms,
            latency_ms=latency_ms,
        )

    def update_timeline(self) -> None:
        """Redraws the timeline from the session's history (call inside ``atomic()``)."""
        self._timeline_at = time.monotonic()
        self.timeline_stale = False
        s = self.app.session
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
                palette = (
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
                series = [viser.uplot.Series(label="frame")] + [
                    viser.uplot.Series(
                        label=f"robot {rid}", stroke=palette[i % len(palette)], width=1.5
                    )
                    for i, rid in enumerate(robots)
                ]
                with self.timeline_tab:
                    self.roles_plot = self.app.server.gui.add_uplot(
                        (rs.x, *rs.values),
                        tuple(series),
                        title="Role index per robot",
                        scales={
                            "x": viser.uplot.Scale(time=False),
                            "y": viser.uplot.Scale(auto=False, range=(-0.5, len(rs.roles) - 0.5)),
                        },
                        aspect=1.6,
                        order=self.timeline_text.order - 0.01,
                    )
                self._roles_plot_robots = robots
            else:
                self.roles_plot.data = (rs.x, *rs.values)
        legend = " · ".join(f"{i} {name}" for i, name in enumerate(rs.roles))
        self.timeline_text.content = (
            f"Team shown: **{TEAM_TITLES[team]}** · last {len(frames)} frames · "
            f"{sc.switch_count} switches · {sc.held_count} held back · "
            f"{sum(rs.changes.values())} role changes  \nRole index: {legend}"
        )


__all__ = ["TEAMS", "Panels", "analysis_markdown", "role_legend", "team_markdown"]
