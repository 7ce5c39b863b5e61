"""What the panel says about the SSL rules: the zones in force, violations and moved points.

Pure functions of a frame's :class:`~rolecall.rules.FrameResult` (text only, no viser), shown
in the *Analysis* read-out under each team's tasks.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from ...rules import FrameResult
from ...rules.errors import PointSource
from ...rules.sslrules.rulebook import RULES, Violation, spoken
from ..scene.rulebook_style import VIOLATION_HEX, drawn_zones

MAX_ROWS = 12
"""Rows of a table shown at most (the rest are counted)."""


_WHOSE = {"our": "their", "their": "our"}


def rule_title(name: str, team: str = "us") -> str:
    """A rule's few words (``0.5 m from the ball``), or its name when unknown.

    The rulebook speaks for the team it checks; the panel always speaks for the coach's team,
    so under ``team="them"`` "our" and "their" trade places (their robots keep 0.2 m from
    *our* defence area), as the command in the same line (``their free kick``) does.
    """
    rule = RULES.get(name)
    title = rule.title if rule is not None else name
    if team != "them":
        return title
    return re.sub(r"\b(our|their)\b", lambda m: _WHOSE[m.group(1)], title)


def _robot(rid: int | None) -> str:
    return "–" if rid is None else str(rid)


def _more(rows: list[str], total: int) -> list[str]:
    if total > MAX_ROWS:
        return [*rows, f"| … | {total - MAX_ROWS} more | | |"]
    return rows


def rulebook_markdown(result: FrameResult, standing: Sequence[Violation] = ()) -> str:
    """The rulebook part of one team's read-out.

    The zones in force (the command's, faint on the board), the robots that stand in a zone now
    (``standing``: the team's, as the round judged them for the board's solid red rings too,
    :func:`~..board.standing.standing_in`), then the coach's points that break a rule (a red
    cross in a dashed ring: rule, robot, task key, how far in), those the legal point could not
    fix, and the points the rulebook moved (the coach's faint, the legal one solid) with the
    reason.
    """
    play = result.play
    command = (play.rules_for or play.command) if play is not None else None
    titles = [rule_title(z.rule, result.team) for z in drawn_zones(result.zones)]
    titles = list(dict.fromkeys(titles))
    where = f" ({spoken(command)})" if command and play is not None and not play.in_play else ""
    head = f"Zones{where}: " + (", ".join(titles) if titles else "none")
    out = [head]
    if standing:
        lines = [re.sub(r" \[\w+\]$", "", v.message) for v in standing[:MAX_ROWS]]
        if len(standing) > MAX_ROWS:
            lines.append(f"… {len(standing) - MAX_ROWS} more")
        out.append(
            f'**<span style="color:{VIOLATION_HEX}">◯</span> In a zone now** (a robot, ringed '
            "red on the board):  \n" + "  \n".join(lines)
        )
    if result.violations:
        rows = [
            f'| <span style="color:{VIOLATION_HEX}">✕</span> rule | robot | task | short by '
            "| fix at |",
            "|---|---|---|---|---|",
        ]
        for v in result.violations[:MAX_ROWS]:
            rows.append(
                f"| **{rule_title(v.rule, result.team)}** | {_robot(v.robot)} | `{v.key or '–'}` | "
                f"{v.distance:.2f} m | {at_text(v.at)} |"
            )
        n = len(result.violations)
        out.append(
            f"**{n} point{'s' if n != 1 else ''} break{'' if n != 1 else 's'} an SSL rule** "
            "(your rules' points, before the rulebook moved them; on the board a point, a red "
            "cross in a dashed ring, not a robot):\n\n" + "\n".join(_more(rows, n))
        )
    else:
        out.append("Every point keeps the SSL rules.")
    if result.unresolved:
        out.append(
            "**Still illegal after moving** (no legal point nearby): "
            + "; ".join(
                f"`{v.key or '–'}` robot {_robot(v.robot)}: {rule_title(v.rule, result.team)}"
                for v in result.unresolved[:MAX_ROWS]
            )
        )
    moved = [m for m in result.moves.values() if m.moved]
    moved += [m for m in result.holding.values() if m.moved]
    if moved:
        rows = ["| moved | robot | by | because |", "|---|---|---|---|"]
        for m in moved[:MAX_ROWS]:
            why = ", ".join(rule_title(r, result.team) for r in m.rules) or "–"
            if m.left_field:
                why += " (no legal point in the field of play)"
            rows.append(
                f"| `{m.key}` | {_robot(m.robot)} | {m.coach.dist(m.point):.2f} m | {why} |"
            )
        out.append(
            "Moved to a legal point (faint: your point; solid: where the robot goes):\n\n"
            + "\n".join(_more(rows, len(moved)))
        )
    return "\n\n".join(out)


def at_text(at: PointSource | None) -> str:
    """Where a task's point comes from, file name only: ``rules.yaml:14:13`` and its
    definitions' lines (``near_ball`` line 8); ``–`` for a robot without a task."""
    if at is None:
        return "–"
    text = f"`{Path(at.at.file).name}:{at.at.line}:{at.at.column}`"
    if at.definitions:
        text += " from " + ", ".join(f"`{n}` line {loc.line}" for n, loc in at.definitions)
    return text


__all__ = ["at_text", "rule_title", "rulebook_markdown"]
