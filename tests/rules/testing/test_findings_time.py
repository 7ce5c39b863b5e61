"""Keyframes named by their time; a stepped check says when a switch or hold happened between
keyframes (issue 19, item 5)."""

from __future__ import annotations

from pathlib import Path

from tests.conftest import ROOT
from tests.support import rolecall

SEQ = ROOT / "static" / "scenarios" / "fig6_sequence.yaml"
SECOND = "roles: {0: keeper, 1: ball_handler, 2: marker, 3: defender, 4: clearer, 5: defender}}"
THIRD = (
    "expect: {situation: attack, tasks: {ball_handler: 1, defender: 2, marker: 1, supporter: 1}, "
    "roles: {0: keeper, 1: ball_handler, 2: supporter, 3: defender, 4: marker, 5: defender}}"
)


def _sequence(tmp_path: Path) -> None:
    text = SEQ.read_text()
    assert SECOND in text and THIRD in text
    text = text.replace(SECOND, SECOND[:-1] + ", switched: false}", 1)
    text = text.replace(THIRD, "expect: {situation: attack, switched: true}")
    (tmp_path / "seq.yaml").write_text(text)


def test_check_names_a_failing_keyframe_by_its_time(tmp_path: Path) -> None:
    _sequence(tmp_path)
    r = rolecall("check", "seq.yaml", cwd=tmp_path)
    assert r.stdout.splitlines() == [
        "seq.yaml:24:190: switched: expected false, but the roles switched to the optimum  "
        "[seq.yaml[t=1.5 s]]",
        "5 passed, 1 failed",
    ]


def test_a_stepped_check_says_when_the_roles_switched_between_keyframes(tmp_path: Path) -> None:
    _sequence(tmp_path)
    r = rolecall("check", "--step", "0.1", "seq.yaml", cwd=tmp_path)
    assert r.stdout.splitlines()[0] == (
        "seq.yaml:31:33: switched: expected true, but the roles were steady, not switched "
        "(between the keyframes the roles switched at t=2.3, 2.9 s and were held at "
        "t=2.5 to 2.8 s)  [seq.yaml[t=3 s]]"
    )


def test_analyze_names_keyframes_by_their_time() -> None:
    r = rolecall("analyze", str(SEQ), cwd=ROOT)
    heads = [ln.split(":")[0] for ln in r.stdout.splitlines() if ln.startswith("t=")]
    assert heads == ["t=0 s", "t=1.5 s", "t=3 s", "t=4.5 s", "t=6 s", "t=7.5 s"]
