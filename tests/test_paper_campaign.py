"""The paper campaign: its sweep file, its priority order, and its results writer on
synthetic runs with known ratios."""

from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import pytest

from refdem.paper_figures import paper_campaign, paper_report
from refdem.cli import main
from refdem.campaigns.sweep_file import read_sweep
from refdem.io import write_csv
from refdem.biaxial.evaluation import PACKING_COLUMNS
from refdem.metrics import MEASURE_NAMES

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_the_sweep_file_is_the_campaign_definition():
    assert (EXAMPLES / "sweep_paper.toml").read_text() == paper_campaign.campaign_toml()
    sweep = read_sweep(EXAMPLES / "sweep_paper.toml")
    assert sweep.report == "paper"
    assert sweep.runs == paper_campaign.campaign_runs()


def test_the_first_claims_come_first_for_every_seed():
    names = list(paper_campaign.campaign_runs())
    first = [paper_campaign.run_name(variant, seed, protocol) for seed in paper_campaign.SEEDS
             for protocol in ("isotropic", "deposited")
             for variant in ("solid-e1.0", "solid-e1.4", "solid-e1.8", "c0-e1.0", "c30-e1.0")]
    assert names[:len(first)] == first
    cells = paper_campaign.campaign_runs()
    assert {cell.particles for cell in cells.values()} == {1400}
    assert {cell.max_strain for cell in cells.values()} == {0.1}
    assert {cell.lid_speed for cell in cells.values()} == {0.01}
    quarter = cells["c30-e1.0-Y4-isotropic-seed1"]
    assert quarter.youngs_modulus == 2.5e6 and quarter.dt_fraction == cells["c30-e1.0-isotropic-seed1"].dt_fraction / 2
    assert cells["solid-e1.8-deposited-seed2"].preparation == "deposited"


DECIDED = {4: ("c0-e1.0", "c30-e1.0", "c0-e1.4", "c30-e1.4", "c0-e1.0-Y4", "c30-e1.0-Y4", "c0-e1.0-monomer",
               "solid-e1.0-2Y", "c0-e1.8", "c30-e1.8"),
           5: ("c0-e1.4", "c30-e1.4", "c0-e1.8", "c30-e1.8")}
"""Seed -> the variants of the claim pairs whose isotropic verdicts the seeds before left undecided."""


def test_the_deciding_seeds_come_last_for_the_undecided_claim_pairs_only():
    runs = paper_campaign.campaign_runs()
    deciding = [name for name, cell in runs.items() if cell.seed > 3]
    assert deciding == [paper_campaign.run_name(variant, seed, "isotropic")
                        for seed, variants in DECIDED.items() for variant in variants]
    assert list(runs)[-len(deciding):] == deciding
    for seed, variants in DECIDED.items():
        for variant in variants:
            assert runs[paper_campaign.run_name(variant, seed)] == replace(runs[paper_campaign.run_name(variant, 3)],
                                                                           seed=seed)
    pairs = {(claim.numerator, claim.denominator) for claim in paper_campaign.CLAIMS}
    assert {("c30-e1.0", "c0-e1.0"), ("c30-e1.4", "c0-e1.4"), ("c30-e1.8", "c0-e1.8"), ("c30-e1.0-Y4", "c0-e1.0-Y4"),
            ("c0-e1.0-monomer", "solid-e1.0-2Y")} <= pairs


def test_the_protocol_study_has_seeds_1_to_3_only():
    assert (EXAMPLES / "sweep_protocols.toml").read_text() == paper_campaign.protocol_study_toml()
    study = paper_campaign.protocol_study_runs()
    assert len(study) == 30 and {cell.seed for cell in study.values()} == {1, 2, 3}


