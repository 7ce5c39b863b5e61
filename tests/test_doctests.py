"""Every example in the installed ``rolecall`` package's docstrings runs and prints what it says."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
from types import ModuleType

import pytest
import rolecall


def modules() -> list[str]:
    names = [rolecall.__name__]
    for info in pkgutil.walk_packages(rolecall.__path__, prefix="rolecall."):
        if info.name.endswith("__main__"):
            continue  # running it is the command line
        names.append(info.name)
    return sorted(names)


def test_the_package_has_modules_with_examples() -> None:
    finder = doctest.DocTestFinder()
    with_examples = [
        name
        for name in modules()
        if any(t.examples for t in finder.find(importlib.import_module(name)))
    ]
    assert "rolecall.rules.planner" in with_examples
    assert "rolecall.assign.hysteresis" in with_examples


@pytest.mark.parametrize("name", modules())
def test_docstring_examples_run(name: str) -> None:
    module: ModuleType = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, verbose=False, report=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
