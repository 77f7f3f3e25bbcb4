"""One time step of the compiled engine: the step of :mod:`refdem.simulation`, in one call.

``advance`` runs the whole step of ``docs/model.md#time-integration`` inside compiled code:
Gear predictor, kinematic walls, world monomers, broad phase, overlaps, the contact law,
accelerations, Gear corrector, energy-ledger powers and the pressure servo (paper eqs. 4–5);
``advance_steps`` runs many of them in one call, with the energy ledger's trapezoidal sums.
The Python side (:mod:`refdem.compiled.engine`) only packs the state into arrays and back,
so the rest of the program sees the same :class:`~refdem.state.State` whatever engine ran.

What the step does is named in two records that numba passes as typed tuples:
:class:`Switches` (which terms run; a term whose switch is off is never evaluated) and
:class:`Parameters` (the law's and the step's numbers).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import prange

from refdem.compiled import law
from refdem.compiled.broad_phase import current_neighbour_list
from refdem.compiled.jit import compiled
from refdem.compiled.overlap import RESULT_FIELDS, disc_around_mean, overlap_range, work_buffer

class Switches(NamedTuple):
    """Which parts of the step run (bool each)."""

    contacts: bool
    """The scene lists a contact effect."""
    normal_damping: bool
    friction: bool
    exact_area_rate: bool
    """The damping's area rate from the area gradient, not a backward difference."""
    chord_midpoint: bool
    """Force point: the chord midpoint (else the overlap's centroid)."""
    monomer_length: bool
    """Characteristic length from the monomers' centres (else the clusters')."""
    memory: bool
    """Contact springs and areas are kept from step to step."""
    gravity: bool
    pressure_servo: bool
    threaded: bool
    """More than one thread shares the overlaps (:func:`refdem.compiled.engine.set_threads`)."""


class Parameters(NamedTuple):
    """The numbers of the law and of the step (float each)."""

    youngs_modulus: float
    """Y [N/m]."""
    damping: float
    """γ of the normal damping."""
    friction: float
    """μ."""
    tangential_stiffness: float
    """k_t [N/m]."""
    tangential_damping: float
    """η_t."""
    dt: float
    """[s]."""
    damping_cap: float
    """NaN for none."""
    gravity_x: float
    gravity_y: float
    """[m/s²]."""
    servo_mass: float
    """M of the pressure servo [kg] (paper eq. 5)."""
    max_overlap_fraction: float
    """The runaway-overlap guard: largest overlap area over the smaller monomer's area."""


#: ``advance`` status codes.
STATUS_OK, STATUS_NOT_FINITE, STATUS_RUNAWAY_OVERLAP = 0, 1, 2


@compiled
def world_geometry(frame_x, frame_y, vertex_count, monomer_body, position, angle):
    """World vertices ``X_b + R(phi_b) v`` of all monomers, each (M, n_max) [m], with their
    bounding boxes (lower, upper (M, 2)) and discs (centre (M, 2), radius (M,)).

    ``frame_x``, ``frame_y`` (M, n_max) are the body-frame vertices, one monomer per row, so
    that the overlap kernel reads each polygon from contiguous memory. The box and the vertex
    sums of the disc's centre are taken in the loop that places the vertices, and the cosine
    and sine of each body's angle once for all its monomers (measured on the paper cells:
    1.28 × faster than a box and a disc taken in passes of their own, and 0.22 instead of
    0.31 ms per step for a four-monomer cluster cell); the arrays are those of
    :func:`refdem.compiled.broad_phase.bounding_boxes` and
    :func:`refdem.compiled.overlap.bounding_discs`, bit for bit.
    """
    monomers, rows = frame_x.shape
    cosines = np.empty(len(angle))
    sines = np.empty(len(angle))
    for body in range(len(angle)):
        cosines[body] = np.cos(angle[body])
        sines[body] = np.sin(angle[body])
    x = np.empty((monomers, rows))
    y = np.empty((monomers, rows))
    lower = np.empty((monomers, 2))
    upper = np.empty((monomers, 2))
    centre = np.empty((monomers, 2))
    radius = np.empty(monomers)
    for monomer in range(monomers):
        body = monomer_body[monomer]
        cosine = cosines[body]
        sine = sines[body]
        count = vertex_count[monomer]
        low_x = low_y = np.inf
        high_x = high_y = -np.inf
        sum_x = 0.0
        sum_y = 0.0
        for row in range(rows):
            vertex_x = position[body, 0] + cosine * frame_x[monomer, row] - sine * frame_y[monomer, row]
            vertex_y = position[body, 1] + sine * frame_x[monomer, row] + cosine * frame_y[monomer, row]
            x[monomer, row] = vertex_x
            y[monomer, row] = vertex_y
            if row < count:
                low_x = min(low_x, vertex_x)
                high_x = max(high_x, vertex_x)
                low_y = min(low_y, vertex_y)
                high_y = max(high_y, vertex_y)
                sum_x += vertex_x
                sum_y += vertex_y
        lower[monomer, 0] = low_x
        lower[monomer, 1] = low_y
        upper[monomer, 0] = high_x
        upper[monomer, 1] = high_y
        disc_around_mean(x, y, vertex_count, monomer, sum_x, sum_y, centre, radius)
    return x, y, lower, upper, centre, radius


