"""``python -m rolecall``: the same command line as the ``rolecall`` script."""

from __future__ import annotations

from .app.cli import main

raise SystemExit(main())
