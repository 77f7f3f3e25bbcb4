"""Numbers in the documents, generated from the committed outputs.

Every registered claim is a block of a document, delimited by ``<!-- generated: NAME -->`` and
``<!-- end generated: NAME -->`` (or the whole document), and a generator that renders that
block from the committed outputs (run folders, ``results.json``). ``tests/test_claims.py``
fails when a document's block differs from what its generator gives, so a number cannot drift
from the data it reports; ``python -m refdem.verification.claims --write`` rewrites the blocks.

A new document (or a new table in one) is covered by adding a :class:`Claim` to ``CLAIMS``.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from refdem.verification.suite import regenerate_command

ROOT = Path(__file__).resolve().parent.parent
MEDIUM_RUNS = ROOT / "docs" / "results" / "medium" / "runs"
QUICK_RUNS = ROOT / "docs" / "results" / "quick" / "runs"
PAPER = ROOT / "docs" / "results" / "paper"
VERIFICATION = ROOT / "docs" / "verification"
SAME_STRAIN = 0.25e-2
"""Peak and minimal volume "coincide" when their strains differ by at most this (0.25 %,
about 2.5 samples of the medium runs)."""


@dataclass(frozen=True)
class Claim:
    """A generated block: ``document`` (relative to the repository), ``block`` name (None = the
    whole document) and ``generator() -> str``, the block's text."""

    document: str
    block: str | None
    generator: Callable[[], str]


@dataclass(frozen=True)
class RunSummary:
    """Measured strength of one run folder: peak σ1 [N/m], strains [1] of the peak, of minimal
    volume and of the last sample, stiffness [N/m]."""

    peak_sigma1: float
    peak_strain: float
    min_volume_strain: float
    last_strain: float
    stiffness: float

    @property
    def peak_within_run(self) -> bool:
        """False when σ1 is largest at the run's last sample: no peak within the run."""
        return self.peak_strain < self.last_strain


def summary(folder: Path) -> RunSummary:
    from paper_figures.biaxial_runs import load_curve, strength

    curve = load_curve(folder)
    measured = strength(curve)
    return RunSummary(measured.peak_sigma1, measured.peak_strain, measured.min_volume_strain,
                      float(curve.strain[-1]), measured.stiffness)


def runs(folder: Path, particles: int) -> dict:
    """{(elongation, constriction, monomers, seed): RunSummary} of the Y = 1e7 runs in ``folder``."""
    pattern = re.compile(rf"e([\d.]+)-c(\d+)-m(\d+)-cluster-Y1e\+07-n{particles}-s(\d+)$")
    found = {}
    for path in sorted(folder.iterdir()):
        match = pattern.match(path.name)
        if match:
            elongation, constriction, monomers, seed = match.groups()
            found[(float(elongation), int(constriction), int(monomers), int(seed))] = summary(path)
    if not found:
        raise FileNotFoundError(f"no run folders of {particles} particles in {folder}")
    return found


def _ratio(top: RunSummary, bottom: RunSummary) -> float:
    return top.peak_sigma1 / bottom.peak_sigma1


def _percent(strain: float) -> str:
    return f"{100 * strain:.2f} %"


def _peak_text(run: RunSummary) -> str:
    if not run.peak_within_run:
        return f"no peak within the run (σ1 largest at the last sample, {_percent(run.last_strain)})"
    coincide = abs(run.peak_strain - run.min_volume_strain) <= SAME_STRAIN
    return (f"peak at {_percent(run.peak_strain)}, minimal volume at {_percent(run.min_volume_strain)}"
            f" ({'coincide' if coincide else 'apart'})")


def _no_peak(count: int) -> str:
    return f"{count} {'has' if count == 1 else 'have'} no peak within the run"


def _label(key) -> str:
    elongation, constriction, monomers, seed = key
    return f"ε = {elongation:g}, c-{constriction} %, {monomers} monomer{'s' if monomers > 1 else ''}, seed {seed}"


