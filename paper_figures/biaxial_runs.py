"""The base cells of the paper's simulation figures (Figs. 5, 7, 9–12), and their runs.

Every figure asks for a set of :class:`refdem.biaxial.BiaxialCell` variants of one base
cell (``QUICK_FIGURE_CELL`` for CI, :data:`refdem.biaxial.PAPER_CELL` with the paper's settings). Each variant runs in
its own folder ``OUT/runs/<cell.label>/`` (:func:`refdem.campaigns.scheduler.run_variants`);
variants shared between figures (e.g. c-0 %, elongation 1.0, four monomers appears in Figs. 9
and 10) have the same label and therefore run once, and a finished run is never redone.
:func:`run_curves` runs a figure's variants and loads their curves; :func:`final_simulation`
restores the last state of a finished run.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from refdem.biaxial.cell import PAPER_CELL, QUICK_CELL, BiaxialCell
from refdem.biaxial.compression import compression_simulation
from refdem.biaxial.preparation import PREPARED, Prepared
from refdem.campaigns.scheduler import run_variants
from refdem.io import load_npz
from refdem.paper_figures.stress_strain import load_curve
from refdem.runner import load_checkpoint
from refdem.simulation import Simulation

QUICK_FIGURE_CELL = replace(
    QUICK_CELL, particles=100, lid_speed=0.025, max_strain=0.08, dt_fraction=0.1, output_every=100,
    max_settle_time=1.0, max_overlap_fraction=0.5, servo_mass_factor=0.01,
)
"""CI size, derived from the quick cell of ``refdem run biaxial`` (:data:`refdem.biaxial.QUICK_CELL`):
the quick figure set runs 19 variants in the test suite, so each is smaller and faster:
100 particles, lid 0.025 m/s to 8 % strain, dt = T/10, and the campaign's runaway-overlap
guard of 0.5 (at 0.25 the Y/4 clusters stop at 5 % strain on a physical lid overlap,
docs/biaxial.md §6), and five times the paper's servo mass: with the paper's, the servo of a
cell this light oscillates against the stiffer contacts of the monomer characteristic length
and never holds σ3 (docs/biaxial.md §3.1). The isotropic protocol prepares such a cell to
every end criterion in about 0.4 s of simulated time.
One run (c-30 %, elongation 1.8, four monomers, to 5 % at 0.025 m/s) took 44 s on the
shared 2-core machine.
"""

MODES = {"quick": QUICK_FIGURE_CELL, "full": PAPER_CELL}


def base_cell(mode: str) -> BiaxialCell:
    """The base cell of ``mode`` (``"quick"`` or ``"full"``)."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {sorted(MODES)}, got {mode!r}")
    return MODES[mode]


def variant(base: BiaxialCell, **changes) -> BiaxialCell:
    """``base`` with ``changes`` (BiaxialCell fields) applied."""
    return replace(base, **changes)


def final_simulation(cell: BiaxialCell, folder: str | Path) -> Simulation:
    """The compression simulation of a finished run, restored to its last checkpoint."""
    folder = Path(folder)
    checkpoint = folder / "compression" / "checkpoint.npz"
    simulation = compression_simulation(cell, Prepared.load(folder / PREPARED), engine=str(load_npz(checkpoint)["engine"]))
    load_checkpoint(checkpoint, simulation)
    return simulation


def config_settings(config: dict | None) -> dict:
    """``config`` with defaults: mode "quick", out_dir ".", workers 2, scheduler None, seeds (1,)."""
    settings = {"mode": "quick", "out_dir": ".", "workers": 2, "scheduler": None, "seeds": None, **(config or {})}
    unknown = set(settings) - {"mode", "out_dir", "workers", "scheduler", "seeds"}
    if unknown:
        raise ValueError(f"unknown figure config keys: {sorted(unknown)}")
    base_cell(settings["mode"])
    if settings["seeds"] is None:
        settings["seeds"] = (base_cell(settings["mode"]).seed,)
    return settings


def run_curves(config: dict | None, cells: dict) -> dict:
    """Run the named variants ``cells`` (legend -> BiaxialCell) and load their curves."""
    settings = config_settings(config)
    folders = run_variants(cells.values(), settings["out_dir"], settings["workers"], settings["scheduler"])
    return {name: load_curve(folders[cell.label]) for name, cell in cells.items()}
