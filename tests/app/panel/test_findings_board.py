"""The board keeps what a coach needs in view (issue 19, item 8): the last Save-as-test result
stays in the panel with its check command, and the Rules tab shows the failing line of the
rules, numbered, with two lines either side."""

from __future__ import annotations

import rolecall.rules as rules
from rolecall.app.panel.excerpt import error_excerpt
from rolecall.app.server import App
from rolecall.rules import Location, RuleError

SHIPPED = rules.default_playbook_text()


def test_the_excerpt_numbers_the_failing_line_and_its_neighbours() -> None:
    text = "a: 1\nb: 2\nc: 3\nd: oops\ne: 5\nf: 6\ng: 7\n"
    err = RuleError("bad", Location("r.yaml", 4, 4))
    assert error_excerpt(text, err) == (
        "**Line 4, column 4:**\n\n```text\n"
        " 2 | b: 2\n 3 | c: 3\n>4 | d: oops\n   |    ^\n 5 | e: 5\n 6 | f: 6\n```"
    )
    first = error_excerpt(text, RuleError("bad", Location("r.yaml", 1, 1)))
    assert ">1 | a: 1" in first and " 3 | c: 3" in first and " 4 |" not in first
    assert error_excerpt(text, RuleError("bad")) == ""


def test_a_broken_apply_far_down_shows_its_line_and_a_good_one_clears_it(app: App) -> None:
    tab = app.panels.rules
    lines = SHIPPED.splitlines()
    n = len(lines) - 3  # near the end of a long file
    lines[n - 1] = lines[n - 1] + " ((("
    broken = "\n".join(lines) + "\n"
    err = tab.apply(broken)
    assert err is not None and err.location is not None
    shown = tab.error_view.content
    line = err.location.line
    assert shown.startswith(f"**Line {line}, column {err.location.column}:**")
    assert f">{line} | {broken.splitlines()[line - 1]}".rstrip() in shown
    assert f" {line - 2} | " in shown and f" {line - 1} | " in shown
    assert tab.apply(SHIPPED) is None and tab.error_view.content == ""


def test_the_last_save_as_test_stays_in_the_panel_until_the_next(app: App) -> None:
    tab = app.panels.rules
    path = tab.save_test("kept")
    assert path is not None
    shown = tab.test_result.content
    assert shown.startswith("**Last: Test saved**")
    assert str(path) in shown and "rolecall check" in shown
    assert tab.save_test("kept") is None  # exists: refused, and the panel says so instead
    assert tab.test_result.content.startswith("**Last: Test not saved**")
    assert "exists" in tab.test_result.content
