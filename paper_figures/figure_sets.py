"""The paper's simulation figures by name, and running a set of them.

``FIGURE_MODULES`` names the figures that ``refdem figures --only`` chooses from;
:func:`run_figures` runs the biaxial variants of the chosen figures in one pool (each variant
once, resumable, in ``OUT/runs/<label>``) and then writes each figure from the finished runs.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from refdem.campaigns.scheduler import run_variants
from refdem.paper_figures.biaxial_runs import base_cell

FIGURE_MODULES = {
    "fig5": "refdem.paper_figures.fig5_cell",
    "fig7": "refdem.paper_figures.fig7_elongation",
    "fig9": "refdem.paper_figures.fig9_composite",
    "fig10_12": "refdem.paper_figures.fig10_12_constriction",
    "y_quarter": "refdem.paper_figures.fig_y_quarter",
    "results": "refdem.paper_figures.results_table",
}
"""Figure name (``--only``) -> module with ``compute(config)``, ``plot(data, ax)``, ``write(config)``."""


def figure_module(name: str):
    """The module of the figure ``name`` (a key of :data:`FIGURE_MODULES`), imported."""
    return __import__(FIGURE_MODULES[name], fromlist=["write"])


def _variants_of(name: str, base, seeds) -> list:
    module = figure_module(name)
    if name == "results":
        return [replace(cell, seed=seed) for cell in module.all_variants(base).values() for seed in seeds]
    if name == "fig10_12":
        return list(module.all_variants(base).values())
    return list(module.variants(base).values())


def run_figures(names, mode: str, out_dir: Path, workers: int, scheduler: str | None,
                seeds: tuple[int, ...] | None = None, engine: str | None = None) -> list[Path]:
    """Run all variants of ``names`` in one pool, then write each figure; returns the files.

    The run of Fig. 5 also records its compression as an animation (``fig5_compression.gif``).

    ``seeds`` (default: the base cell's seed) are the seeds of the results table; the
    figures show the base cell's seed.
    """
    unknown = [name for name in names if name not in FIGURE_MODULES]
    if unknown:
        raise ValueError(f"unknown figure name(s) {unknown}; choose from {sorted(FIGURE_MODULES)}")
    base = base_cell(mode)
    seeds = tuple(seeds or (base.seed,))
    cells = [cell for name in names for cell in _variants_of(name, base, seeds)]
    animate = {cell.label for cell in figure_module("fig5").variants(base).values()} if "fig5" in names else set()
    run_variants(cells, out_dir, workers, scheduler, engine, animate=animate)
    config = {"mode": mode, "out_dir": str(out_dir), "workers": workers, "scheduler": scheduler, "seeds": seeds}
    written = []
    for name in names:
        written += figure_module(name).write(config)
    return written
