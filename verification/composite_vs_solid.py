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
from refdem.geometry import polygon_second_moment
from refdem.simulation import Simulation
from refdem.verification import core
from refdem.verification.rounding import (UNIT_ROUNDOFF, area_relative_bound, centroid_absolute_bound,
                                          second_moment_relative_bound)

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
COLLISION_FRACTION = 1 / 50
"""dt / (contact time scale) of the collisions."""
VERTEX_ROUNDINGS = 3
"""Roundings in a vertex coordinate as the shape module computes it (cos or sin, the product
with the half-axis, the sum): input error 3u |v| per coordinate."""
COLLISION_AREA_ROUNDINGS = 64
"""k in |ΔA| <= k u a² for one step's overlap area (see :func:`collision_rounding_bound`)."""
MONOMER_2Y_MEASURED = 1.20e-5
"""|T(composite, monomer l, Y) − T(solid, 2Y)| [s] measured (0.7155 vs 0.7035 ms; the same in
quick and full mode and for the three engines)."""
MONOMER_2Y_TOLERANCE = 6e-5
"""5 × :data:`MONOMER_2Y_MEASURED` [s]; the cluster-l composite (T of the Y solid) is 2.8e-4 s off."""
PILE_TOLERANCE = {"quick": 5e-5, "full": 5e-4}
"""Largest position difference (relative to a) allowed in the frictionless pile, per mode (its
duration): ~6–7 × the difference measured (8.6e-6 after 0.02 s, 7.0e-5 after 0.05 s; the
vectorized, plain and compiled engines agree to 1e-12)."""


def shape(monomers: int) -> dict:
    """The solid dodecagon, or the c-0 % cluster given as explicit monomers."""
    if monomers == 1:
        return {"dodecagon": list(HALF_AXES)}
    pieces = shapes.constricted_monomers(*HALF_AXES, 0.0, monomers=monomers)
    return {"monomers": [np.asarray(piece).tolist() for piece in pieces]}


def dodecagon_mass() -> float:
    """Mass [kg] of the dodecagon (area 3ab, the 12-gon inscribed in the ellipse)."""
    return core.DENSITY * 3 * HALF_AXES[0] * HALF_AXES[1]


def contact_time_scale(youngs_modulus=core.YOUNGS_MODULUS) -> float:
    """π sqrt(m/(2Y)) [s]: the contact time of two free dodecagons (relative mass m/2)."""
    return math.pi * math.sqrt(dodecagon_mass() / (2 * youngs_modulus))


def collision_rounding_bound() -> float:
    """Bound on the final-velocity difference (relative to :data:`SPEED`) that rounding alone
    makes between two computations of the same collision.

    Each step's overlap area is computed from world coordinates |x| <= 2a (a the long
    half-axis), each within 4 roundings (rotation and translation), so the two faces bounding
    the overlap are placed to 8u·2a and the overlap (chord <= a) to 2 × 16u a²; the area sum
    over <= 6 vertices of coordinates <= 2a adds 6 × 4 × 2u a² (:data:`COLLISION_AREA_ROUNDINGS`
    = 64 in all). The elastic force Y A / l (l >= a) errs by <= 64 u Y a, the damping force by
    as much again; over the contact time T the momentum errs by <= 2 × 64 u Y a T, and the
    positions this displaces feed back at most as much again: Δv / v <= 4 × 64 u Y a T/(m v).
    The step dt does not enter: the bound is per unit of contact time.
    """
    a = HALF_AXES[0]
    return (4 * COLLISION_AREA_ROUNDINGS * UNIT_ROUNDOFF * core.YOUNGS_MODULUS * a * contact_time_scale()
            / (dodecagon_mass() * SPEED))


def collision(monomers, angle, offset, youngs_modulus=core.YOUNGS_MODULUS, characteristic_length="cluster",
              engine=core.DEFAULT_ENGINE, fraction=COLLISION_FRACTION):
    """Two equal dodecagons, both turned by ``angle``, approach along x; ``offset`` along y.

    Returns (final velocities (2, 2), final angular velocities (2,), contact duration in steps
    × dt [s], seconds).
    """
    a = HALF_AXES[0]
    dt = fraction * contact_time_scale(youngs_modulus)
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