OVERLAP_CHUNK = 256
"""Candidate pairs per chunk of :func:`overlap_candidates` (one work buffer each)."""

PARALLEL_MINIMUM_CHUNKS = 4
"""Fewer chunks than this run on the calling thread: waking a sleeping thread costs tens of
microseconds, more than a few hundred pairs take on one."""


@compiled(parallel=True)
def _overlap_chunks(x, y, lower, upper, vertex_count, first, second, need_midpoint, centre, radius, rows, touching,
                    hints):
    """:func:`overlap_candidates` on the threads: fixed chunks of ``OVERLAP_CHUNK`` pairs.

    This is the step's one parallel region: the caller allocates the outputs and the bounding
    discs, since every array operation in a parallel function would be a region of its own.
    """
    pairs = len(first)
    for block in prange((pairs + OVERLAP_CHUNK - 1) // OVERLAP_CHUNK):
        overlap_range(x, y, lower, upper, vertex_count, first, second, need_midpoint, centre, radius, rows, touching,
                      hints, work_buffer(x.shape[1]), block * OVERLAP_CHUNK, min(pairs, (block + 1) * OVERLAP_CHUNK))


@compiled
def overlap_candidates(x, y, lower, upper, vertex_count, first, second, need_midpoint, centre, radius, rows,
                       touching, hints, threaded):
    """Overlaps of all candidate pairs, written to ``rows`` (K, RESULT_FIELDS) and ``touching`` (K,);
    ``hints`` (K, HINT_FIELDS) are the pairs' hints, read and written
    (:func:`refdem.compiled.overlap.pair_overlap`).

    The pairs are independent and each is computed alone, so the results do not depend on how
    the pairs are shared: with ``threaded`` and from ``PARALLEL_MINIMUM_CHUNKS`` chunks on, the
    threads (``numba.set_num_threads``) share them; otherwise they run on the calling thread.
    ``centre`` (M, 2) and ``radius`` (M,) are the bounding discs of the monomers.
    """
    pairs = len(first)
    if threaded and pairs >= PARALLEL_MINIMUM_CHUNKS * OVERLAP_CHUNK:
        _overlap_chunks(x, y, lower, upper, vertex_count, first, second, need_midpoint, centre, radius, rows, touching,
                        hints)
    else:
        overlap_range(x, y, lower, upper, vertex_count, first, second, need_midpoint, centre, radius, rows, touching,
                      hints, work_buffer(x.shape[1]), 0, pairs)


@compiled
def evaluate(position, angle, velocity, angular_velocity, memory_keys, memory_spring, memory_area,
             neighbour_list, frame_x, frame_y, vertex_count, monomer_body, monomer_centroid, monomer_area,
             mass, is_free, is_wall, parameters, switches):
    """Contact forces at a (predicted) state.

    ``neighbour_list`` is the tuple (first, second, widened lower, widened upper, hints) of
    :func:`refdem.compiled.broad_phase.current_neighbour_list` (empty arrays: none yet).
    Every pair of the list goes to the overlap kernel, whose box test rejects the pairs whose
    current boxes do not overlap, so the contacts are those of the cell list's candidate pairs;
    the kernel updates the hints in place (:func:`refdem.compiled.overlap.pair_overlap`).

    Returns
    -------
    body_force : ndarray, shape (B, 2); body_torque : ndarray, shape (B,)
    first, second : ndarray of int64, shape (C,)
        Contacts (monomer pairs with positive overlap), sorted.
    overlap : ndarray, shape (C, RESULT_FIELDS)
        Rows of :func:`refdem.compiled.overlap.pair_overlap`.
    point : ndarray, shape (C, 2)
        Force points.
    elastic, damping, tangential, spring : ndarray, shape (C,)
        Force terms and updated springs (see :func:`refdem.compiled.law.contact_forces`).
    worst_ratio : float
        Largest overlap area relative to the smaller monomer of its pair.
    worst : int
        Its contact (-1 without contacts).
    neighbour_list : tuple
        The neighbour list for the next evaluation.
    """
    bodies = len(mass)
    body_force = np.zeros((bodies, 2))
    body_torque = np.zeros(bodies)
    empty = np.zeros(0)
    if not switches.contacts:
        return (body_force, body_torque, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64),
                np.zeros((0, RESULT_FIELDS)), np.zeros((0, 2)), empty, empty, empty, empty, 0.0, -1, neighbour_list)
    need_midpoint = switches.chord_midpoint
    x, y, lower, upper, centre, radius = world_geometry(frame_x, frame_y, vertex_count, monomer_body, position, angle)
    list_first, list_second, list_lower, list_upper, list_hints = current_neighbour_list(
        lower, upper, monomer_body, is_free, neighbour_list[0], neighbour_list[1], neighbour_list[2],
        neighbour_list[3], neighbour_list[4])
    rows = np.empty((len(list_first), RESULT_FIELDS))
    touching = np.empty(len(list_first), dtype=np.bool_)
    overlap_candidates(x, y, lower, upper, vertex_count, list_first, list_second, need_midpoint, centre,
                       radius, rows, touching, list_hints, switches.threaded)
    chosen = np.flatnonzero(touching)
    contacts = len(chosen)
    first = list_first[chosen]
    second = list_second[chosen]
    overlap = rows[chosen]
    body_p = monomer_body[first]
    body_q = monomer_body[second]
    point = np.empty((contacts, 2))
    reference_p = np.empty((contacts, 2))
    reference_q = np.empty((contacts, 2))
    for index in range(contacts):
        # the chord midpoint, or the centroid when the overlap has none (containment)
        chord = need_midpoint and law.has_chord(overlap[index, 5], overlap[index, 6], overlap[index, 0])
        offset = 8 if chord else 1
        point[index, 0] = overlap[index, offset]
        point[index, 1] = overlap[index, offset + 1]
        for side in range(2):
            monomer = first[index] if side == 0 else second[index]
            body = body_p[index] if side == 0 else body_q[index]
            reference = reference_p if side == 0 else reference_q
            if switches.monomer_length:
                cosine = np.cos(angle[body])
                sine = np.sin(angle[body])
                reference[index, 0] = (position[body, 0] + cosine * monomer_centroid[monomer, 0]
                                       - sine * monomer_centroid[monomer, 1])
                reference[index, 1] = (position[body, 1] + sine * monomer_centroid[monomer, 0]
                                       + cosine * monomer_centroid[monomer, 1])
            else:
                reference[index, 0] = position[body, 0]
                reference[index, 1] = position[body, 1]

    spring = np.zeros(contacts)
    previous_area = np.zeros(contacts)
    if switches.memory:
        monomers = len(monomer_body)
        cursor = 0
        for index in range(contacts):
            key = first[index] * monomers + second[index]
            while cursor < len(memory_keys) and memory_keys[cursor] < key:
                cursor += 1
            if cursor < len(memory_keys) and memory_keys[cursor] == key:
                spring[index] = memory_spring[cursor]
                previous_area[index] = memory_area[cursor]

    elastic, damping, tangential, spring = law.contact_forces(
        body_p, body_q, overlap[:, 0], overlap[:, 3:5], overlap[:, 5:7], overlap[:, 7], point,
        reference_p, reference_q, spring, previous_area, position, velocity, angular_velocity, mass, is_wall,
        parameters, switches, body_force, body_torque,
    )
    worst_ratio = 0.0
    worst = -1
    for index in range(contacts):
        ratio = overlap[index, 0] / min(monomer_area[first[index]], monomer_area[second[index]])
        if ratio > worst_ratio:
            worst_ratio = ratio
            worst = index
    return (body_force, body_torque, first, second, overlap, point, elastic, damping, tangential, spring,
            worst_ratio, worst, (list_first, list_second, list_lower, list_upper, list_hints))


