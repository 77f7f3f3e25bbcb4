"""``results.md``: measured strength (peak q, :mod:`refdem.biaxial.evaluation`) and stiffness of
every figure variant, and the strength ratios next to the paper's claims (§4–5).

Paper claims: elongation 1.0 -> 1.8 raises the strength by about 1.7; constriction 0 -> 30 %
by about 1.5; both together by about 2.5; the peak strength coincides with the minimal volume
(reported here as the strains of peak q and of minimal volume). Every number is the mean
over the seeds, with the spread (min–max) over seeds when there is more than one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from refdem.paper_figures import fig5_cell, fig7_elongation, fig9_composite, fig10_12_constriction, fig_y_quarter
from refdem.campaigns.scheduler import run_variants
from refdem.paper_figures.biaxial_runs import base_cell, config_settings, variant
from refdem.biaxial.summary import read_summary
from refdem.io import atomic_write_text


@dataclass(frozen=True)
class VariantRow:
    """Per-seed values (S,) of one variant."""

    label: str
    peak_deviator: np.ndarray
    peak_strain: np.ndarray
    min_volume_strain: np.ndarray
    stiffness: np.ndarray


@dataclass(frozen=True)
class Ratio:
    """A strength ratio between two variants, per seed (S,), and the paper's value."""

    claim: str
    numerator: str
    denominator: str
    paper: float
    measured: np.ndarray


def all_variants(base) -> dict:
    """Label (without seed) -> BiaxialCell, over every figure."""
    cells = {}
    for group in (fig5_cell.variants(base), fig7_elongation.variants(base), fig9_composite.variants(base),
                  fig10_12_constriction.all_variants(base), fig_y_quarter.variants(base)):
        for cell in group.values():
            cells[_name(cell)] = cell
    return cells


def _name(cell) -> str:
    return cell.label.rsplit("-s", 1)[0]


def _ratio_definitions(base) -> list:
    """(claim, numerator cell, denominator cell, paper value)."""
    def m4(elongation, constriction):
        return variant(base, elongation=elongation, constriction=constriction, monomers=4,
                       characteristic_length="cluster")

    def m1(elongation):
        return variant(base, elongation=elongation, monomers=1, constriction=0.0)

    return [
        ("elongation 1.0 → 1.8, solid dodecagons", m1(1.8), m1(1.0), 1.7),
        ("elongation 1.0 → 1.8, c-0 % (4 monomers)", m4(1.8, 0.0), m4(1.0, 0.0), 1.7),
        ("constriction 0 → 30 %, elongation 1.0", m4(1.0, 0.3), m4(1.0, 0.0), 1.5),
        ("constriction 0 → 30 %, elongation 1.4", m4(1.4, 0.3), m4(1.4, 0.0), 1.5),
        ("constriction 0 → 30 %, elongation 1.8", m4(1.8, 0.3), m4(1.8, 0.0), 1.5),
        ("both: (e1.8, c-30 %) / (e1.0, c-0 %)", m4(1.8, 0.3), m4(1.0, 0.0), 2.5),
        ("constriction 0 → 30 %, e1.0, Y/4 (paper: effect vanishes)",
         fig_y_quarter.quarter_modulus(m4(1.0, 0.3)), fig_y_quarter.quarter_modulus(m4(1.0, 0.0)), 1.0),
    ]


def compute(config: dict | None = None) -> dict:
    """Run (or reuse) every variant for every seed; returns ``{"rows", "ratios", "seeds", "mode"}``."""
    settings = config_settings(config)
    base = base_cell(settings["mode"])
    seeds = tuple(settings["seeds"])
    cells = all_variants(base)
    seeded = [replace(cell, seed=seed) for cell in cells.values() for seed in seeds]
    folders = run_variants(seeded, settings["out_dir"], settings["workers"], settings["scheduler"])
    rows = {}
    for name, cell in cells.items():
        values = [read_summary(folders[replace(cell, seed=seed).label])["measures"] for seed in seeds]
        rows[name] = VariantRow(name, *(np.array([value[field] for value in values], dtype=float)
                                        for field in ("peak_deviator", "strain_at_peak", "strain_at_min_volume",
                                                      "stiffness")))
    ratios = [Ratio(claim, _name(top), _name(bottom), paper,
                    rows[_name(top)].peak_deviator / rows[_name(bottom)].peak_deviator)
              for claim, top, bottom, paper in _ratio_definitions(base)]
    return {"rows": rows, "ratios": ratios, "seeds": seeds, "mode": settings["mode"], "base": base}


def _spread(values: np.ndarray, digits: str) -> str:
    mean = format(float(np.mean(values)), digits)
    if len(values) == 1:
        return mean
    return f"{mean} ({format(float(np.min(values)), digits)}–{format(float(np.max(values)), digits)})"


def markdown(data: dict) -> str:
    """The results table as Markdown."""
    base = data["base"]
    lines = [
        f"# Biaxial results ({data['mode']} mode)", "",
        f"Cell: {base.particles} particles, lid {base.lid_speed} m/s to {100 * base.max_strain:g} % strain, "
        f"dt = T·{base.dt_fraction:g}, σ3 = {base.side_pressure:g} N/m; seeds {list(data['seeds'])} "
        f"({len(data['seeds'])} seed{'s' if len(data['seeds']) > 1 else ''}; values are means, "
        "min–max over seeds in brackets).", "",
        "Strength: peak q = max(σ1 − σ3) (`docs/biaxial.md` §5; a strain at peak of nan: q was largest at the "
        "run's last sample); stiffness is the slope of the linear regime (20–60 % of the peak).", "",
        "| variant | peak q [N/m] | ε1 at peak q [%] | ε1 at min volume [%] | stiffness [N/m] |",
        "|---|---|---|---|---|",
    ]
    for name, row in data["rows"].items():
        lines.append(f"| {name} | {_spread(row.peak_deviator, '.4g')} | {_spread(100 * row.peak_strain, '.2f')} | "
                     f"{_spread(100 * row.min_volume_strain, '.2f')} | {_spread(row.stiffness, '.3g')} |")
    lines += ["", "## Strength ratios against the paper", "",
              "| claim | numerator | denominator | paper | measured |", "|---|---|---|---|---|"]
    for ratio in data["ratios"]:
        lines.append(f"| {ratio.claim} | {ratio.numerator} | {ratio.denominator} | ×{ratio.paper:g} | "
                     f"×{_spread(ratio.measured, '.3f')} |")
    return "\n".join(lines) + "\n"


def write(config: dict | None = None) -> list[Path]:
    settings = config_settings(config)
    return [atomic_write_text(Path(settings["out_dir"]) / "results.md", markdown(compute(settings)))]
