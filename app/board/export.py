"""*Save as test*: the frame the board showed, as a scenario file ``rolecall check`` reproduces.

The roles on the board are not always the optimum of the world on it: hysteresis may hold an
earlier assignment (the board shows robot 2 as clearer while the optimum would make it the
defender). A single-world test would expect the optimum, since ``rolecall check`` starts each
file with a fresh planner. So the test carries the hysteresis state that produced the shown
roles as keyframes before the shown one: a short sequence that the planner runs in order, as
``check`` does, holding what the board held.

The keyframes are found, not guessed: each candidate is written as the file would be and run
the way ``rolecall check`` runs it (fresh planners with the rules' own settings, the worlds as
the file holds them, to the millimetre, the ball in play tracked from keyframe to keyframe),
and the first whose last frame decides exactly what the board showed (situation, every
robot's task and point, held or not, legal or not) is written. Where ``check``'s tracking of
the ball in play from keyframe to keyframe would differ from the board's own (recorded with
each frame of the timeline), the keyframe states the board's answer (``ball_in_play:``).
The candidates, shortest first:

1. the shown world alone (nothing held: the optimum is what was shown);
2. the board's frame where the held roles were chosen (the last frame whose roles were that
   frame's optimum), then the shown world;
3. the shown world with the robots standing on the task points they hold (there the held
   roles are the optimum), then the shown world;
4. every distinct world of the timeline since the roles were chosen, thinned to the frames
   that matter.

The last keyframe's ``expect:`` pins the situation, the task counts, every robot's task key
(``marker:1``; the role for a robot without a task), every target point (``points:`` with
``tolerance:``), whether the rules' points break an SSL rule (``legal:``) and, in a
sequence, whether hysteresis held the roles (``held:``). When no
candidate reproduces the board (the timeline lost the frames, or the board's margin is not
the rules'), the file expects what ``check`` decides and :attr:`ExportedTest.notes` says why.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...rules import (
    FrameResult,
    Playbook,
    RuleError,
    World,
    dump_scenario,
    dump_sequence,
    parse_scenario,
)
from ...rules.sslrules.inplay import BallInPlay, PlayState
from ...rules.testing.check import run_frames, run_scenario
from ...rules.testing.expectations import expectation
from ..panel.readout import TEAM_TITLES
from .history import Frame, FrameRecord
from .rules_file import RulesFile
from .world_edits import Entity, TeamName, moved

POINT_MATCH = 0.005
"""How far (metres) a target computed on the file's rounded world may be from the board's and
still count as the same decision (rounding moves a robot by at most 0.7 mm)."""
MAX_CHAIN = 120
"""Most keyframes a saved test replays (the newest distinct worlds of the timeline)."""
THIN_LIMIT = 24
"""A replay of at most this many keyframes is thinned to the ones that matter."""


@dataclass(frozen=True)
class ExportedTest:
    """A saved test: its file text and what it pins.

    Attributes:
        text: The scenario file.
        expectations: The last keyframe's ``expect:`` block per team.
        situation: The situation of the first team's block (names the file).
        keyframes: 1 for a single world, else the sequence's keyframes.
        reproduces: Whether ``rolecall check`` decides for the file exactly what the board
            showed (else the file expects what ``check`` decides; ``notes`` say why).
        passes: Whether the file passes ``rolecall check`` with the rules it was made with
            (a frame with rule errors fails until they are fixed).
        held: One line per team whose roles hysteresis held (what the optimum would be).
        notes: What the coach should know about the file (for the notice).
        rules: The ``rules:`` the file names, None when it names none.
    """

    text: str
    expectations: Mapping[TeamName, dict[str, Any]]
    situation: str | None
    keyframes: int
    reproduces: bool
    passes: bool
    held: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    rules: str | None = None


def rounded(world: World) -> World:
    """``world`` as a scenario file holds it (positions to the millimetre)."""
    return parse_scenario(dump_scenario(world)).world


def same_decision(got: FrameResult, shown: FrameResult) -> bool:
    """Whether ``got`` decided what the board showed: situation, every robot's task and role,
    held or not, and target points within :data:`POINT_MATCH`."""
    if (got.situation, got.roles, got.assignment, got.held, got.legal) != (
        shown.situation,
        shown.roles,
        shown.assignment,
        shown.held,
        shown.legal,
    ):
        return False
    if got.targets.keys() != shown.targets.keys():
        return False
    return all(got.targets[r].dist(p) <= POINT_MATCH for r, p in shown.targets.items())


def held_summary(team: TeamName, result: FrameResult) -> str | None:
    """What hysteresis held for ``team`` this frame, in a coach's words (None: nothing held)."""
    if not result.held:
        return None
    role_of = {t.key: t.role for t in result.tasks}
    parts = []
    for rid, key in sorted(result.assignment.items()):
        best = result.optimal_assignment.get(rid)
        if best != key:
            now = role_of.get(key, key)
            optimum = "no task" if best is None else role_of.get(best, best)
            if optimum == now:  # the same role, another task: name the tasks
                parts.append(f"robot {rid} {now}, task {key} (optimum: task {best})")
            else:
                parts.append(f"robot {rid} {now} (optimum: {optimum})")
    return f"{TEAM_TITLES[team]}: hysteresis held " + ", ".join(parts)


