"""Reference solutions of one-dimensional collisions, independent of the engine.

The relative coordinate of two bodies in a face-on collision obeys
``m_rel d²δ/dt² = -N(δ, dδ/dt)``, ``δ(0) = 0``, ``dδ/dt(0) = v0`` (penetration δ > 0 in
contact). The references here integrate that equation with tools that share no code with
refdem: an energy quadrature in mpmath (undamped contact time) and a fine fixed-step RK4 with
the non-attraction cutoff (damped collisions).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mpmath


def restitution_formula(zeta: float) -> float:
    """Restitution of the linear damped oscillator with the non-attraction cutoff.

    ``e = exp(-(β/ω)(π - 2 arctan(β/ω)))`` with ``β = ζ ω0``, ``ω = ω0 sqrt(1 - ζ²)``: the force
    ``ω0² x + 2β x'`` of ``x = (v/ω) e^{-βt} sin ωt`` vanishes at ``ωt = π - 2 arctan(β/ω)``,
    where ``x' = -v e^{-βt}`` (derivation in the restitution check's report).
    """
    if not 0 <= zeta < 1:
        raise ValueError(f"zeta must lie in [0, 1), got {zeta}")
    ratio = zeta / math.sqrt(1.0 - zeta * zeta)
    return math.exp(-ratio * (math.pi - 2.0 * math.atan(ratio)))


def restitution_without_cutoff(zeta: float) -> float:
    """``e = exp(-π ζ / sqrt(1 - ζ²))``: the linear oscillator followed through half a period."""
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


class Collision(NamedTuple):
    """Reference collision: contact duration [s] (δ back to 0) and exit rate dδ/dt [m/s]
    (negative: separating); ``cutoff_time`` is when N first reached 0 (None if never
    before separation)."""

    duration: float
    exit_rate: float
    cutoff_time: float | None


def collide_rk4(force, mass: float, approach_speed: float, time_scale: float, steps_per_scale: int = 20000,
                attractive_allowed: bool = False) -> Collision:
    """Integrate ``m δ'' = -N`` with classical RK4 until δ returns to zero.

    Parameters
    ----------
    force : callable (delta, rate) -> float
        The normal force before the cutoff, ``F_el + F_diss`` [N].
    mass : float
        Mass of the relative motion [kg].
    approach_speed : float
        ``dδ/dt`` at first touch [m/s], > 0.
    time_scale : float
        Contact time scale; the RK4 step is ``time_scale / steps_per_scale``.
    attractive_allowed : bool
        False applies ``N = max(F, 0)`` (paper §2); True follows the raw force (for the
        "without cutoff" comparison).

    The cutoff makes the right-hand side non-smooth at one instant, which reduces RK4 to
    second order locally there: the step containing it errs by up to J step²/24, J the jump of
    the acceleration's time derivative (Simpson's rule on a kink); the exit found by linear
    interpolation between two steps errs by O(step²) unless the force is zero there.
    """
    if approach_speed <= 0 or mass <= 0 or time_scale <= 0:
        raise ValueError("collide_rk4: mass, approach_speed and time_scale must be positive")
    step = time_scale / steps_per_scale

    def acceleration(delta, rate):
        value = force(delta, rate)
        if not attractive_allowed:
            value = max(value, 0.0)
        return -value / mass

    delta, rate, now = 0.0, float(approach_speed), 0.0
    cutoff_time = None
    for _ in range(50 * steps_per_scale):
        k1x, k1v = rate, acceleration(delta, rate)
        k2x, k2v = rate + 0.5 * step * k1v, acceleration(delta + 0.5 * step * k1x, rate + 0.5 * step * k1v)
        k3x, k3v = rate + 0.5 * step * k2v, acceleration(delta + 0.5 * step * k2x, rate + 0.5 * step * k2v)
        k4x, k4v = rate + step * k3v, acceleration(delta + step * k3x, rate + step * k3v)
        new_delta = delta + step / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        new_rate = rate + step / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if cutoff_time is None and not attractive_allowed and now > 0 and force(new_delta, new_rate) <= 0:
            cutoff_time = now + step
        if new_delta <= 0 and now > 0:
            fraction = delta / (delta - new_delta)
            return Collision(now + fraction * step, rate + fraction * (new_rate - rate), cutoff_time)
        delta, rate, now = new_delta, new_rate, now + step
    raise ValueError("collide_rk4: the bodies did not separate within 50 time scales")


def contact_time_quadrature(elastic_force, mass: float, approach_speed: float, digits: int = 20) -> float:
    """Undamped contact time ``2 ∫_0^δmax dδ / sqrt(v0² - 2 U(δ)/m)`` with ``U = ∫ F dδ``.

    ``elastic_force(delta)`` must accept mpmath numbers. Evaluated with mpmath's tanh-sinh
    quadrature (handles the inverse-square-root end point) at ``digits`` digits.
    """
    with mpmath.workdps(digits):
        speed = mpmath.mpf(approach_speed)
        m = mpmath.mpf(mass)

        def potential(delta):
            return mpmath.quad(elastic_force, [0, delta])

        guess = speed * mpmath.sqrt(m * delta_scale(elastic_force))
        maximum = mpmath.findroot(lambda d: potential(d) - m * speed**2 / 2, (guess / 4, 4 * guess),
                                  solver="anderson")
        integrand = lambda d: 1 / mpmath.sqrt(speed**2 - 2 * potential(d) / m)  # noqa: E731
        return float(2 * mpmath.quad(integrand, [0, maximum]))


def delta_scale(elastic_force) -> float:
    """``1/k`` with ``k`` the force's secant stiffness at a tiny depth (a root-finder guess)."""
    probe = mpmath.mpf("1e-9")
    return float(probe / elastic_force(probe))