def property_bounds(solid, composite) -> dict:
    """Rounding bounds of the composite-vs-solid property checks (:mod:`.rounding`).

    ``solid`` and ``composite`` are body templates. Returns the bounds on |m_c/m_s − 1|,
    |I_c/I_s − 1| and the bounding-box shift / a. Inputs: vertex coordinates within
    :data:`VERTEX_ROUNDINGS` u |v|. The composite's sums over its K monomers: K − 1 additions
    of positive terms, the area-weighted centre (depth K + 2), the parallel-axis terms
    A_k |d_k|² (their area's bound, 3 roundings, and 2 A_k |d_k| times the monomer centroid's
    error, which does not cancel at first order); one rounding each for the density products
    and the ratio.
    """
    u = UNIT_ROUNDOFF

    def input_error(polygon):
        return VERTEX_ROUNDINGS * u * float(np.abs(polygon).max())

    def area_bound(template):
        worst = max(area_relative_bound(p, input_error(p)) for p in template.monomers)
        return worst + (len(template.monomers) - 1) * u

    def centre_bound(template):
        centroids = [centroid_absolute_bound(p, input_error(p)) for p in template.monomers]
        offsets = np.linalg.norm(template.monomer_centroids, axis=1)
        weights = template.monomer_areas / template.area
        spread = float(np.abs(template.monomer_centroids).max())
        return (max(centroids) + area_bound(template) * spread
                + (len(template.monomers) + 2) * u * float(weights @ offsets))

    def inertia_bound(template):
        parts = 0.0
        for polygon, area, centre in zip(template.monomers, template.monomer_areas, template.monomer_centroids):
            own = float(polygon_second_moment(polygon))
            distance = float(np.linalg.norm(centre))
            parts += own * second_moment_relative_bound(polygon, input_error(polygon))
            parts += area * distance**2 * (area_relative_bound(polygon, input_error(polygon)) + 3 * u)
            parts += 2 * area * distance * centroid_absolute_bound(polygon, input_error(polygon))
        return parts / (template.inertia / core.DENSITY) + (2 * len(template.monomers) - 1) * u

    extent = max(float(np.abs(np.concatenate(t.monomers)).max()) for t in (solid, composite))
    return {
        "mass": area_bound(solid) + area_bound(composite) + 3 * u,
        "inertia": inertia_bound(solid) + inertia_bound(composite) + 3 * u,
        "centre": (centre_bound(solid) + centre_bound(composite) + 2 * u * extent) / HALF_AXES[0],
    }


