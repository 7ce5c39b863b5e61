"""The ``rolecall`` command line: serve, check, analyze, lint, audit, bench."""

from __future__ import annotations

import argparse
import errno
import math
import os
import re
import sys
from pathlib import Path
from typing import Any

from ..rules.errors import RuleError
from ..rules.playbook import Playbook


def _load_rules(path: str | None) -> Playbook:
    from ..rules.playbook import load_playbook

    return load_playbook(path)


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be more than 0 seconds, got {text!r}")
    return value


def cmd_serve(args: argparse.Namespace) -> int:
    from ..rules.sources.records import LogFormatError
    from .guard import chosen_token
    from .server import serve

    try:
        games = _serve_games(args)
        serve(
            rules=Path(args.rules) if args.rules else None,
            scenario=Path(args.scenario) if args.scenario else None,
            tests=Path(args.tests) if args.tests else None,
            host=args.host,
            port=args.port,
            token=chosen_token(args.token, args.token_file, os.environ),
            **games,
        )
    except (RuleError, ValueError, LogFormatError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        if str(exc.strerror).startswith("cannot listen on"):  # the live feed's sockets
            print(f"error: {exc.strerror}", file=sys.stderr)
        elif exc.errno in (errno.EADDRINUSE, errno.EADDRNOTAVAIL, errno.EACCES):
            where = f"cannot serve on {args.host}:{args.port}: "
            print(f"error: {where}{exc.strerror}", file=sys.stderr)
        else:
            print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


def _endpoint(text: str, default: tuple[str, int], interface: str) -> Any:
    """``ADDR:PORT``, ``ADDR`` or ``:PORT`` as a live feed endpoint (``none``: not listened)."""
    from ..rules.sources.live import Endpoint

    if text.lower() == "none":
        return None
    addr, sep, port = text.rpartition(":")
    if not sep:
        addr, port = text, str(default[1])
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"{text!r}: expected ADDR:PORT, ADDR or :PORT") from None
    if not 0 <= number <= 65535:
        raise ValueError(f"{text!r}: the port must be 0 to 65535")
    endpoint = Endpoint(addr or default[0], number, interface)
    try:
        endpoint.multicast  # noqa: B018 - validates the address
    except ValueError:
        raise ValueError(f"{text!r}: {endpoint.address!r} is not an IPv4 address") from None
    return endpoint


_ENDPOINT = re.compile(r"^(\d{1,3}(\.\d{1,3}){3})?(:\d+)?$|^none$", re.IGNORECASE)


def _split_tracker(values: list[str] | None) -> tuple[str | None, str | None]:
    """``serve --tracker`` values as ``(endpoint, source name)``: ``ADDR:PORT``, ``:PORT`` or an
    IPv4 address is where to listen, anything else the tracker source to show."""
    endpoint = name = None
    for v in values or []:
        if _ENDPOINT.match(v) and v:
            if endpoint is not None:
                raise ValueError(f"--tracker {v}: one tracker address at most ({endpoint} given)")
            endpoint = v
        else:
            if name is not None:
                raise ValueError(f"--tracker {v!r}: one tracker source at most ({name!r} given)")
            name = v
    return endpoint, name


def _add_tracker_option(p: argparse.ArgumentParser) -> None:
    """``--tracker NAME`` (analyze, cut, report): applied by ``MatchLog.open(tracker=)``,
    i.e. :func:`rolecall.rules.sources.trackers.choose_tracker`."""
    p.add_argument(
        "--tracker",
        metavar="NAME",
        default=None,
        help="which tracker, by source name or uuid, when several published "
        "(default: the one that sent most packets)",
    )


