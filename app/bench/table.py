"""A benchmark table as data: what both ``rolecall bench`` and ``rolecall bench --json`` print.

Every bench module builds :class:`Table` objects (a title, the unit of each column, a list of rows
of named numbers, footnotes) and prints its text from them, so the text and the JSON can never
disagree. A new row is one more dict in ``rows``; a new column is one more key in ``units`` and in
the rows.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field

Cell = float | int | str | bool | None
"""A cell: a number (``None`` = not applicable or not finite), a label or a flag."""


@dataclass
class Table:
    """One benchmark table.

    Attributes:
        title: What the table measures (its first printed line).
        units: Column name to its unit (``"µs"``, ``"x"`` for ratios, ``"s"``, ``""`` for labels
            and counts), in the order the columns print.
        rows: One dict per row, keyed by column name.
        notes: Footnotes printed under the table.
    """

    title: str
    units: dict[str, str]
    rows: list[dict[str, Cell]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add(self, cells: Mapping[str, Cell]) -> None:
        """Append a row (column name to cell); every column must be in :attr:`units`."""
        unknown = set(cells) - set(self.units)
        if unknown:
            raise KeyError(f"columns not in the table {self.title!r}: {sorted(unknown)}")
        self.rows.append({k: _finite(v) for k, v in cells.items()})

    def as_dict(self) -> dict[str, object]:
        """The table as JSON-ready data (no NaN or infinity: those are ``None``)."""
        return {
            "title": self.title,
            "units": dict(self.units),
            "rows": [dict(r) for r in self.rows],
            "notes": list(self.notes),
        }


def _finite(v: Cell) -> Cell:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def to_json(tables: Mapping[str, Table]) -> str:
    """One JSON object with a key per table (strict JSON: no NaN, no Infinity)."""
    return json.dumps({k: t.as_dict() for k, t in tables.items()}, indent=2, allow_nan=False)


def print_tables(
    tables: Mapping[str, Table],
    formats: Mapping[str, Callable[[Table], str]],
    *,
    as_json: bool,
) -> int:
    """A bench module's output: ``tables`` as JSON, or each named table as its text (in the
    order of ``formats``, a blank line between two). Returns the exit status (0)."""
    if as_json:
        print(to_json(tables))
        return 0
    print("\n\n".join(fmt(tables[name]) for name, fmt in formats.items()))
    return 0


Format = str | Callable[[Mapping[str, Cell]], str]
"""How a column prints: a format spec for its number (``".2f"``) or a function of the whole row."""


def header(name: str, unit: str) -> str:
    """A column's printed heading: its name, and its unit unless that is a ratio or a count."""
    return name if unit in ("", "x", "%") else f"{name} {unit}"


def cell_text(value: Cell, spec: str = ".0f") -> str:
    """A cell as text: ``n/a`` for ``None``, numbers by ``spec``, labels as they are."""
    if value is None:
        return "n/a"
    if isinstance(value, bool | str):
        return str(value)
    if isinstance(value, int) and not spec:
        return str(value)
    return format(value, spec)


def parse_cell(text: str) -> Cell:
    """A cell measured as text, as a number (``"25.1x"`` → 25.1, ``"120"`` → 120, ``""`` → None)."""
    core = text.removesuffix("x")
    if not core:
        return None
    for kind in (int, float):
        try:
            return kind(core)
        except ValueError:
            pass
    return text


def as_measured(name: str, suffix: str = "") -> Format:
    """A column that prints its number as :func:`parse_cell` read it (and ``suffix``)."""

    def fmt(row: Mapping[str, Cell]) -> str:
        v = row.get(name)
        return "" if v is None else f"{v}{suffix}"

    return fmt


def as_measured_all(units: Mapping[str, str]) -> dict[str, Format]:
    """:func:`as_measured` for every column, ratios (unit ``x``) with their ``x``."""
    return {n: as_measured(n, "x" if u == "x" else "") for n, u in units.items()}


def render(
    table: Table, formats: Mapping[str, Format] | None = None, *, hide: Collection[str] = ()
) -> str:
    """The table as aligned text: the title, the headings, a line per row, the notes.

    The first column is left-aligned (the row's label), the others right-aligned; the columns in
    ``hide`` are data for the other columns' formats (and the JSON), not printed.
    """
    formats = formats or {}
    names = [n for n in table.units if n not in hide]
    head = [header(n, table.units[n]) for n in names]
    body = []
    for row in table.rows:
        line = []
        for n in names:
            f = formats.get(n, ".0f")
            line.append(f(row) if callable(f) else cell_text(row.get(n), f))
        body.append(line)
    widths = [max(len(r[i]) for r in [head, *body]) for i in range(len(names))]

    def join(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    lines = [table.title] if table.title else []
    lines += [join(head), *(join(r) for r in body), *table.notes]
    return "\n".join(lines)
