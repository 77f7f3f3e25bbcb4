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
import tomllib
from dataclasses import fields, replace
from pathlib import Path

from refdem.biaxial import BiaxialCell

FIGURE_MODULES = {
    "fig5": "paper_figures.fig5_cell",
    "fig7": "paper_figures.fig7_elongation",
    "fig9": "paper_figures.fig9_composite",
    "fig10_12": "paper_figures.fig10_12_constriction",
    "y_quarter": "paper_figures.fig_y_quarter",
    "results": "paper_figures.results_table",
}
"""Figure name (``--only``) -> module with ``compute(config)``, ``plot(data, ax)``, ``write(config)``."""

CELL_FIELDS = tuple(field.name for field in fields(BiaxialCell))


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
                seeds: tuple[int, ...] | None = None) -> list[Path]:
    """Run all variants of ``names`` in one pool, then write each figure; returns the files.

    The run of Fig. 5 also records its compression as an animation (``fig5_compression.gif``).

    ``seeds`` (default: the base cell's seed) are the seeds of the results table; the
    figures show the base cell's seed.
    """
    from paper_figures.biaxial_runs import base_cell, run_variants

    unknown = [name for name in names if name not in FIGURE_MODULES]
    if unknown:
        raise ValueError(f"unknown figure name(s) {unknown}; choose from {sorted(FIGURE_MODULES)}")
    base = base_cell(mode)
    seeds = tuple(seeds or (base.seed,))
    cells = [cell for name in names for cell in _variants_of(name, base, seeds)]
    animate = {cell.label for cell in _figure_module("fig5").variants(base).values()} if "fig5" in names else set()
    run_variants(cells, out_dir, workers, scheduler, animate)
    config = {"mode": mode, "out_dir": str(out_dir), "workers": workers, "scheduler": scheduler, "seeds": seeds}
    written = []
    for name in names:
        written += _figure_module(name).write(config)
    return written


def load_sweep(path: str | Path) -> list[BiaxialCell]:
    """The cells of a sweep file (``[[runs]]`` tables of BiaxialCell fields).

    Raises
    ------
    ValueError
        On a missing or empty ``runs`` list, any other top-level key, a key that is not a
        BiaxialCell field (naming the run and the key), or a bad value.
    """
    with open(path, "rb") as stream:
        try:
            document = tomllib.load(stream)
        except tomllib.TOMLDecodeError as error:
            raise ValueError(f"{path}: not valid TOML: {error}") from None
    extra = sorted(set(document) - {"runs"})
    if extra:
        raise ValueError(f"{path}: unknown top-level key(s) {extra}; a sweep has only [[runs]] tables")
    runs = document.get("runs")
    if not isinstance(runs, list) or not runs or not all(isinstance(run, dict) for run in runs):
        raise ValueError(f"{path}: needs at least one [[runs]] table")
    cells = []
    for index, run in enumerate(runs):
        unknown = sorted(set(run) - set(CELL_FIELDS))
        if unknown:
            raise ValueError(f"{path}: runs[{index}] has unknown key(s) {unknown}; allowed: {list(CELL_FIELDS)}")
        try:
            cells.append(BiaxialCell(**run))
        except (TypeError, ValueError) as error:
            raise ValueError(f"{path}: runs[{index}]: {error}") from None
    return cells


def _command_figures(arguments) -> int:
    mode = "full" if arguments.full else "quick"
    names = arguments.only or list(FIGURE_MODULES)
    out_dir = Path(arguments.out or f"figures-{mode}")
    started = time.perf_counter()
    for path in run_figures(names, mode, out_dir, arguments.workers, arguments.scheduler, arguments.seeds):
        print(path)
    print(f"[refdem] figures ({mode}) done in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0


def _command_sweep(arguments) -> int:
    from paper_figures import sweep_report
    from paper_figures.biaxial_runs import run_variants

    cells = load_sweep(arguments.sweep)
    out_dir = Path(arguments.out or f"sweep-{Path(arguments.sweep).stem}")
    started = time.perf_counter()
    for label, folder in run_variants(cells, out_dir, arguments.workers, arguments.scheduler).items():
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


def _add_execution_arguments(parser) -> None:
    parser.add_argument("--workers", type=_workers, default=2, help="local worker processes (default 2)")
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")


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
