"""What the panel says, as pure functions of the session's data (tests check it headlessly).

The analysis read-out, the roles legend, the line under the rules editor and the robot
dropdown's options: text only, no viser.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from ...rules import FrameResult, Role, RuleError, World
from ...rules.costs import robot_costs
from ...rules.motion import MotionLimits
from ...rules.review.compare import MethodAnswer
from ...rules.testing.lint import Finding
from ..board.ball_in_play import PlayInfo, play_markdown
from ..board.history import Frame
from ..board.rules_file import RulesFile
from ..board.standing import Standing, standing_in
from ..board.world_edits import TeamName, entities
from .rulebook_readout import rulebook_markdown

TEAM_TITLES = {"us": "Ours", "them": "Theirs"}


def score_text(v: float, unit: str) -> str:
    """A score in the rules' cost unit (``0.32 m``, ``1.10 s`` under ``cost: time``);
    ``–`` when there is none."""
    return f"{v:.2f} {unit}" if math.isfinite(v) else "–"


def role_legend(roles: Mapping[str, Role]) -> str:
    """Markdown legend: a coloured swatch, name and description per role, and whose labels
    and lines are whose."""
    lines = []
    for name, role in roles.items():
        lines.append(
            f'<span style="color:{role.color}">■</span> **{name}** {role.description}'.rstrip()
        )
    lines.append(WHOSE)
    return "  \n".join(lines)


WHOSE = (
    "**Ours**: labels on white plates, solid lines, diamond markers. **Theirs**: labels on "
    "dark plates with a light edge, dashed lines, round markers."
)
"""The legend's line that tells the two analyzers' drawings apart (the both-analyzers view)."""


def team_markdown(
    team: TeamName,
    result: FrameResult,
    role_colors: Mapping[str, str],
    world: World | None = None,
    limits: MotionLimits | None = None,
) -> str:
    """One team's read-out: situation, robot → role and its cost (with ``cost: time`` its
    arrival time and speed profile; the bottleneck pair marked), tasks, dropped tasks and
    scores. ``world`` is the world the frame was decided on; ``limits`` the team's motion
    limits (the playbook's ``motion[team]``)."""
    u = result.cost_unit
    out = [f"**{TEAM_TITLES[team]}** situation: `{result.situation or 'none'}`"]
    best_b, best_t = score_text(result.optimal_bottleneck, u), score_text(result.optimal_total, u)
    out.append(
        f"bottleneck {score_text(result.bottleneck, u)} (optimum {best_b}), "
        f"total {score_text(result.total, u)} (optimum {best_t})"
        + (" · switched" if result.switched else "")
        + (" · held" if result.held else "")
    )
    who = {key: rid for rid, key in result.assignment.items()}
    costs = {c.robot: c for c in robot_costs(result, world, limits)}
    rows = [f"| robot | role | task | cost ({u}) |", "|---|---|---|---|"]
    for rid, role in sorted(result.roles.items()):
        key = result.assignment.get(rid)
        color = role_colors.get(role, "#999999")
        c = costs.get(rid)
        cost = "–" if c is None else _md_escape(c.text)
        if c is not None and c.bottleneck:
            cost = "**" + cost.replace(" · bottleneck", "") + " ◀ bottleneck**"
        rows.append(
            f'| {rid} | <span style="color:{color}">■</span> {role} | {key or "–"} | {cost} |'
        )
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
    play: PlayInfo | None = None,
    compare: Mapping[str, MethodAnswer] | None = None,
    motion: Mapping[str, MotionLimits] | None = None,
    standing: Standing | None = None,
) -> str:
    """The analysis read-out for ``frame`` (what the panel shows; also asserted by tests).

    ``play``: whether the ball is in play (the session's ``play_tracker.info``), shown first.
    ``compare``: another method's answer per team (*Compare with*): its bottleneck and total
    beside minimax's, under the team's scores.
    ``motion``: the playbook's motion limits per team, for the speed profiles under
    ``cost: time``.
    ``standing``: the robots standing in a zone now per team in view, as the round judged them
    once for the read-out and the board's rings (:func:`~..board.standing.standing_in`); None
    judges them here (a read-out made alone).
    """
    if frame is None:
        return "Waiting for the first frame…"
    if standing is None:
        standing = standing_in(frame, view)
    parts = [play_markdown(play)] if play is not None else []
    if frame.errors:  # first: they are why robots below stand idle
        parts.append(
            "**Rule errors** (tasks they stop are missing below)  \n"
            + "  \n".join(f"`{e}`" for e in frame.errors)
        )
    for team in view:
        result = frame.results.get(team)
        if result is not None:
            limits = None if motion is None else motion.get(team)
            parts.append(team_markdown(team, result, role_colors, frame.world, limits))
            answer = None if compare is None else compare.get(team)
            if answer is not None:
                parts.append(compare_markdown(result, answer))
            parts.append(rulebook_markdown(result, standing.get(team, ())))
    timing = f"analysis {frame.analysis_ms:.1f} ms"
    if frame_ms is not None:
        timing = f"frame {frame_ms:.1f} ms · " + timing
    if latency_ms is not None:
        # The server's part only: the browser's drawing comes on top (rolecall bench --browser).
        timing += f" · drag-to-redraw {latency_ms:.1f} ms on the server (the page draws after)"
    parts.append(f"<small>Frame {frame.index}: {timing}</small>")
    return "\n\n".join(parts)


