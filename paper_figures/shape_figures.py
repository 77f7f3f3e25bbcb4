"""Write the shape figures (paper Figs. 1, 3, 4, 6) as PNG files; ``refdem shapes --out DIR``.

Each figure module provides ``compute(config) -> data``, ``plot(data, ax)`` (``ax`` one
matplotlib Axes, or a sequence of ``PANEL_COUNT`` Axes), ``FIGURE_SIZE`` and
``PANEL_COUNT``. Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg
canvas, so no interactive backend or pyplot state is involved.
"""

from __future__ import annotations

import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from refdem.paper_figures import (
    fig1_overlap,
    fig3_characteristic_length,
    fig4_shapes,
    fig6_size_distribution,
)
from refdem.io import write_figure_png

SHAPE_FIGURES = {
    "fig1_overlap": fig1_overlap,
    "fig3_characteristic_length": fig3_characteristic_length,
    "fig4_shapes": fig4_shapes,
    "fig6_size_distribution": fig6_size_distribution,
}
"""File stem → figure module."""

DOTS_PER_INCH = 150


def write_shape_figures(out_dir) -> list[Path]:
    """Compute and draw every shape figure with its default config.

    Parameters
    ----------
    out_dir : str or Path
        Directory for the PNG files (created if missing).

    Returns
    -------
    list of Path
        The written files, ``<out_dir>/<stem>.png`` in the order of :data:`SHAPE_FIGURES`.
    """
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, module in SHAPE_FIGURES.items():
        figure = Figure(figsize=module.FIGURE_SIZE, layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.subplots(1, module.PANEL_COUNT)
        module.plot(module.compute({}), axes)
        path = directory / f"{stem}.png"
        write_figure_png(path, figure, dpi=DOTS_PER_INCH)
        written.append(path)
    return written


if __name__ == "__main__":
    for written_path in write_shape_figures(sys.argv[1] if len(sys.argv) > 1 else "."):
        print(written_path)
