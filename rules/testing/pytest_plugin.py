"""pytest collects coaches' scenario files as tests, as pytest's docs show for YAML tests.

Enable it with ``-p rolecall.rules.testing.pytest_plugin`` (rolecall's own ``pyproject.toml``
does). Every
``*.yaml`` file with an ``expect:`` block under the paths pytest searches becomes a test file;
each expectation (each keyframe's, in a sequence) is one test.

Which rules a scenario runs against, first that applies: ``--rolecall-rules FILE`` on the
command line; the scenario's own ``rules:`` key (relative to the scenario file); the ini option
``rolecall_rules`` (relative to the rootdir); the shipped playbook.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ..errors import RuleError
from ..files import read_text_file
from ..playbook import Playbook
from ..scenario import Scenario, load_scenario
from .check import DEFAULT_RULES, CaseResult, RulesCache, run_scenario

_EXPECT = re.compile(r"^\s*(-\s+)?expect\s*:", re.MULTILINE)


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("rolecall")
    group.addoption(
        "--rolecall-rules",
        default=None,
        help="rules file for scenario tests (default: shipped playbook)",
    )
    parser.addini(
        "rolecall_rules",
        "rules file for scenario tests (default: the shipped playbook)",
        default="",
    )


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.suffix not in (".yaml", ".yml"):
        return None
    try:
        text = read_text_file(file_path)
    except OSError:  # a pipe, a device, too large, not UTF-8: not a scenario test
        return None
    if not _EXPECT.search(text):
        return None
    return ScenarioFile.from_parent(parent, path=file_path)


RULES_CACHE = pytest.StashKey["RulesCache"]()
"""Where a pytest run keeps its :class:`~.check.RulesCache` (``config.stash``): each rules
file is loaded once per run, as ``rolecall check`` loads it once per command."""


def rules_cache(config: pytest.Config) -> RulesCache:
    """The run's rules cache (made on first use)."""
    cache = config.stash.get(RULES_CACHE, None)
    if cache is None:
        cache = config.stash[RULES_CACHE] = RulesCache()
    return cache


def _load(config: pytest.Config, path: str) -> Playbook:
    got = rules_cache(config).load(Path(path) if path else None)
    if isinstance(got, RuleError):
        raise ScenarioFailure([f"broken rules: {got}"])
    return got


def _configured(config: pytest.Config, option: str) -> str:
    path = str(option)
    if path and not Path(path).is_absolute() and not Path(path).exists():
        path = str(Path(config.rootpath) / path)
    return path


def _playbook(config: pytest.Config, scenario: Scenario | None = None) -> tuple[str, Playbook]:
    """The rules for ``scenario``: ``(label, playbook)`` (see the module docstring)."""
    option = config.getoption("--rolecall-rules")
    if option:
        path = _configured(config, option)
        return path, _load(config, path)
    if scenario is not None and scenario.rules_path is not None:
        label, got = rules_cache(config).for_scenario(scenario)
        if isinstance(got, RuleError):
            raise ScenarioFailure([f"broken rules: {got}"])
        return label, got
    path = _configured(config, config.getini("rolecall_rules") or "")
    return path or DEFAULT_RULES, _load(config, path)


class ScenarioFailure(Exception):
    """Raised by a failing scenario test; its lines are the report."""

    def __init__(self, lines: list[str]) -> None:
        super().__init__("\n".join(lines))
        self.lines = lines


class ScenarioFile(pytest.File):
    """One scenario file; its expectations are the tests."""

    def collect(self) -> Iterator[pytest.Item]:
        try:
            scenario = load_scenario(self.path)
        except RuleError as exc:
            yield ScenarioItem.from_parent(self, name="load", error=exc)
            return
        self._scenario = scenario
        self._results: list[CaseResult] | None = None
        count = len(scenario.expectations) + sum(len(k.expect) for k in scenario.keyframes)
        for index in range(count):
            yield ScenarioItem.from_parent(self, name=f"expect{index + 1}", index=index)

    def results(self) -> list[CaseResult]:
        if self._results is None:
            label, playbook = _playbook(self.config, self._scenario)
            self._results = run_scenario(self._scenario, playbook, rules=label)
        return self._results


class ScenarioItem(pytest.Item):
    """One expectation of a scenario file."""

    def __init__(self, *, index: int = 0, error: RuleError | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.index = index
        self.error = error

    def runtest(self) -> None:
        if self.error is not None:
            raise ScenarioFailure([f"broken scenario: {self.error}"])
        parent = self.parent
        assert isinstance(parent, ScenarioFile)
        result = parent.results()[self.index]
        if not result.passed:
            mismatch = any(f.kind == "mismatch" for f in result.failures)
            head = "the rules decided differently" if mismatch else "errors"
            raise ScenarioFailure(
                [f"{result.name}: {head} (rules: {result.rules})"]
                + [f"  {f}" for f in result.failures]
            )

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> str:
        if isinstance(excinfo.value, ScenarioFailure):
            return "\n".join(excinfo.value.lines)
        return str(super().repr_failure(excinfo))

    def reportinfo(self) -> tuple[Path, int | None, str]:
        line = None
        parent = self.parent
        if self.error is None and isinstance(parent, ScenarioFile):
            s = parent._scenario
            exps = list(s.expectations) + [e for k in s.keyframes for e in k.expect]
            line = exps[self.index].loc.line - 1
        return self.path, line, f"scenario {self.path.name} {self.name}"
