"""Intervals over seeds and the verdicts of the paper's claims.

A claim compares a measure of two variants (:mod:`refdem.metrics`, one value per seed):

- :func:`mean_interval`: the mean over seeds with its Student-t interval;
- :func:`ratio_interval`: a ratio of means with its delta-method t interval, the covariance
  of paired seeds included;
- :func:`verdict`: the paper's value against such an interval (reproduced, not reproduced,
  undecided), and :func:`growth_verdict` for a claim that a ratio exceeds 1; an undecided
  verdict says how many seeds would decide it (:func:`seeds_to_decide`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mpmath
import numpy as np

CONFIDENCE = 0.95
"""Level of the two-sided intervals unless told otherwise."""


@functools.lru_cache(maxsize=None)
def t_quantile(probability: float, degrees_of_freedom: int) -> float:
    """Quantile of Student's t distribution (e.g. 0.975 and n − 1 for a 95 % interval).

    Cached: a root of mpmath's incomplete beta function costs about 10 ms, and every report
    and generated block asks for the same quantiles (:func:`seeds_to_decide` up to
    :data:`MAX_SEEDS_CONSIDERED` of them per verdict)."""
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
    detail: str = ""
    """For "not reproduced" by :func:`verdict`: where the interval lies, e.g. "below ×1.7,
    above ×1" (the effect is there, smaller than the paper's)."""

    def __str__(self) -> str:
        if self.outcome != "undecided":
            return f"{self.outcome} ({self.detail})" if self.detail else self.outcome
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
    - not reproduced: ``paper`` is outside the interval; its detail says on which side of
      ``paper`` the interval lies, and of ``alternative`` too when the interval lies between
      the two, so that an effect smaller than the paper's reads apart from no effect;
    - undecided: both are inside (or there is no interval); the number of seeds is the
      smallest n whose interval, with the observed per-seed spread and centre, would
      exclude one of the two.
    """
    if interval.seeds >= 2 and np.isfinite(interval.low) and not interval.contains(paper):
        sides = [_side(interval, paper)]
        if not interval.contains(alternative) and (interval.high < paper) != (interval.high < alternative):
            sides.append(_side(interval, alternative))
        return Verdict("not reproduced", detail=", ".join(sides))
    if interval.seeds >= 2 and np.isfinite(interval.low) and not interval.contains(alternative):
        return Verdict("reproduced")
    distance = max(abs(interval.estimate - paper), abs(interval.estimate - alternative))
    return Verdict("undecided", seeds_to_decide(interval, distance), interval.seeds)


def _side(interval: Interval, value: float) -> str:
    """"below ×value" or "above ×value" for an interval that does not contain ``value``."""
    return f"{'below' if interval.high < value else 'above'} ×{value:.3g}"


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
