"""Headless rule tests and the tools around them: ``rolecall check`` and its pytest plugin,
``lint``, ``audit`` with its random legal worlds, Sumatra snapshots turned into tests, and the
one builder of ``expect:`` blocks they and the board write (:mod:`.expectations`).

May import everything in :mod:`rolecall.rules`.
"""
