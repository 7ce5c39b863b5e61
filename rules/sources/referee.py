"""The game controller's referee state, and what it means for one team.

Referee messages name teams by colour (``DIRECT_FREE_BLUE``) and give the field sides by colour
(``blue_team_on_positive_half``). rolecall speaks from one team's point of view
(``direct_free_us``, we defend negative x): :func:`command_for` and :func:`defends_positive`
translate, given our colour.
"""

from __future__ import annotations

from dataclasses import dataclass

from .ssl_log_pb2 import Referee

COLORS = ("yellow", "blue")
SSL_COMMANDS: tuple[str, ...] = tuple(Referee.Command.keys())
"""The SSL referee command names, e.g. ``BALL_PLACEMENT_YELLOW``."""

_COMMAND_NAMES = {v: k for k, v in Referee.Command.items()}
_STAGE_NAMES = {v: k for k, v in Referee.Stage.items()}

# SSL command (without its colour) -> rolecall referee name stem
_STEMS = {
    "PREPARE_KICKOFF": "prepare_kickoff",
    "PREPARE_PENALTY": "prepare_penalty",
    "DIRECT_FREE": "direct_free",
    "INDIRECT_FREE": "indirect_free",
    "TIMEOUT": "timeout",
    "BALL_PLACEMENT": "ball_placement",
}


@dataclass(frozen=True)
class TeamState:
    """One team's line in the referee message.

    Attributes:
        name: Team name as the game controller has it.
        score: Goals.
        goalkeeper: Robot id of the keeper, or None if not given.
        yellow_cards: Yellow cards received in the match (``yellow_cards``).
        active_yellow_cards: Cards still running (entries of ``yellow_card_times``): each keeps
            one robot off the field.
        red_cards: Red cards.
        max_allowed_bots: Robots the team may have on the field now, if the message says.
    """

    name: str = ""
    score: int = 0
    goalkeeper: int | None = None
    yellow_cards: int = 0
    active_yellow_cards: int = 0
    red_cards: int = 0
    max_allowed_bots: int | None = None

    def allowed_robots(self, max_robots: int) -> int:
        """How many robots the team may field: the message's figure, else the division's
        maximum less running yellow cards and red cards."""
        if self.max_allowed_bots is not None:
            return self.max_allowed_bots
        return max(0, max_robots - self.active_yellow_cards - self.red_cards)


@dataclass(frozen=True)
class RefereeState:
    """What the referee said, in the game controller's terms (colours, vision coordinates).

    Attributes:
        command: SSL command name, e.g. ``DIRECT_FREE_BLUE``.
        command_counter: Increases with every new command.
        stage: SSL stage name, e.g. ``NORMAL_FIRST_HALF``.
        yellow: The yellow team.
        blue: The blue team.
        blue_on_positive_half: Whether blue defends the goal at positive x; None if not sent.
        designated_position: The ball-placement (or free-kick) point in metres, vision
            coordinates, or None.
    """

    command: str
    command_counter: int
    stage: str
    yellow: TeamState
    blue: TeamState
    blue_on_positive_half: bool | None = None
    designated_position: tuple[float, float] | None = None

    def team(self, color: str) -> TeamState:
        return self.yellow if color == "yellow" else self.blue


def _team(info: Referee.TeamInfo, active: int | None) -> TeamState:
    return TeamState(
        name=info.name,
        score=info.score,
        goalkeeper=info.goalkeeper if info.HasField("goalkeeper") else None,
        yellow_cards=info.yellow_cards,
        active_yellow_cards=len(info.yellow_card_times) if active is None else active,
        red_cards=info.red_cards,
        max_allowed_bots=info.max_allowed_bots if info.HasField("max_allowed_bots") else None,
    )


def referee_state(msg: Referee, *, active_cards: tuple[int, int] | None = None) -> RefereeState:
    """The state a (checked, see ``messages.parse_referee``) referee message gives.

    Args:
        msg: The message.
        active_cards: Running yellow cards of (yellow, blue), if the message's
            ``yellow_card_times`` were already cleared (default: counted from them).
    """
    pos = None
    if msg.HasField("designated_position"):
        pos = (msg.designated_position.x / 1000.0, msg.designated_position.y / 1000.0)
    return RefereeState(
        command=_COMMAND_NAMES.get(msg.command, "HALT"),
        command_counter=msg.command_counter,
        stage=_STAGE_NAMES.get(msg.stage, "NORMAL_FIRST_HALF"),
        yellow=_team(msg.yellow, None if active_cards is None else active_cards[0]),
        blue=_team(msg.blue, None if active_cards is None else active_cards[1]),
        blue_on_positive_half=(
            msg.blue_team_on_positive_half if msg.HasField("blue_team_on_positive_half") else None
        ),
        designated_position=pos,
    )


def command_for(command: str, us: str) -> str:
    """The SSL command ``command`` as a rolecall referee name for the team of colour ``us``.

    ``GOAL_YELLOW``/``GOAL_BLUE`` (deprecated: the game stops after a goal) read as ``stop``.

    Example:
        >>> command_for("DIRECT_FREE_BLUE", "yellow")
        'direct_free_them'
    """
    if command.startswith("GOAL_"):
        return "stop"
    for suffix in ("_YELLOW", "_BLUE"):
        if command.endswith(suffix):
            stem = _STEMS.get(command[: -len(suffix)])
            if stem is None:
                break
            return f"{stem}_{'us' if suffix[1:].lower() == us else 'them'}"
    simple = command.lower()
    if simple in ("halt", "stop", "normal_start", "force_start"):
        return simple
    return "halt"


def defends_positive(color: str, state: RefereeState | None) -> bool:
    """Whether the team of ``color`` defends the goal at positive x (vision coordinates).

    Without a referee message that says so (``blue_team_on_positive_half``), yellow is taken to
    defend negative x.
    """
    blue_positive = True
    if state is not None and state.blue_on_positive_half is not None:
        blue_positive = state.blue_on_positive_half
    return blue_positive if color == "blue" else not blue_positive


def other(color: str) -> str:
    return "blue" if color == "yellow" else "yellow"
