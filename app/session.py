"""All state of one strategy board: the world, the rules, the planners, history and playback.

The session is pure Python (no viser): the browser app reads and edits it, and the tests drive it
headlessly. Every public method takes the session lock, so GUI callbacks (thread pool) and the
frame worker can share one session.
"""

from __future__ import annotations

import math
import threading
import time
from collections import Counter, deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

from ..rules import (
    FIELD_PRESETS,
    REFEREE_COMMANDS,
    Ball,
    FrameResult,
    Planner,
    Playbook,
    Robot,
    RuleError,
    Scenario,
    Team,
    Vec,
    World,
    atomic_write,
    dump_scenario,
    parse_playbook,
    parse_scenario,
)

TeamName = Literal["us", "them"]
TEAMS: tuple[TeamName, ...] = ("us", "them")
VIEW_MODES: dict[str, tuple[TeamName, ...]] = {
    "ours": ("us",),
    "theirs": ("them",),
    "both": ("us", "them"),
}
"""Which team's analyzer is drawn (Fig. 3 of the paper shows both)."""

MAX_ROBOT_ID = 15
HISTORY_LENGTH = 600
UNDO_LENGTH = 200


# --------------------------------------------------------------------------------------------
# Things on the field


@dataclass(frozen=True)
class Entity:
    """Something the coach can drag: the ball or one robot.

    Attributes:
        kind: ``"ball"`` or ``"robot"``.
        team: ``"us"`` or ``"them"`` for robots; None for the ball.
        id: Robot id; None for the ball.
    """

    kind: Literal["ball", "robot"]
    team: TeamName | None = None
    id: int | None = None

    @staticmethod
    def ball() -> Entity:
        return Entity("ball")

    @staticmethod
    def robot(team: TeamName, robot_id: int) -> Entity:
        return Entity("robot", team, robot_id)

    @property
    def label(self) -> str:
        if self.kind == "ball":
            return "ball"
        return f"{self.team} {self.id}"

    @staticmethod
    def parse(label: str) -> Entity:
        """Inverse of :attr:`label` (``"ball"``, ``"us 3"``, ``"them 0"``)."""
        if label == "ball":
            return Entity.ball()
        team, _, rid = label.partition(" ")
        if team not in TEAMS or not rid.isdigit():
            raise ValueError(f"not a robot or the ball: {label!r}")
        return Entity.robot("us" if team == "us" else "them", int(rid))


def team_of(world: World, team: TeamName) -> Team:
    return world.us if team == "us" else world.them


def with_team(world: World, team: TeamName, new: Team) -> World:
    return replace(world, us=new) if team == "us" else replace(world, them=new)


def position_of(world: World, entity: Entity) -> Vec | None:
    """Where ``entity`` is in ``world`` (None if that robot does not exist)."""
    if entity.kind == "ball":
        return world.ball.pos
    assert entity.team is not None and entity.id is not None
    robot = team_of(world, entity.team).robot(entity.id)
    return None if robot is None else robot.pos


def finite(p: Vec) -> bool:
    return math.isfinite(p.x) and math.isfinite(p.y)


def clamp_to_field(world: World, p: Vec) -> Vec:
    """``p`` kept inside the playing area plus its boundary (run-off area)."""
    return world.field.clamp(p, margin=world.field.boundary)


def moved(world: World, entity: Entity, pos: Vec) -> World:
    """``world`` with ``entity`` at ``pos`` (clamped to the field; NaN leaves it unchanged)."""
    if not finite(pos):
        return world
    pos = clamp_to_field(world, pos)
    if entity.kind == "ball":
        return replace(world, ball=replace(world.ball, pos=pos))
    assert entity.team is not None
    team = team_of(world, entity.team)
    robots = tuple(replace(r, pos=pos) if r.id == entity.id else r for r in team.all_robots)
    return with_team(world, entity.team, replace(team, all_robots=robots))


