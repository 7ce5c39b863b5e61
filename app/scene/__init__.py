"""Drawing the board in viser: the field to scale, robots, ball, role lines and labels, the
rulebook's zones, the camera.

May import :mod:`..board` and :mod:`rolecall.rules`.
"""
