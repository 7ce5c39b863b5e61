"""The ``rolecall`` command line: serve, check, analyze, lint, bench."""

from __future__ import annotations

import argparse
import errno
import math
import sys
from pathlib import Path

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
    from .server import serve

    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(
            f"warning: serving on {args.host}: anyone who can reach this address can use the app",
            file=sys.stderr,
        )
    try:
        serve(
            rules=Path(args.rules) if args.rules else None,
            scenario=Path(args.scenario) if args.scenario else None,
            host=args.host,
            port=args.port,
        )
    except RuleError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        if exc.errno in (errno.EADDRINUSE, errno.EADDRNOTAVAIL, errno.EACCES):
            where = f"cannot serve on {args.host}:{args.port}: "
            print(f"error: {where}{exc.strerror}", file=sys.stderr)
        else:
            print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from ..rules.check import check_paths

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
    results, skipped = check_paths(
        [p for p in args.paths if Path(p).exists()], playbook, step=args.step
    )
    printed: set[str] = set()
    for r in results:
        for f in r.failures:
            line = f"{f}  [{r.name}]"
            if line not in printed:  # a broken rules file shared by several files: once each
                printed.add(line)
                print(line)
    if args.verbose:
        for s in skipped:
            print(f"{s}: no expect: block, skipped")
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
    from ..rules.check import analyze_records
    from ..rules.scenario import load_scenario

    try:
        scenario = load_scenario(args.scenario)
        rules = args.rules or scenario.rules_path
        playbook = _load_rules(None if rules is None else str(rules))
    except RuleError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    records = analyze_records(scenario, playbook, team=args.team)
    failing = sum(bool(frame.errors) for frame, _ in records)
    if args.json:
        import json

        data = [rec for _, rec in records]
        print(json.dumps(data if scenario.keyframes else data[0], indent=2))
    else:
        for i, (frame, rec) in enumerate(records):
            head = f"frame {i + 1}: " if scenario.keyframes else ""
            unit = frame.cost_unit  # m, or s under cost: time
            print(
                f"{head}situation {rec['situation']}  bottleneck {rec['bottleneck']:.3f} {unit}"
                f"  total {rec['total']:.3f} {unit}  ({rec['hysteresis']})"
            )
            for rid, role in frame.roles.items():
                target = frame.targets.get(rid)
                where = f" -> ({target.x:.2f}, {target.y:.2f})" if target else ""
                key = frame.assignment.get(rid)
                task = f" [{key}]" if key is not None and key != role else ""
                note = "  (standing in as keeper)" if rid == frame.stand_in_keeper else ""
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
    if failing:
        print(
            f"error: rule errors in {failing} of {len(records)} frame"
            f"{'' if len(records) == 1 else 's'}; the failing tasks are missing",
            file=sys.stderr,
        )
        return 1
    return 0


def cmd_lint(args: argparse.Namespace) -> int:
    from ..rules.lint import lint_playbook, sample_worlds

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


def cmd_bench(args: argparse.Namespace) -> int:
    from ..assign import bench as assign_bench
    from ..rules import bench as rules_bench

    code = assign_bench.main(["--quick"] if args.quick else [])
    print()
    code |= rules_bench.main(["--frames", "100" if args.quick else "400"])
    return code


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rolecall", description="Strategy board for RoboCup SSL coaches."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("serve", help="open the strategy board in the browser")
    p.add_argument("--rules", help="rules file (default: the shipped playbook)")
    p.add_argument(
        "--scenario", help="scenario or sequence file (default: the paper's Fig. 6 play)"
    )
    p.add_argument(
        "--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)"
    )
    p.add_argument("--port", type=int, default=8080, help="port (default 8080)")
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
    p.add_argument("scenario", metavar="SCENARIO")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("bench", help="benchmark tables: solver and full frame")
    p.add_argument("--quick", action="store_true", help="fewer repeats, no 1000x1000")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
