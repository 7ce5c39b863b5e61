"""A match report as one self-contained HTML page (``rolecall report``), pictures included.

The pictures are drawn by matplotlib, a well-kept plotting library that writes SVG without a
browser or a display: its figures are made with :class:`matplotlib.figure.Figure` (no pyplot,
so no GUI backend is ever chosen) and written as SVG with the text as paths, inlined in the
page. The page loads nothing from anywhere: it opens offline.
"""

from __future__ import annotations

import html
import io
import math
from typing import Any

from matplotlib import rcParams
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from ..world import FIELD_PRESETS
from .logs import format_time

rcParams["svg.fonttype"] = "path"  # text drawn as outlines: no font needed to view it
rcParams["svg.hashsalt"] = "rolecall"  # the same report gives the same page
rcParams["font.size"] = 12

SVG_METADATA: dict[str, str | None] = {"Creator": None, "Date": None, "Format": None, "Type": None}
"""No metadata block in the pictures (a date would make each run's page differ)."""

BAND_COLORS: dict[str, str] = {
    "stop": "#bdbdbd",
    "halt": "#8d8d8d",
    "ball_placement": "#ffcc80",
    "direct_free": "#a5d6a7",
    "indirect_free": "#c5e1a5",
    "prepare_kickoff": "#ce93d8",
    "prepare_penalty": "#ef9a9a",
    "timeout": "#90caf9",
}
"""Band colour per referee command (without ``_us``/``_them``); play (normal and force start)
has none."""


def _kind(command: str) -> str:
    for suffix in ("_us", "_them"):
        if command.endswith(suffix):
            return command[: -len(suffix)]
    return command


def _svg(fig: Figure, *, tight: bool = True) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight" if tight else None, metadata=SVG_METADATA)
    text = buf.getvalue()
    return text[text.index("<svg") :]


TIMELINE_SIZE = (12.5, 2.7)
"""Inches of the pictures over time (drawn at the page's width, about 1:1)."""


def _timeline_axes(fig: Figure) -> Any:
    """The axes of a picture over time, at the same place in each (their time axes align)."""
    ax = fig.add_subplot()
    fig.subplots_adjust(left=0.065, right=0.99, top=0.88, bottom=0.33)
    return ax


def _bands(ax: Any, bands: list[dict[str, Any]]) -> None:
    """The referee commands behind a picture over time, while their restrictions hold (a free
    kick whose ball is in play is play, and has no band)."""
    for b in bands:
        if b.get("in_play"):
            continue
        color = BAND_COLORS.get(_kind(b["command"]))
        if color is not None:
            ax.axvspan(b["start"], b["end"], color=color, alpha=0.45, lw=0)


def _band_legend(ax: Any, bands: list[dict[str, Any]]) -> None:
    present = sorted(
        {_kind(b["command"]) for b in bands if not b.get("in_play")} & BAND_COLORS.keys()
    )
    handles = [Rectangle((0, 0), 1, 1, color=BAND_COLORS[k], alpha=0.6) for k in present]
    if handles:
        ax.legend(
            handles,
            [k.replace("_", " ") for k in present],
            loc="upper center",
            bbox_to_anchor=(0.5, -0.3),
            ncol=min(len(handles), 6),
            fontsize=10,
            frameon=False,
        )


def bottleneck_figure(report: dict[str, Any]) -> str:
    """The bottleneck (longest trip) over time, the referee commands as coloured bands."""
    s = report["series"]
    fig = Figure(figsize=TIMELINE_SIZE)
    ax = _timeline_axes(fig)
    _bands(ax, report["bands"])
    ax.plot(s["t"], s["bottleneck"], color="#1f3b73", lw=0.9)
    ax.set_xlabel("match time (s)")
    ax.set_ylabel(f"longest trip ({report['cost_unit']})")
    ax.set_title("Bottleneck (longest trip) over time", loc="left", fontsize=13)
    ax.set_xlim(0, max(report["duration"], 1e-3))
    ax.set_ylim(bottom=0)
    _band_legend(ax, report["bands"])
    return _svg(fig, tight=False)


