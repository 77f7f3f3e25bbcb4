"""``refdem conformance MODULE:FUNCTION``: run a callable over the conformance kit.

``refdem conformance MODULE:FUNCTION [--kind overlap|contact_law|collision] [--case ID ...]
[--report FILE]`` imports FUNCTION from MODULE (the current folder is searched first), runs
it over the reference file of its kind, prints a table (cases, passed, the worst error and the
case where it occurs, the failing cases), writes a JSON report and exits with 1 when any case
fails. The kind is read from the callable's ``conformance_kind`` attribute (set by
:func:`refdem.conformance.conformance_kind`) unless ``--kind`` gives it. Registered by
:mod:`refdem.cli` through :func:`register`.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from pathlib import Path

from refdem.cli.front_door import epilog
from refdem.conformance import KINDS, check
from refdem.io import atomic_write_text


def register(commands) -> None:
    """Add the ``conformance`` subcommand to an argparse subparsers object."""
    conformance = commands.add_parser(
        "conformance", help="check another code's overlap, contact law or collisions against the reference kit",
        epilog=epilog("conformance"), formatter_class=argparse.RawDescriptionHelpFormatter)
    conformance.add_argument("target", help="the callable to check, as MODULE:FUNCTION")
    conformance.add_argument("--kind", choices=KINDS, default=None,
                             help="which kit (default: the callable's conformance_kind attribute)")
    conformance.add_argument("--case", action="append", default=None, metavar="ID",
                             help="check only this case (repeatable)")
    conformance.add_argument("--report", default=None,
                             help="JSON report file (default: conformance-<kind>.json)")
    conformance.set_defaults(handler=command_conformance)


def load_callable(target: str):
    """The object named by ``MODULE:FUNCTION``; ValueError with a one-line reason otherwise."""
    module_name, separator, attribute = target.partition(":")
    if not separator or not module_name or not attribute:
        raise ValueError(f"the target must be MODULE:FUNCTION, got {target!r}")
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ValueError(f"cannot import {module_name!r}: {error}") from error
    function = module
    for part in attribute.split("."):
        if not hasattr(function, part):
            raise ValueError(f"{module_name!r} has no attribute {attribute!r}")
        function = getattr(function, part)
    if not callable(function):
        raise ValueError(f"{target} is not callable")
    return function


def command_conformance(arguments) -> int:
    function = load_callable(arguments.target)
    kind = arguments.kind or getattr(function, "conformance_kind", None)
    if kind is None:
        raise ValueError(f"{arguments.target} does not say which kit it is for: give --kind "
                         f"({' | '.join(KINDS)})")
    report = check(kind, function, arguments.case)
    print(report.table())
    path = Path(arguments.report or f"conformance-{kind}.json")
    atomic_write_text(path, json.dumps(report.as_dict(), indent=1) + "\n")
    print(f"[conformance] {len(report.outcomes) - len(report.failures)}/{len(report.outcomes)} passed in "
          f"{report.seconds:.1f} s; report in {path}", file=sys.stderr)
    return 0 if report.passed else 1
