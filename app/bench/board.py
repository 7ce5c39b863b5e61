"""Board benchmark: what drawing a frame costs the server, with and without the rulebook's layers.

``rolecall bench`` (after the full-frame tables) or ``python -m rolecall.app.bench.board``.
Per frame, inside ``server.atomic()`` as the app does it (a viser server with no page
connected: the cost is building and queueing the updates): the scene (robots, discs, role lines,
labels, markers) and the rulebook's layers (zones, moved points, violations,
:mod:`.rulebook_layer`), on the same frames, one after the other. Both teams' analyzers are
drawn, 11 a side in Division A, the default playbook.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import random
import statistics
import time
from dataclasses import replace

import viser

from ...rules import Planner, Playbook, Vec, World, load_playbook
from ...rules.sslrules.inplay import PlayState
from ..board.history import Frame
from ..board.session import TEAMS, TeamName
from ..scene.field import FieldScene
from ..scene.rulebook_layer import RulebookLayer, clear_zone_cache, zone_geometry
from .frame import jitter, random_world
from .table import Table, print_tables, render

CASES: tuple[tuple[str, str, bool], ...] = (
    ("stop, all moving", "stop", True),
    ("stop, ball still", "stop", False),
    ("direct_free_them, all moving", "direct_free_them", True),
    ("prepare_penalty_them, moving", "prepare_penalty_them", True),
    ("normal_start, all moving", "normal_start", True),
)
"""(label, referee command, whether the ball moves from frame to frame)."""


def frames_for(
    playbook: Playbook, referee: str, *, moving_ball: bool, n: int, seed: int = 7
) -> list[Frame]:
    """``n`` analysed frames of a jittering 11-a-side world (the ball still unless asked)."""
    rng = random.Random(seed)
    worlds: list[World] = [random_world(rng, referee)]
    for _ in range(n - 1):
        w = jitter(worlds[-1], rng, 0.02)
        worlds.append(w if moving_ball else replace(w, ball=worlds[0].ball))
    planners: dict[TeamName, Planner] = {t: Planner(playbook, team=t) for t in TEAMS}
    play = PlayState.of(referee)
    return [
        Frame(
            index=k,
            time=0.0,
            world=w,
            results={team: p.step(w, play=play) for team, p in planners.items()},
            errors=(),
            analysis_ms=0.0,
        )
        for k, w in enumerate(worlds)
    ]


MOTION: tuple[tuple[str, str], ...] = (
    ("still board", "still"),
    ("one dragged robot", "drag"),
    ("all robots moving", "all"),
)
"""(label, what moves from frame to frame) of the table of what a frame costs by what changed."""


def motion_frames(playbook: Playbook, motion: str, *, n: int, seed: int = 11) -> list[Frame]:
    """``n`` analysed frames under ``normal_start`` in which nothing, one robot or every robot
    (and the ball) moves; every frame is analysed anew, as the board does."""
    rng = random.Random(seed)
    first = random_world(rng, "normal_start")
    worlds: list[World] = [first]
    for _ in range(n - 1):
        w = worlds[-1]
        if motion == "all":
            w = jitter(w, rng, 0.02)
        elif motion == "drag":
            r = w.us.all_robots[3]
            moved = w.field.clamp(Vec(r.pos.x + 0.015, r.pos.y + rng.uniform(-0.01, 0.01)))
            robots = tuple(replace(x, pos=moved) if x is r else x for x in w.us.all_robots)
            w = replace(w, us=replace(w.us, all_robots=robots))
        else:
            w = replace(w)  # a new, equal world: what a still board re-analyses
        worlds.append(w)
    planners: dict[TeamName, Planner] = {t: Planner(playbook, team=t) for t in TEAMS}
    play = PlayState.of("normal_start")
    return [
        Frame(
            index=k,
            time=k / 60.0,
            world=w,
            results={team: p.step(w, play=play) for team, p in planners.items()},
            errors=(),
            analysis_ms=0.0,
        )
        for k, w in enumerate(worlds)
    ]


MotionRow = tuple[str, float, float, float, float]
"""(case, scene µs, full redraw µs, of the scene the drawing's µs, property assignments)."""


def measure_motion(playbook: Playbook, *, frames: int = 200) -> list[MotionRow]:
    """Rows ``(case, scene µs per frame, full redraw µs per frame, draw µs, assignments per
    frame)`` (medians; assignments a mean): the scene as the board runs it, and the same frames
    with the scene made to send every layer anew each frame (:meth:`FieldScene.forget_sent`),
    in the same process, alternating frame by frame. Draw = the scene's :func:`draw` alone
    (building the frame's geometry; 0 when no frame drew), the rest of the scene column is
    sending it; assignments = viser property assignments of the scene per frame."""
    with contextlib.redirect_stdout(io.StringIO()):  # one server each: their node names clash
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        other = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    colors = {name: role.color for name, role in playbook.roles.items()}
    rows = []
    try:
        for label, motion in MOTION:
            fs = motion_frames(playbook, motion, n=frames)
            inc = FieldScene(server, fs[0].world, on_drag=_no_drag)
            full = FieldScene(other, fs[0].world, on_drag=_no_drag)
            t_inc, t_full, t_draw = [], [], []
            skipped, sends = inc.skipped, inc.sends
            for f in fs:
                t0 = time.perf_counter()
                with server.atomic():
                    inc.update(f, view=TEAMS, role_colors=colors)
                t1 = time.perf_counter()
                if inc.skipped == skipped:
                    t_draw.append(inc.draw_seconds)
                skipped = inc.skipped
                full.forget_sent()
                with other.atomic():
                    full.update(f, view=TEAMS, role_colors=colors)
                t2 = time.perf_counter()
                t_inc.append(t1 - t0)
                t_full.append(t2 - t1)
            rows.append(
                (
                    label,
                    statistics.median(t_inc[1:]) * 1e6,
                    statistics.median(t_full[1:]) * 1e6,
                    statistics.median(t_draw[1:]) * 1e6 if len(t_draw) > 1 else 0.0,
                    (inc.sends - sends) / len(fs),
                )
            )
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
            other.stop()
    return rows


def motion_table(rows: list[MotionRow]) -> Table:
    """:func:`measure_motion`'s rows as a :class:`~.table.Table` (what the text and JSON print)."""
    out = Table(
        "Scene per frame by what changed, both analyzers, Division A, 11 a side (goal: all "
        "moving ≤ 2 ms, still ≤ 0.3 ms)",
        {"case": "", "scene": "ms", "full redraw": "ms", "scene/full": "x"},
        notes=[
            "scene = FieldScene.update as the board runs it (a frame that draws as the last one "
            "sends nothing; a layer is sent only when it changed); full redraw = the same frames "
            "with every layer sent anew, in the same process, alternating frame by frame.",
            "Of the scene: draw() (building the geometry) "
            + ", ".join(f"{r[0]} {r[3] / 1e3:.3f} ms" for r in rows)
            + "; the rest is sending it: "
            + ", ".join(f"{r[0]} {r[4]:.1f}" for r in rows)
            + " property assignments per frame, each a message viser queues.",
        ],
    )
    for label, inc, full, *_ in rows:
        out.add(
            {"case": label, "scene": inc / 1e3, "full redraw": full / 1e3, "scene/full": inc / full}
        )
    return out


def format_motion(rows: list[MotionRow] | Table) -> str:
    """The scene-by-motion table as text."""
    data = rows if isinstance(rows, Table) else motion_table(rows)
    return render(data, {"scene": ".3f", "full redraw": ".3f", "scene/full": ".2f"})


def measure(
    playbook: Playbook, *, frames: int = 200
) -> list[tuple[str, float, float, float, float]]:
    """Rows ``(case, scene µs, rulebook µs, zone geometry µs when new, zones sent per frame)``
    (medians over the frames)."""
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: not part of the table
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    colors = {name: role.color for name, role in playbook.roles.items()}
    view: tuple[TeamName, ...] = TEAMS
    rows = []
    try:
        for label, referee, moving in CASES:
            fs = frames_for(playbook, referee, moving_ball=moving, n=frames)
            scene = FieldScene(server, fs[0].world, on_drag=_no_drag)
            layer = RulebookLayer(server.scene)
            t_scene, t_rule, t_geom = [], [], []
            sends0 = layer.zone_sends
            for f in fs:
                t0 = time.perf_counter()
                with server.atomic():
                    scene.update(f, view=view, role_colors=colors)
                t1 = time.perf_counter()
                with server.atomic():
                    layer.update(f, view=view, role_colors=colors)
                t2 = time.perf_counter()
                t_scene.append(t1 - t0)
                t_rule.append(t2 - t1)
            sends = (layer.zone_sends - sends0) / len(fs)
            for f in fs[:20]:  # a cache miss: the zones' outlines and fills built anew
                clear_zone_cache()
                us, them = f.results["us"].zones, f.results["them"].zones
                t0 = time.perf_counter()
                zone_geometry(f.world.field, tuple(us), tuple(them))
                t_geom.append(time.perf_counter() - t0)
            rows.append(
                (
                    label,
                    statistics.median(t_scene) * 1e6,
                    statistics.median(t_rule) * 1e6,
                    statistics.median(t_geom) * 1e6,
                    sends,
                )
            )
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    return rows


async def _no_drag(entity: object, event: object) -> None:
    return None


def table(rows: list[tuple[str, float, float, float, float]]) -> Table:
    """The measured rows as a :class:`~.table.Table` (what both the text and the JSON print)."""
    out = Table(
        "Board drawing per frame on the server, both analyzers, Division A, 11 a side",
        {
            "case": "",
            "scene": "µs",
            "rulebook": "µs",
            "rulebook/scene": "x",
            "new zones": "µs",
            "zones sent": "per frame",
        },
        notes=[
            "scene = FieldScene.update (robots, discs, role lines, labels, markers); rulebook = "
            "RulebookLayer.update (zones, moved points, violations), same frames, one after the "
            "other; new zones = building a frame's zone outlines and fills from nothing (every "
            "cache missed: the first frame of a command); zones sent = times per frame the zones "
            "went to the page (0: the frame's zones were the frame before's)."
        ],
    )
    for label, scene, rule, geom, sends in rows:
        out.add(
            {
                "case": label,
                "scene": scene,
                "rulebook": rule,
                "rulebook/scene": rule / scene,
                "new zones": geom,
                "zones sent": sends,
            }
        )
    return out


def format_table(rows: list[tuple[str, float, float, float, float]] | Table) -> str:
    """The board table as text."""
    data = rows if isinstance(rows, Table) else table(rows)
    return render(data, {"rulebook/scene": ".2f", "zones sent": ".2f"})


def tables(argv: list[str] | None = None) -> dict[str, Table]:
    """The board's tables (the scene by what moved; scene and rulebook layers), keyed as
    ``rolecall bench --json`` prints them."""
    args = _parser().parse_args(argv)
    playbook = load_playbook(args.rules)
    return {
        "board_motion": motion_table(measure_motion(playbook, frames=args.frames)),
        "board": table(measure(playbook, frames=args.frames)),
    }


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rolecall.app.bench.board", description=__doc__)
    parser.add_argument("--frames", type=int, default=200, help="frames per case (default 200)")
    parser.add_argument("--rules", help="rules file (default: the shipped playbook)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command line: print the table (as text, or with ``--json`` as JSON)."""
    args = _parser().parse_args(argv)
    formats = {"board_motion": format_motion, "board": format_table}
    return print_tables(tables(argv), formats, as_json=args.json)


if __name__ == "__main__":
    raise SystemExit(main())
