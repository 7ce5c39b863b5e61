"""Playbooks: the coach's rules file, loaded, checked and compiled once.

The format is documented in ``rules/README.md``. Loading checks everything that can be checked
without a world (keys, role names, colours, expression syntax and names, cycles between
definitions) and reports the first problem with its file, line and column.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

from ..assign import TIEBREAKS
from .errors import Location, PointSource, RuleError, read_source
from .expr import Expr, compile_expr
from .expr.budget import ITEM_STEPS, Budget
from .expr.library import show
from .expr.param_types import LIST, POINT, quotes_hint, value_mismatch
from .expr.vocabulary import REFEREE, Vocabulary
from .geometry import Vec
from .motion import MAX_ACCELERATION, MAX_SPEED, MotionLimits
from .sslrules.inplay import PLAY_NAMES
from .world import WORLD_NAMES
from .yamlsrc import (
    SANE,
    YMap,
    YNode,
    YScalar,
    YSeq,
    expect_map,
    expect_number,
    expect_seq,
    expect_str,
    parse_yaml,
    suggest,
)

COST_MODELS = ("distance", "time")
ASSIGNMENT_KEYS = frozenset({"tiebreak", "hysteresis", "cost", "motion"})
MOTION_KEYS = frozenset({"max_speed", "max_acceleration"})
MAX_MARGIN = 1000.0  # hysteresis margins above this (1 km, or 1000 s) are refused
TOP_KEYS = frozenset(
    {"name", "description", "roles", "idle", "keeper", "assignment", "define", "situations"}
    | {"rulebook"}
)
TASK_KEYS = frozenset({"role", "at", "when", "for_each", "key", "name"})
SITUATION_KEYS = frozenset({"name", "when", "tasks", "description"})
_NAME = re.compile(r"^[a-z_][a-z0-9_]{0,63}$")
"""A name in a rules file: lower-case letters, digits and underscores, at most 64 of them."""
_COLOR = re.compile(r"^#[0-9a-fA-F]{6}$")


@dataclass(frozen=True)
class Role:
    """A role: a name, the colour it is drawn in, and a one-line description."""

    name: str
    color: str
    description: str


@dataclass(frozen=True)
class TaskSpec:
    """One task line of a situation (or several, with ``for_each``).

    Attributes:
        name: Base of the task's stable key (the ``name`` given, else the role).
        role: Role name.
        at: Point expression.
        when: Optional condition.
        for_each: Optional list expression; one task per item, ``it`` bound to the item.
        key: Per-item key expression (default: the item's ``id``, else its index).
        loc: Where the task starts in the file.
        source: Where its point comes from (``at:`` and the definitions it reads), which every
            task of a frame and every violation of its point refers to.
    """

    name: str
    role: str
    at: Expr
    when: Expr | None = None
    for_each: Expr | None = None
    key: Expr | None = None
    loc: Location | None = None
    source: PointSource | None = field(default=None, compare=False)

    @cached_property
    def item_steps(self) -> int:
        """The steps of work one item of ``for_each`` costs (``it`` bound, at, when, key)."""
        return ITEM_STEPS + sum(e.size for e in (self.at, self.when, self.key) if e is not None)

    @property
    def exprs(self) -> list[Expr]:
        return [e for e in (self.at, self.when, self.for_each, self.key) if e is not None]


@dataclass(frozen=True)
class Situation:
    """A situation: tried in order; the first whose ``when`` holds decides the tasks."""

    name: str
    when: Expr | None
    tasks: tuple[TaskSpec, ...]
    loc: Location
    description: str = ""

    def __str__(self) -> str:
        return f"situation {self.name!r} (line {self.loc.line})"


@dataclass(frozen=True)
class Definition:
    """A named definition.

    Attributes:
        name: The name expressions use.
        kind: ``value`` (an expression), ``rank`` (a list ordered by a metric, with hysteresis)
            or ``choose`` (one of several options, the lowest score wins, with hysteresis).
        expr: The value expression (``value``) or the list to rank (``rank``).
        by: The metric for ``rank`` (smaller comes first), ``it`` bound to the item.
        options: Option name -> score expression for ``choose``.
        margin: Hysteresis margin in the metric's units.
        loc: Where the definition starts.
    """

    name: str
    kind: str
    loc: Location
    expr: Expr | None = None
    by: Expr | None = None
    options: tuple[tuple[str, Expr], ...] = ()
    margin: float = 0.0

    def __str__(self) -> str:
        return f"definition {self.name!r} (line {self.loc.line})"

    @property
    def exprs(self) -> list[Expr]:
        out = [e for e in (self.expr, self.by) if e is not None]
        return out + [e for _, e in self.options]


@dataclass(frozen=True)
class Playbook:
    """A loaded and compiled rules file.

    Attributes:
        roles: Role name -> Role, in file order.
        idle_role: Role given to robots left without a task.
        keeper_task: The keeper's own task (outside the assignment), if any.
        tiebreak: Assignment tie-break (see ``assign.minimax_assignment``).
        margin: Assignment hysteresis margin, in the cost's unit (metres, or seconds under
            ``cost: time``).
        cost: Assignment cost model: ``distance`` (metres) or ``time`` (seconds to stop on the
            task point, :func:`rules.motion.time_to_reach`).
        motion: Team (``us``, ``them``) -> declared speed and acceleration, for ``time``.
        definitions: Named definitions, in file order.
        situations: Situations, in the order they are tried.
        text: The source text.
        filename: The file name as given.
        legalize: Move every task point to the nearest legal point by the SSL rules (the
            ``rulebook: {legalize: ...}`` key; default true). Violations are reported either way.
    """

    roles: dict[str, Role]
    idle_role: str
    keeper_task: TaskSpec | None
    tiebreak: str
    margin: float
    definitions: tuple[Definition, ...]
    situations: tuple[Situation, ...]
    text: str = ""
    filename: str = "<rules>"
    name: str = ""
    description: str = ""
    legalize: bool = True
    _situation_index: dict[str, Situation] = field(default_factory=dict, repr=False, compare=False)
    cost: str = "distance"
    motion: dict[str, MotionLimits] = field(
        default_factory=lambda: {"us": MotionLimits(), "them": MotionLimits()}
    )

    @property
    def cost_unit(self) -> str:
        """Unit of assignment costs and of ``margin``: ``"m"`` (distance) or ``"s"`` (time)."""
        return "s" if self.cost == "time" else "m"

    def situation(self, name: str) -> Situation:
        return self._situation_index[name]

    @cached_property
    def definition_index(self) -> dict[str, Definition]:
        """The definitions by name (what every frame's scope looks names up in)."""
        return {d.name: d for d in self.definitions}

    @cached_property
    def decisions(self) -> tuple[Definition, ...]:
        """The ``choose`` and ``rank`` definitions, in file order: every frame evaluates them."""
        return tuple(d for d in self.definitions if d.kind != "value")

    @cached_property
    def static_definitions(self) -> frozenset[str]:
        """The value definitions of the field alone: their expressions read ``field`` and
        other such definitions only, so every frame on one field gives them the same values
        (:mod:`rules.statics`)."""
        static: set[str] = set()
        grew = True
        while grew:
            grew = False
            for d in self.definitions:
                if (
                    d.kind == "value"
                    and d.name not in static
                    and d.expr is not None
                    and d.expr.names <= static | {"field"}
                ):
                    static.add(d.name)
                    grew = True
        return frozenset(static)

    @cached_property
    def static_cache(self) -> dict[Any, Any]:
        """Per field, what the static definitions gave and cost (kept by :mod:`rules.statics`)."""
        return {}

    @cached_property
    def size(self) -> int:
        """The steps of work evaluating every expression of the file once costs.

        A frame pays this up front (whatever it evaluates, it evaluates each expression at
        most once, but per item), then pays per item, list, string and sort as they happen.
        """
        exprs = [e for d in self.definitions for e in d.exprs]
        tasks = [t for s in self.situations for t in s.tasks]
        if self.keeper_task is not None:
            tasks.append(self.keeper_task)
        exprs += [e for t in tasks for e in t.exprs]
        exprs += [s.when for s in self.situations if s.when is not None]
        return sum(e.size for e in exprs)


DEFAULT_PLAYBOOK_NAME = "default_playbook.yaml"


def default_playbook_text() -> str:
    """The text of the playbook shipped with rolecall.

    Read from the package's data through :mod:`importlib.resources`, so it works the same for
    a wheel, an editable install and a zipped one (there may be no file-system path).
    """
    data = resources.files(__package__) / "data" / DEFAULT_PLAYBOOK_NAME
    return data.read_text(encoding="utf-8")


def load_playbook(path: str | os.PathLike[str] | None = None) -> Playbook:
    """Reads and compiles a rules file (the default playbook when ``path`` is None).

    Raises:
        RuleError: With file, line and column of the first problem.
    """
    if path is None:
        return parse_playbook(default_playbook_text(), filename=DEFAULT_PLAYBOOK_NAME)
    name = str(Path(path))
    return parse_playbook(read_source(name, "rules file"), filename=name)


class _Reader:
    """Reads one rules file: knows its name, its roles and the names expressions may use."""

    def __init__(self, filename: str, text: str = "") -> None:
        self.filename = filename
        self.lines = text.splitlines()
        self.known: frozenset[str] = frozenset(WORLD_NAMES) | frozenset(PLAY_NAMES)
        self.roles: dict[str, Role] = {}
        self.fold_budget = Budget()  # constant folding, file-wide: loading is bounded too
        # Names whose strings are known: comparing them with an unknown word is an error.
        self.vocabularies: dict[str, Vocabulary] = {"referee": REFEREE, "rules_for": REFEREE}
        self.definition_locs: dict[str, Location] = {}  # name -> where it is defined

    def expr(
        self, node: YNode | None, what: str, where: Location, *, it: bool = False, kind: str = ""
    ) -> Expr:
        """Compiles the expression ``node`` holds (``it`` defined when ``it`` is true).

        ``kind`` is what the expression must give, for the hint when YAML read something
        else: ``point``, ``list`` or ``""`` (anything).
        """
        if node is None:
            raise RuleError(f"{what} is missing", where)
        if (
            kind != "list"
            and isinstance(node, YSeq)
            and len(node) == 2
            and all(
                isinstance(i, YScalar)
                and isinstance(i.value, int | float)
                and not isinstance(i.value, bool)
                for i in node
            )
        ):
            # A YAML pair of numbers is a constant point: at: [-4, 0]
            x, y = (expect_number(i, f"{what}, a coordinate", node.loc, limit=SANE) for i in node)
            return compile_expr(f"({x!r}, {y!r})", location=node.loc, names=())
        if (
            not isinstance(node, YScalar)
            or isinstance(node.value, list | dict)
            or node.value is None
        ):
            raise RuleError(
                f"{what} must be an expression, got {node.kind()}{self._hint(node, kind)}",
                node.loc,
            )
        value = node.value
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, int | float):
            text = repr(value)
        else:
            text = str(value)
        names = self.known | {"it"} if it else self.known
        if node.raw is not None and node.raw_loc is not None:
            # Over several lines: compile the lines as they stand in the file, in brackets (as
            # Python allows line breaks there), so every position maps to its line and column.
            r = node.raw_loc
            loc = Location(r.file, r.line, r.column - 1)
            text, where = f"({node.raw})", loc
        else:
            where = node.text_loc or node.loc
        return compile_expr(
            text,
            location=where,
            names=names,
            fold_budget=self.fold_budget,
            vocabularies=self.vocabularies,
        )

    def _hint(self, node: YNode, kind: str) -> str:
        """What to write instead, when YAML read a list or a mapping where an expression was
        meant (an expression starting with '[' or '{' must be quoted)."""
        if not isinstance(node, YSeq | YMap):
            return ""
        line = node.loc.line - 1
        source = self.lines[line][node.loc.column - 1 :] if line < len(self.lines) else ""
        source = source.split(" #", 1)[0].strip()
        if not source.startswith(("[", "{")):
            source = "[a, b]" if isinstance(node, YSeq) else ""
        quoted = f'"{source}"' if source and '"' not in source else "'...'"
        if kind == "point" and isinstance(node, YSeq):
            return (
                " (YAML read [...] as a list; a point is (x, y), or a YAML [x, y] of two plain "
                f"numbers; to write an expression that starts with '[', quote it: {quoted})"
            )
        return (
            f" (YAML read it as {node.kind()}, not as an expression: an expression that starts "
            f"with '[' or '{{' must be in quotes, e.g. {quoted})"
        )

    def role(self, node: YNode | None, where: Location) -> str:
        """The role ``node`` names, which must be one of the file's roles."""
        name = expect_str(node, "role", where)
        if name not in self.roles:
            raise RuleError(
                f"unknown role {name!r}{suggest(name, self.roles)}; roles are: "
                + ", ".join(self.roles),
                node.loc if node else where,
            )
        return name

    def task(self, node: YNode, where: str) -> TaskSpec:
        """One task line: role, point, and the optional when, for_each, key and name."""
        tm = expect_map(node, where, node.loc)
        tm.check_keys(TASK_KEYS, what=where)
        role = self.role(tm.get("role"), tm.loc)
        has_each = "for_each" in tm
        if "key" in tm and not has_each:
            raise RuleError("key: only makes sense with for_each:", tm.key_loc("key"))
        base = _name(tm.get("name"), "task name", tm.loc) if "name" in tm else role
        at = self.expr(
            tm.get("at"), f"{where}: at (the task's point)", tm.loc, it=has_each, kind="point"
        )
        _check_constant_point(at)
        return TaskSpec(
            name=base,
            role=role,
            at=at,
            when=_constant_bool(self.expr(tm.get("when"), f"{where}: when", tm.loc, it=has_each))
            if "when" in tm
            else None,
            for_each=_constant_list(
                self.expr(tm.get("for_each"), f"{where}: for_each", tm.loc, kind="list")
            )
            if has_each
            else None,
            key=self.expr(tm.get("key"), f"{where}: key", tm.loc, it=True) if "key" in tm else None,
            loc=tm.loc,
            source=self.point_source(at),
        )

    def point_source(self, at: Expr) -> PointSource:
        """Where a task's point comes from: its ``at:`` and the definitions it reads."""
        defs = sorted(
            ((n, self.definition_locs[n]) for n in at.names if n in self.definition_locs),
            key=lambda d: (d[1].line, d[1].column),
        )
        return PointSource(at.location, tuple(defs))

    def keeper(self, top: YMap) -> TaskSpec | None:
        """The keeper's own task, if the file has one."""
        if "keeper" not in top:
            return None
        keeper_node = expect_map(top.at("keeper"), "keeper", top.loc)
        for key in ("for_each", "key"):
            if key in keeper_node:
                raise RuleError(
                    f"the keeper has one task: {key}: is not allowed here", keeper_node.key_loc(key)
                )
        return self.task(keeper_node, "keeper")

    def situation(self, index: int, item: YNode, seen: dict[str, Location]) -> Situation:
        """The ``index``-th situation (0-based); ``seen`` holds the names read so far."""
        sm = expect_map(item, f"situation {index + 1}", item.loc)
        sm.check_keys(SITUATION_KEYS, what=f"situation {index + 1}")
        sname = _name(sm.get("name"), f"situation {index + 1} name", sm.loc)
        if sname in seen:
            raise RuleError(
                f"situation {sname!r} is defined twice (first at line {seen[sname].line})", sm.loc
            )
        seen[sname] = sm.loc
        when = (
            _constant_bool(self.expr(sm.get("when"), f"situation {sname}: when", sm.loc))
            if "when" in sm
            else None
        )
        tasks: list[TaskSpec] = []
        if "tasks" in sm and not (
            isinstance(sm.get("tasks"), YScalar) and sm.at("tasks").plain() is None
        ):
            tnode = expect_seq(sm.get("tasks"), f"situation {sname}: tasks", sm.loc)
            tasks = self._tasks(tnode, sname)
        desc = (
            expect_str(sm.get("description"), "description", sm.loc) if "description" in sm else ""
        )
        return Situation(sname, when, tuple(tasks), sm.loc, desc)

    def _tasks(self, tnode: YSeq, sname: str) -> list[TaskSpec]:
        tasks: list[TaskSpec] = []
        names: dict[str, int] = {}
        for ti, t in enumerate(tnode):
            spec = self.task(t, f"situation {sname}, task {ti + 1}")
            if spec.for_each is not None or (isinstance(t, YMap) and "name" in t):
                # Per-item keys tell for_each tasks apart; a name the coach gave is kept as
                # is (tasks under exclusive when: may share it; a clash at run time gets #2).
                tasks.append(spec)
                continue
            count = names.get(spec.name, 0) + 1
            names[spec.name] = count
            if count > 1:  # two plain "supporter" tasks: supporter, supporter.2
                spec = replace(spec, name=spec.name + f".{count}")
            tasks.append(spec)
        return tasks


