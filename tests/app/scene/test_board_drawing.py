"""What the board draws, without a browser: colours, text, label layout, formations, camera."""

from __future__ import annotations

import colorsys
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import rolecall.rules as rules
from rolecall.app.board.formations import change_field
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.scene.camera import is_top_down, top_down_camera
from rolecall.app.scene.field import DISC_RADIUS, dashed, draw, hex_to_rgb, linear_rgb
from rolecall.app.scene.labels import Box, LabelRequest, place_labels
from rolecall.app.scene.strokefont import CAP_HEIGHT, glyphs, text_segments, text_width
from rolecall.rules import FIELD_PRESETS, Vec

SCENARIOS = Path(__file__).resolve().parents[3] / "static" / "scenarios"


def srgb_from_linear(byte: int) -> float:
    c = byte / 255.0
    return 255.0 * (12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055)


# -- colours -----------------------------------------------------------------------------------


def test_linearised_colours_come_back_as_the_role_colour() -> None:
    """three.js converts linear to sRGB on output: what we send must come back as asked."""
    for hexcode in ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#bcbd22"):
        rgb = hex_to_rgb(hexcode)
        back = [srgb_from_linear(int(b)) for b in linear_rgb([rgb])[0]]
        assert np.allclose(back, rgb, atol=8), (hexcode, back)
    # Sent as it is, red would come back pale pink (the bug this fixes).
    pale = [srgb_from_linear(b) for b in (214, 39, 40)]
    assert pale[1] > 100 and pale[2] > 100


# -- text --------------------------------------------------------------------------------------


def test_the_font_covers_printable_ascii_and_unknown_characters_draw_as_a_question_mark() -> None:
    table = glyphs()
    assert set(table) == {chr(c) for c in range(32, 128)}
    assert all(g.strokes for ch, g in table.items() if ch.strip() and ch != "\x7f")
    assert text_segments("é", (0, 0), 1.0) == text_segments("?", (0, 0), 1.0)


def test_text_is_drawn_to_size_where_the_anchor_says() -> None:
    segs = text_segments("marker", (2.0, 1.0), 0.2, anchor="center")
    xs = [p[0] for s in segs for p in s]
    ys = [p[1] for s in segs for p in s]
    width = text_width("marker", 0.2)
    assert min(xs) >= 2.0 - width / 2 - 1e-9 and max(xs) <= 2.0 + width / 2 + 1e-9
    assert max(ys) <= 1.0 + 0.1 + 1e-9  # lower case stays under the capitals' height
    assert min(ys) == pytest.approx(1.0 - 0.1, abs=0.2 * 3 / CAP_HEIGHT)  # the baseline
    left = text_segments("K", (0.0, 0.0), 1.0, anchor="left")
    assert min(p[0] for s in left for p in s) >= 0.0
    assert text_width("ab", 1.0) == pytest.approx(text_width("a", 1.0) + text_width("b", 1.0))


def test_dashes_cover_a_line_with_gaps() -> None:
    dashes = dashed([(Vec(0.0, 0.0), Vec(1.0, 0.0))], dash=0.1, gap=0.05)
    assert len(dashes) == 7 and dashes[0][0] == Vec(0.0, 0.0)
    covered = sum(b.x - a.x for a, b in dashes)
    assert covered == pytest.approx(0.7)


# -- label layout ------------------------------------------------------------------------------


