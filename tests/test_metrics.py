"""Strength measures of one compression, on synthetic curves with known answers."""

import math

import numpy as np
import pytest

from refdem import metrics


def test_deviator_and_friction_angle_of_a_known_stress_state():
    # sigma1 = 3 sigma3: q = 2 sigma3 and sin(phi) = 2/4, phi = 30 degrees
    assert metrics.deviator(3e4, 1e4) == 2e4
    assert metrics.friction_angle(3e4, 1e4) == pytest.approx(30.0, rel=1e-14)
    assert metrics.friction_angle(1e4, 1e4) == 0.0


def test_a_peak_at_the_last_sample_is_no_peak_within_the_run():
    strain = np.linspace(0.0, 0.1, 11)
    rising = metrics.peak(strain, 1e4 + 1e5 * strain)
    assert not rising.within_run and math.isnan(rising.strain) and rising.value == pytest.approx(2e4)
    humped = metrics.peak(strain, -(strain - 0.03) ** 2)
    assert humped.within_run and humped.strain == pytest.approx(0.03) and humped.index == 3
    assert metrics.minimum(strain, (strain - 0.07) ** 2).strain == pytest.approx(0.07)


def test_running_mean_keeps_a_straight_line_and_removes_a_full_period():
    line = 3.0 + 2.0 * np.arange(20)
    np.testing.assert_allclose(metrics.running_mean(line, 5), line, rtol=1e-14)
    period = 7
    wave = np.sin(2 * np.pi * np.arange(70) / period)
    np.testing.assert_allclose(metrics.running_mean(wave, period)[3:-3], 0.0, atol=1e-14)


def synthetic_compression(amplitude=0.0, points=401):
    """A dense-packing curve: linear rise 1e6 N/m from sigma3 = 1e4 to a peak at 2 %, softening
    to 5 %, residual plateau; volume least at 1.5 %; side walls alternating 1e4 ± 50 N/m.

    The wave of ``amplitude`` after the peak has a period of 9 samples (the running-mean
    window of 0.8 % strain at 1e-4 per sample is 9 samples).
    """
    strain = np.linspace(0.0, 0.04, points)
    sigma1 = 1e4 + 1e6 * np.minimum(strain, 0.02) - 2e5 * np.clip(strain - 0.02, 0, 0.01)
    after = strain > 0.02 + 1e-12
    sigma1[after] += amplitude * np.sin(2 * np.pi * np.arange(after.sum()) / 9)
    alternating = -50.0 * (-1.0) ** np.arange(points)  # low at the even samples, among them the peak
    return {"strain": strain, "sigma1": sigma1, "sigma3_left": 1e4 + alternating, "sigma3_right": 1e4 + alternating,
            "volume": 1.0 + (strain - 0.015) ** 2}


def test_measures_of_a_synthetic_compression():
    measures = metrics.compression_measures(synthetic_compression(), solid_area=0.8, prepared_volume=1.0,
                                            prepared_coordination=3.5)
    assert measures.peak_sigma1 == pytest.approx(3e4, rel=1e-12)
    # sigma3 alternates: the deviator peaks where sigma3 is low (-50) at the peak sample 200
    assert measures.peak_deviator == pytest.approx(2e4 + 50.0, rel=1e-12)
    assert measures.strain_at_peak == pytest.approx(0.02) and measures.peak_within_run
    assert measures.peak_friction_angle == pytest.approx(math.degrees(math.asin(20050 / 39950)), rel=1e-12)
    assert measures.stiffness == pytest.approx(1e6, rel=1e-9)  # exact line through the 20-60 % band
    assert measures.strain_at_min_volume == pytest.approx(0.015)
    assert measures.packing_fraction == 0.8 and measures.coordination == 3.5
    assert measures.sigma3_mean == pytest.approx(1e4, abs=0.5)  # 401 samples: one -50 more than +50
    assert measures.sigma3_sd == pytest.approx(50.0, rel=1e-5)
    assert (measures.sigma3_min, measures.sigma3_max) == (1e4 - 50.0, 1e4 + 50.0)


def test_fluctuations_are_the_wave_about_the_running_mean_after_the_peak():
    quiet = synthetic_compression()
    noisy = synthetic_compression(amplitude=300.0)
    # piecewise linear after the peak: only the kinks at 2 % and 3 % depart from their running mean
    assert metrics.fluctuation(quiet["strain"], quiet["sigma1"], 0.0008) < 15.0  # 11.6 N/m from the kinks
    # a sine of amplitude a over whole periods has sd a / sqrt(2); the kink at 3 % adds a little
    assert metrics.fluctuation(noisy["strain"], noisy["sigma1"], 0.0008) == pytest.approx(300 / math.sqrt(2), rel=0.01)
    rising = np.linspace(1.0, 2.0, 50)
    assert math.isnan(metrics.fluctuation(np.linspace(0, 0.1, 50), rising))