def properties_results(scene_bodies):
    solid, composite = scene_bodies
    bounds = property_bounds(solid.template, composite.template)
    results = []
    for label, value_solid, value_composite in (
        ("mass", solid.template.mass, composite.template.mass),
        ("inertia", solid.template.inertia, composite.template.inertia),
    ):
        results.append(core.make_result(
            f"composite_vs_solid.{label}", value_composite / value_solid - 1.0, 0.0, bounds[label],
            f"exact polygon formulas, 1 vs 4 monomers: first-order rounding bound {bounds[label] / UNIT_ROUNDOFF:.0f} u "
            "(u = 2⁻⁵³; depth of each sum × its cancellation factor, and the vertices' own 3u, from the vertices; "
            "property_bounds)", "abs",
            {"solid": value_solid, "composite": value_composite}))
    hull_solid = np.concatenate(solid.template.monomers)
    hull_composite = np.concatenate(composite.template.monomers)
    shift = max(abs(hull_solid.min(axis=0) - hull_composite.min(axis=0)).max(),
                abs(hull_solid.max(axis=0) - hull_composite.max(axis=0)).max())
    results.append(core.make_result(
        "composite_vs_solid.centre", shift / HALF_AXES[0], 0.0, bounds["centre"],
        "same centre of mass: the bounding boxes in the body frame coincide to the rounding of both centres "
        f"and of the shift into the body frame, {bounds['centre'] / UNIT_ROUNDOFF:.0f} u of a (property_bounds)", "abs",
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
    rounding = collision_rounding_bound()
    cases = {"head_on_face": (FACE_ANGLE, 0.0), "oblique_face": (FACE_ANGLE, 0.3 * HALF_AXES[1])}
    if mode == "full":
        cases["head_on_face_fine_dt"] = (FACE_ANGLE, 0.0)
    for label, (angle, offset) in cases.items():
        fraction = COLLISION_FRACTION / 2 if label.endswith("fine_dt") else COLLISION_FRACTION
        solid = collision(1, angle, offset, engine=engine, fraction=fraction)
        composite = collision(4, angle, offset, engine=engine, fraction=fraction)
        velocity_difference, duration_difference = response_difference(solid, composite)
        results.append(core.make_result(
            f"composite_vs_solid.{label}.response", velocity_difference, 0.0, rounding,
            f"overlap inside one monomer: same polygon, same law; rounding only: 4 × 64 u Y a T/(m v) = "
            f"{rounding:.2g} (collision_rounding_bound: the overlap area's rounding, 64 u a² per step, "
            "over the contact time)", "abs",
            {"duration_difference": duration_difference, "solid_final_velocity": solid[0],
             "composite_final_velocity": composite[0], "solid_omega": solid[1], "composite_omega": composite[1]}))
    solid = collision(1, 0.0, 0.0, engine=engine)
    composite = collision(4, 0.0, 0.0, engine=engine)
    velocity_difference, duration_difference = response_difference(solid, composite)
    transverse = float(max(abs(composite[0][:, 1]).max(), abs(composite[1]).max() * HALF_AXES[0])) / SPEED
    results.append(core.make_result(
        "composite_vs_solid.vertex_on_cut.symmetric", transverse, 0.0, rounding,
        "a symmetric impact on the cut vertex must give no transverse velocity or spin: rounding only, "
        f"bounded as for the face impacts ({rounding:.2g}, collision_rounding_bound); the difference to the "
        "solid is reported in the details", "abs",
        {"velocity_difference_vs_solid (relative to approach speed)": velocity_difference,
         "duration_difference_vs_solid (relative)": duration_difference,
         "solid_final_velocity": solid[0], "composite_final_velocity": composite[0]}))
    durations = {
        "composite_monomer_Y": collision(4, FACE_ANGLE, 0.0, characteristic_length="monomer", engine=engine)[2],
        "solid_Y": collision(1, FACE_ANGLE, 0.0, engine=engine)[2],
        "solid_2Y": collision(1, FACE_ANGLE, 0.0, youngs_modulus=2 * core.YOUNGS_MODULUS, engine=engine)[2],
    }
    step_y = COLLISION_FRACTION * contact_time_scale(core.YOUNGS_MODULUS)
    step_2y = COLLISION_FRACTION * contact_time_scale(2 * core.YOUNGS_MODULUS)
    results.append(core.make_result(
        "composite_vs_solid.monomer_length_matches_2Y", durations["composite_monomer_Y"], durations["solid_2Y"],
        MONOMER_2Y_TOLERANCE,
        "paper §4: with monomer-based l the cluster behaves like the solid with 2Y; "
        f"{MONOMER_2Y_TOLERANCE / MONOMER_2Y_MEASURED:.0f} × the difference measured ({MONOMER_2Y_MEASURED:.3g} s, "
        f"1.7 %; counting whole steps alone allows dt(Y) + dt(2Y) = {step_y + step_2y:.3g} s); the Y solid's "
        f"is {durations['solid_Y'] - durations['solid_2Y']:.2g} s longer", "abs",
        durations | {"step_Y": step_y, "step_2Y": step_2y}))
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
        "composite_vs_solid.frictionless_pile.positions", difference, 0.0, PILE_TOLERANCE[mode],
        f"~6–7 × the difference measured after {duration} s (PILE_TOLERANCE); cut-straddling contacts (own "
        "normal and lever arm per piece) differ genuinely; rounding sensitivity is measured with a 1e-12 "
        "nudge (full mode)", "abs", details))
    figure, axis = core.new_figure(figsize=(6, 4))
    labels = list(durations)
    axis.bar(labels, [durations[label] * 1e3 for label in labels], color=["tab:orange", "tab:blue", "tab:green"])
    axis.set_ylabel("contact duration [ms] (step resolution T/50)")
    axis.set_title("face impact: c-0 % cluster with monomer l vs solid dodecagon")
    figure_path = core.save_figure(figure, out_dir, "composite_vs_solid.png")
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]
