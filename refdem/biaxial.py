"""The paper's biaxial compression test (paper §3, Fig. 5; docs/model.md#biaxial-compression).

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
   ``sigma3``. The compression continues the prepared state: positions, velocities, the Gear
   integrator's Nordsieck vectors, the Cundall–Strack springs, the side walls' servo speeds and
   the energy ledger carry over; only the lid's kind changes (servo → driven). Strain
   ``eps1 = (h0 - h)/h0`` from that moment; the lid stress ``sigma1 = F_lid / width`` is
   measured every ``output_every`` steps (paper: every 1000).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from refdem import paper_defaults, shapes
from refdem.bodies import make_body_template
from refdem.integrate import rescaled_nordsieck
from refdem.io import load_npz, save_npz
from refdem.run_summary import write_summary
from refdem import observables
from refdem.runner import run_with_output
from refdem.scene import (CHARACTERISTIC_LENGTHS, BodySpec, ContactLaw, Integration, Output, Scene,
                          SceneError, _choice, _integer, _number, _overlap_fraction)
from refdem.simulation import Simulation, SimulationError, preferred_engine
from refdem.state import State

PREPARED_STATE_PREFIX = "state_"
"""Keys of ``prepared.npz`` holding the full simulation state at the end of the preparation."""

PREPARATIONS = ("servo", "frictionless")
"""How the packing is compacted: with the cell's friction, or with μ = 0 (see BiaxialCell)."""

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
        Non-convexity c-X (0, 0.15, 0.20, 0.30), docs/model.md#particle-shapes.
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
    preparation : {"servo", "frictionless"}
        ``"servo"``: the packing is compacted with the cell's friction ``friction``;
        ``"frictionless"``: with μ = 0 (a denser packing), the cell's μ from the start of the
        compression.
    gear_values : {3, 5}
        Values of the Gear predictor–corrector (paper: 3).
    tangential_damping : float
        Viscous damping of the Cundall–Strack spring (docs/model.md, contact law); 0 leaves
        the spring undamped.
    max_overlap_fraction : float
        The runaway-overlap guard of both phases (the scene option of the same name): the run
        stops when an overlap exceeds this fraction of its smaller monomer. It changes nothing
        until it fires. Wall contacts are the first to reach it, since they are half as stiff
        as contacts between equal particles (l = 4 r against 2 r, docs/model.md#contact-law).
    """

    particles: int = paper_defaults.PARTICLES
    elongation: float = 1.0
    constriction: float = 0.0
    monomers: int = 1
    characteristic_length: str = "cluster"
    youngs_modulus: float = paper_defaults.YOUNGS_MODULUS
    seed: int = 1
    lid_speed: float = paper_defaults.LID_SPEED
    side_pressure: float = paper_defaults.SIDE_PRESSURE
    max_strain: float = 0.1
    dt_fraction: float = 0.05
    output_every: int = paper_defaults.SAMPLE_EVERY
    settle_speed: float = 2.0e-3
    min_settle_time: float = 0.3
    max_settle_time: float = 3.0
    gravity: float = paper_defaults.GRAVITY
    density: float = paper_defaults.DENSITY
    wall_density: float = paper_defaults.WALL_DENSITY
    friction: float = paper_defaults.FRICTION
    damping: float = paper_defaults.DAMPING
    servo_mass_factor: float = paper_defaults.SERVO_MASS_FACTOR
    preparation: str = "servo"
    gear_values: int = 3
    tangential_damping: float = 0.0
    max_overlap_fraction: float = 0.25

    def __post_init__(self):
        check_cell_values(asdict(self))
        _check_monomers(self.constriction, self.monomers, "monomers")

    @property
    def label(self) -> str:
        """Short name, e.g. ``e1.4-c20-m4-cluster``."""
        return (f"e{self.elongation:g}-c{round(100 * self.constriction):d}-m{self.monomers}"
                f"-{self.characteristic_length}-Y{self.youngs_modulus:g}-n{self.particles}-s{self.seed}")


def _fraction_below_one(value, where: str, *, minimum_included: bool) -> float:
    fraction = _number(value, where, non_negative=minimum_included, positive=not minimum_included)
    if fraction >= 1.0:
        raise SceneError(f"{where}: must be below 1, got {fraction!r}")
    return fraction


CELL_SCHEMA = {
    "particles": lambda value, where: _integer(value, where, minimum=4),
    "elongation": lambda value, where: _number(value, where, positive=True),
    "constriction": lambda value, where: _fraction_below_one(value, where, minimum_included=True),
    "monomers": lambda value, where: _choice(value, (1, 2, 4), where),
    "characteristic_length": lambda value, where: _choice(value, CHARACTERISTIC_LENGTHS, where),
    "youngs_modulus": lambda value, where: _number(value, where, positive=True),
    "seed": lambda value, where: _integer(value, where, minimum=0),
    "lid_speed": lambda value, where: _number(value, where, positive=True),
    "side_pressure": lambda value, where: _number(value, where, positive=True),
    "max_strain": lambda value, where: _fraction_below_one(value, where, minimum_included=False),
    "dt_fraction": lambda value, where: _number(value, where, positive=True),
    "output_every": lambda value, where: _integer(value, where, minimum=1),
    "settle_speed": lambda value, where: _number(value, where, positive=True),
    "min_settle_time": lambda value, where: _number(value, where, non_negative=True),
    "max_settle_time": lambda value, where: _number(value, where, positive=True),
    "gravity": lambda value, where: _number(value, where, non_negative=True),
    "density": lambda value, where: _number(value, where, positive=True),
    "wall_density": lambda value, where: _number(value, where, positive=True),
    "friction": lambda value, where: _number(value, where, non_negative=True),
    "damping": lambda value, where: _number(value, where, non_negative=True),
    "servo_mass_factor": lambda value, where: _number(value, where, positive=True),
    "preparation": lambda value, where: _choice(value, PREPARATIONS, where),
    "gear_values": lambda value, where: _choice(value, (3, 5), where),
    "tangential_damping": lambda value, where: _number(value, where, non_negative=True),
    "max_overlap_fraction": _overlap_fraction,
}
"""BiaxialCell field -> parser ``(value, where) -> value`` raising SceneError that names
``where`` (the scene's parsers: wrong types, NaN and inf, values out of range)."""


def check_cell_values(values: dict, name=lambda key: key) -> None:
    """Raise SceneError at the first value of ``values`` (BiaxialCell fields, any subset) of
    the wrong type or out of range (:data:`CELL_SCHEMA`).

    Parameters
    ----------
    values : dict
        Field name -> value.
    name : callable, optional
        Field name -> the name of the value in the message: the key as it appears in a file
        (``"biaxial_cell.seed"``) or the command-line flag (``"--seed"``). Default: the field.
    """
    for key, value in values.items():
        CELL_SCHEMA[key](value, name(key))


def _check_monomers(constriction: float, monomers: int, where: str) -> None:
    """SceneError naming ``where`` unless the ``monomers`` of a particle with this
    constriction are convex (docs/model.md#particle-shapes)."""
    if monomers == 1 and constriction > 0.0:
        raise SceneError(f"{where}: a constricted particle (constriction {constriction:g}) needs 4 monomers "
                         f"(or 2 up to {shapes.HALVES_CONVEX_LIMIT:.4f}), got 1")
    if monomers == 2 and constriction > shapes.HALVES_CONVEX_LIMIT:
        raise SceneError(f"{where}: two halves are convex only up to constriction "
                         f"{shapes.HALVES_CONVEX_LIMIT:.4f}, got {constriction:g}; use 4 monomers")


def changed_cell(base: "BiaxialCell", changes: dict, name=lambda key: key) -> "BiaxialCell":
    """``base`` with ``changes`` (BiaxialCell fields) applied, every bad value named by ``name``.

    A value that conflicts with one of ``base`` (a constriction with the base's one monomer) is
    named as the change that causes the conflict. Raises SceneError (see
    :func:`check_cell_values`).
    """
    check_cell_values(changes, name)
    if "constriction" in changes or "monomers" in changes:
        _check_monomers(changes.get("constriction", base.constriction), changes.get("monomers", base.monomers),
                        name("monomers" if "monomers" in changes else "constriction"))
    return replace(base, **changes)


PAPER_CELL = BiaxialCell()
"""The paper's cell (§3, Tab. 1): 1400 particles, lid 0.01 m/s to 10 % strain, a sample every
1000 steps."""

QUICK_CELL = replace(PAPER_CELL, particles=150, max_strain=0.06, output_every=200, max_settle_time=1.5)
"""The embedded default of ``refdem run biaxial``: 150 dodecagons compressed to 6 % strain, a
few minutes on two cores, otherwise the paper's settings."""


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
        contact=ContactLaw(youngs_modulus=cell.youngs_modulus, damping=cell.damping,
                           friction=0.0 if phase == "preparation" and cell.preparation == "frictionless" else cell.friction,
                           tangential_damping=cell.tangential_damping,
                           characteristic_length=cell.characteristic_length),
        integration=Integration(dt_fraction=cell.dt_fraction, gear_values=cell.gear_values),
        output=Output(every=cell.output_every),
        gravity=(0.0, -cell.gravity),
        density=cell.density,
        wall_density=cell.wall_density,
        servo_mass_factor=cell.servo_mass_factor,
        max_overlap_fraction=cell.max_overlap_fraction,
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


def prepare(cell: BiaxialCell, out_dir: Path, progress: bool = False, engine: str | None = None) -> dict:
    """Run (or reload) the preparation; returns the prepared state (``prepared.npz``).

    ``engine`` defaults to :func:`refdem.simulation.preferred_engine`. Besides the state it
    records the wall and CPU seconds of the call that finished it.
    """
    prepared_path = out_dir / "prepared.npz"
    if prepared_path.exists():
        return load_npz(prepared_path)
    simulation = Simulation(cell_scene(cell, "preparation"), engine=engine or preferred_engine())
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    minimum_steps = int(cell.min_settle_time / simulation.dt)

    def settled(simulation: Simulation) -> bool:
        return simulation.state.step >= minimum_steps and is_settled(simulation, cell, thickness)

    cpu_started = time.process_time()
    result = run_with_output(
        simulation, out_dir / "preparation", int(cell.max_settle_time / simulation.dt), resume=True,
        observers=(cell_observer(thickness, None),), progress=progress, stop_when=settled,
        describe=lambda s: f"preparation, rms speed {_rms_speed(s):.2e} m/s",
    )
    state = simulation.state
    prepared = {
        "position": state.position[4:], "angle": state.angle[4:],
        "velocity": state.velocity[4:], "angular_velocity": state.angular_velocity[4:],
        "walls": state.position[:4], "time": np.array(state.time), "settled": np.array(settled(simulation)),
        "servo_body": simulation.model.servo.body,
        "wall_seconds": np.array(result.seconds), "cpu_seconds": np.array(time.process_time() - cpu_started),
    }
    prepared.update({PREPARED_STATE_PREFIX + key: value for key, value in state.to_arrays().items()})
    save_npz(prepared_path, prepared)
    return prepared


def continued_state(simulation: Simulation, prepared: dict, lid_velocity: np.ndarray,
                    preparation_dt: float | None = None) -> State:
    """The prepared state as the first state of the compression ``simulation``.

    Everything of the preparation's last step carries over (positions, velocities, Nordsieck
    vectors of the free bodies, contact springs and areas, energy ledger, forces); the lid,
    servo-driven until now, moves at ``lid_velocity`` (2,) [m/s]; the side walls keep their
    servo speeds. Step and time restart at 0.

    Parameters
    ----------
    simulation : Simulation
        The compression simulation (same bodies, in the same order, as the preparation).
    prepared : dict
        What :func:`prepare` returns.
    preparation_dt : float, optional
        The preparation's time step [s], when the compression runs another time step or Gear
        order: the Nordsieck vectors are then rescaled to the compression's
        (:func:`refdem.integrate.rescaled_nordsieck`); by default the compression continues
        with the preparation's integrator.
    """
    arrays = {key[len(PREPARED_STATE_PREFIX):]: value for key, value in prepared.items()
              if key.startswith(PREPARED_STATE_PREFIX)}
    if not arrays:
        raise ValueError("prepared.npz holds no simulation state to continue from; delete it to prepare again")
    previous = State.from_arrays(arrays)
    lid = CellGeometry.lid
    velocity = previous.velocity.copy()
    velocity[lid] = lid_velocity
    servo_speed_of = dict(zip(np.asarray(prepared["servo_body"]).tolist(), previous.servo_speed))
    servo_speed = np.array([servo_speed_of[int(body)] for body in simulation.model.servo.body])
    nordsieck = previous.nordsieck
    if preparation_dt is not None:
        nordsieck = rescaled_nordsieck(nordsieck, simulation.dt / preparation_dt, simulation.model.integrator.values)
    return replace(previous, step=0, time=0.0, velocity=velocity, servo_speed=servo_speed, nordsieck=nordsieck)


def compression_simulation(cell: BiaxialCell, prepared: dict, engine: str | None = None,
                           preparation_dt: float | None = None) -> Simulation:
    """The compression of ``cell`` at its first step, continuing the ``prepared`` state
    (``engine`` defaults to :func:`refdem.simulation.preferred_engine`; ``preparation_dt``:
    see :func:`continued_state`)."""
    scene = cell_scene(cell, "compression", particle_state=prepared, wall_state=prepared["walls"])
    simulation = Simulation(scene, engine=engine or preferred_engine())
    simulation.state = continued_state(simulation, prepared, np.array([0.0, -cell.lid_speed]), preparation_dt)
    return simulation


def prepared_dimensions(prepared: dict) -> tuple[float, float]:
    """Inner width and height [m] of the cell at the end of the preparation."""
    walls = np.asarray(prepared["walls"])
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    return float(walls[3, 0] - walls[2, 0] - thickness), float(walls[1, 1] - walls[0, 1] - thickness)


def solid_area(cell: BiaxialCell) -> float:
    """Total area of the cell's particles [m²]."""
    return float(sum(template.area for template in _particle_templates(cell)[0]))


def compress(cell: BiaxialCell, out_dir: Path, prepared: dict, progress: bool = False, engine: str | None = None,
             on_output=None, preparation_dt: float | None = None):
    """Run (or resume) the compression to ``max_strain``; returns the RunResult.

    ``on_output(simulation, rows)`` is called at step 0 and after every CSV row (pictures,
    ParaView files; see :func:`refdem.runner.run_with_output`); ``preparation_dt``: see
    :func:`continued_state`."""
    simulation = compression_simulation(cell, prepared, engine, preparation_dt)
    thickness = WALL_THICKNESS_FACTOR * shapes.BASE_RADIUS
    initial_height = prepared_dimensions(prepared)[1]
    steps = int(math.ceil(cell.max_strain * initial_height / cell.lid_speed / simulation.dt))
    observer = cell_observer(thickness, initial_height)
    return run_with_output(
        simulation, out_dir / "compression", steps, resume=True, observers=(observer,), progress=progress,
        on_output=on_output,
        describe=lambda s: f"compression, strain {(initial_height - cell_dimensions(s, thickness)[1]) / initial_height:.4f}",
    )


def run_cell(cell: BiaxialCell, out_dir: str | Path, progress: bool = False, engine: str | None = None,
             on_output=None):
    """Preparation then compression in ``out_dir``, then ``summary.json``; both phases resume
    from what is already there.

    ``summary.json`` (:mod:`refdem.run_summary`) holds every strength measure, σ3's
    statistics, the servo's expected lag and the phases' wall and CPU seconds. A compression
    that stops (``SimulationError``, e.g. a runaway overlap when asperities are pulled
    through) gets a summary of what it reached, with the reason, before the error is raised
    again: the run counts as done and is not repeated. ``engine`` (default
    :func:`refdem.simulation.preferred_engine`) must be the one that wrote any checkpoint
    being resumed. ``on_output`` goes to the compression (:func:`compress`).
    """
    engine = engine or preferred_engine()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prepared = prepare(cell, out_dir, progress=progress, engine=engine)
    return compress_with_summary(cell, out_dir, prepared, engine, progress=progress, on_output=on_output)


def compress_with_summary(cell: BiaxialCell, out_dir: str | Path, prepared: dict, engine: str,
                          progress: bool = False, on_output=None, preparation_dt: float | None = None):
    """:func:`compress` ``prepared`` into ``out_dir``, then write ``summary.json`` (also when
    the compression stops with a ``SimulationError``, which is then raised again); returns
    the RunResult. ``preparation_dt``: see :func:`continued_state`."""
    wall_started, cpu_started = time.perf_counter(), time.process_time()

    def summarize(stopped: str | None = None) -> None:
        write_summary(cell, out_dir, prepared, solid_area(cell), prepared_dimensions(prepared), engine,
                      (time.perf_counter() - wall_started, time.process_time() - cpu_started), stopped)

    try:
        result = compress(cell, Path(out_dir), prepared, progress=progress, engine=engine, on_output=on_output,
                          preparation_dt=preparation_dt)
    except SimulationError as error:
        summarize(str(error))
        raise
    summarize()
    return result
