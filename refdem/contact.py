"""The contact force law between two convex monomers, as pure functions on arrays.

Every function broadcasts: the vectorised engine calls it with arrays of shape (C,) (one entry
per contact), the plain engine with scalars, and the compiled engine compiles the same source
for scalars and calls it once per contact, so all engines evaluate the same law. The functions
therefore use only arithmetic, numpy ufuncs and the two helpers :func:`select` and
:func:`vector_length`, the functions of this module that others call (compiled code knows
them through ``refdem.compiled.law``).

Conventions (docs/model.md#contact-law, paper eqs. 1–3)
-------------------------------------
- P is the monomer of the lower-indexed body, Q the other; the unit normal ``n`` points from P
  towards Q, the tangent is ``t = (-n_y, n_x)``.
- The force on Q is ``f = N n + F_t t``, applied at the force point; the force on P is ``-f``.
- ``N >= 0`` always: the normal force is never attractive (paper §2).
- The area rate ``dA/dt > 0`` while the bodies approach; the damping force then adds to the
  elastic force.
"""

from __future__ import annotations

import numpy as np

CHORD_TOLERANCE = 1e-12
"""An overlap has a chord when ``|G| > CHORD_TOLERANCE sqrt(A)``: a real chord is about as long
as the overlap is wide (``|G| = L >= ~sqrt(A)``), while for a monomer inside the other G is the
sum of a closed outline's edges, zero up to rounding."""


def select(condition, if_true, if_false):
    """``if_true`` where ``condition`` holds, else ``if_false`` (``np.where``; the compiled
    engine gives it a scalar form, ``refdem.compiled.law``)."""
    return np.where(condition, if_true, if_false)


def vector_length(x, y):
    """``sqrt(x² + y²)`` [m] of vectors given by components (C,): the lengths of lever arms
    and chords (``np.hypot`` guards against overflow beyond 1e154, which lengths in a scene
    never reach, at two to three times the cost)."""
    return np.sqrt(x * x + y * y)


def has_chord(gradient_x, gradient_y, area):
    """Whether the overlap has a chord (False when one monomer contains the other), (C,) bool.

    Without a chord the chord-midpoint force point is the overlap centroid
    (docs/model.md#overlap-geometry, force point).

    Parameters
    ----------
    gradient_x, gradient_y : array_like, shape (C,)
        Area gradient G [m].
    area : array_like, shape (C,)
        Overlap area A [m²].
    """
    return vector_length(gradient_x, gradient_y) > CHORD_TOLERANCE * np.sqrt(area)


def reduced_mass(mass_p, mass_q):
    """Reduced mass ``m* = m_p m_q / (m_p + m_q)`` of the two bodies in contact [kg]."""
    return mass_p * mass_q / (mass_p + mass_q)


def characteristic_length(lever_p, lever_q, p_is_wall, q_is_wall):
    """Characteristic length of paper eq. (1), ``l = 4 r_p r_q / (r_p + r_q)`` [m].

    Parameters
    ----------
    lever_p, lever_q : array_like, shape (C,)
        Lengths of the contact vectors from each body's reference centre of mass (cluster or
        monomer, docs/model.md#contact-law, option ``characteristic_length``) to the contact point [m].
    p_is_wall, q_is_wall : array_like of bool, shape (C,)
        A wall is an infinitely long body: ``r_wall -> inf`` gives ``l = 4 r_particle``
        (docs/model.md#contact-law), so the stiffness does not depend on where along the wall a contact sits.

    Returns
    -------
    ndarray, shape (C,)
    """
    general = 4.0 * lever_p * lever_q / (lever_p + lever_q)
    return select(p_is_wall, 4.0 * lever_q, select(q_is_wall, 4.0 * lever_p, general))


def elastic_force(youngs_modulus, area, length):
    """Elastic normal force of paper eq. (2), ``F_el = Y A / l`` [N] (Y in N/m, A in m²)."""
    return youngs_modulus * area / length