Moment = tuple[str, World, PlayState | None]
"""A keyframe to be: its note, its world (as the file holds it), and whose position rules the
board held in it (None: the world's referee command alone, :meth:`PlayState.of`)."""


def _wanted(world: World, play: PlayState | None) -> PlayState:
    return play if play is not None else PlayState.of(world.referee)


def play_statements(frames: Sequence[Moment]) -> dict[int, bool]:
    """The ``ball_in_play:`` keyframes ``0, 1, ...`` (one second apart) must state so that
    ``check`` holds the position rules the board held in each.

    ``check`` tracks a sequence from keyframe to keyframe (a free kick is in play once the ball
    moved 5 cm, ...); the board tracked its own frames (a coach's drag is not a kick, the coach
    may declare a kick taken). Where the two differ, the keyframe states the board's answer.
    """
    tracker = BallInPlay()
    out: dict[int, bool] = {}
    for i, (_, w, play) in enumerate(frames):
        want = _wanted(w, play)
        probe = copy.deepcopy(tracker)
        got = probe.update(w, float(i))
        if (got.rules_for, got.started) != (want.rules_for, want.started):
            stated = copy.deepcopy(tracker)
            try:
                stated.update(w, float(i), ball_in_play=want.in_play)
            except ValueError:
                pass  # it cannot be stated: the check of the candidate decides
            else:
                out[i], probe = want.in_play, stated
        tracker = probe
    return out


def _single_statement(world: World, play: PlayState | None) -> bool | None:
    """``ball_in_play:`` for a single world, where the board's state is not the command's own
    (a free kick the board counts as taken); None where none is needed or possible."""
    want = _wanted(world, play)
    alone = PlayState.of(world.referee)
    if (want.rules_for, want.started) == (alone.rules_for, alone.started):
        return None
    try:
        PlayState.of(world.referee, ball_in_play=want.in_play)
    except ValueError:
        return None  # a single world cannot say it (a kick-off's normal start): a sequence can
    return want.in_play


def render(
    frames: Sequence[Moment],
    *,
    blocks: Sequence[dict[str, Any]] = (),
    name: str | None = None,
    rules: str | None = None,
) -> str:
    """The test file for ``frames`` (one: a single world), with ``blocks`` as the last frame's
    ``expect:`` and the ball-in-play statements the board's play states need."""
    expect = list(blocks) or None
    if len(frames) == 1:
        _, world, play = frames[0]
        return dump_scenario(
            world,
            expect=expect,
            name=name,
            rules=rules,
            ball_in_play=_single_statement(world, play),
        )
    return dump_sequence(
        [(float(i), w, note) for i, (note, w, _) in enumerate(frames)],
        expect=None if expect is None else {len(frames) - 1: expect},
        ball_in_play=play_statements(frames),
        name=name,
        rules=rules,
    )


def checked(
    text: str, playbook: Playbook, teams: Sequence[TeamName]
) -> dict[TeamName, FrameResult]:
    """What ``rolecall check`` decides for the last frame of ``text``, per team."""
    scenario = parse_scenario(text)
    out: dict[TeamName, FrameResult] = {}
    for team in teams:
        for _, frame in run_frames(scenario, playbook, team):
            out[team] = frame
    return out


def _distinct(frames: Iterable[Moment]) -> list[Moment]:
    """``frames`` without a moment equal to the one before it (the planner decides it again
    the same way)."""
    out: list[Moment] = []
    for m in frames:
        if out and out[-1][1:] == m[1:]:
            out[-1] = m
            continue
        out.append(m)
    return out


class _Finder:
    """Tries candidate keyframes until one reproduces the shown frame."""

    def __init__(self, shown: Frame, playbook: Playbook, teams: Sequence[TeamName]) -> None:
        self.shown = shown
        self.playbook = playbook
        self.teams = teams
        play = shown.results[teams[0]].play if teams else None
        self.last: Moment = (
            f"frame {shown.index} on the board: what the coach saw",
            rounded(shown.world),
            play,
        )
        self.tried: set[tuple[tuple[World, PlayState | None], ...]] = set()

    def reproduces(self, frames: Sequence[Moment]) -> dict[TeamName, FrameResult] | None:
        """What check decides for ``frames`` when it is what the board showed, else None."""
        key = tuple((w, p) for _, w, p in frames)
        if key in self.tried:
            return None
        self.tried.add(key)
        try:
            got = checked(render(frames), self.playbook, self.teams)
        except (ValueError, RuleError):  # a sequence the format cannot hold
            return None
        if all(same_decision(got[t], self.shown.results[t]) for t in self.teams):
            return got
        return None

    def thinned(self, frames: list[Moment]) -> list[Moment]:
        """``frames`` with every earlier keyframe the result does not need left out."""
        if len(frames) > THIN_LIMIT:
            return frames
        i = 0
        while i < len(frames) - 1:
            trial = frames[:i] + frames[i + 1 :]
            if self.reproduces(trial) is not None:
                frames = trial
            else:
                i += 1
        return frames


