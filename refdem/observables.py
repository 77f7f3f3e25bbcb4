"""Observables of the contact network: Love–Weber stress, coordination, fabric, force ratios.

They are computed from one contact evaluation at the current state
(:meth:`refdem.simulation.Simulation.contact_evaluation`, which changes nothing), so they cost
nothing in the step and are taken only at output steps.

Definitions (documented for users in ``docs/biaxial.md``, "Observables of the contact network"):

- **Particles** are the free bodies (``kind = "free"``); every other body (walls, driven or
  pressure-controlled bodies) is a **boundary**. A contact is a touching monomer pair; a body
  pair touches when at least one of its monomer pairs does (a cluster pair touching at several
  monomers is one body contact).
- **Sign convention: compression positive**, like σ1 and σ3 of the biaxial cell.
- **Love–Weber stress** of the particles, ``σ_ij = (1/V) Σ_c f_i ℓ_j`` over all contacts c
  that involve a particle, with ``f`` the force on the second body Q and ``ℓ = r_Q - r_P``,
  where ``r`` is the centre of mass of a particle and the contact point for a boundary body.
  So ``ℓ`` is the centre-to-centre branch vector between two particles, and for a particle
  touching a wall it runs from the particle's centre to the contact point (oriented away from
  the body on which ``f`` acts). This is ``-(1/V) Σ_particles Σ_c f_c ⊗ (x_c - x_p)``, the
  moment of the contact forces on each particle, summed.
- **Coordination**: a particle's contact number z counts the distinct bodies it touches,
  walls included (a wall contact carries load and constrains the particle like any other).
  ``Z = Σ z / N``. Rattlers are removed repeatedly: a particle touching fewer than two of the
  remaining bodies (walls always remain) is a rattler, and its contacts no longer count for
  its neighbours. ``Z_m`` is the mean z of the non-rattlers counted among non-rattlers and
  walls; the rattler fraction is ``N_rattler / N``.
- **Fabric** of the particle–particle contacts (one normal per monomer contact):
  ``F_ij = ⟨n_i n_j⟩`` (trace 1) and the normal-force-weighted
  ``F^N_ij = Σ N n_i n_j / Σ N``. With eigenvalues ``F_1 ≥ F_2`` the anisotropy is
  ``a = 2 (F_1 - F_2)``, so that the contact-normal density is
  ``(1/2π) (1 + a cos 2(θ - θ_a))`` to second order; θ_a is the major eigenvector's angle.
- Directions are angles from the x axis in degrees, in [0, 180): 90 is vertical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

RATTLER_CONTACTS = 2
"""A particle touching fewer bodies than this (after removing other rattlers) is a rattler."""


@dataclass(frozen=True)
class ContactNetwork:
    """The contacts of one contact evaluation, C monomer pairs among B bodies.

    Attributes
    ----------
    body_p, body_q : ndarray of int, shape (C,)
        Bodies of the first (P) and second (Q) monomer of each contact.
    point : ndarray, shape (C, 2)
        Force point [m].
    normal : ndarray, shape (C, 2)
        Unit normal from P towards Q.
    force : ndarray, shape (C, 2)
        Contact force on Q [N]; P gets ``-force``.
    normal_force, tangential_force : ndarray, shape (C,)
        ``N >= 0`` and ``F_t`` along ``t = (-n_y, n_x)`` [N].
    position : ndarray, shape (B, 2)
        Body centres of mass [m].
    is_particle : ndarray of bool, shape (B,)
        The free bodies.
    mass : ndarray, shape (B,)
    acceleration : ndarray, shape (B, 2)
        Accelerations of the particles under contact forces and gravity (zero for the
        boundary bodies) [m/s²].
    gravity : ndarray, shape (2,)
        Gravitational acceleration (zero when the scene lists no gravity) [m/s²].
    time : float
    """

    body_p: np.ndarray
    body_q: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    position: np.ndarray
    is_particle: np.ndarray
    mass: np.ndarray
    acceleration: np.ndarray
    gravity: np.ndarray
    time: float

    @property
    def count(self) -> int:
        return len(self.body_p)

    @property
    def between_particles(self) -> np.ndarray:
        """(C,) bool: both bodies are particles."""
        return self.is_particle[self.body_p] & self.is_particle[self.body_q]

    @property
    def involves_particle(self) -> np.ndarray:
        """(C,) bool: at least one body is a particle."""
        return self.is_particle[self.body_p] | self.is_particle[self.body_q]

    def body_force(self) -> np.ndarray:
        """(B, 2) vector sum of the contact forces on each body [N]."""
        bodies = np.concatenate([self.body_q, self.body_p])
        forces = np.concatenate([self.force, -self.force])
        size = len(self.position)
        return np.column_stack([np.bincount(bodies, forces[:, 0], size), np.bincount(bodies, forces[:, 1], size)])

    def body_force_magnitude(self) -> np.ndarray:
        """(B,) sum of the contact force magnitudes ``Σ_c |f_c|`` on each body [N] (near zero
        net force in a static packing, but this shows how loaded a body is)."""
        magnitude = np.linalg.norm(self.force, axis=1)
        return np.bincount(np.concatenate([self.body_q, self.body_p]), np.concatenate([magnitude, magnitude]),
                           len(self.position))

    def branch_vector(self) -> np.ndarray:
        """``ℓ = r_Q - r_P`` (C, 2) [m]: centres of particles, the contact point for boundaries."""
        anchor_p = np.where(self.is_particle[self.body_p][:, None], self.position[self.body_p], self.point)
        anchor_q = np.where(self.is_particle[self.body_q][:, None], self.position[self.body_q], self.point)
        return anchor_q - anchor_p


def contact_network(simulation) -> ContactNetwork:
    """The :class:`ContactNetwork` of ``simulation`` at its current state (state unchanged)."""
    model, state = simulation.model, simulation.state
    evaluation = simulation.contact_evaluation()
    acceleration = np.zeros((model.body_count, 2))
    acceleration[model.free] = evaluation.acceleration[:, :2]
    gravity = np.zeros(2) if model.gravity is None else np.asarray(model.gravity, dtype=float)
    common = dict(position=np.array(state.position), is_particle=np.asarray(model.is_free, dtype=bool),
                  mass=np.asarray(model.mass), acceleration=acceleration, gravity=gravity, time=float(state.time))
    if evaluation.contacts is None or evaluation.contacts.count == 0:
        empty_index, empty_vector, empty = np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros(0)
        return ContactNetwork(empty_index, empty_index, empty_vector, empty_vector, empty_vector, empty, empty,
                              **common)
    contacts, result = evaluation.contacts, evaluation.result
    return ContactNetwork(
        body_p=model.monomer_body[contacts.first], body_q=model.monomer_body[contacts.second],
        point=result.point, normal=result.normal, force=result.force, normal_force=result.normal_force,
        tangential_force=result.tangential_force, **common,
    )


def love_weber_stress(network: ContactNetwork, area: float) -> np.ndarray:
    """``σ_ij = (1/V) Σ_c f_i ℓ_j`` (2, 2) [N/m], compression positive (see the module doc).

    Parameters
    ----------
    network : ContactNetwork
    area : float
        The volume V of the averaging region (2-D: an area) [m²].

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[σ_xx, σ_xy], [σ_yx, σ_yy]]``; not exactly symmetric when particles accelerate.
    """
    if not area > 0:
        raise ValueError(f"the averaging area must be positive, got {area}")
    inside = network.involves_particle
    return np.einsum("ci,cj->ij", network.force[inside], network.branch_vector()[inside]) / area


def principal_stress(stress: np.ndarray) -> tuple[float, float, float]:
    """Mean stress ``p``, deviator ``q`` and major principal direction of a 2-D stress.

    Of the symmetric part s: ``p = (s_1 + s_2)/2``, ``q = (s_1 - s_2)/2`` with principal
    values ``s_1 >= s_2`` (compression positive, so s_1 is the major compressive stress), and
    the angle of s_1's axis from x in degrees, in [0, 180).
    """
    sxx, syy, sxy = stress[0, 0], stress[1, 1], 0.5 * (stress[0, 1] + stress[1, 0])
    mean = 0.5 * (sxx + syy)
    deviator = math.hypot(0.5 * (sxx - syy), sxy)
    direction = math.degrees(0.5 * math.atan2(2.0 * sxy, sxx - syy)) % 180.0
    return float(mean), float(deviator), direction


def _touching_pairs(network: ContactNetwork) -> np.ndarray:
    """(K, 2) distinct touching body pairs that involve a particle."""
    inside = network.involves_particle
    pairs = np.column_stack([network.body_p[inside], network.body_q[inside]])
    return np.unique(np.sort(pairs, axis=1), axis=0) if len(pairs) else np.zeros((0, 2), dtype=np.int64)


def coordination(network: ContactNetwork) -> tuple[float, float, float]:
    """``Z``, ``Z_m`` and the rattler fraction (definitions in the module doc).

    Returns NaN for Z_m when every particle is a rattler, and NaN for all three without
    particles.
    """
    particles = network.is_particle
    particle_count = int(particles.sum())
    if particle_count == 0:
        return math.nan, math.nan, math.nan
    pairs = _touching_pairs(network)
    body_count = len(particles)

    def contact_numbers(present):
        kept = pairs[present[pairs[:, 0]] & present[pairs[:, 1]]]
        return np.bincount(kept.ravel(), minlength=body_count)

    present = np.ones(body_count, dtype=bool)  # non-rattler particles and all boundary bodies
    while True:
        numbers = contact_numbers(present)
        rattlers = present & particles & (numbers < RATTLER_CONTACTS)
        if not rattlers.any():
            break
        present &= ~rattlers
    all_numbers = contact_numbers(np.ones(body_count, dtype=bool))
    coordination_number = float(all_numbers[particles].sum()) / particle_count
    mechanical = present & particles
    mechanical_count = int(mechanical.sum())
    mechanical_number = float(numbers[mechanical].sum()) / mechanical_count if mechanical_count else math.nan
    return coordination_number, mechanical_number, 1.0 - mechanical_count / particle_count


def fabric(normal: np.ndarray, weight: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
    """Fabric tensor of unit normals, its anisotropy and direction.

    Parameters
    ----------
    normal : ndarray, shape (K, 2)
    weight : ndarray, shape (K,), optional
        E.g. the normal forces; default 1 for every contact.

    Returns
    -------
    tensor : ndarray, shape (2, 2)
        ``Σ w n_i n_j / Σ w`` (trace 1); NaN without contacts (or zero total weight).
    anisotropy : float
        ``a = 2 (F_1 - F_2)``, between 0 (isotropic) and 2 (all normals parallel).
    direction : float
        Angle of the major eigenvector from x [degrees], in [0, 180).
    """
    weight = np.ones(len(normal)) if weight is None else np.asarray(weight, dtype=float)
    total = float(weight.sum())
    if len(normal) == 0 or not total > 0:
        return np.full((2, 2), np.nan), math.nan, math.nan
    tensor = np.einsum("k,ki,kj->ij", weight, normal, normal) / total
    _, half_difference, direction = principal_stress(tensor)  # (F_1 - F_2) / 2
    return tensor, 4.0 * half_difference, direction


@dataclass(frozen=True)
class NetworkObservables:
    """The observables of one state (definitions and signs in the module doc).

    Attributes
    ----------
    area : float
        Averaging volume V [m²].
    stress : ndarray, shape (2, 2)
        Love–Weber stress [N/m], compression positive.
    mean_stress, deviator_stress : float
        p and q [N/m].
    stress_direction : float
        Major principal axis [degrees, 0–180).
    particle_contacts : int
        Particle–particle monomer contacts.
    coordination, mechanical_coordination, rattler_fraction : float
        Z, Z_m and the share of rattlers.
    fabric, force_fabric : ndarray, shape (2, 2)
        F and F^N.
    anisotropy, anisotropy_direction, force_anisotropy, force_anisotropy_direction : float
    normal_force_ratio : ndarray, shape (K,)
        ``N / ⟨N⟩`` of the K particle–particle contacts.
    """

    area: float
    stress: np.ndarray
    mean_stress: float
    deviator_stress: float
    stress_direction: float
    particle_contacts: int
    coordination: float
    mechanical_coordination: float
    rattler_fraction: float
    fabric: np.ndarray
    anisotropy: float
    anisotropy_direction: float
    force_fabric: np.ndarray
    force_anisotropy: float
    force_anisotropy_direction: float
    normal_force_ratio: np.ndarray

    def columns(self) -> dict:
        """The CSV columns (names as documented in ``docs/biaxial.md``)."""
        return {
            "sxx": float(self.stress[0, 0]),
            "syy": float(self.stress[1, 1]),
            "sxy": float(0.5 * (self.stress[0, 1] + self.stress[1, 0])),
            "p": self.mean_stress,
            "q": self.deviator_stress,
            "stress_direction": self.stress_direction,
            "particle_contacts": self.particle_contacts,
            "Z": self.coordination,
            "Z_m": self.mechanical_coordination,
            "rattler_fraction": self.rattler_fraction,
            "fabric_a": self.anisotropy,
            "fabric_direction": self.anisotropy_direction,
            "force_fabric_a": self.force_anisotropy,
            "force_fabric_direction": self.force_anisotropy_direction,
        }


def network_observables(network: ContactNetwork, area: float) -> NetworkObservables:
    """All observables of ``network`` with the averaging area ``area`` [m²]."""
    stress = love_weber_stress(network, area)
    mean, deviator, direction = principal_stress(stress)
    between = network.between_particles
    normal, normal_force = network.normal[between], network.normal_force[between]
    fabric_tensor, anisotropy, anisotropy_direction = fabric(normal)
    force_tensor, force_anisotropy, force_direction = fabric(normal, normal_force)
    mean_force = float(normal_force.mean()) if len(normal_force) else math.nan
    ratio = normal_force / mean_force if mean_force > 0 else np.zeros(0)
    return NetworkObservables(
        float(area), stress, mean, deviator, direction, int(between.sum()), *coordination(network),
        fabric_tensor, anisotropy, anisotropy_direction, force_tensor, force_anisotropy, force_direction, ratio,
    )


def observe(simulation, area: float) -> NetworkObservables:
    """Observables of ``simulation`` now, averaged over ``area`` [m²] (any scene).

    Examples
    --------
    >>> observables = observe(simulation, area=width * height)   # doctest: +SKIP
    >>> observables.stress, observables.coordination             # doctest: +SKIP
    """
    return network_observables(contact_network(simulation), area)