def exact_area_rate(gradient_x, gradient_y, area_rate_moment, translation_x, translation_y, relative_rotation):
    """Lag-free rate of change of the overlap area (docs/model.md#contact-law, ``area_rate = "exact"``).

    The relative rigid velocity field of Q with respect to P is
    ``dv(x) = U + Omega z × x``; a rigid field is divergence free, so
    ``dA/dt = U · G + Omega K`` exactly, with ``G`` the area gradient and ``K`` the area-rate
    moment of the overlap (see :mod:`refdem.geometry`).

    Parameters
    ----------
    gradient_x, gradient_y : array_like, shape (C,)
        ``G = grad_{x_Q} A`` [m]; points from Q into P.
    area_rate_moment : array_like, shape (C,)
        ``K`` [m²].
    translation_x, translation_y : array_like, shape (C,)
        ``U = (V_Q - Omega_Q z × X_Q) - (V_P - Omega_P z × X_P)`` [m/s].
    relative_rotation : array_like, shape (C,)
        ``Omega = omega_Q - omega_P`` [1/s].

    Returns
    -------
    ndarray, shape (C,)
        ``dA/dt`` [m²/s], positive while the overlap grows.
    """
    return gradient_x * translation_x + gradient_y * translation_y + area_rate_moment * relative_rotation


def backward_area_rate(area, previous_area, dt):
    """The book's backward difference ``(A - A_old)/dt`` (option ``area_rate = "backward"``, docs/model.md#contact-law).

    A contact that has just started has ``A_old = 0``. The estimate lags by half a step, which
    gives the O(dt) bias measured in the restitution check.
    """
    return (area - previous_area) / dt


def damping_force(damping, mass, youngs_modulus, area_rate, length, elastic, damping_cap=None):
    """Normal dissipation of paper eq. (3), ``F_diss = gamma sqrt(m* Y) (dA/dt) / l`` [N].

    Parameters
    ----------
    damping : float
        Damping constant ``gamma`` (paper Tab. 1: 0.3).
    mass : array_like, shape (C,)
        Reduced mass ``m*`` of the two bodies [kg].
    damping_cap : float or None
        Option (docs/model.md#contact-law): the book code caps ``F_diss`` at ``damping_cap * F_el`` (4.0 there);
        None applies no cap. The non-attraction cutoff is applied separately, in
        :func:`normal_force`.
    """
    dissipative = damping * np.sqrt(mass * youngs_modulus) * area_rate / length
    if damping_cap is not None:
        dissipative = np.minimum(dissipative, damping_cap * elastic)
    return dissipative


def normal_force(elastic, dissipative):
    """``N = max(F_el + F_diss, 0)``: the damping may never make the normal force attractive.

    Without this cutoff a receding contact with strong damping pulls the bodies together,
    which is unphysical attraction and noise (paper §2).
    """
    return np.maximum(elastic + dissipative, 0.0)


def friction_force(
    spring,
    tangential_velocity,
    normal,
    friction_coefficient,
    tangential_stiffness,
    dt,
    tangential_damping=0.0,
    mass=None,
):
    """Cundall–Strack friction (paper §2, ref. [7]; docs/model.md#friction) for one time step.

    The scalar tangential spring is incremented by the relative sliding and clipped to the
    Coulomb limit: ``xi <- clip(xi - k_t v_t dt, -mu N, mu N)``. With tangential damping
    ``eta_t > 0`` the force is ``clip(xi - eta_t sqrt(k_t m*) v_t, -mu N, mu N)``.

    Parameters
    ----------
    spring : array_like, shape (C,)
        ``xi`` from the previous step [N] (0 for a contact that has just started).
    tangential_velocity : array_like, shape (C,)
        ``v_t = t · (v_Q(p) - v_P(p))`` at the force point p [m/s].
    normal : array_like, shape (C,)
        ``N >= 0`` [N].

    Returns
    -------
    spring, force : ndarray, shape (C,)
        The updated spring and the tangential force on Q along ``t`` (opposite on P).
    """
    limit = friction_coefficient * normal
    spring = np.minimum(np.maximum(spring - tangential_stiffness * tangential_velocity * dt, -limit), limit)
    if tangential_damping == 0.0:
        return spring, spring
    viscous = tangential_damping * np.sqrt(tangential_stiffness * mass) * tangential_velocity
    return spring, np.minimum(np.maximum(spring - viscous, -limit), limit)