def medium_claims() -> str:
    """The medium set's claims table of ``docs/results/README.md``."""
    medium = runs(MEDIUM_RUNS, 400)
    solid = {seed: (medium[(1.0, 0, 1, seed)], medium[(1.8, 0, 1, seed)]) for seed in (1, 2)}
    elongation = [_ratio(high, low) for low, high in solid.values()]
    lines = ["| claim (paper) | measured here | paper |", "|---|---|---|"]
    lines.append(
        "| elongation 1.0 → 1.8 raises strength (peak σ1, seeds 1 / 2: "
        f"{solid[1][0].peak_sigma1:.4g} / {solid[2][0].peak_sigma1:.4g} → "
        f"{solid[1][1].peak_sigma1:.4g} / {solid[2][1].peak_sigma1:.4g} N/m) | "
        f"×{elongation[0]:.2f} / ×{elongation[1]:.2f}, mean ×{np.mean(elongation):.2f} over 2 seeds "
        f"(1.0 → 1.4, seed 1: ×{_ratio(medium[(1.4, 0, 1, 1)], solid[1][0]):.2f}) | ×1.7 |")
    plain, constricted = medium[(1.0, 0, 4, 1)], medium[(1.0, 30, 4, 1)]
    lines.append(f"| constriction 0 → 30 % at ε = 1.0, four monomers ({plain.peak_sigma1:.4g} → "
                 f"{constricted.peak_sigma1:.4g} N/m) | ×{_ratio(constricted, plain):.2f} | ×1.5 |")
    composite = _ratio(plain, solid[1][0])
    lines.append(f"| composite c-0 % vs solid dodecagon, ε = 1.0 ({plain.peak_sigma1:.4g} vs "
                 f"{solid[1][0].peak_sigma1:.4g} N/m) | ×{composite:.2f}, "
                 f"{'stronger' if composite > 1 else 'weaker'} | slightly stronger |")
    stiffness = []
    for seed in (1, 2):
        series = [medium[(e, 0, 1, seed)].stiffness for e in (1.0, 1.4, 1.8) if (e, 0, 1, seed) in medium]
        grows = all(b > a for a, b in zip(series, series[1:]))
        stiffness.append(f"seed {seed}: {' → '.join(f'{value:.3g}' for value in series)} N/m "
                         f"({'grows' if grows else 'falls' if series[-1] < series[0] else 'not monotonic'})")
    lines.append(f"| stiffness grows with elongation (slope of the linear regime) | {'; '.join(stiffness)} | grows |")
    peaks = "; ".join(f"{_label(key)}: {_peak_text(run)}" for key, run in medium.items())
    lines.append(f"| peak strength at minimal volume | {peaks} | coincide |")
    return "\n".join(lines)


def quick_claims() -> str:
    """The quick set's orderings and ratios in ``docs/results/README.md``."""
    def run(label):
        return summary(QUICK_RUNS / f"{label}-n100-s1")

    solid_low, solid_high = run("e1-c0-m1-cluster-Y1e+07"), run("e1.8-c0-m1-cluster-Y1e+07")
    plain, constricted = run("e1-c0-m4-cluster-Y1e+07"), run("e1-c30-m4-cluster-Y1e+07")

    def ordering(low, high):
        return "holds" if high.peak_sigma1 > low.peak_sigma1 else "fails"

    constriction = [_ratio(run(f"e{e}-c30-m4-cluster-Y1e+07"), run(f"e{e}-c0-m4-cluster-Y1e+07"))
                    for e in ("1", "1.4", "1.8")]
    quarter = _ratio(run("e1-c30-m4-cluster-Y2.5e+06"), run("e1-c0-m4-cluster-Y2.5e+06"))
    quick = runs(QUICK_RUNS, 100)
    without_peak = sum(not value.peak_within_run for value in quick.values())
    return "\n".join([
        "Orderings tested in `tests/test_figures_quick.py` (fixed seed 1):",
        "",
        f"- peak σ1 grows with elongation, solid dodecagons: {solid_low.peak_sigma1:.4g} (ε = 1.0) < "
        f"{solid_high.peak_sigma1:.4g} N/m (ε = 1.8) — {ordering(solid_low, solid_high)};",
        f"- peak σ1 grows with constriction, four monomers, ε = 1.0: {plain.peak_sigma1:.4g} (c-0 %) < "
        f"{constricted.peak_sigma1:.4g} N/m (c-30 %) — {ordering(plain, constricted)}, by "
        f"{100 * (_ratio(constricted, plain) - 1):.0f} %.",
        "",
        f"Against the paper (ratios of peak σ1): elongation 1.0 → 1.8 ×{_ratio(solid_high, solid_low):.2f} (solid) "
        f"and ×{_ratio(run('e1.8-c0-m4-cluster-Y1e+07'), plain):.2f} (c-0 %, four monomers), paper ×1.7; "
        f"constriction 0 → 30 % {' / '.join(f'×{value:.3g}' for value in constriction)} at ε = 1.0 / 1.4 / 1.8, "
        f"paper ×1.5; both together ×{_ratio(run('e1.8-c30-m4-cluster-Y1e+07'), plain):.2f}, paper ×2.5; at Y/4 the "
        f"constriction still gives ×{quarter:.2f} (paper: the effect vanishes). The quick cells are far too small "
        "for these ratios: the spread between neighbouring variants is larger than the effects (c-15 % at ε = 1.0 "
        f"peaks at {run('e1-c15-m4-cluster-Y1e+07').peak_sigma1:.2g} N/m, c-30 % at {constricted.peak_sigma1:.2g} N/m), "
        f"{without_peak} of the {len(quick)} variants at Y = 1e7 {'has' if without_peak == 1 else 'have'} no peak "
        "within the 8 % of strain (loose, "
        "quickly prepared packings that still compact), and peak strain and minimal-volume strain agree only for "
        "some variants (see `quick/results.md`). These numbers test that the pipeline works; they are not a "
        "reproduction of the paper's claims.",
    ])


