"""The committed biaxial runs: each compression starts from a settled, loaded, square packing,
no CSV books a negative stored energy, and a committed run repeats bit for bit (``refdem rerun``)."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from refdem.biaxial.pipeline import run_cell
from refdem.biaxial.rerun import OtherMachineCode, rerun
from refdem.biaxial.summary import read_summary
from refdem.runner import machine_code_digest
from test_biaxial import TINY_CELL

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"
RUNS = sorted(path.parent for path in RESULTS.glob("*/runs/*/summary.json"))


def first_row(path: Path) -> dict:
    with open(path) as handle:
        return {key: float(value) for key, value in next(csv.DictReader(handle)).items() if value != ""}


@pytest.mark.parametrize("folder", RUNS, ids=[f"{path.parent.parent.name}/{path.name}" for path in RUNS])
def test_every_committed_compression_starts_from_a_settled_loaded_square_packing(folder):
    row = first_row(folder / "compression" / "timeseries.csv")
    sigma3 = read_summary(folder)["cell"]["side_pressure"]
    assert 0.9 <= row["height"] / row["width"] <= 1.1
    for stress in ("sigma1", "sigma3_left", "sigma3_right"):
        assert abs(row[stress] / sigma3 - 1.0) <= 0.05, stress
    assert row["rms_speed"] <= 1e-3


def test_no_committed_csv_books_a_negative_stored_energy():
    negative = [str(path.relative_to(ROOT)) for path in (ROOT / "docs").rglob("timeseries.csv")
                if "elastic" in first_row(path) and first_row(path)["elastic"] < 0.0]
    assert not negative


def test_a_run_repeats_bit_for_bit_and_a_changed_row_is_found(tmp_path):
    run_cell(TINY_CELL, tmp_path / "run")
    comparison = rerun(tmp_path / "run", 30000)
    assert comparison.identical, comparison.difference
    assert comparison.stages[0] == "preparation/approach" and comparison.stages[-1] == "compression"
    assert comparison.rows > 30
    csv_path = tmp_path / "run" / "preparation" / "compaction" / "timeseries.csv"
    lines = csv_path.read_text().splitlines()
    lines[3] = lines[3].replace(",", ",1", 1)
    csv_path.write_text("\n".join(lines) + "\n")
    changed = rerun(tmp_path / "run", 30000)
    assert not changed.identical and changed.difference.startswith("preparation/compaction, row 3")


def test_a_run_of_other_machine_code_names_the_commit_to_check_out(tmp_path):
    run_cell(TINY_CELL, tmp_path / "run")
    summary_path = tmp_path / "run" / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary.update(machine_code="0" * 64, commit="0123abc")
    summary_path.write_text(json.dumps(summary))
    with pytest.raises(OtherMachineCode, match="check out commit 0123abc"):
        rerun(tmp_path / "run", 1000)


def test_a_committed_run_of_this_machine_code_repeats_its_first_steps(tmp_path):
    digest = machine_code_digest("compiled")
    matching = [folder for folder in RUNS if read_summary(folder).get("machine_code") == digest]
    assert matching, "no committed run was made by this checkout's machine code: remake one study"
    folder = min(matching, key=lambda path: read_summary(path)["cell"]["particles"])
    comparison = rerun(folder, 3000, scratch=tmp_path)
    assert comparison.identical, comparison.difference
    assert comparison.rows >= 12


@pytest.mark.parametrize("folder", RUNS, ids=[f"{path.parent.parent.name}/{path.name}" for path in RUNS])
def test_every_summary_measure_is_what_the_evaluation_gives_from_the_csv(folder):
    from refdem.biaxial.cell import BiaxialCell
    from refdem.biaxial.evaluation import run_measures
    from refdem.biaxial.generation import generate
    from refdem.io import read_csv

    summary = read_summary(folder)
    measures = run_measures(read_csv(folder / "compression" / "timeseries.csv"),
                            generate(BiaxialCell(**summary["cell"])).solid_area)
    for name, value in summary["measures"].items():
        assert getattr(measures, name) == pytest.approx(value, rel=1e-12, nan_ok=True), name


SETS = {"paper": "examples/sweep_paper.toml", "protocols": "examples/sweep_protocols.toml"}


@pytest.mark.parametrize("name", [name for name in SETS if (RESULTS / name / "results.md").exists()])
def test_each_results_page_is_what_its_report_writes_from_the_committed_runs(name):
    from refdem.campaigns.sweep_file import read_sweep
    from refdem.paper_figures import paper_report

    sweep = read_sweep(ROOT / SETS[name])
    folder = RESULTS / name
    datasets = [paper_report.collect(folder, sweep.runs, protocol) for protocol in paper_report.protocols_of(sweep.runs)]
    expected = paper_report.markdown(datasets, paper_report.TITLES[Path(SETS[name]).stem], SETS[name],
                                     f"docs/results/{name}")
    assert (folder / "results.md").read_text() == expected