def _serve_games(args: argparse.Namespace) -> dict[str, Any]:
    """``serve``'s match-log or live-feed options, checked (``ValueError`` says what is wrong)."""
    tracker_at, tracker_name = _split_tracker(args.tracker)
    live_flags = [f for f in ("vision", "referee", "interface") if getattr(args, f)]
    if tracker_at is not None:
        live_flags.insert(0, "tracker ADDR:PORT")
    if args.log and args.live:
        raise ValueError("--log and --live: show a match log or the live game, not both")
    if (args.log or args.live) and args.scenario:
        raise ValueError("--scenario cannot be used with --log or --live")
    if live_flags and not args.live:
        raise ValueError(f"--{live_flags[0]} needs --live")
    if (args.source != "auto" or args.rate is not None or args.at is not None) and not args.log:
        raise ValueError("--source, --rate and --at need --log")
    if args.us is not None and not (args.log or args.live):
        raise ValueError("--us needs --log or --live")
    if tracker_name is not None and not (args.log or args.live):
        raise ValueError("--tracker NAME needs --log or --live")
    if args.log:
        match: dict[str, object] = {"us": args.us or "yellow", "source": args.source}
        if tracker_name is not None:
            match["tracker"] = tracker_name
        if args.rate is not None:
            match["rate"] = args.rate
        if args.at is not None:
            match["at"] = args.at
        return {"log": Path(args.log), "match": match}
    if args.live:
        from ..rules.sources.live import REFEREE, TRACKER, VISION
        from .games.live_source import LiveOptions

        us = (args.us or "yellow").lower()
        if us not in ("yellow", "blue"):
            raise ValueError(f"--us with --live is a colour, yellow or blue, not {args.us!r}")
        iface = args.interface or ""
        vision = _endpoint(
            args.vision or f"{VISION.address}:{VISION.port}", (VISION.address, VISION.port), iface
        )
        if tracker_name is not None and tracker_at is None:
            tracker_at = f"{TRACKER.address}:{TRACKER.port}"  # a source asked for: listen to it
        tracker = (
            _endpoint(tracker_at, (TRACKER.address, TRACKER.port), iface) if tracker_at else None
        )
        referee = _endpoint(
            args.referee or f"{REFEREE.address}:{REFEREE.port}", (REFEREE.address, 10003), iface
        )
        if vision is None and tracker is None:
            raise ValueError("--vision none needs --tracker: the board needs positions")
        return {
            "live": LiveOptions(
                vision=vision, tracker=tracker, referee=referee, us=us, tracker_name=tracker_name
            )
        }
    return {}


def cmd_check(args: argparse.Namespace) -> int:
    from ..rules.testing.check import check_paths

    playbook = None
    if args.rules:
        try:
            playbook = _load_rules(args.rules)
        except RuleError as exc:
            print(f"{exc}")
            print("0 passed, 1 failed")
            return 1
    missing = [p for p in args.paths if not Path(p).exists()]
    for p in missing:
        print(f"{p}: no such file or folder")
    playbooks: list[RuleError] = []
    results, skipped = check_paths(
        [p for p in args.paths if Path(p).exists()], playbook, step=args.step, playbooks=playbooks
    )
    for err in playbooks:  # rules files a glob named: skipped as in a folder, said once each
        print(f"{err.location}: skipped: {err.message}")
    printed: set[str] = set()
    for r in results:
        for f in r.failures:
            line = f"{f}  [{r.name}]"
            if line not in printed:  # a broken rules file shared by several files: once each
                printed.add(line)
                print(line)
    if args.verbose:
        named = {str(Path(e.location.file)) for e in playbooks if e.location is not None}
        for s in skipped:
            if s not in named:
                print(f"{s}: no expect: block (or a rules file in a folder), skipped")
    groups: dict[str, list[bool]] = {}
    for r in results:
        if r.rules:
            groups.setdefault(r.rules, []).append(r.passed)
    if len(groups) > 1:
        for rules, outcomes in groups.items():
            ok = sum(outcomes)
            print(f"rules {rules}: {ok} passed, {len(outcomes) - ok} failed")
    passed = sum(r.passed for r in results)
    failed = len(results) - passed + len(missing)
    if not results and not missing:
        print("no expectations found (scenario files need an expect: block)")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 and results else 1