def square_elastic(youngs_modulus: float, side: float):
    """``F_el(δ) = Y a δ / (a - δ)``: face-on squares of side a, force at the overlap centroid.

    The overlap strip has area ``a δ`` and its centroid lies ``a/2 - δ/2`` from both centres,
    so ``l = 4 r r / (2 r) = a - δ`` (paper eq. 1): the law is linear only to O(δ/a).
    """
    return lambda delta: youngs_modulus * side * delta / (side - delta)


def square_collision_force(youngs_modulus, side, damping, reduced_mass):
    """``F_el + F_diss`` for face-on squares, exact area rate ``dA/dt = a dδ/dt`` (eqs. 2–3)."""
    root = math.sqrt(reduced_mass * youngs_modulus)

    def force(delta, rate):
        return (youngs_modulus * side * delta + damping * root * side * rate) / (side - delta)

    return force


def disc_wall_elastic(youngs_modulus: float, radius: float):
    """``F_el(δ) = Y A_seg(δ) / (4 d(δ))`` of a disc pressed a depth δ into a straight wall.

    ``A_seg = R²(θ - sin θ cos θ)`` with ``cos θ = 1 - δ/R``; the segment's centroid lies
    ``d = 4 R sin³θ / (3 (2θ - sin 2θ))`` from the centre, and the wall law is ``l = 4 d``
    (docs/model.md#contact-law). This is the n → ∞ limit of an n-gon disc. mpmath arithmetic.
    """

    def force(delta):
        theta = mpmath.acos(1 - delta / radius)
        if theta < mpmath.mpf("1e-7"):
            # Leading order (relative error θ² < 1e-14): A = 2R²θ³/3, d = R.
            return youngs_modulus * 2 * radius * theta**3 / 12
        area = radius**2 * (theta - mpmath.sin(theta) * mpmath.cos(theta))
        distance = 4 * radius * mpmath.sin(theta) ** 3 / (3 * (2 * theta - mpmath.sin(2 * theta)))
        return youngs_modulus * area / (4 * distance)

    return force