def _check_constant_point(at: Expr) -> None:
    """A task point known at load must be a point, on or near the field (within 1 km)."""
    v = at.value
    if at.constant and (wrong := value_mismatch("at: (the task's point)", POINT, v)):
        raise RuleError(wrong, at.location)
    if at.constant and isinstance(v, Vec) and (abs(v.x) > SANE or abs(v.y) > SANE):
        raise RuleError(
            f"at: ({v.x:.6g}, {v.y:.6g}) is more than {SANE:g} m from the centre spot; task "
            "points must be on or near the field (metres, origin at the centre spot)",
            at.location,
        )


def _constant_bool(e: Expr) -> Expr:
    """``e``, a ``when:`` known at load, which must be true or false."""
    if e.constant and not isinstance(e.value, bool):
        raise RuleError(
            f"when: must be true or false, got {show(e.value)}{quotes_hint(e.value)}", e.location
        )
    return e


def _constant_list(e: Expr) -> Expr:
    """``e``, a ``for_each:`` known at load, which must be a list."""
    if e.constant and (wrong := value_mismatch("for_each:", LIST, e.value)):
        raise RuleError(wrong, e.location)
    return e


def _name(node: YNode | None, what: str, where: Location) -> str:
    text = expect_str(node, what, where)
    if not _NAME.match(text):
        raise RuleError(
            f"{what} {text[:40]!r} must be a lower-case name (letters, digits, underscores; "
            "at most 64)",
            node.loc if node else where,
        )
    return text