@compiled
def _pose_from_nordsieck(nordsieck, free, dt, position, angle, velocity, angular_velocity):
    """Write the free bodies' pose and velocities from rows 0 and 1 of ``nordsieck`` (in place)."""
    for index in range(len(free)):
        body = free[index]
        position[body, 0] = nordsieck[0, index, 0]
        position[body, 1] = nordsieck[0, index, 1]
        angle[body] = nordsieck[0, index, 2]
        velocity[body, 0] = nordsieck[1, index, 0] / dt
        velocity[body, 1] = nordsieck[1, index, 1] / dt
        angular_velocity[body] = nordsieck[1, index, 2] / dt


@compiled
def _all_finite(position, angle, velocity, angular_velocity):
    for body in range(len(angle)):
        if not (np.isfinite(position[body, 0]) and np.isfinite(position[body, 1]) and np.isfinite(angle[body])
                and np.isfinite(velocity[body, 0]) and np.isfinite(velocity[body, 1])
                and np.isfinite(angular_velocity[body])):
            return False
    return True


@compiled
def _body_contact_count(first, second, monomer_body, is_free):
    """Distinct pairs of free bodies in contact (monomers of a body are consecutive)."""
    marker = np.full(len(is_free), -1, dtype=np.int64)
    count = 0
    for index in range(len(first)):
        body_p = monomer_body[first[index]]
        body_q = monomer_body[second[index]]
        if is_free[body_p] and is_free[body_q] and marker[body_q] != body_p:
            marker[body_q] = body_p
            count += 1
    return count


