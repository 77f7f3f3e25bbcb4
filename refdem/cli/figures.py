"""``refdem figures`` and ``refdem sweep``: the paper's simulation figures and free sweeps.

``refdem figures [--quick|--full] [--out DIR] [--only NAME ...] [--seeds S ...] [--workers N]
[--scheduler ADDR]`` runs every biaxial variant the chosen figures need (once each, resumable, in
``DIR/runs/<label>``) and writes the PNGs and ``results.md`` into ``DIR``.

``refdem sweep SWEEP.toml [--workers N] [--scheduler ADDR] [--out DIR]`` runs a list of
cells, one ``[[runs]]`` table each with :class:`refdem.biaxial.BiaxialCell` fields, e.g.::

    [[runs]]
    particles = 16
    max_strain = 0.005

    [[runs]]
    particles = 16
    elongation = 1.8
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from refdem.biaxial import BiaxialCell
from refdem.cli.biaxial import cell_from_table
from refdem.scene import SceneError, read_toml
from refdem.simulation import ENGINES
from refdem.cli.options import refuse_given

FIGURE_MODULES = {
    "fig5": "refdem.paper_figures.fig5_cell",
    "fig7": "refdem.paper_figures.fig7_elongation",
    "fig9": "refdem.paper_figures.fig9_composite",
    "fig10_12": "refdem.paper_figures.fig10_12_constriction",
    "y_quarter": "refdem.paper_figures.fig_y_quarter",
    "results": "refdem.paper_figures.results_table",
}
"""Figure name (``--only``) -> module with ``compute(config)``, ``plot(data, ax)``, ``write(config)``."""

DEFAULT_WORKERS = 2


def _figure_module(name: str):
    return __import__(FIGURE_MODULES[name], fromlist=["write"])


def _variants_of(name: str, base, seeds) -> list:
    module = _figure_module(name)
    if name == "results":
        return [replace(cell, seed=seed) for cell in module.all_variants(base).values() for seed in seeds]
    if name == "fig10_12":
        return list(module.all_variants(base).values())
    return list(module.variants(base).values())


def run_figures(names, mode: str, out_dir: Path, workers: int, scheduler: str | None,
                seeds: tuple[int, ...] | None = None, engine: str | None = None) -> list[Path]:
    """Run all variants of ``names`` in one pool, then write each figure; returns the files.

    ``seeds`` (default: the base cell's seed) are the seeds of the results table; the
    figures show the base cell's seed.
    """
    from refdem.paper_figures.biaxial_runs import base_cell, run_variants

    unknown = [name for name in names if name not in FIGURE_MODULES]
    if unknown:
        raise ValueError(f"unknown figure name(s) {unknown}; choose from {sorted(FIGURE_MODULES)}")
    base = base_cell(mode)
    seeds = tuple(seeds or (base.seed,))
    cells = [cell for name in names for cell in _variants_of(name, base, seeds)]
    run_variants(cells, out_dir, workers, scheduler, engine)
    config = {"mode": mode, "out_dir": str(out_dir), "workers": workers, "scheduler": scheduler, "seeds": seeds}
    written = []
    for name in names:
        written += _figure_module(name).write(config)
    return written


def load_sweep(path: str | Path) -> list[BiaxialCell]:
    """The cells of a sweep file (``[[runs]]`` tables of BiaxialCell fields).

    Raises
    ------
    SceneError
        On a missing, unreadable or malformed file, a missing or empty ``runs`` list, any
        other top-level key, a key that is not a BiaxialCell field or a bad value (naming the
        file and the key, e.g. ``runs[2].seed``).
    """
    document = read_toml(path, "sweep file")
    extra = sorted(set(document) - {"runs"})
    if extra:
        raise SceneError(f"{path}: unknown top-level key {extra[0]!r}; a sweep has only [[runs]] tables")
    runs = document.get("runs")
    if not isinstance(runs, list) or not runs or not all(isinstance(run, dict) for run in runs):
        raise SceneError(f"{path}: needs at least one [[runs]] table")
    try:
        return [cell_from_table(run, f"runs[{index}]") for index, run in enumerate(runs)]
    except SceneError as error:
        raise SceneError(f"{path}: {error}") from None


def _command_figures(arguments) -> int:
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
    from refdem.paper_figures import sweep_report
    from refdem.paper_figures.biaxial_runs import run_variants

    _refuse_workers_with_scheduler(arguments)
    cells = load_sweep(arguments.sweep)
    out_dir = Path(arguments.out or f"sweep-{Path(arguments.sweep).stem}")
    started = time.perf_counter()
    workers = arguments.workers or DEFAULT_WORKERS
    for label, folder in run_variants(cells, out_dir, workers, arguments.scheduler, arguments.engine).items():
        print(f"{label}\t{folder}")
    for path in sweep_report.write(cells, out_dir, f"Sweep {Path(arguments.sweep).name}"):
        print(path)
    print(f"[refdem] sweep of {len(cells)} run(s) done in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0


def _workers(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def _refuse_workers_with_scheduler(arguments) -> None:
    if arguments.scheduler is not None:
        refuse_given(arguments, ("workers",), "not used with --scheduler (the cluster's workers run the cells)")


def _add_execution_arguments(parser) -> None:
    parser.add_argument("--workers", type=_workers, help=f"local worker processes (default {DEFAULT_WORKERS})")
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")
    parser.add_argument("--engine", choices=ENGINES, default=None,
                        help="simulation engine (default: compiled, or vectorized without numba)")


def register(commands) -> None:
    """Add the ``figures`` and ``sweep`` sub-commands to the ``refdem`` parser."""
    figures = commands.add_parser("figures", help="the paper's figures from biaxial simulations")
    size = figures.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="CI size (default)")
    size.add_argument("--full", action="store_true", help="the paper's size: 1400 particles (hours)")
    figures.add_argument("--out", default=None, help="output folder (default figures-quick / figures-full)")
    figures.add_argument("--only", nargs="+", metavar="NAME", choices=sorted(FIGURE_MODULES),
                         help=f"only these figures: {', '.join(FIGURE_MODULES)}")
    figures.add_argument("--seeds", nargs="+", type=int, metavar="SEED",
                         help="seeds of the results table (default: the base cell's seed 1)")
    _add_execution_arguments(figures)
    figures.set_defaults(handler=_command_figures)

    sweep = commands.add_parser("sweep", help="run a TOML list of biaxial cells in parallel (resumable)")
    sweep.add_argument("sweep", help="sweep file with [[runs]] tables of BiaxialCell fields")
    sweep.add_argument("--out", default=None, help="output folder (default sweep-<file name>)")
    _add_execution_arguments(sweep)
    sweep.set_defaults(handler=_command_sweep)
