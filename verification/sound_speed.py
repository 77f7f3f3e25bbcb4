"""Check 3 — sound speed (paper §2): a pulse in a chain of squares travels at c = sqrt(Y/ρ).

The discrete chain has masses m = ρ a² and face-to-face springs k = dF/dδ = Y a²/(a - δ0)² ≈ Y
(F = Y a δ/(a - δ), l = a - δ), so its long-wave speed is a sqrt(k/m) = sqrt(Y/ρ)
(1 + O(δ0/a)): the paper's characteristic length makes the speed independent of the size. The
chain of N free squares sits between two fixed squares, uniformly pre-compressed by δ0 per
contact; no gravity, no friction, γ = 0.

With the contacts' spacing a - δ0 the long-wave speed is exactly (a - δ0) sqrt(k/m) =
sqrt(Y/ρ): independent of the pre-compression to linear order in the pulse amplitude.

A smooth right-going pulse (Gaussian velocity profile of width W bodies, with the matching
compressive strain ε = v/c) travels with the dispersion of the monatomic chain,
ω = 2 sqrt(k/m) sin(qa/2): its peak moves at the group velocity c cos(qa/2), averaged over the
pulse's spectrum, c (1 - 1/(8 W²) + O(W⁻⁴)). Two widths W = 4 and 8 are run and the speed is
extrapolated in 1/W² to the long-wave limit. The arrival at body k is the time of its velocity
maximum (parabola through the largest sample and its two neighbours); the speed is the slope of
a least-squares line of position vs arrival time. A single-body kick (short wavelengths) is
measured the same way to show the dispersion.

The single kick is compared with the exactly solved linear chain under velocity Verlet
(:func:`verlet_chain_velocities`), measured the same way. Two-dimensional packings are checked
in :mod:`verification.sound_packing`.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from math import erf

from refdem.simulation import Simulation
from refdem.verification import core

CHAIN_LENGTH = {"quick": 100, "full": 140}
PRECOMPRESSIONS = {"quick": (1e-3,), "full": (2.5e-4, 1e-3, 4e-3)}
"""δ0/a of the uniform pre-compression."""
PULSE_WIDTHS = (4.0, 8.0)
"""W, in bodies: dispersion shift of the peak speed ≈ 1/(8 W²) = 0.8 % and 0.2 %."""
PULSE_SPEED = 0.002
"""Peak particle velocity [m/s]: strain v/c ≈ 3e-5, below every pre-compression."""
CHAIN_TOLERANCE = 5e-4
"""Relative: 3.3 × the largest error measured (1.5e-4, the long-wave limit: the O(W⁻⁴)
dispersion remainder 3/(384 W⁴) ≈ 3e-5 at W = 4 enters the extrapolation ×1.3, plus the
peak-time interpolation and line fit)."""
KICK_TOLERANCE = 5e-6
"""Relative difference allowed between the kick's peak speed in the engine and in the exact
linear Verlet chain: 6 × the measured 8.4e-7 (δ0/a = 1e-3; the law's non-linearity at the
kick's strain 3e-5)."""


def pulse_centre(width: float) -> int:
    """First body of the pulse's peak: 3 W from the fixed end, so the Gaussian fits the chain."""
    return int(round(3 * width)) + 1


def sound_speed() -> float:
    """``c = sqrt(Y/ρ)`` [m/s] (61.55 for Tab. 1)."""
    return math.sqrt(core.YOUNGS_MODULUS / core.DENSITY)


def chain_scene(count, precompression, pulse="gaussian", width=PULSE_WIDTHS[0]):
    """N free squares between two fixed ones, spacing ``a (1 - precompression)``.

    ``pulse = "gaussian"`` gives the right-going Gaussian pulse; ``"kick"`` gives the first free
    square the velocity ``PULSE_SPEED`` alone.
    """
    a = core.SIDE
    spacing = a * (1.0 - precompression)
    c = sound_speed()
    bodies = [core.body("left_end", core.square_shape(), (0.0, 0.0), kind="fixed")]
    for index in range(1, count + 1):
        x = index * spacing
        if pulse == "gaussian":
            offset = (index - pulse_centre(width)) / width
            velocity = PULSE_SPEED * math.exp(-0.5 * offset**2)
            displacement = -(PULSE_SPEED * width * spacing / c) * math.sqrt(math.pi / 2) * (
                1.0 + erf(offset / math.sqrt(2.0)))
        else:
            velocity = PULSE_SPEED if index == 1 else 0.0
            displacement = 0.0
        bodies.append(core.body(f"s{index}", core.square_shape(), (x + displacement, 0.0), (velocity, 0.0)))
    # The pulse's displacement field reaches -U at the right end: the fixed end square follows it,
    # so that the last contact keeps the pre-compression (else its force jump sends a wave).
    bodies.append(core.body("right_end", core.square_shape(), ((count + 1) * spacing + displacement, 0.0),
                            kind="fixed"))
    return core.scene(bodies, ["normal_elastic"])


def arrival_times(trajectory, bodies) -> np.ndarray:
    """Time of the velocity maximum of each body, refined by a parabola through 3 samples."""
    times = []
    dt = trajectory.time[1] - trajectory.time[0]
    for index in bodies:
        speed = trajectory.velocity[:, index, 0]
        peak = int(np.argmax(speed))
        if peak == 0 or peak == len(speed) - 1:
            raise ValueError(f"sound_speed: the pulse did not pass body {index} inside the record")
        before, centre, after = speed[peak - 1: peak + 2]
        shift = 0.5 * (before - after) / (before - 2 * centre + after)
        times.append(trajectory.time[peak] + shift * dt)
    return np.array(times)


def measure_speed(count, precompression, pulse, engine, width=PULSE_WIDTHS[0]):
    simulation = Simulation(chain_scene(count, precompression, pulse, width), engine=engine)
    first = pulse_centre(width) + 4 if pulse == "gaussian" else 8
    # Bodies within 3 W of the far end feel the pulse's reflection before its peak arrives.
    last = count - int(round(3 * width)) - 2 if pulse == "gaussian" else min(count - 8, 40)
    travel = (last + 2) * core.SIDE / sound_speed() * (1.3 if pulse == "kick" else 1.05)
    trajectory = core.record(simulation, int(math.ceil(travel / simulation.dt)))
    bodies = np.arange(first, last + 1)
    times = arrival_times(trajectory, bodies)
    positions = trajectory.position[0, bodies, 0]
    slope = float(np.polyfit(times, positions, 1)[0])
    return slope, {"bodies": [int(first), int(last)], "arrival_times": times, "seconds": trajectory.seconds,
                   "dt": simulation.dt, "steps": len(trajectory.time) - 1}, trajectory


def verlet_chain_velocities(count, precompression, dt, steps, kicked=1) -> np.ndarray:
    """Velocities (steps + 1, count + 2) of the linearised chain under velocity Verlet, exactly.

    The oracle of the kick: N masses m = ρ a² between fixed ends, springs
    k = dF/dδ = Y a²/(a − δ0)² (F = Y a δ/(a − δ)), body ``kicked`` starting at ``PULSE_SPEED``.
    Each normal mode ω_j of the tridiagonal stiffness evolves under velocity Verlet as
    x_n = C sin(n θ_j), cos θ_j = 1 − (ω_j dt)²/2, x_1 = v_0 dt, and
    v_n = (x_{n+1} − x_n)/dt + (dt/2) ω_j² x_n (Gear-3 is velocity Verlet for position-only forces).
    It shares nothing with the engine but the law's stiffness: no geometry, no contact code.
    """
    a = core.SIDE
    stiffness = core.YOUNGS_MODULUS * a**2 / (a - precompression * a) ** 2
    mass = core.DENSITY * a**2
    matrix = (np.diag(np.full(count, 2.0)) - np.diag(np.ones(count - 1), 1) - np.diag(np.ones(count - 1), -1))
    omega_squared, modes = np.linalg.eigh(matrix * stiffness / mass)
    start = np.zeros(count)
    start[kicked - 1] = PULSE_SPEED
    modal_velocity = modes.T @ start
    theta = np.arccos(1.0 - omega_squared * dt**2 / 2)
    amplitude = modal_velocity * dt / np.sin(theta)
    steps_index = np.arange(steps + 2)[:, None]
    position = amplitude * np.sin(steps_index * theta)
    velocity = (position[1:] - position[:-1]) / dt + 0.5 * dt * omega_squared * position[:-1]
    result = np.zeros((steps + 1, count + 2))
    result[:, 1:-1] = velocity @ modes.T
    return result


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    count = CHAIN_LENGTH[mode]
    c = sound_speed()
    results, curves = [], {}
    for precompression in PRECOMPRESSIONS[mode]:
        speeds, details = [], {}
        for width in PULSE_WIDTHS:
            speed, run_details, trajectory = measure_speed(count, precompression, "gaussian", engine, width)
            speeds.append(speed)
            details[f"W={width:g}"] = run_details | {"speed": speed, "dispersion_theory": c * (1 - 1 / (8 * width**2))}
            curves.setdefault(f"Gaussian W={width:g}, δ0/a={precompression:g}", trajectory)
        (narrow, wide), (w_narrow, w_wide) = speeds, PULSE_WIDTHS
        extrapolated = (w_wide**2 * wide - w_narrow**2 * narrow) / (w_wide**2 - w_narrow**2)
        results.append(core.make_result(
            f"sound_speed.chain.precompression_{precompression:g}.long_wave_limit", extrapolated, c,
            CHAIN_TOLERANCE * c,
            "0.05 %: 3.3 × the largest error measured (1.5e-4: O(W⁻⁴) dispersion remainder, peak-time "
            "interpolation and line fit)", "abs", details))
        results.append(core.make_result(
            f"sound_speed.chain.precompression_{precompression:g}.wide_pulse", wide, c * (1 - 1 / (8 * w_wide**2)),
            CHAIN_TOLERANCE * c, "group-velocity dispersion c(1 - 1/(8W²)) of the monatomic chain; 0.05 % as "
            "above (measured 8.6e-5)", "abs", details))
    precompression = PRECOMPRESSIONS[mode][-1]
    kick_speed, kick_details, kick_trajectory = measure_speed(count, precompression, "kick", engine)
    curves["single kick"] = kick_trajectory
    oracle = kick_trajectory._replace(velocity=verlet_chain_velocities(
        count, precompression, kick_details["dt"], kick_details["steps"])[:, :, None])
    first, last = kick_details["bodies"]
    bodies = np.arange(first, last + 1)
    oracle_speed = float(np.polyfit(arrival_times(oracle, bodies), kick_trajectory.position[0, bodies, 0], 1)[0])
    results.append(core.make_result(
        "sound_speed.chain.kick_peak_speed", kick_speed / oracle_speed - 1.0, 0.0, KICK_TOLERANCE,
        "the dispersive peak speed of a single kick, measured the same way in the exactly solved "
        "linear chain under velocity Verlet; 6 × the difference measured (8.4e-7, the law's "
        "non-linearity)", "abs",
        kick_details | {"speed": kick_speed, "oracle_speed": oracle_speed, "long_wave_speed": c}))
    figure_path = _plot(curves, count, out_dir)
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]


def _plot(curves, count, out_dir):
    figure, axes = core.new_figure(1, 2, figsize=(11, 4))
    for axis, (label, trajectory) in zip(axes, [next(iter(curves.items())), ("single kick", curves["single kick"])]):
        for index in range(4, count - 4, 8):
            axis.plot(trajectory.time * 1e3, trajectory.velocity[:, index, 0], label=f"body {index}")
        axis.set_xlabel("time [ms]")
        axis.set_ylabel("velocity [m/s]")
        axis.set_title(label)
        axis.legend(fontsize=7)
    return core.save_figure(figure, out_dir, "sound_speed.png")
