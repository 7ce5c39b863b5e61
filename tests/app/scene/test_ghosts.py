"""Compare with on the board, headlessly: the ghost lines' geometry and the read-out's line."""

from __future__ import annotations

import pytest
from rolecall.app.board.session import Session
from rolecall.app.panel.readout import analysis_markdown
from rolecall.app.scene.ghosts import ghosts_for
from rolecall.rules import load_playbook
from rolecall.rules.review.compare import method_answer

from tests.conftest import SCENARIOS


@pytest.fixture
def session() -> Session:
    from rolecall.rules import load_scenario

    scenario = load_scenario(SCENARIOS / "fig6_moment_3.yaml")
    return Session(scenario.world, playbook=load_playbook(), scenario=scenario)


def test_ghosts_join_each_robot_to_the_methods_task_point(session: Session) -> None:
    frame = session.step()
    result = frame.results["us"]
    ghosts = ghosts_for(frame, "greedy", ["us"])
    answer = ghosts.answers["us"]
    assert set(answer.assignment.values()) == {t.key for t in result.tasks}  # same tasks
    robots = {r.id: r.pos for r in frame.world.us.all_robots}
    points = {t.key: t.point for t in result.tasks}
    expected = [(robots[rid], points[key]) for rid, key in sorted(answer.assignment.items())]
    assert ghosts.segments == expected
    assert ghosts_for(frame, None, ["us"]).segments == []


def test_the_minimax_ghost_is_the_planners_optimum(session: Session) -> None:
    frame = session.step()
    result = frame.results["us"]
    answer = method_answer(result, "minimax")
    assert answer.assignment == result.optimal_assignment
    assert answer.bottleneck == result.optimal_bottleneck
    assert answer.total == result.optimal_total


def test_read_out_gives_both_bottlenecks_and_totals(session: Session) -> None:
    frame = session.step()
    result = frame.results["us"]
    answer = method_answer(result, "sum")
    text = analysis_markdown(frame, view=["us"], role_colors={}, compare={"us": answer})
    line = next(p for p in text.split("\n\n") if p.startswith("**Compare with** `sum`"))
    assert (
        f"bottleneck {answer.bottleneck:.2f} m vs minimax {result.optimal_bottleneck:.2f} m" in line
    )
    assert f"total {answer.total:.2f} m vs minimax {result.optimal_total:.2f} m" in line
    assert answer.total <= result.optimal_total  # the least total, by definition
    plain = analysis_markdown(frame, view=["us"], role_colors={})
    assert "Compare with" not in plain


def test_an_unknown_method_is_refused(session: Session) -> None:
    frame = session.step()
    with pytest.raises(ValueError, match="unknown method"):
        method_answer(frame.results["us"], "auction")
