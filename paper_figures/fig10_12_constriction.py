"""Paper Figs. 10–12: sigma1 vs eps1 and volume vs eps1 for constrictions c-0/15/20/30 %
(four monomers, cluster length) at elongation 1.0 (Fig. 10), 1.4 (Fig. 11), 1.8 (Fig. 12)."""

from __future__ import annotations

from pathlib import Path

from refdem.paper_figures.biaxial_runs import base_cell, config_settings, run_curves, variant
from refdem.paper_figures.stress_strain import plot_curves, write_png

CONSTRICTIONS = (0.0, 0.15, 0.20, 0.30)
FIGURE_OF_ELONGATION = {1.0: 10, 1.4: 11, 1.8: 12}
PANEL_COUNT = 2


def variants(base, elongation: float) -> dict:
    """Legend -> BiaxialCell for one elongation."""
    return {f"c-{round(100 * constriction)} %": variant(base, elongation=elongation, constriction=constriction,
                                                         monomers=4, characteristic_length="cluster")
            for constriction in CONSTRICTIONS}


def all_variants(base) -> dict:
    """Every variant of the three figures, keyed (elongation, legend)."""
    return {(elongation, name): cell for elongation in FIGURE_OF_ELONGATION
            for name, cell in variants(base, elongation).items()}


def compute(config: dict | None = None) -> dict:
    """Run (or reuse) the twelve variants; returns elongation -> (legend ->
    :class:`~refdem.paper_figures.stress_strain.Curve`)."""
    settings = config_settings(config)
    base = base_cell(settings["mode"])
    curves = run_curves(settings, {f"{key[0]} {key[1]}": cell for key, cell in all_variants(base).items()})
    return {elongation: {name: curves[f"{elongation} {name}"] for name in variants(base, elongation)}
            for elongation in FIGURE_OF_ELONGATION}


def plot(data: dict, ax) -> None:
    """One elongation's curves (legend -> Curve); ``ax``: (stress axes, volume axes)."""
    plot_curves(data, ax[0], ax[1])


def write(config: dict | None = None) -> list[Path]:
    settings = config_settings(config)
    data = compute(settings)
    return [write_png(Path(settings["out_dir"]) / f"fig{number}_constriction_e{elongation:g}.png",
                      lambda ax, curves=data[elongation]: plot(curves, ax), PANEL_COUNT,
                      f"Fig. {number}: non-convex particles, elongation {elongation:g}")
            for elongation, number in FIGURE_OF_ELONGATION.items()]
