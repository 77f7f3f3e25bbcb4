"""The end criteria of a preparation: a packing a biaxial test may start from (docs/biaxial.md §3).

Each criterion is measured over the last :data:`WINDOW` seconds of the preparation's samples
(not one sample), from the CSV rows the cell observer writes (:mod:`refdem.biaxial.observer`):

- ``lid``, ``left``, ``right``: every wall stress within ±:data:`STRESS_TOLERANCE` of σ3;
- ``rms_speed``: the rms particle speed at most :data:`SPEED_RATIO` × the lid speed;
- ``unbalanced_force``: mean |net force| on the particles over the mean contact force (YADE's
  ``unbalancedForce``) at most :data:`UNBALANCED_LIMIT`;
- ``aspect``: height/width of the cell within :data:`ASPECT_RANGE`;
- ``friction``: the cell's friction on, its springs loaded for at least one window.

A preparation that misses any of them within its time budget has failed, and its compression
does not start (:class:`PreparationFailed`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

WINDOW = 0.05
"""Length of the window over which every criterion must hold [s]."""
STRESS_TOLERANCE = 0.03
"""Largest relative deviation of a wall stress from σ3 in the window."""
SPEED_RATIO = 0.1
"""Largest rms particle speed in the window, in units of the lid speed."""
UNBALANCED_LIMIT = 0.01
"""Largest unbalanced-force ratio in the window."""
ASPECT_RANGE = (0.9, 1.1)
"""Accepted height/width of the prepared cell."""


@dataclass(frozen=True)
class Criterion:
    """One end criterion, measured.

    Attributes
    ----------
    name : str
    value : float
        The measured value: the worst over the window (the last sample for ``aspect``).
    limit : str
        What ``value`` had to satisfy, e.g. ``"<= 0.03"``.
    held : bool
    """

    name: str
    value: float
    limit: str
    held: bool

    def __str__(self) -> str:
        return f"{self.name} {self.value:.4g} (needs {self.limit})"


@dataclass(frozen=True)
class Thresholds:
    """The numbers the criteria compare against (module constants by default)."""

    window: float = WINDOW
    stress_tolerance: float = STRESS_TOLERANCE
    speed_ratio: float = SPEED_RATIO
    unbalanced_limit: float = UNBALANCED_LIMIT
    aspect_range: tuple[float, float] = ASPECT_RANGE


def window_rows(time, window: float) -> np.ndarray:
    """(K,) bool: the samples at times ``time`` (K,) [s] that make up the last ``window``
    seconds: those after ``time[-1] − window`` and the last one at or before it, so that the
    window is covered whole whenever the samples span it."""
    time = np.asarray(time, dtype=float)
    before = np.flatnonzero(time <= time[-1] - window * (1.0 - 1e-9))
    inside = np.zeros(len(time), dtype=bool)
    inside[before[-1] if len(before) else 0:] = True
    return inside


def measured_criteria(columns: dict, side_pressure: float, lid_speed: float, friction_time: float,
                      thresholds: Thresholds = Thresholds()) -> tuple[Criterion, ...]:
    """Every end criterion over the last window of ``columns``.

    Parameters
    ----------
    columns : dict of str -> ndarray
        The CSV columns of the preparation's last stage so far, at least its last window
        (``time``, ``sigma1``, ``sigma3_left``,
        ``sigma3_right``, ``rms_speed``, ``unbalanced_force``, ``width``, ``height``).
    side_pressure : float
        σ3 [N/m].
    lid_speed : float
        The compression's lid speed [m/s].
    friction_time : float
        How long the cell's friction has acted [s] (0 while the preparation is frictionless).
    """
    inside = window_rows(columns["time"], thresholds.window)
    time = np.asarray(columns["time"], dtype=float)[inside]
    covered = float(time[-1] - time[0]) >= thresholds.window * (1.0 - 1e-9)

    def worst(name):
        return float(np.max(np.asarray(columns[name], dtype=float)[inside]))

    def stress(name):
        deviation = np.abs(np.asarray(columns[name], dtype=float)[inside] / side_pressure - 1.0)
        value = float(np.max(deviation))
        return Criterion(name, value, f"<= {thresholds.stress_tolerance:g}",
                         covered and value <= thresholds.stress_tolerance)

    speed_limit = thresholds.speed_ratio * lid_speed
    aspect = float(columns["height"][-1] / columns["width"][-1])
    low, high = thresholds.aspect_range
    return (
        stress("sigma1"), stress("sigma3_left"), stress("sigma3_right"),
        Criterion("rms_speed", worst("rms_speed"), f"<= {speed_limit:g} m/s",
                  covered and worst("rms_speed") <= speed_limit),
        Criterion("unbalanced_force", worst("unbalanced_force"), f"<= {thresholds.unbalanced_limit:g}",
                  covered and worst("unbalanced_force") <= thresholds.unbalanced_limit),
        Criterion("aspect", aspect, f"in [{low:g}, {high:g}]", low <= aspect <= high),
        Criterion("friction_time", friction_time, f">= {thresholds.window:g} s",
                  friction_time >= thresholds.window * (1.0 - 1e-9)),
    )


def all_held(criteria) -> bool:
    return all(criterion.held for criterion in criteria)


def criteria_record(criteria) -> dict:
    """``{name: {"value", "limit", "held"}}`` for ``summary.json``."""
    return {criterion.name: {key: value for key, value in asdict(criterion).items() if key != "name"}
            for criterion in criteria}


class PreparationFailed(RuntimeError):
    """A preparation that missed an end criterion within its budget; the message names each
    missed criterion with its value."""

    def __init__(self, label: str, criteria):
        self.criteria = tuple(criteria)
        missed = "; ".join(str(criterion) for criterion in self.criteria if not criterion.held)
        super().__init__(f"preparation of {label} failed its end criteria: {missed}; the compression does not "
                         "start (--force-compression runs it anyway, flagged and left out of every verdict)")
