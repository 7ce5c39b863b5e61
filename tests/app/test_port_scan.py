"""A bare TCP connect to the board's port (a port scan) is one line in the log, not a
30-line traceback (issue 23); a page request logs nothing."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = r"""
import socket, sys, urllib.request
from rolecall.app.server import serve
app = serve(port=0, block=False, worker=False)
print("== scan", file=sys.stderr, flush=True)
for _ in range(3):  # connect and close, as a port scanner does
    socket.create_connection(("127.0.0.1", app.port)).close()
with socket.create_connection(("127.0.0.1", app.port)) as s:  # not HTTP at all
    s.sendall(b"SSH-2.0-scanner\r\n\r\n")
    s.recv(100)  # returns once the board dropped it: its line is logged by then
urllib.request.urlopen(f"http://127.0.0.1:{app.port}/").read()  # the page: nothing logged
for _ in range(2):  # after a page request too (viser's own filter is in place then)
    socket.create_connection(("127.0.0.1", app.port)).close()
print("== done", file=sys.stderr, flush=True)
app.stop()
"""


def test_a_port_scan_is_one_line_per_connection_and_no_traceback() -> None:
    run = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    scan = run.stderr.split("== scan\n", 1)[1].split("== done", 1)[0]
    assert "Traceback" not in scan, scan
    lines = [line for line in scan.splitlines() if line.strip()]
    assert 1 <= len(lines) <= 6, scan  # six connections, at most one line each
    assert all(line.startswith("rolecall: a connection from 127.0.0.1:") for line in lines), scan
    assert any("invalid HTTP request line: SSH-2.0-scanner" in line for line in lines), scan
