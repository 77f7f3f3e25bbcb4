"""The report of a sweep: every run's strength and stiffness, and their stress–strain curves.

``refdem sweep SWEEP.toml --out DIR`` writes ``DIR/results.md`` and ``DIR/curves.png`` when its
runs have finished (a finished run is read, never redone).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from paper_figures.biaxial_runs import load_curve, plot_curves, strength, write_png
from refdem.biaxial import BiaxialCell
from refdem.io import atomic_write_text


def compute(runs: dict[str, BiaxialCell], out_dir: str | Path) -> dict:
    """name -> (cell, Curve) of the finished runs ``runs`` (folder name -> cell) in ``out_dir/runs``."""
    return {name: (cell, load_curve(Path(out_dir) / "runs" / name)) for name, cell in runs.items()}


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


def write(runs: dict[str, BiaxialCell], out_dir: str | Path, title: str) -> list[Path]:
    """Write ``results.md`` and ``curves.png`` of the sweep's ``runs`` (name -> cell) into ``out_dir``."""
    out_dir = Path(out_dir)
    data = compute(runs, out_dir)
    table = atomic_write_text(out_dir / "results.md", f"# {title}\n\n{markdown(data)}")
    # volumes relative to the start: particle areas differ between shape variants (c-X %)
    curves = {label: replace(curve, volume=curve.volume / curve.volume[0]) for label, (_, curve) in data.items()}

    def draw(axes):
        plot_curves(curves, axes[0], axes[1])
        axes[1].set_ylabel("cell volume / initial volume")

    figure = write_png(out_dir / "curves.png", draw, 2, title)
    return [table, figure]
