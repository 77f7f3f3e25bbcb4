"""The face-on collision of two squares, the experiment behind checks 1, 2, 4a and 7.

Two configurations (paper §2, engine API notes):

- ``"fixed"``: a free square of mass m hits an identical immobile (``kind = "fixed"``) square;
  relative motion of mass m, damping with the reduced mass m/2: ``T = π sqrt(m/Y)``,
  ``ζ = γ/(2√2)``.
- ``"free"``: two free equal squares approach symmetrically: relative mass m/2,
  ``T = π sqrt(m/(2Y))``, ``ζ = γ/2``.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from refdem.simulation import Simulation
from refdem.verification import core
from refdem.verification.oscillator import collide_rk4, contact_time_quadrature, square_collision_force, square_elastic

CONFIGURATIONS = ("fixed", "free")
APPROACH_SPEED = 0.1
"""Relative approach speed [m/s]: δmax/a ≈ 1.6e-3, close to the linear regime of the law."""


class Setup(NamedTuple):
    """Masses of a configuration: ``relative_mass`` moves, ``reduced_mass`` enters the damping."""

    mass: float
    relative_mass: float
    reduced_mass: float

    @property
    def paper_contact_time(self) -> float:
        """``π sqrt(m_rel / Y)``, the paper's contact time for the linear law F = Y δ."""
        return math.pi * math.sqrt(self.relative_mass / core.YOUNGS_MODULUS)

    def zeta(self, damping: float) -> float:
        """``ζ = γ sqrt(m* Y) / (2 sqrt(m_rel Y))`` (eq. 3 with A = a δ, l = a)."""
        return damping * math.sqrt(self.reduced_mass / self.relative_mass) / 2.0


def setup(configuration: str) -> Setup:
    if configuration not in CONFIGURATIONS:
        raise ValueError(f"configuration must be 'fixed' or 'free', got {configuration!r}")
    mass = core.DENSITY * core.SIDE**2
    relative = mass if configuration == "fixed" else mass / 2
    return Setup(mass, relative, mass / 2)


class Measurement(NamedTuple):
    """One engine run: contact duration [s], restitution, energy ratio KE_after/KE_before
    (measured from the velocities), wall-clock seconds of the stepping, the time step [s], and
    the energy terms after separation (:meth:`Simulation.energy` [J]: no stored elastic energy
    is left, and ``law_net_work`` is the ledger's account of the law's net work)."""

    duration: float
    restitution: float
    energy_ratio: float
    seconds: float
    dt: float
    ledger: dict


def collision_scene(configuration, dt, gear_values=3, damping=0.0, area_rate="exact", offset=0.0,
                    force_point="centroid", angle=0.0, onset_phase=0.5):
    """The scene: squares face-on along x, first touch after ``2 + onset_phase`` steps.

    ``onset_phase`` in (0, 1) places the first touch inside a step. The damping force jumps
    from 0 to γ sqrt(m* Y) v0 at first touch, so the restitution error depends on where inside
    the step that happens (O(dt) in general, cancelling to O(dt²) at phase 1/2). A whole
    number of steps (phase 0 or 1) is avoided: the overlap at that step would be zero up to
    rounding, and rounding would decide whether the full damping force acts a step early.

    ``offset`` shifts the target square along y (an off-centre impact; 0 = head-on);
    ``angle`` rotates the moving (left) square, so that a corner hits the other's face.
    """
    info = setup(configuration)
    reach = 0.5 * core.SIDE * (abs(math.cos(angle)) + abs(math.sin(angle)))
    if not 0.0 < onset_phase < 1.0:
        raise ValueError(f"onset_phase must lie in (0, 1), got {onset_phase}")
    gap = (2.0 + onset_phase) * APPROACH_SPEED * dt + reach - 0.5 * core.SIDE
    effects = ["normal_elastic"] + (["normal_damping"] if damping > 0 else [])
    shape = core.square_shape()
    if configuration == "fixed":
        bodies = [
            core.body("mover", shape, (0.0, 0.0), (APPROACH_SPEED, 0.0), angle=angle),
            core.body("target", shape, (core.SIDE + gap, offset), kind="fixed"),
        ]
    else:
        half = APPROACH_SPEED / 2
        bodies = [
            core.body("left", shape, (0.0, 0.0), (half, 0.0), angle=angle),
            core.body("right", shape, (core.SIDE + gap, offset), (-half, 0.0)),
        ]
    model_contact_time = math.pi * math.sqrt(info.mass / core.YOUNGS_MODULUS)
    parameters = {"dt": float(dt), "gear_values": int(gear_values), "damping": float(damping),
                  "area_rate": area_rate, "force_point": force_point,
                  "allow_unstable_dt": dt > 0.1 * model_contact_time}
    return core.scene(bodies, effects, **parameters)


