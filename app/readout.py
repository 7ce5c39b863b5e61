"""What the panel says, as pure functions of the session's data (tests check it headlessly).

The analysis read-out, the roles legend, the line under the rules editor and the robot
dropdown's options: text only, no viser.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..rules import FrameResult, Role, RuleError, World
from .ball_in_play import PlayInfo, play_markdown
from .history import Frame
from .rulebook_readout import rulebook_markdown
from .rules_file import RulesFile
from .world_edits import TeamName, entities

TEAM_TITLES = {"us": "Ours", "them": "Theirs"}


def _m(v: float, unit: str = "m") -> str:
    return f"{v:.2f} {unit}" if math.isfinite(v) else "–"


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
    u = result.cost_unit
    out = [f"**{TEAM_TITLES[team]}** situation: `{result.situation or 'none'}`"]
    out.append(
        f"bottleneck {_m(result.bottleneck, u)} (optimum {_m(result.optimal_bottleneck, u)}), "
        f"total {_m(result.total, u)} (optimum {_m(result.optimal_total, u)})"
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
    play: PlayInfo | None = None,
) -> str:
    """The analysis read-out for ``frame`` (what the panel shows; also asserted by tests).

    ``play``: whether the ball is in play (the session's ``play_tracker.info``), shown first.
    """
    if frame is None:
        return "Waiting for the first frame…"
    parts = [play_markdown(play)] if play is not None else []
    for team in view:
        result = frame.results.get(team)
        if result is not None:
            parts.append(team_markdown(team, result, role_colors))
            parts.append(rulebook_markdown(result))
    if frame.errors:
        parts.append("**Rule errors**  \n" + "  \n".join(f"`{e}`" for e in frame.errors))
    timing = f"analysis {frame.analysis_ms:.1f} ms"
    if frame_ms is not None:
        timing = f"frame {frame_ms:.1f} ms · " + timing
    if latency_ms is not None:
        # The server's part only: the browser's drawing comes on top (rolecall bench --browser).
        timing += f" · drag-to-redraw {latency_ms:.1f} ms on the server (the page draws after)"
    parts.append(f"<small>Frame {frame.index}: {timing}</small>")
    return "\n\n".join(parts)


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


def robot_options(world: World) -> tuple[str, ...]:
    return tuple(e.label for e in entities(world) if e.kind == "robot") or ("none",)


__all__ = [
    "TEAM_TITLES",
    "analysis_markdown",
    "robot_options",
    "role_legend",
    "rules_status",
    "team_markdown",
]
