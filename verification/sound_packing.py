"""Check 3b — sound speed in two-dimensional rectangle packings (docs/sound_speed.md).

Plane waves in pre-compressed packings of free rectangles held by a ring of fixed ones:

- stacked packings (columns aligned) of w × h rectangles, aspect ratios w/h = 1, 2, 3, with
  plane waves along x and along y. The model predicts c = sqrt(Y/ρ) for every aspect ratio
  and both directions, exactly for small amplitudes, because l = (extent along the wave) − δ
  grows with the rectangle's extent (docs/sound_speed.md, "Sound speed in rectangle packings").
  Across the wave the layers are separated by a gap of ``TRANSVERSE_GAP``, so each check
  measures the stiffness along one direction. Faces touching across the wave are not neutral
  in the model: rounding offsets them by ~1e-15 m, and the overlap normal of two face-on
  rectangles offset across the contact is perpendicular to the chord between the boundaries'
  intersection points, the diagonal of the overlap rectangle, so it tilts by ±δ/h with the
  sign of the offset (horizontal when exactly aligned). That puts a transverse force of
  ~1 % of the normal force on the bodies, and the speed of an aspect-3 stack along x
  dropped by 0.08–0.13 % (6 and 10 layers across, δ0 = 4e-3);
- a running-bond wall (each brick on two bricks below), a plane wave across the bed joints:
  the contact centroids sit w/4 off the bricks' axes, l = sqrt(w²/4 + (h − δ)²), and the
  derived speed (:func:`running_bond_speed`) is sqrt(Y/ρ) (h/l)^(1/2) (1 + O(δ/h)).

The wave is the standing plane mode n of the N free layers between the fixed ones, whose
frequency in the discrete chain is exactly ω = 2 sqrt(k/m) sin(nπ/(2(N + 1))). Its period is
measured from the zero crossings of the modal coordinate (the displacements projected on the
mode shape, linear interpolation between steps, least-squares line through 2 × ``PERIODS``
crossings); the step's own frequency shift is removed with velocity Verlet's exact discrete
dispersion sin(ω_num dt/2) = ω dt/2 (Gear-3 is velocity Verlet for position-only forces). The
long-wave speed is then c = s sqrt(k/m), s the layer spacing. A standing mode needs far fewer
steps than a travelling pulse (no W-dependent dispersion to extrapolate). The linear
interpolation of the crossings limits the resolution of the speed to 7e-7..2e-5, depending on
ω dt (:func:`crossing_resolution`, the stacked packings' tolerance); the errors measured in the
stacked packings are that interpolation error to within 4e-8.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from refdem.simulation import Simulation
from refdem.verification import core
from refdem.verification.sound_speed import sound_speed

ASPECT_RATIOS = (1.0, 2.0, 3.0)
"""w/h of the stacked packings (h = a = 1 cm)."""
PRECOMPRESSIONS = (1e-3, 4e-3)
"""δ0 along the wave, as a fraction of the rectangle's extent along the wave."""
LAYERS = {"quick": 20, "full": 30}
"""N, free layers along the wave."""
TRANSVERSE = {"quick": 10, "full": 10}
"""Free rectangles across the wave (per layer); the layers across are separated, so more of
them would only repeat the same chain."""
TRANSVERSE_GAP = 1e-5
"""Gap between the layers across the wave, as a fraction of the extent across it (see the
module docstring)."""
MODE_ANGLE = math.pi / 6
"""nπ/(2(N + 1)) ≈ π/6: the mode n = (N + 1)/3, about 6 layers per wavelength, so that a period
takes ~40 steps and the dispersion factor 2 sin(π/6) = 1."""
PERIODS = 8
AMPLITUDE = 0.002
"""Velocity amplitude of the mode [m/s]: strain amplitude ~ v/c ≈ 3e-5, ≤ 0.03 δ0."""
BOND_MEASURED = {1e-3: 8.5e-6, 4e-3: 2.2e-5}
"""Largest relative speed error measured in the running bond per pre-compression (full mode;
quick: 7.2e-6 and 1.8e-5): the free sides and the w/2 overlaps' 1e-5 asymmetry from the open
head joints, above the crossings' resolution (~6e-6)."""
BOND_TOLERANCE = {1e-3: 5e-5, 4e-3: 1e-4}
"""Relative speed error allowed in the running bond: 5.9 × and 4.5 × :data:`BOND_MEASURED`."""
BOND = {"quick": (20, 16), "full": (30, 16)}
"""Running bond: (free rows, bricks per row); the modal coordinate uses the central bricks."""
BOND_BRICK = (2 * core.SIDE, core.SIDE)
"""Brick width and height [m]."""
BOND_CENTRAL = 4
"""Bricks per row around the centre in the modal coordinate: the free sides (one brick below
instead of two) send a disturbance inwards at ~c, which in PERIODS periods travels ~1 brick."""