def switches_figure(report: dict[str, Any]) -> str:
    """Role switches per minute over time (10 s bins), with and without hysteresis."""
    s = report["series"]
    width = 10.0
    n = max(1, math.ceil(max(report["duration"], 1e-3) / width))
    with_h = [0] * n
    without = [0] * n
    for t, a, b in zip(s["t"], s["switched"], s["switched_no_hysteresis"], strict=True):
        i = min(int(t // width), n - 1)
        with_h[i] += a
        without[i] += b
    edges = [i * width for i in range(n + 1)]
    scale = 60.0 / width
    fig = Figure(figsize=TIMELINE_SIZE)
    ax = _timeline_axes(fig)
    _bands(ax, report["bands"])
    ax.stairs([v * scale for v in without], edges, color="#c62828", lw=1.0, label="without")
    ax.stairs([v * scale for v in with_h], edges, color="#1f3b73", lw=1.6, label="with")
    ax.set_xlabel("match time (s)")
    ax.set_ylabel("switches / min")
    ax.set_title(
        "Role switches per minute, with the playbook's hysteresis and without",
        loc="left",
        fontsize=13,
    )
    lines = ax.legend(loc="upper right", fontsize=10, frameon=True, ncol=2)
    ax.set_xlim(0, max(report["duration"], 1e-3))
    ax.set_ylim(0, max([v * scale for v in without], default=1.0) * 1.25 or 1.0)
    _band_legend(ax, report["bands"])
    ax.add_artist(lines)
    return _svg(fig, tight=False)


def field_figure(report: dict[str, Any]) -> str:
    """Where each role stood (our robots, once a second), on the field we defend left."""
    f = FIELD_PRESETS.get(report["field"], FIELD_PRESETS["division_a"])
    hl, hw = f.length / 2, f.width / 2
    fig = Figure(figsize=(7, 7 * (f.width + 1) / (f.length + 1) + 0.8))
    ax = fig.add_subplot()
    ax.set_facecolor("#2e7d32")
    ax.add_patch(Rectangle((-hl, -hw), f.length, f.width, fill=False, ec="white", lw=1.2))
    ax.plot([0, 0], [-hw, hw], color="white", lw=1.0)
    ax.add_patch(Circle((0, 0), f.center_radius, fill=False, ec="white", lw=1.0))
    for side in (-1, 1):
        x0 = side * hl - (f.defense_depth if side > 0 else 0)
        ax.add_patch(
            Rectangle(
                (x0, -f.defense_width / 2),
                f.defense_depth,
                f.defense_width,
                fill=False,
                ec="white",
                lw=1.0,
            )
        )
    for role, xy in report["roles"].items():
        ax.scatter(xy["x"], xy["y"], s=9, color=xy["color"], label=role, alpha=0.8, lw=0)
    margin = f.boundary + 0.05
    ax.set_xlim(-hl - margin, hl + margin)
    ax.set_ylim(-hw - margin, hw + margin)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(
        "Where each of our roles stood (once a second; we defend the left goal)",
        loc="left",
        fontsize=11,
    )
    if report["roles"]:
        ax.legend(
            loc="upper center",
            bbox_to_anchor=(0.5, -0.02),
            ncol=min(len(report["roles"]), 5),
            fontsize=8,
            markerscale=3,
            frameon=False,
        )
    return _svg(fig)


def situations_figure(report: dict[str, Any]) -> str:
    """Seconds per situation, longest first."""
    items = list(report["situations"].items())[:12]
    fig = Figure(figsize=(6, 0.35 * len(items) + 0.9))
    ax = fig.add_subplot()
    names = [k for k, _ in items][::-1]
    ax.barh(names, [v for _, v in items][::-1], color="#1f3b73")
    ax.set_xlabel("seconds")
    ax.set_title("Time per situation", loc="left", fontsize=11)
    return _svg(fig)


METRICS: tuple[tuple[str, str], ...] = (
    ("bottleneck_mean", "bottleneck mean"),
    ("bottleneck_p95", "bottleneck p95"),
    ("bottleneck_max", "bottleneck max"),
    ("total_mean", "total mean"),
    ("formation_time_mean", "formation time mean (s)"),
    ("switches_per_minute", "switches / min"),
    ("switches_per_minute_no_hysteresis", "switches / min, no hysteresis"),
    ("differs_from_minimax", "differs from minimax"),
)


def comparison_figure(comparison: dict[str, Any], unit: str) -> str:
    """Bottleneck mean and p95 per assignment method, and switches per minute."""
    methods = comparison["methods"]
    summary = comparison["summary"]
    fig = Figure(figsize=(10, 3.2))
    a, b = fig.subplots(1, 2)
    xs = range(len(methods))
    mean = [summary[m]["bottleneck_mean"] for m in methods]
    p95 = [summary[m]["bottleneck_p95"] for m in methods]
    a.bar([x - 0.2 for x in xs], mean, width=0.4, color="#1f3b73", label="mean")
    a.bar([x + 0.2 for x in xs], p95, width=0.4, color="#7986cb", label="p95")
    a.set_xticks(list(xs), methods, rotation=25, ha="right", fontsize=8)
    a.set_ylabel(f"longest trip ({unit})")
    a.set_title("Bottleneck per method", loc="left", fontsize=11)
    a.legend(fontsize=8, frameon=False)
    sw = [summary[m]["switches_per_minute"] for m in methods]
    raw = [summary[m]["switches_per_minute_no_hysteresis"] for m in methods]
    b.bar([x - 0.2 for x in xs], sw, width=0.4, color="#1f3b73", label="with hysteresis")
    b.bar([x + 0.2 for x in xs], raw, width=0.4, color="#c62828", label="without")
    b.set_xticks(list(xs), methods, rotation=25, ha="right", fontsize=8)
    b.set_ylabel("switches / min")
    b.set_title("Role switches per method", loc="left", fontsize=11)
    b.legend(fontsize=8, frameon=False)
    return _svg(fig)


CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:24px auto;max-width:1100px;
color:#1b1b1b;padding:0 16px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:17px;margin:28px 0 8px;border-bottom:1px solid #ddd}
.sub{color:#555;margin:0 0 16px}
.cards{display:flex;flex-wrap:wrap;gap:10px;margin:12px 0}
.card{border:1px solid #ddd;border-radius:6px;padding:8px 12px;flex:1 1 110px}
.card b{display:block;font-size:20px}.card span{color:#555;font-size:12px}
table{border-collapse:collapse;font-size:13px;margin:6px 0}
td,th{border-bottom:1px solid #eee;padding:3px 10px;text-align:left;vertical-align:top}
th{background:#f5f5f5}td.n{text-align:right;font-variant-numeric:tabular-nums}
code{font-size:12px;background:#f5f5f5;padding:1px 4px;border-radius:3px;word-break:break-all}
figure{margin:8px 0}figure svg{width:100%;height:auto}
.row figure{flex:1 1 420px}#fig-field{max-width:820px}
.row{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start}
"""


def _e(text: Any) -> str:
    return html.escape(str(text))


def _table(head: list[str], rows: list[list[Any]], numeric: set[int] | None = None) -> str:
    numeric = numeric or set()
    out = ["<table><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>"]
    for row in rows:
        cells = []
        for i, c in enumerate(row):
            cls = ' class="n"' if i in numeric else ""
            cells.append(f"<td{cls}>{c}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 10 else f"{v:.1f}"
    return _e(v)


def render(report: dict[str, Any]) -> str:
    """The page for one match."""
    r = report
    unit = r["cost_unit"]
    sw = r["switches"]
    teams = r.get("teams") or {}
    us_name = teams.get(r["us"], r["us"])
    title = f"{r['log']}: {us_name} ({r['us']}) is us"
    cards = [
        (format_time(r["duration"]), "match length"),
        (f"{sw['per_minute']:.1f}", "role switches / min"),
        (f"{sw['per_minute_no_hysteresis']:.1f}", "… without hysteresis"),
        (f"{r['bottleneck']['mean']:.2f} {unit}", "mean bottleneck"),
        (f"{r['bottleneck']['max']:.2f} {unit}", "largest bottleneck"),
        (str(len(r["moments"])), "moments worth a look"),
    ]
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(title)}</title><style>{CSS}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
        f'<p class="sub">{_e(r["field"])}, positions from {_e(r["source"])}'
        + (f" ({_e(r['tracker'])})" if r.get("tracker") else "")
        + f", analysed at {r['rate']:g} frames per second ({r['frames']} frames)</p>",
        '<div class="cards">'
        + "".join(f'<div class="card"><b>{_e(v)}</b><span>{_e(k)}</span></div>' for v, k in cards)
        + "</div>",
        "<h2>Bottleneck and role switches over time</h2>",
        f'<figure id="fig-bottleneck">{bottleneck_figure(r)}</figure>',
        f'<figure id="fig-switches">{switches_figure(r)}</figure>',
        "<p>Hysteresis prevented "
        f"{max(sw['without_hysteresis'] - sw['with_hysteresis'], 0)} of "
        f"{sw['without_hysteresis']} role switches the optimum alone would have made.</p>",
        "<h2>Moments worth a look</h2>",
    ]
    if r["moments"]:
        rows = [
            [
                _e(format_time(m["t"]) + ("" if m["to"] is None else "–" + format_time(m["to"]))),
                _e(m["kind"]),
                _e(m["what"]),
                f"<code>{_e(m['cut'])}</code>" if m["cut"] else "",
            ]
            for m in r["moments"]
        ]
        parts.append(_table(["time", "what", "detail", "make it a test"], rows))
    else:
        parts.append("<p>None.</p>")
    parts.append("<h2>Where the time went</h2>")
    parts.append('<div class="row">')
    parts.append(f'<figure id="fig-situations">{situations_figure(r)}</figure>')
    parts.append(
        "<div>"
        + _table(
            ["referee command", "seconds"],
            [[_e(k), f"{v:.1f}"] for k, v in r["commands"].items()],
            {1},
        )
        + _table(
            ["situation", "seconds"],
            [[_e(k), f"{v:.1f}"] for k, v in r["situations"].items()],
            {1},
        )
        + "</div>"
    )
    parts.append("</div>")
    parts.append("<h2>Where each role stood</h2>")
    parts.append(f'<figure id="fig-field">{field_figure(r)}</figure>')
    parts.append("<h2>Assignment methods compared</h2>")
    comp = r.get("comparison")
    if comp:
        methods = comp["methods"]
        rows = [
            [_e(label)] + [_fmt(comp["summary"][m].get(key, "")) for m in methods]
            for key, label in METRICS
        ]
        parts.append(_table(["metric", *methods], rows, set(range(1, len(methods) + 1))))
        parts.append(f'<figure id="fig-compare">{comparison_figure(comp, unit)}</figure>')
    else:
        parts.append("<p>Not computed for this report.</p>")
    changes = r["ball_in_play_changes"]
    lifted = [
        c for c in changes if c["in_play"] and c["reason"] not in ("normal start", "force start")
    ]
    if lifted:
        parts.append("<h2>Set pieces: when the ball came into play</h2>")
        parts.append(
            _table(
                ["time", "command", "why"],
                [[_e(format_time(c["t"])), _e(c["command"]), _e(c["reason"])] for c in lifted],
            )
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def render_index(entries: list[dict[str, Any]]) -> str:
    """The index page of a folder of matches: one row per match, linking its page."""
    rows = []
    for e in entries:
        if "error" in e:
            rows.append([_e(e["log"]), "", "", "", "", _e("error: " + e["error"])])
            continue
        r = e["summary"]
        rows.append(
            [
                f'<a href="{_e(e["page"])}">{_e(e["log"])}</a>',
                _e(format_time(r["duration"])),
                f"{r['switches']['per_minute']:.1f}",
                f"{r['switches']['per_minute_no_hysteresis']:.1f}",
                f"{r['bottleneck']['max']:.2f} {_e(r['cost_unit'])}",
                str(len(r["moments"])),
            ]
        )
    table = _table(
        [
            "match",
            "length",
            "switches / min",
            "without hysteresis",
            "largest bottleneck",
            "moments",
        ],
        rows,
        {1, 2, 3, 4, 5},
    )
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>Matches</title><style>{CSS}</style></head><body>"
        f'<h1>Matches</h1><p class="sub">{len(entries)} logs</p>{table}</body></html>\n'
    )


__all__ = ["render", "render_index"]
