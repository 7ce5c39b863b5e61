"""Robots standing in a zone on the board, headless: the session's frame, the scene's drawing
(a solid red ring around the robot, apart from a violating point's cross) and the read-out."""

from __future__ import annotations

import rolecall.rules as rules
from rolecall.app.board.history import Frame
from rolecall.app.board.session import Entity, Session, default_world
from rolecall.app.panel.readout import analysis_markdown
from rolecall.app.scene.rulebook_layer import (
    CROSS_ARM,
    STANDING_RADIUS,
    VIOLATION_RADIUS,
    rulebook_drawing,
)
from rolecall.rules import Vec

from tests.cases import CLOSE
from tests.cases import RULEBOOK_COLORS as COLORS


def frame_with(playbook: rules.Playbook, referee: str, robot: int, pos: Vec) -> Frame:
    s = Session(default_world("division_b"), playbook=playbook)
    s.set_referee(referee)
    s.move(Entity.parse(f"us {robot}"), pos)
    return s.step()


def radii(segments: list[tuple[Vec, Vec]], center: Vec) -> set[float]:
    return {round(p.dist(center), 6) for s in segments for p in s}


def test_a_robot_in_the_ball_circle_at_stop_is_ringed_and_told_to_leave() -> None:
    pos = Vec(0.3, 0.2)  # the ball is at the centre spot
    frame = frame_with(rules.load_playbook(), "stop", 3, pos)
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    assert d.standing == [("us", 3, pos)]
    around = [s for s in d.violation_rings if abs(s[0].dist(pos) - STANDING_RADIUS) < 1e-6]
    assert len(around) == 32  # a solid ring hugging the robot
    # The shipped playbook's own points break no rule: no cross anywhere.
    assert d.violations == []
    text = analysis_markdown(frame, view=("us",), role_colors=COLORS)
    edge = pos.dist(Vec(0, 0)) - 0.09
    assert "In a zone now" in text
    assert (
        f"robot 3 stands {0.5 - edge:.2f} m inside the 0.5 m circle around the ball; "
        "it must leave" in text
    )
    # Back outside the circle: no ring, no line.
    frame = frame_with(rules.load_playbook(), "stop", 3, Vec(0.3, 1.0))
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    assert d.standing == [] and d.violation_rings == []
    assert "In a zone now" not in analysis_markdown(frame, view=("us",), role_colors=COLORS)


def test_a_violating_point_is_a_cross_the_panel_says_is_a_point_not_a_robot() -> None:
    close = rules.parse_playbook(CLOSE, filename="close.yaml")
    # The ball handler's point, 0.2 m behind the ball, with no robot standing there.
    frame = frame_with(close, "stop", 3, Vec(0.3, 1.5))
    d = rulebook_drawing(frame, view=("us",), role_colors=COLORS)
    (point,) = d.violations
    assert d.standing == []  # nobody stands in the circle: only the point is marked
    assert radii(d.violation_rings, point) == {VIOLATION_RADIUS, CROSS_ARM}
    through = [s for s in d.violation_rings if abs(s[0].dist(point) - CROSS_ARM) < 1e-9]
    assert len(through) == 2  # the cross's two strokes
    for a, b in through:  # each passes through the point
        assert ((a + b) * 0.5).dist(point) < 1e-9
    ring = [s for s in d.violation_rings if s not in through]
    assert len(ring) == 16  # dashed: every other segment of a 32-segment ring
    text = analysis_markdown(frame, view=("us",), role_colors=COLORS)
    assert "a red cross in a dashed ring, not a robot" in text