def readme_results() -> str:
    """The results table of ``README.md`` (medium and quick sets)."""
    medium, quick = runs(MEDIUM_RUNS, 400), runs(QUICK_RUNS, 100)
    elongation = [_ratio(medium[(1.8, 0, 1, seed)], medium[(1.0, 0, 1, seed)]) for seed in (1, 2)]
    within = [run for run in medium.values() if run.peak_within_run]
    coincide = [run for run in within if abs(run.peak_strain - run.min_volume_strain) <= SAME_STRAIN]
    quick_within = [run for run in quick.values() if run.peak_within_run]
    quick_coincide = [run for run in quick_within if abs(run.peak_strain - run.min_volume_strain) <= SAME_STRAIN]
    lines = [
        "| claim | paper | medium set: 400 particles, lid 0.01 m/s, dt = T/20, 5 % strain | quick set: 100 particles, 1 seed |",
        "|---|---|---|---|",
        f"| elongation 1.0 → 1.8 raises the strength | ×1.7 | ×{np.mean(elongation):.2f} (×{elongation[0]:.2f} / "
        f"×{elongation[1]:.2f} for seeds 1 / 2) | ×{_ratio(quick[(1.8, 0, 1, 1)], quick[(1.0, 0, 1, 1)]):.2f} |",
        f"| constriction 0 → 30 % (ε = 1.0) raises the strength | ×1.5 | "
        f"×{_ratio(medium[(1.0, 30, 4, 1)], medium[(1.0, 0, 4, 1)]):.2f} (seed 1) | "
        f"×{_ratio(quick[(1.0, 30, 4, 1)], quick[(1.0, 0, 4, 1)]):.2f} |",
        f"| composite c-0 % vs solid dodecagon | slightly stronger | "
        f"×{_ratio(medium[(1.0, 0, 4, 1)], medium[(1.0, 0, 1, 1)]):.2f} (seed 1) | "
        f"×{_ratio(quick[(1.0, 0, 4, 1)], quick[(1.0, 0, 1, 1)]):.2f} |",
        f"| peak strength at minimal volume (within {100 * SAME_STRAIN:g} % strain) | yes | "
        f"{len(coincide)} of {len(medium)} runs; {_no_peak(len(medium) - len(within))} | "
        f"{len(quick_coincide)} of {len(quick)} variants at Y = 1e7; {_no_peak(len(quick) - len(quick_within))} |",
    ]
    return "\n".join(lines)


