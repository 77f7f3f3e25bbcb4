"""Strength measures of a biaxial compression and their uncertainty over seeds.

Per run (arrays of shape (K,) over the K samples of the compression, paper §3–4):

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

Over seeds: Student-t intervals for means, delta-method t intervals for ratios of means, and
the verdict of a ratio against the paper's value (:func:`verdict`). Sign convention:
stresses are compressive positive [N/m]; strains are compressive positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath
import numpy as np

LINEAR_REGIME = (0.2, 0.6)
"""Band of the peak excess stress (σ1 − σ3) in which the linear regime is fitted."""

RESIDUAL_BAND = (0.07, 0.10)
"""Strain band of the residual strength: the mean deviator over the last 3 % of a 10 % run
(soil mechanics' critical state)."""

FLUCTUATION_WINDOW_STRAIN = 0.005
"""Width (in strain) of the centred running mean about which the fluctuations are measured."""

CONFIDENCE = 0.95


# ---------------------------------------------------------------------------- one curve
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


# ---------------------------------------------------------------------------- over seeds
def t_quantile(probability: float, degrees_of_freedom: int) -> float:
    """Quantile of Student's t distribution (e.g. 0.975 and n − 1 for a 95 % interval)."""
    if degrees_of_freedom < 1:
        raise ValueError(f"degrees_of_freedom must be at least 1, got {degrees_of_freedom}")
    nu = mpmath.mpf(degrees_of_freedom)

    def cdf(t):
        tail = 0.5 * mpmath.betainc(nu / 2, mpmath.mpf(1) / 2, 0, nu / (nu + t * t), regularized=True)
        return 1 - tail if t >= 0 else tail

    return float(mpmath.findroot(lambda t: cdf(t) - probability, mpmath.sqrt(2) * mpmath.erfinv(2 * probability - 1)))


@dataclass(frozen=True)
class Interval:
    """An estimate with its two-sided confidence interval (NaN bounds with fewer than 2 seeds)."""

    estimate: float
    low: float
    high: float
    seeds: int
    per_seed_sd: float
    """Standard deviation of one seed's estimate (``sd × √n`` of the estimator)."""

    def contains(self, value: float) -> bool:
        return bool(self.low <= value <= self.high)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.high - self.low)


