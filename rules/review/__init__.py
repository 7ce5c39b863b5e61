"""What a coach learns from a match: the analyzer and assigner run over a log (``analyze
--log``), moments and stretches cut into tests (``cut``), assignment methods compared on the
same frames (``compare``).

Built on the planner: may import everything in :mod:`rolecall.rules`, including :mod:`.sources`.
"""
