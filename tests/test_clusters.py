"""Clusters (docs/model.md#bodies-monomers-and-clusters): monomer forces add on the body; a one-monomer cluster is the polygon; a
c-0 % four-monomer dodecagon behaves like the solid dodecagon up to the per-piece lever arms."""

from __future__ import annotations

import numpy as np
import pytest

from refdem import shapes
from refdem.detection import detect_vectorized
from refdem.forces import contact_forces
from refdem.kinematics import world_points, world_polygons
from refdem.scene import Scene
from refdem.simulation import Simulation

HALF_A, HALF_B = 0.0065, 0.0045
NO_FRICTION = ["gravity", "normal_elastic", "normal_damping", "walls"]
ALL_CONTACT = NO_FRICTION + ["friction"]


def drop_scene(shape: dict, effects, angle=0.0, velocity=(0.0, -0.2), angular_velocity=0.0) -> dict:
    """A grain 0.2 mm above a fixed wall floor, falling onto it."""
    return {
        "effects": list(effects),
        "parameters": {"gravity": [0.0, -9.81]},
        "bodies": [
            {"name": "floor", "shape": {"rectangle": [0.1, 0.01]}, "position": [0.0, -0.005],
             "kind": "fixed", "wall": True},
            {"name": "grain", "shape": shape, "position": [0.0, HALF_B + 2e-4], "angle": angle,
             "velocity": list(velocity), "angular_velocity": angular_velocity},
        ],
    }


def monomers_shape(count: int) -> dict:
    return {"monomers": [polygon.tolist() for polygon in shapes.constricted_monomers(HALF_A, HALF_B, 0.0, count)]}


def grain_forces(simulation: Simulation, state):
    """Contact force (2,) and torque on the grain when ``simulation``'s model sits at ``state``."""
    model = simulation.model
    world = world_polygons(model.body_frame, model.monomer_body, state.position, state.angle)
    centroid = world_points(model.monomer_centroid, model.monomer_body, state.position, state.angle)
    contacts = detect_vectorized(world, centroid, model.monomer_body, model.is_free, False)
    result = contact_forces(model, contacts, (state.position, state.velocity, state.angular_velocity), centroid,
                            np.zeros(contacts.count), None)
    return result.body_force[1], result.body_torque[1], contacts


def test_one_monomer_cluster_is_bitwise_the_polygon_body():
    polygon = shapes.constricted_monomers(HALF_A, HALF_B, 0.0, 1)[0].tolist()
    runs = []
    for shape in ({"polygon": polygon}, {"monomers": [polygon]}, {"dodecagon": [HALF_A, HALF_B]}):
        simulation = Simulation(Scene.from_dict(
            drop_scene(shape, ALL_CONTACT, angle=0.3, velocity=(0.05, -0.2), angular_velocity=2.0)
        ))
        simulation.run(steps=400)
        runs.append(simulation.state)
    assert runs[0].contact_count == 0 and np.abs(runs[0].velocity[1]).max() > 0.01  # it bounced
    for other in runs[1:]:
        np.testing.assert_array_equal(other.position, runs[0].position)
        np.testing.assert_array_equal(other.angle, runs[0].angle)
        np.testing.assert_array_equal(other.velocity, runs[0].velocity)


def test_four_monomer_c0_dodecagon_has_the_solid_mass_and_inertia():
    solid = Simulation(Scene.from_dict(drop_scene(monomers_shape(1), NO_FRICTION))).model
    split = Simulation(Scene.from_dict(drop_scene(monomers_shape(4), NO_FRICTION))).model
    # exact polygon formulas on a tiling: equal up to the rounding of 4 vs 1 summations
    assert split.mass[1] == pytest.approx(solid.mass[1], rel=1e-14)
    assert split.inertia[1] == pytest.approx(solid.inertia[1], rel=1e-12)
    assert split.dt == pytest.approx(solid.dt, rel=1e-14)


def test_split_overlap_force_is_the_solid_force_scaled_by_the_lever_arm_ratio():
    """Landing on the bottom vertex, which is the seam between two quadrant monomers.

    The solid overlap is a triangle of depth d and half-width w; its centroid sits at lever
    r = b - 2d/3 below the centre. The split pieces are its two halves with centroids at
    (±w/3, same height), lever r_k = sqrt(r² + (w/3)²). With A and dA/dt additive and the wall
    law l = 4 r, the total normal force of the pieces is exactly r / r_k times the solid one.
    """
    solid = Simulation(Scene.from_dict(drop_scene(monomers_shape(1), NO_FRICTION)))
    split = Simulation(Scene.from_dict(drop_scene(monomers_shape(4), NO_FRICTION)))
    checked = 0
    for _ in range(200):
        solid.step()
        force_solid, torque_solid, contacts_solid = grain_forces(solid, solid.state)
        force_split, torque_split, contacts_split = grain_forces(split, solid.state)
        if contacts_solid.count == 0:
            continue
        assert contacts_split.count == 2
        depth = -(solid.state.position[1, 1] - HALF_B)  # floor top at y = 0, grain bottom at y - b
        centroid = contacts_solid.centroid[0] - solid.state.position[1]
        lever = np.hypot(*centroid)
        half_width = np.abs(contacts_split.centroid[:, 0] - solid.state.position[1, 0]).mean() * 3.0
        ratio = lever / np.hypot(lever, half_width / 3.0)
        # the overlap depth agrees with the geometry (a sanity check of the set-up)
        assert centroid[1] == pytest.approx(-(HALF_B - 2.0 * depth / 3.0), rel=1e-6)
        # rounding of areas of shallow overlaps: eps (size/depth)^2 <~ 1e-9 relative at d >~ 1e-6 b
        assert force_split[1] == pytest.approx(ratio * force_solid[1], rel=1e-8, abs=1e-10 * abs(force_solid[1]))
        assert abs(force_split[0]) <= 1e-9 * abs(force_solid[1]) and abs(torque_split) <= 1e-12
        checked += 1
    assert checked > 20


