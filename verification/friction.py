"""Check 6 — Coulomb friction (Cundall–Strack spring, docs/model.md#friction).

(a) A square on a fixed floor (a wall) with gravity tilted by α (instead of tilting the
    plane) sticks for tan α < μ and slides for tan α > μ; the threshold is found by bisection
    on α to 1 %. The tangential spring is critically damped here (``tangential_damping = 2``)
    so that its start from zero does not overshoot (an undamped spring started at ξ = 0 peaks
    at twice the static load and slips at tan α = μ/2 once).
(b) A square sliding on a horizontal floor decelerates at μ g.
(c) A 64-gon disc hits a fixed wall obliquely in the gross-sliding regime
    (u0 > 3 μ (1 + e) v_n): the tangential velocity of its centre of mass follows the rigid-body
    Coulomb result ``v_t' = u0 - μ (1 + e) v_n``, with e the run's own normal restitution. (The
    contact point's tangential velocity also contains ω R; it is not the compared quantity.)
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from refdem.paper_defaults import FRICTION, GRAVITY
from refdem.simulation import Simulation
from refdem.verification import core

WINDOW = 0.05
"""Incline run length [s]: at 1 % above threshold the block slides 0.06 m/s² × (0.05 s)² / 2 ≈
7e-5 m, far above the spring's static deflection m g sin α / k_t ≈ 5e-7 m."""
SLIDE_THRESHOLD = 5e-6
"""Displacement [m] over the second half of the window that counts as sliding (10 × the
spring's static deflection, 0.1 × the slide at 1 % above the threshold)."""


def floor_body(width=0.2):
    return core.body("floor", {"rectangle": [width, 0.01]}, (0.0, -0.005), kind="fixed", wall=True)


def block_scene(tilt, velocity=0.0, tangential_damping=0.0, dt_fraction=0.05):
    """A square of side a resting on the floor at its equilibrium depth under g cos α.

    Wall contact: l = 4 r_p = 2 a, so F = Y a δ / (2 a) = Y δ / 2 and δ_eq = 2 m g cos α / Y.
    """
    a = core.SIDE
    mass = core.DENSITY * a * a
    depth = 2.0 * mass * GRAVITY * math.cos(tilt) / core.YOUNGS_MODULUS
    bodies = [core.body("block", core.square_shape(), (0.0, a / 2 - depth), (velocity, 0.0)), floor_body()]
    return core.scene(bodies, ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
                      gravity=[GRAVITY * math.sin(tilt), -GRAVITY * math.cos(tilt)], friction=FRICTION,
                      damping=0.3, tangential_damping=tangential_damping, dt_fraction=dt_fraction)


def slides(tilt, engine) -> tuple[bool, float]:
    """Whether the block slides at tilt α; returns (slides, displacement in the second half)."""
    simulation = Simulation(block_scene(tilt, tangential_damping=2.0), engine=engine)
    half = int(round(0.5 * WINDOW / simulation.dt))
    simulation.run(steps=half)
    middle = simulation.state.position[0, 0]
    simulation.run(steps=half)
    displacement = simulation.state.position[0, 0] - middle
    return displacement > SLIDE_THRESHOLD, float(displacement)


def incline_threshold(engine, resolution=0.01):
    """Bisection on α between 0.8 and 1.2 × arctan μ until the bracket is < resolution × α."""
    low, high = 0.8 * math.atan(FRICTION), 1.2 * math.atan(FRICTION)
    history = []
    for tilt in (low, high):
        sliding, displacement = slides(tilt, engine)
        history.append((tilt, sliding, displacement))
        if sliding != (tilt == high):
            raise RuntimeError(f"friction: bracket not valid at α = {tilt:.4f} (slides = {sliding})")
    while high - low > resolution * 0.5 * (low + high):
        middle = 0.5 * (low + high)
        sliding, displacement = slides(middle, engine)
        history.append((middle, sliding, displacement))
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
        "friction.incline_threshold_angle", threshold, expected_tilt, 0.01 * expected_tilt,
        "bisection to a bracket < 1 % of α: the midpoint is within 0.5 % of any α inside it, 1 % allowed",
        "abs", {"tan_threshold": math.tan(threshold), "mu": FRICTION, "bracket": bracket,
                "history (α, slides, displacement)": history}))
    deceleration, slide = sliding_deceleration(engine)
    results.append(core.make_result(
        "friction.sliding_deceleration", deceleration, FRICTION * GRAVITY, 0.005 * FRICTION * GRAVITY,
        "0.5 %: the normal force fluctuates with the block's small rocking; N = m g on average", "abs",
        {"fit_window": "0.8 to 0.2 of the initial speed"}))
    normal_speed = 0.1
    velocity, _, _ = disc_impact(engine, 0.0, normal_speed)
    restitution_estimate = velocity[1] / normal_speed
    tangential_speed = 5.0 * FRICTION * (1.0 + restitution_estimate) * normal_speed
    velocity, omega, simulation = disc_impact(engine, tangential_speed, normal_speed)
    restitution = velocity[1] / normal_speed
    coulomb = tangential_speed - FRICTION * (1.0 + restitution) * normal_speed
    impulse = FRICTION * (1.0 + restitution) * normal_speed
    model = simulation.model
    radius = 0.005
    results.append(core.make_result(
        "friction.oblique_disc.tangential_velocity", float(velocity[0]), coulomb, 0.02 * impulse,
        "2 % of the friction impulse: the Cundall–Strack spring needs ~1 step (dt = T/50) to reach μN", "abs",
        {"u0": tangential_speed, "normal_restitution": restitution, "omega": omega,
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