def _top(text: str, filename: str) -> YMap:
    """The file's top-level mapping, its keys checked."""
    root = parse_yaml(text, filename=filename)
    start = Location(filename, 1, 1)
    if root is None:
        raise RuleError("the rules file is empty; it needs at least roles: and situations:", start)
    top = expect_map(root, "a rules file", start)
    _not_a_scenario(top, filename)
    top.check_keys(TOP_KEYS, what="the rules file")
    return top


def _roles(top: YMap) -> dict[str, Role]:
    """``roles:``: name -> Role, in file order."""
    roles: dict[str, Role] = {}
    rnode = expect_map(top.get("roles"), "roles (name: {color, description})", top.loc)
    for rname, value in rnode.items():
        kloc = rnode.key_loc(rname)
        if not isinstance(rname, str) or not _NAME.match(rname):
            raise RuleError(f"role name {str(rname)[:40]!r} must be a lower-case name", kloc)
        rm = expect_map(value, f"role {rname}", kloc)
        rm.check_keys(frozenset({"color", "description"}), what=f"role {rname}")
        color = expect_str(rm.get("color"), f"role {rname} color", rm.loc)
        if not _COLOR.match(color):
            raise RuleError(
                f'role {rname} color must look like "#1f77b4", got {color!r}', rm.at("color").loc
            )
        desc = (
            expect_str(rm.get("description"), f"role {rname} description", rm.loc)
            if "description" in rm
            else ""
        )
        roles[rname] = Role(rname, color.lower(), desc)
    if not roles:
        raise RuleError("roles must name at least one role", rnode.loc)
    return roles


