"""Tests of the Gear predictor–corrector (refdem/integrate.py, docs/model.md#time-integration)."""

from math import factorial

import numpy as np
import pytest
import sympy

from refdem.integrate import (
    GEAR_CORRECTOR_TABLE,
    GEAR_VALUES,
    GearIntegrator,
    derive_gear_corrector_coefficients,
    gear_corrector_coefficients,
    pascal_matrix,
    rescaled_nordsieck,
)

OMEGA = 1.0
DAMPING_RATIO = 0.1
DAMPING = 2.0 * DAMPING_RATIO * OMEGA
END_TIME = 10.0
STEP_SIZES = (0.1, 0.05, 0.025, 0.0125)

# Table entries that the first-principles criteria reproduce; the others are conventions
# (see the docstring of derive_gear_corrector_coefficients) and are tested separately.
DERIVED_EXACTLY = [(4, False), (5, False), (6, False), (6, True)]
CONVENTION_C0 = {(3, False): sympy.Rational(1, 6), (3, True): sympy.Rational(1, 3),
                 (4, True): sympy.Rational(1, 4), (5, True): sympy.Rational(19, 90)}


def exact_damped(time):
    """Exact x, v of x'' = −ω²x − 2ζω x', x(0) = 1, v(0) = 0."""
    damped_frequency = OMEGA * np.sqrt(1.0 - DAMPING_RATIO**2)
    decay = np.exp(-DAMPING_RATIO * OMEGA * time)
    position = decay * (np.cos(damped_frequency * time)
                        + DAMPING_RATIO * OMEGA / damped_frequency * np.sin(damped_frequency * time))
    velocity = -decay * OMEGA**2 / damped_frequency * np.sin(damped_frequency * time)
    return position, velocity


def exact_nordsieck(values, dt):
    """(values, 1, 1) scaled Nordsieck vector from the exact derivatives at t = 0."""
    derivatives = [1.0, 0.0]
    for order in range(values - 2):
        derivatives.append(-OMEGA**2 * derivatives[order] - DAMPING * derivatives[order + 1])
    return np.array([[[dt**order / factorial(order) * derivatives[order]]] for order in range(values)])


def damped_oscillator_error(values, dt, coefficients):
    """max(|x − x_exact|, |v − v_exact|) at t = END_TIME."""
    integrator = GearIntegrator(values, dt, coefficients)
    nordsieck = exact_nordsieck(values, dt)
    steps = int(round(END_TIME / dt))
    for _ in range(steps):
        predicted = integrator.predict(nordsieck)
        acceleration = (-OMEGA**2 * integrator.position(predicted)
                        - DAMPING * integrator.velocity(predicted))
        nordsieck = integrator.correct(predicted, acceleration)
    position, velocity = exact_damped(steps * dt)
    return max(abs(nordsieck[0, 0, 0] - position), abs(integrator.velocity(nordsieck)[0, 0] - velocity))


def predicted_error_bound(values, dt, coefficients):
    """Leading global error at END_TIME from the principal root of the step matrix.

    One step on the linear test problem is r ← S r with S = (I + c (a/2 e₀ᵀ + b/2 e₁ᵀ − e₂ᵀ)) P,
    a = −ω² dt², b = −2ζω dt (built here from the matrix, not from predict/correct). The
    principal eigenvalue ζ₁ approximates e^{μ dt}, μ = −ζω + iω√(1−ζ²); after N steps the
    solution mode is off by the factor (ζ₁ e^{−μ dt})^N − 1, and |x|, |v| ≤ |2A| e^{−ζωt}.
    """
    unit = np.eye(values)
    step = (unit + np.outer(coefficients, -0.5 * OMEGA**2 * dt**2 * unit[0]
                            - 0.5 * DAMPING * dt * unit[1] - unit[2])) @ pascal_matrix(values)
    exponent = complex(-DAMPING_RATIO * OMEGA, OMEGA * np.sqrt(1.0 - DAMPING_RATIO**2)) * dt
    eigenvalues = np.linalg.eigvals(step)
    principal = eigenvalues[np.argmin(abs(eigenvalues - np.exp(exponent)))]
    steps = int(round(END_TIME / dt))
    mode_error = abs((principal * np.exp(-exponent)) ** steps - 1.0)
    amplitude = np.sqrt(1.0 + DAMPING_RATIO**2 / (1.0 - DAMPING_RATIO**2))
    return amplitude * np.exp(-DAMPING_RATIO * OMEGA * END_TIME) * mode_error


def fitted_order(errors):
    """Least-squares slope of log(error) against log(dt) over STEP_SIZES."""
    return np.polyfit(np.log(STEP_SIZES), np.log(errors), 1)[0]


