"""``refdem rerun RUN_DIR [--steps K]``: repeat the first K steps of a committed biaxial run."""

from __future__ import annotations

import argparse
import sys

from refdem.cli.front_door import epilog
from refdem.cli.options import positive_integer

DEFAULT_STEPS = 3000


def _command_rerun(arguments) -> int:
    from refdem.biaxial.rerun import OtherMachineCode, rerun

    try:
        comparison = rerun(arguments.run, arguments.steps)
    except OtherMachineCode as other:
        print(f"[refdem] {other}", file=sys.stderr)
        return 1
    if comparison.identical:
        print(f"[refdem] {arguments.run}: the first {arguments.steps} steps repeat bit for bit "
              f"({comparison.rows} CSV rows of {', '.join(comparison.stages)})")
        return 0
    print(f"[refdem] {arguments.run}: a row differs after {comparison.rows} identical rows: {comparison.difference}",
          file=sys.stderr)
    return 1


def register(commands) -> None:
    """Add the ``rerun`` sub-command to the ``refdem`` parser."""
    parser = commands.add_parser("rerun", help="repeat the first steps of a committed biaxial run and compare its rows",
                                 epilog=epilog("rerun"), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", help="a run folder with summary.json and its CSVs, e.g. docs/results/paper/runs/NAME")
    parser.add_argument("--steps", type=positive_integer, default=DEFAULT_STEPS,
                        help=f"steps to repeat from the run's start (default {DEFAULT_STEPS})")
    parser.set_defaults(handler=_command_rerun)