def cmd_analyze(args: argparse.Namespace) -> int:
    if args.log is not None:
        return cmd_analyze_log(args)
    if args.scenario is None:
        print("error: analyze needs a SCENARIO file or --log FILE", file=sys.stderr)
        return 2
    from ..rules.costs import cost_text
    from ..rules.scenario import load_scenario
    from ..rules.testing.check import analyze_records, missing_rules

    scenario = load_scenario(args.scenario)
    if not args.rules and (missing := missing_rules(scenario)) is not None:
        raise missing
    rules = args.rules or scenario.rules_path
    playbook = _load_rules(None if rules is None else str(rules))
    records = analyze_records(scenario, playbook, team=args.team)
    failing = sum(bool(frame.errors) for frame, _ in records)
    if args.json:
        import json

        data = [rec for _, rec in records]
        print(json.dumps(data if scenario.keyframes else data[0], indent=2))
    else:
        for frame, rec in records:
            head = f"t={rec['t']:g} s: " if scenario.keyframes else ""
            unit = frame.cost_unit  # m, or s under cost: time
            print(
                f"{head}situation {rec['situation']}  bottleneck {rec['bottleneck']:.3f} {unit}"
                f"  total {rec['total']:.3f} {unit}  ({rec['hysteresis']})"
            )
            costs = {c["robot"]: cost_text(c) for c in rec["costs"]}
            moved = {m.robot: m for m in frame.moves.values() if m.moved}
            moved.update({r: m for r, m in frame.holding.items() if m.moved})
            for rid, role in frame.roles.items():
                target = frame.targets.get(rid)
                if target is None and rid in frame.holding:
                    target = frame.holding[rid].point
                where = f" -> ({target.x:.2f}, {target.y:.2f})" if target else ""
                m = moved.get(rid)
                if m is not None:
                    where += (
                        f" (moved from ({m.coach.x:.2f}, {m.coach.y:.2f}): {', '.join(m.rules)})"
                    )
                key = frame.assignment.get(rid)
                task = f" [{key}]" if key is not None and key != role else ""
                note = "  (standing in as keeper)" if rid == frame.stand_in_keeper else ""
                if rid in costs:
                    note += f"  {costs[rid]}"
                print(f"  robot {rid:>2}: {role}{task}{where}{note}")
            if frame.held:
                optimum = ", ".join(
                    f"{rid} -> {key}"
                    for rid, key in sorted(frame.optimal_assignment.items())
                    if frame.assignment.get(rid) != key
                )
                print(
                    f"  held: the optimum ({rec['optimal_bottleneck']:.3f} {unit},"
                    f" total {rec['optimal_total']:.3f} {unit}) would give {optimum}"
                )
            for t in frame.dropped:
                print(f"  dropped: {t.key}")
            for ft in rec["failed"]:
                what = (
                    "the keeper's task"
                    if ft["task"] == "keeper"
                    else f"situation {ft['situation']!r}, task {ft['task']} ({ft['role']})"
                    + ("" if ft["item"] is None else f", item {ft['item']}")
                )
                print(f"  failed: {what}: {ft['error']}")
            for e in frame.errors:
                print(f"  error: {e}")
            for v in frame.violations:
                print(f"  illegal (before legalisation): {v.text}")
            for v in frame.blocked:
                print(f"  blocked (before legalisation): {v.text}")
            for stand in rec.get("standing", []):
                print(f"  in a zone now: {stand['message']}")
    if failing:
        print(
            f"error: rule errors in {failing} of {len(records)} frame"
            f"{'' if len(records) == 1 else 's'}; the failing tasks are missing",
            file=sys.stderr,
        )
        return 1
    return 0


def cmd_lint(args: argparse.Namespace) -> int:
    from ..rules.testing.lint import lint_playbook, sample_worlds

    try:
        playbook = _load_rules(args.rules)
    except RuleError as exc:
        print(f"{exc}")
        print("1 error (the rules do not load)")
        return 1
    worlds = sample_worlds()
    findings = lint_playbook(playbook, worlds=worlds)
    for f in findings:
        print(f)
    errors = sum(f.is_error for f in findings)
    notes = len(findings) - errors
    print(
        f"{errors} error{'' if errors == 1 else 's'}, {notes} note{'' if notes == 1 else 's'}"
        f" ({playbook.filename} on {len(worlds)} sample worlds: both divisions,"
        " every referee command)"
    )
    return 1 if errors else 0


