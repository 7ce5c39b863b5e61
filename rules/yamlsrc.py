"""YAML loaded safely, with the file, line and column of every value kept.

PyYAML's safe composer gives nodes with marks; this module turns them into small wrappers
(:class:`YMap`, :class:`YSeq`, :class:`YScalar`) so that every error a coach sees can point at
the place in the file. Duplicate keys, which PyYAML silently accepts, are errors here.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import yaml

from .errors import Location, RuleError, did_you_mean


@dataclass
class YNode:
    """A YAML value with the place it starts at."""

    loc: Location

    def plain(self) -> Any:
        """The value as plain Python data (dicts, lists, scalars)."""
        raise NotImplementedError

    def kind(self) -> str:
        raise NotImplementedError


@dataclass
class YScalar(YNode):
    value: Any
    style: str | None = None
    text_loc: Location | None = None
    """Where the scalar's text itself starts (after a quote, or on the line after ``|``)."""
    raw: str | None = None
    """For a plain scalar over several lines or a ``|``/``>`` block: its source lines as in the
    file (indentation kept), so positions inside it can be mapped back to line and column."""
    raw_loc: Location | None = None
    """Where ``raw`` starts."""

    def plain(self) -> Any:
        return self.value

    def kind(self) -> str:
        if self.value is None:
            return "nothing"
        if isinstance(self.value, bool):
            return "true/false"
        if isinstance(self.value, int | float):
            return "a number"
        return "text"


@dataclass
class YSeq(YNode):
    items: list[YNode]

    def plain(self) -> list[Any]:
        return [i.plain() for i in self.items]

    def kind(self) -> str:
        return "a list"

    def __iter__(self) -> Iterator[YNode]:
        return iter(self.items)

    def __len__(self) -> int:
        return len(self.items)


@dataclass
class YMap(YNode):
    entries: dict[Any, tuple[YScalar, YNode]]
    """key value -> (key node, value node), in file order."""

    def plain(self) -> dict[Any, Any]:
        return {k: v.plain() for k, (_, v) in self.entries.items()}

    def kind(self) -> str:
        return "a mapping"

    def get(self, key: str) -> YNode | None:
        entry = self.entries.get(key)
        return None if entry is None else entry[1]

    def at(self, key: str) -> YNode:
        """The value of a key known to be present (check with ``in`` first)."""
        return self.entries[key][1]

    def key_loc(self, key: Any) -> Location:
        return self.entries[key][0].loc

    def __contains__(self, key: object) -> bool:
        return key in self.entries

    def items(self) -> Iterator[tuple[Any, YNode]]:
        for k, (_, v) in self.entries.items():
            yield k, v

    def check_keys(self, allowed: set[str] | frozenset[str], *, what: str) -> None:
        """Raises RuleError at the first key not in ``allowed``, suggesting the closest one."""
        for key, (knode, _) in self.entries.items():
            if key not in allowed:
                raise RuleError(
                    f"unknown key {key!r} in {what}{suggest(str(key), allowed)}; "
                    f"expected one of: {', '.join(sorted(allowed))}",
                    knode.loc,
                )


suggest = did_you_mean
"""`` (did you mean 'x'?)`` for the closest known name, or an empty string."""


def _loc(filename: str, mark: Any) -> Location:
    return Location(filename, mark.line + 1, mark.column + 1)


def _text_loc(filename: str, node: yaml.ScalarNode, lines: list[str]) -> Location:
    start = node.start_mark
    if node.style in ("'", '"'):
        return Location(filename, start.line + 1, start.column + 2)
    if node.style in ("|", ">"):
        line = start.line + 1
        if line < len(lines):
            text = lines[line]
            return Location(filename, line + 1, len(text) - len(text.lstrip()) + 1)
    return _loc(filename, start)


def _raw_source(
    filename: str, node: yaml.ScalarNode, lines: list[str]
) -> tuple[str | None, Location | None]:
    start, end = node.start_mark, node.end_mark
    if node.style in ("|", ">"):
        body = lines[start.line + 1 : end.line + (1 if end.column else 0)]
        while body and not body[-1].strip():
            body.pop()
        if not body:
            return None, None
        return "\n".join(body), Location(filename, start.line + 2, 1)
    if node.style is None and end.line > start.line:
        body = [lines[start.line][start.column :]]
        body += lines[start.line + 1 : end.line]
        body.append(lines[end.line][: end.column])
        return "\n".join(body), _loc(filename, start)
    return None, None


