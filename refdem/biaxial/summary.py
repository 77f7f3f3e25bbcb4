"""``summary.json`` of a biaxial run: what made it, how it was prepared, every measure.

Written by :func:`refdem.biaxial.pipeline.run_cell` when the compression has ended, next to
``preparation/`` and ``compression/``. Keys (schema :data:`SCHEMA_VERSION`):

- ``schema_version``, ``label``, ``cell`` (every :class:`~refdem.biaxial.cell.BiaxialCell`
  field), ``engine``;
- ``commit``: the git commit of the source tree that ran it (with ``+dirty`` when the tree had
  uncommitted changes), null outside a git checkout;
- ``machine_code``: with the compiled engine, the SHA-256 of the sources its machine code is
  made from (:func:`refdem.runner.machine_code_digest`); a checkout with the same digest
  repeats the run bit for bit (``refdem rerun``); null for the other engines;
- ``preparation``: ``protocol``, ``held`` (every end criterion held), ``forced`` (the
  compression ran although one did not: such a run is left out of every verdict),
  ``criteria`` (name -> value, limit, held), ``stages`` (name -> ended, start time, wall and
  CPU seconds), ``steps``, ``time`` [s], ``wall_seconds`` and ``cpu_seconds`` (summed over
  the stages), and ``packing``: the prepared packing
  (:func:`refdem.biaxial.evaluation.packing_record`);
- ``compression``: ``steps``, ``dt`` [s], ``contact_time`` T [s], ``samples``,
  ``final_strain``, ``stopped`` (null, or why the run stopped before ``max_strain``),
  ``wall_seconds`` and ``cpu_seconds``;

  seconds are summed over every process that ran a part of the run (a resumed run counts
  what its steps cost, not the time it waited), CPU seconds over all threads; NaN (null)
  where a part was run by a version of refdem that did not record them;
- ``servo``: ``mass`` M [kg], ``mean_outward_speed`` of the side walls [m/s] and
  ``expected_sigma3_offset`` = M v / (dt h) [N/m], the lag of the servo of paper eqs. (4–5);
- ``measures``: the fields of :class:`refdem.metrics.Measures` (NaN written as null).
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import asdict
from functools import cache
from pathlib import Path

import numpy as np

from refdem.biaxial.criteria import criteria_record
from refdem.biaxial.evaluation import first_row, packing_record, run_measures
from refdem.io import atomic_write_text
from refdem.runner import machine_code_digest

SUMMARY = "summary.json"
SCHEMA_VERSION = 2


@cache
def source_commit() -> str | None:
    """The git commit of the source tree refdem runs from (``+dirty`` with uncommitted
    changes to tracked files), or None outside a git checkout."""
    folder = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=folder, capture_output=True, text=True, check=True)
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=folder,
                                capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit.stdout.strip() + ("+dirty" if status.stdout.strip() else "")


def expected_sigma3_offset(servo_mass: float, dt: float, outward_speed: float, height: float) -> float:
    """σ3 measured minus σ3 prescribed [N/m] when a side wall moves outwards at ``outward_speed``.

    The servo of paper eqs. (4–5) moves a wall by ``dt²/M (p l + F)`` per step, so a wall
    moving at speed v needs ``p l + F = M v / dt``: the walls lag by ``M v / (dt l)`` in stress,
    the measured σ3 = −F / l exceeding p while the cell widens.
    """
    return servo_mass * outward_speed / (dt * height)


def run_summary(cell, prepared, columns: dict, scene: dict, solid_area: float, engine: str,
                compression_seconds: tuple[float, float], stopped: str | None = None,
                forced: bool = False) -> dict:
    """The summary of a finished run (see the module docstring).

    Parameters
    ----------
    cell : BiaxialCell
    prepared : Prepared
        The prepared packing (:func:`refdem.biaxial.preparation.prepare`).
    columns : dict of str -> ndarray
        The compression's CSV columns.
    scene : dict
        The compression's ``scene.json``.
    solid_area : float
        Total particle area [m²].
    compression_seconds : (float, float)
        Wall and CPU seconds of the compression (:class:`refdem.runner.RunResult`).
    stopped : str, optional
        Why the compression stopped before ``max_strain``.
    forced : bool
        The compression ran although the preparation missed an end criterion.
    """
    servo_mass = cell.servo_mass_factor * cell.density * solid_area
    duration = float(columns["time"][-1] - columns["time"][0])
    outward_speed = 0.5 * float((columns["right_x"][-1] - columns["right_x"][0])
                                - (columns["left_x"][-1] - columns["left_x"][0])) / max(duration, scene["dt"])
    state = prepared.handover.state
    return {
        "schema_version": SCHEMA_VERSION,
        "label": cell.label,
        "cell": asdict(cell),
        "engine": engine,
        "commit": source_commit(),
        "machine_code": machine_code_digest(engine),
        "preparation": {
            "protocol": cell.preparation,
            "held": prepared.held,
            "forced": forced,
            "criteria": criteria_record(prepared.criteria),
            "stages": prepared.stages,
            "steps": int(state.step),
            "time": float(state.time),
            "wall_seconds": float(sum(stage["seconds"] for stage in prepared.stages.values())),
            "cpu_seconds": prepared.cpu_seconds,
            "packing": packing_record(first_row(columns), solid_area),
        },
        "compression": {
            "steps": int(columns["step"][-1]),
            "dt": scene["dt"],
            "contact_time": scene["contact_time"],
            "samples": len(columns["step"]),
            "final_strain": float(columns["strain"][-1]),
            "stopped": stopped,
            "wall_seconds": compression_seconds[0],
            "cpu_seconds": compression_seconds[1],
        },
        "servo": {
            "mass": servo_mass,
            "mean_outward_speed": outward_speed,
            "expected_sigma3_offset": expected_sigma3_offset(servo_mass, scene["dt"], outward_speed,
                                                             float(np.mean(columns["height"]))),
        },
        "measures": asdict(run_measures(columns, solid_area)),
    }


def write_summary(folder: str | Path, summary: dict) -> Path:
    """Write ``summary`` to ``folder/summary.json`` atomically (NaN as null)."""
    return atomic_write_text(Path(folder) / SUMMARY, json.dumps(_without_nan(summary), indent=2) + "\n")


def read_summary(folder: str | Path) -> dict | None:
    """The summary of the run in ``folder`` (NaN restored from null), or None if there is none."""
    path = Path(folder) / SUMMARY
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    data["measures"] = {key: (math.nan if value is None else value) for key, value in data["measures"].items()}
    return data


def in_verdicts(summary: dict) -> bool:
    """A run may stand in a verdict: its preparation met every end criterion (not forced)."""
    preparation = summary.get("preparation", {})
    return bool(preparation.get("held")) and not preparation.get("forced", False)


def _without_nan(value):
    if isinstance(value, dict):
        return {key: _without_nan(item) for key, item in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