class Packing(NamedTuple):
    """A packing scene and how to read its mode.

    Attributes
    ----------
    scene : refdem.scene.Scene
    axis : int
        0 for a wave along x, 1 along y.
    weights : ndarray, shape (B,)
        Mode-shape weight of each body in the modal coordinate (0 for fixed and unread bodies).
    omega : float
        Predicted angular frequency of the mode [1/s] (used for the run length only).
    factor : float
        2 sin(nπ/(2(N + 1))): ω = factor sqrt(k/m).
    spacing : float
        Layer spacing s along the wave [m]: c = s sqrt(k/m).
    """

    scene: object
    axis: int
    weights: np.ndarray
    omega: float
    factor: float
    spacing: float


def mode_number(layers: int) -> int:
    """n with nπ/(2(N + 1)) closest to :data:`MODE_ANGLE`."""
    return max(1, int(round(2 * (layers + 1) * MODE_ANGLE / math.pi)))


def stacked_packing(aspect, axis, precompression, layers, across) -> Packing:
    """Rectangles w × h (w = aspect · a, h = a) on a grid, columns aligned, with a ring of fixed
    ones; ``layers`` free layers along ``axis`` (0 = x, 1 = y) and ``across`` free ones across.

    Overlap ``precompression`` × extent along the wave; gap ``TRANSVERSE_GAP`` × extent across.
    """
    extent = (aspect * core.SIDE, core.SIDE)
    overlap = [-TRANSVERSE_GAP * extent[0], -TRANSVERSE_GAP * extent[1]]
    overlap[axis] = precompression * extent[axis]
    spacing = (extent[0] - overlap[0], extent[1] - overlap[1])
    counts = [across + 2, across + 2]
    counts[axis] = layers + 2
    mode = mode_number(layers)
    stiffness_over_mass = core.YOUNGS_MODULUS / (core.DENSITY * (extent[axis] - overlap[axis]) ** 2)
    factor = 2 * math.sin(mode * math.pi / (2 * (layers + 1)))
    omega = factor * math.sqrt(stiffness_over_mass)
    bodies, weights = [], []
    for column in range(counts[0]):
        for row in range(counts[1]):
            index = (column, row)[axis]
            boundary = column in (0, counts[0] - 1) or row in (0, counts[1] - 1)
            shape = math.sin(mode * math.pi * index / (layers + 1))
            velocity = [0.0, 0.0]
            if not boundary:
                velocity[axis] = AMPLITUDE * shape
            bodies.append(core.body(f"r{column}_{row}", {"rectangle": list(extent)},
                                    (column * spacing[0], row * spacing[1]), velocity,
                                    kind="fixed" if boundary else "free"))
            weights.append(0.0 if boundary else shape)
    return Packing(core.scene(bodies, ["normal_elastic"]), axis, np.array(weights), omega, factor, spacing[axis])


def running_bond_length(depth, width=BOND_BRICK[0], height=BOND_BRICK[1]) -> float:
    """l of a bed-joint contact at overlap depth δ [m]: both levers reach the centroid of a
    w/2 × δ overlap, (w/4, (h − δ)/2) from each centre, so l = 2 r = sqrt(w²/4 + (h − δ)²)."""
    return math.sqrt(width**2 / 4 + (height - depth) ** 2)


