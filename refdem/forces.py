"""Contact forces on bodies: the law of :mod:`refdem.contact` applied to detected contacts.

Only the normal/tangential terms a scene lists are evaluated (effects ``normal_elastic``,
``normal_damping``, ``friction``): :func:`refdem.model.effect_terms` resolves them once into
``model.terms``, and a term that is not listed is never called. Monomer forces
of a cluster add up on its body (clusters exist only in this reduction,
docs/model.md#forces-on-bodies), with torques
about the body's centre of mass.

Energy bookkeeping: :func:`contact_powers` gives the power of each force term on all pairs,
``P = f_term · (v_Q(p) - v_P(p))`` at the force point p; the engine integrates it into the
stored elastic energy and the damping and friction losses (energy ledger,
:mod:`refdem.state`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from refdem import contact as law
from refdem.detection import Contacts
from refdem.kinematics import cross, point_velocity


@dataclass(frozen=True)
class ContactResult:
    """Forces of C contacts and their reduction onto B bodies.

    Attributes
    ----------
    body_force : ndarray, shape (B, 2)
        Sum of contact forces on each body [N].
    body_torque : ndarray, shape (B,)
        Sum of contact torques about each body's centre of mass [N m].
    force : ndarray, shape (C, 2)
        Force on Q (``second``) of each contact; P gets ``-force``.
    point : ndarray, shape (C, 2)
        Force point: the overlap centroid, or the chord midpoint (the centroid where the overlap
        has no chord, :func:`refdem.contact.has_chord`).
    normal, tangent : ndarray, shape (C, 2)
        Unit normal (P towards Q) and tangent ``t = (-n_y, n_x)``.
    elastic, damping : ndarray, shape (C,)
        ``F_el`` and the damping force actually applied, ``N - F_el`` (after the
        non-attraction cutoff) [N].
    tangential_force : ndarray, shape (C,)
        ``F_t`` along ``t`` [N].
    spring : ndarray, shape (C,), or None
        Updated Cundall–Strack springs (None without friction).
    """

    body_force: np.ndarray
    body_torque: np.ndarray
    force: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    elastic: np.ndarray
    damping: np.ndarray
    tangential_force: np.ndarray
    spring: np.ndarray | None

    @property
    def normal_force(self) -> np.ndarray:
        """``N = F_el + F_diss >= 0`` (C,) [N]."""
        return self.elastic + self.damping


def contact_forces(model, contacts: Contacts, state_arrays, world_centroid, spring, previous_area):
    """Evaluate the contact law on ``contacts`` and reduce it onto bodies.

    Parameters
    ----------
    model : refdem.model.Model
    contacts : Contacts
        C overlapping monomer pairs.
    state_arrays : tuple (position (B, 2), velocity (B, 2), angular_velocity (B,))
        The (predicted) state at which forces are evaluated.
    world_centroid : ndarray, shape (M, 2)
        World monomer centroids (for ``characteristic_length = "monomer"``).
    spring, previous_area : ndarray, shape (C,), or None
        Contact memory (see :mod:`refdem.contact_memory`); None when the scene does not need it.

    Returns
    -------
    ContactResult
    """
    parameters = model.scene.contact
    terms = model.terms
    position, velocity, angular_velocity = state_arrays
    body_p = model.monomer_body[contacts.first]
    body_q = model.monomer_body[contacts.second]
    normal = contacts.normal
    tangent = np.stack([-normal[:, 1], normal[:, 0]], axis=-1)
    point = contacts.centroid
    if parameters.force_point == "chord_midpoint":
        gradient = contacts.area_gradient
        chord = law.has_chord(gradient[:, 0], gradient[:, 1], contacts.area)
        point = np.where(chord[:, None], contacts.chord_midpoint, contacts.centroid)

    if parameters.characteristic_length == "cluster":
        reference_p, reference_q = position[body_p], position[body_q]
    else:
        reference_p, reference_q = world_centroid[contacts.first], world_centroid[contacts.second]
    length = law.characteristic_length(
        law.vector_length(*(point - reference_p).T),
        law.vector_length(*(point - reference_q).T),
        model.is_wall[body_p],
        model.is_wall[body_q],
    )
    elastic = law.elastic_force(parameters.youngs_modulus, contacts.area, length)
    if terms.damping is not None:
        dissipative = terms.damping(model, contacts, state_arrays, body_p, body_q, length, elastic, previous_area)
        normal_force = law.normal_force(elastic, dissipative)
    else:
        normal_force = law.normal_force(elastic, 0.0)
    effective_damping = normal_force - elastic

    if terms.friction is not None:
        spring, tangential = terms.friction(model, body_p, body_q, point, tangent, state_arrays, normal_force, spring)
    else:
        tangential = np.zeros_like(normal_force)

    force = normal_force[:, None] * normal + tangential[:, None] * tangent
    torque_q = cross(point - position[body_q], force)
    torque_p = -cross(point - position[body_p], force)
    body_count = model.body_count
    # Interleave P and Q per contact so that the sum runs in contact order, exactly as a loop
    # over contacts would add it (both engines then reduce identically).
    bodies = np.column_stack([body_p, body_q]).ravel()
    force_x = np.column_stack([-force[:, 0], force[:, 0]]).ravel()
    force_y = np.column_stack([-force[:, 1], force[:, 1]]).ravel()
    torques = np.column_stack([torque_p, torque_q]).ravel()
    body_force = np.column_stack([
        np.bincount(bodies, weights=force_x, minlength=body_count),
        np.bincount(bodies, weights=force_y, minlength=body_count),
    ])
    body_torque = np.bincount(bodies, weights=torques, minlength=body_count)
    return ContactResult(
        body_force=body_force,
        body_torque=body_torque,
        force=force,
        point=point,
        normal=normal,
        tangent=tangent,
        elastic=elastic,
        damping=effective_damping,
        tangential_force=tangential,
        spring=spring if terms.friction is not None else None,
    )


def normal_damping(model, contacts, state_arrays, body_p, body_q, length, elastic, previous_area, area_rate):
    """The damping force ``F_diss`` of paper eq. (3) on each contact (C,) [N].

    ``area_rate`` is :func:`exact_contact_area_rate` or :func:`backward_contact_area_rate`
    (scene option ``area_rate``, docs/model.md#contact-law); the other arguments are those of
    :func:`contact_forces`, ``length`` and ``elastic`` its ``l`` and ``F_el`` (C,).
    """
    parameters = model.scene.contact
    mass = law.reduced_mass(model.mass[body_p], model.mass[body_q])
    rate = area_rate(model, contacts, state_arrays, body_p, body_q, previous_area)
    return law.damping_force(
        parameters.damping, mass, parameters.youngs_modulus, rate, length, elastic, parameters.damping_cap,
    )


def exact_contact_area_rate(model, contacts, state_arrays, body_p, body_q, previous_area):
    """``dA/dt`` (C,) from the area gradient and the bodies' velocities [m²/s]."""
    position, velocity, angular_velocity = state_arrays
    rotation_p, rotation_q = angular_velocity[body_p], angular_velocity[body_q]
    translation = (
        velocity[body_q] - rotation_q[:, None] * _perpendicular(position[body_q])
        - (velocity[body_p] - rotation_p[:, None] * _perpendicular(position[body_p]))
    )
    gradient = contacts.area_gradient
    return law.exact_area_rate(gradient[:, 0], gradient[:, 1], contacts.area_rate_moment, translation[:, 0],
                               translation[:, 1], rotation_q - rotation_p)


def backward_contact_area_rate(model, contacts, state_arrays, body_p, body_q, previous_area):
    """``dA/dt`` (C,) as the backward difference of the overlap areas of two steps [m²/s]."""
    return law.backward_area_rate(contacts.area, previous_area, model.dt)


def tangential_friction(model, body_p, body_q, point, tangent, state_arrays, normal_force, spring):
    """Cundall–Strack friction at the force points ``point`` (C, 2): the updated springs and
    ``F_t`` along ``tangent``, both (C,) (docs/model.md#contact-law)."""
    parameters = model.scene.contact
    position, velocity, angular_velocity = state_arrays
    velocity_difference = relative_point_velocity(body_p, body_q, point, position, velocity, angular_velocity)
    tangential_velocity = np.einsum("ij,ij->i", tangent, velocity_difference)
    return law.friction_force(
        spring,
        tangential_velocity,
        normal_force,
        parameters.friction,
        parameters.effective_tangential_stiffness,
        model.dt,
        parameters.tangential_damping,
        law.reduced_mass(model.mass[body_p], model.mass[body_q]),
    )


def relative_point_velocity(body_p, body_q, point, position, velocity, angular_velocity):
    """``v_Q(p) - v_P(p)`` (C, 2): relative velocity of the two bodies' material points at p."""
    return point_velocity(velocity[body_q], angular_velocity[body_q], position[body_q], point) - point_velocity(
        velocity[body_p], angular_velocity[body_p], position[body_p], point
    )


def contact_powers(result: ContactResult, body_p, body_q, state_arrays) -> np.ndarray:
    """Power of the elastic, damping and friction terms on all contact pairs [W], shape (3,).

    ``P = f_term · (v_Q(p) - v_P(p))`` summed over contacts; the elastic power is minus the
    rate of the stored elastic energy, the other two minus the dissipation rates. The engine
    calls this with the corrected velocities of the step, at the geometry of the evaluation.
    """
    position, velocity, angular_velocity = state_arrays
    velocity_difference = relative_point_velocity(body_p, body_q, result.point, position, velocity, angular_velocity)
    normal_velocity = np.einsum("ij,ij->i", result.normal, velocity_difference)
    tangential_velocity = np.einsum("ij,ij->i", result.tangent, velocity_difference)
    # elementwise product and sum, not np.dot: BLAS threads cost milliseconds here (measured)
    return np.array([
        float(np.sum(result.elastic * normal_velocity)),
        float(np.sum(result.damping * normal_velocity)),
        float(np.sum(result.tangential_force * tangential_velocity)),
    ])


def _perpendicular(vectors):
    """``z × v = (-v_y, v_x)`` for vectors (C, 2)."""
    return np.stack([-vectors[:, 1], vectors[:, 0]], axis=-1)
