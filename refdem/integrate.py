"""Gear predictor–corrector for second-order equations of motion (docs/model.md#time-integration).

The state of every free body coordinate (x, y, φ) is held as a *scaled Nordsieck vector*

    r_k = dt^k / k! · d^k r / dt^k,        k = 0, …, values − 1,

stored as one array of shape (values, n, d) (n bodies, d coordinates per body). One step is

1. predict: r ← P r with the upper-triangular Pascal matrix P[i, j] = C(j, i) (a Taylor
   step, exact for polynomials of degree ≤ values − 1);
2. evaluate: a = accelerations(position(r), velocity(r)) at the *predicted* state;
3. correct: Δ = dt²/2 · (a − a_pred) with a_pred = 2 r_2 / dt², then r_k ← r_k + c_k Δ.

The corrector vectors c (``GEAR_CORRECTOR_TABLE``) are stored as exact fractions and are
re-derived from first principles by :func:`derive_gear_corrector_coefficients`:

* c_2 = 1 (normalisation: the corrected r_2 is dt²/2 times the evaluated acceleration);
* c_3, …, c_{values−1} make every spurious eigenvalue of the corrector–predictor matrix
  (I − c e₂ᵀ) P zero, i.e. its characteristic polynomial is (λ − 1)² λ^(values−2). That
  matrix depends on neither c_0 nor c_1; on (r_1, …, r_{values−1}) it is the first-order
  Nordsieck matrix of the velocity, so these are Gear's first-order coefficients l of the
  velocity mapped through c_{k+1} = 2 l_k / (k + 1);
* c_1 is fixed by the order condition of the velocity (it is 2 l_0, Adams–Moulton);
* c_0 only acts on the position. For position-only forces it is the value that maximises
  the order of the equivalent Störmer–Cowell-type method (1/6, 19/120, 3/20 for 4, 5, 6
  values). With velocity-dependent forces the global order is values − 1 whatever c_0 is;
  3/16 (6 values) is the value that makes the position the highest-order integral of the
  velocity (the first-order-system view x' = v).
* Not derived, stored as conventions: c_0 = 0 for 3 values (velocity Verlet; the order
  criteria would give 1/6 or 1/3) and c_0 = 1/6, 19/120 for 4, 5 values with
  velocity-dependent forces (Gear's single tabulated value; the x' = v criterion would give
  1/4 and 19/90). See :func:`derive_gear_corrector_coefficients`.

The coefficients of 3, 4 and 5 values are the same for both kinds of force. With 3 values
(c = 0, 1, 1) the step is velocity Verlet with the force evaluated at the predicted velocity.
Expected global order with velocity-dependent forces: values − 1.
"""

from dataclasses import dataclass
from fractions import Fraction
from math import comb, isfinite

import numpy as np

GEAR_VALUES = (3, 4, 5, 6)

GEAR_CORRECTOR_TABLE = {
    (3, True): (Fraction(0), Fraction(1), Fraction(1)),
    (4, True): (Fraction(1, 6), Fraction(5, 6), Fraction(1), Fraction(1, 3)),
    (5, True): (Fraction(19, 120), Fraction(3, 4), Fraction(1), Fraction(1, 2), Fraction(1, 12)),
    (6, True): (
        Fraction(3, 16),
        Fraction(251, 360),
        Fraction(1),
        Fraction(11, 18),
        Fraction(1, 6),
        Fraction(1, 60),
    ),
    (3, False): (Fraction(0), Fraction(1), Fraction(1)),
    (4, False): (Fraction(1, 6), Fraction(5, 6), Fraction(1), Fraction(1, 3)),
    (5, False): (Fraction(19, 120), Fraction(3, 4), Fraction(1), Fraction(1, 2), Fraction(1, 12)),
    (6, False): (
        Fraction(3, 20),
        Fraction(251, 360),
        Fraction(1),
        Fraction(11, 18),
        Fraction(1, 6),
        Fraction(1, 60),
    ),
}
"""Exact Gear corrector vectors (docs/model.md#time-integration), keyed by (values, velocity_dependent_forces)."""


