"""Paper Fig. 5: the compression cell — floor, lid, side walls and particles — at the end
of the compression, particles coloured by the sum of their contact force magnitudes.

The run shown is the c-30 %, elongation 1.0 variant of Fig. 10 (shared, not rerun)."""

from __future__ import annotations

import sys
from pathlib import Path

from refdem.campaigns.scheduler import run_dir, run_variants
from refdem.paper_figures.biaxial_runs import base_cell, config_settings, final_simulation, variant
from refdem.biaxial_pictures import FRAMES_FOLDER, write_compression_gif
from refdem.render import Snapshot, draw_snapshot, snapshot, write_snapshot_png

PANEL_COUNT = 1


def variants(base) -> dict:
    """Legend -> BiaxialCell (one run)."""
    return {"c-30 %, elongation 1.0": variant(base, elongation=1.0, constriction=0.30, monomers=4,
                                              characteristic_length="cluster")}


def compute(config: dict | None = None) -> Snapshot:
    """Run (or reuse) the variant and take the snapshot of its final state."""
    settings = config_settings(config)
    (cell,) = variants(base_cell(settings["mode"])).values()
    folders = run_variants([cell], settings["out_dir"], settings["workers"], settings["scheduler"])
    return snapshot(final_simulation(cell, folders[cell.label]))


def plot(data: Snapshot, ax) -> None:
    """Walls grey, particles coloured by force (view: the whole inner cell and the walls)."""
    draw_snapshot(data, ax)


def write(config: dict | None = None) -> list[Path]:
    """``fig5_cell.png``, and ``fig5_compression.gif`` when the run recorded its frames (runs
    started by ``refdem figures`` do)."""
    settings = config_settings(config)
    data = compute(settings)
    written = [write_snapshot_png(data, Path(settings["out_dir"]) / "fig5_cell.png",
                                  f"Fig. 5: compression cell at t = {data.time:.3g} s")]
    (cell,) = variants(base_cell(settings["mode"])).values()
    compression = run_dir(settings["out_dir"], cell) / "compression"
    if (compression / FRAMES_FOLDER).is_dir():
        written.append(write_compression_gif(compression, Path(settings["out_dir"]) / "fig5_compression.gif",
                                             "Fig. 5 cell, c-30 %, elongation 1.0"))
    else:
        print(f"[refdem] no animation frames in {compression} (a run from before they were recorded); "
              "fig5_compression.gif not written", file=sys.stderr)
    return written