def running_bond_speed(precompression, width=BOND_BRICK[0], height=BOND_BRICK[1]) -> float:
    """Predicted long-wave speed across the bed joints of a running bond [m/s].

    Each brick rests on two bricks, each contact F = Y (w/2) δ / l(δ); with
    dl/dδ = −(h − δ)/l the contact stiffness is k_c = Y w/(2 l) (1 + δ (h − δ)/l²), a layer
    has 2 contacts per brick, m = ρ w h and the layer spacing is h − δ:
    c = (h − δ) sqrt(2 k_c / m) (docs/sound_speed.md, "Running bond").
    """
    depth = precompression * height
    length = running_bond_length(depth, width, height)
    contact_stiffness = core.YOUNGS_MODULUS * width / (2 * length) * (1 + depth * (height - depth) / length**2)
    return (height - depth) * math.sqrt(2 * contact_stiffness / (core.DENSITY * width * height))


def running_bond(precompression, rows, bricks) -> Packing:
    """A running bond of w × h bricks, ``rows`` free rows between a fixed bottom and top row,
    odd rows shifted by w/2; a plane mode across the bed joints (along y). Head joints are open
    (a gap of 1e-5 w), the sides free."""
    width, height = BOND_BRICK
    depth = precompression * height
    spacing = height - depth
    gap = 1e-5 * width
    mode = mode_number(rows)
    factor = 2 * math.sin(mode * math.pi / (2 * (rows + 1)))
    speed = running_bond_speed(precompression)
    omega = factor * speed / spacing
    bodies, weights = [], []
    centre = (bricks - 1) / 2 * (width + gap)
    for row in range(rows + 2):
        boundary_row = row in (0, rows + 1)
        shift = 0.5 * (width + gap) if row % 2 else 0.0
        shape = math.sin(mode * math.pi * row / (rows + 1))
        for column in range(bricks - (row % 2)):
            x = column * (width + gap) + shift
            central = abs(x - centre) <= BOND_CENTRAL / 2 * width
            velocity = (0.0, 0.0 if boundary_row else AMPLITUDE * shape)
            bodies.append(core.body(f"b{row}_{column}", {"rectangle": [width, height]}, (x, row * spacing), velocity,
                                    kind="fixed" if boundary_row else "free"))
            weights.append(shape if central and not boundary_row else 0.0)
    return Packing(core.scene(bodies, ["normal_elastic"]), 1, np.array(weights), omega, factor, spacing)


def measured_speed(packing: Packing, engine) -> tuple[float, dict]:
    """Long-wave speed [m/s] from the mode's measured period (see the module docstring)."""
    simulation = Simulation(packing.scene, engine=engine)
    dt = simulation.dt
    steps = int(math.ceil((PERIODS + 0.25) * 2 * math.pi / packing.omega / dt))
    start = simulation.state.position[:, packing.axis].copy()
    modal = [0.0]
    clock = time.perf_counter()
    for _ in range(steps):
        simulation.step()
        modal.append(float(packing.weights @ (simulation.state.position[:, packing.axis] - start)))
    seconds = time.perf_counter() - clock
    modal = np.array(modal)
    crossings = [step - modal[step] / (modal[step + 1] - modal[step])
                 for step in range(1, steps) if modal[step] * modal[step + 1] < 0 or modal[step + 1] == 0.0]
    half_period_steps = float(np.polyfit(np.arange(len(crossings)), crossings, 1)[0])
    omega_discrete = math.pi / (half_period_steps * dt)
    omega = 2 / dt * math.sin(omega_discrete * dt / 2)
    speed = packing.spacing * omega / packing.factor
    return speed, {"crossings": len(crossings), "omega_dt": omega_discrete * dt, "dt": dt, "steps": steps,
                   "bodies": len(packing.scene.bodies), "seconds": seconds,
                   "verlet_correction": omega / omega_discrete - 1.0}


