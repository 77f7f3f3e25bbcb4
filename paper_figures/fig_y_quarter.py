"""The paper's remark (§4) that with a quarter of the Young's modulus the interlocking effect
vanishes: c-0 % and c-30 % (four monomers) at elongation 1.0 with Y/4 = 2.5e6 N/m, next to
the same pair at Y."""

from __future__ import annotations

from pathlib import Path

from refdem.paper_figures.biaxial_runs import base_cell, config_settings, run_curves, variant
from refdem.paper_figures.stress_strain import plot_curves, write_png

PANEL_COUNT = 2

QUARTER_MAX_STRAIN = 0.07
"""At Y/4 the c-30 % quick run stopped at eps1 = 7.58 % (runaway-overlap guard: the lid's
overlap with one small monomer reached 0.25 of its area — the asperities are being "pulled
through", the paper's point), so both Y/4 runs end at 7 %."""


def quarter_modulus(cell):
    """``cell`` with Y/4, half the ``dt_fraction`` and at most ``QUARTER_MAX_STRAIN``.

    Half the fraction keeps the absolute time step of the Y runs: T = pi sqrt(m/Y) doubles at
    Y/4, and the side-wall servo step dx = dt²/M·F (docs/model.md#walls-and-the-pressure-servo)
    grows with dt²; with dt = T/10
    at Y/4 it drove a wall into a c-30 % monomer (runaway overlap 0.253 > 0.25 at step 347 of
    the quick preparation).
    """
    return variant(cell, youngs_modulus=cell.youngs_modulus / 4, dt_fraction=cell.dt_fraction / 2,
                   max_strain=min(cell.max_strain, QUARTER_MAX_STRAIN))


def variants(base) -> dict:
    """Legend -> BiaxialCell."""
    cells = {}
    for constriction in (0.0, 0.30):
        at_y = variant(base, elongation=1.0, constriction=constriction, monomers=4, characteristic_length="cluster")
        cells[f"c-{round(100 * constriction)} %, Y/4"] = quarter_modulus(at_y)
        cells[f"c-{round(100 * constriction)} %, Y"] = at_y
    return cells


def compute(config: dict | None = None) -> dict:
    """Run (or reuse) the four variants; returns legend -> :class:`~refdem.paper_figures.stress_strain.Curve`."""
    settings = config_settings(config)
    return run_curves(settings, variants(base_cell(settings["mode"])))


def plot(data: dict, ax) -> None:
    """``ax``: (stress axes, volume axes)."""
    plot_curves(data, ax[0], ax[1])


def write(config: dict | None = None) -> list[Path]:
    settings = config_settings(config)
    data = compute(settings)
    return [write_png(Path(settings["out_dir"]) / "fig_y_quarter.png", lambda ax: plot(data, ax), PANEL_COUNT,
                      "Y/4: interlocking of c-30 % at a quarter of the Young's modulus")]