def _check_values(values):
    """Raise ValueError unless ``values`` is one of GEAR_VALUES."""
    if isinstance(values, bool) or not isinstance(values, (int, np.integer)) or values not in GEAR_VALUES:
        raise ValueError(f"gear values must be one of {GEAR_VALUES}, got {values!r}")


def _check_dt(dt):
    """Raise ValueError unless ``dt`` is a finite positive number."""
    try:
        is_valid = isfinite(dt) and dt > 0
    except TypeError:
        is_valid = False
    if not is_valid:
        raise ValueError(f"time step dt must be finite and > 0, got {dt!r}")


def rescaled_nordsieck(nordsieck, dt_ratio, values):
    """The scaled Nordsieck array of the same motion for another time step and Gear order.

    Row k holds dt^k/k! · d^k r/dt^k, so for a time step ``dt_ratio`` times as long it is
    multiplied by ``dt_ratio``^k. A longer array keeps its first ``values`` rows; the rows a
    shorter one lacks (the higher derivatives) start at zero, as at the start of a run
    (:meth:`GearIntegrator.initial_nordsieck`).

    Parameters
    ----------
    nordsieck : ndarray, shape (v, n, d)
    dt_ratio : float
        New time step / old time step.
    values : int
        Gear values of the new array.

    Returns
    -------
    ndarray, shape (values, n, d)
    """
    _check_values(values)
    _check_dt(dt_ratio)
    nordsieck = np.asarray(nordsieck, dtype=np.float64)
    rows = min(values, nordsieck.shape[0])
    rescaled = np.zeros((values,) + nordsieck.shape[1:])
    rescaled[:rows] = nordsieck[:rows] * (float(dt_ratio) ** np.arange(rows))[:, None, None]
    return rescaled


def gear_corrector_coefficients(values, velocity_dependent_forces=True):
    """Return the stored Gear corrector vector c (docs/model.md#time-integration, the table).

    Parameters
    ----------
    values : int
        Length of the Nordsieck vector, one of ``GEAR_VALUES`` (3 … 6).
    velocity_dependent_forces : bool
        True (default) when the accelerations depend on the velocities (damping, friction):
        selects c_0 = 3/16 instead of 3/20 for 6 values; no effect for 3 … 5 values.

    Returns
    -------
    numpy.ndarray
        (values,) float64, c_0 … c_{values−1}, c_2 = 1.
    """
    _check_values(values)
    exact = GEAR_CORRECTOR_TABLE[(int(values), bool(velocity_dependent_forces))]
    return np.array([float(coefficient) for coefficient in exact], dtype=np.float64)


def pascal_matrix(values):
    """Return the Gear predictor: the upper-triangular Pascal matrix.

    Parameters
    ----------
    values : int
        Length of the Nordsieck vector (3 … 6).

    Returns
    -------
    numpy.ndarray
        (values, values) float64 with P[i, j] = C(j, i) for j ≥ i, 0 below the diagonal, so
        that (P r)_i = Σ_j C(j, i) r_j is the Taylor step of the scaled Nordsieck vector.
    """
    _check_values(values)
    return np.array(
        [[float(comb(column, row)) for column in range(values)] for row in range(values)],
        dtype=np.float64,
    )


def _at_exponential(polynomial, shift, variable, order):
    """Return polynomial(e^variable) as a Taylor polynomial truncated below variable**order.

    Horner evaluation in ``shift`` with truncation after every product, so the degree never
    exceeds ``order`` (substituting the whole exponential series would blow up the degree).
    """
    import sympy

    exponential = sympy.Poly(
        sum(variable**power / sympy.factorial(power) for power in range(order)), variable
    )
    result = sympy.Poly(0, variable)
    for coefficient in sympy.Poly(polynomial, shift).all_coeffs():
        product = result * exponential + sympy.Poly(coefficient, variable)
        result = sympy.Poly(
            sum(product.coeff_monomial(variable**power) * variable**power for power in range(order)),
            variable,
        )
    return result.as_expr()