def parse_yaml(text: str, *, filename: str) -> YNode | None:
    """Parses one YAML document safely into located nodes.

    Args:
        text: The YAML text.
        filename: Name used in error locations.

    Returns:
        The root node, or None for an empty document.

    Raises:
        RuleError: Broken YAML, anchors/aliases-bombs, duplicate keys, non-scalar keys.
    """
    loader: _Loader | None = None
    try:
        loader = _Loader(text)
        loader.filename = filename
        root = loader.get_single_node()
        lines = text.splitlines()
        if root is None:
            return None
        return _convert(root, loader, filename, lines, depth=0, budget=[_MAX_NODES])
    except yaml.MarkedYAMLError as exc:
        what, mark = _explain(exc, text.splitlines())
        raise RuleError(
            f"YAML syntax error: {what}", None if mark is None else _loc(filename, mark)
        ) from None
    except yaml.reader.ReaderError as exc:  # a control character, e.g. pasted from a PDF
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        char = exc.character if isinstance(exc.character, int) else ord(exc.character)
        raise RuleError(
            f"the file holds a control character YAML does not allow (U+{char:04X}); delete it",
            Location(filename, line, column),
        ) from None
    except RecursionError:
        raise RuleError("YAML nested too deeply", Location(filename, 1, 1)) from None
    except yaml.YAMLError as exc:
        raise RuleError(f"YAML error: {exc}", Location(filename, 1, 1)) from None
    finally:
        if loader is not None:
            loader.dispose()


_KEY_START = re.compile(r"^\s*(- +)?[^\s:#'\"][^:#]*$")


def _explain(exc: yaml.MarkedYAMLError, lines: list[str]) -> tuple[str, Any]:
    """What a YAML syntax error means in a coach's words, and the mark to point at."""
    problem = exc.problem or "broken YAML"
    mark, context = exc.problem_mark, exc.context_mark
    if mark is None:
        return problem, context
    line = lines[mark.line] if mark.line < len(lines) else ""
    if problem.startswith("expected <block end>"):
        what = "list item ('- ')" if "sequence" in problem or "'-'" in problem else "key"
        if what == "key" and "collection" in (exc.context or "") and context is not None:
            return (
                f"this key is lined up with the '- ' of the list at line {context.line + 1}, "
                "not with the keys of its item: indent it like the key after the '- ' to "
                "belong to that item (or less, to end the list)",
                mark,
            )
        where = ""
        if context is not None:
            where = (
                f" (the block it should belong to starts at line {context.line + 1}, "
                f"column {context.column + 1})"
            )
        return (
            f"this {what} is not lined up with the lines above it{where}: it is probably "
            "mis-indented, here or on the line above; keys of one mapping, and the '- ' of "
            "one list, must start in the same column",
            mark,
        )
    if problem.startswith("mapping values are not allowed"):
        if _KEY_START.match(line[: mark.column]):
            return (
                "this key is indented more than the key above it, so YAML reads it as part of "
                "the value above; indent it like the key above (or, if it belongs to that "
                "value, put that value in quotes)",
                mark,
            )
        return (
            "a ': ' inside a value: put the whole value in quotes, e.g. "
            "when: \"possession == 'us'\"",
            mark,
        )
    if "found character '\\t'" in problem or "found character '\t'" in problem:
        return "a tab character: YAML indents with spaces only", mark
    if (exc.context or "").startswith("while scanning a quoted scalar") and context is not None:
        return (
            f"the quote opened at line {context.line + 1}, column {context.column + 1} is never "
            "closed",
            context,
        )
    if (exc.context or "").startswith("while parsing a flow") and context is not None:
        bracket = "[" if "sequence" in (exc.context or "") else "{"
        return (
            f"the '{bracket}' opened at line {context.line + 1}, column {context.column + 1} is "
            "not closed, or a ',' is missing before this; an expression that starts with "
            f"'{bracket}' must be in quotes",
            mark,
        )
    if exc.context:
        problem = f"{problem} ({exc.context})"
    return problem, mark


class _Loader(yaml.SafeLoader):
    """The safe loader, refusing every explicit tag, reading ``5e-2`` and ``1e3`` as numbers
    (YAML 1.2 style) and dates as text.

    The safe loader already refuses ``!!python/...`` tags on scalars, but it silently ignores
    them on lists and mappings; here any ``!tag`` is an error where it is written.
    """

    filename = "<yaml>"

    def _refuse_tag(self) -> None:
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag not in (None, "!"):
            raise RuleError(
                f"YAML tags like {tag!r} are not allowed in rolecall files; write plain "
                "values (quote text that starts with '!')",
                _loc(self.filename, event.start_mark),
            )

    def compose_scalar_node(self, anchor: Any) -> yaml.ScalarNode:
        self._refuse_tag()
        return super().compose_scalar_node(anchor)

    def compose_sequence_node(self, anchor: Any) -> yaml.SequenceNode:
        self._refuse_tag()
        return super().compose_sequence_node(anchor)

    def compose_mapping_node(self, anchor: Any) -> yaml.MappingNode:
        self._refuse_tag()
        return super().compose_mapping_node(anchor)


# Dates stay text: ``name: 2024-05-01`` is a name, not a datetime.
_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:timestamp"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}

_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


_MAX_DEPTH = 64
_MAX_NODES = 200_000


