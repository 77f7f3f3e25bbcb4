"""Intervals over seeds and verdicts, against tables and cases with known answers."""

import math

import numpy as np
import pytest

from refdem import verdicts


def test_t_quantiles_match_the_tables():
    assert verdicts.t_quantile(0.975, 1) == pytest.approx(12.7062, abs=1e-4)
    assert verdicts.t_quantile(0.975, 2) == pytest.approx(4.3027, abs=1e-4)
    assert verdicts.t_quantile(0.975, 10) == pytest.approx(2.2281, abs=1e-4)


def test_mean_interval_of_three_seeds():
    interval = verdicts.mean_interval([1.0, 2.0, 3.0])
    half = verdicts.t_quantile(0.975, 2) / math.sqrt(3)  # sd = 1
    assert (interval.estimate, interval.low, interval.high) == pytest.approx((2.0, 2.0 - half, 2.0 + half))
    single = verdicts.mean_interval([5.0, float("nan")])
    assert single.estimate == 5.0 and single.seeds == 1 and math.isnan(single.low)


def test_ratio_of_means_of_proportional_seeds_has_no_spread():
    denominator = np.array([1.0, 1.3, 0.8])
    interval = verdicts.ratio_interval(2.0 * denominator, denominator)
    assert interval.estimate == pytest.approx(2.0) and interval.half_width == pytest.approx(0.0, abs=1e-12)


def test_ratio_interval_follows_the_delta_method_unpaired():
    x, y = np.array([2.0, 3.0, 4.0]), np.array([1.0, 1.0, 1.0])
    interval = verdicts.ratio_interval(x, y, paired=False)
    # Var(R) = R^2 var(x) / (n mean(x)^2) = 9 * 1 / (3 * 9) = 1/3
    assert interval.estimate == 3.0
    assert interval.half_width == pytest.approx(verdicts.t_quantile(0.975, 2) * math.sqrt(1 / 3), rel=1e-12)


def test_verdicts():
    def interval(low, high, sd=0.1, seeds=3):
        return verdicts.Interval(0.5 * (low + high), low, high, seeds, sd)

    assert verdicts.verdict(interval(1.5, 1.9), paper=1.7, alternative=1.0).outcome == "reproduced"
    smaller = verdicts.verdict(interval(1.1, 1.4), paper=1.7, alternative=1.0)
    assert smaller.outcome == "not reproduced"
    assert str(smaller) == "not reproduced (below ×1.7, above ×1)"
    assert str(verdicts.verdict(interval(0.8, 1.4), paper=1.7, alternative=1.0)) == "not reproduced (below ×1.7)"
    assert str(verdicts.verdict(interval(2.7, 4.5), paper=1.7, alternative=1.0)) == "not reproduced (above ×1.7)"
    undecided = verdicts.verdict(interval(0.9, 2.0, sd=0.4), paper=1.7, alternative=1.0)
    assert undecided.outcome == "undecided"
    # the centre 1.45 is 0.45 from 1.0: the interval must shrink below that half-width
    count = undecided.seeds_to_decide
    assert verdicts.t_quantile(0.975, count - 1) * 0.4 / math.sqrt(count) < 0.45
    assert verdicts.t_quantile(0.975, count - 2) * 0.4 / math.sqrt(count - 1) >= 0.45
    assert verdicts.growth_verdict(interval(1.1, 1.3)).outcome == "reproduced"
    assert verdicts.growth_verdict(interval(0.7, 0.9)).outcome == "not reproduced"
    assert verdicts.growth_verdict(interval(0.9, 1.3)).outcome == "undecided"
    assert verdicts.verdict(verdicts.mean_interval([1.7]), 1.7, 1.0).outcome == "undecided"
