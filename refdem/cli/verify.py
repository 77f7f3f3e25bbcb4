"""``refdem verify`` and ``refdem accuracy``: the verification suites on the command line.

``refdem verify [--quick|--full] [--out DIR] [--engine E]`` runs the checks of
:mod:`refdem.verification.suite` and writes ``report.md``, ``results.json`` and PNGs (exit code 1 if
any check fails). ``refdem accuracy [--out DIR]`` runs the accuracy-cost study alone.
Registered by :mod:`refdem.cli` through :func:`register`.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from refdem.cli.front_door import epilog
from refdem.simulation import DEFAULT_ENGINE, ENGINES


def register(commands) -> None:
    """Add the ``verify`` and ``accuracy`` subcommands to an argparse subparsers object."""
    verify = commands.add_parser("verify", help="run the verification suites and write their report",
                                 epilog=epilog("verify"), formatter_class=argparse.RawDescriptionHelpFormatter)
    level = verify.add_mutually_exclusive_group()
    level.add_argument("--quick", dest="mode", action="store_const", const="quick",
                       help="the CI suite, a few minutes (default)")
    level.add_argument("--full", dest="mode", action="store_const", const="full",
                       help="the full suite and the accuracy-cost study (< 30 min)")
    verify.set_defaults(mode="quick")
    verify.add_argument("--out", default="verification-report", help="report folder (default: verification-report)")
    verify.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE)
    verify.set_defaults(handler=command_verify)

    accuracy = commands.add_parser("accuracy", help="what accuracy costs in time: error vs wall-clock study",
                                   epilog=epilog("accuracy"), formatter_class=argparse.RawDescriptionHelpFormatter)
    accuracy.add_argument("--out", default="verification-report", help="report folder (default: verification-report)")
    accuracy.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE)
    accuracy.set_defaults(handler=command_accuracy)


def command_verify(arguments) -> int:
    from refdem.verification.suite import run_suite

    start = time.perf_counter()
    results = run_suite(arguments.mode, Path(arguments.out), engine=arguments.engine,
                        progress=lambda line: print(f"[verify] {line}", file=sys.stderr))
    failed = [result for result in results if not result.passed]
    for result in failed:
        print(f"[verify] FAILED {result.name}: measured {result.measured:.6g}, expected {result.expected:.6g} "
              f"({result.comparison}, tolerance {result.tolerance:.3g})", file=sys.stderr)
    print(f"[verify] {len(results) - len(failed)}/{len(results)} passed in {time.perf_counter() - start:.0f} s; "
          f"report in {Path(arguments.out) / 'report.md'}", file=sys.stderr)
    return 1 if failed else 0


def command_accuracy(arguments) -> int:
    from refdem.verification.accuracy_cost import run_study

    summary = run_study(Path(arguments.out), engine=arguments.engine)
    print(f"[accuracy] {summary}; wrote {Path(arguments.out) / 'accuracy_cost.md'}", file=sys.stderr)
    return 0
