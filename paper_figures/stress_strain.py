"""Stress–strain curves of finished biaxial runs, and the PNGs that show them.

:func:`load_curve` reads a run's compression time series and aligns its strain on the linear
regime (:func:`refdem.metrics.align_on_linear_regime`); :func:`plot_curves` draws σ1 and the
relative cell volume of named curves against that strain; :func:`write_png` writes a figure
of one or more such panels.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from refdem.io import read_csv, write_figure_png
from refdem.metrics import align_on_linear_regime


@dataclass(frozen=True)
class Curve:
    """The compression record of one run; arrays of shape (K,) over the K samples.

    ``aligned_strain`` is ``strain`` shifted so that the linear regime passes through the
    origin (docs/model.md#biaxial-compression), ``stiffness`` [N/m] the slope of that regime.
    """

    strain: np.ndarray
    aligned_strain: np.ndarray
    sigma1: np.ndarray
    volume: np.ndarray
    stiffness: float


def load_curve(folder: str | Path) -> Curve:
    """Read ``folder/compression/timeseries.csv`` of a finished run."""
    columns = read_csv(Path(folder) / "compression" / "timeseries.csv")
    if not columns or "strain" not in columns:
        raise ValueError(f"{folder} has no compression time series")
    side_stress = float(np.mean(0.5 * (columns["sigma3_left"] + columns["sigma3_right"])))
    aligned, stiffness = align_on_linear_regime(columns["strain"], columns["sigma1"], baseline=side_stress)
    return Curve(columns["strain"], aligned, columns["sigma1"], columns["volume"], stiffness)


def plot_curves(curves: dict, stress_ax, volume_ax=None) -> None:
    """sigma1 vs aligned eps1 [%] (and the cell volume relative to its start vs eps1) of named curves.

    The volume is divided by its value at the start of the compression: the particle areas
    differ between shape variants (by about 20 % between c-0 % and c-30 %), so absolute
    volumes would set the curves apart by the particles' area, not by how the cells dilate.
    """
    for name, curve in curves.items():
        line, = stress_ax.plot(100 * curve.aligned_strain, curve.sigma1, label=name, linewidth=1.2)
        if volume_ax is not None:
            volume_ax.plot(100 * curve.aligned_strain, curve.volume / curve.volume[0], color=line.get_color(),
                           linewidth=1.2)
    stress_ax.set_ylabel("σ1 at the lid [N/m]")
    stress_ax.legend(fontsize=8)
    if volume_ax is not None:
        volume_ax.set_ylabel("cell volume / start volume")
        volume_ax.set_xlabel("strain ε1 [%] (aligned on the linear regime)")
    else:
        stress_ax.set_xlabel("strain ε1 [%] (aligned on the linear regime)")


def write_png(path: str | Path, draw, panels: int = 2, title: str = "") -> Path:
    """A PNG (Agg, no pyplot state) of ``draw(axes)``; ``axes`` is one axes or a pair."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6, 3 + 2.5 * (panels - 1)), layout="constrained")
    axes = figure.subplots(panels, 1, sharex=True) if panels > 1 else figure.subplots()
    draw(axes)
    if title:
        (axes[0] if panels > 1 else axes).set_title(title, fontsize=9)
    return write_figure_png(path, figure)