def _definition_names(dnode: YMap | None) -> list[str]:
    """The definitions' names, checked, read before any definition is compiled."""
    names: list[str] = []
    if dnode is None:
        return names
    for dname in dnode.entries:
        kloc = dnode.key_loc(dname)
        if not isinstance(dname, str) or not _NAME.match(dname):
            raise RuleError(f"definition name {str(dname)[:40]!r} must be a lower-case name", kloc)
        if dname in WORLD_NAMES or dname in PLAY_NAMES or dname == "it":
            raise RuleError(f"{dname!r} is a built-in name; choose another name", kloc)
        names.append(dname)
    return names


def _decision_words(dnode: YMap | None) -> dict[str, Vocabulary]:
    """Each decision's options (``possession: {choose: {us: ..., them: ...}}``)."""
    words: dict[str, Vocabulary] = {}
    for dname, value in dnode.items() if dnode is not None else ():
        options = value.get("choose") if isinstance(value, YMap) else None
        if isinstance(options, YMap):
            names = tuple(str(k) for k in options.entries)
            words[dname] = Vocabulary(f"an option of the decision {dname!r}", names)
    return words


def parse_playbook(text: str, *, filename: str = "<editor>") -> Playbook:
    """Parses and compiles a rules file's text.

    Args:
        text: YAML text.
        filename: Name used in error messages.

    Raises:
        RuleError: With file, line and column of the first problem.
    """
    top = _top(text, filename)
    reader = _Reader(filename, text)
    reader.roles = _roles(top)
    if "idle" not in top:
        raise RuleError("idle: must name the role of robots left without a task", top.loc)
    idle = reader.role(top.get("idle"), top.loc)
    tiebreak, margin, cost, motion = _assignment_settings(top)

    legalize = True
    if "rulebook" in top:
        bm = expect_map(top.get("rulebook"), "rulebook", top.loc)
        bm.check_keys(frozenset({"legalize"}), what="rulebook")
        if "legalize" in bm:
            ln = bm.get("legalize")
            if not (isinstance(ln, YScalar) and isinstance(ln.value, bool)):
                raise RuleError("rulebook.legalize must be true or false", bm.at("legalize").loc)
            legalize = ln.value

    # Definitions: names first, so that any definition may use any other (cycles are errors).
    dnode = expect_map(top.get("define"), "define", top.loc) if "define" in top else None
    reader.known = (
        frozenset(WORLD_NAMES) | frozenset(PLAY_NAMES) | frozenset(_definition_names(dnode))
    )
    reader.vocabularies.update(_decision_words(dnode))
    definitions: list[Definition] = []
    if dnode is not None:
        for dname, value in dnode.items():
            d = _definition(reader, dname, value, dnode.key_loc(dname))
            if d.kind == "value" and d.expr is not None and d.expr.vocab is not None:
                reader.vocabularies[dname] = d.expr.vocab  # an alias: phase: referee
            definitions.append(d)
            reader.definition_locs[dname] = d.loc
    _check_cycles(definitions)

    keeper_task = reader.keeper(top)
    snode = expect_seq(top.get("situations"), "situations", top.loc)
    seen: dict[str, Location] = {}
    situations = [reader.situation(i, item, seen) for i, item in enumerate(snode)]
    if not situations:
        raise RuleError("situations must list at least one situation", snode.loc)

    return Playbook(
        roles=reader.roles,
        idle_role=idle,
        keeper_task=keeper_task,
        tiebreak=tiebreak,
        margin=margin,
        cost=cost,
        motion=motion,
        definitions=tuple(definitions),
        situations=tuple(situations),
        text=text,
        filename=filename,
        name=expect_str(top.get("name"), "name", top.loc) if "name" in top else "",
        description=expect_str(top.get("description"), "description", top.loc)
        if "description" in top
        else "",
        legalize=legalize,
        _situation_index={s.name: s for s in situations},
    )


