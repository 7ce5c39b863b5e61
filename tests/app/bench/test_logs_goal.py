"""The log-analysis table states issue 22's goal and says, from its own cells, whether the run
met it (the README quotes this table: its goal must be the issue's, not an older target)."""

from __future__ import annotations

from rolecall.app.bench import logs


def rows(ours: str, theirs: str) -> list[tuple[str, ...]]:
    return [
        ("worlds (read, merge, build)", "600", "0.1", "0.1", "140", "118.9x", "119.0x"),
        ("analysis, our team", "600", "0.7", "0.7", "1086", ours, ours),
        ("analysis, their team", "600", "0.7", "0.7", "1112", theirs, theirs),
    ]


def test_the_title_names_the_goal_the_verdict_is_judged_by() -> None:
    text = logs.format_table(rows("15.4x", "15.0x"), 600)
    title, *_ = text.splitlines()
    assert f"goal: analysis at {logs.GOAL_REAL_TIME:g}x real time" in title
    assert "target: 20x" not in text


def test_the_verdict_quotes_the_rows_and_needs_both_teams_at_the_goal() -> None:
    goal = logs.GOAL_REAL_TIME
    below = f"{goal - 0.1:.1f}x"
    at = f"{goal:g}x"
    last = logs.format_table(rows("15.4x", "15.0x"), 600).splitlines()[-1]
    assert last.endswith("our team 15.4x, their team 15.0x: NOT met.")
    assert logs.goal_verdict(rows(at, below)).endswith("NOT met.")
    assert logs.goal_verdict(rows(below, at)).endswith("NOT met.")
    assert logs.goal_verdict(rows(at, f"{goal + 5:g}x")).endswith(": met.")
    assert logs.goal_verdict(rows(at, at)[:1]) == ""  # the reading row alone: no verdict
