"""rolecall: a strategy board for RoboCup Small Size League coaches.

One import package with three layers, each depending only on the ones after it:

- :mod:`rolecall.app`: the viser board and the ``rolecall`` command line;
- :mod:`rolecall.rules`: world model, YAML playbooks, safe expressions, the analyzer and
  planner, headless rule tests;
- :mod:`rolecall.assign`: the exact minimax assigner, its exhaustive oracle and hysteresis.

The repository keeps these as top-level folders (``app/``, ``rules/``, ``assign/``,
``static/``); the package is installed as ``rolecall`` (see ``pyproject.toml``).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rolecall")
except PackageNotFoundError:  # imported from a source tree that was never installed
    __version__ = "0+unknown"