@compiled
def _predicted(nordsieck, pascal):
    """The Gear predictor: ``pascal`` (values, values) applied to every Nordsieck vector."""
    values, free_count, _ = nordsieck.shape
    predicted = np.zeros_like(nordsieck)
    for row in range(values):
        for column in range(row, values):
            factor = pascal[row, column]
            if factor != 0.0:
                for body in range(free_count):
                    for axis in range(3):
                        predicted[row, body, axis] += factor * nordsieck[column, body, axis]
    return predicted


@compiled
def _corrected(predicted, body_force, body_torque, free, mass, inertia, corrector, parameters, switches):
    """The Gear corrector: the Nordsieck vectors after the accelerations of the forces
    (and gravity) replace the predicted ones (``docs/model.md#time-integration``)."""
    half_step_squared = 0.5 * parameters.dt * parameters.dt
    values = predicted.shape[0]
    corrected = predicted.copy()
    for index in range(len(free)):
        body = free[index]
        acceleration_x = body_force[body, 0] / mass[body]
        acceleration_y = body_force[body, 1] / mass[body]
        if switches.gravity:
            acceleration_x += parameters.gravity_x
            acceleration_y += parameters.gravity_y
        accelerations = (acceleration_x, acceleration_y, body_torque[body] / inertia[body])
        for axis in range(3):
            delta = accelerations[axis] * half_step_squared - predicted[2, index, axis]
            for row in range(values):
                corrected[row, index, axis] = predicted[row, index, axis] + corrector[row] * delta
    return corrected


