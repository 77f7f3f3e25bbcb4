"""``refdem figures`` and ``refdem sweep``: the paper's simulation figures and free sweeps.

``refdem figures [--quick|--full] [--out DIR] [--only NAME ...] [--seeds S ...] [--workers N]
[--scheduler ADDR]`` runs every biaxial variant the chosen figures need (once each, resumable, in
``DIR/runs/<label>``) and writes the PNGs and ``results.md`` into ``DIR``.

``refdem figures --paper [--out DIR]`` writes the paper campaign's ``results.md`` and
figures from the runs already in ``DIR/runs`` (it runs nothing; missing runs are listed as
left).

``refdem sweep SWEEP.toml [--workers N] [--scheduler ADDR] [--engine E] [--out DIR]`` runs a
list of cells, one ``[[runs]]`` table each with :class:`refdem.biaxial.BiaxialCell` fields and
an optional ``name`` (the run's folder, default the cell's label), in the file's order, e.g.::

    report = "runs"

    [[runs]]
    name = "small"
    particles = 16
    max_strain = 0.005

    [[runs]]
    particles = 16
    elongation = 1.8

The optional top-level ``report`` names what is written from the finished runs: ``"runs"``
(default: a table and the curves), ``"accuracy"`` (what accuracy costs), ``"paper"`` (the
paper campaign's results and figures, per preparation protocol).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from refdem.campaigns.scheduler import RunsStopped, run_variants
from refdem.campaigns.sweep_file import read_sweep
from refdem.paper_figures.figure_sets import FIGURE_MODULES, run_figures
from refdem.paper_figures.sweep_reports import write_sweep_report
from refdem.runner import RunInterrupted
from refdem.simulation import ENGINES
from refdem.cli.front_door import epilog
from refdem.cli.options import positive_integer, refuse_given

DEFAULT_WORKERS = 2


def _command_figures(arguments) -> int:
    if arguments.paper:
        from refdem.paper_figures import paper_report

        refuse_given(arguments, ("only", "seeds", "scheduler", "workers", "engine"),
                     "--paper runs nothing: it writes every figure from the finished runs")
        started = time.perf_counter()
        for path in paper_report.write(Path(arguments.out or "figures-paper")):
            print(path)
        print(f"[refdem] paper results written in {time.perf_counter() - started:.0f} s", file=sys.stderr)
        return 0
    mode = "full" if arguments.full else "quick"
    names = arguments.only or list(FIGURE_MODULES)
    if "results" not in names:
        refuse_given(arguments, ("seeds",), "used only by the results table; add 'results' to --only")
    _refuse_workers_with_scheduler(arguments)
    out_dir = Path(arguments.out or f"figures-{mode}")
    started = time.perf_counter()
    for path in run_figures(names, mode, out_dir, arguments.workers or DEFAULT_WORKERS, arguments.scheduler,
                            arguments.seeds, arguments.engine):
        print(path)
    print(f"[refdem] figures ({mode}) done in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0


def _command_sweep(arguments) -> int:
    _refuse_workers_with_scheduler(arguments)
    sweep = read_sweep(arguments.sweep)
    out_dir = Path(arguments.out or f"sweep-{Path(arguments.sweep).stem}")
    started = time.perf_counter()
    workers = arguments.workers or DEFAULT_WORKERS
    status = 0
    if arguments.report_only:
        refuse_given(arguments, ("scheduler", "workers", "engine"), "--report-only runs nothing")
        for path in write_sweep_report(sweep, out_dir, f"Sweep {Path(arguments.sweep).name}"):
            print(path)
        return 0
    try:
        folders = run_variants(sweep.runs.values(), out_dir, workers, arguments.scheduler, arguments.engine,
                               names=sweep.runs, in_order=True)
        for name, folder in folders.items():
            print(f"{name}\t{folder}")
    except RunsStopped as stopped:
        print(f"[refdem] runs stopped: {stopped}", file=sys.stderr)
        status = 3
    except RunInterrupted as interrupted:
        print(f"[refdem] {interrupted}", file=sys.stderr)
        return 130
    for path in write_sweep_report(sweep, out_dir, f"Sweep {Path(arguments.sweep).name}"):
        print(path)
    print(f"[refdem] sweep of {len(sweep.runs)} run(s) done in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return status


def _refuse_workers_with_scheduler(arguments) -> None:
    if arguments.scheduler is not None:
        refuse_given(arguments, ("workers",), "not used with --scheduler (the cluster's workers run the cells)")


def _add_execution_arguments(parser) -> None:
    parser.add_argument("--workers", type=positive_integer, help=f"local worker processes (default {DEFAULT_WORKERS})")
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")
    parser.add_argument("--engine", choices=ENGINES, default=None,
                        help="simulation engine (default: compiled, or vectorized without numba)")


def register(commands) -> None:
    """Add the ``figures`` and ``sweep`` sub-commands to the ``refdem`` parser."""
    figures = commands.add_parser("figures", help="the paper's figures from biaxial simulations",
                                  epilog=epilog("figures"), formatter_class=argparse.RawDescriptionHelpFormatter)
    size = figures.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="CI size (default)")
    size.add_argument("--full", action="store_true", help="the paper's size: 1400 particles (hours)")
    size.add_argument("--paper", action="store_true",
                      help="only write the paper campaign's results.md and figures from the runs in --out")
    figures.add_argument("--out", default=None, help="output folder (default figures-quick / figures-full)")
    figures.add_argument("--only", nargs="+", metavar="NAME", choices=sorted(FIGURE_MODULES),
                         help=f"only these figures: {', '.join(FIGURE_MODULES)}")
    figures.add_argument("--seeds", nargs="+", type=int, metavar="SEED",
                         help="seeds of the results table (default: the base cell's seed 1)")
    _add_execution_arguments(figures)
    figures.set_defaults(handler=_command_figures)

    sweep = commands.add_parser("sweep", help="run a TOML list of biaxial cells in parallel (resumable)",
                                epilog=epilog("sweep"), formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep.add_argument("sweep", help="sweep file with [[runs]] tables of BiaxialCell fields")
    sweep.add_argument("--out", default=None, help="output folder (default sweep-<file name>)")
    sweep.add_argument("--report-only", action="store_true",
                       help="only write the sweep's report from the finished runs in --out")
    _add_execution_arguments(sweep)
    sweep.set_defaults(handler=_command_sweep)
