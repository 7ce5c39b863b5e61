"""lint reports situations no world can reach and task conditions that never hold (issue 19,
item 3)."""

from __future__ import annotations

from rolecall.rules import parse_playbook
from rolecall.rules.testing.lint import lint_playbook, sample_worlds

HEAD = """roles:
  keeper: {color: "#111111"}
  attacker: {color: "#222222"}
  idle: {color: "#333333"}
idle: idle
situations:
"""

WORLDS = sample_worlds()


def notes(body: str) -> list[str]:
    pb = parse_playbook(HEAD + body, filename="r.yaml")
    return [str(f) for f in lint_playbook(pb, worlds=WORLDS)]


def test_a_catch_all_before_attack_and_defend_shadows_both() -> None:
    got = notes(
        "  - name: anything\n    tasks: [{role: attacker, at: ball.pos}]\n"
        "  - name: attack\n    when: ball.pos.x > 0\n    tasks: []\n"
        "  - name: defend\n    when: ball.pos.x <= 0\n    tasks: []\n"
    )
    assert got == [
        "r.yaml:10:11: note: situation 'attack' can never apply: the earlier situation "
        "'anything' (line 7) has no when:, so it matches every world first (situations are "
        "tried in order: move the catch-all last)",
        "r.yaml:13:11: note: situation 'defend' can never apply: the earlier situation "
        "'anything' (line 7) has no when:, so it matches every world first (situations are "
        "tried in order: move the catch-all last)",
    ]


def test_an_always_true_when_and_an_identical_when_shadow_what_follows() -> None:
    got = notes(
        "  - name: attack\n    when: ball.pos.x > 0\n    tasks: []\n"
        '  - name: again\n    when: "ball.pos.x>0"\n    tasks: []\n'
        "  - name: always\n    when: true\n    tasks: []\n"
        "  - name: rest\n    tasks: []\n"
    )
    assert got == [
        "r.yaml:11:12: note: situation 'again' can never apply: the earlier situation 'attack' "
        "(line 7) has the same when:, so it matches those worlds first",
        "r.yaml:16:5: note: situation 'rest' can never apply: the earlier situation 'always' "
        "(line 13) has a when: that is always true (true), so it matches every world first "
        "(situations are tried in order: move the catch-all last)",
    ]


def test_a_narrower_situation_after_a_wider_one_is_never_chosen() -> None:
    got = notes(
        "  - name: attack\n    when: ball.pos.x > 0\n    tasks: []\n"
        "  - name: deep\n    when: ball.pos.x > 1\n    tasks: []\n"
        "  - name: rest\n    tasks: []\n"
    )
    assert got == [
        "r.yaml:11:11: note: situation 'deep' is never chosen on the sample worlds: whenever "
        "its when: held, an earlier situation ('attack') applied first (move it up, or narrow "
        "the earlier one)"
    ]


def test_a_task_whose_when_never_holds_is_named_at_its_when() -> None:
    got = notes(
        "  - name: play\n    tasks:\n"
        '      - {role: attacker, at: ball.pos, when: "ball.pos.x > 100"}\n'
    )
    assert got == [
        "r.yaml:9:9: note: situation 'play', task 1 (attacker) never gave a task on any sample "
        "world: its when: never holds there (a misspelt name, or a condition that cannot be "
        "true?)"
    ]