@compiled
def _ledger_powers(first, second, monomer_body, overlap, point, elastic, damping, tangential, position, velocity,
                   angular_velocity, body_force, body_torque, is_free):
    """The four powers of the energy ledger [W] at the corrected state: elastic, damping and
    tangential forces on the relative velocity at the force point, and the contact forces on
    the non-free bodies (``docs/model.md#energy-ledger``)."""
    power = np.zeros(4)
    for index in range(len(first)):
        p, q = monomer_body[first[index]], monomer_body[second[index]]
        normal_x, normal_y = overlap[index, 3], overlap[index, 4]
        difference_x = (velocity[q, 0] - angular_velocity[q] * (point[index, 1] - position[q, 1])
                        - (velocity[p, 0] - angular_velocity[p] * (point[index, 1] - position[p, 1])))
        difference_y = (velocity[q, 1] + angular_velocity[q] * (point[index, 0] - position[q, 0])
                        - (velocity[p, 1] + angular_velocity[p] * (point[index, 0] - position[p, 0])))
        normal_velocity = normal_x * difference_x + normal_y * difference_y
        power[0] += elastic[index] * normal_velocity
        power[1] += damping[index] * normal_velocity
        power[2] += tangential[index] * (-normal_y * difference_x + normal_x * difference_y)
    for body in range(len(is_free)):
        if not is_free[body]:
            power[3] += (body_force[body, 0] * velocity[body, 0] + body_force[body, 1] * velocity[body, 1]
                         + body_torque[body] * angular_velocity[body])
    return power


@compiled
def _servo_gap(axis_x, axis_y, bodies, position, angle, frame_x, frame_y, vertex_count, monomer_offsets):
    """The free length between the two bodies ``bodies`` (2,) along the axis (e.g. the lid's
    length between the side walls) [m]: their vertices projected on it, the gap between the
    two extents (negative when they overlap)."""
    extents = np.empty((2, 2))
    for side in range(2):
        body = bodies[side]
        cosine = np.cos(angle[body])
        sine = np.sin(angle[body])
        lowest = np.inf
        highest = -np.inf
        for monomer in range(monomer_offsets[body], monomer_offsets[body + 1]):
            for row in range(vertex_count[monomer]):
                world_x = position[body, 0] + cosine * frame_x[monomer, row] - sine * frame_y[monomer, row]
                world_y = position[body, 1] + sine * frame_x[monomer, row] + cosine * frame_y[monomer, row]
                projection = world_x * axis_x + world_y * axis_y
                lowest = min(lowest, projection)
                highest = max(highest, projection)
        extents[side, 0] = lowest
        extents[side, 1] = highest
    if extents[0, 0] < extents[1, 0]:
        return extents[1, 0] - extents[0, 1]
    return extents[0, 0] - extents[1, 1]


@compiled
def _servo_step(servo_speed, servo_body, servo_pressure, servo_direction, servo_gap_bodies, body_force, position,
                angle, velocity, frame_x, frame_y, vertex_count, monomer_offsets, parameters):
    """The pressure servo (paper eqs. 4–5): every servo wall's new speed along its inward
    direction, ``dt / M · (σ3 · gap + load)``, and the wall moved by it (in place); returns
    the new speeds (S,)."""
    dt = parameters.dt
    new_servo_speed = servo_speed.copy()
    for index in range(len(servo_body)):
        gap = _servo_gap(-servo_direction[index, 1], servo_direction[index, 0], servo_gap_bodies[index], position,
                         angle, frame_x, frame_y, vertex_count, monomer_offsets)
        body = servo_body[index]
        load = body_force[body, 0] * servo_direction[index, 0] + body_force[body, 1] * servo_direction[index, 1]
        new_servo_speed[index] = dt / parameters.servo_mass * (servo_pressure[index] * max(gap, 0.0) + load)
    for index in range(len(servo_body)):
        body = servo_body[index]
        position[body, 0] += new_servo_speed[index] * dt * servo_direction[index, 0]
        position[body, 1] += new_servo_speed[index] * dt * servo_direction[index, 1]
        velocity[body, 0] = new_servo_speed[index] * servo_direction[index, 0]
        velocity[body, 1] = new_servo_speed[index] * servo_direction[index, 1]
    return new_servo_speed


