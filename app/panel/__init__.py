"""The side panel: the analysis read-out, the roles legend, the Board, Rules and Timeline tabs,
their widgets, charts and notices.

May import :mod:`..board`, :mod:`..scene` (its colours) and :mod:`rolecall.rules`.
"""