def _log_time(text: str) -> float:
    from ..rules.review.logs import parse_time

    try:
        return parse_time(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_log_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--us",
        default="yellow",
        metavar="COLOR|TEAM",
        help="our team: yellow, blue or a team name from the log (default yellow)",
    )
    p.add_argument(
        "--source",
        choices=("auto", "vision", "tracker"),
        default="auto",
        help="positions from SSL-Vision's cameras or a tracker (default: tracker if logged)",
    )
    _add_tracker_option(p)


def cmd_analyze_log(args: argparse.Namespace) -> int:
    from ..rules.review.commands import run_analyze

    playbook = _load_rules(args.rules)
    return run_analyze(
        args.log,
        playbook,
        us=args.us,
        team=args.team,
        start=args.start,
        end=args.end,
        rate=args.rate,
        source=args.source,
        as_json=args.json,
        tracker=args.tracker,
    )


def cmd_cut(args: argparse.Namespace) -> int:
    from ..rules.review.commands import run_cut

    playbook = None if args.no_expect else _load_rules(args.rules)
    return run_cut(
        args.log,
        args.output,
        playbook,
        us=args.us,
        team=args.team,
        at=args.at,
        to=args.to,
        every=args.every,
        source=args.source,
        tracker=args.tracker,
    )


def cmd_report(args: argparse.Namespace) -> int:
    from ..rules.review.report_run import run_report

    if args.jobs < 1:
        print("error: --jobs must be at least 1", file=sys.stderr)
        return 1
    return run_report(
        args.log,
        _load_rules(args.rules),
        us=args.us,
        rules=args.rules,
        tracker=args.tracker,
        source=args.source,
        output=args.output,
        as_json=args.json,
        jobs=args.jobs,
    )


def cmd_import_snapshot(args: argparse.Namespace) -> int:
    from ..rules.testing.snapshots import import_snapshot

    playbook = None if args.no_expect else _load_rules(args.rules)
    text = import_snapshot(
        args.snapshot,
        us=args.us,
        field=args.field,
        yellow_defends=args.yellow_defends,
        playbook=playbook,
        team=args.team,
    )
    from ..rules.files import atomic_write

    try:
        atomic_write(args.output, text)
    except OSError as exc:
        print(f"error: cannot write {args.output}: {exc.strerror}", file=sys.stderr)
        return 1
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


def cmd_audit(args: argparse.Namespace) -> int:
    from ..rules.files import atomic_write
    from ..rules.testing.audit import (
        DEFAULT_OUTPUT,
        audit,
        clean_audit_note,
        format_report,
        print_progress,
        rules_reference,
        worst_scenario,
    )

    playbook = _load_rules(args.rules)
    if args.worlds < 1:
        print("error: --worlds must be at least 1", file=sys.stderr)
        return 2
    report = audit(
        playbook,
        seed=args.seed,
        per_command=args.worlds,
        team=args.team,
        progress=None if args.quiet else print_progress,
    )
    print(format_report(report, name=args.rules or "the shipped playbook"))
    out = Path(args.out or DEFAULT_OUTPUT)
    key = rules_reference(args.rules, out) if args.rules else None
    text = worst_scenario(report, rules=args.rules, rules_key=key)
    if text is None:
        print(clean_audit_note(None if args.out == "-" else out))
    elif args.out != "-":
        try:
            atomic_write(out, text)
        except OSError as exc:
            print(f"error: cannot write {out}: {exc.strerror}", file=sys.stderr)
            return 1
        print(f"worst example written to {out} (rolecall check {out} fails until it is legal)")
    return 0 if report.violations == 0 and not report.errors else 1


def cmd_compare(args: argparse.Namespace) -> int:
    from ..rules.review.compare import run_compare

    rules = args.rules
    if rules is None and args.scenarios and args.log is None and args.worlds is None:
        from ..rules.scenario import load_scenario

        named = load_scenario(args.scenarios[0]).rules_path  # as analyze: the scenario's rules
        rules = None if named is None else str(named)
    return run_compare(
        _load_rules(rules),
        scenarios=args.scenarios,
        log=args.log,
        worlds=args.worlds,
        seed=args.seed,
        team=args.team,
        us=args.us,
        start=args.start,
        end=args.end,
        rate=args.rate,
        tracker=args.tracker,
        source=args.source,
        as_json=args.json,
        quiet=args.quiet,
    )


