"""The contact law (docs/model.md#contact-law, paper eqs. 1–3) as pure functions, and Newton's third law of the
forces it produces on random packings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from refdem import contact as law
from refdem.detection import detect_vectorized
from refdem.forces import contact_forces
from refdem.kinematics import cross, world_points, world_polygons
from refdem.scene import Scene
from refdem.simulation import Simulation, SimulationError

from conftest import random_convex_polygon

finite = dict(allow_nan=False, allow_infinity=False)


# ------------------------------------------------------------------ normal force, eqs. (1–3)
@settings(max_examples=300, deadline=None)
@given(
    damping=st.floats(0.0, 5.0),
    area=st.floats(1e-14, 1e-3),
    length=st.floats(1e-5, 1e-1),
    area_rate=st.floats(-10.0, 10.0, **finite),
    mass=st.floats(1e-4, 10.0),
    youngs_modulus=st.floats(1e5, 1e9),
)
def test_the_normal_force_is_never_attractive(damping, area, length, area_rate, mass, youngs_modulus):
    elastic = law.elastic_force(youngs_modulus, area, length)
    dissipative = law.damping_force(damping, mass, youngs_modulus, area_rate, length, elastic)
    normal = law.normal_force(elastic, dissipative)
    assert normal >= 0.0
    # the cutoff only removes attraction: otherwise N is exactly F_el + F_diss
    assert normal == max(elastic + dissipative, 0.0)


@settings(max_examples=100, deadline=None)
@given(
    damping=st.floats(0.0, 5.0),
    area_rate=st.lists(st.floats(-10.0, 10.0, **finite), min_size=1, max_size=20),
)
def test_the_normal_force_broadcasts_and_stays_non_negative_with_the_cap(damping, area_rate):
    area_rate = np.array(area_rate)
    area = np.full(area_rate.shape, 1e-6)
    length = np.full(area_rate.shape, 0.02)
    elastic = law.elastic_force(1.0e7, area, length)
    for cap in (None, 4.0):
        dissipative = law.damping_force(damping, np.full(area_rate.shape, 0.1), 1.0e7, area_rate, length, elastic, cap)
        normal = law.normal_force(elastic, dissipative)
        assert normal.shape == area_rate.shape
        assert np.all(normal >= 0.0)
        if cap is not None:
            assert np.all(dissipative <= cap * elastic)


def test_elastic_force_of_face_to_face_squares_hardens_with_depth():
    side, depth, youngs_modulus = 0.01, 1e-4, 1.0e7
    # two equal squares face to face: the overlap centroid lies (side - depth)/2 from both
    # centres, l = 4 r r/(2 r) = 2 r = side - depth, so F = Y side depth / (side - depth):
    # Y depth (1 + depth/side + ...), 1 % above the linear Y depth at depth/side = 1e-2
    lever = 0.5 * (side - depth)
    length = law.characteristic_length(lever, lever, False, False)
    assert length == pytest.approx(side - depth, rel=1e-15)  # one rounding per operation
    force = law.elastic_force(youngs_modulus, side * depth, length)
    assert force == pytest.approx(youngs_modulus * side * depth / (side - depth), rel=1e-15)
    assert force / (youngs_modulus * depth) - 1.0 == pytest.approx(depth / (side - depth), rel=1e-12)


def test_characteristic_length_general_and_wall_limits():
    lever_p, lever_q = np.array([0.002, 0.004]), np.array([0.006, 0.004])
    general = law.characteristic_length(lever_p, lever_q, np.array([False, False]), np.array([False, False]))
    np.testing.assert_allclose(general, 4 * lever_p * lever_q / (lever_p + lever_q), rtol=1e-15)
    # symmetric in the two bodies
    swapped = law.characteristic_length(lever_q, lever_p, np.array([False, False]), np.array([False, False]))
    np.testing.assert_array_equal(general, swapped)
    # a wall is the r -> infinity limit: l = 4 r_particle, whichever side the wall is on
    assert law.characteristic_length(0.003, 123.0, False, True) == 4 * 0.003
    assert law.characteristic_length(123.0, 0.003, True, False) == 4 * 0.003
    limit = law.characteristic_length(0.003, 1e12, False, False)
    assert limit == pytest.approx(4 * 0.003, rel=1e-11)  # 4 r R/(r + R) = 4 r (1 - r/R + ...)


def test_damping_scales_with_the_square_root_of_reduced_mass_times_modulus():
    mass = law.reduced_mass(0.2, 0.2)
    assert mass == pytest.approx(0.1, rel=1e-15)  # m m/(2m): two roundings
    force = law.damping_force(0.3, mass, 1.0e7, 2e-3, 0.01, 0.0)
    assert force == pytest.approx(0.3 * math.sqrt(0.1 * 1.0e7) * 2e-3 / 0.01, rel=1e-15)


def test_damping_cap_limits_the_dissipative_force_to_a_multiple_of_the_elastic_one():
    elastic = np.array([1.0, 1.0])
    uncapped = law.damping_force(5.0, 1.0, 1.0e7, np.array([1.0, -1.0]), 0.01, elastic)
    capped = law.damping_force(5.0, 1.0, 1.0e7, np.array([1.0, -1.0]), 0.01, elastic, 4.0)
    assert uncapped[0] > 4.0 and capped[0] == 4.0
    assert capped[1] == uncapped[1] < 0.0  # the cap is one-sided; attraction is cut by normal_force


def test_backward_area_rate_is_the_book_difference():
    assert law.backward_area_rate(3e-6, 1e-6, 1e-5) == pytest.approx(0.2, rel=1e-14)


def test_exact_area_rate_is_gradient_dot_translation_plus_moment_times_rotation():
    rate = law.exact_area_rate(0.0, -0.01, 2e-5, 1.0, -0.5, 3.0)
    assert rate == pytest.approx(0.005 + 6e-5, rel=1e-14)


# ------------------------------------------------------------------ Cundall–Strack friction
@settings(max_examples=200, deadline=None)
@given(
    spring=st.floats(-10.0, 10.0, **finite),
    tangential_velocity=st.floats(-5.0, 5.0, **finite),
    normal=st.floats(0.0, 100.0),
    friction=st.floats(0.0, 1.0),
    tangential_damping=st.floats(0.0, 2.0),
)
def test_friction_never_exceeds_the_coulomb_limit(spring, tangential_velocity, normal, friction, tangential_damping):
    new_spring, force = law.friction_force(
        spring, tangential_velocity, normal, friction, 2.0e6, 1e-5, tangential_damping, 0.1
    )
    limit = friction * normal
    assert abs(new_spring) <= limit
    assert abs(force) <= limit


def test_friction_spring_opposes_sliding_and_saturates():
    spring, force = law.friction_force(np.zeros(2), np.array([1e-3, -1e-3]), np.array([100.0, 100.0]), 0.6, 2.0e6, 1e-5)
    # below the limit: xi = -k_t v_t dt exactly
    np.testing.assert_allclose(spring, [-2.0e6 * 1e-3 * 1e-5, 2.0e6 * 1e-3 * 1e-5], rtol=1e-15)
    np.testing.assert_array_equal(spring, force)
    spring, _ = law.friction_force(spring, np.array([10.0, -10.0]), np.array([1.0, 1.0]), 0.6, 2.0e6, 1e-5)
    np.testing.assert_array_equal(spring, [-0.6, 0.6])


# ------------------------------------------------------------------ Newton's third law
def packing_scene(seed: int, body_count: int) -> dict:
    """``body_count`` random convex polygons (size ~1 cm) crowded so that many overlap."""
    generator = np.random.default_rng(seed)
    bodies = []
    for index in range(body_count):
        centre = generator.uniform(-0.006, 0.006, 2)
        polygon = random_convex_polygon(generator, int(generator.integers(3, 10)), 0.01, centre)
        while len(polygon) < 3:
            polygon = random_convex_polygon(generator, 6, 0.01, centre)
        bodies.append({
            "name": f"p{index}",
            "shape": {"polygon": polygon.tolist()},
            "velocity": generator.uniform(-1.0, 1.0, 2).tolist(),
            "angular_velocity": float(generator.uniform(-50.0, 50.0)),
        })
    return {
        "effects": ["normal_elastic", "normal_damping", "friction"],
        "parameters": {"max_overlap_fraction": 0.9},
        "bodies": bodies,
    }


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), body_count=st.integers(3, 8), chord=st.booleans())
def test_contact_forces_sum_to_zero_force_and_zero_torque(seed, body_count, chord):
    data = packing_scene(seed, body_count)
    if chord:
        data["parameters"]["force_point"] = "chord_midpoint"
    try:
        simulation = Simulation(Scene.from_dict(data))
    except SimulationError:
        # a monomer (almost) inside another: the law is singular there (l = 0), and the
        # engine refuses the state; such packings are not this test's subject
        assume(False)
    model, state = simulation.model, simulation.state
    world = world_polygons(model.body_frame, model.monomer_body, state.position, state.angle)
    centroid = world_points(model.monomer_centroid, model.monomer_body, state.position, state.angle)
    contacts = detect_vectorized(world, centroid, model.monomer_body, model.is_free, chord)
    spring = np.linspace(-1e-3, 1e-3, contacts.count)  # some pre-loaded tangential springs
    result = contact_forces(
        model, contacts, (state.position, state.velocity, state.angular_velocity), centroid, spring, None
    )
    assert np.all(result.normal_force >= 0.0)
    force_scale = float(np.abs(result.force).sum()) + 1e-300
    lever_scale = 0.02  # every vertex lies within 2 cm of the origin
    # Each contact adds +f and -f: the sums cancel up to one rounding per addition (C terms).
    tolerance = 8 * max(contacts.count, 1) * np.finfo(float).eps
    assert np.abs(result.body_force.sum(axis=0)).max() <= tolerance * force_scale
    total_torque = result.body_torque.sum() + cross(state.position, result.body_force).sum()
    assert abs(total_torque) <= 4 * tolerance * force_scale * lever_scale
