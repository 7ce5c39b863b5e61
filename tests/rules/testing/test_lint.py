"""rolecall lint: every definition, situation and task run on sample worlds, errors located."""

from __future__ import annotations

import pytest
from rolecall.rules import (
    REFEREE_COMMANDS,
    default_playbook_text,
    dump_scenario,
    load_playbook,
    parse_playbook,
    parse_scenario,
)
from rolecall.rules.testing.lint import Finding, lint_playbook, sample_worlds

SHIPPED = default_playbook_text()
SITUATIONS = [s.name for s in load_playbook().situations]
# A string where a number belongs, found when it runs (a literal '0.15' is refused at load).
BAD_TASK = "      - role: defender\n        at: toward(ball.pos, our_goal, side(field.center))\n"


def line_col(text: str, needle: str, start: int = 0) -> tuple[int, int]:
    i = text.index(needle, start)
    return text.count("\n", 0, i) + 1, i - text.rfind("\n", 0, i)


def with_bad_task(situation: str) -> tuple[str, tuple[int, int]]:
    """The shipped playbook with a string argument in a new first task of ``situation``."""
    start = SHIPPED.index(f"  - name: {situation}\n")
    tasks = SHIPPED.index("    tasks:", start)
    end = SHIPPED.index("\n", tasks) + 1
    if SHIPPED[tasks:end].strip() == "tasks: []":
        text = SHIPPED[:tasks] + "    tasks:\n" + BAD_TASK + SHIPPED[end:]
    else:
        text = SHIPPED[:end] + BAD_TASK + SHIPPED[end:]
    return text, line_col(text, "side(field.center)", tasks)


def test_the_shipped_playbook_is_clean() -> None:
    assert lint_playbook(load_playbook()) == []


def test_sample_worlds_cover_every_command_on_both_divisions_and_are_legal_worlds() -> None:
    worlds = sample_worlds()
    assert {(s.world.field.name, s.world.referee) for s in worlds} == {
        (d, r) for d in ("division_a", "division_b") for r in REFEREE_COMMANDS
    }
    assert len({s.label for s in worlds}) == len(worlds)
    assert any(s.world.placement is None for s in worlds)
    assert any(s.world.placement is not None for s in worlds)
    assert any(s.world.us.keeper is None and s.world.us.keeper_id is not None for s in worlds)
    for s in worlds:
        # Every sample is a world a coach could write: it reads back from a scenario file
        # (robots on the field, ids and counts within the division's limits).
        again = parse_scenario(dump_scenario(s.world)).world
        assert again.us.all_robots == s.world.us.all_robots, s.label
        assert len(s.world.us.all_robots) <= s.world.field.max_robots


@pytest.mark.parametrize("situation", SITUATIONS)
def test_a_string_argument_in_any_situation_is_reported_at_its_place(situation: str) -> None:
    text, (line, col) = with_bad_task(situation)
    findings = lint_playbook(parse_playbook(text, filename="coach.yaml"))
    errors = [f for f in findings if f.is_error]
    assert len(errors) == 1, [str(f) for f in findings]
    (err,) = errors
    assert err.location is not None
    assert (err.location.file, err.location.line, err.location.column) == ("coach.yaml", line, col)
    assert err.message == "toward(): expected a number for 'd', got string 'right'"
    assert err.context == f"situation '{situation}', task 1 (defender)"
    assert str(err).startswith(f"coach.yaml:{line}:{col}: toward(): expected a number for 'd'")
    assert err.worlds > 1, "reported once, however many worlds it failed on"


def test_every_definition_is_run_used_or_not() -> None:
    text = SHIPPED.replace(
        "  our_goal: field.our_goal\n",
        "  our_goal: field.our_goal\n  unused: clamp(ball.pos.x, 0, side(field.center))\n",
    )
    (err,) = lint_playbook(parse_playbook(text, filename="coach.yaml"))
    assert err.location is not None
    assert (err.location.line, err.location.column) == line_col(text, "side(field.center))")
    assert err.context == "definition 'unused'"


def test_a_when_that_fails_on_some_worlds_is_reported() -> None:
    text = SHIPPED.replace(
        "when: referee == 'stop'", "when: referee == 'stop' and 1 / (us.count - 1) > 0"
    )
    findings = lint_playbook(parse_playbook(text, filename="coach.yaml"))
    assert [f.message for f in findings] == ["division by zero"]
    assert findings[0].context == "situation 'stop', when"
    assert "only the two keepers" in (findings[0].first_world or "")


def test_parts_that_never_run_are_notes_not_errors() -> None:
    # A misspelt command (referee == 'stopp') is a load error now: never applies on purpose.
    text = SHIPPED.replace("when: referee == 'stop'", "when: referee == 'stop' and false").replace(
        "      - role: clearer\n        at: kickoff_them_spots[2]",
        "      - role: clearer\n        when: ball.pos.x > 100\n        at: kickoff_them_spots[2]",
    )
    findings = lint_playbook(parse_playbook(text, filename="coach.yaml"))
    assert [f.severity for f in findings] == ["note", "note"]
    task, stop = findings  # in the order of the file
    assert "situation 'kickoff_them', task 3 (clearer) never gave a task" in task.message
    assert task.location is not None
    assert task.location.line == line_col(text, "role: clearer", SHIPPED.index("kickoff_them"))[0]
    assert "situation 'stop' never applies" in stop.message
    assert stop.location is not None
    assert (stop.location.line, stop.location.column) == line_col(
        text, "referee == 'stop' and false"
    )
    assert str(stop).startswith(f"coach.yaml:{stop.location.line}:")
    assert ": note: situation 'stop'" in str(stop)


def test_lint_takes_the_worlds_it_is_given() -> None:
    text, _ = with_bad_task("halt")
    pb = parse_playbook(text)
    halt_b = [s for s in sample_worlds() if s.world.referee == "halt"][:1]
    (err,) = [f for f in lint_playbook(pb, worlds=halt_b) if f.is_error]
    assert err.worlds == 1 and err.first_world == halt_b[0].label
    assert isinstance(err, Finding)


def test_a_task_that_fails_for_one_referee_command_only_is_found_on_those_worlds() -> None:
    task = "      - role: defender\n        at: (1 / (0 if referee == 'stop' else 1), 0)\n"
    text = SHIPPED.replace(BAD_TASK, "")
    start = text.index("  - name: attack\n")
    end = text.index("\n", text.index("    tasks:", start)) + 1
    text = text[:end] + task + text[end:]
    (err,) = lint_playbook(parse_playbook(text, filename="coach.yaml"))
    assert err.message == "division by zero"
    stop_worlds = [s for s in sample_worlds() if s.world.referee == "stop"]
    assert err.worlds == len(stop_worlds)
    assert ", stop, " in (err.first_world or "")


def test_an_error_on_every_world_counts_every_world() -> None:
    text, _ = with_bad_task("attack")
    (err,) = lint_playbook(parse_playbook(text))
    assert err.worlds == len(sample_worlds())
