"""Check 5 — composite c-0 % cluster vs solid dodecagon (paper §4, Fig. 9).

The c-0 % cluster is the convex dodecagon cut into four quadrant monomers (docs/model.md#particle-shapes). Its mass,
centre and inertia must equal the solid's (exact polygon formulas: equal to rounding). In
collisions the response is identical whenever the overlap lies inside one monomer (a face of
the dodecagon belongs to one quadrant): head-on and oblique face impacts, with
``characteristic_length = "cluster"``. An impact on a vertex that lies on a cut (θ = 0°) splits
the overlap between two monomers of each body, each with its own normal and lever arm: that
difference is measured and reported. With ``characteristic_length = "monomer"`` the lever arms
start at the monomer centroids, shorter than the cluster's, so the contact is stiffer: the paper
observes that it then behaves like the solid dodecagon with 2Y; the contact times of the
composite ("monomer") and of the solid with Y and with 2Y are compared.

A small pile (three particles in a box, gravity, damping) is compared without friction. With
friction the Cundall–Strack springs are kept per monomer pair, so a contact that moves across
a cut restarts its spring at zero and a contact on a cut has two springs: the cluster then
differs from the solid by far more than rounding (measured in full mode and reported as a
known deviation, not asserted).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from refdem import paper_defaults, shapes
from refdem.simulation import Simulation
from refdem.verification import core

HALF_AXES = (0.0066, 0.0045)
"""a, b [m]: elongation ≈ 1.47 (the paper's ε = 1.4 class with r = 0.0055)."""
FACE_ANGLE = -math.pi / 12
"""Rotation putting the face between the vertices at 0° and 30° across the x axis (its
outward normal is then not exactly x for an ellipse, so the impact also spins the bodies)."""
SPEED = 0.1
"""Relative approach speed [m/s]."""
PILE_DURATION = {"quick": 0.02, "full": 0.05}
"""Simulated time of the three-particle pile [s] (it is still rocking at 0.05 s; the comparison
is of trajectories, not of a settled state)."""
ROUNDING_TOLERANCE = 1e-9
"""Relative: same overlap polygon computed from differently cut monomers differs by ~1e-16
relative per step; ~1e3 steps of a collision amplify it to ≲1e-12; 1e-9 leaves margin."""


def shape(monomers: int) -> dict:
    """The solid dodecagon, or the c-0 % cluster given as explicit monomers."""
    if monomers == 1:
        return {"dodecagon": list(HALF_AXES)}
    pieces = shapes.constricted_monomers(*HALF_AXES, 0.0, monomers=monomers)
    return {"monomers": [np.asarray(piece).tolist() for piece in pieces]}


def collision(monomers, angle, offset, youngs_modulus=core.YOUNGS_MODULUS, characteristic_length="cluster",
              engine=core.DEFAULT_ENGINE, fraction=1 / 50):
    """Two equal dodecagons, both turned by ``angle``, approach along x; ``offset`` along y.

    Returns (final velocities (2, 2), final angular velocities (2,), contact duration in steps
    × dt [s], seconds).
    """
    a = HALF_AXES[0]
    mass = core.DENSITY * 3 * HALF_AXES[0] * HALF_AXES[1]
    dt = fraction * math.pi * math.sqrt(mass / (2 * youngs_modulus))
    bodies = [
        core.body("left", shape(monomers), (0.0, 0.0), (SPEED / 2, 0.0), angle=angle),
        core.body("right", shape(monomers), (2 * a + 2 * SPEED * dt, offset), (-SPEED / 2, 0.0), angle=math.pi + angle),
    ]
    scene = core.scene(bodies, ["normal_elastic", "normal_damping"], damping=0.3, youngs_modulus=youngs_modulus,
                       characteristic_length=characteristic_length, dt=dt)
    simulation = Simulation(scene, engine=engine)
    touched = []

    def stop(sim):
        if sim.state.contact_count:
            touched.append(sim.state.step)
            return False
        return bool(touched)

    trajectory = core.record(simulation, int(40 / fraction), stop=stop)
    if not touched or trajectory.contact_count[-1]:
        raise RuntimeError("composite_vs_solid: the collision did not complete inside the record")
    duration = len(touched) * dt
    return trajectory.velocity[-1], trajectory.angular_velocity[-1], duration, trajectory.seconds


def properties_results(scene_bodies):
    solid, composite = scene_bodies
    results = []
    for label, value_solid, value_composite in (
        ("mass", solid.template.mass, composite.template.mass),
        ("inertia", solid.template.inertia, composite.template.inertia),
    ):
        results.append(core.make_result(
            f"composite_vs_solid.{label}", value_composite / value_solid - 1.0, 0.0, 1e-13,
            "exact polygon formulas summed over 4 monomers: rounding ~1e-15 relative", "abs",
            {"solid": value_solid, "composite": value_composite}))
    hull_solid = np.concatenate(solid.template.monomers)
    hull_composite = np.concatenate(composite.template.monomers)
    shift = max(abs(hull_solid.min(axis=0) - hull_composite.min(axis=0)).max(),
                abs(hull_solid.max(axis=0) - hull_composite.max(axis=0)).max())
    results.append(core.make_result(
        "composite_vs_solid.centre", shift / HALF_AXES[0], 0.0, 1e-13,
        "same centre of mass: the bounding boxes in the body frame coincide to rounding", "abs",
        {"bounding_box_shift_m": shift}))
    return results


def response_difference(solid, composite):
    """Largest difference of final velocities, relative to the approach speed, and of durations."""
    (v_solid, w_solid, t_solid, _), (v_composite, w_composite, t_composite, _) = solid, composite
    radius = HALF_AXES[0]
    velocity = max(np.abs(v_solid - v_composite).max(), radius * np.abs(w_solid - w_composite).max()) / SPEED
    return float(velocity), float(abs(t_composite / t_solid - 1.0))


def pile(monomers, engine, duration, nudge=0.0, friction=paper_defaults.FRICTION):
    """Three dodecagons (two on the floor, one on top, turned arbitrarily) settle under gravity
    with damping and friction in a box; returns the final positions (3, 2), angles (3,) and
    velocities (3, 2). ``nudge`` [m] shifts the top particle sideways (sensitivity probe)."""
    a, b = HALF_AXES
    thickness = 0.01
    bodies = [
        core.body("bottom_left", shape(monomers), (a, b + 1e-5), angle=0.1),
        core.body("bottom_right", shape(monomers), (3 * a + 1e-4, b + 1e-5), angle=-0.2),
        core.body("top", shape(monomers), (2 * a + 2e-4 + nudge, 3 * b), angle=0.35),
        core.body("floor", {"rectangle": [0.06, thickness]}, (0.02, -thickness / 2), kind="fixed", wall=True),
        core.body("left", {"rectangle": [thickness, 0.04]}, (-0.006 - thickness / 2, 0.02), kind="fixed", wall=True),
        core.body("right", {"rectangle": [thickness, 0.04]}, (4 * a + 0.006 + thickness / 2, 0.02), kind="fixed",
                  wall=True),
    ]
    effects = ["gravity", "normal_elastic", "normal_damping", "walls"] + (["friction"] if friction > 0 else [])
    scene = core.scene(bodies, effects, gravity=[0.0, -paper_defaults.GRAVITY],
                       damping=paper_defaults.DAMPING, friction=friction)
    simulation = Simulation(scene, engine=engine)
    simulation.run(until=duration)
    return simulation.state.position[:3].copy(), simulation.state.angle[:3].copy(), simulation.state.velocity[:3]


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    scene_bodies = core.scene([core.body("solid", shape(1), (0, 0)), core.body("composite", shape(4), (0.1, 0))],
                              ["normal_elastic"]).bodies
    results = properties_results(scene_bodies)
    cases = {"head_on_face": (FACE_ANGLE, 0.0), "oblique_face": (FACE_ANGLE, 0.3 * HALF_AXES[1])}
    if mode == "full":
        cases["head_on_face_fine_dt"] = (FACE_ANGLE, 0.0)
    for label, (angle, offset) in cases.items():
        fraction = 1 / 100 if label.endswith("fine_dt") else 1 / 50
        solid = collision(1, angle, offset, engine=engine, fraction=fraction)
        composite = collision(4, angle, offset, engine=engine, fraction=fraction)
        velocity_difference, duration_difference = response_difference(solid, composite)
        results.append(core.make_result(
            f"composite_vs_solid.{label}.response", velocity_difference, 0.0, ROUNDING_TOLERANCE,
            "overlap inside one monomer: same polygon, same law; rounding only (ROUNDING_TOLERANCE)", "abs",
            {"duration_difference": duration_difference, "solid_final_velocity": solid[0],
             "composite_final_velocity": composite[0], "solid_omega": solid[1], "composite_omega": composite[1]}))
    solid = collision(1, 0.0, 0.0, engine=engine)
    composite = collision(4, 0.0, 0.0, engine=engine)
    velocity_difference, duration_difference = response_difference(solid, composite)
    transverse = float(max(abs(composite[0][:, 1]).max(), abs(composite[1]).max() * HALF_AXES[0])) / SPEED
    results.append(core.make_result(
        "composite_vs_solid.vertex_on_cut.symmetric", transverse, 0.0, ROUNDING_TOLERANCE,
        "a symmetric impact on the cut vertex must give no transverse velocity or spin (rounding only); "
        "the difference to the solid is reported in the details", "abs",
        {"velocity_difference_vs_solid (relative to approach speed)": velocity_difference,
         "duration_difference_vs_solid (relative)": duration_difference,
         "solid_final_velocity": solid[0], "composite_final_velocity": composite[0]}))
    durations = {
        "composite_monomer_Y": collision(4, FACE_ANGLE, 0.0, characteristic_length="monomer", engine=engine)[2],
        "solid_Y": collision(1, FACE_ANGLE, 0.0, engine=engine)[2],
        "solid_2Y": collision(1, FACE_ANGLE, 0.0, youngs_modulus=2 * core.YOUNGS_MODULUS, engine=engine)[2],
    }
    closer_to_2y = abs(durations["composite_monomer_Y"] - durations["solid_2Y"])
    closer_to_y = abs(durations["composite_monomer_Y"] - durations["solid_Y"])
    results.append(core.make_result(
        "composite_vs_solid.monomer_length_matches_2Y", closer_to_2y, closer_to_y, 0.0,
        "paper §4: with monomer-based l the cluster behaves like the solid with 2Y; the contact time "
        "must be closer to the 2Y solid's than to the Y solid's", "at_most", durations))
    duration = PILE_DURATION[mode]
    solid_pile = pile(1, engine, duration, friction=0.0)
    composite_pile = pile(4, engine, duration, friction=0.0)
    difference = float(np.abs(solid_pile[0] - composite_pile[0]).max() / HALF_AXES[0])
    details = {"duration_s": duration, "solid_positions": solid_pile[0], "composite_positions": composite_pile[0]}
    if mode == "full":
        nudged = pile(1, engine, duration, nudge=1e-12 * HALF_AXES[0], friction=0.0)
        details["solid_vs_solid_nudged_1e-12 (relative to a)"] = float(
            np.abs(solid_pile[0] - nudged[0]).max() / HALF_AXES[0])
        frictional = [pile(monomers, engine, duration) for monomers in (1, 4)]
        details["with_friction_mu_0.6: composite vs solid (relative to a), known deviation"] = float(
            np.abs(frictional[0][0] - frictional[1][0]).max() / HALF_AXES[0])
    results.append(core.make_result(
        "composite_vs_solid.frictionless_pile.positions", difference, 0.0, 1e-3,
        "1e-3 of the size, below any packing observable; cut-straddling contacts (own normal and lever "
        "arm per piece) differ genuinely; rounding sensitivity is measured with a 1e-12 nudge (full mode)",
        "abs", details))
    figure, axis = core.new_figure(figsize=(6, 4))
    labels = list(durations)
    axis.bar(labels, [durations[label] * 1e3 for label in labels], color=["tab:orange", "tab:blue", "tab:green"])
    axis.set_ylabel("contact duration [ms] (step resolution T/50)")
    axis.set_title("face impact: c-0 % cluster with monomer l vs solid dodecagon")
    figure_path = core.save_figure(figure, out_dir, "composite_vs_solid.png")
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]
