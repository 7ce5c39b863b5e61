"""Rules files: what a coach can write, and the errors they get when it is wrong."""

from __future__ import annotations

import pytest
from rolecall.rules import RuleError, load_playbook, parse_playbook
from rolecall.rules.playbook import DEFAULT_PLAYBOOK_NAME, default_playbook_text

MINI = """\
roles:
  defender: {color: "#1f77b4", description: Stands in front of our goal.}
  idle:     {color: "#bcbd22"}
idle: idle
situations:
  - name: always
    tasks:
      - role: defender
        at: defense_edge(ball.pos, margin=0.2)
"""


def test_default_playbook_ships_as_package_data() -> None:
    pb = load_playbook()
    assert pb.filename == DEFAULT_PLAYBOOK_NAME and pb.text == default_playbook_text()
    paper = {"defender", "ball_handler", "marker", "supporter", "attacker", "distractor", "clearer"}
    assert paper <= set(pb.roles)
    assert pb.idle_role in pb.roles and pb.keeper_task is not None
    assert all(r.color.startswith("#") and r.description for r in pb.roles.values())


def test_minimal_playbook() -> None:
    pb = parse_playbook(MINI, filename="mini.yaml")
    assert pb.tiebreak == "sum" and pb.margin == 0.0
    assert [s.name for s in pb.situations] == ["always"]
    assert pb.situations[0].tasks[0].key is None


def where(text: str) -> tuple[int, int, str]:
    with pytest.raises(RuleError) as info:
        parse_playbook(text, filename="coach.yaml")
    loc = info.value.location
    assert loc is not None and loc.file == "coach.yaml"
    return loc.line, loc.column, info.value.message


def test_unknown_role_names_the_spot_and_suggests() -> None:
    line, col, msg = where(MINI.replace("role: defender", "role: defnder"))
    assert (line, col) == (8, 15)
    assert "unknown role 'defnder'" in msg and "did you mean 'defender'" in msg


def test_unknown_name_inside_an_expression_points_at_the_name() -> None:
    line, col, msg = where(MINI.replace("defense_edge(ball.pos", "defense_edge(bal.pos"))
    assert line == 9
    assert col == len("        at: defense_edge(") + 1
    assert "bal" in msg and "did you mean 'ball'" in msg


def test_quoted_expression_columns_skip_the_quote() -> None:
    text = MINI.replace("at: defense_edge(ball.pos, margin=0.2)", 'at: "ball.pos + (1, 0) +"')
    line, col, _ = where(text)
    assert line == 9 and col > len('        at: "')


def test_broken_yaml() -> None:
    line, _, msg = where(MINI.replace("idle: idle", "idle: [idle"))
    assert "YAML syntax error" in msg and line >= 4


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (("#1f77b4", "blue"), "color must look like"),
        (("idle: idle\n", ""), "idle: must name"),
        (("situations:", "situationz:"), "did you mean 'situations'"),
        (("  - name: always", "  - name: Always"), "lower-case name"),
        (
            ("        at: defense_edge(ball.pos, margin=0.2)\n", ""),
            "at (the task's point) is missing",
        ),
        (("idle: idle\n", "idle: idle\nassignment: {tiebreak: summ}\n"), "did you mean 'sum'"),
        (("idle: idle\n", "idle: idle\nassignment: {hysteresis: -1}\n"), "must not be negative"),
        (("        at:", "        key: it.id\n        at:"), "only makes sense with for_each"),
        (("idle: idle\n", "idle: idle\ndefine: {a: b + 1, b: a * 2}\n"), "in a circle"),
        (("idle: idle\n", "idle: idle\ndefine: {ball: 1}\n"), "built-in name"),
        (
            ("idle: idle\n", "idle: idle\ndefine: {side: {choose: {left: 1}}}\n"),
            "at least two options",
        ),
    ],
)
def test_mistakes_are_explained(change: tuple[str, str], words: str) -> None:
    assert change[0] in MINI
    _, _, msg = where(MINI.replace(*change))
    assert words in msg


