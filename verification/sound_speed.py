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

The 2D case is a running-bond brick wall (bricks 2a × a, three rows, half bricks at the ends of
every other row) between fixed walls, pre-compressed along the rows: a plane Gaussian pulse
travels along the rows at c (1 - 1/(8 W²)) again, since k = Y h/w and m = ρ w h.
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


BRICK = (2 * core.SIDE, core.SIDE)
"""Brick width and height [m]: masses ρ w h, face-to-face springs k = Y h / w, spacing w, so the
long-wave speed along a row is w sqrt(k/m) = sqrt(Y/ρ) for any aspect ratio."""
BRICK_COLUMNS = 48
BRICK_ROWS = 3
BRICK_PULSE_WIDTH = 4.0
BRICK_PRECOMPRESSION = 1e-3
"""δ0/a along the rows. The rows overlap by 1e-4 h vertically, and the boundary rows' wall
contacts (l = 4 r_p) do not balance that load: the initial state is not in vertical
equilibrium. At δ0/a = 1e-3 the resulting vertical vibration (~3 mm/s) does not disturb the
pulse; at 4e-3 it couples through brick rotations (3e-4 rad) and the measured speed drops by
2 % (recorded in full mode, not asserted: a limitation of this set-up, not of the engine)."""


def _rectangle_length(first_half_width, second_half_width, depth):
    """``l = 4 r1 r2/(r1 + r2)`` of two face-to-face rectangles overlapping by ``depth``: the
    overlap centroid lies ``half_width - depth/2`` from each centre."""
    r1, r2 = first_half_width - depth / 2, second_half_width - depth / 2
    return 4 * r1 * r2 / (r1 + r2)


def _depth_for_force(force, height, length_of_depth):
    """Depth δ with ``Y h δ / l(δ) = force`` (bisection; l decreases slowly with δ)."""
    low, high = 0.0, 1e-3
    for _ in range(200):
        middle = 0.5 * (low + high)
        if core.YOUNGS_MODULUS * height * middle / length_of_depth(middle) < force:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def brick_scene(precompression, width_in_bricks=BRICK_PULSE_WIDTH):
    """A running-bond brick wall between fixed walls, pre-compressed along x, rows touching with
    a small overlap along y; a right-going Gaussian pulse (same profile in every row).

    Every contact along a row carries the same force F0 = Y h δ0/(w - δ0) (δ0 = precompression w
    between full bricks); half bricks and walls get the depth that gives F0 with their own l,
    so that the rows start in equilibrium along x.

    Returns (scene, middle-row indices of full bricks, their initial x).
    """
    w, h = BRICK
    c = sound_speed()
    depth = precompression * w
    force = core.YOUNGS_MODULUS * h * depth / _rectangle_length(w / 2, w / 2, depth)
    half_depth = _depth_for_force(force, h, lambda d: _rectangle_length(w / 4, w / 2, d))
    wall_full = _depth_for_force(force, h, lambda d: 4 * (w / 2 - d / 2))
    wall_half = _depth_for_force(force, h, lambda d: 4 * (w / 4 - d / 2))
    sigma = width_in_bricks * w
    centre = (3 * width_in_bricks + 1) * w

    def pulse(x):
        offset = (x - centre) / sigma
        velocity = PULSE_SPEED * math.exp(-0.5 * offset**2)
        displacement = -(PULSE_SPEED * sigma / c) * math.sqrt(math.pi / 2) * (1 + erf(offset / math.sqrt(2)))
        return velocity, displacement

    vertical_overlap = 1e-4 * h
    bodies, middle_row, right_ends = [], [], []
    for row in range(BRICK_ROWS):
        y = (row + 0.5) * (h - vertical_overlap)
        widths = [w] * BRICK_COLUMNS if row % 2 == 0 else [w / 2] + [w] * (BRICK_COLUMNS - 1) + [w / 2]
        x = widths[0] / 2 - (wall_full if widths[0] == w else wall_half)
        for index, width in enumerate(widths):
            if index > 0:
                previous = widths[index - 1]
                overlap = depth if previous == width else half_depth
                x += (previous + width) / 2 - overlap
            velocity, displacement = pulse(x)
            name = f"brick_{row}_{index}"
            if row == BRICK_ROWS // 2 and width == w:
                middle_row.append((len(bodies), x))
            bodies.append(core.body(name, {"rectangle": [width, h]}, (x + displacement, y), (velocity, 0.0)))
        end_overlap = wall_full if widths[-1] == w else wall_half
        right_ends.append(x + widths[-1] / 2 - end_overlap + pulse(x)[1])
    height = BRICK_ROWS * (h - vertical_overlap) - vertical_overlap
    length = max(right_ends)
    thickness = 0.01
    bodies += [
        core.body("left_wall", {"rectangle": [thickness, height + 2 * thickness]}, (-thickness / 2, height / 2),
                  kind="fixed", wall=True),
        core.body("right_wall", {"rectangle": [thickness, height + 2 * thickness]}, (length + thickness / 2, height / 2),
                  kind="fixed", wall=True),
        core.body("floor", {"rectangle": [length, thickness]}, (length / 2, -thickness / 2), kind="fixed", wall=True),
        core.body("ceiling", {"rectangle": [length, thickness]}, (length / 2, height + thickness / 2), kind="fixed",
                  wall=True),
    ]
    indices = np.array([index for index, _ in middle_row])
    positions = np.array([x for _, x in middle_row])
    return core.scene(bodies, ["normal_elastic", "walls"]), indices, positions


