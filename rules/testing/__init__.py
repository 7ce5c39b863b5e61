"""Headless rule tests and the tools around them: ``rolecall check`` and its pytest plugin,
``lint``, ``audit`` with its random legal worlds, and Sumatra snapshots turned into tests.

May import everything in :mod:`rolecall.rules`.
"""
