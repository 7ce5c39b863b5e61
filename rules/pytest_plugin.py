"""pytest collects coaches' scenario files as tests, as pytest's docs show for YAML tests.

Enable it with ``-p rules.pytest_plugin`` (rolecall's own ``pyproject.toml`` does). Every
``*.yaml`` file with an ``expect:`` block under the paths pytest searches becomes a test file;
each expectation (each keyframe's, in a sequence) is one test. Use another rules file with
``--rolecall-rules FILE`` or the ini option ``rolecall_rules``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from .check import CaseResult, run_scenario
from .errors import RuleError
from .playbook import Playbook, load_playbook
from .scenario import load_scenario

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
        text = file_path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    if not _EXPECT.search(text):
        return None
    return ScenarioFile.from_parent(parent, path=file_path)


_PLAYBOOKS: dict[str, Playbook | RuleError] = {}


def _playbook(config: pytest.Config) -> Playbook:
    path = config.getoption("--rolecall-rules") or config.getini("rolecall_rules") or ""
    if path and not Path(path).is_absolute():
        path = str(Path(config.rootpath) / path) if not Path(path).exists() else path
    cached = _PLAYBOOKS.get(path)
    if cached is None:
        try:
            cached = load_playbook(path or None)
        except RuleError as exc:
            cached = exc
        _PLAYBOOKS[path] = cached
    if isinstance(cached, RuleError):
        raise ScenarioFailure([str(cached)])
    return cached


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
            self._results = run_scenario(self._scenario, _playbook(self.config))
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
            raise ScenarioFailure(
                [f"{result.name}: the rules decided differently"]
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