def sanitized(world: World) -> World:
    """``world`` with every non-finite position or velocity replaced (never NaN to the planner)."""

    def fix(v: Vec, fallback: Vec) -> Vec:
        return v if finite(v) else fallback

    def fix_team(team: Team) -> Team:
        robots = []
        for r in team.all_robots:
            o = r.orientation
            if o is not None and not math.isfinite(o):
                o = None
            robots.append(
                replace(
                    r,
                    pos=clamp_to_field(world, fix(r.pos, Vec(0.0, 0.0))),
                    vel=fix(r.vel, Vec(0.0, 0.0)),
                    orientation=o,
                )
            )
        return replace(team, all_robots=tuple(robots))

    ball = Ball(
        clamp_to_field(world, fix(world.ball.pos, Vec(0.0, 0.0))), fix(world.ball.vel, Vec(0, 0))
    )
    return replace(world, us=fix_team(world.us), them=fix_team(world.them), ball=ball)


def default_world(field_name: str = "division_b") -> World:
    """A neutral formation (tests, and worlds built from scratch)."""
    geometry = FIELD_PRESETS[field_name]
    n = geometry.max_robots
    hl = geometry.half_length

    def formation(sign: float) -> tuple[Robot, ...]:
        robots = [Robot(0, Vec(sign * (hl - 0.3), 0.0))]
        for i in range(1, n):
            row, col = divmod(i - 1, 4)
            x = sign * (hl * 0.55 - row * hl * 0.3)
            y = (col - 1.5) * geometry.width / 5
            robots.append(Robot(i, Vec(x, y)))
        return tuple(robots)

    return World(
        field=geometry,
        referee="stop",
        us=Team("yellow", 0, formation(-1.0)),
        them=Team("blue", 0, formation(1.0)),
        ball=Ball(Vec(0.0, 0.0)),
    )