def crossing_resolution(omega_dt: float, crossings: int) -> float:
    """Largest relative speed error of :func:`measured_speed` from its zero crossings alone.

    The modal coordinate of a pure mode is sin(ω_num t) sampled every step (h = ω_num dt); the
    zero of the line through the two samples bracketing a crossing misses it by
    ``(h³/6) φ(1 − φ)(1 − 2φ)`` steps × (1/h) to leading order, φ the crossing's phase in the step;
    the largest over φ (computed exactly with sin, not the expansion) is E steps. A
    least-squares line through ``crossings`` points with errors <= E has a slope error
    <= E Σ|i − ī| / Σ(i − ī)², relative to the half period π/h; the speed scales as the frequency
    (the Verlet correction's derivative is 1 − O(h²)).
    """
    phase = np.linspace(0.0, 1.0, 20001)[1:-1]
    before, after = -phase * omega_dt, (1 - phase) * omega_dt
    zero = before - np.sin(before) * (after - before) / (np.sin(after) - np.sin(before))
    worst_steps = float(np.abs(zero).max()) / omega_dt
    index = np.arange(crossings) - (crossings - 1) / 2
    slope_error = worst_steps * np.abs(index).sum() / (index**2).sum()
    return slope_error / (math.pi / omega_dt)


def stacked_result(aspect, axis, precompression, mode, engine) -> core.CheckResult:
    """One stacked-packing check: measured vs sqrt(Y/ρ), to the resolution of the crossings."""
    c = sound_speed()
    packing = stacked_packing(aspect, axis, precompression, LAYERS[mode], TRANSVERSE[mode])
    speed, details = measured_speed(packing, engine)
    resolution = crossing_resolution(predicted_omega_dt(packing, details["dt"]), 2 * PERIODS)
    return core.make_result(
        f"sound_packing.stacked.aspect_{aspect:g}.along_{'xy'[axis]}.precompression_{precompression:g}",
        speed / c - 1.0, 0.0, resolution,
        f"the zero crossings' resolution (crossing_resolution): linear interpolation of the sampled mode, "
        f"ω dt = {predicted_omega_dt(packing, details['dt']):.3f}, worst phase, a line through "
        f"{2 * PERIODS} crossings: {resolution:.2g}; l = a instead of a − δ would move the speed by −δ0/2 "
        f"({-precompression / 2:.1e})", "abs",
        details | {"speed": speed, "expected_speed": c, "crossing_resolution": resolution,
                   "speed if l were a at the pre-compressed state (c (1 - δ0/2))": c * (1 - precompression / 2)})


def predicted_omega_dt(packing: Packing, dt: float) -> float:
    """ω_num dt of the mode from its predicted frequency: sin(ω_num dt/2) = ω dt/2 (velocity Verlet)."""
    return 2 * math.asin(packing.omega * dt / 2)


def bond_result(precompression, mode, engine) -> core.CheckResult:
    """The running-bond check: measured vs :func:`running_bond_speed`."""
    rows, bricks = BOND[mode]
    speed, details = measured_speed(running_bond(precompression, rows, bricks), engine)
    expected = running_bond_speed(precompression)
    tolerance = BOND_TOLERANCE[precompression]
    return core.make_result(
        f"sound_packing.running_bond.precompression_{precompression:g}", speed / expected - 1.0, 0.0,
        tolerance, f"{tolerance / BOND_MEASURED[precompression]:.1f} × the largest error measured in this "
        f"running bond ({BOND_MEASURED[precompression]:.2g}: free sides, open head joints)", "abs",
        details | {"speed": speed, "expected_speed": expected,
                   "small-strain limit c (h/l0)^(1/2)": sound_speed() * math.sqrt(BOND_BRICK[1] / running_bond_length(0.0))})


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    results = []
    for precompression in PRECOMPRESSIONS:
        for aspect in ASPECT_RATIOS:
            for axis in (0, 1):
                results.append(stacked_result(aspect, axis, precompression, mode, engine))
        results.append(bond_result(precompression, mode, engine))
    seconds = time.perf_counter() - start
    return [replace(result, seconds=seconds) for result in results]