def readme_paper() -> str:
    """The verdicts of the paper-size campaign in ``README.md``: the primary measure (peak q)."""
    from refdem.paper_figures import paper_report
    from refdem.paper_figures.paper_campaign import campaign_runs

    data = paper_report.collect(PAPER, campaign_runs())
    primary = paper_report.STRENGTH_MEASURES[0]
    lines = ["| claim | paper | peak q = σ1 − σ3: ratio of means [95 % interval] (seeds) | verdict |",
             "|---|---|---|---|"]
    for claim, measure, interval, paper, outcome in paper_report.claim_rows(data):
        if measure == primary:
            lines.append(f"| {claim.text} | {paper} | {paper_report.interval_text(interval)} | "
                         f"{outcome if outcome is not None else 'undecided (alternative not measured yet)'} |")
    for claim, interval, outcome in paper_report.fluctuation_rows(data):
        lines.append(f"| {claim.text} | grow | {paper_report.interval_text(interval)} (sd of σ1 after the peak) | "
                     f"{outcome} |")
    interval, outcome = paper_report.peak_at_minimal_volume(data)
    lines.append(f"| peak strength at minimal volume: ε1 at peak q − ε1 at minimal volume | 0 | "
                 f"{paper_report.interval_text(interval, '.2f', prefix='', unit='runs')} % strain | {outcome} |")
    finished = sum(len(seeds) for seeds in data["finished"].values())
    lines += ["", f"{finished} of {finished + len(data['left'])} runs of the campaign finished; the runs left are "
              "listed in `docs/results/paper/results.md`."]
    return "\n".join(lines)


def _results_by_name() -> dict:
    payload = json.loads((VERIFICATION / "results.json").read_text())
    return payload, {entry["name"]: entry for entry in payload["results"]}


def readme_verification() -> str:
    """The headline numbers of the verification report in ``README.md``."""
    payload, by_name = _results_by_name()
    passed = sum(entry["passed"] for entry in payload["results"])

    def measured(name):
        return by_name[name]["measured"]

    def detail(name, key):
        return by_name[name]["details"][key]

    stacked = [entry for name, entry in by_name.items() if name.startswith("sound_packing.stacked.")]
    bonds = [entry for name, entry in by_name.items() if name.startswith("sound_packing.running_bond.")]
    lines = [
        f"`{regenerate_command(payload['mode'], payload['engine'], 'docs/verification')}` "
        f"({payload['total_seconds'] / 60:.0f} minutes "
        f"here; report committed in `docs/verification/report.md`, {passed}/{len(payload['results'])} checks pass; "
        "every row lists the measured error, the tolerance and their ratio) and `refdem verify --quick` (part of "
        "the test suite) check, each with a tolerance that states its reason:",
        "",
        f"- contact time of a square on an immobile square converges at order "
        f"{measured('contact_time.fixed.gear3_order'):.2f} to the model's exact value; the model's T differs from "
        f"the paper's π√(m/Y) by {measured('contact_time.fixed.model_vs_paper_T'):.2g}, as perturbation "
        "theory predicts to its third-order term (l = a − δ, not a);",
        f"- restitution e = {measured('restitution.free.gamma_0.3.exact_rate'):.5f} for two free squares at γ = 0.3 "
        f"(formula with the non-attraction cutoff: {measured('restitution.formula_with_cutoff.zeta_0.15'):.4f}; "
        f"without it {measured('restitution.formula_without_cutoff.zeta_0.15'):.4f}), the backward area rate "
        "biased at O(dt);",
        f"- sound speed √(Y/ρ) = 61.55 m/s in stacked rectangle packings (aspect ratios 1, 2, 3, along x and y, "
        f"δ0/a = 1e-3 and 4e-3) within a relative {max(abs(entry['measured']) for entry in stacked):.1g}, and the "
        f"derived {detail(bonds[-1]['name'], 'expected_speed'):.2f} m/s across the bed joints of a running bond "
        f"within {max(abs(entry['measured']) for entry in bonds):.1g} (derivation: `docs/sound_speed.md`);",
        f"- c-0 % four-monomer cluster = solid dodecagon (mass, centre, inertia to "
        f"{max(measured(f'composite_vs_solid.{key}') for key in ('mass', 'centre', 'inertia')):.0e}; collisions to "
        f"{max(entry['measured'] for name, entry in by_name.items() if name.endswith('.response')):.0e}); with the "
        "monomer-based characteristic length the contact time "
        f"({1e3 * detail('composite_vs_solid.monomer_length_matches_2Y', 'composite_monomer_Y'):.3f} ms) is close to "
        f"the solid's at 2Y ({1e3 * detail('composite_vs_solid.monomer_length_matches_2Y', 'solid_2Y'):.3f} ms), not "
        f"at Y ({1e3 * detail('composite_vs_solid.monomer_length_matches_2Y', 'solid_Y'):.3f} ms), the paper's "
        "observation;",
        f"- energy, measured from the motion: the head-on collision's net work vanishes at order "
        f"{measured('energy_balance.head_on.net_work_order'):.2f}; the law's net work in an oblique corner impact is "
        f"{measured('energy_balance.oblique.centroid.converged_net_work'):+.2g} of the kinetic energy with the "
        f"centroid force point and {measured('energy_balance.oblique.chord_midpoint.converged_net_work'):+.2g} "
        "with the chord midpoint (the paper's law is not conservative); in a gas of 100 polygons it stays within "
        f"{measured('energy_balance.gas.law_net_work_bounded'):.2g} of the initial kinetic energy at every "
        "contact-free moment; a test injects a hysteretic law and these checks fail;",
        f"- friction: sticking threshold tan α = {math.tan(measured('friction.incline_threshold_angle')):.4f} "
        "(μ = 0.6, bracketed to 0.2 %, from a block started in static equilibrium), sliding deceleration μg to "
        f"{abs(measured('friction.sliding_deceleration') / 5.886 - 1):.1g}, the rigid-body Coulomb result for an "
        "oblique 64-gon impact.",
    ]
    return "\n".join(lines)


