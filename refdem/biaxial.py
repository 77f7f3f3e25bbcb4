"""The paper's biaxial compression test (paper §3, Fig. 5; SPEC §5).

A cell of particles between a fixed floor, a lid and two side walls under the constant
pressure ``sigma3`` (servo of paper eqs. 4–5). The protocol, identical for every shape
variant and documented in ``docs/biaxial.md``:

1. **Generation** — particles of paper eqs. (6–7) from one seeded generator (the same seed
   gives the same areas for every elongation and constriction), on a loose square grid with
   random orientations, inside the walls.
2. **Preparation** — gravity on; the side walls *and the lid* are pressure-controlled with
   ``sigma3``, so the packing is compacted isotropically; it ends when the root-mean-square
   particle speed has dropped below ``settle_speed`` and the lid carries at least half of
   ``sigma3`` (checked every ``output_every`` steps, after at least ``min_settle_time``), or
   at ``max_settle_time``.
3. **Compression** — the lid moves down at ``lid_speed`` (0.01 m/s); the side walls stay at
   ``sigma3``. Strain ``eps1 = (h0 - h)/h0`` from that moment; the lid stress
   ``sigma1 = F_lid / width`` is measured every ``output_every`` steps (paper: every 1000).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from refdem import shapes
from refdem.bodies import make_body_template
from refdem.io import load_npz, save_npz
from refdem import observables
from refdem.runner import run_with_output
from refdem.scene import BodySpec, ContactLaw, Integration, Output, Scene
from refdem.simulation import Simulation

WALL_THICKNESS_FACTOR = 4.0
"""Walls are this many base radii thick: far thicker than any overlap, so nothing tunnels."""


@dataclass(frozen=True)
class BiaxialCell:
    """Parameters of a biaxial compression run.

    Attributes
    ----------
    particles : int
        Number of particles (paper: 1400).
    elongation : float
        Ellipse aspect ratio epsilon of paper eqs. (6–7) (1.0, 1.4, 1.8).
    constriction : float
        Non-convexity c-X (0, 0.15, 0.20, 0.30), SPEC §2.
    monomers : int
        1 (solid dodecagon, only with constriction 0), 2 or 4 convex monomers per particle.
    characteristic_length : {"cluster", "monomer"}
    youngs_modulus : float
        [N/m]; paper Tab. 1: 1e7.
    seed : int
        Seed of the particle sizes and orientations.
    lid_speed : float
        [m/s]; paper: 0.01.
    side_pressure : float
        sigma3 [N/m]; paper: 1e4.
    max_strain : float
        Compression stops at this lid strain.
    dt_fraction : float
        Time step as a fraction of T = pi sqrt(m_min/Y).
    output_every : int
        Steps between samples (paper: 1000).
    settle_speed, min_settle_time, max_settle_time : float
        End of the preparation: rms speed [m/s] and time bounds [s].
    """

    particles: int = 1400
    elongation: float = 1.0
    constriction: float = 0.0
    monomers: int = 1
    characteristic_length: str = "cluster"
    youngs_modulus: float = 1.0e7
    seed: int = 1
    lid_speed: float = 0.01
    side_pressure: float = 1.0e4
    max_strain: float = 0.1
    dt_fraction: float = 0.05
    output_every: int = 1000
    settle_speed: float = 2.0e-3
    min_settle_time: float = 0.3
    max_settle_time: float = 3.0
    gravity: float = 9.81
    density: float = 2640.0
    wall_density: float = 5000.0
    friction: float = 0.6
    damping: float = 0.3
    servo_mass_factor: float = 0.002

    def __post_init__(self):
        if self.particles < 4:
            raise ValueError(f"--particles must be at least 4, got {self.particles}")
        if not self.elongation > 0:
            raise ValueError(f"--elongation must be positive, got {self.elongation}")
        if not 0.0 <= self.constriction < 1.0:
            raise ValueError(f"--constriction must be in [0, 1), got {self.constriction}")
        if self.monomers not in (1, 2, 4):
            raise ValueError(f"--monomers must be 1, 2 or 4, got {self.monomers}")
        if self.monomers == 1 and self.constriction > 0:
            raise ValueError("a constricted particle needs --monomers 4 (or 2 below 13.4 %)")
        for name in ("lid_speed", "side_pressure", "max_strain", "youngs_modulus", "dt_fraction"):
            if not getattr(self, name) > 0:
                raise ValueError(f"--{name.replace('_', '-')} must be positive, got {getattr(self, name)}")

    @property
    def label(self) -> str:
        """Short name, e.g. ``e1.4-c20-m4-cluster``."""
        return (f"e{self.elongation:g}-c{round(100 * self.constriction):d}-m{self.monomers}"
                f"-{self.characteristic_length}-Y{self.youngs_modulus:g}-n{self.particles}-s{self.seed}")


@dataclass(frozen=True)
class CellGeometry:
    """Wall indices and thickness of a generated cell (bodies 0–3 are the walls)."""

    floor: int = 0
    lid: int = 1
    left: int = 2
    right: int = 3
    thickness: float = 0.0


def _particle_templates(cell: BiaxialCell):
    draws = shapes.paper_random_draws(cell.particles, cell.seed)
    axes = shapes.paper_half_axes(draws, cell.elongation)
    templates = []
    for index in range(cell.particles):
        polygons = shapes.constricted_monomers(axes.a[index], axes.b[index], cell.constriction, monomers=cell.monomers)
        templates.append(make_body_template(polygons, cell.density, name=f"p{index}")[0])
    return templates, draws.orientation, max(float(axes.a.max()), float(axes.b.max()))


def _wall(name, width, height, centre, density, kind="fixed", **servo):
    template, _ = make_body_template([shapes.rectangle(width, height)], density, name=name)
    return BodySpec(name=name, template=template, position=np.array(centre, dtype=float), kind=kind, wall=True, **servo)


def cell_scene(cell: BiaxialCell, phase: str, particle_state=None, wall_state=None) -> Scene:
    """The scene of one phase, ``"preparation"`` or ``"compression"``.

    Parameters
    ----------
    particle_state : dict, optional
        ``position`` (N, 2), ``angle`` (N,), ``velocity`` (N, 2), ``angular_velocity`` (N,)
        of the particles (the compression phase starts from the prepared packing).
    wall_state : ndarray, shape (4, 2), optional
        Wall centres (floor, lid, left, right).
    """
    templates, orientation, largest_axis = _particle_templates(cell)
    spacing = 2.2 * largest_axis
    columns = math.ceil(math.sqrt(cell.particles))
    rows = math.ceil(cell.particles / columns)
    width = columns * spacing
    height = rows * spacing
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    long_side = 3.0 * max(width, height)
    if wall_state is None:
        wall_state = np.array([
            [0.5 * width, -0.5 * thickness],
            [0.5 * width, height + 0.5 * thickness],
            [-0.5 * thickness, 0.5 * height],
            [width + 0.5 * thickness, 0.5 * height],
        ])
    pressure = cell.side_pressure
    lid_kind = {"preparation": {"kind": "pressure", "pressure": pressure, "direction": np.array([0.0, -1.0]),
                                "length_between": ("left", "right")},
                "compression": {"kind": "driven"}}[phase]
    walls = [
        _wall("floor", long_side, thickness, wall_state[0], cell.wall_density),
        _wall("lid", long_side, thickness, wall_state[1], cell.wall_density, **lid_kind),
        _wall("left", thickness, long_side, wall_state[2], cell.wall_density, kind="pressure", pressure=pressure,
              direction=np.array([1.0, 0.0]), length_between=("floor", "lid")),
        _wall("right", thickness, long_side, wall_state[3], cell.wall_density, kind="pressure", pressure=pressure,
              direction=np.array([-1.0, 0.0]), length_between=("floor", "lid")),
    ]
    if phase == "compression":
        walls[1] = replace(walls[1], velocity=np.array([0.0, -cell.lid_speed]))
    if particle_state is None:
        grid = np.arange(cell.particles)
        particle_state = {
            "position": np.column_stack([(grid % columns + 0.5) * spacing, (grid // columns + 0.5) * spacing]),
            "angle": orientation,
            "velocity": np.zeros((cell.particles, 2)),
            "angular_velocity": np.zeros(cell.particles),
        }
    particles = [
        BodySpec(
            name=f"p{index}",
            template=template,
            position=np.array(particle_state["position"][index]),
            angle=float(particle_state["angle"][index]),
            velocity=np.array(particle_state["velocity"][index]),
            angular_velocity=float(particle_state["angular_velocity"][index]),
        )
        for index, template in enumerate(templates)
    ]
    return Scene(
        bodies=tuple(walls + particles),
        effects=frozenset({"gravity", "normal_elastic", "normal_damping", "friction", "walls", "pressure_servo"}),
        contact=ContactLaw(youngs_modulus=cell.youngs_modulus, damping=cell.damping, friction=cell.friction,
                           characteristic_length=cell.characteristic_length),
        integration=Integration(dt_fraction=cell.dt_fraction),
        output=Output(every=cell.output_every),
        gravity=(0.0, -cell.gravity),
        density=cell.density,
        wall_density=cell.wall_density,
        servo_mass_factor=cell.servo_mass_factor,
        source={"biaxial_cell": asdict(cell), "phase": phase},
    )


def cell_dimensions(simulation: Simulation, thickness: float) -> tuple[float, float]:
    """Current inner width (left to right wall) and height (floor to lid) [m]."""
    position = simulation.state.position
    width = position[3, 0] - position[2, 0] - thickness
    height = position[1, 1] - position[0, 1] - thickness
    return float(width), float(height)


def cell_observer(thickness: float, initial_height: float | None):
    """Observer adding the cell's strain, stresses and volume to every CSV row, and the
    observables of the contact network averaged over the cell (:mod:`refdem.observables`)."""

    def observe(simulation: Simulation) -> dict:
        width, height = cell_dimensions(simulation, thickness)
        force = simulation.state.body_force
        row = {
            "width": width,
            "height": height,
            "volume": width * height,
            "sigma1": float(force[1, 1]) / width,
            "sigma3_left": float(-force[2, 0]) / height,
            "sigma3_right": float(force[3, 0]) / height,
            "rms_speed": _rms_speed(simulation),
        }
        if initial_height is not None:
            row["strain"] = (initial_height - height) / initial_height
        row.update(observables.observe(simulation, width * height).columns())
        return row

    return observe


def is_settled(simulation: Simulation, cell: BiaxialCell, thickness: float) -> bool:
    """The isotropic state: the particles are at rest (rms speed below ``settle_speed``) and
    the lid carries the load (lid stress at least half of ``sigma3``).

    Without the second condition a packing that has come to rest under gravity and the side
    walls before the servo-driven lid reached it would count as prepared (seen in a
    400-particle, elongation 1.8 cell), and its compression would start with the lid in the air.
    """
    width, _ = cell_dimensions(simulation, thickness)
    lid_stress = float(simulation.state.body_force[1, 1]) / width
    return _rms_speed(simulation) < cell.settle_speed and lid_stress >= 0.5 * cell.side_pressure


def _rms_speed(simulation: Simulation) -> float:
    free = simulation.model.free
    return float(np.sqrt(np.mean(np.sum(simulation.state.velocity[free] ** 2, axis=1))))


def prepare(cell: BiaxialCell, out_dir: Path, progress: bool = False) -> dict:
    """Run (or reload) the preparation; returns the prepared state (``prepared.npz``)."""
    prepared_path = out_dir / "prepared.npz"
    if prepared_path.exists():
        return load_npz(prepared_path)
    simulation = Simulation(cell_scene(cell, "preparation"))
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    minimum_steps = int(cell.min_settle_time / simulation.dt)

    def settled(simulation: Simulation) -> bool:
        return simulation.state.step >= minimum_steps and is_settled(simulation, cell, thickness)

    run_with_output(
        simulation, out_dir / "preparation", int(cell.max_settle_time / simulation.dt), resume=True,
        observers=(cell_observer(thickness, None),), progress=progress, stop_when=settled,
        describe=lambda s: f"preparation, rms speed {_rms_speed(s):.2e} m/s",
    )
    state = simulation.state
    prepared = {
        "position": state.position[4:], "angle": state.angle[4:],
        "velocity": state.velocity[4:], "angular_velocity": state.angular_velocity[4:],
        "walls": state.position[:4], "time": np.array(state.time), "settled": np.array(settled(simulation)),
    }
    save_npz(prepared_path, prepared)
    return prepared


def compress(cell: BiaxialCell, out_dir: Path, prepared: dict, progress: bool = False, on_output=None):
    """Run (or resume) the compression to ``max_strain``; returns the RunResult.

    ``on_output(simulation, rows)`` is called at step 0 and after every CSV row (pictures,
    ParaView files; see :func:`refdem.runner.run_with_output`)."""
    scene = cell_scene(cell, "compression", particle_state=prepared, wall_state=prepared["walls"])
    simulation = Simulation(scene)
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    initial_height = float(prepared["walls"][1, 1] - prepared["walls"][0, 1] - thickness)
    steps = int(math.ceil(cell.max_strain * initial_height / cell.lid_speed / simulation.dt))
    observer = cell_observer(thickness, initial_height)
    return run_with_output(
        simulation, out_dir / "compression", steps, resume=True, observers=(observer,), progress=progress,
        on_output=on_output,
        describe=lambda s: f"compression, strain {(initial_height - cell_dimensions(s, thickness)[1]) / initial_height:.4f}",
    )


def run_cell(cell: BiaxialCell, out_dir: str | Path, progress: bool = False, on_output=None):
    """Preparation then compression in ``out_dir``; both resume from what is already there.
    ``on_output`` goes to the compression (:func:`compress`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prepared = prepare(cell, out_dir, progress=progress)
    return compress(cell, out_dir, prepared, progress=progress, on_output=on_output)


def align_on_linear_regime(strain, stress, baseline=0.0, low=0.2, high=0.6):
    """Shift a stress–strain curve so that its linear regime starts at zero strain.

    A straight line is fitted to the first rise of the stress above ``baseline`` from ``low``
    to ``high`` times the peak's (the contiguous run of samples from the first one above
    ``low`` to the last one before ``high`` is passed); the strain is shifted so that this line
    passes through ``sigma1 = baseline`` at ``eps1 = 0`` (SPEC §5 with the baseline of the
    isotropic state: the lid stress starts at ``sigma3``, not at zero, so aligning on
    ``sigma1 = 0`` would shift every curve by ``sigma3 / stiffness``).

    Parameters
    ----------
    strain, stress : array_like, shape (K,)
    baseline : float
        Stress of the unloaded state, ``sigma3`` for the biaxial cell [N/m].

    Returns
    -------
    shifted_strain : ndarray, shape (K,)
    stiffness : float
        Slope of the fitted line [N/m] (SPEC §5: stiffness); NaN if the regime has fewer than
        two points (the curve is then only shifted to start at zero).
    """
    strain = np.asarray(strain, dtype=float)
    excess = np.asarray(stress, dtype=float) - baseline
    peak_stress = float(excess.max())
    start = int(np.argmax(excess >= low * peak_stress))
    past_high = np.flatnonzero(excess[start:] > high * peak_stress)
    stop = start + (int(past_high[0]) if len(past_high) else len(excess) - start)
    window = np.arange(start, stop)  # the first rise through the band: later dips are not the linear regime
    if len(window) < 2:
        return strain - strain[0], float("nan")
    slope, intercept = np.polyfit(strain[window], excess[window], 1)
    return strain + intercept / slope, float(slope)
