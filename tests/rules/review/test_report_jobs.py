"""``rolecall report DIR --jobs N``: worker processes write what one job writes, byte for byte.

The logs are of different lengths, so handing them out longest first (what ``--jobs`` does)
is another order than the folder's: what comes back must still be in the folder's order.
"""

from __future__ import annotations

import gc
import gzip
import io
import json
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.cli import main
from rolecall.rules.review.report_run import logs_in, run_report, work_size
from rolecall.rules.sources.synth import Synth, write_log


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Four matches of 6 to 16 s (one gzipped) and a file that is not a log."""
    folder = tmp_path_factory.mktemp("tournament")
    write_log(folder / "a_short.log", Synth(duration=6.0, cameras=1, seed=1))
    write_log(folder / "b_long.log.gz", Synth(duration=16.0, cameras=1, seed=2))
    write_log(folder / "c_mid.log", Synth(duration=9.0, cameras=1, seed=3))
    write_log(folder / "d_longer.log", Synth(duration=12.0, cameras=1, seed=4))
    (folder / "e_broken.log").write_bytes(b"not a log at all" * 10)
    return folder


def _report(
    folder: Path, out: Path, jobs: int, playbook: rules.Playbook
) -> tuple[int, list[dict], str]:
    buf = io.StringIO()
    code = run_report(str(folder), playbook, output=str(out), as_json=True, jobs=jobs, out=buf)
    return code, json.loads(buf.getvalue()), buf.getvalue()


def test_the_longest_first_order_is_not_the_folders(folder: Path) -> None:
    logs = logs_in(folder)
    by_size = sorted(logs, key=lambda p: -work_size(p))
    assert [p.name for p in by_size][:2] == ["b_long.log.gz", "d_longer.log"]
    assert by_size != logs
    gz = folder / "b_long.log.gz"
    # a gzipped log counts by what it unpacks to, not by its compressed bytes
    assert work_size(gz) == len(gzip.decompress(gz.read_bytes())) > gz.stat().st_size


def test_two_jobs_write_what_one_job_writes(
    folder: Path, tmp_path: Path, playbook: rules.Playbook, capsys: pytest.CaptureFixture[str]
) -> None:
    code1, entries1, text1 = _report(folder, tmp_path / "one", 1, playbook)
    err1 = capsys.readouterr().err
    code2, entries2, text2 = _report(folder, tmp_path / "two", 2, playbook)
    err2 = capsys.readouterr().err
    # the broken log is reported (exit 1, its message, its row) and the others are written
    assert code1 == code2 == 1
    assert err1 == err2.replace(str(tmp_path / "two"), str(tmp_path / "one"))
    assert "error: e_broken.log: " in err2 and "not an SSL game log" in err2
    assert "wrote 4 reports" in err2
    # in the folder's order, whatever order the workers finished in
    assert [e["log"] for e in entries2] == [p.name for p in logs_in(folder)]
    assert "error" in entries2[-1] and all("page" in e for e in entries2[:-1])
    assert text1 == text2 and entries1 == entries2
    pages1 = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert pages1 == ["a_short.html", "b_long.html", "c_mid.html", "d_longer.html", "index.html"]
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == pages1
    for name in pages1:
        assert (tmp_path / "two" / name).read_bytes() == (tmp_path / "one" / name).read_bytes()
    index = (tmp_path / "two" / "index.html").read_text(encoding="utf-8")
    rows = [index.index(f'href="{n}"') for n in pages1[:-1]]
    assert rows == sorted(rows) and index.index("error: ") > rows[-1]
    # each entry's numbers are its own log's: the longest match is the longest
    durations = {e["log"]: e["summary"]["duration"] for e in entries2 if "summary" in e}
    assert durations["b_long.log.gz"] > durations["d_longer.log"] > durations["c_mid.log"]
    assert durations["c_mid.log"] > durations["a_short.log"]


def test_the_command_with_more_jobs_than_logs(folder: Path, tmp_path: Path) -> None:
    one = tmp_path / "one"
    one.mkdir()
    (one / "only.log").write_bytes((folder / "c_mid.log").read_bytes())
    out = tmp_path / "pages"
    gc.unfreeze()  # as a fresh `rolecall report` starts (an earlier test may have frozen)
    assert main(["report", "--log", str(one), "-o", str(out), "--jobs", "4"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["index.html", "only.html"]
    assert (out / "only.html").read_text(encoding="utf-8").count("<svg") >= 4
    # the heap frozen while the workers ran is the collector's again afterwards ...
    assert gc.get_freeze_count() == 0


def test_a_freeze_made_before_is_left_alone(folder: Path, tmp_path: Path) -> None:
    # ... but a process that froze its own heap (as serve does) keeps it frozen
    one = tmp_path / "one"
    one.mkdir()
    (one / "only.log").write_bytes((folder / "a_short.log").read_bytes())
    gc.freeze()
    try:
        assert gc.get_freeze_count() > 0
        assert main(["report", "--log", str(one), "-o", str(tmp_path / "p"), "--jobs", "2"]) == 0
        assert gc.get_freeze_count() > 0  # unfrozen, it would be 0 (frozen objects may be freed)
    finally:
        gc.unfreeze()
