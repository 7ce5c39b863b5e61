"""``rolecall audit``: a playbook's SSL-rule violations on random legal worlds.

Runs the playbook on the worlds of :func:`rules.testing.sampling.sample_frames` (every referee
command,
the normal start after kick-offs and penalties, free kicks already taken; both divisions; a
fixed seed), judges every frame's points before legalisation (:mod:`rules.sslrules.rulebook`), and
tables the violations per rule and command, and beside them the targets that break no rule
but a robot cannot follow or a coach would not pick (:mod:`.oddities`). The worst world (most
violations, then the deepest) can be written as a scenario file whose ``expect: {legal:
true}`` fails until the playbook is fixed.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..planner import FrameResult, Planner
from ..playbook import Playbook
from ..scenario import dump_scenario, expect_block_lines
from ..sslrules.inplay import FREE_KICKS
from ..sslrules.rulebook import Violation
from .expectations import expectation
from .oddities import KINDS, oddities
from .sampling import DIVISIONS, Sample, cases, sample_frames

DEFAULT_OUTPUT = "audit-worst.yaml"
"""Where ``rolecall audit`` writes the worst example, in the current folder, by default."""

PLACES_SHOWN = 4
"""Playbook places listed per rule in the report (the rest are counted)."""


@dataclass
class Cell:
    """Violations of one rule under one case."""

    violations: int = 0
    worlds: int = 0
    deepest: float = 0.0


@dataclass
class AuditReport:
    """What :func:`audit` found.

    Attributes:
        worlds: Worlds judged.
        per_case: Worlds judged per case label.
        illegal: Worlds with at least one violation, per case label.
        cells: (rule, case label) -> :class:`Cell`.
        errors: Rule errors at run time (text, once each), which also make a playbook unsafe.
        worst: The worst sample and its violations, if any.
        seed: The seed used.
        per_command: Worlds per case and division.
        divisions: The divisions sampled.
        places: Rule -> where in the playbook the broken points come from (a task's ``at:``,
            see :class:`rules.errors.PointSource`) -> violations.
        odd: (kind, case label) -> targets: ``blocked`` (the rules' points closer than 0.20 m
            to an opponent robot, before legalisation, as the violations are judged) and the
            :mod:`.oddities` of the targets the robots are sent to (``inside_opponent``,
            ``behind_goal_line``, ``outside_lines``). Not rule violations: they do not fail
            the audit.
    """

    worlds: int = 0
    per_case: dict[str, int] = field(default_factory=dict)
    illegal: dict[str, int] = field(default_factory=dict)
    cells: dict[tuple[str, str], Cell] = field(default_factory=dict)
    errors: dict[str, int] = field(default_factory=dict)
    worst: tuple[Sample, FrameResult] | None = None
    seed: int = 0
    per_command: int = 0
    divisions: tuple[str, ...] = ()
    places: dict[str, dict[str, int]] = field(default_factory=dict)
    odd: dict[tuple[str, str], int] = field(default_factory=dict)

    @property
    def violations(self) -> int:
        return sum(c.violations for c in self.cells.values())

    @property
    def illegal_worlds(self) -> int:
        return sum(self.illegal.values())

    def per_rule(self) -> dict[str, tuple[int, int]]:
        """Rule -> (violations, worlds with one), most violations first."""
        out: dict[str, list[int]] = {}
        for (rule, _), c in self.cells.items():
            acc = out.setdefault(rule, [0, 0])
            acc[0] += c.violations
            acc[1] += c.worlds
        return {r: (v[0], v[1]) for r, v in sorted(out.items(), key=lambda kv: (-kv[1][0], kv[0]))}


def _score(vs: list[Violation]) -> tuple[int, float]:
    return len(vs), sum(v.distance for v in vs)


def audit(
    playbook: Playbook,
    *,
    seed: int = 0,
    per_command: int = 125,
    divisions: Iterable[str] = DIVISIONS,
    team: str = "us",
    progress: Callable[[int, int], None] | None = None,
) -> AuditReport:
    """Judges ``playbook`` on random legal worlds.

    Args:
        playbook: The rules.
        seed: The sampling seed (the same seed gives the same worlds).
        per_command: Worlds per case and division (125 gives 6,000 worlds for the 24 cases of
            two divisions).
        divisions: Divisions to sample.
        team: Whose analyzer: ``us`` (the sampled worlds are legal for the opponents, so this
            is the one to audit) or ``them``.
        progress: Called with (done, total) now and then.

    Returns:
        The :class:`AuditReport`.
    """
    divisions = tuple(divisions)
    report = AuditReport(seed=seed, per_command=per_command, divisions=divisions)
    samples = sample_frames(seed, per_command, divisions)
    total = len(samples)
    worst_score: tuple[int, float] = (0, 0.0)
    for i, s in enumerate(samples):
        if progress is not None and i % 200 == 0:
            progress(i, total)
        frame = Planner(playbook, team=team).step(s.world, play=s.play)
        report.worlds += 1
        report.per_case[s.case] = report.per_case.get(s.case, 0) + 1
        for e in frame.errors:
            report.errors[str(e)] = report.errors.get(str(e), 0) + 1
        kinds = ["blocked"] * len(frame.blocked) + [o.kind for o in oddities(s.world, frame)]
        for kind in kinds:
            report.odd[(kind, s.case)] = report.odd.get((kind, s.case), 0) + 1
        if not frame.violations:
            continue
        report.illegal[s.case] = report.illegal.get(s.case, 0) + 1
        seen: set[str] = set()
        for v in frame.violations:
            cell = report.cells.setdefault((v.rule, s.case), Cell())
            cell.violations += 1
            cell.deepest = max(cell.deepest, v.distance)
            if v.at is not None:
                where = report.places.setdefault(v.rule, {})
                where[str(v.at)] = where.get(str(v.at), 0) + 1
            if v.rule not in seen:
                cell.worlds += 1
                seen.add(v.rule)
        score = _score(frame.violations)
        if score > worst_score:
            worst_score = score
            report.worst = (s, frame)
    if progress is not None:
        progress(total, total)
    return report


def format_report(report: AuditReport, *, name: str = "the playbook") -> str:
    """The report as text: one row per rule and command, then totals per rule."""
    lines = [
        f"Audit of {name} on {report.worlds:,} random legal worlds (seed {report.seed}, "
        f"{report.per_command} per command and division; {', '.join(report.divisions)}); "
        "points judged before legalisation",
    ]
    if report.cells:
        order = [c.label for c in cases()]
        head = (
            f"{'rule':<20}{'command':<44}{'violations':>11}{'worlds':>8}{'share':>7}"
            f"{'deepest m':>11}"
        )
        lines += ["", head, "-" * len(head)]
        for (rule, case), c in sorted(
            report.cells.items(),
            key=lambda kv: (kv[0][0], order.index(kv[0][1]) if kv[0][1] in order else 99),
        ):
            n = report.per_case.get(case, 1)
            lines.append(
                f"{rule:<20}{case:<44}{c.violations:>11}{c.worlds:>8}"
                f"{c.worlds / n:>7.0%}{c.deepest:>11.2f}"
            )
        lines += ["", "per rule:"]
        for rule, (v, w) in report.per_rule().items():
            lines.append(f"  {rule:<20}{v:>6} violations in {w:>5} worlds")
            places = sorted(report.places.get(rule, {}).items(), key=lambda kv: -kv[1])
            for at, n in places[:PLACES_SHOWN]:
                lines.append(f"    at: {at}: {n:,} violation{'' if n == 1 else 's'}")
            if len(places) > PLACES_SHOWN:
                lines.append(f"    ... and {len(places) - PLACES_SHOWN} more places")
    lines += _odd_lines(report)
    share = report.illegal_worlds / report.worlds if report.worlds else 0.0
    lines.append(
        f"total: {report.violations:,} violations in {report.illegal_worlds:,} of "
        f"{report.worlds:,} worlds ({share:.0%})"
    )
    if report.errors:
        lines.append(f"rule errors at run time ({len(report.errors)} kinds):")
        for text, n in sorted(report.errors.items(), key=lambda kv: -kv[1])[:10]:
            lines.append(f"  {n}x {text}")
    return "\n".join(lines)


def rules_reference(rules: str | os.PathLike[str], out: str | os.PathLike[str]) -> str:
    """How a scenario written to ``out`` names the rules file ``rules`` (its ``rules:``):
    relative to the scenario's folder, as ``rules:`` is read."""
    return os.path.relpath(Path(rules).resolve(), Path(out).resolve().parent)


