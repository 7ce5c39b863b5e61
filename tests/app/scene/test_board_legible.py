"""Legible at a glance, without a browser: label contrast from the colours the board draws,
robot digits to size, whose label is whose, short dashes, the timeline in seconds, playback
that stops, set pieces set up on the board, and a scene that sends only what changed."""

from __future__ import annotations

import colorsys
import contextlib
import io
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import rolecall.rules as rules
import viser
from rolecall.app.board.history import FrameRecord
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.board.timeline import TIME_LABEL, score_series
from rolecall.app.board.world_edits import moved, position_of, set_piece_spot, with_referee
from rolecall.app.panel.readout import role_legend
from rolecall.app.scene.camera import CAMERA_FOV, top_down_camera
from rolecall.app.scene.field import (
    DASH,
    DASH_GAP,
    PANEL_WIDTH,
    PLATE_RGB,
    FieldScene,
    contrast,
    dashed_array,
    draw,
    hex_to_rgb,
)
from rolecall.rules import FIELD_PRESETS, Vec, dump_scenario, parse_scenario

SCENARIOS = Path(__file__).resolve().parents[3] / "static" / "scenarios"


def hue(rgb: tuple[int, int, int]) -> float:
    return colorsys.rgb_to_hsv(*(v / 255 for v in rgb))[0]


def every_colour() -> list[str]:
    """A spread of colours a playbook may declare: hues × lightness, greys, extremes."""
    out = ["#000000", "#ffffff", "#ffff00", "#00ffff", "#777777", "#bcbd22", "#17becf"]
    for h, s, v in itertools.product(np.linspace(0, 1, 13)[:-1], (0.3, 1.0), (0.35, 0.7, 1.0)):
        r, g, b = colorsys.hsv_to_rgb(h, s, v)
        out.append(f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}")
    return out


@pytest.fixture(scope="module")
def playbook() -> rules.Playbook:
    return rules.load_playbook(None)


@pytest.fixture(scope="module")
def fig3(playbook: rules.Playbook) -> Session:
    scen = rules.load_scenario(SCENARIOS / "fig3_free_kick.yaml")
    return Session(scen.world, playbook=playbook, scenario=scen)


def test_every_role_colour_is_drawn_at_4_5_to_1_on_its_plate_with_its_hue(
    fig3: Session, playbook: rules.Playbook
) -> None:
    frame = fig3.step()
    roles = sorted({r for res in frame.results.values() for r in res.roles.values()})
    palette = every_colour()
    for k in range(0, len(palette), len(roles)):
        colours = dict(zip(roles, itertools.cycle(palette[k : k + len(roles)]), strict=False))
        d = draw(frame, view=("us", "them"), role_colors=colours)
        assert len(d.label_colors) == 12
        for e, (ink, plate) in d.label_colors.items():
            assert plate == PLATE_RGB[e.team]
            asked = hex_to_rgb(colours[d.labels[e].replace(" ", "_")])
            assert contrast(ink, plate) >= 4.5, (asked, ink, plate)
            if max(asked) - min(asked) > 40:  # a colour, not a grey: its hue is kept
                assert hue(ink) == pytest.approx(hue(asked), abs=0.02) or abs(
                    hue(ink) - hue(asked)
                ) == pytest.approx(1.0, abs=0.02)
        # What is drawn is those colours: every text segment in its label's ink.
        inks = {tuple(int(v) for v in c) for c in d.text_colors}
        assert inks == {ink for ink, _ in d.label_colors.values()}
    # A colour that reads already is left as it is.
    navy = {role: "#123a7a" for role in roles}
    d = draw(frame, view=("us",), role_colors=navy)
    assert {ink for ink, _ in d.label_colors.values()} == {hex_to_rgb("#123a7a")}


def test_their_plates_differ_from_ours_at_a_glance(fig3: Session, playbook: rules.Playbook) -> None:
    colours = {n: r.color for n, r in playbook.roles.items()}
    d = draw(fig3.step(), view=("us", "them"), role_colors=colours)
    assert contrast(PLATE_RGB["us"], PLATE_RGB["them"]) > 10  # white against dark
    theirs = [b for (b, rgb) in d.plates if rgb == PLATE_RGB["them"]]
    assert len(theirs) == 6 and len(d.plate_edges) == 6  # and each of theirs has its edge
    assert len(d.plate_fills) == len(d.plates) == 12
    legend = role_legend(playbook.roles)
    assert "white plates" in legend and "dark plates" in legend and "dashed" in legend


def test_robot_digits_are_12_px_at_1280x800_in_division_a() -> None:
    f = FIELD_PRESETS["division_a"]
    width, height = 1280 - PANEL_WIDTH, 800
    pos, _ = top_down_camera(f, aspect=width / height)
    metres_tall = 2 * pos[2] * math.tan(CAMERA_FOV / 2)
    px_per_m = height / metres_tall
    session = Session(default_world("division_a"), playbook=rules.load_playbook(None))
    d = draw(session.step(), view=("us",), role_colors={})
    ys = d.ids[:, :, 1]
    robots = [r for t in (session.world.us, session.world.them) for r in t.all_robots]
    r0 = robots[0]
    near = np.all(np.abs(d.ids[:, :, 0] - r0.pos.x) < 0.2, axis=1) & np.all(
        np.abs(ys - r0.pos.y) < 0.2, axis=1
    )
    tall = (ys[near].max() - ys[near].min()) * px_per_m
    assert tall >= 12.0, f"robot {r0.id}'s number is {tall:.1f} px tall"