@pytest.mark.parametrize("values, velocity_dependent", DERIVED_EXACTLY)
def test_derived_coefficients_equal_stored_table(values, velocity_dependent):
    derived = derive_gear_corrector_coefficients(values, velocity_dependent)
    stored = GEAR_CORRECTOR_TABLE[(values, velocity_dependent)]
    assert derived == tuple(sympy.Rational(entry.numerator, entry.denominator) for entry in stored)


@pytest.mark.parametrize("values, velocity_dependent", sorted(CONVENTION_C0))
def test_derived_coefficients_beyond_c0_equal_stored_table(values, velocity_dependent):
    derived = derive_gear_corrector_coefficients(values, velocity_dependent)
    stored = GEAR_CORRECTOR_TABLE[(values, velocity_dependent)]
    assert derived[1:] == tuple(sympy.Rational(entry.numerator, entry.denominator) for entry in stored[1:])
    assert derived[0] == CONVENTION_C0[(values, velocity_dependent)]


def test_first_order_gear_vector_maps_onto_velocity_coefficients():
    first_order_five_values = (sympy.Rational(251, 720), sympy.Integer(1), sympy.Rational(11, 12),
                               sympy.Rational(1, 3), sympy.Rational(1, 24))
    derived = derive_gear_corrector_coefficients(6, True)
    assert derived[1:] == tuple(2 * entry / (index + 1) for index, entry in enumerate(first_order_five_values))


@pytest.mark.parametrize("values", GEAR_VALUES)
def test_stored_table_has_zero_spurious_roots(values):
    pascal = sympy.Matrix(values, values, lambda row, column: sympy.binomial(column, row))
    coefficients = sympy.Matrix([sympy.Rational(entry.numerator, entry.denominator)
                                 for entry in GEAR_CORRECTOR_TABLE[(values, True)]])
    unit_2 = sympy.Matrix([[1 if index == 2 else 0 for index in range(values)]])
    lam = sympy.Symbol("lambda")
    characteristic = ((sympy.eye(values) - coefficients * unit_2) * pascal).charpoly(lam).as_expr()
    assert sympy.expand(characteristic - (lam - 1) ** 2 * lam ** (values - 2)) == 0


@pytest.mark.parametrize("values", GEAR_VALUES)
def test_damped_oscillator_order_and_error_constant(values):
    coefficients = gear_corrector_coefficients(values, velocity_dependent_forces=True)
    errors = [damped_oscillator_error(values, dt, coefficients) for dt in STEP_SIZES]
    # ±0.25; measured slopes over these step sizes are within 0.1 of values − 1.
    assert abs(fitted_order(errors) - (values - 1)) <= 0.25
    # 10 %: room for the next-order term and the start-up transient; the measured error
    # constant changes by ≤ 2.5 % between the two finest steps.
    assert errors[-1] <= 1.1 * predicted_error_bound(values, STEP_SIZES[-1], coefficients)


def test_perturbed_coefficient_is_rejected():
    stored = gear_corrector_coefficients(5, velocity_dependent_forces=True)
    perturbed = stored.copy()
    perturbed[1] += 1e-3
    bound = 1.1 * predicted_error_bound(5, STEP_SIZES[-1], stored)
    errors = [damped_oscillator_error(5, dt, perturbed) for dt in STEP_SIZES]
    assert errors[-1] > bound


def test_perturbed_c0_changes_error_constant_only_slightly():
    """c_0 does not enter the order condition with velocity-dependent forces (documents why
    the perturbation test above perturbs c_1): a 1e-3 change in c_0 moves the error by < 1 %."""
    stored = gear_corrector_coefficients(5, velocity_dependent_forces=True)
    perturbed = stored.copy()
    perturbed[0] += 1e-3
    dt = STEP_SIZES[-1]
    reference_error = damped_oscillator_error(5, dt, stored)
    perturbed_error = damped_oscillator_error(5, dt, perturbed)
    # 1 %: the leading error coefficient changes by 360·1e-3·|κ − 1| / |251 κ| ≈ 0.7 %.
    assert perturbed_error != reference_error
    assert abs(perturbed_error / reference_error - 1.0) < 0.01