def _leading_condition(residual, variable, unknown, order):
    """Return the lowest-order nonzero coefficient of the polynomial ``residual``.

    ``residual`` is a polynomial in ``variable`` whose coefficients below ``variable**order``
    are exact (the truncated Taylor expansion of an order condition). Raises ValueError if
    that coefficient does not involve ``unknown`` (the condition would not determine it).
    """
    import sympy

    polynomial = sympy.Poly(sympy.expand(residual), variable)
    for power in range(order):
        coefficient = sympy.expand(polynomial.coeff_monomial(variable**power))
        if coefficient != 0:
            if not coefficient.has(unknown):
                raise ValueError(f"the leading order condition does not involve {unknown}")
            return coefficient
    raise ValueError(f"no order condition below {variable}^{order} involves {unknown}")


def derive_gear_corrector_coefficients(values, velocity_dependent_forces):
    """Derive a Gear corrector vector with sympy from first principles.

    The step is r ← M₀ r + c u with M₀ = (I − c e₂ᵀ) P and the input u = dt²/2 · a (a the
    evaluated acceleration), so position x = r_0, scaled velocity dt·v = r_1 and r_2 respond
    to u through the transfer functions N_x(ζ), N_v(ζ), N_a(ζ) (ζ the shift operator), the
    components of adj(ζ I − M₀) c. The conditions, in the order they are applied:

    1. c_2 = 1 (normalisation).
    2. c_3 … c_{values−1}: all spurious roots zero, i.e. the characteristic polynomial of M₀
       is (λ − 1)² λ^(values−2) (Gear). Columns 0 and 1 of M₀ do not contain c, so this fixes
       neither c_0 nor c_1.
    3. c_1: maximal order of the velocity as an integral of the acceleration,
       N_v(e^z) · z/2 − N_a(e^z) = O(z^max) (this is the Adams–Moulton condition: with
       c_{k+1} = 2 l_k/(k+1) it gives the first-order Gear vector l of values − 1 values).
    4. c_0, position-only forces: maximal order of the position as a double integral of the
       acceleration (the equivalent Störmer–Cowell-type multistep method),
       N_x(e^z) · z²/2 − N_a(e^z) = O(z^max).
       c_0, velocity-dependent forces: with a(x, v) the global order is values − 1 whatever
       c_0 is (c_0 only sets the error constant), so c_0 is taken from the first-order-system
       view x' = v: maximal order of the position as an integral of the velocity,
       N_x(e^z) · z − N_v(e^z) = O(z^max).

    Step 4 reproduces the table of docs/model.md#time-integration for (4, 5, 6 values, position-only forces) and for
    (6 values, velocity-dependent forces: 3/16), but not the other stored c_0: 3 values
    give 1/6 (position-only, the Numerov-like corrector) and 1/3 (velocity-dependent)
    against the stored 0 (velocity Verlet); 4 and 5 values with velocity-dependent forces
    give 1/4 and 19/90 against the stored 1/6 and 19/120 (Gear tabulates only the
    position-only value there). Those stored values are conventions, not consequences of
    an order condition; ``GEAR_CORRECTOR_TABLE`` keeps them.

    Parameters
    ----------
    values : int
        One of ``GEAR_VALUES``.
    velocity_dependent_forces : bool
        Which condition fixes c_0 (step 4).

    Returns
    -------
    tuple of sympy.Rational
        (values,) exact corrector vector c_0 … c_{values−1}.

    Raises
    ------
    ValueError
        If ``values`` is not in ``GEAR_VALUES`` or a condition does not fix its unknown.
    """
    _check_values(values)
    import sympy

    values = int(values)
    lam, zeta, z = sympy.symbols("lambda zeta z")
    unknown = {index: sympy.Symbol(f"c{index}") for index in range(values) if index != 2}
    coefficients = [sympy.Integer(1) if index == 2 else unknown[index] for index in range(values)]

    def corrector_predictor_matrix(entries):
        pascal = sympy.Matrix(values, values, lambda row, column: sympy.binomial(column, row))
        unit_2 = sympy.Matrix([[1 if index == 2 else 0 for index in range(values)]])
        return (sympy.eye(values) - sympy.Matrix(entries) * unit_2) * pascal

    spurious_unknowns = [unknown[index] for index in range(3, values)]
    if spurious_unknowns:
        characteristic = corrector_predictor_matrix(coefficients).charpoly(lam).as_expr()
        target = (lam - 1) ** 2 * lam ** (values - 2)
        conditions = sympy.Poly(sympy.expand(characteristic - target), lam).coeffs()
        solution = sympy.solve(conditions, spurious_unknowns, dict=True)
        if len(solution) != 1 or len(solution[0]) != len(spurious_unknowns):
            raise ValueError(f"spurious-root conditions do not fix c_3 … for {values} values")
        coefficients = [sympy.sympify(entry).subs(solution[0]) for entry in coefficients]

    response = corrector_predictor_matrix(coefficients)
    transfer = (zeta * sympy.eye(values) - response).adjugate() * sympy.Matrix(coefficients)
    series_order = values + 4
    position, scaled_velocity, half_acceleration = (
        _at_exponential(sympy.expand(transfer[row]), zeta, z, series_order) for row in range(3)
    )

    velocity_condition = _leading_condition(
        scaled_velocity * z / 2 - half_acceleration, z, unknown[1], series_order
    )
    coefficients = [
        sympy.sympify(entry).subs(unknown[1], sympy.solve(velocity_condition, unknown[1])[0])
        for entry in coefficients
    ]
    position, scaled_velocity, half_acceleration = (
        expression.subs(unknown[1], coefficients[1])
        for expression in (position, scaled_velocity, half_acceleration)
    )

    if velocity_dependent_forces:
        position_residual = position * z - scaled_velocity
    else:
        position_residual = position * z**2 / 2 - half_acceleration
    position_condition = _leading_condition(position_residual, z, unknown[0], series_order)
    coefficients = [
        sympy.sympify(entry).subs(unknown[0], sympy.solve(position_condition, unknown[0])[0])
        for entry in coefficients
    ]
    return tuple(sympy.Rational(entry) for entry in coefficients)


