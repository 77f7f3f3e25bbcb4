"""The paper campaign: 1400-particle cells of every variant behind the paper's claims, seeds
1–3 and deciding seeds 4 and 5 of some variants, in priority order, and the claims each pair of
variants tests.

``examples/sweep_paper.toml`` is :func:`campaign_toml` written out (a test keeps them equal);
``refdem sweep examples/sweep_paper.toml --out docs/results/paper`` runs it in this order and
``refdem figures --paper --out docs/results/paper`` rebuilds its results from finished runs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from refdem.paper_figures.biaxial_runs import variant
from refdem.biaxial.cell import PAPER_CELL, BiaxialCell
from refdem.campaigns.sweep_file import sweep_text

SEEDS = (1, 2, 3)

PROTOCOLS = ("isotropic", "deposited")
"""The preparation protocols the first claims are decided under (docs/biaxial.md §3); the
other claims' variants run under the default, ``PAPER_CELL.preparation``."""

GUARD = 0.5
"""``max_overlap_fraction`` of every campaign run: the runaway-overlap guard stops a run when
an overlap exceeds half of its smaller monomer. A lid–monomer contact under a force chain
reaches a quarter of a small monomer in a regular c-30 % compression (docs/biaxial.md §6);
the guard changes nothing until it fires."""


def _solid(elongation: float, **changes):
    return lambda base: {"elongation": elongation, "monomers": 1, "constriction": 0.0, **changes}


def _four(elongation: float, constriction: float, **changes):
    return lambda base: {"elongation": elongation, "monomers": 4, "constriction": constriction,
                         "characteristic_length": "cluster", **changes}


def _quarter_modulus(constriction: float):
    """Four monomers at ε 1.0 with Y/4 and half the dt fraction, which keeps the absolute time
    step of the Y runs (T ∝ 1/√Y)."""
    return lambda base: {**_four(1.0, constriction)(base), "youngs_modulus": base.youngs_modulus / 4,
                         "dt_fraction": base.dt_fraction / 2}


def _doubled_modulus(base):
    return {**_solid(1.0)(base), "youngs_modulus": 2 * base.youngs_modulus}


FIRST = {
    "solid-e1.0": _solid(1.0),
    "solid-e1.4": _solid(1.4),
    "solid-e1.8": _solid(1.8),
    "c0-e1.0": _four(1.0, 0.0),
    "c30-e1.0": _four(1.0, 0.3),
}
"""The elongation triple (Fig. 7) and the ε 1.0 constriction pair (Fig. 10): every seed first."""

SECOND = {
    "c15-e1.0": _four(1.0, 0.15),
    "c20-e1.0": _four(1.0, 0.2),
    "c30-e1.8": _four(1.8, 0.3),
    "c0-e1.0-Y4": _quarter_modulus(0.0),
    "c30-e1.0-Y4": _quarter_modulus(0.3),
    "solid-e1.0-2Y": _doubled_modulus,
    "c0-e1.0-monomer": _four(1.0, 0.0, characteristic_length="monomer"),
}
"""The other claims: Fig. 10's middle constrictions, both effects together, Y/4, Fig. 9."""

THIRD = {f"c{round(100 * constriction)}-e{elongation:.1f}": _four(elongation, constriction)
         for elongation in (1.4, 1.8) for constriction in (0.0, 0.15, 0.2, 0.3)
         if (elongation, constriction) != (1.8, 0.3)}
"""Figs. 11 and 12: the constriction series at ε 1.4 and 1.8 (c-30 % at 1.8 is in SECOND)."""

VARIANTS = {**FIRST, **SECOND, **THIRD}
"""Variant name -> function of the base cell giving the BiaxialCell changes."""

DECIDING_SEEDS = {4: ("c0-e1.0", "c30-e1.0", "c0-e1.4", "c30-e1.4", "c0-e1.0-Y4", "c30-e1.0-Y4",
                      "c0-e1.0-monomer", "solid-e1.0-2Y", "c0-e1.8", "c30-e1.8"),
                  5: ("c0-e1.4", "c30-e1.4", "c0-e1.8", "c30-e1.8")}
