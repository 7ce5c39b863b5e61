"""The *Board* tab: view, referee, division, robots in and out, undo and redo.

It owns its controls and edits the session through the session's own (locked) methods, with
the page that asked; :class:`~.widgets.TabActions` are the callbacks it needs from the app.
"""

from __future__ import annotations

from typing import Any

import viser

from ...rules import FIELD_PRESETS, REFEREE_COMMANDS, World
from ..board.history import Frame
from ..board.session import Session
from ..board.world_edits import VIEW_MODES, Entity, TeamName, is_placement, set_piece_spot
from .readout import robot_options
from .widgets import Follower, TabActions, page, set_value

MARK_TOLERANCE = 0.01
"""A ball this near its set piece's mark (metres) is on it."""


class BoardTab:
    """Controls of the *Board* tab (create it inside the tab's ``with`` block).

    Args:
        gui: The server's GUI.
        session: The board's state.
        actions: Callbacks into the app.
    """

    def __init__(self, gui: viser.GuiApi, session: Session, actions: TabActions) -> None:
        self.session = session
        self.actions = actions
        s = session
        self.reset_view = gui.add_button("Reset view")
        self.view = gui.add_dropdown(
            "Analyzer shown",
            tuple(VIEW_MODES),
            initial_value=s.view,
            hint="ours, theirs, or both (Fig. 3)",
        )
        self.referee = gui.add_dropdown("Referee", REFEREE_COMMANDS, initial_value=s.world.referee)
        self.to_mark = gui.add_button(
            "Ball to the centre mark",
            visible=False,
            hint="Kick-offs and penalties start with the ball on their mark.",
        )
        self.ball_in_play = gui.add_checkbox(
            "Ball in play",
            initial_value=False,
            disabled=True,
            hint="Tick when the free kick or kick-off is taken: its restrictions lift. Ticked "
            "by itself once the ball moves 5 cm in playback, at force start or the timeout.",
        )
        self.show_zones = gui.add_checkbox(
            "Show zones",
            initial_value=True,
            hint="The SSL rules' zones of the referee command, drawn faint on the field.",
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
        self.velocity_drags = gui.add_checkbox(
            "Drag sets velocity",
            initial_value=False,
            hint="a drag from a piece sets its velocity, as a shift-drag does (touch screens)",
        )
        self._follow = Follower(self.referee, self.division)
        self._bind()

    def _bind(self) -> None:
        s, act = self.session, self.actions

        @self.reset_view.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            act.reset_camera(event.client)

        @self.view.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_view(self.view.value)
                act.request_frame()

        @self.referee.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_referee(self.referee.value, by=page(event))
                self.explain_set_piece(event.client, s.world)
                act.request_frame()

        @self.to_mark.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            spot = set_piece_spot(s.world, s.world.referee)
            if spot is not None:
                s.move(Entity.ball(), spot[1], by=page(event))
                act.request_frame()

        @self.ball_in_play.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.declare_ball_in_play(bool(self.ball_in_play.value), by=page(event))
                act.request_frame()

        @self.show_zones.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                act.request_frame()

        @self.division.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                s.set_field(self.division.value, by=page(event))
                act.request_frame(fit_camera=True)

        @self.toggle_out.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.toggle_selected(by=page(event))

        @self.remove.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            entity = self.selected()
            if entity is not None and entity.team is not None and entity.id is not None:
                s.remove_robot(entity.team, entity.id, by=page(event))
                act.request_frame()

        @self.add_robot.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.add("us" if self.add_robot.value == "ours" else "them", event.client)

        @self.edit.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.edit_action(self.edit.value, by=page(event))

    # -- actions (the callbacks above; tests call them directly) ----------------------------

    def toggle_selected(self, *, by: int | None = None) -> None:
        """Takes the selected robot out, or puts it back."""
        entity = self.selected()
        if entity is None or entity.team is None or entity.id is None:
            return
        w = self.session.world
        robot = (w.us if entity.team == "us" else w.them).robot(entity.id)
        if robot is not None:
            self.session.set_available(entity.team, entity.id, not robot.available, by=by)
            self.actions.request_frame()

    def add(self, team: TeamName, client: viser.ClientHandle | None = None) -> int | None:
        """Adds a robot to ``team`` and selects it; a notice when the team is full."""
        s = self.session
        rid = s.add_robot(team, by=None if client is None else client.client_id)
        if rid is None:
            self.actions.notices.notify(
                client, "Team full", f"At most {s.world.field.max_robots} robots per team."
            )
        else:
            self.robot.options = robot_options(s.world)
            set_value(self.robot, Entity.robot(team, rid).label)
        self.actions.request_frame()
        return rid

    def edit_action(self, action: str, *, by: int | None = None) -> None:
        """``undo``, ``redo`` or ``reset`` (back to the scenario's first frame)."""
        s = self.session
        if action == "undo":
            s.undo(by=by)
        elif action == "redo":
            s.redo(by=by)
        elif action == "reset":
            s.reset_world(by=by)
        else:
            raise ValueError(f"unknown edit action {action!r}")
        self.actions.request_frame()

    def select(self, entity: Entity) -> None:
        """Shows ``entity`` in the robot dropdown (a click on a robot)."""
        if entity.label in self.robot.options:
            set_value(self.robot, entity.label)

    @property
    def drag_sets_velocity(self) -> bool:
        """Whether a plain drag sets velocities (the *Drag sets velocity* box)."""
        return bool(self.velocity_drags.value)

    def selected(self) -> Entity | None:
        try:
            return Entity.parse(self.robot.value)
        except ValueError:
            return None

    # -- per frame --------------------------------------------------------------------------

    def update(self, frame: Frame) -> None:
        """Shows ``frame``'s robots, referee command and division (call inside ``atomic()``)."""
        options = robot_options(frame.world)
        if tuple(self.robot.options) != options:
            current = self.robot.value
            self.robot.options = options
            if current in options:
                set_value(self.robot, current)
        self._follow.show(self.referee, frame.world.referee)
        self.show_mark(frame.world)
        if frame.world.field.name in FIELD_PRESETS:
            self._follow.show(self.division, frame.world.field.name)
        self._follow.show(self.view, self.session.view)
        self.show_play()

    def explain_set_piece(self, client: viser.ClientHandle | None, world: World) -> None:
        """Tells the coach how to set up the set piece just chosen on the board."""
        spot = set_piece_spot(world, world.referee)
        if is_placement(world.referee):
            self.actions.notices.notify(
                client, "Ball placement", "Drag the orange ring: the ball is placed there."
            )
        elif spot is not None and world.ball.pos.dist(spot[1]) > MARK_TOLERANCE:
            self.actions.notices.notify(
                client,
                world.referee.replace("_", " "),
                f"The ball is off the {spot[0]}: *Ball to the {spot[0]}* puts it there.",
            )

    def show_mark(self, world: World) -> None:
        """Offers to put the ball on the kick-off's or penalty's mark while it is elsewhere."""
        spot = set_piece_spot(world, world.referee)
        away = spot is not None and world.ball.pos.dist(spot[1]) > MARK_TOLERANCE
        if spot is not None and self.to_mark.label != f"Ball to the {spot[0]}":
            self.to_mark.label = f"Ball to the {spot[0]}"
        if self.to_mark.visible != away:
            self.to_mark.visible = away

    def show_play(self) -> None:
        """The *Ball in play* box shows the frame's state; it is live only where the coach may
        change it (a kick that may be taken, or their own statement)."""
        tracker = self.session.play_tracker
        info = tracker.info
        if info is None or tracker.pending is not None:
            return  # a coach's click the next frame takes: do not undo it
        if bool(self.ball_in_play.value) != info.state.in_play:
            set_value(self.ball_in_play, info.state.in_play)
        if self.ball_in_play.disabled == info.can_change:
            self.ball_in_play.disabled = not info.can_change


__all__ = ["BoardTab"]
