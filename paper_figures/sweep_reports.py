"""The report a sweep file names, written from the sweep's finished runs.

A sweep file's ``report`` key (:data:`refdem.campaigns.sweep_file.REPORTS`) chooses the
module that writes it: ``"runs"`` :mod:`~refdem.paper_figures.sweep_report` (a table and the
curves), ``"accuracy"`` :mod:`~refdem.paper_figures.protocol_studies` (what accuracy costs),
``"paper"`` :mod:`~refdem.paper_figures.paper_report` (a campaign's results and figures, per
preparation protocol). Each reads the runs in ``OUT/runs`` and runs nothing.
"""

from __future__ import annotations

from pathlib import Path

from refdem.campaigns.sweep_file import Sweep
from refdem.paper_figures import paper_report, protocol_studies, sweep_report


def write_sweep_report(sweep: Sweep, out_dir: Path, title: str) -> list[Path]:
    """The report the sweep names, from its finished runs in ``out_dir/runs``."""
    if sweep.report == "paper":
        return paper_report.write(out_dir, sweep.runs, sweep_file=sweep.source)
    if sweep.report == "accuracy":
        return protocol_studies.write(sweep.report, sweep.runs, out_dir)
    return sweep_report.write(sweep.runs, out_dir, title)