def test_four_monomer_c0_dodecagon_bounces_like_the_solid_dodecagon():
    """Trajectory difference of the split and the solid dodecagon, symmetric landing, no
    friction. The force ratio above is 1 - (w/3r)²/2 with w ≈ 5.4 d for these axes and a
    peak depth d ≈ 1.7e-4 m: the split grain is softer by at most ~2e-3 (measured). The
    position difference then stays below (force deficit) × (peak depth) plus the rebound
    speed deficit times the flight time after the bounce."""
    solid = Simulation(Scene.from_dict(drop_scene(monomers_shape(1), NO_FRICTION)))
    split = Simulation(Scene.from_dict(drop_scene(monomers_shape(4), NO_FRICTION)))
    worst_force_deficit = 0.0
    worst_position = 0.0
    for _ in range(600):
        solid.step()
        split.step()
        if solid.state.body_force[1, 1] > 0.0:
            worst_force_deficit = max(
                worst_force_deficit, 1.0 - split.state.body_force[1, 1] / solid.state.body_force[1, 1]
            )
        worst_position = max(worst_position, np.abs(split.state.position[1] - solid.state.position[1]).max())
    assert solid.state.contact_count == 0 and solid.state.velocity[1, 1] != 0.0
    peak_depth = 1.7e-4
    # theory (w/3r)^2/2 at the peak depth, with a factor 2 margin for w/d and r not being exact
    deficit_bound = 2.0 * (1.8 * peak_depth / HALF_B) ** 2 / 2.0
    assert worst_force_deficit <= deficit_bound
    flight = 600 * solid.dt
    assert worst_position <= deficit_bound * (peak_depth + 0.2 * flight)
    assert np.abs(split.state.angle[1] - solid.state.angle[1]) <= 1e-12  # symmetric: no spin


def test_friction_springs_are_per_piece_so_a_split_contact_has_twice_the_tangential_stiffness():
    """One Cundall–Strack spring per monomer pair (docs/model.md#friction), so a contact that straddles the
    seam of two monomers has two springs, each k_t: the fresh tangential force is doubled.

    This is the model as specified (noted for the lead, it is the main reason why a c-0 %
    cluster with friction does not follow the solid dodecagon closely). Once sliding, the
    Coulomb limit mu sum N_k = mu N is additive again."""
    # slow sliding (1 mm/s): k_t v_t dt ~ 0.07 N stays below the Coulomb limit mu N ~ 1 N
    scene_solid = drop_scene(monomers_shape(1), ALL_CONTACT, velocity=(0.001, -0.2))
    scene_split = drop_scene(monomers_shape(4), ALL_CONTACT, velocity=(0.001, -0.2))
    solid = Simulation(Scene.from_dict(scene_solid))
    split = Simulation(Scene.from_dict(scene_split))
    while solid.state.contact_count == 0:
        solid.step()
    solid.run(steps=3)
    force_solid, _, _ = grain_forces(solid, solid.state)
    force_split, _, contacts_split = grain_forces(split, solid.state)
    assert contacts_split.count == 2
    assert abs(force_solid[0]) < 0.5 * 0.6 * force_solid[1]  # below the Coulomb limit
    # both pieces' centroids lie at the same height, so they slide at the same v_t: rounding only
    assert force_split[0] == pytest.approx(2.0 * force_solid[0], rel=1e-6)


def test_documented_dodecagon_with_monomer_count_shape_is_accepted():
    scene = Scene.from_dict(drop_scene({"dodecagon": [HALF_A, HALF_B], "monomers": 4}, NO_FRICTION))
    assert scene.bodies[1].template.monomer_count == 4


def test_particle_grid_clusters_have_four_monomers_and_one_body_each():
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic"],
        "particle_grids": [{"name": "c", "count": 3, "columns": 3, "origin": [0.0, 0.0], "spacing": 0.02,
                            "constriction": 0.3}],
    }))
    np.testing.assert_array_equal(simulation.model.monomer_body, np.repeat(np.arange(3), 4))
    assert simulation.state.contact_count == 0