def _candidates(finder: _Finder, records: Sequence[FrameRecord]) -> Iterable[list[Moment]]:
    shown, last = finder.shown, finder.last
    yield [last]
    field = shown.world.field
    past = [r for r in records if r.index < shown.index and r.world.field == field]
    anchors: dict[int, FrameRecord] = {}
    for team in finder.teams:
        for rec in reversed(past):
            tr = rec.teams.get(team)
            if tr is not None and not tr.held:
                anchors[rec.index] = rec
                break
    if anchors:
        here = "where the roles held later were chosen"
        first: list[Moment] = [
            (f"frame {i} on the board: {here}", rounded(r.world), r.play)
            for i, r in sorted(anchors.items())
        ]
        yield [*first, last]
    staged = shown.world
    for team in finder.teams:
        result = shown.results[team]
        for rid, target in result.targets.items():
            staged = moved(staged, Entity.robot(team, rid), target)
    if staged != shown.world:
        on_tasks = "the robots on the task points they hold: these roles are the optimum here"
        yield [(on_tasks, rounded(staged), last[2]), last]
    start = min(anchors) if anchors else (past[0].index if past else shown.index)
    chain = _distinct(
        (f"frame {r.index} on the board", rounded(r.world), r.play)
        for r in past
        if r.index >= start
    )
    yield [*chain[-(MAX_CHAIN - 1) :], last]


def rules_reference(rules: RulesFile, folder: Path) -> tuple[str | None, str | None]:
    """The ``rules:`` a test saved in ``folder`` names, and a note when it cannot name one.

    Returns:
        ``(None, None)`` for the shipped playbook (a scenario naming no rules uses it); the
        rules file relative to ``folder`` when the running rules are the file's; ``(None,
        note)`` when the running rules are in no file (editor text applied, an upload, a failed
        save): the test then names no rules rather than a file that holds other ones.
    """
    if rules.saved and rules.saved_text is None:
        return None, None
    if rules.saved:
        try:
            return os.path.relpath(rules.path, folder), None
        except ValueError:  # another drive (Windows)
            return str(rules.path), None
    return None, (
        f"the rules that run ({rules.source}) are not saved in any file, so the test names no "
        f"rules: Save them, then run rolecall check --rules {rules.path} on the test"
    )


def export_test(
    shown: Frame,
    records: Sequence[FrameRecord],
    playbook: Playbook,
    *,
    teams: Sequence[TeamName] = ("us",),
    rules: str | None = None,
    name: str | None = None,
    why_not: Sequence[str] = (),
) -> ExportedTest:
    """The test pinning ``shown`` (see the module docstring for how its keyframes are found).

    Args:
        shown: The frame the board drew.
        records: The timeline's frames (oldest first; ``shown`` among the newest).
        playbook: The rules that made ``shown`` (the test is checked with them).
        teams: Whose roles to pin (the teams the board showed).
        rules: The ``rules:`` to write (see :func:`rules_reference`).
        name: The file's ``name:``.
        why_not: Known reasons the board's decisions may not be reproducible (the board's
            margin is not the rules'), said when they are not.
    """
    teams = [t for t in teams if t in shown.results]
    finder = _Finder(shown, playbook, teams)
    chosen: list[Moment] | None = None
    for frames in _candidates(finder, records):
        if finder.reproduces(frames) is not None:
            chosen = finder.thinned(frames) if len(frames) > 3 else frames
            break
    notes: list[str] = []
    reproduces = chosen is not None
    if chosen is None:
        chosen = [finder.last]
        why = "; ".join(why_not) or "the timeline no longer holds the frames that chose them"
        notes.append(
            f"rolecall check does not decide the roles the board shows ({why}): "
            "the test expects what check decides"
        )
    results = checked(render(chosen), playbook, teams)
    sequence = len(chosen) > 1
    blocks = [
        expectation(results[t], team=t, points=True, held=results[t].held if sequence else None)
        for t in teams
    ]
    text = render(chosen, blocks=blocks, name=name, rules=rules)
    passes = bool(blocks) and all(r.passed for r in run_scenario(parse_scenario(text), playbook))
    if any(results[t].errors for t in teams):
        notes.append("the frame has rule errors: the test fails until they are fixed")
    held = tuple(s for t in teams if (s := held_summary(t, shown.results[t])) is not None)
    if held and reproduces and sequence:
        notes.append(
            f"the test replays {len(chosen) - 1} earlier keyframe"
            f"{'' if len(chosen) == 2 else 's'} so that rolecall check holds these roles too"
        )
    return ExportedTest(
        text=text,
        expectations=dict(zip(teams, blocks, strict=True)),
        situation=blocks[0]["situation"] if blocks else None,
        keyframes=len(chosen),
        reproduces=reproduces,
        passes=passes,
        held=held,
        notes=tuple(notes),
        rules=rules,
    )


__all__ = [
    "MAX_CHAIN",
    "POINT_MATCH",
    "ExportedTest",
    "Moment",
    "checked",
    "export_test",
    "held_summary",
    "play_statements",
    "render",
    "rounded",
    "rules_reference",
    "same_decision",
]