def crowd(n: int) -> list[LabelRequest]:
    """Robots 25 cm apart in a tight cluster, each with a label 0.9 m wide."""
    return [LabelRequest(i, Vec(0.25 * (i % 3), 0.25 * (i // 3)), 0.9, 0.2) for i in range(n)]


def test_labels_in_a_crowd_do_not_overlap_each_other_or_the_robots() -> None:
    reqs = crowd(6)
    obstacles = [(r.anchor, DISC_RADIUS) for r in reqs]
    bounds = Box(-5, -4, 5, 4)
    placed = place_labels(reqs, obstacles=obstacles, bounds=bounds, gap=0.2)
    boxes = [placed[r.key].box for r in reqs]
    for a, b in itertools.combinations(boxes, 2):
        assert a.overlap(b) == 0.0
    for box in boxes:
        for c, radius in obstacles:
            assert box.overlap(Box.around(c, 2 * radius, 2 * radius)) == 0.0
    assert any(p.leader for p in placed.values())  # the crowd needs leader lines


def test_labels_stay_put_while_their_spot_is_clear_and_inside_the_field() -> None:
    req = [LabelRequest("a", Vec(4.9, 0.0), 0.9, 0.2)]
    bounds = Box(-5, -3, 5, 3)
    first = place_labels(req, obstacles=[], bounds=bounds, gap=0.2)["a"]
    assert first.box.x1 <= 5.0  # not off the side of the field
    assert first.box.outside(bounds) == 0.0
    mid = [LabelRequest("a", Vec(0.0, 0.01), 0.9, 0.2)]
    assert place_labels(mid, obstacles=[], bounds=bounds, gap=0.2)["a"].choice == 0  # below
    again = place_labels(mid, obstacles=[], bounds=bounds, gap=0.2, previous={"a": 1})
    assert again["a"].choice == 1  # above, as last frame: no hop while that spot is clear
    with pytest.raises(ValueError):
        place_labels(req, obstacles=[], bounds=bounds, gap=0.0)


# -- a drawn frame -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def playbook() -> rules.Playbook:
    return rules.load_playbook(None)


def fig3_frame(playbook: rules.Playbook) -> rules.FrameResult:
    scen = rules.load_scenario(SCENARIOS / "fig3_free_kick.yaml")
    s = Session(scen.world, playbook=playbook, scenario=scen)
    return s.step()


def test_a_frame_draws_lines_from_robots_in_role_colours_and_labels_clear_of_each_other(
    playbook: rules.Playbook,
) -> None:
    frame = fig3_frame(playbook)
    colors = {n: r.color for n, r in playbook.roles.items()}
    d = draw(frame, view=("us", "them"), role_colors=colors)
    ours = {r.pos for r in frame.world.us.all_robots}
    theirs = {r.pos for r in frame.world.them.all_robots}
    assert d.lines["us"] and all(a in ours for a, _ in d.lines["us"])
    # Theirs are dashed: more pieces than robots, the first piece of each starting at a robot.
    assert len(d.lines["them"]) > len(frame.results["them"].targets)
    assert sum(1 for a, _ in d.lines["them"] if a in theirs) >= len(theirs) - 2
    # Each label is the role's name, written in (a shade of) the role's colour.
    result = frame.results["us"]
    for rid, role in result.roles.items():
        assert d.labels[Entity.robot("us", rid)] == role.replace("_", " ")
    role_rgbs = {hex_to_rgb(c) for c in colors.values()}
    inks = {ink for ink, _ in d.label_colors.values()}
    assert {tuple(int(v) for v in c) for c in d.text_colors} == inks
    for ink in inks:  # a darker or lighter shade of a role colour: its hue kept
        assert any(colorsys.rgb_to_hsv(*ink)[0] == pytest.approx(
            colorsys.rgb_to_hsv(*rgb)[0], abs=0.03) for rgb in role_rgbs), ink  # fmt: skip
    boxes = [b for b, _ in d.plates]
    assert len(boxes) == len(d.labels) == 12
    overlaps = sum(a.overlap(b) > 1e-9 for a, b in itertools.combinations(boxes, 2))
    assert overlaps == 0


def test_only_the_viewed_teams_are_drawn(playbook: rules.Playbook) -> None:
    frame = fig3_frame(playbook)
    colors = {n: r.color for n, r in playbook.roles.items()}
    d = draw(frame, view=("us",), role_colors=colors)
    assert set(d.lines) == {"us"}
    assert all(e.team == "us" for e in d.labels)


# -- division switch ---------------------------------------------------------------------------


def test_division_switch_keeps_keepers_in_goal_and_benches_robots_until_switching_back(
    playbook: rules.Playbook,
) -> None:
    s = Session(default_world("division_a"), playbook=playbook)
    a = s.world
    s.set_field("division_b")
    b = s.world
    assert len(b.us.all_robots) == 6 and len(b.them.all_robots) == 6
    assert {r.id for r in s.bench["us"]} == {6, 7, 8, 9, 10}
    assert b.us.robot(0).pos.x == pytest.approx(a.us.robot(0).pos.x * 4.5 / 6.0)
    s.set_field("division_a")
    back = s.world
    assert [r.id for r in back.us.all_robots] == list(range(11))
    for r in back.us.all_robots:
        assert r.pos.dist(a.us.robot(r.id).pos) < 1e-6


def test_a_division_b_keeper_lands_in_the_division_a_goal() -> None:
    b = rules.load_scenario(SCENARIOS / "fig6_sequence.yaml").world
    world, bench = change_field(b, FIELD_PRESETS["division_a"], {})
    keeper = world.us.robot(0)
    assert keeper.pos.x == pytest.approx(-4.3 * 6.0 / 4.5)
    assert -6.0 < keeper.pos.x < -6.0 + FIELD_PRESETS["division_a"].defense_depth
    assert bench == {"us": (), "them": ()}


# -- camera ------------------------------------------------------------------------------------


def quat_about(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    ax = np.asarray(axis) / np.linalg.norm(axis)
    return np.array([math.cos(angle / 2), *(math.sin(angle / 2) * ax)])


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def test_top_down_means_looking_straight_down_with_the_field_the_right_way_up() -> None:
    down = quat_about((1.0, 0.0, 0.0), math.pi)  # OpenCV camera: +z forward turned to -z
    assert is_top_down(down)
    assert not is_top_down(qmul(quat_about((1.0, 0.0, 0.0), math.radians(20)), down))  # tilted
    assert not is_top_down(qmul(quat_about((0.0, 0.0, 1.0), math.radians(20)), down))  # rolled
    pos, _look = top_down_camera(FIELD_PRESETS["division_b"], aspect=840 / 800)
    half_view = pos[2] * math.tan(math.radians(15)) * 840 / 800
    assert half_view >= FIELD_PRESETS["division_b"].half_length + 0.3