def compare_markdown(result: FrameResult, answer: MethodAnswer) -> str:
    """Minimax's optimum beside another method's answer: bottlenecks, totals, who differs."""
    u = result.cost_unit
    moved = sum(
        1 for rid, key in answer.assignment.items() if result.optimal_assignment.get(rid) != key
    )
    same = "the same pairs" if moved == 0 else f"{moved} robot{'' if moved == 1 else 's'} elsewhere"
    b, best_b = score_text(answer.bottleneck, u), score_text(result.optimal_bottleneck, u)
    t, best_t = score_text(answer.total, u), score_text(result.optimal_total, u)
    return (
        f"**Compare with** `{answer.method}` (faint lines): bottleneck {b} vs minimax {best_b}, "
        f"total {t} vs minimax {best_t}; {same}"
    )


def rules_status(rules: RulesFile, error: RuleError | None) -> str:
    """The lines under the editor: which rules run, whether the file holds them, the last error.

    A failed save is never silent: the rules that run are named, and so is the file that
    still holds other ones.
    """
    n = len(rules.playbook.roles)
    if rules.saved and rules.saved_text is None:
        running = f"Running the shipped playbook ({n} roles). *Save* writes `{rules.path}`."
    elif rules.saved:
        running = f"Running `{rules.path}` as saved ({n} roles)."
    elif rules.saved_text is None:
        running = (
            f"Running **{rules.source}** ({n} roles), **not saved**: *Save* writes `{rules.path}`."
        )
    else:
        running = (
            f"Running **{rules.source}** ({n} roles), **not saved**: "
            f"`{rules.path}` holds other rules."
        )
    if rules.save_error is not None:
        running += f"  \n**Last save failed:** {rules.save_error}"
    if error is None:
        return running
    return f"**Not applied:** `{error}`  \n{running} (the last good rules keep running)"


LINT_SHOWN = 12
"""Findings the Rules tab lists at most (the rest are counted)."""


_MD_ESCAPES = str.maketrans({c: "\\" + c for c in "\\`*_[]|#<>"})
"""Markdown's special characters, each behind a backslash (one pass over the text)."""


def _md_escape(text: str) -> str:
    """``text`` shown literally in markdown (no emphasis, links, tables or HTML from it)."""
    return text.translate(_MD_ESCAPES)


def finding_line(f: Finding) -> str:
    """One lint finding as ``name:line:col: message (context; world)``, file name only."""
    where = ""
    if f.location is not None:
        where = f"{Path(f.location.file).name}:{f.location.line}:{f.location.column}: "
    short = Finding(None, f.message, f.severity, f.context, f.first_world, f.worlds)
    return where + str(short)


def lint_counts(findings: Sequence[Finding]) -> str:
    """``2 errors, 1 note``."""
    errors = sum(f.is_error for f in findings)
    notes = len(findings) - errors
    return f"{errors} error{'' if errors == 1 else 's'}, {notes} note{'' if notes == 1 else 's'}"


def lint_markdown(findings: Sequence[Finding] | None, *, limit: int = LINT_SHOWN) -> str:
    """What the Rules tab says about the running rules' lint (``rolecall lint``'s findings).

    Errors come first, then notes, each with ``file:line:column``; None: the lint is running.
    """
    if findings is None:
        return "<small>Lint: running…</small>"
    if not findings:
        return (
            "<small>Lint: clean (every definition, situation and task ran on the sample "
            "worlds without an error).</small>"
        )
    lines = [f"**Lint: {lint_counts(findings)}** (as `rolecall lint` reports them)"]
    lines += [f"- {_md_escape(finding_line(f))}" for f in findings[:limit]]
    if len(findings) > limit:
        lines.append(f"- … and {len(findings) - limit} more (run `rolecall lint --rules FILE`)")
    return "\n".join(lines)


def robot_options(world: World) -> tuple[str, ...]:
    return tuple(e.label for e in entities(world) if e.kind == "robot") or ("none",)


__all__ = [
    "TEAM_TITLES",
    "analysis_markdown",
    "compare_markdown",
    "finding_line",
    "lint_counts",
    "lint_markdown",
    "robot_options",
    "role_legend",
    "rules_status",
    "score_text",
    "team_markdown",
]
