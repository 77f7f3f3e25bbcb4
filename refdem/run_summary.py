"""``summary.json`` of a biaxial run: every strength measure, the servo's accuracy, the cost.

Written by :func:`refdem.biaxial.run_cell` when the compression has finished, next to
``preparation/`` and ``compression/``. Keys:

- ``label``, ``cell`` (every :class:`refdem.biaxial.BiaxialCell` field), ``engine``;
- ``machine_code``: with the compiled engine, the SHA-256 of the sources its machine code is
  made from (:func:`refdem.runner.machine_code_digest`) when the run finished: a checkout with
  the same digest repeats the run bit for bit, one with another digest only to rounding, then
  statistically (a run resumed across a change of the digest said so on stderr when it
  resumed); null for the other engines;
- ``preparation``: ``settled``, ``steps``, ``time`` [s], ``packing_fraction`` (particle area /
  cell area), ``coordination`` (particle contacts per particle), ``wall_seconds`` and
  ``cpu_seconds`` of the call that finished it;
- ``compression``: ``steps``, ``dt`` [s], ``contact_time`` T [s], ``samples``,
  ``final_strain``, ``stopped`` (null, or why the run stopped before ``max_strain``),
  ``wall_seconds`` and ``cpu_seconds`` of the call that finished it (a resumed run counts
  only the part after resuming);
- ``servo``: ``mass`` M [kg], ``mean_outward_speed`` of the side walls [m/s] and
  ``expected_sigma3_offset`` = M v / (dt h) [N/m], the lag of the servo of paper eqs. (4–5)
  (docs/biaxial.md, servo accuracy);
- ``measures``: the fields of :class:`refdem.metrics.Measures` (NaN written as null).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from refdem.io import atomic_write_text, read_csv
from refdem.metrics import compression_measures
from refdem.runner import machine_code_digest

SUMMARY = "summary.json"


def expected_sigma3_offset(servo_mass: float, dt: float, outward_speed: float, height: float) -> float:
    """σ3 measured minus σ3 prescribed [N/m] when a side wall moves outwards at ``outward_speed``.

    The servo of paper eqs. (4–5) moves a wall by ``dt²/M (p l + F)`` per step, so a wall
    moving at speed v needs ``p l + F = M v / dt``: the walls lag by ``M v / (dt l)`` in stress,
    the measured σ3 = −F / l exceeding p while the cell widens.
    """
    return servo_mass * outward_speed / (dt * height)


def summary(cell, out_dir: str | Path, prepared: dict, solid_area: float, prepared_size: tuple[float, float],
            engine: str, compression_seconds: tuple[float, float], stopped: str | None = None) -> dict:
    """The summary of the finished run in ``out_dir`` (see the module docstring).

    Parameters
    ----------
    cell : BiaxialCell
    prepared : dict
        What :func:`refdem.biaxial.prepare` returned.
    solid_area : float
        Total particle area [m²].
    prepared_size : (float, float)
        Inner width and height of the prepared cell [m].
    compression_seconds : (float, float)
        Wall and CPU seconds of the compression call.
    stopped : str, optional
        Why the compression stopped before ``max_strain``.
    """
    out_dir = Path(out_dir)
    columns = read_csv(out_dir / "compression" / "timeseries.csv")
    scene = json.loads((out_dir / "compression" / "scene.json").read_text())
    coordination = 2.0 * float(prepared["state_body_contact_count"]) / cell.particles
    measures = compression_measures(columns, solid_area, prepared_size[0] * prepared_size[1], coordination)
    servo_mass = cell.servo_mass_factor * cell.density * solid_area
    duration = float(columns["time"][-1] - columns["time"][0])
    outward_speed = 0.5 * float((columns["right_x"][-1] - columns["right_x"][0])
                                - (columns["left_x"][-1] - columns["left_x"][0])) / duration
    return {
        "label": cell.label,
        "cell": asdict(cell),
        "engine": engine,
        "machine_code": machine_code_digest(engine),
        "preparation": {
            "settled": bool(prepared["settled"]),
            "steps": int(prepared["state_step"]),
            "time": float(prepared["time"]),
            "packing_fraction": measures.packing_fraction,
            "coordination": measures.coordination,
            "wall_seconds": float(prepared["wall_seconds"]),
            "cpu_seconds": float(prepared["cpu_seconds"]),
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
        "measures": asdict(measures),
    }


def write_summary(*arguments) -> Path:
    """Write :func:`summary` (same arguments) to ``out_dir/summary.json`` atomically."""
    data = summary(*arguments)
    return atomic_write_text(Path(arguments[1]) / SUMMARY, json.dumps(_without_nan(data), indent=2) + "\n")


def read_summary(folder: str | Path) -> dict | None:
    """The summary of the run in ``folder`` (NaN restored from null), or None if there is none."""
    path = Path(folder) / SUMMARY
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    data["measures"] = {key: (math.nan if value is None else value) for key, value in data["measures"].items()}
    return data


def _without_nan(value):
    if isinstance(value, dict):
        return {key: _without_nan(item) for key, item in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
