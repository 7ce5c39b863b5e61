"""The scene costs what changed without drawing anything differently: label placement that
decides kept labels at once places them as scoring every candidate one by one does, and a
frame of moving robots sends their positions but none of the colours that stayed."""

from __future__ import annotations

import contextlib
import io
import math
import random
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import replace

import numpy as np
import pytest
import rolecall.rules as rules
import viser
from rolecall.app.bench.board import motion_frames
from rolecall.app.board.session import TEAMS, Entity
from rolecall.app.scene.field import DISC_RADIUS, FieldScene, draw
from rolecall.app.scene.labels import DIRECTIONS, RINGS, Box, LabelRequest, candidate, place_labels
from rolecall.rules import Vec


def one_by_one(
    requests: Sequence[LabelRequest],
    obstacles: Sequence[tuple[Vec, float]],
    bounds: Box,
    gap: float,
    previous: Mapping[Hashable, int],
) -> dict[Hashable, int]:
    """The placement rule, plainly: most crowded first, every candidate of every label scored
    against the obstacles, the bounds and the labels placed before it; the kept spot stays
    while it costs less than every candidate before it and no more than every one after it."""
    n = len(DIRECTIONS) * len(RINGS)
    nd = len(DIRECTIONS)

    def area_out(box: Box) -> float:
        return box.outside(bounds)

    def base(req: LabelRequest, c: int) -> float:
        box = candidate(req, c, gap)
        a = req.width * req.height
        hit = sum(box.overlap(Box.around(p, 2 * r, 2 * r)) for p, r in obstacles)
        cost = 4.0 * hit / a + 10.0 * area_out(box) / a + 0.02 * (c % nd) + 0.3 * (c // nd)
        return cost - 0.05 if previous.get(req.key) == c else cost

    def crowding(req: LabelRequest) -> int:
        return sum(math.dist(req.anchor, p) < 4 * gap + req.width for p, _ in obstacles)

    order = sorted(range(len(requests)), key=lambda i: (-crowding(requests[i]), i))
    placed: list[Box] = []
    out: dict[Hashable, int] = {}
    for i in order:
        req = requests[i]
        a = req.width * req.height
        costs = [base(req, c) for c in range(n)]
        kept = previous.get(req.key)
        choice = -1
        if kept is not None:
            box = candidate(req, kept, gap)
            cost = costs[kept] + 10.0 * sum(box.overlap(p) for p in placed) / a
            if cost < min(costs[:kept], default=math.inf) and cost <= min(
                costs[kept + 1 :], default=math.inf
            ):
                choice = kept
        if choice < 0:
            with_placed = [
                costs[c] + 10.0 * sum(candidate(req, c, gap).overlap(p) for p in placed) / a
                for c in range(n)
            ]
            choice = min(range(n), key=lambda c: (with_placed[c], c))
        placed.append(candidate(req, choice, gap))
        out[req.key] = choice
    return out


@pytest.mark.parametrize("seed", range(12))
def test_labels_go_where_scoring_every_candidate_puts_them(seed: int) -> None:
    rng = random.Random(seed)
    bounds = Box(-6.3, -4.8, 6.3, 4.8)
    spread = rng.choice([1.0, 2.5, 6.0])  # a crowd, a half, the whole field
    robots = [
        Vec(rng.uniform(-spread, spread), rng.uniform(-spread, spread) * 0.75) for _ in range(22)
    ]
    previous: dict[Hashable, int] = {}
    for _frame in range(6):  # robots moving a little each frame, labels keeping their spots
        robots = [
            Vec(p.x + rng.uniform(-0.05, 0.05), p.y + rng.uniform(-0.05, 0.05)) for p in robots
        ]
        reqs = [LabelRequest(i, p, rng.choice([0.5, 0.7, 0.9]), 0.26) for i, p in enumerate(robots)]
        obstacles = [(Vec(0.0, 0.0), 0.13)] + [(p, DISC_RADIUS) for p in robots]
        placed = place_labels(reqs, obstacles=obstacles, bounds=bounds, gap=0.2, previous=previous)
        expected = one_by_one(reqs, obstacles, bounds, 0.2, previous)
        assert {k: p.choice for k, p in placed.items()} == expected
        for r in reqs:  # and each box is its chosen candidate's
            box, want = placed[r.key].box, candidate(r, expected[r.key], 0.2)
            assert (box.x0, box.y0, box.x1, box.y1) == pytest.approx(
                (want.x0, want.y0, want.x1, want.y1), abs=1e-12
            )
        previous = expected


def test_a_frame_of_moving_robots_sends_their_positions_and_none_of_the_colours_that_stayed() -> (
    None
):
    playbook = rules.load_playbook(None)
    colours = {n: r.color for n, r in playbook.roles.items()}
    frames = motion_frames(playbook, "all", n=3)
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        scene = FieldScene(server, frames[0].world, on_drag=_no_drag)
        sent: list[str] = []
        real = scene._send

        def spy(node: object, prop: str, value: np.ndarray) -> None:
            before = scene.sends
            real(node, prop, value)  # type: ignore[arg-type]
            if scene.sends != before:
                sent.append(f"{node.name}.{prop}")  # type: ignore[attr-defined]

        scene._send = spy  # type: ignore[method-assign]
        for f in frames[:2]:
            with server.atomic():
                scene.update(f, view=TEAMS, role_colors=colours)
        sent.clear()
        with server.atomic():
            d = scene.update(frames[2], view=TEAMS, role_colors=colours)
        for layer in ("/pieces.batched_positions", "/robots/ids.points", "/labels/text.points"):
            assert layer in sent
        for unchanged in (
            "/pieces.batched_colors",
            "/pieces.batched_scales",
            "/robots/ids.colors",
            "/labels/text.colors",
            "/labels/plates.colors",
        ):
            assert unchanged not in sent
        assert len(sent) == len(set(sent))  # each layer once
        # What it sent is what draw() gives for the frame (nothing stale, nothing skipped).
        again = draw(frames[2], view=TEAMS, role_colors=colours, previous=scene.drawn[-1].choices)
        assert np.array_equal(again.text, d.text) and np.array_equal(again.ids, d.ids)
        xy = np.asarray(scene.pieces.batched_positions)[:, :2]
        assert np.allclose(xy, d.piece_xy, atol=1e-6)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def test_a_moved_robot_moves_its_disc_body_and_number_together() -> None:
    playbook = rules.load_playbook(None)
    colours = {n: r.color for n, r in playbook.roles.items()}
    frame = motion_frames(playbook, "still", n=1)[0]
    before = draw(frame, view=TEAMS, role_colors=colours)
    team = frame.world.us
    robot = team.all_robots[2]
    moved = replace(robot, pos=Vec(robot.pos.x + 0.4, robot.pos.y))
    robots = tuple(moved if r is robot else r for r in team.all_robots)
    world = replace(frame.world, us=replace(team, all_robots=robots))
    after = draw(replace(frame, world=world), view=TEAMS, role_colors=colours)
    him = Entity.robot("us", robot.id)
    was = [c for e, c, *_ in before.instances if e == him]
    now = [c for e, c, *_ in after.instances if e == him]
    assert len(was) == len(now) == 2  # its role disc and its body
    assert all(n == pytest.approx((w.x + 0.4, w.y)) for w, n in zip(was, now, strict=True))
    others = [c for e, c, *_ in after.instances if e != him]
    assert others == [c for e, c, *_ in before.instances if e != him]
    shift = after.ids - before.ids
    moving = np.abs(shift).sum(axis=(1, 2)) > 0
    assert moving.any() and np.allclose(shift[moving], [[0.4, 0.0], [0.4, 0.0]])


async def _no_drag(entity: object, event: object) -> None:
    return None