def test_duplicate_situation() -> None:
    text = MINI + "  - name: always\n    tasks: []\n"
    line, _, msg = where(text)
    assert line == 10 and "defined twice" in msg


def test_definitions_may_come_in_any_order() -> None:
    text = MINI.replace(
        "idle: idle\n", "idle: idle\ndefine:\n  spot: base + (0.5, 0)\n  base: field.our_goal\n"
    )
    text = text.replace("defense_edge(ball.pos, margin=0.2)", "spot")
    assert parse_playbook(text).definitions[0].name == "spot"


def test_plain_tasks_with_the_same_role_get_distinct_keys() -> None:
    text = MINI + "      - role: defender\n        at: (0, 0)\n"
    names = [t.name for t in parse_playbook(text).situations[0].tasks]
    assert names == ["defender", "defender.2"]


@pytest.mark.parametrize(
    ("text", "spot", "words"),
    [
        ("roles: {a: {color: '#000000'}}\n# pasted \x07 from a PDF\n", (2, 10), "U+0007"),
        ("roles: " + "[" * 700 + "]" * 700 + "\n", (1, 1), "nested too deeply"),
        ("base: &b {a: {color: '#000000'}}\nroles:\n  <<: *b\n", (3, 3), "merge keys"),
    ],
)
def test_hostile_yaml_is_an_error_not_a_traceback(
    text: str, spot: tuple[int, int], words: str
) -> None:
    line, col, msg = where(text)
    assert (line, col) == spot and words in msg


def test_exponent_numbers_read_as_numbers() -> None:
    pb = parse_playbook(
        MINI.replace("idle: idle\n", "idle: idle\nassignment: {hysteresis: 5e-2}\n")
    )
    assert pb.margin == 0.05


def test_the_keeper_has_exactly_one_task() -> None:
    text = MINI.replace(
        "idle: idle\n", "idle: idle\nkeeper: {role: defender, for_each: us.robots, at: it}\n"
    )
    _, _, msg = where(text)
    assert "keeper has one task" in msg


def test_expressions_over_several_lines_point_at_the_right_spot() -> None:
    plain = MINI.replace(
        "at: defense_edge(ball.pos, margin=0.2)",
        "at: defense_edge(ball.pos,\n          margin=0.2 + bal.pos.x)",
    )
    assert where(plain)[:2] == (10, 24)
    block = MINI.replace(
        "at: defense_edge(ball.pos, margin=0.2)",
        "at: >\n          defense_edge(ball.pos,\n             margin=bal)",
    )
    assert where(block)[:2] == (11, 21)


def test_a_shared_name_gives_exclusive_tasks_one_key() -> None:
    line = (
        "      - role: defender\n        name: spot\n        when: ball.pos.x {}\n        at: {}\n"
    )
    text = MINI + line.format("> 0", "(0, 0)") + line.format("<= 0", "(1, 0)")
    names = [t.name for t in parse_playbook(text).situations[0].tasks]
    assert names == ["defender", "spot", "spot"]


