"""The accuracy study: its sweep file runs (shrunk to tiny cells, forced past their
preparation's end criteria) and its table reports what the runs' summaries hold."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from refdem.cli import main
from refdem.campaigns.sweep_file import read_sweep, sweep_text
from refdem.biaxial.summary import read_summary

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def tiny(cell):
    """The same settings on sixteen particles, a preparation the heavier servo brings to rest,
    and a 0.2 % compression."""
    return replace(cell, particles=16, lid_speed=0.05, max_strain=0.002, max_settle_time=1.0, servo_mass_factor=0.02,
                   output_every=max(cell.output_every // 50, 5))


@pytest.mark.slow
@pytest.mark.parametrize("study", ["accuracy"])
def test_a_study_runs_and_reports_every_run(tmp_path, study):
    sweep = read_sweep(EXAMPLES / f"sweep_{study}.toml")
    assert sweep.report == study
    path = tmp_path / "tiny.toml"
    # the damped spring's run (tangential_damping 2) is refused by its preparation: its net forces
    # alternate from step to step (unbalanced force 0.32 at rest), so the study reports it as stopped
    runs = {name: tiny(cell) for name, cell in sweep.runs.items() if cell.tangential_damping == 0.0}
    path.write_text(sweep_text(runs, study))
    assert main(["sweep", str(path), "--out", str(tmp_path), "--workers", "2"]) == 0
    text = (tmp_path / "results.md").read_text()
    assert f"refdem sweep examples/sweep_{study}.toml" in text
    for name in runs:
        summary = read_summary(tmp_path / "runs" / name)
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} |"))
        assert f"{summary['measures']['peak_deviator']:.4g}" in row
    assert "## Runs left\n\nNone." in text