"""Seed -> the variants run for it too, under the default protocol, after every other run: the
claim pairs of :data:`CLAIMS` whose isotropic verdicts the seeds before left undecided, with
about one or two seeds more deciding them at the observed spread. Seed 4: c-30 % / c-0 % at
ε 1.0 and 1.4, the Y/4 pair, monomer length / 2Y (after seeds 1–3), and the pair at ε 1.8
(its residual q after seeds 1–3). Seed 5: the pairs at ε 1.4 (peak q after seed 4) and ε 1.8.
Seeds chosen after seeing the spread are a sequential design: a verdict's 95 % interval does
not correct for that choice."""


def run_name(variant_name: str, seed: int, protocol: str | None = None) -> str:
    """Folder name of one run, e.g. ``solid-e1.8-isotropic-seed2``."""
    return f"{variant_name}-{protocol or PAPER_CELL.preparation}-seed{seed}"


def campaign_runs(base: BiaxialCell = PAPER_CELL, seeds=SEEDS, deciding=DECIDING_SEEDS) -> dict[str, BiaxialCell]:
    """Run name -> cell, in priority order: FIRST under every protocol for seed 1, 2, ...,
    then SECOND and THIRD under the default protocol for seed 1, 2, ..., then the variants of
    ``deciding`` (seed -> variant names) under the default protocol (a cut from the end never
    loses a seed of the first claims)."""
    runs = {}
    for seed in seeds:
        for protocol in PROTOCOLS:
            for name, changes in FIRST.items():
                runs[run_name(name, seed, protocol)] = variant(base, seed=seed, preparation=protocol,
                                                               max_overlap_fraction=GUARD, **changes(base))
    for group in (SECOND, THIRD):
        for seed in seeds:
            for name, changes in group.items():
                runs[run_name(name, seed)] = variant(base, seed=seed, max_overlap_fraction=GUARD, **changes(base))
    for seed, variant_names in deciding.items():
        for name in variant_names:
            runs[run_name(name, seed)] = variant(base, seed=seed, max_overlap_fraction=GUARD, **VARIANTS[name](base))
    return runs


STUDY_PARTICLES = 400
"""Particles of the protocol study: the first claims under both protocols, at a quarter of
the paper's cost per run."""


def protocol_study_runs(seeds=SEEDS) -> dict[str, BiaxialCell]:
    """The protocol study (``examples/sweep_protocols.toml``): the FIRST variants under every
    protocol at :data:`STUDY_PARTICLES` particles, seed 1 of all first (no deciding seeds)."""
    return {name: replace(cell, particles=STUDY_PARTICLES)
            for name, cell in campaign_runs(seeds=seeds, deciding={}).items()
            if any(name == run_name(variant_name, cell.seed, cell.preparation) for variant_name in FIRST)}


@dataclass(frozen=True)
class Claim:
    """A claim of the paper tested by the ratio numerator / denominator of two variants.

    ``paper`` is the paper's ratio and ``alternative`` the competing value (1: no effect);
    ``alternative_ratio`` names two variants whose measured ratio is the alternative instead.
    ``growth``: the claim is only that the ratio exceeds 1.
    """

    text: str
    numerator: str
    denominator: str
    paper: float | None
    alternative: float = 1.0
    alternative_ratio: tuple[str, str] | None = None
    growth: bool = False


CLAIMS = (
    Claim("elongation 1.0 → 1.8 raises the strength (solid dodecagons, Fig. 7)", "solid-e1.8", "solid-e1.0", 1.7),
    Claim("constriction 0 → 30 % raises the strength (ε 1.0, Fig. 10)", "c30-e1.0", "c0-e1.0", 1.5),
    Claim("constriction 0 → 30 % raises the strength (ε 1.4, Fig. 11)", "c30-e1.4", "c0-e1.4", 1.5),
    Claim("constriction 0 → 30 % raises the strength (ε 1.8, Fig. 12)", "c30-e1.8", "c0-e1.8", 1.5),
    Claim("both together: (ε 1.8, c-30 %) / (ε 1.0, c-0 %)", "c30-e1.8", "c0-e1.0", 2.5),
    Claim("at Y/4 the constriction effect vanishes (c-30 % / c-0 %, ε 1.0)", "c30-e1.0-Y4", "c0-e1.0-Y4", 1.0,
          alternative=1.5),
    Claim("composite c-0 % slightly stronger than the solid dodecagon (Fig. 9)", "c0-e1.0", "solid-e1.0", None,
          growth=True),
    Claim("the monomer characteristic length acts like 2Y (Fig. 9): c-0 % monomer length / solid 2Y",
          "c0-e1.0-monomer", "solid-e1.0-2Y", 1.0, alternative_ratio=("solid-e1.0", "solid-e1.0-2Y")),
)

