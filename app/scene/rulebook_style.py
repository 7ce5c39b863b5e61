"""Which of the rulebook's zones the board shows, and the colours it shows them in (pure).

Shared by the drawing (:mod:`.rulebook_layer`) and the panel's text (:mod:`.rulebook_readout`),
which names the zones drawn and marks violations in the colour the board rings them with.
"""

from __future__ import annotations

from collections.abc import Iterable

from ...rules.sslrules.rulebook import Zone

RGB = tuple[int, int, int]

ZONE_RGB: RGB = (255, 226, 140)
"""The zones' colour: a pale amber, apart from every role colour and from the white lines."""
VIOLATION_RGB: RGB = (255, 36, 36)
"""Red, brighter than the ball handler's ``#d62728``."""
VIOLATION_HEX = "#{:02x}{:02x}{:02x}".format(*VIOLATION_RGB)
SKIPPED = frozenset({"halt", "goal"})
"""Rules whose zones are not drawn: halt's are each robot's own place (under the robot), and a
goal is drawn by the field."""


def drawn_zones(zones: Iterable[Zone]) -> list[Zone]:
    """The zones the board draws, each rule's region once (see :data:`SKIPPED`)."""
    out: list[Zone] = []
    seen: set[tuple[str, object]] = set()
    for z in zones:
        if z.rule in SKIPPED or z.robot is not None:
            continue
        key = (z.rule, z.area)
        if key not in seen:
            seen.add(key)
            out.append(z)
    return out


__all__ = ["SKIPPED", "VIOLATION_HEX", "VIOLATION_RGB", "ZONE_RGB", "drawn_zones"]
