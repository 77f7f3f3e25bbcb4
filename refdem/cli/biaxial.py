"""``refdem run biaxial``: the paper's biaxial test from the command line, with its plot.

Without options it runs the embedded default scene — the quick cell
(:data:`refdem.biaxial.QUICK_CELL`) that finishes in a few minutes on two cores — and writes
``stress_strain.png`` next to the CSV.
``--particles 1400 --elongation 1.4 --constriction 0.2 --monomers 4 ...`` gives any variant.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from refdem.biaxial.cell import PAPER_CELL, PREPARATIONS, QUICK_CELL, BiaxialCell, changed_cell
from refdem.biaxial.criteria import PreparationFailed
from refdem.biaxial.pipeline import run_cell
from refdem.biaxial_pictures import CompressionRecorder, write_prepared_picture, write_run_pictures
from refdem.io import read_csv, write_figure_png
from refdem.runner import RunInterrupted

CELL_FIELD_OPTIONS = ("particles", "elongation", "constriction", "monomers", "characteristic_length",
                      "youngs_modulus", "seed", "max_strain", "lid_speed", "preparation")
"""Options of :func:`add_biaxial_arguments` that replace a BiaxialCell field of the same name."""
CELL_OPTIONS = CELL_FIELD_OPTIONS + ("paper", "animate", "force_compression")
"""Every option of :func:`add_biaxial_arguments` (attribute names)."""


def add_biaxial_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("biaxial cell (with 'biaxial' or a [biaxial_cell] file)")
    group.add_argument("--particles", type=int, help="number of particles (paper: 1400)")
    group.add_argument("--elongation", type=float, help="1.0, 1.4, 1.8 in the paper")
    group.add_argument("--constriction", type=float, help="0, 0.15, 0.2, 0.3 in the paper")
    group.add_argument("--monomers", type=int, help="convex monomers per particle: 1, 2 or 4")
    group.add_argument("--characteristic-length", choices=("cluster", "monomer"))
    group.add_argument("--youngs-modulus", type=float, help="[N/m], paper 1e7")
    group.add_argument("--seed", type=int)
    group.add_argument("--max-strain", type=float, help="stop at this lid strain")
    group.add_argument("--lid-speed", type=float, help="[m/s], paper 0.01")
    group.add_argument("--preparation", choices=PREPARATIONS,
                       help="preparation protocol (docs/biaxial.md section 3): isotropic (default) or deposited")
    group.add_argument("--force-compression", action="store_true", default=None,
                       help="compress even when the preparation missed an end criterion (the run is flagged in "
                            "summary.json and left out of every verdict)")
    group.add_argument("--animate", action="store_true", default=None,
                       help="also write compression.gif (particles coloured by contact force)")
    group.add_argument("--paper", action="store_true", default=None,
                       help="start from the paper's cell (1400 particles, sample every 1000 steps, "
                            "10 %% strain) instead of the quick cell")


def cell_from_arguments(arguments, base: BiaxialCell | None = None) -> BiaxialCell:
    """The quick (or, with ``--paper``, the paper's) cell with every option the user gave
    replaced; ValueError on bad values."""
    changes = {
        name: getattr(arguments, name) for name in CELL_FIELD_OPTIONS if getattr(arguments, name, None) is not None
    }
    if changes.get("constriction", 0) and "monomers" not in changes:
        changes["monomers"] = 4
    if base is None:
        base = PAPER_CELL if getattr(arguments, "paper", False) else QUICK_CELL
    return changed_cell(base, changes, lambda key: f"--{key.replace('_', '-')}")


def plot_stress_strain(csv_path: Path, png_path: Path, title: str) -> Path:
    """Stress–strain (lid) and volume–strain plot of one run, as PNG."""
    from matplotlib.figure import Figure

    columns = read_csv(csv_path)
    figure = Figure(figsize=(6, 6), layout="constrained")
    stress_axes, volume_axes = figure.subplots(2, 1, sharex=True)
    stress_axes.plot(100 * columns["strain"], columns["sigma1"], color="tab:red", label="σ1 (lid)")
    stress_axes.plot(100 * columns["strain"], 0.5 * (columns["sigma3_left"] + columns["sigma3_right"]),
                     color="tab:blue", label="σ3 (side walls)")
    stress_axes.set_ylabel("stress [N/m]")
    stress_axes.legend()
    stress_axes.set_title(title, fontsize=9)
    volume_axes.plot(100 * columns["strain"], columns["volume"], color="black")
    volume_axes.set_xlabel("strain ε1 [%]")
    volume_axes.set_ylabel("cell volume (area) [m²]")
    return write_figure_png(png_path, figure)


def run_biaxial(arguments, base: BiaxialCell | None = None) -> int:
    """Run the cell given by ``base`` (e.g. from a TOML file) or the quick cell, modified by
    the command-line options."""
    cell = cell_from_arguments(arguments, base)
    out_dir = Path(arguments.out)
    print(f"[refdem] biaxial cell {cell.label} -> {out_dir}", file=sys.stderr)
    animate = bool(getattr(arguments, "animate", False))
    recorder = CompressionRecorder(out_dir / "compression", cell.max_strain, cell.output_every,
                                   getattr(arguments, "vtk_every", 0), animate)
    try:
        result = run_cell(cell, out_dir, progress=not arguments.quiet, engine=arguments.engine, on_output=recorder,
                          force_compression=bool(getattr(arguments, "force_compression", False)))
    except RunInterrupted as interrupted:
        print(f"[refdem] {interrupted}", file=sys.stderr)
        return 130
    except PreparationFailed as failed:
        print(f"[refdem] {failed}", file=sys.stderr)
        return 2
    pictures = [plot_stress_strain(result.out_dir / "timeseries.csv", out_dir / "stress_strain.png", cell.label)]
    pictures += write_run_pictures(result.out_dir, out_dir, cell.label, animate)
    pictures.append(write_prepared_picture(cell, out_dir, arguments.engine))
    print(f"[refdem] wrote {result.out_dir / 'timeseries.csv'} and " + ", ".join(path.name for path in pictures),
          file=sys.stderr)
    return 0