FLUCTUATION_CLAIMS = (
    Claim("fluctuations grow with elongation (solid, ε 1.8 / 1.0)", "solid-e1.8", "solid-e1.0", None, growth=True),
    Claim("fluctuations grow with non-convexity (c-30 % / c-0 %, ε 1.0)", "c30-e1.0", "c0-e1.0", None, growth=True),
)

FIGURES = {
    "fig7_elongation": ("Fig. 7: solid dodecagons, elongation 1.0, 1.4, 1.8", ("solid-e1.0", "solid-e1.4", "solid-e1.8")),
    "fig9_composite": ("Fig. 9: solid (Y, 2Y) and composite c-0 % (cluster, monomer length)",
                       ("solid-e1.0", "solid-e1.0-2Y", "c0-e1.0", "c0-e1.0-monomer")),
    "fig10_constriction_e1": ("Fig. 10: constriction, ε 1.0", ("c0-e1.0", "c15-e1.0", "c20-e1.0", "c30-e1.0")),
    "fig11_constriction_e1.4": ("Fig. 11: constriction, ε 1.4", ("c0-e1.4", "c15-e1.4", "c20-e1.4", "c30-e1.4")),
    "fig12_constriction_e1.8": ("Fig. 12: constriction, ε 1.8", ("c0-e1.8", "c15-e1.8", "c20-e1.8", "c30-e1.8")),
    "fig_y_quarter": ("Y/4 against Y: c-0 % and c-30 %, ε 1.0", ("c0-e1.0", "c30-e1.0", "c0-e1.0-Y4", "c30-e1.0-Y4")),
}
"""Figure file stem -> (title, variants shown)."""


EXPLICIT_FIELDS = ("particles", "elongation", "constriction", "monomers", "characteristic_length", "youngs_modulus",
                   "seed", "lid_speed", "side_pressure", "max_strain", "dt_fraction", "gear_values", "preparation",
                   "tangential_damping", "output_every", "max_settle_time")
"""Fields the sweep file always spells out; the others only where they differ from the defaults."""


def campaign_toml(base: BiaxialCell = PAPER_CELL, seeds=SEEDS) -> str:
    """The sweep file of the campaign, in priority order."""
    return sweep_text(campaign_runs(base, seeds), "paper", COMMENTS, EXPLICIT_FIELDS)


def protocol_study_toml(seeds=SEEDS) -> str:
    """The sweep file of the protocol study."""
    return sweep_text(protocol_study_runs(seeds), "paper", STUDY_COMMENTS, EXPLICIT_FIELDS)


COMMENTS = (
    "The paper campaign: 1400-particle cells (paper §3, Tab. 1), lid 0.01 m/s, sigma3 = 1e4 N/m,",
    "10 % strain, seeds 1-3, seeds 4-5 of some variants. Order = priority: the elongation triple",
    "and the elongation-1.0 constriction pair under both preparation protocols for every seed, then",
    "the other claims' variants, then Figs. 11-12, under the default protocol; last, under it too,",
    "seeds 4 and 5 of the claim pairs whose verdicts the seeds before left undecided",
    "(DECIDING_SEEDS in paper_figures/paper_campaign.py).",
    "The same list as paper_figures/paper_campaign.py (a test keeps them equal). Run (resumable):",
    "    refdem sweep examples/sweep_paper.toml --out docs/results/paper --engine compiled",
)

STUDY_COMMENTS = (
    "The protocol study: the elongation triple and the elongation-1.0 constriction pair under both",
    "preparation protocols, 400 particles, otherwise the paper campaign's cells; seed 1 of all first.",
    "The same list as paper_figures/paper_campaign.py (a test keeps them equal). Run (resumable):",
    "    refdem sweep examples/sweep_protocols.toml --out docs/results/protocols --engine compiled",
)
