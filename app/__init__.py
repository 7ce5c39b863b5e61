"""The board and the command line: the shell (``cli``, ``server``, ``guard``, ``presence``)
around four rooms.

- :mod:`.board`: the headless board state (session, history, undo, edits, playback, Save as test);
- :mod:`.scene`: the field drawn in viser (robots, labels, lines, the rulebook's zones);
- :mod:`.panel`: the side panel, its tabs and what they say;
- :mod:`.games`: matches and the live feed as sources of worlds;
- :mod:`.bench`: every ``rolecall bench`` table, the headless-Chromium driver, the README's
screenshots.

May import :mod:`rolecall.rules` and :mod:`rolecall.assign`; nothing imports it.
"""
