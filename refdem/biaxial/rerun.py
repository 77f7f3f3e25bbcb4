"""Rerunning the first steps of a committed biaxial run, and comparing its CSV rows exactly.

A committed run folder holds its ``summary.json`` (cell, engine, commit, machine-code digest)
and the CSV of every stage. :func:`rerun` runs the same cell from its start on this checkout
for ``steps`` steps (the preparation's stages in order, then the compression) into a scratch
folder, and compares every row it wrote with the committed row of the same stage, as text.
A checkout whose compiled machine code comes from other sources than the run's repeats it
only to rounding: the rerun then refuses and names the commit to check out.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.compression import compress
from refdem.biaxial.preparation import prepare
from refdem.biaxial.summary import read_summary
from refdem.runner import machine_code_digest


class OtherMachineCode(RuntimeError):
    """The run was made by machine code of other sources than this checkout's."""


@dataclass(frozen=True)
class Comparison:
    """What a rerun compared.

    Attributes
    ----------
    rows : int
        CSV rows compared (every stage together).
    stages : tuple of str
        The stage folders compared, in order.
    difference : str or None
        The first differing row (stage, row number, both texts), or None when every row is
        identical.
    """

    rows: int
    stages: tuple[str, ...]
    difference: str | None

    @property
    def identical(self) -> bool:
        return self.difference is None


def _compare_csv(committed: Path, rerun: Path, stage: str) -> tuple[int, str | None]:
    expected = committed.read_text().splitlines()
    found = rerun.read_text().splitlines()
    if found[0] != expected[0]:
        return 0, f"{stage}: the columns differ:\n  committed {expected[0]}\n  rerun     {found[0]}"
    for index, line in enumerate(found[1:], start=1):
        if index >= len(expected) or line != expected[index]:
            committed_line = expected[index] if index < len(expected) else "(no such row)"
            return index - 1, f"{stage}, row {index}:\n  committed {committed_line}\n  rerun     {line}"
    return len(found) - 1, None


def rerun(folder: str | Path, steps: int, scratch: str | Path | None = None) -> Comparison:
    """Rerun the first ``steps`` steps of the committed run in ``folder`` and compare its rows.

    Raises
    ------
    OtherMachineCode
        When this checkout's machine-code digest differs from the run's; the message names the
        commit that made the run.
    FileNotFoundError
        When ``folder`` has no ``summary.json``.
    """
    folder = Path(folder)
    summary = read_summary(folder)
    if summary is None:
        raise FileNotFoundError(f"{folder} has no summary.json: not a finished run")
    engine = summary["engine"]
    current = machine_code_digest(engine)
    if summary.get("machine_code") != current:
        raise OtherMachineCode(
            f"{folder} was made by machine code {str(summary.get('machine_code'))[:12]} and this checkout has "
            f"{str(current)[:12]}: it repeats only to rounding here; check out commit {summary.get('commit')} to rerun it")
    cell = BiaxialCell(**summary["cell"])
    with tempfile.TemporaryDirectory(dir=scratch) as work:
        work = Path(work)
        prepared = prepare(cell, work, engine=engine, step_limit=steps)
        if prepared is not None:
            compress(cell, work, prepared, engine=engine, step_limit=max(steps - prepared.handover.state.step, 0))
        rows, stages = 0, []
        for csv in sorted(work.rglob("timeseries.csv"), key=lambda path: path.stat().st_mtime_ns):
            stage = str(csv.parent.relative_to(work))
            compared, difference = _compare_csv(folder / stage / "timeseries.csv", csv, stage)
            rows += compared
            stages.append(stage)
            if difference is not None:
                return Comparison(rows, tuple(stages), difference)
    return Comparison(rows, tuple(stages), None)