@pytest.mark.parametrize(
    ("change", "spot", "words"),
    [
        # YAML tags are refused on anything, where they are written (they were ignored on
        # lists and mappings).
        (("roles:\n", "roles: !!python/object/apply:os.system\n"), (1, 8), "YAML tags like"),
        (("  - name: always", "  - !!map\n    name: always"), (6, 5), "YAML tags like"),
        (("situations:\n", "situations: !!python/tuple\n"), (5, 13), "YAML tags like"),
        (("idle: idle", "idle: !!str idle"), (4, 7), "YAML tags like"),
        (("idle: idle", "idle: !local idle"), (4, 7), "YAML tags like"),
        # Numbers beyond reason are located errors, not ValueError or OverflowError.
        (("idle: idle\n", "idle: idle\nname: " + "9" * 4301 + "\n"), (5, 7), "4,301 characters"),
        (
            ("idle: idle\n", "idle: idle\nassignment: {hysteresis: 1" + "0" * 400 + "}\n"),
            (5, 26),
            "a number of 401 digits",
        ),
        (
            ("idle: idle\n", "idle: idle\nassignment: {hysteresis: 2000}\n"),
            (5, 26),
            "must be at most 1000 metres",
        ),
        # Points known at load must be on or near the field (1 km).
        (("defense_edge(ball.pos, margin=0.2)", "(1.7e308, 1.7e308)"), (9, 13), "1000 m"),
        (("defense_edge(ball.pos, margin=0.2)", "(0, 1500)"), (9, 13), "1000 m"),
        (("at: defense_edge(ball.pos, margin=0.2)", "at: [1.0e+300, 0]"), (9, 14), "-1000"),
    ],
)
def test_hostile_values_are_located_errors(
    change: tuple[str, str], spot: tuple[int, int], words: str
) -> None:
    line, col, msg = where(MINI.replace(*change))
    assert (line, col) == spot and words in msg, msg


def test_dates_and_plain_words_stay_text() -> None:
    pb = parse_playbook("name: 2024-05-01\n" + MINI)
    assert pb.name == "2024-05-01"


def test_a_big_margin_within_reason_loads() -> None:
    pb = parse_playbook(MINI.replace("idle: idle\n", "idle: idle\nassignment: {hysteresis: 999}\n"))
    assert pb.margin == 999


# --- strings compared with known words are checked at load -------------------------------------

WORDS = MINI.replace(
    "idle: idle\n",
    """idle: idle
define:
  possession:
    choose: {us: 1, them: 2, loose: 3}
  phase: referee
""",
)


@pytest.mark.parametrize(
    ("when", "word", "words"),
    [
        (
            "referee in ['direct_free_them', 'indirect_freekick_them']",
            "'indirect_freekick_them'",
            "'indirect_freekick_them' is not a referee command (did you mean "
            "'indirect_free_them'?)",
        ),
        ("referee == 'stopp'", "'stopp'", "'stopp' is not a referee command (did you mean 'stop'"),
        ("'hlat' != referee", "'hlat'", "'hlat' is not a referee command (did you mean 'halt'?)"),
        (
            "possession == 'uss'",
            "'uss'",
            "'uss' is not an option of the decision 'possession' (did you mean 'us'?); "
            "expected one of: us, them, loose",
        ),
        ("phase == 'prepare_kickof_us'", "'prep", "is not a referee command (did you mean"),
        ("us.color == 'yelow'", "'yelow'", "'yelow' is not a team colour (did you mean 'yellow'"),
        ("field.name == 'division_c'", "'division_c'", "is not a field name"),
        ("side(ball.pos) == 'lft'", "'lft'", "'lft' is not what side() gives (did you mean 'left"),
        (
            "in_defense_area(ball.pos, side='ourz')",
            "'ourz'",
            "'ourz' is not a value of in_defense_area()'s side (did you mean 'ours'?)",
        ),
    ],
)
def test_strings_compared_with_known_words_are_checked_at_load(
    when: str, word: str, words: str
) -> None:
    text = WORDS.replace("  - name: always\n", f'  - name: always\n    when: "{when}"\n')
    line, col, msg = where(text)
    assert (line, col) == (11, text.splitlines()[10].index(word) + 1) and words in msg, msg


@pytest.mark.parametrize(
    "when",
    [
        "referee in ['halt', 'stop'] and possession != 'loose'",
        "phase == 'normal_start' or us.color == 'blue' or side(ball.pos) == 'right'",
        "referee == none or 'stop' in ['anything', 'goes'] or ball.pos.x == 'x'",
    ],
)
def test_known_words_and_free_strings_load(when: str) -> None:
    parse_playbook(WORDS.replace("  - name: always\n", f'  - name: always\n    when: "{when}"\n'))


