"""The frames the code decided before the speed work, decided again: identical to the bit.

``tests/rules/frames_fixture.py`` builds 800 frames on fixed worlds (the full-frame benchmark's,
random legal worlds of both divisions for both teams, the shipped scenarios and sequences;
the shipped and the old playbook; ``cost: distance`` and ``cost: time``; with and without the
rulebook) and the work each sampled world charged to the budget. Roles, targets, tasks,
moves, holding spots, violations with their messages, zones, cost matrices and scores must
all come out exactly as recorded in ``tests/data/pinned_frames.json.gz``.
"""

from __future__ import annotations

import json

from tests.rules import frames_fixture


def test_every_pinned_frame_is_decided_exactly_as_recorded() -> None:
    expected = frames_fixture.load()
    got = json.loads(json.dumps(frames_fixture.frames()))
    diff = frames_fixture.differences(expected, got)
    assert not diff, f"{len(diff)} differences, first ones:\n" + "\n".join(diff[:20])


def test_the_pinned_frames_cover_what_the_speed_work_touches() -> None:
    frames = [f for f in frames_fixture.load() if "situation" in f]
    rules = {v["rule"] for f in frames for v in f["violations"]}
    assert {"our_defense_area", "robot_overlap", "ball_distance", "penalty_line"} <= rules
    assert len({f["situation"] for f in frames}) >= 12
    assert any(f["cost_unit"] == "s" for f in frames) and any(f["held"] for f in frames)
    assert any(f["team"] == "them" for f in frames)
    assert any(m[1]["rules"] for f in frames for m in f["moves"])  # points were moved


def test_the_pinned_frames_violations_point_at_their_tasks_at_in_the_playbook() -> None:
    # The fields the recording predates (frames_fixture.NOT_RECORDED), checked on the same runs.
    checked = 0
    for _, planner, pairs in frames_fixture._runs():
        book = planner.playbook
        specs = [t for s in book.situations for t in s.tasks] + [book.keeper_task]
        places = {t.at.location for t in specs if t is not None}
        for world, play in pairs:
            frame = planner.step(world, play=play)
            tasks = {t.key: t for t in [*frame.tasks, frame.keeper_task] if t is not None}
            for v in frame.violations:
                if v.key in tasks:
                    assert v.at is tasks[v.key].source and v.at is not None
                    assert v.at.at in places and v.at.at.file == book.filename
                    checked += 1
                else:
                    assert v.at is None  # a robot without a task: no at: to fix
    assert checked > 100
