"""What a coach learns from a match: the analyzer and assigner run over a log (``analyze
--log``), moments and stretches cut into tests (``cut``), the match's ball in play tracked once
for all of them (:mod:`.ball_in_play`), a match report (``report``: :mod:`.report` the numbers,
:mod:`.report_html` the page, :mod:`.report_run` the command) and the assignment methods
compared (:mod:`.compare`).

Built on the planner: may import everything in :mod:`rolecall.rules`, including :mod:`.sources`.
"""
