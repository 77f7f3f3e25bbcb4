"""Check 6 — Coulomb friction (Cundall–Strack spring, docs/model.md#friction).

(a) A square on a fixed floor (a wall) with gravity tilted by α (instead of tilting the
    plane) sticks for tan α < μ and slides for tan α > μ; the threshold is found by bisection
    on α to 0.2 %. The block starts in static equilibrium: at its equilibrium depth, with the
    tangential spring pre-loaded to the static load ξ = m g sin α (:func:`preload_spring`).
    Started from ξ = 0 instead, the block slips at start-up (2e-3 m/s at tan α = 0.99 μ) and
    that creep decays only at g cos α (μ − tan α): 0.26 s at 0.998 μ, so a short window would
    measure the window, not the friction law. Sliding is judged by the block's velocity at the
    end of the window: a stuck block stays at rest, a sliding one accelerates from rest at
    g cos α (tan α − μ).
(b) A square sliding on a horizontal floor decelerates at μ g.
(c) A 64-gon disc hits a fixed wall obliquely in the gross-sliding regime
    (u0 > 3 μ (1 + e) v_n): the tangential velocity of its centre of mass follows the rigid-body
    Coulomb result ``v_t' = u0 - μ (1 + e) v_n``, with e measured in a separate head-on impact. (The
    contact point's tangential velocity also contains ω R; it is not the compared quantity.)
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from refdem.paper_defaults import FRICTION, GRAVITY
from refdem.contact_memory import ContactMemory, pair_keys
from refdem.simulation import Simulation
from refdem.verification import core

WINDOW = 0.05
"""Incline run length [s]: 0.1 % above the threshold the block reaches 6e-3 m/s² × 0.05 s =
3e-4 m/s."""
SLIDE_SPEED = 1e-6
"""Final down-slope velocity [m/s] that counts as sliding: a block 1e-5 above the threshold
(in tan α / μ) reaches it within the window, a pre-loaded stuck block stays at rounding level."""
DISC_TOLERANCE = 5e-4
"""Relative to the friction impulse μ (1 + e) v_n: 9 × the measured 5.5e-5 (the spinning disc's
normal restitution differs from the head-on one by 1e-4)."""
RESOLUTION = 0.002
"""Relative width of the final bisection bracket on α."""


def floor_body(width=0.2):
    return core.body("floor", {"rectangle": [width, 0.01]}, (0.0, -0.005), kind="fixed", wall=True)


def block_scene(tilt, velocity=0.0):
    """A square of side a resting on the floor at its equilibrium depth under g cos α.

    Wall contact: l = 4 r_p = 2 a, so F = Y a δ / (2 a) = Y δ / 2 and δ_eq = 2 m g cos α / Y.
    """
    a = core.SIDE
    mass = core.DENSITY * a * a
    depth = 2.0 * mass * GRAVITY * math.cos(tilt) / core.YOUNGS_MODULUS
    bodies = [core.body("block", core.square_shape(), (0.0, a / 2 - depth), (velocity, 0.0)), floor_body()]
    return core.scene(bodies, ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
                      gravity=[GRAVITY * math.sin(tilt), -GRAVITY * math.cos(tilt)], friction=FRICTION,
                      damping=0.3)


SLAB = (4 * core.SIDE, 0.25 * core.SIDE)
"""Width and height of the incline's block [m]: flat, so that the friction's moment about the
centre (μ N H/2) is balanced by a shift of the normal force's centroid of 2 % of the width,
a slight wedge of the overlap (a square would have to stand on its edge: 30 %)."""


def slab_scene(tilt):
    """The flat block on the floor at its equilibrium depth under g cos α (l = 4 r_p ≈ 2 H:
    F = Y W δ / (2 H), δ_eq = 2 H m g cos α / (Y W)); refined by :func:`preload_spring`."""
    width, height = SLAB
    mass = core.DENSITY * width * height
    depth = 2.0 * height * mass * GRAVITY * math.cos(tilt) / (core.YOUNGS_MODULUS * width)
    bodies = [core.body("block", {"rectangle": [width, height]}, (0.0, height / 2 - depth)), floor_body()]
    return core.scene(bodies, ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
                      gravity=[GRAVITY * math.sin(tilt), -GRAVITY * math.cos(tilt)], friction=FRICTION,
                      damping=0.3)


def preload_spring(simulation: Simulation) -> None:
    """Put the block of :func:`slab_scene` into static equilibrium on the floor.

    The tangential spring of the block–floor contact is set to the static load m g sin α, with
    the sign that makes the friction on the block balance gravity's down-slope component. That
    friction acts at the bottom face and turns the block; the normal force balances it only
    when the overlap is a wedge, so the block's height and angle are set where its vertical
    and angular accelerations vanish (four Newton steps with a finite-difference Jacobian).
    The integrator then restarts from the accelerations there.
    """
    model = simulation.model
    contacts = simulation.contact_evaluation().contacts
    if contacts is None or contacts.count != 1:
        raise RuntimeError("friction: the block must start with exactly one contact with the floor")
    block_is_p = model.monomer_body[contacts.first[0]] == 0
    tangent_x = -contacts.normal[0, 1]
    load = -model.mass[0] * model.gravity[0] / ((-1.0 if block_is_p else 1.0) * tangent_x)
    keys = pair_keys(contacts.first, contacts.second, len(model.monomer_body))
    simulation.state = replace(simulation.state, memory=ContactMemory.remember(keys, [load], contacts.area))

    def residual(pose):
        positions, angles = simulation.state.position.copy(), simulation.state.angle.copy()
        positions[0, 1], angles[0] = pose
        simulation.state = replace(simulation.state, position=positions, angle=angles)
        acceleration = simulation.contact_evaluation().acceleration[0]
        return np.array([acceleration[1], acceleration[2]])

    pose = np.array([simulation.state.position[0, 1], simulation.state.angle[0]])
    depth = contacts.area[0] / SLAB[0]
    steps = np.array([1e-2 * depth, 2e-2 * depth / SLAB[0]])
    """Finite-difference steps: 1 % of the depth, and the tilt that moves a corner by 2 % of it
    (the overlap stays a trapezoid, where the forces are linear in the pose)."""
    for _ in range(4):
        value = residual(pose)
        jacobian = np.column_stack([(residual(pose + np.eye(2)[k] * steps[k]) - value) / steps[k] for k in range(2)])
        pose = pose - np.linalg.solve(jacobian, value)
    residual(pose)
    state = simulation.state
    free = model.free
    coordinates = np.column_stack([state.position[free], state.angle[free]])
    rates = np.column_stack([state.velocity[free], state.angular_velocity[free]])
    acceleration = simulation.contact_evaluation().acceleration
    simulation.state = replace(state, nordsieck=model.integrator.initial_nordsieck(coordinates, rates, acceleration))


def slides(tilt, engine) -> tuple[bool, float]:
    """Whether the pre-loaded block slides at tilt α; returns (slides, final velocity [m/s])."""
    simulation = Simulation(slab_scene(tilt), engine=engine)
    preload_spring(simulation)
    simulation.run(steps=int(round(WINDOW / simulation.dt)))
    velocity = float(simulation.state.velocity[0, 0])
    return velocity > SLIDE_SPEED, velocity


def incline_threshold(engine, resolution=RESOLUTION):
    """Bisection on α between 0.98 and 1.02 × arctan μ until the bracket is < resolution × α."""
    low, high = 0.98 * math.atan(FRICTION), 1.02 * math.atan(FRICTION)
    history = []
    for tilt in (low, high):
        sliding, velocity = slides(tilt, engine)
        history.append((tilt, sliding, velocity))
        if sliding != (tilt == high):
            raise RuntimeError(f"friction: bracket not valid at α = {tilt:.4f} (slides = {sliding})")
    while high - low > resolution * 0.5 * (low + high):
        middle = 0.5 * (low + high)
        sliding, velocity = slides(middle, engine)
        history.append((middle, sliding, velocity))
        if sliding:
            high = middle
        else:
            low = middle
    return 0.5 * (low + high), high - low, history


def sliding_deceleration(engine):
    simulation = Simulation(block_scene(0.0, velocity=0.5), engine=engine)
    trajectory = core.record(simulation, int(0.1 / simulation.dt))
    speed = trajectory.velocity[:, 0, 0]
    window = (speed < 0.8 * 0.5) & (speed > 0.2 * 0.5)
    slope = np.polyfit(trajectory.time[window], speed[window], 1)[0]
    return -float(slope), trajectory


def disc_impact(engine, tangential_speed, normal_speed=0.1, dt_fraction=0.02):
    """64-gon of circumradius R on the floor; returns final velocity (2,), ω, and the run."""
    radius = 0.005
    mass = core.DENSITY * 0.5 * 64 * radius**2 * math.sin(2 * math.pi / 64)
    period = math.pi * math.sqrt(mass / core.YOUNGS_MODULUS)
    dt = dt_fraction * period
    bodies = [core.body("disc", {"regular_polygon": [64, radius]}, (0.0, radius + 3 * normal_speed * dt),
                        (tangential_speed, -normal_speed)), floor_body()]
    scene = core.scene(bodies, ["normal_elastic", "normal_damping", "friction", "walls"], friction=FRICTION,
                       damping=0.3, dt=dt)
    simulation = Simulation(scene, engine=engine)
    touched = []

    def stop(sim):
        if sim.state.contact_count:
            touched.append(True)
            return False
        return bool(touched)

    trajectory = core.record(simulation, int(40 / dt_fraction), stop=stop)
    return trajectory.velocity[-1, 0], float(trajectory.angular_velocity[-1, 0]), simulation


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    results = []
    threshold, bracket, history = incline_threshold(engine)
    expected_tilt = math.atan(FRICTION)
    results.append(core.make_result(
        "friction.incline_threshold_angle", threshold, expected_tilt, 0.005 * expected_tilt,
        "bisection to a bracket < 0.2 % of α: the midpoint is within 0.1 % of the threshold; 0.5 % allowed",
        "abs", {"tan_threshold": math.tan(threshold), "mu": FRICTION, "bracket": bracket,
                "history (α, slides, final velocity)": history}))
    deceleration, slide = sliding_deceleration(engine)
    results.append(core.make_result(
        "friction.sliding_deceleration", deceleration, FRICTION * GRAVITY, 5e-4 * FRICTION * GRAVITY,
        "0.05 %: 9 × the measured 5.5e-5 (the normal force fluctuates with the block's small rocking; "
        "N = m g on average)", "abs",
        {"fit_window": "0.8 to 0.2 of the initial speed"}))
    normal_speed = 0.1
    velocity, _, _ = disc_impact(engine, 0.0, normal_speed)
    normal_restitution = velocity[1] / normal_speed
    tangential_speed = 5.0 * FRICTION * (1.0 + normal_restitution) * normal_speed
    velocity, omega, simulation = disc_impact(engine, tangential_speed, normal_speed)
    impulse = FRICTION * (1.0 + normal_restitution) * normal_speed
    coulomb = tangential_speed - impulse
    model = simulation.model
    radius = 0.005
    results.append(core.make_result(
        "friction.oblique_disc.tangential_velocity", float(velocity[0]), coulomb, DISC_TOLERANCE * impulse,
        "rigid-body Coulomb result with e from a separate head-on (u0 = 0) impact: the tangential "
        "motion may change neither the normal impulse nor μ N; 5e-4 of the friction impulse, "
        "9 × the measured 5.5e-5", "abs",
        {"u0": tangential_speed, "normal_restitution (head-on run)": normal_restitution,
         "normal_restitution (oblique run)": velocity[1] / normal_speed, "omega": omega,
         "omega_rigid_coulomb (J ω = μ(1+e) m v_n R)": impulse * model.mass[0] * radius / model.inertia[0],
         "gross_sliding_margin u0 / (3 μ (1 + e) v_n)": tangential_speed / (3 * impulse)}))
    figure, axis = core.new_figure(figsize=(6, 4))
    axis.plot(slide.time * 1e3, slide.velocity[:, 0, 0], label="sliding block")
    axis.plot(slide.time * 1e3, 0.5 - FRICTION * GRAVITY * slide.time, "--", label="0.5 m/s - μ g t")
    axis.set_xlabel("time [ms]")
    axis.set_ylabel("velocity [m/s]")
    axis.set_ylim(-0.05, 0.55)
    axis.legend()
    figure_path = core.save_figure(figure, out_dir, "friction.png")
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]