def mean_interval(values, confidence: float = CONFIDENCE) -> Interval:
    """Mean of ``values`` (n,) over seeds with its Student-t interval (NaN values are dropped)."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    count = len(values)
    if count == 0:
        return Interval(math.nan, math.nan, math.nan, 0, math.nan)
    mean = float(np.mean(values))
    if count < 2:
        return Interval(mean, math.nan, math.nan, count, math.nan)
    sd = float(np.std(values, ddof=1))
    half = t_quantile(0.5 + 0.5 * confidence, count - 1) * sd / math.sqrt(count)
    return Interval(mean, mean - half, mean + half, count, sd)


def ratio_interval(numerator, denominator, paired: bool = True, confidence: float = CONFIDENCE) -> Interval:
    """Ratio of means ``mean(numerator) / mean(denominator)`` with a delta-method t interval.

    Parameters
    ----------
    numerator, denominator : array_like, shape (n,) and (m,)
        Per-seed values; with ``paired`` (the same seeds, so the same particle areas, in
        both) n == m and their covariance enters, NaN pairs are dropped.

    Notes
    -----
    Var(R)/R² ≈ s_x²/(n x̄²) + s_y²/(m ȳ²) − 2 s_xy/(n x̄ ȳ) (covariance term only when
    paired); the interval is R ± t(n − 1) √Var(R), n the smaller number of seeds.
    """
    x = np.asarray(numerator, dtype=float)
    y = np.asarray(denominator, dtype=float)
    if paired:
        if x.shape != y.shape:
            raise ValueError(f"paired ratio needs as many numerator as denominator seeds, got {x.shape} and {y.shape}")
        keep = np.isfinite(x) & np.isfinite(y)
        x, y = x[keep], y[keep]
    else:
        x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    count = min(len(x), len(y))
    if count == 0:
        return Interval(math.nan, math.nan, math.nan, 0, math.nan)
    mean_x, mean_y = float(np.mean(x)), float(np.mean(y))
    ratio = mean_x / mean_y
    if count < 2:
        return Interval(ratio, math.nan, math.nan, count, math.nan)
    relative_variance = np.var(x, ddof=1) / (len(x) * mean_x ** 2) + np.var(y, ddof=1) / (len(y) * mean_y ** 2)
    if paired:
        relative_variance -= 2 * np.cov(x, y, ddof=1)[0, 1] / (count * mean_x * mean_y)
    sd = abs(ratio) * math.sqrt(max(float(relative_variance), 0.0))
    half = t_quantile(0.5 + 0.5 * confidence, count - 1) * sd
    return Interval(ratio, ratio - half, ratio + half, count, sd * math.sqrt(count))


@dataclass(frozen=True)
class Verdict:
    """``"reproduced"``, ``"not reproduced"`` or ``"undecided"``; for the last the number of
    seeds that would decide it at the observed spread (None when no number would, or when
    there is no spread yet: fewer than 2 seeds) and the seeds it had."""

    outcome: str
    seeds_to_decide: int | None = None
    seeds: int = 0

    def __str__(self) -> str:
        if self.outcome != "undecided":
            return self.outcome
        if self.seeds < 2:
            return "undecided (needs at least 2 seeds)"
        if self.seeds_to_decide is None:
            return "undecided (no number of seeds decides it at the observed ratio and spread)"
        return f"undecided (about {self.seeds_to_decide} seeds would decide)"


MAX_SEEDS_CONSIDERED = 1000


def verdict(interval: Interval, paper: float, alternative: float) -> Verdict:
    """The paper's value against a measured interval.

    - reproduced: ``paper`` is inside the interval and ``alternative`` (the value of the
      competing hypothesis, e.g. 1 for "no effect") is outside;
    - not reproduced: ``paper`` is outside the interval;
    - undecided: both are inside (or there is no interval); the number of seeds is the
      smallest n whose interval, with the observed per-seed spread and centre, would
      exclude one of the two.
    """
    if interval.seeds >= 2 and np.isfinite(interval.low) and not interval.contains(paper):
        return Verdict("not reproduced")
    if interval.seeds >= 2 and np.isfinite(interval.low) and not interval.contains(alternative):
        return Verdict("reproduced")
    distance = max(abs(interval.estimate - paper), abs(interval.estimate - alternative))
    return Verdict("undecided", seeds_to_decide(interval, distance), interval.seeds)


def growth_verdict(interval: Interval) -> Verdict:
    """A claim that a ratio exceeds 1 (e.g. "fluctuations grow with elongation"): reproduced
    when the whole interval lies above 1, not reproduced when it lies below, undecided when
    it contains 1."""
    if interval.seeds >= 2 and np.isfinite(interval.low):
        if interval.low > 1.0:
            return Verdict("reproduced")
        if interval.high < 1.0:
            return Verdict("not reproduced")
    return Verdict("undecided", seeds_to_decide(interval, abs(interval.estimate - 1.0)), interval.seeds)


def seeds_to_decide(interval: Interval, distance: float, confidence: float = CONFIDENCE) -> int | None:
    """Smallest n with t(n − 1) · per_seed_sd / √n < ``distance``; None without a spread
    (fewer than 2 seeds) or beyond :data:`MAX_SEEDS_CONSIDERED`."""
    if not np.isfinite(interval.per_seed_sd) or not distance > 0:
        return None
    for count in range(2, MAX_SEEDS_CONSIDERED + 1):
        if t_quantile(0.5 + 0.5 * confidence, count - 1) * interval.per_seed_sd / math.sqrt(count) < distance:
            return max(count, interval.seeds + 1)
    return None