def cmd_demo_log(args: argparse.Namespace) -> int:
    from ..rules.sources.demo import write_demo

    try:
        count = write_demo(args.output, seed=args.seed)
    except OSError as exc:
        print(f"error: cannot write {args.output}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(
        f"{args.output}: a demonstration match, {count:,} records (try: rolecall serve --log "
        f"{args.output})"
    )
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    if args.browser and args.json:
        print(
            "rolecall bench: --json prints the server's tables; --browser's are text only",
            file=sys.stderr,
        )
        return 2
    if args.browser:
        from .bench import browser as browser_bench

        return browser_bench.main(["--seconds", "6", "--drags", "3"] if args.quick else [])
    from .bench import board as board_bench
    from .bench import compare as compare_bench
    from .bench import floor as floor_bench
    from .bench import frame as rules_bench
    from .bench import logs as log_bench
    from .bench import playback as playback_bench
    from .bench import solver as assign_bench
    from .bench.table import to_json

    runs = (
        (assign_bench, ["--quick"] if args.quick else []),
        (rules_bench, ["--frames", "100" if args.quick else "400"]),
        (floor_bench, ["--frames", "100", "--seconds", "10"] if args.quick else []),
        (board_bench, ["--frames", "60" if args.quick else "200"]),
        (log_bench, ["--quick"] if args.quick else []),
        (playback_bench, ["--frames", "120" if args.quick else "600"]),
        (compare_bench, ["--quick"] if args.quick else []),
    )
    if args.json:  # one object, a key per table, from the same data the text prints
        merged = {}
        for module, argv in runs:
            merged.update(module.tables(argv))
        print(to_json(merged))
        return 0
    code = 0
    for k, (module, argv) in enumerate(runs):
        if k:
            print()
        code |= module.main(argv)
    return code


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rolecall", description="Strategy board for RoboCup SSL coaches."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("serve", help="open the strategy board in the browser")
    p.add_argument(
        "--rules",
        help="rules file (default: the --scenario's rules: key, else the shipped playbook)",
    )
    p.add_argument(
        "--scenario", help="scenario or sequence file (default: the paper's Fig. 6 play)"
    )
    p.add_argument(
        "--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)"
    )
    p.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    p.add_argument(
        "--tests",
        metavar="DIR",
        help="folder 'Save as test' writes into (default ./scenarios, made when first used)",
    )
    p.add_argument(
        "--token",
        help="token pages must bring as ?token= (default: $ROLECALL_TOKEN, else none on "
        "127.0.0.1 and a new random one per start on any other --host)",
    )
    p.add_argument(
        "--token-file",
        metavar="PATH",
        help="read the token from this file's first line (not shown in the process list)",
    )
    g = p.add_argument_group("a recorded match (--log) or the game in front of you (--live)")
    g.add_argument("--log", metavar="FILE", help="an SSL game log (.log or .log.gz) to scrub")
    g.add_argument(
        "--us",
        default=None,
        metavar="COLOR|TEAM",
        help="our team: yellow, blue or (with --log) a team name from the log (default yellow)",
    )
    g.add_argument(
        "--source",
        choices=("auto", "vision", "tracker"),
        default="auto",
        help="with --log: positions from SSL-Vision or a tracker (default: tracker if logged)",
    )
    g.add_argument(
        "--rate",
        type=float,
        default=None,
        metavar="HZ",
        help="with --log: frames per second of match time analysed (default 30)",
    )
    g.add_argument(
        "--at",
        type=_log_time,
        default=None,
        metavar="T",
        help="with --log: open at T (m:ss; default: the first robots seen)",
    )
    g.add_argument(
        "--live",
        action="store_true",
        help="listen to SSL-Vision and the game controller and show the game",
    )
    g.add_argument(
        "--vision",
        metavar="ADDR:PORT",
        help="with --live: SSL-Vision's multicast group, or a unicast address to bind "
        "(default 224.5.23.2:10006; none: not listened)",
    )
    g.add_argument(
        "--tracker",
        nargs="?",
        action="append",
        const="224.5.23.2:10010",
        metavar="ADDR:PORT|NAME",
        help="with --live: positions from a tracker instead of vision (default 224.5.23.2:10010); "
        "a NAME (source name or uuid, --log or --live): which tracker when several publish "
        "(default: the one that sent most); give both as two --tracker",
    )
    g.add_argument(
        "--referee",
        metavar="ADDR:PORT",
        help="with --live: the game controller's group or a unicast address "
        "(default 224.5.23.1:10003; none: not listened)",
    )
    g.add_argument(
        "--interface",
        metavar="IP",
        help="with --live: the address of the network interface that joins the multicast "
        "groups (default: the system's choice)",
    )
    p.set_defaults(func=cmd_serve)

    p = sub.add_parser("check", help="run scenario files' expectations headlessly")
    p.add_argument(
        "--rules",
        help="rules file for every scenario (default: each scenario's rules:, else the shipped "
        "playbook)",
    )
    p.add_argument(
        "-v", "--verbose", action="store_true", help="also list files without expectations"
    )
    p.add_argument(
        "--step",
        type=_seconds,
        default=None,
        metavar="SECONDS",
        help="in sequences, also run the worlds between keyframes every SECONDS, interpolated "
        "as the app plays them (default: keyframes only)",
    )
    p.add_argument("paths", nargs="+", metavar="PATH", help="scenario files or folders")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser(
        "lint", help="run every definition, situation and task on sample worlds; report errors"
    )
    p.add_argument("--rules", help="rules file (default: the shipped playbook)")
    p.set_defaults(func=cmd_lint)

    p = sub.add_parser("analyze", help="print a scenario's situation, tasks and assignment")
    p.add_argument(
        "--rules", help="rules file (default: the scenario's rules:, else the shipped playbook)"
    )
    p.add_argument(
        "--team", choices=("us", "them"), default="us", help="whose analyzer (default us)"
    )
    p.add_argument(
        "--json", action="store_true", help="JSON output (one record per frame for a sequence)"
    )
    p.add_argument("scenario", metavar="SCENARIO", nargs="?")
    p.add_argument("--log", metavar="FILE", help="an SSL game log (.log or .log.gz) instead")
    p.add_argument(
        "--from",
        dest="start",
        type=_log_time,
        default=0.0,
        metavar="T",
        help="with --log: start, seconds or m:ss from the log's start (default 0)",
    )
    p.add_argument(
        "--to",
        dest="end",
        type=_log_time,
        default=None,
        metavar="T",
        help="with --log: end (default: the end of the log)",
    )
    p.add_argument(
        "--rate", type=float, default=60.0, help="with --log: frames per second (default 60)"
    )
    _add_log_options(p)
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("cut", help="cut a moment or a stretch of a game log as a scenario file")
    p.add_argument("--log", required=True, metavar="FILE", help="the SSL game log")
    p.add_argument("--at", required=True, type=_log_time, metavar="T", help="seconds or m:ss")
    p.add_argument(
        "--to", type=_log_time, default=None, metavar="T", help="end of a stretch (a sequence)"
    )
    p.add_argument(
        "--every", type=float, default=0.25, help="seconds between a stretch's keyframes"
    )
    p.add_argument("--rules", help="rules whose decisions the expect: blocks pin")
    p.add_argument(
        "--team", choices=("us", "them"), default="us", help="whose analyzer the test checks"
    )
    p.add_argument("--no-expect", action="store_true", help="write the world only, no expect:")
    p.add_argument("-o", "--output", required=True, help="scenario file to write")
    _add_log_options(p)
    p.set_defaults(func=cmd_cut)

    p = sub.add_parser("report", help="a match (or a folder of matches) as an HTML report")
    p.add_argument("--log", required=True, metavar="FILE|DIR", help="a game log, or a folder")
    p.add_argument("--rules", help="rules file (default: the shipped playbook)")
    p.add_argument(
        "-o",
        "--output",
        help="the page to write (default <log>.html); for a folder, the folder (default report)",
    )
    p.add_argument("--json", action="store_true", help="print the report's numbers as JSON")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="worker processes (folder)")
    _add_log_options(p)
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("import-snapshot", help="a TIGERs Sumatra snapshot as a scenario file")
    p.add_argument("snapshot", metavar="FILE.json")
    p.add_argument("-o", "--output", required=True, help="scenario file to write")
    p.add_argument("--us", choices=("yellow", "blue"), default="yellow", help="our colour")
    p.add_argument(
        "--field",
        choices=("division_a", "division_b"),
        default="division_a",
        help="the field (snapshots do not store it; default division_a)",
    )
    p.add_argument(
        "--yellow-defends",
        choices=("auto", "negative", "positive"),
        default="auto",
        help="which goal yellow defends, x < 0 or x > 0 (default: read off the keepers)",
    )
    p.add_argument("--rules", help="rules whose decisions the expect: block pins")
    p.add_argument(
        "--team", choices=("us", "them"), default="us", help="whose analyzer the test checks"
    )
    p.add_argument("--no-expect", action="store_true", help="write the world only, no expect:")
    p.set_defaults(func=cmd_import_snapshot)
    p = sub.add_parser("audit", help="SSL-rule violations of a playbook on random legal worlds")
    p.add_argument("--rules", help="rules file (default: the shipped playbook)")
    p.add_argument(
        "--worlds",
        type=int,
        default=125,
        metavar="N",
        help="worlds per command and division (default 125: 6,000 worlds in all)",
    )
    p.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    p.add_argument(
        "--team", choices=("us", "them"), default="us", help="whose analyzer (default us)"
    )
    p.add_argument(
        "-o",
        "--out",
        metavar="FILE",
        help="where to write the worst example as a scenario (default ./audit-worst.yaml; "
        "'-' writes nothing)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_audit)

    p = sub.add_parser(
        "compare", help="assignment methods side by side: minimax, sum, greedy, ... per frame"
    )
    p.add_argument("scenarios", metavar="SCENARIO", nargs="*", help="scenario or sequence files")
    p.add_argument("--log", metavar="FILE", help="an SSL game log (.log or .log.gz) instead")
    p.add_argument(
        "--from", dest="start", type=_log_time, default=None, metavar="T", help="with --log: start"
    )
    p.add_argument("--to", dest="end", type=_log_time, default=None, metavar="T", help="end")
    p.add_argument(
        "--rate", type=float, default=10.0, metavar="HZ", help="with --log: frames per second"
    )
    _add_log_options(p)
    p.add_argument("--worlds", type=int, default=None, metavar="N", help="N random legal worlds")
    p.add_argument("--seed", type=int, default=0, help="with --worlds: sampling seed (default 0)")
    p.add_argument("--rules", help="rules file (default: the scenario's rules:, else shipped)")
    p.add_argument(
        "--team", choices=("us", "them"), default="us", help="whose analyzer (default us)"
    )
    p.add_argument("--json", action="store_true", help="every method on every frame, as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser(
        "demo-log", help="write a synthetic match (an SSL game log) to try the log commands on"
    )
    p.add_argument(
        "-o", "--output", default="demo.log.gz", help="the log to write (default demo.log.gz)"
    )
    p.add_argument("--seed", type=int, default=0, help="another seed, another match (default 0)")
    p.set_defaults(func=cmd_demo_log)

    p = sub.add_parser("bench", help="benchmark tables: solver and full frame")
    p.add_argument("--quick", action="store_true", help="fewer repeats, no 1000x1000")
    p.add_argument(
        "--json",
        action="store_true",
        help="print every table as one JSON object (a key per table: title, units, rows, notes)",
    )
    p.add_argument(
        "--browser",
        action="store_true",
        help="instead: playback rate and release-to-redraw in headless Chromium, beside a "
        "bare viser app (needs chromium and playwright)",
    )
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130
    except RuleError as exc:  # rules or a scenario that do not load: a located message
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader went away (``rolecall check -v | head``): stop quietly, as other
        # command-line tools do; Python's own flush at exit must not fail again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, the shell's code for it


if __name__ == "__main__":
    raise SystemExit(main())
