"""Matches and the live feed on the board: a recorded log indexed, played, scrubbed and cut; the
live SSL-Vision, tracker and game-controller feed; their panels.

May import :mod:`..board`, :mod:`..panel` and :mod:`rolecall.rules` (its ``sources`` and
``review``).
"""