def synthetic_run(folder: Path, cell, peak_deviator: float, fluctuation: float, stopped=None, fabric=(0.1, 0.0),
                  held=True, cpu_seconds=10.0) -> None:
    """A finished run: summary with known measures, a prepared packing with the contact
    fabric ``fabric`` = (a, direction in degrees), a preparation of ``cpu_seconds`` (None: not
    recorded), and a compression CSV with a humped curve."""
    strain = np.linspace(0.0, 0.1, 101)
    sigma3 = np.full_like(strain, 1e4)
    sigma1 = sigma3 + peak_deviator * np.minimum(strain / 0.03, 1.0) * np.exp(-np.maximum(strain - 0.03, 0) / 0.2)
    volume = 1.0 - 0.01 * strain + 0.2 * np.maximum(strain - 0.03, 0) ** 2
    write_csv(folder / "compression" / "timeseries.csv",
              [{"step": index, "strain": strain[index], "sigma1": sigma1[index], "sigma3_left": 1e4,
                "sigma3_right": 1e4, "volume": volume[index], "damping": 0.01 * index, "friction": index,
                "wall_work": 1.1 * index, "elastic": 3.0, "law_net_work": -0.001 * index}
               for index in range(len(strain))])
    measures = {name: 1.0 for name in MEASURE_NAMES}
    measures.update(peak_deviator=peak_deviator, residual_deviator=0.5 * peak_deviator,
                    peak_sigma1=peak_deviator + 1e4, fluctuation=fluctuation, strain_at_peak=0.03,
                    strain_at_min_volume=0.03, peak_within_run=True)
    compression = {"stopped": stopped, "final_strain": 0.1}
    packing = {name: 1.0 for name in PACKING_COLUMNS}
    packing.update(fabric_a=fabric[0], fabric_direction=fabric[1])
    preparation = {"held": held, "forced": not held, "packing": packing, "time": 0.5, "cpu_seconds": cpu_seconds,
                   "criteria": {"rms_speed": {"value": 5e-4, "limit": "<= 0.001 m/s", "held": held}}}
    (folder / "summary.json").write_text(json.dumps({"cell": asdict(cell), "measures": measures,
                                                     "compression": compression, "preparation": preparation}))


