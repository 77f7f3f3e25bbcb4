"""The chord-midpoint force point of an overlap without a chord is the overlap centroid
(docs/model.md#overlap-geometry, force point).

A monomer inside another has no chord (the kernels then give a zero chord midpoint); its force
must act at the overlap centroid, in the vectorised and in the compiled engine, so that the
torque about each body's centre of mass is r × f with r from the centroid. The contained
monomer belongs to a two-monomer cluster whose centre of mass lies outside the overlap, so
that the characteristic length of paper eq. (1) stays finite.
"""

from __future__ import annotations

import numpy as np
import pytest

from refdem.compiled.engine import CompiledEngine
from refdem.contact_memory import ContactMemory
from refdem.detection import detect_vectorized
from refdem.forces import contact_forces
from refdem.kinematics import cross, world_points, world_polygons
from refdem.model import build_model
from refdem.scene import Scene

HOST_SIDE = 0.03
GUEST_SIDE = 0.004


def containment_scene() -> Scene:
    """A square P (0.3, 0.2) and a cluster Q of two small squares 2.6 cm apart: the left one
    lies inside P, the right one outside."""
    return Scene.from_dict({
        "effects": ["normal_elastic", "normal_damping", "friction"],
        "parameters": {"force_point": "chord_midpoint", "max_overlap_fraction": 0.99},
        "bodies": [
            {"name": "host", "shape": {"rectangle": [HOST_SIDE, HOST_SIDE]}, "position": [0.3, 0.2],
             "velocity": [0.01, 0.0]},
            {"name": "cluster", "shape": {"monomers": [
                [[x - 0.5 * GUEST_SIDE, -0.5 * GUEST_SIDE], [x + 0.5 * GUEST_SIDE, -0.5 * GUEST_SIDE],
                 [x + 0.5 * GUEST_SIDE, 0.5 * GUEST_SIDE], [x - 0.5 * GUEST_SIDE, 0.5 * GUEST_SIDE]]
                for x in (-0.013, 0.013)]},
             "position": [0.305, 0.203], "velocity": [0.0, 0.02], "angular_velocity": 1.5},
        ],
    })


def state_of(model):
    scene = model.scene
    position = np.array([body.position for body in scene.bodies])
    angle = np.array([body.angle for body in scene.bodies])
    velocity = np.array([body.velocity for body in scene.bodies])
    angular_velocity = np.array([body.angular_velocity for body in scene.bodies])
    return position, angle, velocity, angular_velocity


def vectorized_evaluation(model):
    position, angle, velocity, angular_velocity = state_of(model)
    world = world_polygons(model.body_frame, model.monomer_body, position, angle)
    centroid = world_points(model.monomer_centroid, model.monomer_body, position, angle)
    contacts = detect_vectorized(world, centroid, model.monomer_body, model.is_free, True)
    spring = np.zeros(contacts.count)
    result = contact_forces(model, contacts, (position, velocity, angular_velocity), centroid, spring, spring)
    return contacts, result


def compiled_evaluation(model):
    _, _, contacts, result, _ = CompiledEngine(model).evaluate(*state_of(model), ContactMemory.empty())
    return contacts, result


@pytest.mark.parametrize("evaluate", [vectorized_evaluation, compiled_evaluation], ids=["vectorized", "compiled"])
def test_a_contained_monomer_is_pushed_at_the_overlap_centroid(evaluate):
    model = build_model(containment_scene())
    position = state_of(model)[0]
    contacts, result = evaluate(model)
    assert contacts.count == 1  # the guest inside the host; the other guest is outside
    np.testing.assert_array_equal(contacts.chord_midpoint[0], [0.0, 0.0])  # the kernels' convention
    guest_centre = position[1] + [-0.013, 0.0]
    np.testing.assert_allclose(contacts.centroid[0], guest_centre, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(result.point[0], contacts.centroid[0])
    force = result.force[0]
    assert np.hypot(*force) > 0 and result.tangential_force[0] != 0  # normal and friction act
    point = result.point[0]
    torque_host = -cross(point - position[0], force)
    torque_guest = cross(point - position[1], force)
    np.testing.assert_allclose(result.body_torque, [torque_host, torque_guest], rtol=1e-12)
    # at the world origin the torque about the host's centre would differ by -(-x_P) × f
    assert abs(torque_host - (-cross(-position[0], force))) > 1e-3 * abs(torque_host)
