"""A sequence's ``rate:``: the frames per second its expectations were decided at."""

from __future__ import annotations

import pytest
from rolecall.rules import RuleError
from rolecall.rules.scenario import parse_scenario

SEQ = """rate: {rate}
field: division_b
frames:
  - t: 0
    referee: stop
    us: {{color: yellow, keeper: 0, robots: {{0: [-4, 0], 1: [-1, 1]}}}}
    them: {{color: blue, robots: {{0: [4, 0]}}}}
    ball: [0, 0]
  - t: 1
    ball: [0.5, 0]
"""


def test_a_sequence_keeps_its_rate() -> None:
    assert parse_scenario(SEQ.format(rate=20)).rate == 20.0
    assert parse_scenario(SEQ.format(rate=20).replace("rate: 20\n", "")).rate is None


@pytest.mark.parametrize("rate", ["0", "-5", "1e9"])
def test_a_rate_that_is_no_frame_rate_is_an_error_at_its_place(rate: str) -> None:
    with pytest.raises(RuleError) as err:
        parse_scenario(SEQ.format(rate=rate), filename="s.yaml")
    assert "rate must be" in err.value.message and err.value.location.line == 1


def test_a_single_world_has_no_rate() -> None:
    text = "rate: 20\nreferee: stop\nus: {robots: {1: [0, 0]}}\nball: [1, 1]\n"
    with pytest.raises(RuleError) as err:
        parse_scenario(text, filename="w.yaml")
    assert "rate: is for a sequence" in err.value.message and err.value.location.line == 1
