"""Paper Fig. 9: solid dodecagons with Young's modulus Y and 2Y, and the same shapes as
composites of four convex monomers (c-0 %) with the characteristic length of the cluster and
of the monomer (docs/model.md#contact-law), elongation 1.0."""

from __future__ import annotations

from pathlib import Path

from refdem.paper_figures.biaxial_runs import base_cell, config_settings, run_curves, variant
from refdem.paper_figures.stress_strain import plot_curves, write_png

PANEL_COUNT = 1


def variants(base) -> dict:
    """Legend -> BiaxialCell."""
    solid = variant(base, elongation=1.0, monomers=1, constriction=0.0)
    composite = variant(base, elongation=1.0, monomers=4, constriction=0.0)
    return {
        "solid, Y": solid,
        "solid, 2Y": variant(solid, youngs_modulus=2 * base.youngs_modulus),
        "composite c-0 %, cluster length": variant(composite, characteristic_length="cluster"),
        "composite c-0 %, monomer length": variant(composite, characteristic_length="monomer"),
    }


def compute(config: dict | None = None) -> dict:
    """Run (or reuse) the four variants; returns legend -> :class:`~refdem.paper_figures.stress_strain.Curve`."""
    settings = config_settings(config)
    return run_curves(settings, variants(base_cell(settings["mode"])))


def plot(data: dict, ax) -> None:
    plot_curves(data, ax)


def write(config: dict | None = None) -> list[Path]:
    settings = config_settings(config)
    data = compute(settings)
    return [write_png(Path(settings["out_dir"]) / "fig9_composite.png", lambda ax: plot(data, ax), PANEL_COUNT,
                      "Fig. 9: solid vs composite dodecagons")]