@compiled
def advance(position, angle, velocity, angular_velocity, nordsieck, memory_keys, memory_spring, memory_area,
            neighbour_list, servo_speed, frame_x, frame_y, vertex_count, monomer_body, monomer_centroid, monomer_area,
            monomer_offsets, mass, inertia, is_free, is_wall, free, driven, pascal, corrector, servo_body,
            servo_pressure, servo_direction, servo_gap_bodies, parameters, switches):
    """One time step from the state at step k to step k + 1.

    Parameters
    ----------
    position, velocity : ndarray, shape (B, 2); angle, angular_velocity : ndarray, shape (B,)
    nordsieck : ndarray, shape (values, F, 3)
        Scaled Nordsieck vectors of the free bodies (x, y, angle).
    memory_keys, memory_spring, memory_area : ndarray, shape (K,)
        Contact memory of the previous step (keys ``first * M + second``, sorted).
    neighbour_list : tuple
        The broad phase's neighbour list (see :func:`evaluate`).
    servo_speed : ndarray, shape (S,)
    frame_x, frame_y : ndarray, shape (M, n_max)
        Body-frame monomer vertices, one monomer per row; ``vertex_count`` (M,), ``monomer_body`` (M,),
        ``monomer_centroid`` (M, 2), ``monomer_area`` (M,), ``monomer_offsets`` (B + 1,).
    mass, inertia : ndarray, shape (B,); is_free, is_wall : bool (B,)
    free, driven : ndarray of int64
    pascal : ndarray, shape (values, values); corrector : ndarray, shape (values,)
    servo_body : int64 (S,); servo_pressure : (S,); servo_direction : (S, 2);
    servo_gap_bodies : int64 (S, 2)
    parameters : Parameters
    switches : Switches

    Returns
    -------
    tuple
        status, new position, angle, velocity, angular_velocity, nordsieck, memory keys,
        springs, areas, servo speed, body force, contact count, body-contact count, the four
        ledger powers [W], the worst overlap ratio and the monomers of that contact, the
        neighbour list for the next step.
    """
    dt = parameters.dt
    predicted = _predicted(nordsieck, pascal)
    position = position.copy()
    angle = angle.copy()
    velocity = velocity.copy()
    angular_velocity = angular_velocity.copy()
    _pose_from_nordsieck(predicted, free, dt, position, angle, velocity, angular_velocity)
    for body in driven:
        position[body, 0] += velocity[body, 0] * dt
        position[body, 1] += velocity[body, 1] * dt
        angle[body] += angular_velocity[body] * dt
    if switches.pressure_servo:
        for index in range(len(servo_body)):
            velocity[servo_body[index], 0] = servo_speed[index] * servo_direction[index, 0]
            velocity[servo_body[index], 1] = servo_speed[index] * servo_direction[index, 1]
    no_keys = np.zeros(0, dtype=np.int64)
    if not _all_finite(position, angle, velocity, angular_velocity):
        return (STATUS_NOT_FINITE, position, angle, velocity, angular_velocity, predicted, no_keys, np.zeros(0),
                np.zeros(0), servo_speed, np.zeros((len(mass), 2)), 0, 0, np.zeros(4), 0.0, -1, -1, neighbour_list)

    (body_force, body_torque, first, second, overlap, point, elastic, damping, tangential, spring,
     worst_ratio, worst, neighbour_list) = evaluate(position, angle, velocity, angular_velocity, memory_keys,
                                                    memory_spring, memory_area, neighbour_list, frame_x, frame_y,
                                                    vertex_count, monomer_body, monomer_centroid, monomer_area, mass,
                                                    is_free, is_wall, parameters, switches)
    worst_first = first[worst] if worst >= 0 else -1
    worst_second = second[worst] if worst >= 0 else -1
    if worst_ratio > parameters.max_overlap_fraction:
        return (STATUS_RUNAWAY_OVERLAP, position, angle, velocity, angular_velocity, predicted, no_keys,
                np.zeros(0), np.zeros(0), servo_speed, body_force, len(first), 0, np.zeros(4), worst_ratio,
                worst_first, worst_second, neighbour_list)

    corrected = _corrected(predicted, body_force, body_torque, free, mass, inertia, corrector, parameters, switches)
    _pose_from_nordsieck(corrected, free, dt, position, angle, velocity, angular_velocity)
    power = _ledger_powers(first, second, monomer_body, overlap, point, elastic, damping, tangential, position,
                           velocity, angular_velocity, body_force, body_torque, is_free)
    new_servo_speed = servo_speed.copy()
    if switches.pressure_servo:
        new_servo_speed = _servo_step(servo_speed, servo_body, servo_pressure, servo_direction, servo_gap_bodies,
                                      body_force, position, angle, velocity, frame_x, frame_y, vertex_count,
                                      monomer_offsets, parameters)

    keys = no_keys
    areas = np.zeros(0)
    if switches.memory:
        keys = first * len(monomer_body) + second
        areas = overlap[:, 0].copy()
    status = STATUS_OK if _all_finite(position, angle, velocity, angular_velocity) else STATUS_NOT_FINITE
    return (status, position, angle, velocity, angular_velocity, corrected, keys, spring, areas, new_servo_speed,
            body_force, len(first), _body_contact_count(first, second, monomer_body, is_free), power, worst_ratio,
            worst_first, worst_second, neighbour_list)