def _convert(
    node: yaml.Node,
    loader: _Loader,
    filename: str,
    lines: list[str],
    depth: int,
    budget: list[int],
) -> YNode:
    loc = _loc(filename, node.start_mark)
    budget[0] -= 1
    if budget[0] < 0:
        raise RuleError(
            f"YAML document too large (more than {_MAX_NODES} values, aliases expanded)", loc
        )
    if depth > _MAX_DEPTH:
        raise RuleError("YAML nested too deeply", loc)
    if isinstance(node, yaml.ScalarNode):
        try:
            value = loader.construct_object(node, deep=True)
        except yaml.constructor.ConstructorError as exc:
            raise RuleError(f"cannot read value: {exc.problem}", loc) from None
        except (ValueError, OverflowError):  # e.g. an integer of more than 4,300 digits
            raise RuleError(
                f"cannot read this number ({len(node.value):,} characters long); numbers in "
                "rolecall files are metres, seconds or counts: write a reasonable one",
                loc,
            ) from None
        raw, raw_loc = _raw_source(filename, node, lines)
        return YScalar(loc, value, node.style, _text_loc(filename, node, lines), raw, raw_loc)
    if isinstance(node, yaml.SequenceNode):
        return YSeq(
            loc, [_convert(i, loader, filename, lines, depth + 1, budget) for i in node.value]
        )
    if isinstance(node, yaml.MappingNode):
        entries: dict[Any, tuple[YScalar, YNode]] = {}
        for knode, vnode in node.value:
            if knode.tag == "tag:yaml.org,2002:merge":
                raise RuleError(
                    "YAML merge keys (<<) are not supported; write the keys out",
                    _loc(filename, knode.start_mark),
                )
            key = _convert(knode, loader, filename, lines, depth + 1, budget)
            if not isinstance(key, YScalar) or isinstance(key.value, float | list | dict):
                raise RuleError("mapping keys must be plain names or numbers", key.loc)
            if key.value in entries:
                first = entries[key.value][0].loc
                raise RuleError(
                    f"duplicate key {key.value!r} (first given at line {first.line})", key.loc
                )
            entries[key.value] = (key, _convert(vnode, loader, filename, lines, depth + 1, budget))
        return YMap(loc, entries)
    raise RuleError("unsupported YAML node", loc)  # pragma: no cover - composer yields only these


def expect_map(node: YNode | None, what: str, where: Location) -> YMap:
    """``node`` as a mapping, or a RuleError saying ``what`` should be a mapping."""
    if isinstance(node, YMap):
        return node
    got = "nothing" if node is None else node.kind()
    raise RuleError(f"{what} must be a mapping, got {got}", node.loc if node else where)


def expect_seq(node: YNode | None, what: str, where: Location) -> YSeq:
    if isinstance(node, YSeq):
        return node
    got = "nothing" if node is None else node.kind()
    raise RuleError(f"{what} must be a list, got {got}", node.loc if node else where)


SANE = 1000.0
"""The largest magnitude of a coordinate, size, speed or margin in a file: 1 km (1 km/s)."""


def expect_number(
    node: YNode | None,
    what: str,
    where: Location,
    *,
    finite: bool = True,
    limit: float | None = None,
) -> float:
    """A real number, rejecting NaN/inf (``.nan`` in YAML) and booleans with a located error.

    Args:
        node: The value.
        what: What it is, for the message.
        where: Where to point when the value is missing.
        finite: Refuse NaN and infinities.
        limit: Refuse numbers whose magnitude is above it (e.g. :data:`SANE`).
    """
    if (
        isinstance(node, YScalar)
        and isinstance(node.value, int | float)
        and not isinstance(node.value, bool)
    ):
        try:
            v = float(node.value)
        except OverflowError:  # an integer beyond any float
            v = math.inf if node.value > 0 else -math.inf
        if finite and not math.isfinite(v):
            raise RuleError(f"{what} must be a finite number, got {_short(node.value)}", node.loc)
        if limit is not None and abs(v) > limit:
            raise RuleError(
                f"{what} must be between -{limit:g} and {limit:g}, got {_short(node.value)}",
                node.loc,
            )
        return v
    got = "nothing" if node is None else node.kind()
    raise RuleError(f"{what} must be a number, got {got}", node.loc if node else where)


def _short(value: Any) -> str:
    """A number as text for a message, shortened when it is huge."""
    if isinstance(value, int) and abs(value) >= 10**30:
        digits = len(str(abs(value)))  # below the 4,300-digit limit: the loader read it
        return f"a number of {digits:,} digits"
    text = repr(value)
    return text if len(text) <= 30 else text[:27] + "..."


def expect_str(node: YNode | None, what: str, where: Location) -> str:
    if isinstance(node, YScalar) and isinstance(node.value, str):
        return node.value
    got = "nothing" if node is None else node.kind()
    raise RuleError(f"{what} must be text, got {got}", node.loc if node else where)
