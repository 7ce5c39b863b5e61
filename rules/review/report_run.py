"""What ``rolecall report`` does (the CLI parses, this runs): one match or a folder of them.

``--log FILE`` writes one page (or, with ``--json``, prints the numbers); ``--log DIR`` reports
every ``.log`` / ``.log.gz`` in the folder into an output folder, one page per match and an
``index.html``, with ``--jobs N`` worker processes. A progress bar shows on a terminal.

With several jobs the folder's logs are handed out longest first (the largest file; a
``.gz`` by the length it unpacks to), so the last one to finish is a short one and no core
idles while the longest runs alone; the pages, the index and the JSON list stay in the
folder's order, the same bytes as with one job. The playbook is the one already loaded
(workers made by fork inherit it; others load it once each), and the parent's objects are
frozen out of the garbage collector (:func:`gc.freeze`) while the workers run: a worker's
collections would otherwise walk, and copy page by page, everything it inherited.
"""

from __future__ import annotations

import gc
import json
import struct
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, TextIO

from ..errors import RuleError
from ..files import atomic_write
from ..playbook import Playbook, load_playbook
from ..sources.match import MatchLog
from ..sources.records import LogFormatError
from .commands import ProgressBar
from .report import match_report
from .report_html import render, render_index

LOG_SUFFIXES = (".log", ".log.gz")


def logs_in(folder: Path) -> list[Path]:
    """The logs of a folder, by name."""
    return sorted(p for p in folder.iterdir() if p.is_file() and p.name.endswith(LOG_SUFFIXES))


def page_name(log: Path) -> str:
    """``final.log.gz`` → ``final.html``."""
    stem = log.name
    for suffix in (".gz", ".log"):
        stem = stem.removesuffix(suffix)
    return f"{stem or 'match'}.html"


def report_one(
    path: str | Path,
    playbook: Playbook,
    *,
    us: str = "yellow",
    rules: str | None = None,
    tracker: str | None = None,
    source: str = "auto",
    progress: ProgressBar | None = None,
) -> dict[str, Any]:
    """Opens one log and returns its report (see :func:`.report.match_report`).

    Raises:
        LogFormatError: Not a log.
        ValueError: An unknown team or tracker.
    """
    with MatchLog.open(path, source=source, tracker=tracker) as log:
        report = match_report(log, playbook, us=us, rules=rules, tracker=tracker, progress=progress)
        report["problems"] = [{"offset": p.offset, "message": p.message} for p in log.problems]
    return report


_PLAYBOOK: dict[str | None, Playbook] = {}
"""The playbook a folder is reported with, by its ``--rules``: set by the parent before its
workers start (fork copies it into them), filled by a worker's first log otherwise."""


def _playbook(rules: str | None) -> Playbook:
    """The folder's playbook in this process, loaded at most once.

    Raises:
        RuleError: The rules file does not load.
    """
    playbook = _PLAYBOOK.get(rules)
    if playbook is None:
        playbook = _PLAYBOOK[rules] = load_playbook(rules)
    return playbook


def work_size(log: Path) -> int:
    """How much a log holds, to hand out the longest first: its bytes, unpacked for a
    ``.gz`` (the length gzip records at its end, modulo 4 GiB); 0 when it cannot be read."""
    try:
        size = log.stat().st_size
        if log.name.endswith(".gz") and size >= 18:
            with log.open("rb") as f:
                f.seek(-4, 2)
                return int(struct.unpack("<I", f.read(4))[0])
    except OSError:
        return 0
    return size


def _worker(
    path: str, out: str, rules: str | None, us: str, tracker: str | None, source: str
) -> dict[str, Any]:
    """One match of a folder, in a worker process: writes its page, returns its summary."""
    try:
        playbook = _playbook(rules)
        report = report_one(path, playbook, us=us, rules=rules, tracker=tracker, source=source)
    except (LogFormatError, ValueError, RuleError, OSError) as exc:
        return {"log": Path(path).name, "error": str(exc)}
    atomic_write(out, render(report))
    summary = {k: v for k, v in report.items() if k not in ("series", "roles", "bands")}
    return {"log": Path(path).name, "page": Path(out).name, "summary": summary}


