"""Every table ``rolecall bench`` prints (solver, frame, logs, board drawing, lint, browser), the
headless-Chromium driver they and the browser tests share, and the README's screenshots.

May import anything in rolecall; nothing in the product imports it.
"""