def test_results_from_synthetic_runs_give_the_known_ratios_and_verdicts(tmp_path):
    runs = paper_campaign.campaign_runs()
    seed_factor = {1: 1.0, 2: 1.1, 3: 0.95}
    for seed, factor in seed_factor.items():
        q0 = 2e4 * factor
        for variant, q, fluctuation in (("solid-e1.0", q0, 100.0), ("solid-e1.8", 1.7 * q0, 100.0 + 10 * seed),
                                        ("c0-e1.0", q0, 100.0), ("c30-e1.0", 1.2 * q0, 100.0 - 5 * seed)):
            name = paper_campaign.run_name(variant, seed, "isotropic")
            fabric = (0.5, 179.0) if variant == "solid-e1.8" else (0.1, 90.0)
            synthetic_run(tmp_path / "runs" / name, runs[name], q, fluctuation, fabric=fabric)
        for variant, q in (("solid-e1.0", q0), ("solid-e1.8", 1.2 * q0)):
            name = paper_campaign.run_name(variant, seed, "deposited")
            synthetic_run(tmp_path / "runs" / name, runs[name], q, 100.0)
    unsettled = paper_campaign.run_name("c0-e1.0", 1, "deposited")
    synthetic_run(tmp_path / "runs" / unsettled, runs[unsettled], 9e9, 100.0, held=False)
    quarter = paper_campaign.run_name("c30-e1.0-Y4", 1)
    synthetic_run(tmp_path / "runs" / quarter, runs[quarter], 2e4, 100.0, stopped="step 9: runaway overlap",
                  cpu_seconds=None)
    assert main(["figures", "--paper", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "results.md").read_text()
    rows = {(claim.numerator, measure): (interval, outcome)
            for claim, measure, interval, _, outcome in
            paper_report.claim_rows(paper_report.collect(tmp_path, runs, "isotropic"))}
    interval, outcome = rows[("solid-e1.8", "peak_deviator")]
    assert interval.estimate == pytest.approx(1.7) and interval.half_width == pytest.approx(0.0, abs=1e-9)
    assert outcome.outcome == "reproduced"
    assert rows[("solid-e1.8", "residual_deviator")][0].estimate == pytest.approx(1.7)
    interval, outcome = rows[("c30-e1.0", "peak_deviator")]
    assert interval.estimate == pytest.approx(1.2) and outcome.outcome == "not reproduced"
    assert rows[("c30-e1.8", "peak_deviator")][0].seeds == 0  # not run: no number
    verdicts = text.split("## Verdicts per preparation")[1].split("##")[0]
    line = next(row for row in verdicts.splitlines() if row.startswith("| elongation 1.0 → 1.8") and "| peak q |" in row)
    assert "×1.700" in line and "×1.200" in line  # isotropic, then deposited
    assert "fluctuations grow with elongation (solid, ε 1.8 / 1.0) | ×1.200" in text  # (110+120+130)/300
    assert "- c30-e1.0-Y4-isotropic-seed1: at ε1 = 10.00 % (step 9: runaway overlap)" in text
    assert "| 0.500 | 10 | [png](runs/solid-e1.0-isotropic-seed1/prepared.png) |" in text  # preparation s, CPU s
    assert "| 0.500 | – | [png](runs/c30-e1.0-Y4-isotropic-seed1/prepared.png) |" in text  # CPU not recorded
    assert "CPU of “–”: not known" in text
    assert f"1 excluded from every verdict because their preparation missed an end criterion ({unsettled})" in text
    assert "9e+09" not in text and "9.000e+09" not in text  # the excluded run's measures appear nowhere
    isotropic = text.split("## Preparation \"isotropic\"")[1].split("## Preparation \"deposited\"")[0]
    variant_rows = {line.split(" | ")[0].strip("| "): line for line in isotropic.splitlines() if line.startswith("| ")}
    assert variant_rows["solid-e1.8"].endswith("| 0.500 ± 0.000 | 89.0 ± 0.0 |")  # a and its tilt from vertical
    left = text.split("## Runs left")[1]
    assert "solid-e1.4-isotropic-seed1" in left and "c30-e1.8-isotropic-seed1" in left
    assert "solid-e1.0-isotropic-seed1" not in left
    assert (tmp_path / "fig7_elongation.png").stat().st_size > 10_000
    assert (tmp_path / "fig7_elongation_deposited.png").stat().st_size > 10_000
    assert "| solid-e1.0-isotropic-seed1 | 1 | 100 | 110 | 0 | -0.1 | -0.10% |" in text  # the energy budget
    assert not (tmp_path / "fig11_constriction_e1.4.png").exists()  # no finished run to show


def test_paper_figures_refuse_options_that_would_be_ignored(tmp_path, capsys):
    assert main(["figures", "--paper", "--seeds", "1", "--out", str(tmp_path)]) == 2
    assert "--seeds: --paper runs nothing" in capsys.readouterr().err


def test_the_command_lines_paper_cell_is_the_campaigns_cell():
    from refdem.biaxial import cell
    from refdem.cli.biaxial import cell_from_arguments
    from refdem.cli import build_parser

    arguments = build_parser().parse_args(["run", "biaxial", "--paper"])
    assert cell_from_arguments(arguments) == cell.PAPER_CELL
    assert paper_campaign.PAPER_CELL is cell.PAPER_CELL
    solid = paper_campaign.campaign_runs()["solid-e1.0-isotropic-seed1"]
    assert solid == replace(cell.PAPER_CELL, max_overlap_fraction=paper_campaign.GUARD)


def test_a_fourth_seed_of_some_variants_is_left_or_paired_and_never_invented(tmp_path):
    runs = paper_campaign.campaign_runs()
    factors = {1: 1.0, 2: 1.1, 3: 0.95, 4: 2.0}
    for seed, factor in factors.items():
        for variant, q in (("solid-e1.0", 2e4 * factor / 1.1), ("c0-e1.0", 2e4 * factor), ("c30-e1.0", 3e4 * factor)):
            name = paper_campaign.run_name(variant, seed, "isotropic")
            if name in runs:
                synthetic_run(tmp_path / "runs" / name, runs[name], q, 100.0)
    datasets = [paper_report.collect(tmp_path, runs, protocol) for protocol in paper_report.protocols_of(runs)]
    isotropic = datasets[0]
    assert isotropic["finished"]["c0-e1.0"] == [1, 2, 3, 4] and isotropic["finished"]["solid-e1.0"] == [1, 2, 3]
    left = [name for data in datasets for name in data["left"]]
    assert set(left) <= set(runs)
    assert [name for name in left if name.endswith(("seed4", "seed5"))] == [
        paper_campaign.run_name(variant, seed, "isotropic") for seed, variants in DECIDED.items() for variant in variants
        if (variant, seed) not in (("c0-e1.0", 4), ("c30-e1.0", 4))]
    rows = {(claim.numerator, claim.denominator, measure): interval
            for claim, measure, interval, _, _ in paper_report.claim_rows(isotropic)}
    constriction = rows[("c30-e1.0", "c0-e1.0", "peak_deviator")]
    assert constriction.seeds == 4 and constriction.estimate == pytest.approx(1.5)
    composite = rows[("c0-e1.0", "solid-e1.0", "peak_deviator")]  # seed 4 of c0-e1.0 alone is no pair
    assert composite.seeds == 3 and composite.estimate == pytest.approx(1.1)
    text = paper_report.markdown(datasets, "title", "examples/sweep_paper.toml", str(tmp_path))
    assert ("seeds 1–3 (1–4 for isotropic c0-e1.0, c30-e1.0, c0-e1.0-Y4, c30-e1.0-Y4, solid-e1.0-2Y, "
            "c0-e1.0-monomer; 1–5 for isotropic c30-e1.8, c0-e1.4, c30-e1.4, c0-e1.8), preparation protocols "
            "isotropic, deposited") in text
    section = text.split("## Preparation \"isotropic\"")[1].split("## Preparation \"deposited\"")[0]
    assert "| c0-e1.0 | 1,2,3,4 | " in section and "| solid-e1.0 | 1,2,3 | " in section
    study = paper_campaign.protocol_study_runs()
    assert paper_report.seeds_text([paper_report.collect(tmp_path, study, protocol)
                                    for protocol in paper_report.protocols_of(study)]) == "seeds 1–3"


def test_the_status_paragraph_reports_the_shared_claims_the_others_counted_and_the_stopped_runs(tmp_path):
    from refdem.verification.claims import status_text

    runs = paper_campaign.campaign_runs()
    for seed, factor in {1: 1.0, 2: 1.1, 3: 0.95}.items():
        for protocol in ("isotropic", "deposited"):
            for variant, q in (("solid-e1.0", 2e4 * factor), ("solid-e1.8", 1.7 * 2e4 * factor)):
                name = paper_campaign.run_name(variant, seed, protocol)
                synthetic_run(tmp_path / "runs" / name, runs[name], q, 100.0)
        for variant, q in (("c0-e1.4", 2e4 * factor), ("c30-e1.4", 2e4 * factor * (1.0 + 0.01 * seed))):
            name = paper_campaign.run_name(variant, seed)
            synthetic_run(tmp_path / "runs" / name, runs[name], q, 100.0,
                          stopped="runaway overlap between bodies 'lid' and 'p1'" if variant == "c30-e1.4" and seed == 2
                          else None)
    text = status_text(tmp_path, runs)
    finished = 3 * 2 * 2 + 3 * 2
    assert f"{finished} runs finished, {len(runs) - finished} left, 0 excluded" in text
    elongation = next(line for line in text.splitlines() if line.startswith("- Elongation 1.0 → 1.8"))
    assert "paper ×1.7" in elongation
    assert elongation.count("×1.70 [1.70, 1.70] (3 seeds)") == 4  # both strengths under both protocols
    assert elongation.count("isotropic, reproduced") == 2 and elongation.count("deposited, reproduced") == 2
    # the ε 1.4 constriction pair ran under one protocol only: counted, not spelled out (×1.02: below ×1.5)
    assert ("- The other 10 verdicts (isotropic, table below): 0 reproduced, 2 not reproduced, 0 undecided, "
            "8 without finished runs.") in text
    assert "- `c30-e1.4-isotropic-seed2` stopped at 10.0 % strain on its runaway-overlap guard." in text