def measure_brick_speed(precompression, engine):
    scene, indices, positions = brick_scene(precompression)
    simulation = Simulation(scene, engine=engine)
    width = BRICK_PULSE_WIDTH
    start = int(round(3 * width)) + 1 + 4
    stop = len(indices) - int(round(3 * width)) - 2
    chosen = indices[start:stop]
    travel = positions[stop] / sound_speed() * 1.05
    trajectory = core.record(simulation, int(math.ceil(travel / simulation.dt)))
    times = arrival_times(trajectory, chosen)
    slope = float(np.polyfit(times, positions[start:stop], 1)[0])
    return slope, {"bricks_measured": len(chosen), "seconds": trajectory.seconds, "dt": simulation.dt,
                   "body_count": len(scene.bodies)}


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
            f"sound_speed.chain.precompression_{precompression:g}.long_wave_limit", extrapolated, c, 0.002 * c,
            "0.2 %: O(W⁻⁴) dispersion remainder 3/(384 W⁴) < 1e-4 plus the peak-time interpolation and "
            "line fit (sub-step timing over ~40 bodies)", "abs", details))
        results.append(core.make_result(
            f"sound_speed.chain.precompression_{precompression:g}.wide_pulse", wide, c * (1 - 1 / (8 * w_wide**2)),
            0.002 * c, "group-velocity dispersion c(1 - 1/(8W²)) of the monatomic chain; 0.2 % as above", "abs",
            details))
    brick_speed, brick_details = measure_brick_speed(BRICK_PRECOMPRESSION, engine)
    if mode == "full":
        brick_details["not asserted: speed at δ0/a = 4e-3"] = measure_brick_speed(4e-3, engine)[0]
    results.append(core.make_result(
        "sound_speed.brick_wall.pulse_speed", brick_speed, c * (1 - 1 / (8 * BRICK_PULSE_WIDTH**2)), 0.002 * c,
        "group-velocity dispersion c(1 - 1/(8W²)) along the rows (W = 4 bricks); 0.2 % as for the chain",
        "abs", brick_details | {"long_wave_speed": c}))
    kick_speed, kick_details, kick_trajectory = measure_speed(count, PRECOMPRESSIONS[mode][-1], "kick", engine)
    curves["single kick"] = kick_trajectory
    results.append(core.make_result(
        "sound_speed.chain.kick_peak_is_dispersive", kick_speed, c, 0.0,
        "short wavelengths are slower than c in a monatomic chain (group velocity a sqrt(k/m) cos(qa/2) "
        "< c): the peak of a single kick must travel slower than c", "at_most", kick_details))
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