SCENARIO_ONLY_KEYS = ("us", "them", "ball", "frames", "expect", "referee", "placement", "field")
"""Top-level keys of a scenario file that a rules file never has."""


def _not_a_scenario(top: YMap, filename: str) -> None:
    """Raises a clear error when a scenario is given where a rules file belongs."""
    found = [k for k in top.entries if k in SCENARIO_ONLY_KEYS]
    if not found or "roles" in top or "situations" in top:
        return
    keys = " and ".join(f"{k}:" for k in found[:2])
    raise RuleError(
        f"this looks like a scenario (it has {keys}), not a rules file; give a scenario "
        f"without --rules: rolecall check {filename} (or rolecall check --rules RULES.yaml "
        f"{filename}, rolecall serve --scenario {filename})",
        top.key_loc(found[0]),
    )


def _definition(c: _Reader, name: str, node: YNode, kloc: Location) -> Definition:
    if not isinstance(node, YMap):
        return Definition(name, "value", kloc, expr=c.expr(node, f"definition {name}", kloc))
    if "rank" in node:
        node.check_keys(frozenset({"rank", "by", "margin"}), what=f"definition {name} (rank)")
        return Definition(
            name,
            "rank",
            kloc,
            expr=c.expr(
                node.get("rank"), f"definition {name}: rank (the list)", node.loc, kind="list"
            ),
            by=c.expr(
                node.get("by"),
                f"definition {name}: by (the metric, smaller first)",
                node.loc,
                it=True,
            ),
            margin=_margin(node, name),
        )
    if "choose" in node:
        node.check_keys(frozenset({"choose", "margin"}), what=f"definition {name} (choose)")
        om = expect_map(node.get("choose"), f"definition {name}: choose (option: score)", node.loc)
        if len(om.entries) < 2:
            raise RuleError(f"definition {name}: choose needs at least two options", om.loc)
        options = []
        for oname, onode in om.items():
            if not isinstance(oname, str) or not _NAME.match(oname):
                raise RuleError(
                    f"option name {str(oname)[:40]!r} must be a lower-case name",
                    om.key_loc(oname),
                )
            options.append(
                (oname, c.expr(onode, f"definition {name}: option {oname}", om.key_loc(oname)))
            )
        return Definition(name, "choose", kloc, options=tuple(options), margin=_margin(node, name))
    if "value" in node:
        node.check_keys(frozenset({"value"}), what=f"definition {name}")
        return Definition(
            name, "value", kloc, expr=c.expr(node.get("value"), f"definition {name}", node.loc)
        )
    raise RuleError(
        f"definition {name} must be an expression, or a mapping with rank:/by: or choose:",
        node.loc,
    )