ODD_COLUMNS = ("blocked", *KINDS)


def _odd_lines(report: AuditReport) -> list[str]:
    """Blocked targets and odd points per command (none: one line saying so)."""
    total = {k: sum(n for (kind, _), n in report.odd.items() if kind == k) for k in ODD_COLUMNS}
    summary = ", ".join(f"{total[k]} {k.replace('_', ' ')}" for k in ODD_COLUMNS)
    lines = ["", f"blocked targets and odd points (not rule violations): {summary}"]
    if not any(total.values()):
        return lines
    head = f"{'command':<44}" + "".join(f"{k:>18}" for k in ODD_COLUMNS)
    lines += [head, "-" * len(head)]
    for c in cases():
        row = [report.odd.get((k, c.label), 0) for k in ODD_COLUMNS]
        if any(row):
            lines.append(f"{c.label:<44}" + "".join(f"{n:>18}" for n in row))
    return lines


def worst_scenario(
    report: AuditReport, *, rules: str | None = None, rules_key: str | None = None
) -> str | None:
    """The worst world as scenario text (``expect: {legal: true}``), or None if all legal.

    Args:
        report: The audit's report.
        rules: The rules file the audit ran, named in the file's comment.
        rules_key: The file's ``rules:`` (see :func:`rules_reference`), so that a plain
            ``rolecall check`` runs the audited rules; None: none (the shipped playbook).
    """
    if report.worst is None:
        return None
    sample, frame = report.worst
    n = len(frame.violations)
    head = [
        f"# rolecall audit: the worst of {report.worlds:,} random legal worlds (seed "
        f"{report.seed}), {sample.case} in {sample.division}.",
        f"# Rules: {rules or 'the shipped playbook'}. Its points broke {n} "
        f"rule{'' if n == 1 else 's'} here (before legalisation):",
    ]
    head += [f"#   {v.text}" for v in frame.violations[:20]]
    if len(frame.violations) > 20:
        head.append(f"#   ... and {len(frame.violations) - 20} more")
    head.append("# rolecall check passes this file once every point is legal.")
    expect = expectation(frame, decision=False, legal=True)
    play = sample.play
    name = f"audit worst: {sample.case}"
    if play.rules_for is not None and play.rules_for != play.command:
        # The normal start after a kick-off or penalty: a sequence, that command first.
        first = replace(sample.world, referee=play.rules_for)
        lines = dump_scenario(first, name=name, rules=rules_key).splitlines()
        top = ("name:", "rules:", "field:")
        body = [ln for ln in lines if ln.startswith(top)]
        body += ["frames:", "  - t: 0"]
        body += ["    " + ln for ln in lines if not ln.startswith(top)]
        body += ["  - t: 0.1", f"    referee: {play.command}"]
        body += ["    " + ln for ln in expect_block_lines(expect)]
        return "\n".join(head + body) + "\n"
    in_play = True if play.in_play and play.command in FREE_KICKS else None
    text = dump_scenario(
        sample.world, expect=expect, name=name, rules=rules_key, ball_in_play=in_play
    )
    return "\n".join(head) + "\n" + text


def clean_audit_note(out: Path | None) -> str:
    """What a clean audit says about the worst-example file: it wrote nothing, and an earlier
    file at ``out`` (None: ``-o -``, no file) is left as it was, which it names."""
    text = "no point broke a rule: no worst example written"
    if out is not None and out.exists():
        text += f"; {out} from an earlier audit is left as it was (delete it if it is stale)"
    return text


def print_progress(done: int, total: int) -> None:
    """A progress report on stderr: one line rewritten on a terminal, else every tenth."""
    if sys.stderr.isatty():
        end = "\n" if done >= total else ""
        print(f"\raudit: {done:,}/{total:,} worlds", end=end, file=sys.stderr, flush=True)
    elif done >= total or done % max(1, total // 10) < 200:
        print(f"audit: {done:,}/{total:,} worlds", file=sys.stderr, flush=True)
