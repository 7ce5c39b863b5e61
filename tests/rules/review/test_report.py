"""``rolecall report``: a match summarised for a coach, as a page that opens offline and as JSON."""

from __future__ import annotations

import io
import itertools
import json
import re
import shlex
from pathlib import Path

import pytest
import rolecall.rules as rules
from rolecall.app.cli import main
from rolecall.rules.review.logs import analyze_log
from rolecall.rules.review.report import match_report
from rolecall.rules.review.report_html import render
from rolecall.rules.review.report_run import run_report
from rolecall.rules.sources import MatchLog
from rolecall.rules.sources.synth import Synth, write_log
from rolecall.rules.testing.check import check_paths


@pytest.fixture(scope="module")
def match(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("matches")
    path = folder / "group_a.log.gz"
    write_log(path, Synth(duration=40.0, cameras=2))
    return path


@pytest.fixture(scope="module")
def report(match: Path, playbook: rules.Playbook) -> dict:
    with MatchLog.open(match) as log:
        return match_report(log, playbook)


def test_the_numbers_add_up_to_the_match(
    report: dict, match: Path, playbook: rules.Playbook
) -> None:
    frames = report["frames"]
    assert frames == 400  # 40 s at 10 Hz
    assert sum(report["situations"].values()) == pytest.approx(40.0, abs=0.05)
    assert sum(report["commands"].values()) == pytest.approx(40.0, abs=0.05)
    # the same frames as rolecall analyze --log at the report's rate
    with MatchLog.open(match) as log:
        results = [r for _f, r in analyze_log(log, playbook, rate=10.0)]
    assert report["series"]["bottleneck"] == [round(r.bottleneck, 4) for r in results]
    assert report["bottleneck"]["max"] == max(report["series"]["bottleneck"])
    sw = report["switches"]
    assert sw["with_hysteresis"] == sum(report["series"]["switched"])
    assert sw["per_minute"] == pytest.approx(sw["with_hysteresis"] / (40.0 / 60), rel=1e-3)
    # hysteresis only ever holds a switch back: without it there are at least as many
    assert sw["without_hysteresis"] >= sw["with_hysteresis"] > 0
    # the commands' bands tile the match in order
    bands = report["bands"]
    assert bands[0]["start"] == 0 and bands[-1]["end"] == pytest.approx(40.0, abs=0.11)
    assert all(a["end"] == pytest.approx(b["start"]) for a, b in itertools.pairwise(bands))
    assert [(b["command"], b["in_play"]) for b in bands[:4]] == [
        ("stop", False),
        ("prepare_kickoff_them", False),
        ("normal_start", False),  # the kick-off's positions hold until the ball moves
        ("normal_start", True),
    ]


def test_the_methods_are_compared_on_the_same_frames(report: dict) -> None:
    comp = report["comparison"]
    assert comp is not None
    methods = comp["methods"]
    assert methods[0] == "minimax" and {"sum", "greedy"} <= set(methods)
    minimax = comp["summary"]["minimax"]
    # the roles the report counts are the ones rolecall compare counts for minimax
    sw = report["switches"]
    assert minimax["switches_per_minute"] == pytest.approx(sw["per_minute"], rel=1e-3)
    assert minimax["switches_per_minute_no_hysteresis"] == pytest.approx(
        sw["per_minute_no_hysteresis"], rel=1e-3
    )
    assert minimax["differs_from_minimax"] == 0.0
    # least bottleneck is what minimax buys: no method beats its mean
    assert all(
        comp["summary"][m]["bottleneck_mean"] >= minimax["bottleneck_mean"] - 1e-9 for m in methods
    )


def test_every_moment_has_a_cut_command_that_makes_a_passing_test(
    report: dict, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    kinds = {m["kind"] for m in report["moments"]}
    assert {"largest bottleneck", "most switches"} <= kinds
    worst = next(m for m in report["moments"] if m["kind"] == "largest bottleneck")
    assert report["series"]["bottleneck"][round(worst["t"] * 10)] == report["bottleneck"]["max"]
    monkeypatch.chdir(tmp_path)
    for m in report["moments"][:2]:
        argv = shlex.split(m["cut"])
        assert argv[:2] == ["rolecall", "cut"]
        assert main(argv[1:]) == 0
        out = tmp_path / argv[argv.index("-o") + 1]
        results, _skipped = check_paths([out])
        assert results and all(r.passed for r in results), m


def test_the_page_is_self_contained_with_its_pictures(report: dict) -> None:
    page = render(report)
    assert page.count("<svg") >= 5  # bottleneck, switches, situations, field map, methods
    for fig in ("fig-bottleneck", "fig-switches", "fig-field", "fig-situations", "fig-compare"):
        assert f'id="{fig}"' in page
    # nothing to fetch: no script, stylesheet, image or font from anywhere
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert "<script" not in page and "<link" not in page
    assert not re.search(r"url\((?!#)", page)  # only the pictures' own clip paths
    assert "rolecall cut --log" in page and "most switches" in page
    assert render(report) == page  # the same report, the same page


def test_the_command_writes_the_page_and_json_gives_the_same_numbers(
    match: Path, report: dict, tmp_path: Path, playbook: rules.Playbook
) -> None:
    out = tmp_path / "r.html"
    assert main(["report", "--log", str(match), "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8").count("<svg") >= 4
    buf = io.StringIO()
    assert run_report(str(match), playbook, as_json=True, out=buf) == 0
    data = json.loads(buf.getvalue())
    assert data["switches"] == report["switches"] and data["moments"] == report["moments"]
    assert data["situations"] == report["situations"]


def test_a_folder_gives_a_page_per_match_and_an_index(
    match: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "tournament"
    folder.mkdir()
    (folder / "a.log.gz").write_bytes(match.read_bytes())
    write_log(folder / "b.log", Synth(duration=12.0, cameras=1))
    (folder / "notes.txt").write_text("not a log")
    out = tmp_path / "pages"
    assert main(["report", "--log", str(folder), "-o", str(out), "--jobs", "2"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["a.html", "b.html", "index.html"]
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'href="a.html"' in index and 'href="b.html"' in index
    assert (out / "b.html").read_text(encoding="utf-8").count("<svg") >= 4


def test_bad_input_gets_a_message_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "x.log"
    bad.write_bytes(b"not a log at all" * 10)
    assert main(["report", "--log", str(bad), "-o", str(tmp_path / "x.html")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error:") and "Traceback" not in err
    assert not (tmp_path / "x.html").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["report", "--log", str(empty)]) == 1
    assert "no .log or .log.gz" in capsys.readouterr().err
    assert main(["report", "--log", str(bad), "--jobs", "0"]) == 1
