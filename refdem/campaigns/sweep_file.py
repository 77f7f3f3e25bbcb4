"""The sweep file: a list of biaxial cells, one ``[[runs]]`` table each, and the report to write.

Each table holds :class:`refdem.biaxial.cell.BiaxialCell` fields (the paper's cell for the
fields not given) and an optional ``name``, the run's folder (default the cell's label), e.g.::

    report = "runs"

    [[runs]]
    name = "small"
    particles = 16
    max_strain = 0.005

The optional top-level ``report`` names what is written from the finished runs: ``"runs"``
(default: a table and the curves), ``"accuracy"`` (what accuracy costs), ``"paper"`` (the
results and figures of a campaign, per preparation protocol).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from refdem.biaxial.cell import CELL_FIELDS, BiaxialCell, cell_from_table
from refdem.scene import SceneError, read_toml

REPORTS = ("runs", "accuracy", "paper")
"""Values of a sweep file's ``report`` key."""


@dataclass(frozen=True)
class Sweep:
    """A sweep file: its runs (folder name -> cell, in file order) and its report."""

    runs: dict
    report: str = "runs"
    source: str = ""
    """The path of the sweep file as given."""


def read_sweep(path: str | Path) -> Sweep:
    """The runs and the report of a sweep file.

    Raises
    ------
    SceneError
        On a missing, unreadable or malformed file, a missing or empty ``runs`` list, any
        other top-level key than ``report``, an
        unknown report, a key that is neither a BiaxialCell field nor ``name`` (naming the run
        and the key), a bad value, or two runs with one folder name.
    """
    document = read_toml(path, "sweep file")
    extra = sorted(set(document) - {"runs", "report"})
    if extra:
        raise SceneError(f"{path}: unknown top-level key {extra[0]!r}; a sweep has [[runs]] tables and a report")
    report = document.get("report", "runs")
    if not isinstance(report, str) or report not in REPORTS:
        raise SceneError(f"{path}: report: expected one of {', '.join(map(repr, REPORTS))}, got {report!r}")
    runs = document.get("runs")
    if not isinstance(runs, list) or not runs:
        raise SceneError(f"{path}: needs at least one [[runs]] table")
    cells = {}
    for index, run in enumerate(runs):
        where = f"runs[{index}]"
        if not isinstance(run, dict):
            raise SceneError(f"{path}: {where}: expected a table, got {type(run).__name__}")
        run = dict(run)
        name = run.pop("name", None)
        try:
            cell = cell_from_table(run, where)
        except SceneError as error:
            raise SceneError(f"{path}: {error}") from None
        name = cell.label if name is None else name
        if not isinstance(name, str) or not name or "/" in name:
            raise SceneError(f"{path}: {where}.name: must be a folder name, got {name!r}")
        if name in cells:
            raise SceneError(f"{path}: {where}.name: a second run named {name!r}")
        cells[name] = cell
    return Sweep(cells, report, str(path))


def sweep_text(runs: dict, report: str = "runs", comments=(), explicit=()) -> str:
    """The sweep file of ``runs`` (name -> cell; the inverse of :func:`read_sweep`): each run
    with the fields named in ``explicit`` and those that differ from the BiaxialCell defaults."""
    defaults = BiaxialCell()
    lines = [f"# {comment}" if comment else "#" for comment in comments] + [f"report = {_toml_value(report)}", ""]
    for name, cell in runs.items():
        lines += ["[[runs]]", f"name = {_toml_value(name)}"]
        lines += [f"{field} = {_toml_value(getattr(cell, field))}" for field in CELL_FIELDS
                  if field in explicit or getattr(cell, field) != getattr(defaults, field)]
        lines.append("")
    return "\n".join(lines)


def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def load_sweep(path: str | Path) -> list[BiaxialCell]:
    """The cells of a sweep file, in file order (see :func:`read_sweep`)."""
    return list(read_sweep(path).runs.values())
