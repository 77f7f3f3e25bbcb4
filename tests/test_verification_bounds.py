"""The derived bounds behind the verification tolerances hold where they can be checked
independently: at other step sizes, against exact arithmetic, against mpmath."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from refdem.geometry import polygon_centroid, polygon_second_moment, signed_area
from refdem.verification import contact_time, core, restitution, rounding, sound_packing
from refdem.verification.oscillator import collide_rk4, contact_time_quadrature, square_elastic
from refdem.verification.suite import report_markdown


def test_perturbation_series_matches_the_quadrature_at_a_larger_depth():
    # ε = δmax/a = 0.02: the third-order term is 5e-8, the fourth 7e-11
    youngs, side, mass = 1e7, 0.01, 0.264
    speed = 0.02 * side / math.sqrt(mass / youngs)
    epsilon = speed * math.sqrt(mass / youngs) / side
    exact = contact_time_quadrature(square_elastic(youngs, side), mass, speed) / (math.pi * math.sqrt(mass / youngs))
    series = sum(c * epsilon**k for k, c in enumerate(contact_time.PERTURBATION_COEFFICIENTS))
    assert abs(exact - series) < 2 * epsilon**4 / 2304 + 1e-12
    second_order = sum(c * epsilon**k for k, c in enumerate(contact_time.PERTURBATION_COEFFICIENTS[:3]))
    assert abs(exact - second_order) > 0.5 * contact_time.PERTURBATION_COEFFICIENTS[3] * epsilon**3


@pytest.mark.parametrize("steps", (500, 2000))
@pytest.mark.parametrize("cutoff", (True, False))
def test_rk4_exit_rate_bound_holds_at_coarser_steps(steps, cutoff):
    zeta = 0.15
    formula = restitution.restitution_formula(zeta) if cutoff else restitution.restitution_without_cutoff(zeta)
    result = collide_rk4(lambda x, rate: x + 2.0 * zeta * rate, 1.0, 1.0, math.pi, steps, attractive_allowed=not cutoff)
    error = abs(-result.exit_rate - formula)
    bound = restitution.rk4_exit_rate_bound(formula, math.pi / steps, cutoff)
    assert error <= bound
    assert error > bound / 100  # the bound describes the error, not a far-away ceiling


@pytest.mark.parametrize("omega_dt", (0.09, 0.15, 0.2, 0.27))
def test_crossing_resolution_bounds_the_interpolation_of_a_sampled_sine(omega_dt):
    worst = 0.0
    for shift in np.linspace(0.0, 1.0, 41)[:-1]:
        steps = int(math.ceil((sound_packing.PERIODS + 0.25) * 2 * math.pi / omega_dt)) + 2
        samples = np.sin(omega_dt * (np.arange(steps) - shift))
        crossings = [k - samples[k] / (samples[k + 1] - samples[k]) for k in range(1, steps - 1)
                     if samples[k] * samples[k + 1] < 0][:2 * sound_packing.PERIODS]
        half_period = np.polyfit(np.arange(len(crossings)), crossings, 1)[0]
        worst = max(worst, abs(half_period / (math.pi / omega_dt) - 1))
    bound = sound_packing.crossing_resolution(omega_dt, 2 * sound_packing.PERIODS)
    assert worst <= bound
    leading = 0.188 * omega_dt**3 / (36 * math.sqrt(3) * math.pi)
    assert bound == pytest.approx(leading, rel=0.02)


def _random_convex_polygon(rng, count, scale, offset):
    angles = np.sort(rng.uniform(0, 2 * math.pi, count))
    radii = scale * rng.uniform(0.8, 1.0, 2)
    return np.column_stack((offset[0] + radii[0] * np.cos(angles), offset[1] + radii[1] * np.sin(angles)))


def _exact_area_centroid_moment(polygon):
    points = [(Fraction(x), Fraction(y)) for x, y in polygon]
    n = len(points)
    cross = [points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1] for i in range(n)]
    area = sum(cross) / 2
    cx = sum((points[i][0] + points[(i + 1) % n][0]) * cross[i] for i in range(n)) / (6 * area)
    cy = sum((points[i][1] + points[(i + 1) % n][1]) * cross[i] for i in range(n)) / (6 * area)
    moved = [(x - cx, y - cy) for x, y in points]
    moment = sum((moved[i][0] * moved[(i + 1) % n][1] - moved[(i + 1) % n][0] * moved[i][1])
                 * (moved[i][0] ** 2 + moved[i][0] * moved[(i + 1) % n][0] + moved[(i + 1) % n][0] ** 2
                    + moved[i][1] ** 2 + moved[i][1] * moved[(i + 1) % n][1] + moved[(i + 1) % n][1] ** 2)
                 for i in range(n)) / 12
    return area, (cx, cy), moment


@pytest.mark.parametrize("seed", range(20))
def test_rounding_bounds_hold_against_exact_arithmetic(seed):
    rng = np.random.default_rng(seed)
    polygon = _random_convex_polygon(rng, int(rng.integers(3, 13)), 0.01, rng.uniform(-0.02, 0.02, 2))
    area, centroid, moment = _exact_area_centroid_moment(polygon)
    assert abs(Fraction(signed_area(polygon)) - area) <= rounding.area_relative_bound(polygon) * abs(area)
    computed = polygon_centroid(polygon)
    bound = rounding.centroid_absolute_bound(polygon)
    assert abs(Fraction(computed[0]) - centroid[0]) <= bound and abs(Fraction(computed[1]) - centroid[1]) <= bound
    relative = abs(Fraction(polygon_second_moment(polygon)) - moment) / moment
    # the computed J is about the computed centroid: its error enters at second order only
    assert relative <= rounding.second_moment_relative_bound(polygon) + 1e-20


def test_report_lists_preconditions_without_a_ratio():
    guard = core.make_result("demo.guard", 0.05, 1e-3, 0.0, "precondition: it happened", "at_least",
                             precondition=True)
    exact = core.make_result("demo.exact", 0.0, 0.0, 1e-14, "rounding bound", "abs")
    payload = {"mode": "quick", "engine": "vectorized", "timings": {}, "total_seconds": 0.0, "python": "3",
               "results": [guard.as_dict(), exact.as_dict()]}
    assert guard.as_dict()["ratio"] is None
    text = report_markdown(payload)
    assert "| *precondition* |" in text
    assert "| ∞ (error 0) |" in text