def run_report(
    path: str,
    playbook: Playbook,
    *,
    us: str = "yellow",
    rules: str | None = None,
    tracker: str | None = None,
    source: str = "auto",
    output: str | None = None,
    as_json: bool = False,
    jobs: int = 1,
    out: TextIO | None = None,
) -> int:
    """``rolecall report``: 0 when every page was written, 1 with a message otherwise."""
    stdout = out if out is not None else sys.stdout
    given = Path(path)
    if given.is_dir():
        return _run_folder(
            given, playbook, us, rules, tracker, source, output, as_json, jobs, stdout
        )
    bar = ProgressBar(f"reporting {given.name}", unit="s", scale=1.0)
    try:
        report = report_one(
            given, playbook, us=us, rules=rules, tracker=tracker, source=source, progress=bar
        )
    except (LogFormatError, ValueError, OSError) as exc:
        bar.clear()
        print(f"error: {exc}", file=sys.stderr)
        return 1
    bar.clear()
    for p in report["problems"][:20]:
        print(f"{given.name}: {p['offset']}: {p['message']}", file=sys.stderr)
    if as_json:
        json.dump(report, stdout, separators=(",", ":"))
        stdout.write("\n")
        return 0
    target = output or page_name(given)
    try:
        atomic_write(target, render(report))
    except OSError as exc:
        print(f"error: cannot write {target}: {exc.strerror}", file=sys.stderr)
        return 1
    print(f"wrote the report of {given.name} to {target}", file=sys.stderr)
    return 0


def _in_workers(
    args: list[tuple[str, str, str | None, str, str | None, str]],
    sizes: list[int],
    jobs: int,
    entries: list[dict[str, Any] | None],
    bar: ProgressBar,
) -> None:
    """Runs :func:`_worker` on each of ``args`` in ``jobs`` processes, the largest of ``sizes``
    first, and puts each result at its own place in ``entries`` (the folder's order)."""
    order = sorted(range(len(args)), key=lambda i: -sizes[i])  # stable: ties by name
    frozen = gc.get_freeze_count()  # someone else's freeze is theirs to undo
    gc.freeze()
    try:
        with ProcessPoolExecutor(max_workers=min(jobs, len(args))) as pool:
            futures = {pool.submit(_worker, *args[i]): i for i in order}
            for done, fut in enumerate(as_completed(futures), 1):
                entries[futures[fut]] = fut.result()
                bar(done, len(args))
    finally:
        if not frozen:
            gc.unfreeze()


def _run_folder(
    folder: Path,
    playbook: Playbook,
    us: str,
    rules: str | None,
    tracker: str | None,
    source: str,
    output: str | None,
    as_json: bool,
    jobs: int,
    stdout: TextIO,
) -> int:
    logs = logs_in(folder)
    if not logs:
        print(f"error: {folder} holds no .log or .log.gz files", file=sys.stderr)
        return 1
    target = Path(output or "report")
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"error: cannot make the folder {target}: {exc.strerror}", file=sys.stderr)
        return 1
    bar = ProgressBar(f"reporting {len(logs)} logs", unit="logs", scale=1.0)
    entries: list[dict[str, Any] | None] = [None] * len(logs)
    args = [(str(p), str(target / page_name(p)), rules, us, tracker, source) for p in logs]
    _PLAYBOOK.clear()
    _PLAYBOOK[rules] = playbook
    try:
        if jobs <= 1:
            for i, a in enumerate(args):
                entries[i] = _worker(*a)
                bar(i + 1, len(logs))
        else:
            _in_workers(args, [work_size(p) for p in logs], jobs, entries, bar)
    finally:
        _PLAYBOOK.clear()
    bar.clear()
    got = [e for e in entries if e is not None]
    failed = [e for e in got if "error" in e]
    for e in failed:
        print(f"error: {e['log']}: {e['error']}", file=sys.stderr)
    atomic_write(str(target / "index.html"), render_index(got))
    if as_json:
        json.dump(got, stdout, separators=(",", ":"))
        stdout.write("\n")
    print(
        f"wrote {len(got) - len(failed)} reports and {target / 'index.html'}",
        file=sys.stderr,
    )
    return 1 if failed else 0


__all__ = ["logs_in", "page_name", "report_one", "run_report", "work_size"]