ONSET_PHASES = (0.05, 0.25, 0.5, 0.75, 0.95)
"""Phases of first touch inside a step used for worst-case restitution errors."""


def measure(configuration, dt_fraction, gear_values=3, damping=0.0, area_rate="exact",
            engine=core.DEFAULT_ENGINE, onset_phase=0.5) -> Measurement:
    """Run one collision with ``dt = dt_fraction * T_paper`` and measure it."""
    info = setup(configuration)
    dt = dt_fraction * info.paper_contact_time
    simulation = Simulation(collision_scene(configuration, dt, gear_values, damping, area_rate,
                                            onset_phase=onset_phase), engine=engine)
    steps = int(math.ceil((3.0 * dt + 1.5 * info.paper_contact_time) / dt)) + 4
    trajectory = core.record(simulation, steps)
    depth = core.penetration(simulation, trajectory, 0, 1, (1.0, 0.0))
    window = core.contact_window(trajectory.time, depth)
    relative = trajectory.velocity[:, 0, 0] - trajectory.velocity[:, 1, 0]
    kinetic = kinetic_energy(simulation, trajectory)
    return Measurement(
        duration=window.duration,
        restitution=-relative[-1] / relative[0],
        energy_ratio=kinetic[-1] / kinetic[0],
        seconds=trajectory.seconds,
        dt=dt,
        ledger=simulation.energy(),
    )


def kinetic_energy(simulation, trajectory) -> np.ndarray:
    """Translational + rotational kinetic energy of the free bodies (K,) [J]."""
    model, free = simulation.model, simulation.model.free
    translation = np.sum(model.mass[free] * np.sum(trajectory.velocity[:, free] ** 2, axis=2), axis=1)
    rotation = np.sum(model.inertia[free] * trajectory.angular_velocity[:, free] ** 2, axis=1)
    return 0.5 * (translation + rotation)


def worst_restitution_error(configuration, dt_fraction, gear_values, damping, area_rate="exact",
                            engine=core.DEFAULT_ENGINE, phases=ONSET_PHASES):
    """Largest ``|e - e_ref|`` over the onset phases, and the least wall-clock seconds of those
    runs (they take the same number of steps; the minimum filters the shared machine's noise)."""
    reference = reference_restitution(configuration, damping)
    results = [measure(configuration, dt_fraction, gear_values, damping, area_rate, engine, phase) for phase in phases]
    return max(abs(result.restitution - reference) for result in results), min(result.seconds for result in results)


@lru_cache(maxsize=None)
def reference_contact_time(configuration: str) -> float:
    """Undamped contact time of the model's law ``F = Y a δ/(a - δ)`` (mpmath quadrature)."""
    info = setup(configuration)
    return contact_time_quadrature(square_elastic(core.YOUNGS_MODULUS, core.SIDE), info.relative_mass,
                                   APPROACH_SPEED)


@lru_cache(maxsize=None)
def reference_restitution(configuration: str, damping: float) -> float:
    """Restitution of the model's law with the cutoff, exact area rate (fine RK4)."""
    info = setup(configuration)
    force = square_collision_force(core.YOUNGS_MODULUS, core.SIDE, damping, info.reduced_mass)
    result = collide_rk4(force, info.relative_mass, APPROACH_SPEED, info.paper_contact_time)
    return -result.exit_rate / APPROACH_SPEED