def free_spot(world: World, team: TeamName) -> Vec:
    """A place on ``team``'s half that no robot occupies, for a robot put on the field."""
    sign = -1.0 if team == "us" else 1.0
    taken = [r.pos for t in (world.us, world.them) for r in t.all_robots]
    hw = world.field.half_width
    for k in range(40):
        x = sign * (0.6 + 0.4 * (k // 8))
        y = -hw * 0.8 + (k % 8) * hw * 1.6 / 7
        p = Vec(x, y)
        if all(p.dist(q) > 0.3 for q in taken):
            return p
    return Vec(sign * 0.6, 0.0)


# --------------------------------------------------------------------------------------------
# Frames and history


@dataclass(frozen=True)
class Frame:
    """One processed frame: the world and what each analysed team's planner made of it.

    Attributes:
        index: Running frame number.
        time: Sequence time in seconds (0 when not playing a sequence).
        world: The (sanitised) world that was analysed.
        results: The planner's result per analysed team (``"us"``/``"them"``).
        errors: Run-time rule errors and planner failures, as text with file:line:col.
        analysis_ms: Time spent in the planners.
    """

    index: int
    time: float
    world: World
    results: Mapping[TeamName, FrameResult]
    errors: tuple[str, ...]
    analysis_ms: float


def expectation(result: FrameResult) -> dict[str, Any]:
    """The ``expect:`` block pinning a frame: situation, tasks per role, roles per robot."""
    counts = Counter(t.role for t in result.tasks)
    return {
        "situation": result.situation,
        "tasks": dict(sorted(counts.items())),
        "roles": {int(k): str(v) for k, v in sorted(result.roles.items())},
    }


@dataclass
class Playback:
    """Sequence playback state.

    Attributes:
        playing: Whether time advances.
        time: Current sequence time in seconds.
        speed: Playback speed factor.
        simulate: Our robots drive to their task points while the opponents follow the sequence.
        robot_speed: Simulated robot speed in m/s.
        loop: Start again at the end.
    """

    playing: bool = False
    time: float = 0.0
    speed: float = 1.0
    simulate: bool = False
    robot_speed: float = 1.5
    loop: bool = True


class Session:
    """The strategy board's state: one world, one playbook, a planner per team, history.

    Args:
        world: The starting world.
        playbook: The rules that run.
        rules_path: The rules file on disk (watched and saved to), if any.
        scenario: The scenario whose keyframes drive playback, if any.
        history_length: Frames kept for the timeline.
    """

    def __init__(
        self,
        world: World,
        *,
        playbook: Playbook,
        rules_path: Path | None = None,
        scenario: Scenario | None = None,
        history_length: int = HISTORY_LENGTH,
    ) -> None:
        self.lock = threading.RLock()
        self._world = sanitized(world)
        self._initial_world = self._world
        self.scenario = scenario
        self.rules_path = rules_path
        self.save_path: Path = rules_path if rules_path is not None else Path("playbook.yaml")
        self.playbook = playbook
        self.rules_text = playbook.text
        self.rules_mtime: float | None = _mtime(rules_path)
        self._backed_up: set[Path] = set()
        self._margin_override: float | None = None
        self._hysteresis = True
        self._planners: dict[TeamName, Planner] = {team: self._planner(team) for team in TEAMS}
        self.view: str = "ours"
        self.history: deque[Frame] = deque(maxlen=history_length)
        self._undo: deque[World] = deque(maxlen=UNDO_LENGTH)
        self._redo: list[World] = []
        self.playback = Playback()
        self._frame_index = 0
        self.last_frame: Frame | None = None

    # -- world ------------------------------------------------------------------------------

    @property
    def world(self) -> World:
        """The current world (immutable; reading it needs no lock)."""
        return self._world

    def _set_world(self, world: World, *, record: bool) -> None:
        if world == self._world:
            return
        if record:
            self._undo.append(self._world)
            self._redo.clear()
        self._world = world

    def _edit(self, world: World, *, record: bool = True) -> None:
        """A coach's edit: pauses playback, whose next frame would replace it, and sets it."""
        self.playback.playing = False
        self._set_world(world, record=record)

    def checkpoint(self) -> None:
        """Remember the current world for undo (call once at the start of a drag)."""
        with self.lock:
            self.playback.playing = False
            self._undo.append(self._world)
            self._redo.clear()

    def move(self, entity: Entity, pos: Vec, *, record: bool = True) -> Vec | None:
        """Moves the ball or a robot; returns where it ended up (clamped), None if rejected.

        A non-finite position (NaN, inf) is rejected and leaves the world unchanged.
        """
        with self.lock:
            if not finite(pos) or position_of(self._world, entity) is None:
                return None
            self._edit(moved(self._world, entity, pos), record=record)
            return position_of(self._world, entity)

    def set_referee(self, command: str) -> None:
        if command not in REFEREE_COMMANDS:
            raise ValueError(f"unknown referee command {command!r}")
        with self.lock:
            self._edit(replace(self._world, referee=command))

    def set_field(self, name: str) -> None:
        """Switches division; robots beyond the new maximum are removed, positions clamped."""
        geometry = FIELD_PRESETS[name]
        with self.lock:
            w = replace(self._world, field=geometry)
            for team in TEAMS:
                t = team_of(w, team)
                keep = tuple(sorted(t.all_robots, key=lambda r: r.id)[: geometry.max_robots])
                w = with_team(w, team, replace(t, all_robots=keep))
            self._edit(sanitized(w))

    def set_available(self, team: TeamName, robot_id: int, available: bool) -> None:
        """Takes a robot out (yellow card, broken) or puts it back."""
        with self.lock:
            t = team_of(self._world, team)
            robots = tuple(
                replace(r, available=available) if r.id == robot_id else r for r in t.all_robots
            )
            self._edit(with_team(self._world, team, replace(t, all_robots=robots)))

    def add_robot(self, team: TeamName) -> int | None:
        """Adds a robot with the lowest free id; None when the team is full (``max_robots``)."""
        with self.lock:
            t = team_of(self._world, team)
            if len(t.all_robots) >= self._world.field.max_robots:
                return None
            used = {r.id for r in t.all_robots}
            rid = next(i for i in range(MAX_ROBOT_ID + 1) if i not in used)
            robot = Robot(rid, free_spot(self._world, team))
            robots = tuple(sorted((*t.all_robots, robot), key=lambda r: r.id))
            self._edit(with_team(self._world, team, replace(t, all_robots=robots)))
            return rid

    def remove_robot(self, team: TeamName, robot_id: int) -> bool:
        with self.lock:
            t = team_of(self._world, team)
            robots = tuple(r for r in t.all_robots if r.id != robot_id)
            if len(robots) == len(t.all_robots):
                return False
            self._edit(with_team(self._world, team, replace(t, all_robots=robots)))
            return True

    def undo(self) -> bool:
        with self.lock:
            if not self._undo:
                return False
            self.playback.playing = False
            self._redo.append(self._world)
            self._world = self._undo.pop()
            return True

    def redo(self) -> bool:
        with self.lock:
            if not self._redo:
                return False
            self.playback.playing = False
            self._undo.append(self._world)
            self._world = self._redo.pop()
            return True

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def reset_world(self) -> None:
        """Back to the scenario's first frame."""
        with self.lock:
            self._edit(self._initial_world)
            self.playback.time = 0.0

    # -- rules and planners -----------------------------------------------------------------

    def _planner(self, team: TeamName) -> Planner:
        planner = Planner(self.playbook, team=team)
        planner.hysteresis = self._hysteresis
        if self._margin_override is not None:
            planner.margin = self._margin_override
        return planner

    def apply_rules(self, text: str, *, filename: str | None = None) -> RuleError | None:
        """Parses ``text`` and swaps it in; on error the last good rules keep running.

        Rules from another file than the watched one (an upload) stop the watching: the old
        file must not silently replace them when it changes.

        Returns:
            None on success, else the :class:`RuleError` (``str`` is ``file:line:col: message``).
        """
        name = filename or (str(self.rules_path) if self.rules_path else "<editor>")
        try:
            playbook = parse_playbook(text, filename=name)
        except RuleError as err:
            return err
        with self.lock:
            if filename is not None and filename != str(self.rules_path):
                self.rules_path = None
            self.playbook = playbook
            self.rules_text = text
            self._margin_override = None  # the slider follows the new rules' hysteresis:
            for p in self._planners.values():
                p.playbook = playbook
                p.margin = playbook.margin
        return None

    def save_rules(self, text: str, path: Path) -> RuleError | None:
        """Applies ``text`` and, if it is valid, writes it to ``path``.

        The session's first save to a path keeps the file it replaces as ``<name>.bak``: the
        original, which later saves keep. Text equal to the file writes nothing.
        """
        err = self.apply_rules(text, filename=str(path))
        if err is not None:
            return err
        try:
            unchanged = path.read_text(encoding="utf-8") == text
        except OSError:
            unchanged = False
        if not unchanged:
            key = path.resolve()
            atomic_write(path, text, backup=key not in self._backed_up)
            self._backed_up.add(key)
        with self.lock:
            self.rules_path = path
            self.rules_mtime = _mtime(path)
        return None

    def rules_file_changed(self) -> str | None:
        """The watched rules file's text if it changed on disk since it was last read.

        Returns:
            None if the file did not change (or holds the running rules), else its new text,
            which is not applied: the caller decides (the coach may have unsaved edits).

        Raises:
            OSError: The file changed but cannot be read.
        """
        path = self.rules_path
        if path is None:
            return None
        mtime = _mtime(path)
        if mtime is None or mtime == self.rules_mtime:
            return None
        text = self.read_rules_file(path)
        return None if text == self.rules_text else text

    def read_rules_file(self, path: Path) -> str:
        """The text of the rules file ``path``, remembered as seen (``OSError`` if unreadable)."""
        self.rules_mtime = _mtime(path)
        return path.read_text(encoding="utf-8")

    @property
    def margin(self) -> float:
        if self._margin_override is not None:
            return self._margin_override
        return self.playbook.margin

    @margin.setter
    def margin(self, value: float) -> None:
        if not math.isfinite(value) or value < 0:
            raise ValueError("margin must be a finite number >= 0")
        with self.lock:
            self._margin_override = float(value)
            for p in self._planners.values():
                p.margin = float(value)

    @property
    def hysteresis(self) -> bool:
        return self._hysteresis

    @hysteresis.setter
    def hysteresis(self, on: bool) -> None:
        with self.lock:
            self._hysteresis = bool(on)
            for p in self._planners.values():
                p.hysteresis = bool(on)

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

    def step(self) -> Frame:
        """Analyses the current world with both teams' planners and records the frame.

        Both planners run every frame so that switching the view keeps their hysteresis
        history. Run-time rule errors and planner exceptions are collected, never raised.
        """
        with self.lock:
            world = self._world
            results: dict[TeamName, FrameResult] = {}
            errors: list[str] = []
            t0 = time.perf_counter()
            for team, planner in self._planners.items():
                try:
                    result = planner.step(world)
                except Exception as exc:  # a broken rule must not stop the board
                    errors.append(f"{team}: {exc}")
                    continue
                results[team] = result
                errors.extend(f"{team}: {e}" for e in result.errors)
            analysis_ms = (time.perf_counter() - t0) * 1000.0
            frame = Frame(
                index=self._frame_index,
                time=self.playback.time,
                world=world,
                results=results,
                errors=tuple(errors),
                analysis_ms=analysis_ms,
            )
            self._frame_index += 1
            self.history.append(frame)
            self.last_frame = frame
            return frame

    def clear_history(self) -> None:
        with self.lock:
            self.history.clear()

    # -- playback and simulation ------------------------------------------------------------

    @property
    def duration(self) -> float:
        return 0.0 if self.scenario is None else self.scenario.duration

    @property
    def has_sequence(self) -> bool:
        return self.scenario is not None and bool(self.scenario.keyframes) and self.duration > 0

    def _sequence_world(self, t: float) -> World:
        """The sequence at time ``t`` (our robots stay where they are while simulating)."""
        assert self.scenario is not None
        seq = sanitized(self.scenario.world_at(t))
        return with_team(seq, "us", self._world.us) if self.playback.simulate else seq

    def _edited(self) -> bool:
        """Whether the coach changed the world shown since playback put it there."""
        return self.has_sequence and self._world != self._sequence_world(self.playback.time)

    def _show(self, t: float, *, record: bool) -> None:
        self.playback.time = min(max(t, 0.0), self.duration)
        if self.has_sequence:
            self._set_world(self._sequence_world(self.playback.time), record=record)

    def seek(self, t: float) -> None:
        """Pauses and shows the sequence at ``t`` (clamped to ``[0, duration]``), as a scrub does.

        A world the coach edited (a drag while paused) is kept as an undo step.
        """
        with self.lock:
            if math.isfinite(t):
                self.playback.playing = False
                self._show(t, record=self._edited())

    def tick(self, dt: float) -> bool:
        """Advances playback/simulation by ``dt`` wall seconds; returns whether anything moved."""
        with self.lock:
            pb = self.playback
            if not pb.playing:
                return False
            changed = False
            if self.has_sequence:
                t = pb.time + dt * pb.speed
                if t > self.duration:
                    if pb.loop:
                        t = 0.0
                    else:
                        t = self.duration
                        pb.playing = False
                self._show(t, record=False)
                changed = True
            if pb.simulate:
                changed = self._drive(dt * pb.speed) or changed
            return changed

    def step_playback(self, dt: float = 0.1) -> None:
        """One manual step: pauses, advances ``dt`` (times speed), drives if simulating."""
        with self.lock:
            self.seek(self.playback.time + dt * self.playback.speed)
            if self.playback.simulate:
                self._drive(dt * self.playback.speed)

    def play(self) -> None:
        """Starts playback (from the start again when at the end); edits are kept for undo."""
        with self.lock:
            if self._edited():
                self.checkpoint()
            if self.has_sequence and self.playback.time >= self.duration:
                self._show(0.0, record=False)
            self.playback.playing = True

    def load_scenario(self, scenario: Scenario) -> None:
        """Replaces the world with ``scenario``'s first frame; its keyframes drive playback."""
        with self.lock:
            self.scenario = scenario
            self.playback.playing = False
            self.playback.time = 0.0
            self._set_world(sanitized(scenario.world), record=True)
            self._initial_world = self._world
            self.history.clear()

    def _drive(self, dt: float) -> bool:
        """Moves our robots toward their task points at ``robot_speed`` for ``dt`` seconds."""
        frame = self.last_frame
        if frame is None or "us" not in frame.results:
            return False
        targets = frame.results["us"].targets
        step = self.playback.robot_speed * dt
        team = self._world.us
        robots = []
        moved_any = False
        for r in team.all_robots:
            target = targets.get(r.id)
            if target is None or not r.available or not finite(target):
                robots.append(r)
                continue
            d = target - r.pos
            dist = d.norm
            if dist < 1e-9:
                robots.append(r)
                continue
            k = min(1.0, step / dist)
            vel = d * (self.playback.robot_speed / dist) if k < 1.0 else Vec(0.0, 0.0)
            robots.append(replace(r, pos=r.pos + d * k, vel=vel))
            moved_any = True
        if moved_any:
            w = with_team(self._world, "us", replace(team, all_robots=tuple(robots)))
            self._set_world(sanitized(w), record=False)
        return moved_any

    # -- exporting --------------------------------------------------------------------------

    def export_test(self) -> tuple[str, dict[str, Any]]:
        """The current world as a rule test: the file text and its ``expect:`` block.

        The file rounds positions to the millimetre, so the expectation is computed on the world
        read back from that text, by a fresh planner with the playbook's own settings: exactly
        what ``rolecall check`` computes for the file, so the saved test passes.
        """
        with self.lock:
            world = parse_scenario(dump_scenario(self._world)).world
            exp = expectation(Planner(self.playbook, team="us").step(world))
        return dump_scenario(world, expect=exp), exp

    def scenario_yaml(self) -> str:
        """The current world as a scenario file without expectations."""
        return dump_scenario(self._world)


def _mtime(path: Path | None) -> float | None:
    if path is None:
        return None
    try:
        return path.stat().st_mtime
    except OSError:
        return None


def unique_test_path(folder: Path, situation: str | None) -> Path:
    """A new file name in ``folder`` for an exported test (``test_<situation>_<n>.yaml``)."""
    stem = "test_" + "".join(c if c.isalnum() or c == "_" else "_" for c in (situation or "world"))
    for n in range(1, 10_000):
        p = folder / f"{stem}_{n}.yaml"
        if not p.exists():
            return p
    raise FileExistsError(f"no free test file name in {folder}")


def robot_ids(world: World, team: TeamName) -> list[int]:
    return [r.id for r in team_of(world, team).all_robots]


def entities(world: World) -> Iterable[Entity]:
    """The ball and every robot of both teams."""
    yield Entity.ball()
    for team in TEAMS:
        for rid in robot_ids(world, team):
            yield Entity.robot(team, rid)


__all__ = [
    "TEAMS",
    "VIEW_MODES",
    "Entity",
    "Frame",
    "Playback",
    "Session",
    "clamp_to_field",
    "default_world",
    "entities",
    "expectation",
    "moved",
    "sanitized",
    "unique_test_path",
]
