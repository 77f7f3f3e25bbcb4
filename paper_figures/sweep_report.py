"""The report of a sweep: every run's strength and stiffness, and their stress–strain curves.

``refdem sweep SWEEP.toml --out DIR`` writes ``DIR/results.md`` and ``DIR/curves.png`` when its
runs have finished (a finished run is read, never redone).
"""

from __future__ import annotations

import math
from pathlib import Path

from refdem.paper_figures.stress_strain import load_curve, plot_curves, write_png
from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.summary import read_summary
from refdem.io import atomic_write_text
from refdem.metrics import Measures


def compute(runs: dict[str, BiaxialCell], out_dir: str | Path) -> dict:
    """name -> (cell, Curve, Measures) of the finished runs ``runs`` (folder name -> cell) in
    ``out_dir/runs``; the measures are those of each run's ``summary.json``
    (:mod:`refdem.biaxial.evaluation`)."""
    data = {}
    for name, cell in runs.items():
        folder = Path(out_dir) / "runs" / name
        data[name] = (cell, load_curve(folder), Measures(**read_summary(folder)["measures"]))
    return data


def _strain(value: float) -> str:
    return "–" if not math.isfinite(value) else f"{100 * value:.2f}"


def markdown(data: dict) -> str:
    """One table row per run: peak σ1, q and φ, the strains of peak q and of minimal volume
    (“–”: at the run's last sample), stiffness and σ3's mean, sd and range."""
    lines = [
        "| run | particles | lid speed [m/s] | dt/T | peak σ1 [N/m] | peak q [N/m] | peak φ [°] | ε1 at peak q [%] | "
        "ε1 at min volume [%] | stiffness [N/m] | σ3 mean ± sd [N/m] | σ3 range [N/m] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, (cell, _, measures) in data.items():
        lines.append(
            f"| {label} | {cell.particles} | {cell.lid_speed:g} | {cell.dt_fraction:g} | {measures.peak_sigma1:.4g} | "
            f"{measures.peak_deviator:.4g} | {measures.peak_friction_angle:.2f} | {_strain(measures.strain_at_peak)} | "
            f"{_strain(measures.strain_at_min_volume)} | {measures.stiffness:.3g} | "
            f"{measures.sigma3_mean:.5g} ± {measures.sigma3_sd:.3g} | {measures.sigma3_min:.5g}–{measures.sigma3_max:.5g} |"
        )
    return "\n".join(lines) + "\n"


def write(runs: dict[str, BiaxialCell], out_dir: str | Path, title: str) -> list[Path]:
    """Write ``results.md`` and ``curves.png`` of the sweep's ``runs`` (name -> cell) into ``out_dir``."""
    out_dir = Path(out_dir)
    data = compute(runs, out_dir)
    table = atomic_write_text(out_dir / "results.md", f"# {title}\n\n{markdown(data)}")
    curves = {label: curve for label, (_, curve, _) in data.items()}
    figure = write_png(out_dir / "curves.png", lambda axes: plot_curves(curves, axes[0], axes[1]), 2, title)
    return [table, figure]
