"""Observables of the contact network with known answers: a stack of two squares pressed
between two walls, rotated; coordination with a rattler; the Love–Weber identity on a pile."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refdem.observables import contact_network, coordination, fabric, love_weber_stress, observe
from refdem.scene import Scene
from refdem.simulation import Simulation

SIDE = 0.01
OVERLAP = 2.0e-4
YOUNGS_MODULUS = 1.0e7


def rotate(point, angle):
    cosine, sine = math.cos(angle), math.sin(angle)
    return [cosine * point[0] - sine * point[1], sine * point[0] + cosine * point[1]]


def stacked_squares(angle=0.0, loose_square=False) -> Scene:
    """Floor (top face y = 0), square A, square B, lid; each neighbour pair overlaps by
    ``OVERLAP`` face-on; the whole set rotated by ``angle`` about the origin."""
    s, d = SIDE, OVERLAP
    thickness = 2 * s
    layout = [
        ("floor", [4 * s, thickness], [0.0, -thickness / 2], "fixed", True),
        ("a", [s, s], [0.0, s / 2 - d], "free", False),
        ("b", [s, s], [0.0, 3 * s / 2 - 2 * d], "free", False),
        ("lid", [4 * s, thickness], [0.0, 2 * s - 3 * d + thickness / 2], "fixed", True),
    ]
    if loose_square:
        layout.append(("loose", [s, s], [3 * s, 5 * s], "free", False))
    bodies = [{"name": name, "shape": {"rectangle": size}, "position": rotate(centre, angle), "angle": angle,
               "kind": kind, "wall": wall} for name, size, centre, kind, wall in layout]
    return Scene.from_dict({
        "effects": ["normal_elastic", "walls"],
        "parameters": {"youngs_modulus": YOUNGS_MODULUS, "density": 2640.0},
        "bodies": bodies,
    })


def test_love_weber_stress_of_two_squares_between_walls():
    # Contact law (docs/model.md, contact law): F = Y A / l with A = s d. Between the squares
    # the lever arms are (s - d)/2 each, so l = s - d and the branch vector (centre to
    # centre) is s - d long: F ℓ = Y s d. At a wall l = 4 |r| = 2 (s - d) and ℓ runs from the
    # square's centre to the overlap centroid, (s - d)/2: F ℓ = Y s d / 4 for each wall.
    # Hence V σ_yy = Y s d (1 + 2/4), and nothing acts along x.
    area = 2.5 * SIDE ** 2
    expected = 1.5 * YOUNGS_MODULUS * SIDE * OVERLAP / area
    stress = love_weber_stress(contact_network(Simulation(stacked_squares())), area)
    np.testing.assert_allclose(stress, [[0.0, 0.0], [0.0, expected]], rtol=1e-10, atol=1e-10 * expected)


@pytest.mark.parametrize("angle", [0.3, -1.1])
def test_the_stress_of_the_rotated_stack_is_the_rotated_tensor(angle):
    area = 2.5 * SIDE ** 2
    value = 1.5 * YOUNGS_MODULUS * SIDE * OVERLAP / area
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    expected = rotation @ np.diag([0.0, value]) @ rotation.T
    observables = observe(Simulation(stacked_squares(angle)), area)
    np.testing.assert_allclose(observables.stress, expected, atol=1e-9 * value)
    assert observables.mean_stress == pytest.approx(value / 2, rel=1e-9)
    assert observables.deviator_stress == pytest.approx(value / 2, rel=1e-9)
    assert observables.stress_direction == pytest.approx((90.0 + math.degrees(angle)) % 180.0, abs=1e-7)


def test_coordination_counts_walls_and_removes_the_rattler():
    network = contact_network(Simulation(stacked_squares(loose_square=True)))
    coordination_number, mechanical, rattlers = coordination(network)
    # a and b touch one wall and each other (z = 2 each); the loose square touches nothing
    assert coordination_number == pytest.approx(4 / 3, rel=1e-15)
    assert mechanical == 2.0
    assert rattlers == pytest.approx(1 / 3, rel=1e-15)


def test_rattlers_are_removed_repeatedly():
    # a chain wall-a-b-c: c has one contact (rattler); then b has only a, and a only the wall
    s, d = SIDE, OVERLAP
    bodies = [{"name": "floor", "shape": {"rectangle": [4 * s, 2 * s]}, "position": [0.0, -s], "kind": "fixed",
               "wall": True}]
    bodies += [{"name": f"p{index}", "shape": {"rectangle": [s, s]}, "position": [0.0, s / 2 + index * (s - d) - d]}
               for index in range(3)]
    scene = Scene.from_dict({"effects": ["normal_elastic", "walls"], "parameters": {"youngs_modulus": 1e7},
                             "bodies": bodies})
    coordination_number, mechanical, rattlers = coordination(contact_network(Simulation(scene)))
    assert coordination_number == pytest.approx(5 / 3, rel=1e-15)  # z = 2, 2, 1
    assert math.isnan(mechanical)
    assert rattlers == 1.0


def test_fabric_of_the_stack_is_one_vertical_normal():
    observables = observe(Simulation(stacked_squares(0.3)), 1.0)
    normal = np.array([-math.sin(0.3), math.cos(0.3)])
    np.testing.assert_allclose(observables.fabric, np.outer(normal, normal), atol=1e-12)
    assert observables.anisotropy == pytest.approx(2.0, rel=1e-12)
    assert observables.anisotropy_direction == pytest.approx(90.0 + math.degrees(0.3), abs=1e-8)
    assert observables.particle_contacts == 1
    np.testing.assert_allclose(observables.normal_force_ratio, [1.0], rtol=1e-15)


def test_isotropic_normals_have_no_anisotropy():
    angles = np.linspace(0.0, np.pi, 12, endpoint=False)
    tensor, anisotropy, _ = fabric(np.column_stack([np.cos(angles), np.sin(angles)]))
    np.testing.assert_allclose(tensor, 0.5 * np.eye(2), atol=1e-15)
    assert anisotropy == pytest.approx(0.0, abs=1e-14)


def test_force_weighted_fabric_weights_each_normal_by_its_force():
    normal = np.array([[1.0, 0.0], [0.0, 1.0]])
    tensor, anisotropy, direction = fabric(normal, np.array([3.0, 1.0]))
    np.testing.assert_allclose(tensor, np.diag([0.75, 0.25]), rtol=1e-15)
    assert anisotropy == pytest.approx(1.0, rel=1e-15) and direction == pytest.approx(0.0, abs=1e-12)


def test_love_weber_stress_equals_the_boundary_moment_plus_the_body_forces():
    # Summing the moment of the contact forces over every particle, the particle-particle
    # points cancel: V σ = Σ_wall contacts F_wall ⊗ x_c + Σ_p m_p (a_p - g) ⊗ x_p, with F_wall
    # the force on the wall. Three dodecagons set up overlapping the floor, the side walls,
    # each other and a two-monomer cluster, 20 steps in (gravity, damping, friction): far
    # from equilibrium; the cluster's branch vectors start at its centre of mass.
    from refdem.verification.core import body, scene

    bodies = [body(f"p{index}", {"dodecagon": [0.0055, 0.0045]}, (0.0105 * index, 0.0044)) for index in range(3)]
    square = [[0.0, 0.0], [0.008, 0.0], [0.008, 0.008], [0.0, 0.008]]
    bodies.append(body("cluster", {"monomers": [square, [[x + 0.008, y] for x, y in square]]}, (0.0105, 0.0127),
                       angle=0.05))
    bodies += [body("floor", {"rectangle": [0.1, 0.02]}, (0.01, -0.01), kind="fixed", wall=True),
               body("left", {"rectangle": [0.02, 0.1]}, (-0.0154, 0.05), kind="fixed", wall=True),
               body("right", {"rectangle": [0.02, 0.1]}, (0.0363, 0.05), kind="fixed", wall=True)]
    simulation = Simulation(scene(bodies, ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
                                  damping=0.3, friction=0.6))
    simulation.run(steps=20)
    network = contact_network(simulation)
    assert network.between_particles.sum() >= 3 and (~network.between_particles).sum() >= 2
    assert 3 in network.body_p or 3 in network.body_q  # the cluster touches
    assert np.abs(network.tangential_force).max() > 0  # friction springs have built up
    wall_p = ~network.is_particle[network.body_p]
    wall_q = ~network.is_particle[network.body_q]
    force_on_wall = np.where(wall_q[:, None], network.force, -network.force)[wall_p | wall_q]
    boundary = np.einsum("ci,cj->ij", force_on_wall, network.point[wall_p | wall_q])
    particles = network.is_particle
    body_forces = np.einsum("p,pi,pj->ij", network.mass[particles],
                            network.acceleration[particles] - network.gravity, network.position[particles])
    stress = love_weber_stress(network, 1.0)
    scale = np.abs(stress).max()
    np.testing.assert_allclose(stress, boundary + body_forces, atol=1e-11 * scale)