@dataclass(frozen=True)
class GearIntegrator:
    """Gear predictor–corrector on scaled Nordsieck arrays (docs/model.md#time-integration).

    Attributes
    ----------
    values : int
        Nordsieck length, one of ``GEAR_VALUES``; global order values − 1.
    dt : float
        Time step (s), finite and > 0.
    coefficients : numpy.ndarray
        (values,) corrector vector c.

    Notes
    -----
    Nordsieck arrays have shape (values, n, d): row k holds dt^k/k! · d^k r/dt^k for n bodies
    and d coordinates (e.g. d = 3 for x, y, φ). Methods return new arrays and never modify
    their inputs.
    """

    values: int
    dt: float
    coefficients: np.ndarray

    def __post_init__(self):
        _check_values(self.values)
        _check_dt(self.dt)
        coefficients = np.asarray(self.coefficients, dtype=np.float64)
        if coefficients.shape != (self.values,) or not np.all(np.isfinite(coefficients)):
            raise ValueError(
                f"coefficients must be {self.values} finite numbers, got shape {coefficients.shape}"
            )
        coefficients = coefficients.copy()
        coefficients.setflags(write=False)
        object.__setattr__(self, "coefficients", coefficients)
        pascal = pascal_matrix(self.values)
        pascal.setflags(write=False)
        object.__setattr__(self, "_pascal", pascal)

    @classmethod
    def create(cls, values, dt, velocity_dependent_forces=True):
        """Build an integrator with the stored coefficients of ``values`` values.

        Parameters
        ----------
        values : int
            One of ``GEAR_VALUES``.
        dt : float
            Time step (s), finite and > 0.
        velocity_dependent_forces : bool
            Selects the 6-value c_0 (3/16 if True, 3/20 if False).
        """
        _check_values(values)
        _check_dt(dt)
        return cls(int(values), float(dt), gear_corrector_coefficients(values, velocity_dependent_forces))

    def initial_nordsieck(self, position, velocity, acceleration):
        """Return the scaled Nordsieck array for a start from known derivatives.

        Parameters
        ----------
        position, velocity, acceleration : array_like
            (n, d) each: r, dr/dt, d²r/dt² at the start.

        Returns
        -------
        numpy.ndarray
            (values, n, d): r, dt·v, dt²/2·a, then zeros for the higher derivatives.
        """
        position = np.asarray(position, dtype=np.float64)
        velocity = np.asarray(velocity, dtype=np.float64)
        acceleration = np.asarray(acceleration, dtype=np.float64)
        if position.ndim != 2:
            raise ValueError(f"position must have shape (n, d), got {position.shape}")
        for name, array in (("velocity", velocity), ("acceleration", acceleration)):
            if array.shape != position.shape:
                raise ValueError(f"{name} shape {array.shape} differs from position shape {position.shape}")
        nordsieck = np.zeros((self.values,) + position.shape, dtype=np.float64)
        nordsieck[0] = position
        nordsieck[1] = self.dt * velocity
        nordsieck[2] = 0.5 * self.dt**2 * acceleration
        return nordsieck

    def _check_nordsieck(self, nordsieck):
        """Raise ValueError unless ``nordsieck`` is a (values, n, d) array."""
        if nordsieck.ndim != 3 or nordsieck.shape[0] != self.values:
            raise ValueError(
                f"nordsieck array must have shape ({self.values}, n, d), got {nordsieck.shape}"
            )

    def predict(self, nordsieck):
        """Return the predicted Nordsieck array P r (Taylor step by dt).

        Parameters
        ----------
        nordsieck : numpy.ndarray
            (values, n, d) scaled Nordsieck array at time t.

        Returns
        -------
        numpy.ndarray
            (values, n, d) new array at time t + dt (one matrix product over all bodies).
        """
        nordsieck = np.asarray(nordsieck, dtype=np.float64)
        self._check_nordsieck(nordsieck)
        flat = nordsieck.reshape(self.values, -1)
        return (self._pascal @ flat).reshape(nordsieck.shape)

    def correct(self, predicted, acceleration):
        """Return the corrected Nordsieck array r + c Δ.

        Parameters
        ----------
        predicted : numpy.ndarray
            (values, n, d) output of :meth:`predict`.
        acceleration : array_like
            (n, d) accelerations evaluated at the predicted position and velocity.

        Returns
        -------
        numpy.ndarray
            (values, n, d) new array; Δ = dt²/2·a − predicted[2] (= dt²/2·(a − a_pred)).
        """
        predicted = np.asarray(predicted, dtype=np.float64)
        self._check_nordsieck(predicted)
        acceleration = np.asarray(acceleration, dtype=np.float64)
        if acceleration.shape != predicted.shape[1:]:
            raise ValueError(
                f"acceleration shape {acceleration.shape} differs from body shape {predicted.shape[1:]}"
            )
        delta = acceleration * (0.5 * self.dt**2)
        delta -= predicted[2]
        corrected = self.coefficients[:, np.newaxis, np.newaxis] * delta
        corrected += predicted
        return corrected

    @staticmethod
    def position(nordsieck):
        """Return the position row r_0, shape (n, d) (a view, do not modify)."""
        return nordsieck[0]

    def velocity(self, nordsieck):
        """Return the velocity r_1 / dt, shape (n, d) (a new array)."""
        return nordsieck[1] / self.dt