# --- messages in a coach's words ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("change", "spot", "words"),
    [
        (  # a key less indented than its neighbours
            ("  idle:     {color", " idle:     {color"),
            (3, 2),
            "this key is not lined up with the lines above it",
        ),
        (  # a key of the situation lined up with its '- '
            ("    tasks:\n", "  tasks:\n"),
            (7, 3),
            "this key is lined up with the '- ' of the list at line 6",
        ),
        (  # a key indented more than the key above it
            ("    tasks:\n", "      tasks:\n"),
            (7, 12),
            "this key is indented more than the key above it",
        ),
        (("    tasks:\n", "\ttasks:\n"), (7, 1), "a tab character"),
        (  # ': ' in a plain value
            ("at: defense_edge(ball.pos, margin=0.2)", "at: defense_edge(ball.pos, margin: 0.2)"),
            (9, 42),
            "a ': ' inside a value: put the whole value in quotes",
        ),
        (("name: always", 'name: "always'), (6, 11), "the quote opened at line 6, column 11"),
    ],
)
def test_yaml_mistakes_are_said_in_a_coachs_words(
    change: tuple[str, str], spot: tuple[int, int], words: str
) -> None:
    line, col, msg = where(MINI.replace(*change))
    assert (line, col) == spot and words in msg, msg
    assert "<block end>" not in msg


def test_an_unquoted_list_in_for_each_gets_the_right_fix() -> None:
    text = MINI.replace(
        "        at: defense_edge(ball.pos, margin=0.2)",
        "        for_each: [them.keeper, ball]\n        at: pos(it)",
    )
    line, col, msg = where(text)
    assert (line, col) == (9, 19)
    assert "must be in quotes" in msg and '"[them.keeper, ball]"' in msg
    assert "(x, y)" not in msg
    # Two plain numbers are not a point there either: a list was meant.
    _, _, msg = where(text.replace("[them.keeper, ball]", "[1, 2]"))
    assert '"[1, 2]"' in msg
    # Brackets inside: YAML itself stumbles; the message still says to quote it.
    _, _, msg = where(text.replace("[them.keeper, ball]", "[them.robots[0], ball]"))
    assert "the '[' opened at line 9, column 19" in msg and "must be in quotes" in msg


def test_a_list_where_a_point_belongs_says_both_fixes() -> None:
    text = MINI.replace("at: defense_edge(ball.pos, margin=0.2)", "at: [ball.pos.x, 0]")
    _, _, msg = where(text)
    assert "a point is (x, y)" in msg and '"[ball.pos.x, 0]"' in msg


def test_an_unclosed_quote_deep_in_the_file_names_the_file_line() -> None:
    filler = "".join(f"  d{i}: {i}\n" for i in range(200))
    text = MINI.replace(
        "idle: idle\n", "idle: idle\ndefine:\n" + filler + '  late: "min(1, \'a)"\n'
    )
    line, col, msg = where(text)
    assert line == 206 and col == len('  late: "min(1, ') + 1
    assert "never closed" in msg and "detected at line" not in msg


def test_equals_for_comparison_in_a_rules_file() -> None:
    text = MINI.replace("  - name: always\n", "  - name: always\n    when: referee = 'stop'\n")
    line, col, msg = where(text)
    assert (line, col) == (7, len("    when: referee ") + 1) and "did you mean '=='" in msg


def test_names_are_short() -> None:
    """Role, task and situation names end up in every frame's result: they are names."""
    line, _, msg = where(MINI.replace("  - name: always", "  - name: " + "a" * 65))
    assert line == 6 and "at most 64" in msg
    parse_playbook(MINI.replace("  - name: always", "  - name: " + "a" * 64))
    _, _, msg = where(MINI.replace("defender", "d" * 65))
    assert "must be a lower-case name" in msg
