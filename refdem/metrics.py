"""Strength measures of one biaxial compression.

Arrays of shape (K,) over the K samples of the compression, paper §3–4:

- peak lid stress σ1, peak deviator q = σ1 − σ3 and peak mobilised friction angle
  φ = asin((σ1 − σ3)/(σ1 + σ3)), with σ3 the stress measured at the side walls;
- residual deviator: the mean q over the strain band :data:`RESIDUAL_BAND` (NaN for a run
  that stopped before the band's end);
- stiffness: slope of a straight line fitted to the first rise of σ1 through 20–60 % of its
  peak excess over σ3 (:func:`align_on_linear_regime`);
- strain at the peak and at the minimal volume: a maximum (minimum) at the run's last sample
  is no peak (no minimum) within the run, reported as NaN;
- σ3's mean, standard deviation and range (how well the servo holds the side pressure);
- fluctuations: the standard deviation of σ1 about its running mean after the peak.

Sign convention: stresses are compressive positive [N/m]; strains are compressive positive.
The intervals of these measures over seeds, and the verdicts of the paper's claims, are in
:mod:`refdem.verdicts`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LINEAR_REGIME = (0.2, 0.6)
"""Band of the peak excess stress (σ1 − σ3) in which the linear regime is fitted."""

RESIDUAL_BAND = (0.07, 0.10)
"""Strain band of the residual strength: the mean deviator over the last 3 % of a 10 % run
(soil mechanics' critical state)."""

FLUCTUATION_WINDOW_STRAIN = 0.005
"""Width (in strain) of the centred running mean about which the fluctuations are measured."""


def deviator(sigma1, sigma3) -> np.ndarray:
    """Deviator stress q = σ1 − σ3 [N/m], shape of the inputs."""
    return np.asarray(sigma1, dtype=float) - np.asarray(sigma3, dtype=float)


def friction_angle(sigma1, sigma3) -> np.ndarray:
    """Mobilised friction angle φ = asin((σ1 − σ3)/(σ1 + σ3)) [degrees] (Mohr–Coulomb)."""
    sigma1 = np.asarray(sigma1, dtype=float)
    sigma3 = np.asarray(sigma3, dtype=float)
    return np.degrees(np.arcsin((sigma1 - sigma3) / (sigma1 + sigma3)))


@dataclass(frozen=True)
class Extremum:
    """The largest (or smallest) sample of a curve.

    Attributes
    ----------
    value : float
        The extreme value (the largest sample even when it is the last one).
    strain : float
        Its strain; NaN when it is the run's last sample (no extremum within the run).
    index : int
        Its sample index.
    within_run : bool
        False when the extreme sample is the last one: the curve was still rising (falling).
    """

    value: float
    strain: float
    index: int
    within_run: bool


def peak(strain, values) -> Extremum:
    """The maximum of ``values`` (K,) over ``strain`` (K,)."""
    values = np.asarray(values, dtype=float)
    index = int(np.argmax(values))
    return _extremum(strain, values, index)


def minimum(strain, values) -> Extremum:
    """The minimum of ``values`` (K,) over ``strain`` (K,) (e.g. the cell volume)."""
    values = np.asarray(values, dtype=float)
    index = int(np.argmin(values))
    return _extremum(strain, values, index)


def _extremum(strain, values, index) -> Extremum:
    within = index < len(values) - 1
    return Extremum(float(values[index]), float(np.asarray(strain, dtype=float)[index]) if within else math.nan,
                    index, within)


def align_on_linear_regime(strain, stress, baseline=0.0, low=LINEAR_REGIME[0], high=LINEAR_REGIME[1]):
    """Shift a stress–strain curve so that its linear regime starts at zero strain.

    A straight line is fitted to the first rise of the stress above ``baseline`` from ``low``
    to ``high`` times the peak's (the contiguous run of samples from the first one above
    ``low`` to the last one before ``high`` is passed); the strain is shifted so that this line
    passes through ``stress = baseline`` at zero strain. For the biaxial cell the baseline is
    σ3: the lid stress starts at σ3 in the isotropic state, so aligning on σ1 = 0 would shift
    every curve by σ3 / stiffness (docs/biaxial.md, evaluation).

    Parameters
    ----------
    strain, stress : array_like, shape (K,)
    baseline : float
        Stress of the unloaded state [N/m].

    Returns
    -------
    shifted_strain : ndarray, shape (K,)
    stiffness : float
        Slope of the fitted line [N/m]; NaN if the regime has fewer than two points (the
        curve is then only shifted to start at zero).
    """
    strain = np.asarray(strain, dtype=float)
    excess = np.asarray(stress, dtype=float) - baseline
    peak_stress = float(excess.max())
    start = int(np.argmax(excess >= low * peak_stress))
    past_high = np.flatnonzero(excess[start:] > high * peak_stress)
    stop = start + (int(past_high[0]) if len(past_high) else len(excess) - start)
    window = np.arange(start, stop)  # the first rise through the band: later dips are not the linear regime
    if len(window) < 2:
        return strain - strain[0], float("nan")
    slope, intercept = np.polyfit(strain[window], excess[window], 1)
    return strain + intercept / slope, float(slope)


def running_mean(values, window: int) -> np.ndarray:
    """Centred moving average of ``values`` (K,) over ``window`` samples (odd); near the ends
    the window shrinks symmetrically, so a straight line is its own running mean."""
    values = np.asarray(values, dtype=float)
    index = np.arange(len(values))
    half = np.minimum(np.minimum(window // 2, index), len(values) - 1 - index)
    cumulative = np.concatenate([[0.0], np.cumsum(values)])
    return (cumulative[index + half + 1] - cumulative[index - half]) / (2 * half + 1)


def fluctuation(strain, sigma1, window_strain: float = FLUCTUATION_WINDOW_STRAIN) -> float:
    """Standard deviation [N/m] of σ1 about its centred running mean, after the peak of σ1.

    The running mean takes the odd number of samples closest to ``window_strain`` (at least 3);
    the deviations are taken from the peak on, at the samples whose whole window lies inside
    the run. NaN when the peak is the last sample or fewer than 3 such samples exist.
    """
    strain = np.asarray(strain, dtype=float)
    sigma1 = np.asarray(sigma1, dtype=float)
    top = peak(strain, sigma1)
    increment = float(np.median(np.diff(strain))) if len(strain) > 1 else 0.0
    if not top.within_run or not increment > 0:
        return math.nan
    window = max(3, 2 * int(round(0.5 * window_strain / increment)) + 1)
    half = window // 2
    evaluated = slice(max(top.index, half), len(sigma1) - half)
    residual = (sigma1 - running_mean(sigma1, window))[evaluated]
    return float(np.std(residual)) if len(residual) >= 3 else math.nan


@dataclass(frozen=True)
class Measures:
    """Every measure of one compression (stresses [N/m], strains dimensionless, φ [degrees]).

    ``strain_at_peak`` is the strain of the peak deviator; ``peak_within_run`` is False when q
    was largest at the last sample (then ``strain_at_peak`` is NaN and the peaks are lower
    bounds). ``packing_fraction`` and ``coordination`` are those at the end of the preparation.
    """

    peak_sigma1: float
    peak_deviator: float
    residual_deviator: float
    peak_friction_angle: float
    stiffness: float
    strain_at_peak: float
    peak_within_run: bool
    strain_at_min_volume: float
    packing_fraction: float
    coordination: float
    sigma3_mean: float
    sigma3_sd: float
    sigma3_min: float
    sigma3_max: float
    fluctuation: float


MEASURE_NAMES = ("peak_sigma1", "peak_deviator", "residual_deviator", "peak_friction_angle", "stiffness", "strain_at_peak",
                 "strain_at_min_volume", "packing_fraction", "coordination", "sigma3_mean", "sigma3_sd",
                 "sigma3_min", "sigma3_max", "fluctuation")
"""The numeric fields of :class:`Measures`, in report order."""


def residual_deviator(strain, q, band: tuple[float, float] = RESIDUAL_BAND) -> float:
    """Mean of ``q`` (K,) over the samples with strain in ``band``; NaN unless the run reached
    the band's end (to 0.1 % of it)."""
    strain = np.asarray(strain, dtype=float)
    inside = (strain >= band[0]) & (strain <= band[1] * (1.0 + 1e-6))
    if strain[-1] < band[1] * (1.0 - 1e-3) or not inside.any():
        return math.nan
    return float(np.mean(np.asarray(q, dtype=float)[inside]))


def side_stress(sigma3_left, sigma3_right) -> np.ndarray:
    """σ3 of each sample (K,): the mean of the two side walls' stresses."""
    return 0.5 * (np.asarray(sigma3_left, dtype=float) + np.asarray(sigma3_right, dtype=float))


def compression_measures(compression: dict, solid_area: float, prepared_volume: float,
                         prepared_coordination: float) -> Measures:
    """The measures of one run.

    Parameters
    ----------
    compression : dict of ndarray, shape (K,)
        Columns ``strain``, ``sigma1``, ``sigma3_left``, ``sigma3_right``, ``volume`` of the
        compression time series.
    solid_area : float
        Total particle area [m²].
    prepared_volume : float
        Cell area (inner width × height) at the end of the preparation [m²].
    prepared_coordination : float
        Mean number of particle–particle contacts per particle at the end of the preparation.
    """
    strain = np.asarray(compression["strain"], dtype=float)
    sigma1 = np.asarray(compression["sigma1"], dtype=float)
    sigma3 = side_stress(compression["sigma3_left"], compression["sigma3_right"])
    both_walls = np.concatenate([compression["sigma3_left"], compression["sigma3_right"]])
    top_q = peak(strain, deviator(sigma1, sigma3))
    _, stiffness = align_on_linear_regime(strain, sigma1, baseline=float(np.mean(sigma3)))
    return Measures(
        peak_sigma1=float(np.max(sigma1)),
        peak_deviator=top_q.value,
        residual_deviator=residual_deviator(strain, deviator(sigma1, sigma3)),
        peak_friction_angle=float(np.max(friction_angle(sigma1, sigma3))),
        stiffness=stiffness,
        strain_at_peak=top_q.strain,
        peak_within_run=top_q.within_run,
        strain_at_min_volume=minimum(strain, compression["volume"]).strain,
        packing_fraction=solid_area / prepared_volume,
        coordination=float(prepared_coordination),
        sigma3_mean=float(np.mean(both_walls)),
        sigma3_sd=float(np.std(both_walls)),
        sigma3_min=float(np.min(both_walls)),
        sigma3_max=float(np.max(both_walls)),
        fluctuation=fluctuation(strain, sigma1),
    )
