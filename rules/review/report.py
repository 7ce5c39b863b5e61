"""A match summarised for a coach (``rolecall report``): the numbers, as plain data.

:func:`match_report` runs the playbook over a log (as ``rolecall analyze --log`` does, with the
match's own ball-in-play tracking) and returns a JSON-ready dict: time per situation and per
referee command, role switches per minute with the playbook's hysteresis and without it, the
bottleneck over time, the moments worth a look (each with the ``rolecall cut`` command that
makes it a test), where each role stood, and the assignment methods side by side
(:func:`.compare.compare_frames` on the same frames, as the analysis goes).

A role switch is counted as :mod:`.compare` counts it: a robot leaving a task that is still
there for another; with the playbook's hysteresis (the roles played) and without it (each
frame's optimum). :mod:`.report_html` draws it; ``--json`` prints it.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ..playbook import Playbook
from ..sources.match import MatchLog
from .ball_in_play import LogPlay
from .compare import ComparedFrame, compare_frames
from .cut import cut_name
from .logs import analyze_log, format_time, our_referee

REPORT_RATE = 10.0
"""Frames per second of match time a report analyses."""
SWITCH_WINDOW = 10.0
"""Seconds of the window in which the most role switches are counted."""
MAP_EVERY = 1.0
"""Seconds between the robot positions kept for the field map."""
MAX_EPISODES = 100
"""Moments of one kind listed at most (violations, blocked targets); the rest are counted."""

Progress = Callable[[int, int], None]


def match_report(
    log: MatchLog,
    playbook: Playbook,
    *,
    us: str = "yellow",
    rate: float = REPORT_RATE,
    rules: str | None = None,
    tracker: str | None = None,
    progress: Progress | None = None,
    compare: bool = True,
) -> dict[str, Any]:
    """The report of one match (see the module's text).

    Args:
        log: The match.
        playbook: The rules.
        us: Our colour or team name.
        rate: Frames per second analysed.
        rules: The rules file as the user named it (for the ``rolecall cut`` commands).
        tracker: The tracker source chosen (for the commands), or None.
        progress: Called with (seconds of match done, seconds in all).
        compare: Also solve every frame by every assignment method (:mod:`.compare`).
    """
    color = log.resolve_us(us)
    duration = log.duration
    play = LogPlay.track(log, us=color)
    situations: dict[str, float] = {}
    commands: dict[str, float] = {}
    dt = 1.0 / rate
    t_series: list[float] = []
    bottleneck: list[float] = []
    switched: list[int] = []
    switched_raw: list[int] = []
    in_play: list[bool] = []
    bands: list[dict[str, Any]] = []
    violations: list[dict[str, Any]] = []
    blocked: list[dict[str, Any]] = []
    counts = {"violations": 0, "blocked": 0}
    positions: dict[str, dict[str, list[float]]] = {}
    prev_assign: dict[int, str] | None = None
    prev_optimal: dict[int, str] | None = None
    next_map = 0.0
    unit = playbook.cost_unit
    open_episode: dict[str, dict[str, Any] | None] = {"violations": None, "blocked": None}
    last_report = -math.inf

    def frames() -> Iterator[ComparedFrame]:
        nonlocal prev_assign, prev_optimal, next_map, last_report
        for frame, result in analyze_log(log, playbook, us=color, rate=rate, play=play):
            t = frame.t
            referee = our_referee(frame, result)
            name = result.situation or "(none)"
            situations[name] = situations.get(name, 0.0) + dt
            commands[referee] = commands.get(referee, 0.0) + dt
            live = result.play is not None and result.play.in_play
            if not bands or (bands[-1]["command"], bands[-1]["in_play"]) != (referee, live):
                bands.append(
                    {
                        "start": round(t, 3),
                        "end": round(t + dt, 3),
                        "command": referee,
                        "in_play": live,
                    }
                )
            else:
                bands[-1]["end"] = round(t + dt, 3)
            t_series.append(round(t, 3))
            bottleneck.append(round(result.bottleneck, 4))
            keys = {tk.key for tk in result.tasks}
            assign = dict(result.assignment)
            optimal = dict(result.optimal_assignment or result.assignment)
            switched.append(_left(prev_assign, assign, keys))
            switched_raw.append(_left(prev_optimal, optimal, keys))
            prev_assign, prev_optimal = assign, optimal
            in_play.append(live)
            for kind, found in (("violations", result.violations), ("blocked", result.unresolved)):
                _episode(kind, found, t, dt, counts, open_episode, violations, blocked)
            if t + 1e-9 >= next_map:
                next_map = t + MAP_EVERY
                for robot in frame.world.us.robots:
                    role = result.roles.get(robot.id)
                    if role is None:
                        continue
                    xy = positions.setdefault(role, {"x": [], "y": []})
                    xy["x"].append(round(robot.pos.x, 3))
                    xy["y"].append(round(robot.pos.y, 3))
            if progress is not None and t - last_report >= 1.0:
                last_report = t
                progress(int(t), int(duration))
            yield ComparedFrame(
                t, source, result, frame.world, tuple(k.point for k in result.tasks)
            )

    source = str(log.path)
    comparison: dict[str, Any] | None = None
    if compare:  # every method solves each frame as the report goes (one analysis)
        data = compare_frames(frames(), playbook, total=int(duration * rate) + 1)
        comparison = {"methods": data["methods"], "summary": data["summary"]}
    else:
        for _ in frames():
            pass
    minutes = max(len(t_series) * dt / 60.0, 1e-9)
    cmd = _cut_command(log.path, color, rules, tracker)
    moments = _moments(t_series, bottleneck, switched, violations, blocked, unit, cmd, log.path)
    report: dict[str, Any] = {
        "log": log.path.name,
        "path": str(log.path),
        "us": color,
        "teams": log.team_names(),
        "field": log.field.name,
        "source": log.source,
        "tracker": None if log.tracker is None else (log.tracker.name or log.tracker.uuid),
        "duration": round(duration, 3),
        "rate": rate,
        "frames": len(t_series),
        "cost_unit": unit,
        "situations": _rounded(situations),
        "commands": _rounded(commands),
        "switches": {
            "with_hysteresis": sum(switched),
            "without_hysteresis": sum(switched_raw),
            "per_minute": round(sum(switched) / minutes, 3),
            "per_minute_no_hysteresis": round(sum(switched_raw) / minutes, 3),
        },
        "bottleneck": {
            "mean": round(sum(bottleneck) / len(bottleneck), 4) if bottleneck else 0.0,
            "max": max(bottleneck, default=0.0),
        },
        "series": {
            "t": t_series,
            "bottleneck": bottleneck,
            "switched": switched,
            "switched_no_hysteresis": switched_raw,
            "ball_in_play": in_play,
        },
        "bands": bands,
        "moments": moments,
        "violation_frames": counts["violations"],
        "blocked_frames": counts["blocked"],
        "roles": {
            role: {
                "color": playbook.roles[role].color if role in playbook.roles else "#888888",
                **xy,
            }
            for role, xy in sorted(positions.items())
        },
        "ball_in_play_changes": [
            {"t": round(t, 3), "in_play": s.in_play, "command": s.command, "reason": s.reason}
            for t, s in play.changes()
        ],
        "comparison": comparison,
    }
    if progress is not None:
        progress(int(duration), int(duration))
    return report


def _left(before: dict[int, str] | None, now: dict[int, str], keys: set[str]) -> int:
    """Robots that left a task still there for another (a role switch), as
    :mod:`.compare` counts them: a task that vanished moves every robot alike."""
    if before is None:
        return 0
    return sum(
        1 for r, k in now.items() if (b := before.get(r)) is not None and b != k and b in keys
    )


def _episode(
    kind: str,
    found: list[Any],
    t: float,
    dt: float,
    counts: dict[str, int],
    open_episode: dict[str, dict[str, Any] | None],
    violations: list[dict[str, Any]],
    blocked: list[dict[str, Any]],
) -> None:
    """Frames with violations (or blocked targets) joined into episodes: one moment each."""
    episode = open_episode[kind]
    if found:
        counts[kind] += 1
        what = sorted({v.message for v in found})
        if episode is None or episode["end"] < t - dt * 1.5:
            episode = {"t": round(t, 3), "end": round(t, 3), "what": what}
            (violations if kind == "violations" else blocked).append(episode)
            open_episode[kind] = episode
        else:
            episode["end"] = round(t, 3)
            episode["what"] = sorted(set(episode["what"]) | set(what))[:6]
    elif episode is not None and episode["end"] < t - dt * 1.5:
        open_episode[kind] = None


def _rounded(d: dict[str, float]) -> dict[str, float]:
    return {k: round(v, 2) for k, v in sorted(d.items(), key=lambda kv: -kv[1])}


def _cut_command(path: Path, color: str, rules: str | None, tracker: str | None) -> list[str]:
    cmd = ["rolecall", "cut", "--log", str(path), "--us", color]
    if rules:
        cmd += ["--rules", rules]
    if tracker:
        cmd += ["--tracker", tracker]
    return cmd


def _command(base: list[str], path: Path, at: float, to: float | None) -> str:
    cmd = [*base, "--at", format_time(at)]
    if to is not None:
        cmd += ["--to", format_time(to)]
    cmd += ["-o", cut_name(path, at, to)]
    return shlex.join(cmd)


def _moments(
    t: list[float],
    bottleneck: list[float],
    switched: list[int],
    violations: list[dict[str, Any]],
    blocked: list[dict[str, Any]],
    unit: str,
    cmd: list[str],
    path: Path,
) -> list[dict[str, Any]]:
    """The moments worth a look, in time order, each with its ``rolecall cut`` command."""
    out: list[dict[str, Any]] = []
    if t:
        i = max(range(len(t)), key=bottleneck.__getitem__)
        out.append(
            {
                "kind": "largest bottleneck",
                "t": t[i],
                "to": None,
                "what": f"longest trip {bottleneck[i]:.2f} {unit}",
                "cut": _command(cmd, path, t[i], None),
            }
        )
        best, best_start, j, window = 0, 0, 0, 0
        for k in range(len(t)):
            window += switched[k]
            while t[k] - t[j] >= SWITCH_WINDOW:
                window -= switched[j]
                j += 1
            if window > best:
                best, best_start = window, j
        if best:
            a = t[best_start]
            b = min(a + SWITCH_WINDOW, t[-1])
            out.append(
                {
                    "kind": "most switches",
                    "t": a,
                    "to": b,
                    "what": f"{best} role switches in {SWITCH_WINDOW:g} s",
                    "cut": _command(cmd, path, a, b),
                }
            )
    for kind, episodes in (("rule violation", violations), ("blocked target", blocked)):
        for e in episodes[:MAX_EPISODES]:
            length = e["end"] - e["t"]
            more = f" for {length:.1f} s" if length > 0 else ""
            out.append(
                {
                    "kind": kind,
                    "t": e["t"],
                    "to": None,
                    "what": "; ".join(e["what"][:3]) + more,
                    "cut": _command(cmd, path, e["t"], None),
                }
            )
        if len(episodes) > MAX_EPISODES:
            out.append(
                {
                    "kind": kind,
                    "t": episodes[MAX_EPISODES]["t"],
                    "to": None,
                    "what": f"... and {len(episodes) - MAX_EPISODES} more",
                    "cut": "",
                }
            )
    out.sort(key=lambda m: (m["t"], m["kind"]))
    return out


__all__ = ["MAP_EVERY", "REPORT_RATE", "SWITCH_WINDOW", "match_report"]
