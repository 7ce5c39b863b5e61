"""The board's state without a browser: the session, its history, undo, world edits, playback,
ball in play, the rules file and Save as test.

May import :mod:`rolecall.rules` only (and its own modules); tests drive it headlessly.
"""