#: Entries of the ledger array of :func:`advance_steps`: the integrated elastic, damping,
#: friction and wall work [J], then the four powers of the last step [W]
#: (:class:`refdem.state.Ledger`).
LEDGER_FIELDS = 8


@compiled
def advance_steps(count, ledger, position, angle, velocity, angular_velocity, nordsieck, memory_keys, memory_spring,
                  memory_area, neighbour_list, servo_speed, frame_x, frame_y, vertex_count, monomer_body,
                  monomer_centroid, monomer_area, monomer_offsets, mass, inertia, is_free, is_wall, free, driven,
                  pascal, corrector, servo_body, servo_pressure, servo_direction, servo_gap_bodies, parameters,
                  switches):
    """Up to ``count`` steps of :func:`advance` in one call, stopping at the first that fails.

    The energy ledger is summed as :meth:`refdem.state.Ledger.advanced` sums it (the same
    operations in the same order), so ``count`` steps here give the bits of ``count`` calls of
    :func:`advance`.

    Parameters
    ----------
    count : int
        Steps to take (at least 1).
    ledger : ndarray, shape (LEDGER_FIELDS,)
        The ledger before the first step (see ``LEDGER_FIELDS``).
    position, ... switches
        As :func:`advance`.

    Returns
    -------
    done : int
        Steps completed: ``count``, or the steps before the one that failed.
    outputs : tuple
        What :func:`advance` returned for the last step taken (the failing one if any).
    ledger : ndarray, shape (LEDGER_FIELDS,)
        The ledger after the ``done`` completed steps.
    """
    ledger = ledger.copy()
    done = 0
    while True:
        outputs = advance(position, angle, velocity, angular_velocity, nordsieck, memory_keys, memory_spring,
                          memory_area, neighbour_list, servo_speed, frame_x, frame_y, vertex_count, monomer_body,
                          monomer_centroid, monomer_area, monomer_offsets, mass, inertia, is_free, is_wall, free,
                          driven, pascal, corrector, servo_body, servo_pressure, servo_direction, servo_gap_bodies,
                          parameters, switches)
        if outputs[0] != STATUS_OK:
            break
        done += 1
        power = outputs[13]
        for term in range(4):
            increment = 0.5 * (ledger[4 + term] + power[term]) * parameters.dt
            ledger[term] = ledger[term] - increment
            ledger[4 + term] = power[term]
        if done == count:
            break
        (_, position, angle, velocity, angular_velocity, nordsieck, memory_keys, memory_spring, memory_area,
         servo_speed) = outputs[:10]
        neighbour_list = outputs[17]
    return done, outputs, ledger
