"""The README's first figure: the paper's biaxial test at its size, and one prepared cell.

Left: lid stress σ1 and cell volume / initial volume against strain for the solid
elongations 1.0, 1.4 and 1.8 (mean over the finished seeds of the default protocol, unaligned
strain); right: the prepared ε 1.8 cell of the lowest finished seed, as ``prepared.png`` draws it
(:func:`refdem.biaxial_pictures.draw_prepared`). Reads the run folders of
``docs/results/paper/runs`` (the prepared state is a run's ``prepared.npz``, which resuming
the sweep recomputes)::

    python -m refdem.paper_figures.front_figure --out docs/figures/front.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from refdem.biaxial.cell import PAPER_CELL
from refdem.biaxial.compression import compression_simulation
from refdem.biaxial.preparation import PREPARED, Prepared
from refdem.biaxial_pictures import draw_prepared
from refdem.io import write_figure_png
from refdem.campaigns.scheduler import is_finished
from refdem.paper_figures.stress_strain import load_curve
from refdem.paper_figures.paper_campaign import SEEDS, campaign_runs, run_name

ELONGATIONS = ("solid-e1.0", "solid-e1.4", "solid-e1.8")


def finished_folders(results: Path, variant_name: str) -> list[Path]:
    """The folders of the finished runs of ``variant_name`` under the default protocol."""
    runs = campaign_runs()
    names = [run_name(variant_name, seed, PAPER_CELL.preparation) for seed in SEEDS]
    return [results / "runs" / name for name in names if is_finished(runs[name], results / "runs" / name)]


def write(results: str | Path, out: str | Path) -> Path:
    """Draw the figure from the runs in ``results`` into the PNG ``out``."""
    from matplotlib.figure import Figure

    results = Path(results)
    figure = Figure(figsize=(10, 4.6), layout="constrained")
    left, right = figure.subfigures(1, 2, width_ratios=(1.15, 1))
    stress_axes, volume_axes = left.subplots(2, 1, sharex=True)
    for variant_name in ELONGATIONS:
        curves = [load_curve(folder) for folder in finished_folders(results, variant_name)]
        if not curves:
            continue
        grid = np.linspace(0.0, min(float(curve.strain[-1]) for curve in curves), 300)
        sigma1 = np.mean([np.interp(grid, curve.strain, curve.sigma1) for curve in curves], axis=0)
        volume = np.mean([np.interp(grid, curve.strain, curve.volume / curve.volume[0]) for curve in curves], axis=0)
        label = f"ε {variant_name.split('-e')[1]} ({len(curves)} seed{'s' if len(curves) > 1 else ''})"
        line, = stress_axes.plot(100 * grid, sigma1, linewidth=1.3, label=label)
        volume_axes.plot(100 * grid, volume, color=line.get_color(), linewidth=1.3)
    stress_axes.set_ylabel("σ1 at the lid [N/m]")
    stress_axes.legend(fontsize=8, title="solid dodecagons", title_fontsize=8)
    volume_axes.set_ylabel("volume / initial")
    volume_axes.set_xlabel("strain ε1 [%]")
    folders = finished_folders(results, ELONGATIONS[-1])
    if folders:
        folder = folders[0]
        cell = campaign_runs()[folder.name]
        left.suptitle(f"{cell.particles} particles, σ3 = {cell.side_pressure:g} N/m, lid {cell.lid_speed} m/s, "
                      f"{cell.preparation} preparation", fontsize=9)
        simulation = compression_simulation(cell, Prepared.load(folder / PREPARED))
        ax = right.subplots()
        colours = draw_prepared(ax, simulation)
        right.colorbar(colours, ax=ax, shrink=0.5, label="long axis from the horizontal [°]")
        right.suptitle(f"{folder.name} prepared; lines: contact forces", fontsize=9)
    return write_figure_png(out, figure, dpi=100, colours=64)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m refdem.paper_figures.front_figure",
                                     description="the README's first figure from the paper campaign's runs")
    parser.add_argument("--results", default="docs/results/paper", help="the campaign's folder")
    parser.add_argument("--out", default="docs/figures/front.png")
    arguments = parser.parse_args(argv)
    print(write(arguments.results, arguments.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