def test_three_values_equals_velocity_verlet():
    dt = 0.05
    integrator = GearIntegrator.create(3, dt)
    position = np.array([[1.0, -0.3, 0.2], [0.5, 0.1, -2.0]])
    velocity = np.array([[0.0, 0.7, -0.1], [1.5, 0.0, 0.3]])
    stiffness = np.array([[1.0, 2.0, 0.5], [3.0, 0.25, 1.5]])
    nordsieck = integrator.initial_nordsieck(position, velocity, -stiffness * position)
    verlet_position, verlet_velocity = position.copy(), velocity.copy()
    for _ in range(1000):
        predicted = integrator.predict(nordsieck)
        nordsieck = integrator.correct(predicted, -stiffness * integrator.position(predicted))
        old_acceleration = -stiffness * verlet_position
        verlet_position = verlet_position + dt * verlet_velocity + 0.5 * dt**2 * old_acceleration
        verlet_velocity = verlet_velocity + 0.5 * dt * (old_acceleration - stiffness * verlet_position)
    # 1e-12: same algebra in a different operation order; rounding (2.2e-16 per operation)
    # accumulates over 1000 steps of a neutrally stable map (measured difference ~1e-14).
    np.testing.assert_allclose(integrator.position(nordsieck), verlet_position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(integrator.velocity(nordsieck), verlet_velocity, rtol=0, atol=1e-12)


@pytest.mark.parametrize("values", GEAR_VALUES)
def test_predict_is_exact_taylor_step_for_polynomials(values):
    dt = 0.3
    integrator = GearIntegrator.create(values, dt)
    polynomial = np.polynomial.Polynomial(np.arange(1.0, values + 1.0))
    nordsieck = np.array([[[polynomial.deriv(order)(0.7) * dt**order / factorial(order)]]
                          if order else [[polynomial(0.7)]] for order in range(values)])
    predicted = integrator.predict(nordsieck)
    expected = [polynomial.deriv(order)(0.7 + dt) * dt**order / factorial(order) if order
                else polynomial(0.7 + dt) for order in range(values)]
    # 1e-12 relative: a few binomial-weighted sums of O(10) numbers in float64.
    np.testing.assert_allclose(predicted[:, 0, 0], expected, rtol=1e-12)


def test_initial_nordsieck_layout_and_inputs_unchanged():
    integrator = GearIntegrator.create(5, 0.1)
    position = np.array([[1.0, 2.0, 3.0]])
    velocity = np.array([[4.0, 5.0, 6.0]])
    acceleration = np.array([[7.0, 8.0, 9.0]])
    nordsieck = integrator.initial_nordsieck(position, velocity, acceleration)
    assert nordsieck.shape == (5, 1, 3)
    np.testing.assert_array_equal(nordsieck[0], position)
    np.testing.assert_allclose(nordsieck[1], 0.1 * velocity, rtol=1e-15)  # one rounding
    np.testing.assert_allclose(nordsieck[2], 0.005 * acceleration, rtol=1e-15)  # one rounding
    np.testing.assert_array_equal(nordsieck[3:], 0.0)
    predicted = integrator.predict(nordsieck)
    before = predicted.copy()
    integrator.correct(predicted, acceleration)
    np.testing.assert_array_equal(predicted, before)


@pytest.mark.parametrize("values", [2, 7, 0, 3.0, True, "3"])
def test_bad_values_raise(values):
    with pytest.raises(ValueError, match="gear values"):
        GearIntegrator.create(values, 0.1)
    with pytest.raises(ValueError, match="gear values"):
        gear_corrector_coefficients(values)


@pytest.mark.parametrize("dt", [0.0, -1e-3, np.inf, np.nan, "0.1", None])
def test_bad_dt_raises(dt):
    with pytest.raises(ValueError, match="dt"):
        GearIntegrator.create(3, dt)


def test_bad_shapes_raise():
    integrator = GearIntegrator.create(4, 0.1)
    with pytest.raises(ValueError, match="velocity"):
        integrator.initial_nordsieck(np.zeros((2, 3)), np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="nordsieck"):
        integrator.predict(np.zeros((3, 2, 3)))
    with pytest.raises(ValueError, match="acceleration"):
        integrator.correct(np.zeros((4, 2, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="coefficients"):
        GearIntegrator(4, 0.1, np.zeros(3))


def test_rescaled_nordsieck_is_exact_for_a_polynomial_motion():
    # r(t) = Σ c_k t^k: row k of the scaled Nordsieck array at step dt is c_k dt^k
    coefficients = np.array([0.3, -1.2, 2.5, 0.7, -4.0])

    def scaled(dt, values):
        return np.array([coefficients[k] * dt**k for k in range(values)])[:, None, None] * np.ones((1, 2, 3))
    np.testing.assert_allclose(rescaled_nordsieck(scaled(1e-4, 5), 0.25, 5), scaled(2.5e-5, 5), rtol=1e-14)
    np.testing.assert_allclose(rescaled_nordsieck(scaled(1e-4, 5), 2.0, 3), scaled(2e-4, 3), rtol=1e-14)
    longer = rescaled_nordsieck(scaled(1e-4, 3), 0.5, 6)
    np.testing.assert_allclose(longer[:3], scaled(5e-5, 3), rtol=1e-14)
    assert not longer[3:].any()  # the derivatives the 3-value array lacks start at zero


@pytest.mark.parametrize("ratio, values", [(0.0, 3), (-1.0, 3), (float("nan"), 3), (1.0, 7)])
def test_rescaled_nordsieck_refuses_bad_input(ratio, values):
    with pytest.raises(ValueError):
        rescaled_nordsieck(np.zeros((3, 1, 3)), ratio, values)