def _assignment_settings(top: YMap) -> tuple[str, float, str, dict[str, MotionLimits]]:
    """The ``assignment:`` section: tie-break, hysteresis margin, cost model, motion limits."""
    tiebreak, margin, cost = "sum", 0.0, "distance"
    motion = {"us": MotionLimits(), "them": MotionLimits()}
    if "assignment" not in top:
        return tiebreak, margin, cost, motion
    am = expect_map(top.get("assignment"), "assignment", top.loc)
    am.check_keys(ASSIGNMENT_KEYS, what="assignment")
    if "tiebreak" in am:
        tiebreak = expect_str(am.get("tiebreak"), "assignment.tiebreak", am.loc)
        if tiebreak not in TIEBREAKS:
            raise RuleError(
                f"assignment.tiebreak must be one of {', '.join(TIEBREAKS)}, got {tiebreak!r}"
                f"{suggest(tiebreak, TIEBREAKS)}",
                am.at("tiebreak").loc,
            )
    if "cost" in am:
        cost = expect_str(am.get("cost"), "assignment.cost", am.loc)
        if cost not in COST_MODELS:
            raise RuleError(
                f"assignment.cost must be distance (metres) or time (seconds to reach the "
                f"task point), got {cost!r}{suggest(cost, COST_MODELS)}",
                am.at("cost").loc,
            )
    if "hysteresis" in am:
        unit = "seconds" if cost == "time" else "metres"
        margin = expect_number(am.get("hysteresis"), f"assignment.hysteresis ({unit})", am.loc)
        if margin < 0:
            raise RuleError("assignment.hysteresis must not be negative", am.at("hysteresis").loc)
        if margin > MAX_MARGIN:
            raise RuleError(
                f"assignment.hysteresis must be at most {MAX_MARGIN:g} {unit}, got {margin:g}",
                am.at("hysteresis").loc,
            )
    if "motion" in am:
        mm = expect_map(am.get("motion"), "assignment.motion", am.loc)
        if set(mm.entries) & MOTION_KEYS:  # one set of limits for both teams
            mm.check_keys(MOTION_KEYS, what="assignment.motion")
            both = _motion_limits(mm, "assignment.motion")
            motion = {"us": both, "them": both}
        else:
            mm.check_keys(frozenset({"us", "them"}), what="assignment.motion")
            for team in ("us", "them"):
                if team in mm:
                    tm = expect_map(mm.get(team), f"assignment.motion.{team}", mm.loc)
                    tm.check_keys(MOTION_KEYS, what=f"assignment.motion.{team}")
                    motion[team] = _motion_limits(tm, f"assignment.motion.{team}")
    return tiebreak, margin, cost, motion