def verification_report() -> str:
    """``docs/verification/report.md`` from ``docs/verification/results.json``."""
    from refdem.verification.suite import report_markdown

    return report_markdown(json.loads((VERIFICATION / "results.json").read_text()))


def model_law_net_work() -> str:
    """The largest net work of the normal law per impact, in ``docs/model.md``, from
    ``docs/verification/law_net_work.csv`` (:mod:`refdem.verification.law_net_work`)."""
    from refdem.verification.law_net_work import largest_values_table, read_map

    return largest_values_table(read_map(VERIFICATION / "law_net_work.csv"))


CLAIMS = [
    Claim("docs/verification/report.md", None, verification_report),
    Claim("docs/model.md", "law-net-work", model_law_net_work),
    Claim("docs/results/README.md", "quick-claims", quick_claims),
    Claim("docs/results/README.md", "medium-claims", medium_claims),
    Claim("README.md", "results", readme_results),
    Claim("README.md", "paper", readme_paper),
    Claim("README.md", "verification", readme_verification),
]
"""Registered (document, block, generator) triples."""


def _markers(block: str) -> tuple[str, str]:
    return f"<!-- generated: {block} -->", f"<!-- end generated: {block} -->"


def current_block(text: str, block: str | None) -> str:
    """The text of ``block`` in a document's ``text``; raises ValueError when it is missing."""
    if block is None:
        return text.strip("\n")
    start, end = _markers(block)
    if text.count(start) != 1 or text.count(end) != 1:
        raise ValueError(f"block {block!r} must appear exactly once (markers {start!r} … {end!r})")
    return text.split(start, 1)[1].split(end, 1)[0].strip("\n")


def replaced(text: str, block: str | None, content: str) -> str:
    if block is None:
        return content
    start, end = _markers(block)
    current_block(text, block)
    before, rest = text.split(start, 1)
    after = rest.split(end, 1)[1]
    return f"{before}{start}\n{content}\n{end}{after}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m refdem.verification.claims",
                                     description="check (or --write) the generated blocks of the documents")
    parser.add_argument("--write", action="store_true", help="rewrite the blocks from the committed outputs")
    arguments = parser.parse_args(argv)
    from refdem.io import atomic_write_text

    stale = []
    for claim in CLAIMS:
        path = ROOT / claim.document
        text = path.read_text()
        content = claim.generator()
        if current_block(text, claim.block) != content.strip("\n"):
            stale.append(f"{claim.document} [{claim.block or 'whole document'}]")
            if arguments.write:
                atomic_write_text(path, replaced(text, claim.block, content))
    for name in stale:
        print(("rewrote " if arguments.write else "stale: ") + name)
    return 0 if arguments.write or not stale else 1


if __name__ == "__main__":
    sys.exit(main())
