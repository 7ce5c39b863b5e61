"""What each library function's parameters take, so that a literal of the wrong kind is a load
error (``dist('(1, 2)', ball)``, ``toward(a, b, '0.5')``), with a hint when it is an expression
in quotes (``remove the inner quotes``).

Only literals and values known at load (constant folding) are checked here; the functions
check every value again when they run (:mod:`rules.expr.library`).
"""

from __future__ import annotations

import ast

from ..geometry import Vec
from .library import is_number, show

NUMBER, POINT, VEC, LIST, TEXT = "number", "point", "vec", "list", "text"

KINDS: dict[str, dict[str, str]] = {
    "abs": {"x": NUMBER},
    "sum": {"list": LIST},
    "sqrt": {"x": NUMBER},
    "sign": {"x": NUMBER},
    "clamp": {"x": NUMBER, "lo": NUMBER, "hi": NUMBER},
    "round": {"x": NUMBER, "digits": NUMBER},
    "floor": {"x": NUMBER},
    "ceil": {"x": NUMBER},
    "sin": {"rad": NUMBER},
    "cos": {"rad": NUMBER},
    "atan2": {"y": NUMBER, "x": NUMBER},
    "deg": {"rad": NUMBER},
    "rad": {"deg": NUMBER},
    "sorted": {"list": LIST},
    "filter": {"list": LIST},
    "count": {"list": LIST},
    "any": {"list": LIST},
    "all": {"list": LIST},
    "map": {"list": LIST},
    "first": {"list": LIST},
    "range": {"n": NUMBER},
    "vec": {"x": NUMBER, "y": NUMBER},
    "dist": {"a": POINT, "b": POINT},
    "norm": {"v": VEC},
    "unit": {"v": VEC},
    "dot": {"a": VEC, "b": VEC},
    "cross": {"a": VEC, "b": VEC},
    "angle": {"v": VEC},
    "rotate": {"v": VEC, "rad": NUMBER},
    "lerp": {"t": NUMBER},
    "toward": {"a": POINT, "b": POINT, "d": NUMBER},
    "midpoint": {"a": POINT, "b": POINT},
    "nearest": {"items": LIST, "point": POINT},
    "pos": {"x": POINT},
    "in_field": {"p": POINT, "margin": NUMBER},
    "clamp_field": {"p": POINT, "margin": NUMBER},
    "in_defense_area": {"p": POINT, "side": TEXT, "margin": NUMBER},
    "defense_edge": {"p": POINT, "margin": NUMBER, "side": TEXT},
    "project": {"p": POINT, "a": POINT, "b": POINT},
    "mirror_y": {"p": POINT},
    "side": {"p": POINT},
    "circle": {"center": POINT, "radius": NUMBER},
    "corridor": {"a": POINT, "b": POINT, "width": NUMBER},
    "defense_area": {"side": TEXT, "margin": NUMBER},
    "goal": {"side": TEXT, "margin": NUMBER},
    "half_plane": {"point": POINT, "normal": VEC},
    "off_field": {"margin": NUMBER},
    "outside": {"p": POINT},
    "spread": {"points": LIST, "gap": NUMBER},
    "defense_line": {"p": POINT, "offset": NUMBER, "margin": NUMBER},
    "index_of": {"list": LIST},
}
"""Function -> parameter -> what it takes (parameters not listed take several kinds)."""

_WORDS = {
    NUMBER: "a number",
    POINT: "a point (Vec, robot or ball)",
    VEC: "a Vec",
    LIST: "a list",
    TEXT: "a string",
}


def fits(kind: str, value: object) -> bool:
    """Whether a value known at load is of ``kind``."""
    if kind == NUMBER:
        return is_number(value)
    if kind in (POINT, VEC):
        return isinstance(value, Vec)
    if kind == LIST:
        return isinstance(value, list)
    return isinstance(value, str)


def quotes_hint(value: object) -> str:
    """`` (remove the inner quotes: ball.pos)`` when ``value`` is a string that reads as an
    expression (a number, a point, a name), else an empty string."""
    if not isinstance(value, str):
        return ""
    text = value.strip()
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        return ""
    if isinstance(tree.body, ast.Constant) and isinstance(tree.body.value, str):
        return ""
    return f" (remove the inner quotes: {text})"


def mismatch(function: str, param: str, value: object) -> str | None:
    """The load error for a literal ``value`` given to ``function``'s ``param``, or None."""
    kind = KINDS.get(function, {}).get(param)
    if kind is None or fits(kind, value):
        return None
    got = f"got {show(value)}{quotes_hint(value)}"
    return f"{function}(): expected {_WORDS[kind]} for '{param}', {got}"


def value_mismatch(what: str, kind: str, value: object) -> str | None:
    """The load error for a key (``at:``, ``for_each:``) whose whole value is known at load and
    is not of ``kind``, or None."""
    if fits(kind, value):
        return None
    if kind == POINT and isinstance(value, list):
        return f"{what} must be {_WORDS[kind]}, got {show(value)}; a point is (x, y)"
    return f"{what} must be {_WORDS[kind]}, got {show(value)}{quotes_hint(value)}"
