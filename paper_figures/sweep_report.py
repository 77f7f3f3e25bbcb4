"""The report of a sweep: every run's strength and stiffness, and their stress–strain curves.

``refdem sweep SWEEP.toml --out DIR`` writes ``DIR/results.md`` and ``DIR/curves.png`` when its
runs have finished (a finished run is read, never redone).
"""

from __future__ import annotations

from pathlib import Path

from refdem.paper_figures.biaxial_runs import load_curve, plot_curves, run_dir, strength, write_png
from refdem.biaxial import BiaxialCell
from refdem.io import atomic_write_text


def compute(cells: list[BiaxialCell], out_dir: str | Path) -> dict:
    """label -> (cell, Curve) of the finished runs of ``cells`` in ``out_dir``."""
    return {cell.label: (cell, load_curve(run_dir(out_dir, cell))) for cell in cells}


def markdown(data: dict) -> str:
    """One table row per run: peak sigma1, its strain, the strain of minimal volume, stiffness."""
    lines = [
        "| run | particles | lid speed [m/s] | dt/T | peak σ1 [N/m] | ε1 at peak [%] | ε1 at min volume [%] | stiffness [N/m] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, (cell, curve) in data.items():
        result = strength(curve)
        lines.append(
            f"| {label} | {cell.particles} | {cell.lid_speed:g} | {cell.dt_fraction:g} | {result.peak_sigma1:.4g} | "
            f"{100 * result.peak_strain:.2f} | {100 * result.min_volume_strain:.2f} | {result.stiffness:.3g} |"
        )
    return "\n".join(lines) + "\n"


def write(cells: list[BiaxialCell], out_dir: str | Path, title: str) -> list[Path]:
    """Write ``results.md`` and ``curves.png`` of the sweep into ``out_dir``."""
    out_dir = Path(out_dir)
    data = compute(cells, out_dir)
    table = atomic_write_text(out_dir / "results.md", f"# {title}\n\n{markdown(data)}")
    curves = {label: curve for label, (_, curve) in data.items()}
    figure = write_png(out_dir / "curves.png", lambda axes: plot_curves(curves, axes[0], axes[1]), 2, title)
    return [table, figure]
