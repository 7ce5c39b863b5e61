"""Data shipped with rolecall: the paper's scenarios and sequences (``scenarios/*.yaml``).

Read them with :func:`importlib.resources.files` (``files("rolecall.static") / "scenarios"``),
never through a file-system path: the package may be installed as a wheel, editable, or
zipped.
"""
