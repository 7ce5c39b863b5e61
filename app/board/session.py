"""One strategy board's state: the world, its undo history, the planners and the frames.

The session is pure Python (no viser): the browser app reads and edits it, and the tests drive
it headlessly. It keeps the world, the undo history and one planner per team, and delegates:
world edits are pure functions (:mod:`.world_edits`), the rules and their file are a
:class:`~.rules_file.RulesFile`, sequence playback is a :class:`~.playback.Playback`, the
timeline's frames a :class:`~.history.History`. Every public method takes the session lock,
so GUI callbacks (thread pool) and the frame worker can share one session; nothing outside
writes the parts it delegates to.

Edits take ``by``, the page (client id) that made them: undo takes back a page's own edits
first, and the board announces an edit to the other pages (:attr:`Session.last_edit`).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import replace
from pathlib import Path

from ...rules import (
    FIELD_PRESETS,
    FrameResult,
    Planner,
    Playbook,
    Robot,
    RuleError,
    Scenario,
    Vec,
    World,
    dump_scenario,
)
from ...rules.testing.expectations import expectation
from ...rules.world import TEAMS
from .ball_in_play import PlayTracker
from .export import ExportedTest, export_test, rules_reference
from .history import HISTORY_BYTES, HISTORY_LENGTH, Frame, History, frame_record, replay
from .places import Places
from .playback import Playback, driven
from .rules_file import RulesFile
from .undo import Edit, Editor, UndoHistory
from .velocity import velocity_of, with_velocity
from .world_edits import (
    VIEW_MODES,
    Entity,
    TeamName,
    clamp_to_field,
    default_world,
    entities,
    finite,
    moved,
    position_of,
    sanitized,
    team_of,
    with_available,
    with_field,
    with_referee,
    with_robot_added,
    with_team,
    without_robot,
)


class Session:
    """The strategy board's state: one world, its undo history, a planner per team, frames.

    Args:
        world: The starting world.
        playbook: The rules that run.
        rules_path: The rules file they were loaded from (``--rules``), if any.
        places: Where the board writes (default: ``rules_path`` or ``./playbook.yaml``, and
            ``./scenarios``).
        scenario: The scenario whose keyframes drive playback, if any.
        history_length: Frames kept for the timeline.
        history_bytes: Memory the timeline's frames may take (estimated).
    """

    def __init__(
        self,
        world: World,
        *,
        playbook: Playbook,
        rules_path: Path | None = None,
        places: Places | None = None,
        scenario: Scenario | None = None,
        history_length: int = HISTORY_LENGTH,
        history_bytes: int = HISTORY_BYTES,
    ) -> None:
        self.lock = threading.RLock()
        self._world = sanitized(world)
        self._initial_world = self._world
        self.places = places if places is not None else Places.of(rules_path, None)
        self.rules = RulesFile(
            playbook, path=self.places.rules_file, from_file=rules_path is not None
        )
        self._planners: dict[TeamName, Planner] = {
            team: Planner(playbook, team=team) for team in TEAMS
        }
        self.view: str = "ours"
        self._history = History(max_frames=history_length, max_bytes=history_bytes)
        self._replay_due = False
        self._redecided = False
        """A replay ran since the last frame: a frame of the same moment replaces it."""
        self._undo = UndoHistory()
        self.playback = Playback(scenario)
        self.bench: dict[str, tuple[Robot, ...]] = {}
        """Robots a division switch took off the field (see :meth:`set_field`)."""
        self._frame_index = 0
        self.last_frame: Frame | None = None
        self.edit_count = 0
        self.last_edit: Edit | None = None
        self.play_tracker = PlayTracker()
        """Whether the ball is in play: fed every world :meth:`step` analyses (see
        :mod:`.ball_in_play`); ``play_tracker.info`` is the last frame's."""

    # -- world ------------------------------------------------------------------------------

    @property
    def world(self) -> World:
        """The current world (immutable; reading it needs no lock)."""
        return self._world

    @property
    def scenario(self) -> Scenario | None:
        return self.playback.scenario

    def _commit(self, world: World, *, by: Editor, label: str, whole: bool = False) -> None:
        """A coach's edit: pauses playback (its next frame would replace it), keeps it for undo.

        ``whole``: undo brings back the whole world as it was (playback takes over after it).
        """
        self.playback.playing = False
        if world == self._world:
            return
        if whole:
            self._undo.record_all(self._world, world, by=by, label=label)
        else:
            self._undo.record(self._world, world, by=by, label=label)
        self._world = world
        self._edited_by(by, label)

    def _edited_by(self, by: Editor, label: str) -> None:
        self.edit_count += 1
        self.last_edit = Edit(by, label)

    def note_edit(self, label: str, *, by: Editor) -> None:
        """Records an edit that is not a world edit (new rules) for the other pages' notices."""
        with self.lock:
            self._edited_by(by, label)

    def checkpoint(self, *, by: Editor = None, label: str = "moved a piece") -> None:
        """Starts one undo step that the following ``move(..., record=False)`` calls grow
        (call once at the start of a drag)."""
        with self.lock:
            self.playback.playing = False
            self._undo.begin(by=by, label=label)
            self._edited_by(by, label)

    def move(
        self, entity: Entity, pos: Vec, *, record: bool = True, by: Editor = None
    ) -> Vec | None:
        """Moves the ball or a robot; returns where it ended up (clamped), None if rejected.

        A non-finite position (NaN, inf) is rejected and leaves the world unchanged. With
        ``record=False`` the move joins the undo step ``checkpoint`` opened for ``by``.
        """
        with self.lock:
            if not finite(pos) or position_of(self._world, entity) is None:
                return None
            new = moved(self._world, entity, pos)
            label = f"moved {entity.title}"
            if record:
                self._commit(new, by=by, label=label)
            else:
                self.playback.playing = False
                self._undo.extend(self._world, new, by=by)
                self._world = new
            return position_of(self._world, entity)

    def set_velocity(
        self, entity: Entity, vel: Vec, *, record: bool = True, by: Editor = None
    ) -> Vec | None:
        """Sets the ball's or a robot's velocity (capped, see :mod:`.velocity`); returns it,
        None if rejected (NaN, no such robot). ``record=False`` joins ``checkpoint``'s step."""
        with self.lock:
            if not finite(vel) or velocity_of(self._world, entity) is None:
                return None
            new = with_velocity(self._world, entity, vel)
            if record:
                self._commit(new, by=by, label=f"set the velocity of {entity.title}")
            else:
                self.playback.playing = False
                self._undo.extend(self._world, new, by=by)
                self._world = new
            return velocity_of(self._world, entity)

    def show_source(
        self, world: World, *, time: float, keep_edit: bool = False, fresh: bool = False
    ) -> World:
        """Shows a world from a match log or the live feed at ``time`` (its seconds; the next
        :meth:`step` analyses it at that time).

        Like playback, it is no undo step (``keep_edit``: the coach's edited world it replaces
        is kept as one), and *Reset* comes back to it. ``fresh``: a jump in the match, after
        which the planners, the timeline and the ball-in-play tracking start afresh. Returns
        the world now shown.
        """
        with self.lock:
            world = sanitized(world)
            if keep_edit:
                self._undo.record_all(self._world, world, by=None, label="left an edited board")
            if fresh:
                self._history.clear()
                self.play_tracker.reset()
                for p in self._planners.values():
                    p.reset()
            self._world = self._initial_world = world
            self.playback.time = time
            return world

    def set_referee(self, command: str, *, by: Editor = None) -> None:
        with self.lock:
            self._commit(with_referee(self._world, command), by=by, label=f"referee: {command}")

    def set_field(self, name: str, *, by: Editor = None) -> None:
        """Switches division, keeping the formation's shape (see :mod:`.formations`).

        Robots beyond the new maximum are benched (the keeper stays on) and come back when a
        bigger field is chosen again.
        """
        with self.lock:
            if FIELD_PRESETS[name] == self._world.field:
                return
            world, self.bench = with_field(self._world, name, self.bench)
            self._commit(world, by=by, label=f"field: {name}")

    def set_available(
        self, team: TeamName, robot_id: int, available: bool, *, by: Editor = None
    ) -> None:
        """Takes a robot out (yellow card, broken) or puts it back."""
        with self.lock:
            what = "put back" if available else "took out"
            self._commit(
                with_available(self._world, team, robot_id, available),
                by=by,
                label=f"{what} {Entity.robot(team, robot_id).label}",
            )

    def add_robot(self, team: TeamName, *, by: Editor = None) -> int | None:
        """Adds a robot with the lowest free id; None when the team is full (``max_robots``)."""
        with self.lock:
            world, rid = with_robot_added(self._world, team)
            if rid is not None:
                self._commit(world, by=by, label=f"added {Entity.robot(team, rid).label}")
            return rid

    def remove_robot(self, team: TeamName, robot_id: int, *, by: Editor = None) -> bool:
        with self.lock:
            world = without_robot(self._world, team, robot_id)
            if world == self._world:
                return False
            self._commit(world, by=by, label=f"removed {Entity.robot(team, robot_id).label}")
            return True

    def undo(self, *, by: Editor = None) -> bool:
        """Takes back ``by``'s newest edit (else the board's newest); False if none is left."""
        with self.lock:
            done = self._undo.undo(self._world, by=by)
            if done is None:
                return False
            self.playback.playing = False
            self._world = sanitized(done[0])
            self._edited_by(by, f"undid: {done[1].label}")
            return True

    def redo(self, *, by: Editor = None) -> bool:
        """Makes the edit ``by`` undid last again (else the newest undone); False if none."""
        with self.lock:
            done = self._undo.redo(self._world, by=by)
            if done is None:
                return False
            self.playback.playing = False
            self._world = sanitized(done[0])
            self._edited_by(by, f"redid: {done[1].label}")
            return True

    @property
    def can_undo(self) -> bool:
        return self._undo.can_undo

    @property
    def can_redo(self) -> bool:
        return self._undo.can_redo

    def reset_world(self, *, by: Editor = None) -> None:
        """Back to the scenario's first frame, with a fresh timeline and no held assignment.

        The world it leaves stays an undo step.
        """
        with self.lock:
            self._commit(self._initial_world, by=by, label="reset the board", whole=True)
            self.playback.time = 0.0
            self._history.clear()
            self.play_tracker.reset()
            for p in self._planners.values():
                p.reset()

    # -- rules and planners -----------------------------------------------------------------

    @property
    def playbook(self) -> Playbook:
        """The running rules."""
        return self.rules.playbook

    @property
    def rules_text(self) -> str:
        """The running rules' text."""
        return self.rules.text

    @property
    def rules_path(self) -> Path:
        """The rules file: the one file of rules the board reads, follows and writes."""
        return self.rules.path

    def apply_rules(
        self, text: str, *, source: str = "the editor", filename: str | None = None
    ) -> RuleError | None:
        """Parses ``text`` and swaps it in; on error the last good rules keep running.

        The margin follows the new rules' ``hysteresis``.

        Args:
            text: The rules.
            source: Where they come from, for the status line ("the editor", an upload).
            filename: The name errors give (default: the rules file's).

        Returns:
            None on success, else the :class:`RuleError` (``str`` is ``file:line:col: message``).
        """
        try:
            playbook = self.rules.parse(text, filename=filename)
        except RuleError as err:
            return err
        with self.lock:
            self.rules.apply(playbook, text, source=source)
            self._swap_rules(playbook)
        return None

    def _swap_rules(self, playbook: Playbook) -> None:
        for p in self._planners.values():
            p.playbook = playbook
            p.margin_override = None  # new rules bring their own margin

    def save_rules(self, text: str) -> RuleError | None:
        """Applies ``text`` and, if it is valid, writes it to the rules file.

        Returns:
            The :class:`RuleError` if ``text`` is broken (nothing applied, nothing written).

        Raises:
            OSError: The file cannot be written. The rules were applied and keep running;
                ``rules.saved`` is False and ``rules.save_error`` says why.
        """
        err = self.apply_rules(text)
        if err is not None:
            return err
        with self.lock:
            self.rules.save(text)
        return None

    def rules_file_changed(self) -> str | None:
        """The rules file's new text, if it changed on disk (see ``RulesFile.changed_on_disk``)."""
        with self.lock:
            return self.rules.changed_on_disk()

    def reload_rules(self, text: str | None = None) -> RuleError | None:
        """Runs the rules file's ``text`` (read now when None): a reload.

        Raises:
            OSError: The file cannot be read.
        """
        with self.lock:
            text = self.rules.read() if text is None else text
        try:
            playbook = self.rules.parse(text)
        except RuleError as err:
            return err
        with self.lock:
            self.rules.loaded(playbook, text)
            self._swap_rules(playbook)
        return None

    @property
    def margin(self) -> float:
        """The assignment hysteresis margin the planners use (metres)."""
        return self._planners["us"].margin

    @margin.setter
    def margin(self, value: float) -> None:
        """Sets the margin (``ValueError`` unless finite and >= 0) and replays the timeline."""
        with self.lock:
            for p in self._planners.values():
                p.margin = float(value)
            self._replay_due = True

    @property
    def hysteresis(self) -> bool:
        return self._planners["us"].hysteresis

    @hysteresis.setter
    def hysteresis(self, on: bool) -> None:
        """Switches hysteresis on or off and replays the timeline."""
        with self.lock:
            for p in self._planners.values():
                p.hysteresis = bool(on)
            self._replay_due = True

    @property
    def history(self) -> History:
        """The timeline's frames, decided with today's margin and hysteresis switch.

        After a change of either, the frames are decided again (from their cost matrices) when
        the history or the next frame is asked for: at once for the coach, and once for a
        slider's many updates.
        """
        with self.lock:
            self._replay_if_due()
            return self._history

    def _replay_if_due(self) -> None:
        """Each planner then holds what the last frame held under today's settings, so the
        next frame continues the timeline shown."""
        if not self._replay_due:
            return
        self._replay_due = False
        self._redecided = True
        last = self.last_frame.results if self.last_frame is not None else {}
        for team, planner in self._planners.items():
            if any(team in rec.teams for rec in self._history):
                keys = [t.key for t in last[team].tasks] if team in last else []
                replay(self._history, team, planner, keys)

    def planner(self, team: TeamName) -> Planner:
        """``team``'s planner (read it; change it through the session)."""
        return self._planners[team]

    def reset_planners(self) -> None:
        with self.lock:
            for p in self._planners.values():
                p.reset()

    @property
    def view_teams(self) -> tuple[TeamName, ...]:
        return VIEW_MODES[self.view]

    def set_view(self, mode: str) -> None:
        if mode not in VIEW_MODES:
            raise ValueError(f"view must be one of {sorted(VIEW_MODES)}")
        self.view = mode

    # -- frames -----------------------------------------------------------------------------

    def step(self, *, t: float | None = None) -> Frame:
        """Analyses the current world with both teams' planners and records the frame.

        Both planners run every frame so that switching the view keeps their hysteresis
        history. Run-time rule errors and planner exceptions are collected, never raised.

        Args:
            t: The world's time in seconds, for the ball-in-play tracker
                (:attr:`play_tracker`): a log replay or the live feed passes its frames' times
                (a jump back starts the tracking afresh). Default: the sequence time, its
                keyframes fed on the way.
        """
        with self.lock:
            self._replay_if_due()
            world = self._world
            results: dict[TeamName, FrameResult] = {}
            errors: list[str] = []
            t0 = time.perf_counter()
            now = self.playback.time if t is None else t
            seq = self.scenario if t is None and self.playback.has_sequence else None
            kfs = seq.keyframes if seq is not None else ()
            play = self.play_tracker.update(world, now, keyframes=kfs)
            for team, planner in self._planners.items():
                try:
                    result = planner.step(world, play=play)
                except Exception as exc:  # a broken rule must not stop the board
                    errors.append(f"{team}: {str(exc) or type(exc).__name__}")
                    continue
                results[team] = result
                errors.extend(f"{team}: {e}" for e in result.errors)
            analysis_ms = (time.perf_counter() - t0) * 1000.0
            frame = Frame(
                index=self._frame_index,
                time=now,
                world=world,
                results=results,
                errors=tuple(errors),
                analysis_ms=analysis_ms,
            )
            idle = {team: p.playbook.idle_role for team, p in self._planners.items()}
            prev = self.last_frame
            if self._redecided and prev is not None and prev.world == world and prev.time == now:
                # The same moment decided again under a new margin or switch: it takes the
                # last frame's place on the timeline (a paused board gains no frames).
                frame = replace(frame, index=prev.index)
                self._history.replace_last(frame_record(frame, idle))
            else:
                self._frame_index += 1
                self._history.append(frame_record(frame, idle))
            self._redecided = False
            self.last_frame = frame
            return frame

    def declare_ball_in_play(self, in_play: bool, *, by: Editor = None) -> None:
        """The coach says the set piece's kick is taken (True) or not yet (False), from the
        next frame on; see :class:`~.ball_in_play.PlayTracker`."""
        with self.lock:
            self.play_tracker.declare(in_play)
            self._edited_by(by, "ball in play" if in_play else "ball not yet in play")

    def clear_history(self) -> None:
        with self.lock:
            self._history.clear()

    # -- playback and simulation ------------------------------------------------------------

    @property
    def duration(self) -> float:
        return self.playback.duration

    @property
    def has_sequence(self) -> bool:
        return self.playback.has_sequence

    def _show(self, t: float, *, by: Editor = None, keep_edit: bool = False) -> None:
        """Shows the sequence at ``t``; ``keep_edit``: the world it replaces is an undo step."""
        pb = self.playback
        pb.time = pb.clamped(t)
        if not pb.has_sequence:
            return
        world = pb.world_at(pb.time, self._world)
        if keep_edit:
            self._undo.record_all(self._world, world, by=by, label="left an edited board")
        self._world = world

    def seek(self, t: float, *, by: Editor = None) -> None:
        """Pauses and shows the sequence at ``t`` (clamped to ``[0, duration]``), as a scrub does.

        A world the coach edited (a drag while paused) is kept as an undo step.
        """
        with self.lock:
            if math.isfinite(t):
                self.playback.playing = False
                self._show(t, by=by, keep_edit=self.playback.edited(self._world))

    def tick(self, dt: float) -> bool:
        """Advances playback/simulation by ``dt`` wall seconds; returns whether anything moved."""
        with self.lock:
            pb = self.playback
            if not pb.playing or not math.isfinite(dt) or dt < 0:
                return False
            changed = False
            if pb.has_sequence:
                self._show(pb.advanced(dt))
                changed = True
            if pb.simulate:
                changed = self._drive(dt * pb.speed) or changed
            return changed

    def step_playback(self, dt: float = 0.1, *, by: Editor = None) -> None:
        """One manual step: pauses, advances ``dt`` (times speed), drives if simulating."""
        with self.lock:
            self.seek(self.playback.time + dt * self.playback.speed, by=by)
            if self.playback.simulate:
                self._drive(dt * self.playback.speed)

    def play(self, *, by: Editor = None) -> None:
        """Starts playback (from the start again when at the end); edits are kept for undo."""
        with self.lock:
            pb = self.playback
            if not pb.has_sequence:
                pb.playing = True  # simulation alone
                return
            t = 0.0 if pb.time >= pb.duration else pb.time
            self._show(t, by=by, keep_edit=pb.edited(self._world))
            pb.playing = True

    def pause(self) -> None:
        with self.lock:
            self.playback.playing = False

    def set_playback(
        self,
        *,
        speed: float | None = None,
        simulate: bool | None = None,
        robot_speed: float | None = None,
        loop: bool | None = None,
    ) -> None:
        """Changes playback settings (``ValueError`` for a speed that is not a sane number)."""
        with self.lock:
            self.playback.configure(
                speed=speed, simulate=simulate, robot_speed=robot_speed, loop=loop
            )

    def load_scenario(self, scenario: Scenario, *, by: Editor = None) -> None:
        """Replaces the world with ``scenario``'s first frame; its keyframes drive playback."""
        with self.lock:
            name = scenario.path or "a scenario"
            self._commit(sanitized(scenario.world), by=by, label=f"loaded {name}", whole=True)
            self.playback.scenario = scenario
            self.playback.time = 0.0
            self._initial_world = self._world
            self._history.clear()
            self.play_tracker.reset()

    def _drive(self, dt: float) -> bool:
        """Moves our robots toward their task points at ``robot_speed`` for ``dt`` seconds."""
        frame = self.last_frame
        if frame is None or "us" not in frame.results:
            return False
        world = driven(self._world, frame.results["us"].targets, self.playback.robot_speed, dt)
        if world is None:
            return False
        self._world = world
        return True

    # -- exporting --------------------------------------------------------------------------

    def export_test(self, folder: Path | None = None) -> ExportedTest:
        """The board's frame as a rule test that ``rolecall check`` reproduces.

        The frame is the last one drawn; after an edit not drawn yet (the worker is a frame
        behind, or there is none), the current world is analysed first, as the next frame
        would.

        The roles shown, with the hysteresis state that produced them (earlier keyframes when
        hysteresis held them), the task keys and points, and the rules file (``rules:``,
        relative to ``folder``, the test folder by default). See :mod:`.export`.
        """
        with self.lock:
            shown = self.last_frame
            if shown is None or shown.world != self._world:
                shown = self.step()  # an edit the worker has not drawn yet: draw it first
            records = list(self.history)
            teams = self.view_teams
            playbook = self.playbook
            rules, rules_note = rules_reference(self.rules, folder or self.places.tests)
            why_not = []
            if not self.hysteresis:
                why_not.append("hysteresis is switched off on the board")
            elif abs(self.margin - playbook.margin) > 1e-9:
                unit = playbook.cost_unit
                why_not.append(
                    f"the board's margin is {self.margin:.2f} {unit}, the rules' hysteresis "
                    f"{playbook.margin:.2f} {unit}, and rolecall check uses the rules'"
                )
        exported = export_test(shown, records, playbook, teams=teams, rules=rules, why_not=why_not)
        if rules_note is not None:
            exported = replace(exported, notes=(*exported.notes, rules_note))
        return exported

    def scenario_yaml(self) -> str:
        """The current world as a scenario file without expectations."""
        return dump_scenario(self._world)


__all__ = [
    "TEAMS",
    "VIEW_MODES",
    "Editor",
    "Entity",
    "ExportedTest",
    "Frame",
    "Playback",
    "Session",
    "TeamName",
    "clamp_to_field",
    "default_world",
    "entities",
    "expectation",
    "moved",
    "position_of",
    "sanitized",
    "team_of",
    "with_team",
]