def test_a_short_trip_of_theirs_is_still_drawn() -> None:
    for length in (0.03, 0.1, DASH, DASH + DASH_GAP - 0.01, 0.5, 2.0):
        a = np.array([[1.0, 1.0]])
        dashes, _ = dashed_array(a, a + np.array([[length, 0.0]]))
        covered = float(np.sum(dashes[:, 1, 0] - dashes[:, 0, 0]))
        assert covered >= min(length, DASH) - 1e-9, length
        assert dashes[:, :, 0].max() <= 1.0 + length + 1e-9


def record(t: float, k: int, frame: rules.FrameResult, world: rules.World) -> FrameRecord:
    from rolecall.app.board.history import team_record

    return FrameRecord(k, t, world, {"us": team_record(frame, "idle")}, None)


def test_the_timeline_reads_seconds_and_shows_the_latest_loop_alone(fig3: Session) -> None:
    result = fig3.step().results["us"]
    world = fig3.world
    times = [0.0, 0.5, 1.0, 1.5, 0.0, 0.5, 1.0]  # a sequence that looped
    frames = [record(t, k, result, world) for k, t in enumerate(times)]
    sc = score_series(frames, "us", 0.1)
    assert sc.x_label == TIME_LABEL
    assert list(sc.x) == [0.0, 0.5, 1.0]  # the latest loop, in the Time slider's seconds


def test_playback_stops_at_the_end_unless_it_loops() -> None:
    scen = rules.load_scenario(SCENARIOS / "fig6_sequence.yaml")
    s = Session(scen.world, playbook=rules.load_playbook(None), scenario=scen)
    s.play()
    s.tick(s.duration + 5.0)
    assert not s.playback.playing and s.playback.time == pytest.approx(s.duration)
    s.set_playback(loop=True)
    s.play()
    s.tick(s.duration - 0.01)
    s.tick(1.0)
    assert s.playback.playing and s.playback.time < 1.0


def test_a_margin_change_while_paused_re_decides_without_adding_frames(fig3: Session) -> None:
    fig3.step()
    fig3.step()
    n = len(fig3.history)
    fig3.margin = 0.0
    frame = fig3.step()
    assert len(fig3.history) == n
    assert fig3.history[-1].index == frame.index
    fig3.margin = 1.5
    assert len(fig3.history) == n
    fig3.step()
    assert len(fig3.history) == n
    fig3.move(Entity.ball(), Vec(0.5, 0.5))  # a new world: a new frame
    fig3.step()
    assert len(fig3.history) == n + 1


def test_a_ball_placement_gets_a_target_to_drag_that_saved_scenarios_keep() -> None:
    world = default_world("division_b")
    placed = with_referee(world, "ball_placement_us")
    target = position_of(placed, Entity.placement())
    assert target is not None and target.dist(placed.ball.pos) == pytest.approx(1.0, abs=1e-6)
    dragged = moved(placed, Entity.placement(), Vec(-1.2, 0.8))
    assert dragged.placement == Vec(-1.2, 0.8)
    back = parse_scenario(dump_scenario(dragged)).world
    assert back.placement == Vec(-1.2, 0.8) and back.referee == "ball_placement_us"
    assert with_referee(dragged, "stop").placement is None
    d = draw(
        Session(dragged, playbook=rules.load_playbook(None)).step(), view=("us",), role_colors={}
    )
    targets = [c for e, c, *_ in d.instances if e.kind == "placement"]
    assert targets and all(c == Vec(-1.2, 0.8) for c in targets)


def test_kick_offs_and_penalties_name_their_mark() -> None:
    world = default_world("division_a")
    assert set_piece_spot(world, "prepare_kickoff_them") == ("centre mark", Vec(0.0, 0.0))
    name, ours = set_piece_spot(world, "prepare_penalty_us") or ("", Vec(0, 0))
    assert name == "penalty mark" and ours.x == pytest.approx(6.0 - 8.0)  # 8 m from their goal
    _, theirs = set_piece_spot(world, "prepare_penalty_them") or ("", Vec(0, 0))
    assert theirs.x == pytest.approx(8.0 - 6.0)
    assert set_piece_spot(world, "stop") is None


def test_the_scene_sends_nothing_for_a_frame_that_draws_as_the_last(fig3: Session) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        colours = {n: r.color for n, r in fig3.playbook.roles.items()}
        scene = FieldScene(server, fig3.world, on_drag=_no_drag)
        sent: list[str] = []
        real = scene._send

        def spy(node: object, prop: str, value: np.ndarray) -> None:
            before = dict(scene._sent)
            real(node, prop, value)  # type: ignore[arg-type]
            if scene._sent.get((node.name, prop)) is not before.get((node.name, prop)):  # type: ignore[attr-defined]
                sent.append(f"{node.name}.{prop}")  # type: ignore[attr-defined]

        scene._send = spy  # type: ignore[method-assign]
        first = scene.update(fig3.step(), view=("us", "them"), role_colors=colours)
        assert len(sent) > 10
        sent.clear()
        again = scene.update(fig3.step(), view=("us", "them"), role_colors=colours)
        assert sent == [] and again is first and scene.skipped == 1
        r = fig3.world.us.all_robots[1]
        fig3.move(Entity.robot("us", r.id), r.pos + Vec(0.3, 0.0))
        scene.update(fig3.step(), view=("us", "them"), role_colors=colours)
        assert "/pieces.batched_positions" in sent
        assert "/field/lines.points" not in sent and "/pieces.batched_colors" not in sent
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


async def _no_drag(entity: object, event: object) -> None:
    return None
