"""TIGERs Mannheim's Sumatra snapshots as rolecall scenarios and tests (``import-snapshot``).

Reading a snapshot's JSON into a world is :mod:`rolecall.rules.sources.sumatra` (world and
geometry only, hostile JSON refused before it is parsed); here the world becomes a scenario
file, with an ``expect:`` that pins what the rules decide (:mod:`.expectations`) when a playbook
is given. A file is never written that ``rolecall check`` would refuse: the text is read back
as a scenario first. :func:`import_snapshot` is ``rolecall import-snapshot``; the board's upload
calls :func:`scenario_from_snapshot` on a ``.json`` file (:func:`is_snapshot` tells one apart).
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import Location, RuleError, read_source
from ..planner import Planner
from ..playbook import Playbook
from ..scenario import Scenario, dump_scenario, parse_scenario
from ..sources import sumatra
from ..sources.sumatra import SIDES, is_snapshot
from ..world import FieldGeometry, World
from .expectations import expectation


def parse_snapshot(
    text: str,
    *,
    filename: str = "<snapshot>",
    us: str = "yellow",
    field: str | FieldGeometry = "division_a",
    yellow_defends: str = "auto",
) -> World:
    """The world a Sumatra snapshot describes (:func:`.sumatra.parse_snapshot`), seen from the
    team of colour ``us``.

    Raises:
        RuleError: Hostile, not JSON, not a snapshot, or a value that is not what it should be
            (file, line and column, and the JSON path, e.g. ``bots[3].obj.pos``).
    """
    try:
        return sumatra.parse_snapshot(text, us=us, field=field, yellow_defends=yellow_defends)
    except sumatra.SnapshotError as exc:
        raise RuleError(exc.message, Location(filename, exc.line, exc.column)) from None
    except ValueError as exc:
        raise RuleError(str(exc), Location(filename, 1, 1)) from None


def snapshot_text(
    world: World,
    *,
    name: str,
    playbook: Playbook | None = None,
    team: str = "us",
) -> str:
    """The scenario file for a snapshot's world; with ``playbook``, an ``expect:`` that pins
    what the rules decide (computed on the file as written, positions rounded to mm)."""
    text = dump_scenario(world, name=name)
    try:  # what check would refuse is never written (a bound a world holds and a file does not)
        parsed = parse_scenario(text, filename=name)
    except RuleError as exc:
        raise RuleError(
            f"the snapshot makes a scenario rolecall cannot read back: {exc.message}",
            Location(name, 1, 1),
        ) from None
    if playbook is None:
        return text
    frame = Planner(playbook, team=team).step(parsed.world)
    return dump_scenario(parsed.world, name=name, expect=expectation(frame, team=team))


def scenario_from_snapshot(
    text: str,
    *,
    filename: str = "<snapshot>",
    us: str = "yellow",
    field: str = "division_a",
    yellow_defends: str = "auto",
) -> Scenario:
    """A snapshot as a :class:`Scenario` (what the board's upload loads), via its file text."""
    world = parse_snapshot(
        text, filename=filename, us=us, field=field, yellow_defends=yellow_defends
    )
    name = f"Sumatra snapshot {Path(filename).name}"
    return parse_scenario(snapshot_text(world, name=name), filename=filename)


def import_snapshot(
    path: str | os.PathLike[str],
    *,
    us: str = "yellow",
    field: str = "division_a",
    yellow_defends: str = "auto",
    playbook: Playbook | None = None,
    team: str = "us",
) -> str:
    """``rolecall import-snapshot``: the scenario file text for the snapshot at ``path``.

    Raises:
        RuleError: Unreadable, not a snapshot, or a bad value (file and JSON path named).
    """
    p = Path(path)
    text = read_source(path, "snapshot")
    world = parse_snapshot(
        text, filename=str(path), us=us, field=field, yellow_defends=yellow_defends
    )
    return snapshot_text(world, name=f"Sumatra snapshot {p.name}", playbook=playbook, team=team)


__all__ = [
    "SIDES",
    "import_snapshot",
    "is_snapshot",
    "parse_snapshot",
    "scenario_from_snapshot",
    "snapshot_text",
]
