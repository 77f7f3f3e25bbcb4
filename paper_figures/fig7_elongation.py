"""Paper Fig. 7: sigma1 vs eps1 (aligned on the linear regime) and the cell volume vs eps1
for convex dodecagons (one monomer) of elongation 1.0, 1.4 and 1.8, same seed (same areas)."""

from __future__ import annotations

from pathlib import Path

from refdem.paper_figures.biaxial_runs import base_cell, config_settings, run_curves, variant
from refdem.paper_figures.stress_strain import plot_curves, write_png

ELONGATIONS = (1.0, 1.4, 1.8)
PANEL_COUNT = 2


def variants(base) -> dict:
    """Legend -> BiaxialCell."""
    return {f"elongation {elongation:g}": variant(base, elongation=elongation, monomers=1, constriction=0.0)
            for elongation in ELONGATIONS}


def compute(config: dict | None = None) -> dict:
    """Run (or reuse) the three variants; returns legend -> :class:`~refdem.paper_figures.stress_strain.Curve`."""
    settings = config_settings(config)
    return run_curves(settings, variants(base_cell(settings["mode"])))


def plot(data: dict, ax) -> None:
    """``ax``: (stress axes, volume axes)."""
    plot_curves(data, ax[0], ax[1])


def write(config: dict | None = None) -> list[Path]:
    settings = config_settings(config)
    data = compute(settings)
    return [write_png(Path(settings["out_dir"]) / "fig7_elongation.png", lambda ax: plot(data, ax), PANEL_COUNT,
                      "Fig. 7: convex dodecagons, increasing elongation")]
