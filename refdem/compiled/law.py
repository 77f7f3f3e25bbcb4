"""The contact law of :mod:`refdem.contact`, compiled, applied to the contacts of one step.

The law exists once: the functions of :mod:`refdem.contact` are compiled here as they are
written, for scalars (numba gives :func:`refdem.contact.select` the scalar form
``if_true if condition else if_false``), and :func:`contact_forces` calls them once per
contact, with the same operations in the same order as the vectorised engine's array calls
in :func:`refdem.forces.contact_forces` (``docs/model.md#contact-law``): characteristic length
(paper eq. 1), elastic force (eq. 2), damping (eq. 3) with the non-attraction cutoff,
Cundall–Strack friction, then the reduction onto bodies in contact order (P then Q of every
contact), so that clusters add up exactly as in the other engines.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import overload

from refdem import contact
from refdem.compiled.jit import compiled


@overload(contact.select)
def _scalar_select(condition, if_true, if_false):
    """:func:`refdem.contact.select` for a scalar condition, in compiled code."""
    if isinstance(condition, types.Boolean):
        return lambda condition, if_true, if_false: if_true if condition else if_false
    return None


vector_length = compiled(contact.vector_length)


@overload(contact.vector_length)
def _compiled_vector_length(x, y):
    """:func:`refdem.contact.vector_length` where another function of :mod:`refdem.contact` calls it."""
    return contact.vector_length


reduced_mass = compiled(contact.reduced_mass)
characteristic_length = compiled(contact.characteristic_length)
has_chord = compiled(contact.has_chord)
elastic_force = compiled(contact.elastic_force)
exact_area_rate = compiled(contact.exact_area_rate)
backward_area_rate = compiled(contact.backward_area_rate)
damping_force = compiled(contact.damping_force)
normal_force = compiled(contact.normal_force)
friction_force = compiled(contact.friction_force)


@compiled
def contact_forces(body_p, body_q, area, normal, gradient, rate_moment, point, reference_p, reference_q,
                   spring, previous_area, position, velocity, angular_velocity, mass, is_wall, parameters,
                   switches, body_force, body_torque):
    """Forces of C contacts (the terms the scene lists), added onto ``body_force``/``body_torque``.

    Parameters
    ----------
    body_p, body_q : ndarray of int64, shape (C,)
        Bodies of P and Q.
    area, rate_moment : ndarray, shape (C,)
        Overlap area A [m²] and area-rate moment K [m²].
    normal, gradient, point : ndarray, shape (C, 2)
        Unit normal P → Q, area gradient G [m], force point [m].
    reference_p, reference_q : ndarray, shape (C, 2)
        Centres of mass that set the characteristic length (cluster or monomer) [m].
    spring, previous_area : ndarray, shape (C,)
        Contact memory (zeros for new contacts, or when the scene needs none).
    position, velocity : ndarray, shape (B, 2); angular_velocity, mass : (B,); is_wall : bool (B,)
    parameters : refdem.compiled.step.Parameters
        Y, γ, μ, k_t, η_t, dt and the damping cap are read.
    switches : refdem.compiled.step.Switches
        ``normal_damping``, ``friction`` and ``exact_area_rate`` are read.
    body_force : ndarray, shape (B, 2); body_torque : ndarray, shape (B,)
        Accumulated in place (start from zeros).

    Returns
    -------
    elastic, damping, tangential, spring : ndarray, shape (C,)
        ``F_el``, the damping actually applied ``N - F_el``, ``F_t`` along ``t = (-n_y, n_x)``
        and the updated springs [N].
    """
    youngs_modulus, damping, friction = parameters.youngs_modulus, parameters.damping, parameters.friction
    stiffness, tangential_damping = parameters.tangential_stiffness, parameters.tangential_damping
    dt, cap = parameters.dt, parameters.damping_cap
    uses_damping, uses_friction, exact_rate = switches.normal_damping, switches.friction, switches.exact_area_rate
    capped = not np.isnan(cap)
    contacts = len(area)
    elastic = np.empty(contacts)
    dissipation = np.zeros(contacts)
    tangential = np.zeros(contacts)
    new_spring = np.zeros(contacts)
    for index in range(contacts):
        p, q = body_p[index], body_q[index]
        lever_p = vector_length(point[index, 0] - reference_p[index, 0], point[index, 1] - reference_p[index, 1])
        lever_q = vector_length(point[index, 0] - reference_q[index, 0], point[index, 1] - reference_q[index, 1])
        length = characteristic_length(lever_p, lever_q, is_wall[p], is_wall[q])
        contact_elastic = elastic_force(youngs_modulus, area[index], length)
        pair_mass = reduced_mass(mass[p], mass[q])
        if uses_damping:
            if exact_rate:
                translation_x = (velocity[q, 0] + angular_velocity[q] * position[q, 1]
                                 - (velocity[p, 0] + angular_velocity[p] * position[p, 1]))
                translation_y = (velocity[q, 1] - angular_velocity[q] * position[q, 0]
                                 - (velocity[p, 1] - angular_velocity[p] * position[p, 0]))
                rate = exact_area_rate(gradient[index, 0], gradient[index, 1], rate_moment[index], translation_x,
                                       translation_y, angular_velocity[q] - angular_velocity[p])
            else:
                rate = backward_area_rate(area[index], previous_area[index], dt)
            if capped:
                dissipative = damping_force(damping, pair_mass, youngs_modulus, rate, length, contact_elastic, cap)
            else:
                dissipative = damping_force(damping, pair_mass, youngs_modulus, rate, length, contact_elastic, None)
            total = normal_force(contact_elastic, dissipative)
        else:
            total = normal_force(contact_elastic, 0.0)
        elastic[index] = contact_elastic
        dissipation[index] = total - contact_elastic
        if uses_friction:
            difference_x = (velocity[q, 0] - angular_velocity[q] * (point[index, 1] - position[q, 1])
                            - (velocity[p, 0] - angular_velocity[p] * (point[index, 1] - position[p, 1])))
            difference_y = (velocity[q, 1] + angular_velocity[q] * (point[index, 0] - position[q, 0])
                            - (velocity[p, 1] + angular_velocity[p] * (point[index, 0] - position[p, 0])))
            tangential_velocity = -normal[index, 1] * difference_x + normal[index, 0] * difference_y
            new_spring[index], tangential[index] = friction_force(
                spring[index], tangential_velocity, total, friction, stiffness, dt, tangential_damping, pair_mass)
        force_x = total * normal[index, 0] - tangential[index] * normal[index, 1]
        force_y = total * normal[index, 1] + tangential[index] * normal[index, 0]
        torque_q = (point[index, 0] - position[q, 0]) * force_y - (point[index, 1] - position[q, 1]) * force_x
        torque_p = -((point[index, 0] - position[p, 0]) * force_y - (point[index, 1] - position[p, 1]) * force_x)
        body_force[p, 0] += -force_x
        body_force[p, 1] += -force_y
        body_torque[p] += torque_p
        body_force[q, 0] += force_x
        body_force[q, 1] += force_y
        body_torque[q] += torque_q
    return elastic, dissipation, tangential, new_spring