def _motion_limits(node: YMap, what: str) -> MotionLimits:
    values = {"max_speed": 3.0, "max_acceleration": 3.0}
    for key, (unit, top) in {
        "max_speed": ("m/s", MAX_SPEED),
        "max_acceleration": ("m/s²", MAX_ACCELERATION),
    }.items():
        if key in node:
            v = expect_number(node.get(key), f"{what}.{key} ({unit})", node.loc)
            if not 0 < v <= top:
                raise RuleError(
                    f"{what}.{key} must be above 0 and at most {top:g} {unit}, got {v:g}",
                    node.at(key).loc,
                )
            values[key] = v
    return MotionLimits(**values)


def _margin(node: YMap, name: str) -> float:
    if "margin" not in node:
        return 0.0
    m = expect_number(node.get("margin"), f"definition {name}: margin", node.loc, limit=SANE)
    if m < 0:
        raise RuleError(f"definition {name}: margin must not be negative", node.at("margin").loc)
    return m


def _check_cycles(definitions: list[Definition]) -> None:
    """Raises RuleError if definitions refer to each other in a circle (iterative DFS)."""
    by_name = {d.name: d for d in definitions}
    deps = {
        d.name: sorted({n for e in d.exprs for n in e.names if n in by_name}) for d in definitions
    }
    done: set[str] = set()
    for root in by_name:
        if root in done:
            continue
        path: list[str] = [root]
        on_path = {root}
        stack = [iter(deps[root])]
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                finished = path.pop()
                on_path.discard(finished)
                done.add(finished)
                stack.pop()
                continue
            if nxt in done:
                continue
            if nxt in on_path:
                cycle = [*path[path.index(nxt) :], nxt]
                raise RuleError(
                    f"definitions refer to each other in a circle: {' -> '.join(cycle)}",
                    by_name[nxt].loc,
                )
            path.append(nxt)
            on_path.add(nxt)
            stack.append(iter(deps[nxt]))
