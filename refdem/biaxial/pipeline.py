"""The biaxial experiment on one page (docs/biaxial.md).

generate → prepare → check → compress → evaluate → summarise. Every stage resumes from
what ``out_dir`` already holds, so an interrupted run goes on where it stopped.
"""

from __future__ import annotations

import json
from pathlib import Path

from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.compression import compress
from refdem.biaxial.criteria import PreparationFailed
from refdem.biaxial.generation import generate
from refdem.biaxial.preparation import prepare
from refdem.biaxial.summary import run_summary, write_summary
from refdem.io import read_csv
from refdem.runner import DIAGNOSTIC, RunResult, recorded_seconds
from refdem.simulation import SimulationError, preferred_engine


def run_cell(cell: BiaxialCell, out_dir: str | Path, engine: str | None = None, progress: bool = False,
             on_output=None, force_compression: bool = False) -> RunResult:
    """Prepare ``cell`` in ``out_dir``, check its end criteria, compress it, write ``summary.json``.

    Raises
    ------
    PreparationFailed
        When the preparation missed an end criterion (then nothing is compressed), unless
        ``force_compression``: the run is then flagged in its summary and left out of every
        verdict.
    SimulationError
        When the compression stops early (e.g. a runaway overlap); its summary of what it
        reached is written first, so the run counts as done.
    """
    engine = engine or preferred_engine()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prepared = prepare(cell, out_dir, engine=engine, progress=progress)
    if not prepared.held and not force_compression:
        raise PreparationFailed(cell.label, prepared.criteria)
    return compress_and_summarise(cell, out_dir, prepared, engine, progress, on_output)


def compress_and_summarise(cell: BiaxialCell, out_dir: str | Path, prepared, engine: str, progress: bool = False,
                           on_output=None, preparation_dt: float | None = None) -> RunResult:
    """Compress ``prepared`` (:class:`~refdem.biaxial.preparation.Prepared`) into
    ``out_dir/compression`` and write ``out_dir/summary.json`` (also when the compression
    stops early with a SimulationError, which is raised again); ``preparation_dt``: see
    :func:`~refdem.biaxial.compression.compression_simulation`."""
    folder = Path(out_dir) / "compression"

    def summarise(seconds: tuple[float, float], stopped: str | None = None) -> None:
        summary = run_summary(cell, prepared, read_csv(folder / "timeseries.csv"),
                              json.loads((folder / "scene.json").read_text()), generate(cell).solid_area, engine,
                              seconds, stopped, forced=not prepared.held)
        write_summary(Path(out_dir), summary)

    try:
        result = compress(cell, out_dir, prepared, engine=engine, progress=progress, on_output=on_output,
                          preparation_dt=preparation_dt)
    except SimulationError as error:
        summarise(recorded_seconds(folder / DIAGNOSTIC), str(error))
        raise
    summarise((result.seconds, result.cpu_seconds))
    return result
