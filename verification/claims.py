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
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable


from refdem.verification.suite import regenerate_command

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "docs" / "results" / "paper"
PROTOCOL_STUDY = ROOT / "docs" / "results" / "protocols"
VERIFICATION = ROOT / "docs" / "verification"


@dataclass(frozen=True)
class Claim:
    """A generated block: ``document`` (relative to the repository), ``block`` name (None = the
    whole document) and ``generator() -> str``, the block's text."""

    document: str
    block: str | None
    generator: Callable[[], str]


def _datasets(folder: Path, runs: dict) -> tuple[list[dict], int, int, int]:
    """The :func:`refdem.paper_figures.paper_report.collect` datasets of ``runs`` in ``folder``,
    one per preparation protocol, and the numbers of their runs finished, excluded and left."""
    from refdem.paper_figures import paper_report

    datasets = [paper_report.collect(folder, runs, protocol) for protocol in paper_report.protocols_of(runs)]
    return (datasets, *(sum(len(data[key]) for data in datasets) for key in ("summaries", "excluded", "left")))


def verdict_table(folder: Path, runs: dict) -> str:
    """The verdicts of the first claims per preparation protocol, in both strengths, from the
    finished runs of ``runs`` in ``folder`` (:mod:`refdem.paper_figures.paper_report`)."""
    from refdem.paper_figures import paper_report

    datasets, finished, excluded, left = _datasets(folder, runs)
    cell = datasets[0]["base"]
    lines = [f"{cell.particles} particles, {paper_report.seeds_text(datasets)}, 10 % strain; ratio of means "
             f"[95 % interval] (seeds): verdict. {finished} runs finished, {excluded} excluded (preparation missed "
             f"an end criterion), {left} left.", "",
             *paper_report.side_by_side(datasets)]
    return "\n".join(lines)


def readme_paper() -> str:
    """The verdicts of the paper-size campaign, per preparation (``docs/results/paper/README.md`` and ``README.md``)."""
    from refdem.paper_figures.paper_campaign import campaign_runs

    return verdict_table(PAPER, campaign_runs())


def status_text(folder: Path, runs: dict) -> str:
    """The campaign's standing in a paragraph (the status of ``README.md``), from the finished
    runs of ``runs`` in ``folder``: each claim decided under more than one preparation in
    both strengths, the verdicts of the others counted, and the runs that stopped early or
    are left."""
    from refdem.paper_figures import paper_report
    from refdem.biaxial.evaluation import STRENGTHS

    datasets, finished, excluded, left = _datasets(folder, runs)
    rows = {data["protocol"]: {(claim.text, measure): (paper, interval, outcome)
                               for claim, measure, interval, paper, outcome in paper_report.claim_rows(data)
                               if measure in STRENGTHS}
            for data in datasets}
    papers = {text: paper for found in rows.values() for (text, _), (paper, _, _) in found.items()}
    shared = [text for text in papers if sum(any(key[0] == text for key in found) for found in rows.values()) > 1]
    cell = datasets[0]["base"]
    lines = [f"At the paper's size ({cell.particles} particles, {paper_report.seeds_text(datasets)}; {finished} runs "
             f"finished, {left} left, {excluded} excluded because a preparation missed an end criterion):", ""]
    for text in shared:
        parts = []
        for measure, label in STRENGTHS.items():
            cells = [f"{paper_report.interval_text(found[(text, measure)][1], digits='.2f')} {protocol}, "
                     f"{paper_report.verdict_text(found[(text, measure)][2])}"
                     for protocol, found in rows.items() if (text, measure) in found]
            parts.append(f"{label.split(' (')[0]}: " + "; ".join(cells))
        lines.append(f"- {text[0].upper()}{text[1:]}, paper {papers[text]}. "
                     + ". ".join(part[0].upper() + part[1:] for part in parts) + ".")
    for protocol, found in rows.items():
        others = [(interval, outcome) for (text, _), (_, interval, outcome) in found.items() if text not in shared]
        if others:
            counts = {word: sum(interval.seeds > 0 and (outcome.outcome if outcome else "undecided") == word
                                for interval, outcome in others)
                      for word in ("reproduced", "not reproduced", "undecided")}
            unmeasured = sum(interval.seeds == 0 for interval, _ in others)
            lines.append(f"- The other {len(others)} verdicts ({protocol}, table below): " +
                         ", ".join(f"{count} {word}" for word, count in counts.items()) +
                         (f", {unmeasured} without finished runs" if unmeasured else "") + ".")
    for data in datasets:
        for name, (strain, reason) in data["stopped"].items():
            cause = "its runaway-overlap guard" if "runaway overlap" in reason else reason
            lines.append(f"- `{name}` stopped at {100 * strain:.1f} % strain on {cause}.")
    return "\n".join(lines)


def readme_status() -> str:
    """The status paragraph of ``README.md``: the paper campaign's standing."""
    from refdem.paper_figures.paper_campaign import campaign_runs

    return status_text(PAPER, campaign_runs())


def readme_protocols() -> str:
    """The verdicts of the 400-particle protocol study in ``README.md``, per preparation."""
    from refdem.paper_figures.paper_campaign import protocol_study_runs

    return verdict_table(PROTOCOL_STUDY, protocol_study_runs())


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
    Claim("docs/results/paper/README.md", "verdicts", readme_paper),
    Claim("README.md", "protocols", readme_protocols),
    Claim("README.md", "paper", readme_paper),
    Claim("README.md", "status", readme_status),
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
