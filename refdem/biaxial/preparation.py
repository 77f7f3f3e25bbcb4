"""How a packing is prepared for the biaxial test (docs/biaxial.md §3).

A :class:`Protocol` places the generated particles in a start box and names its stages
(:class:`~refdem.biaxial.stages.Stage`); every protocol ends with the same
:func:`relaxation`, under gravity, with the cell's friction and all three moving walls on the
pressure servo, which ends when every end criterion holds (:mod:`refdem.biaxial.criteria`).
:func:`prepare` runs a protocol and returns a :class:`Prepared` packing with its record; a
packing that misses a criterion within ``max_settle_time`` raises
:class:`~refdem.biaxial.criteria.PreparationFailed` (unless the caller forces it). A new
protocol is a new :class:`Protocol` in :data:`PROTOCOLS`: the compression does not change.

The protocols (identical for every shape variant, seeded through the cell):

- ``isotropic``: from a square start box, the three moving walls close homothetically
  (width and height at the same relative rate), frictionless and without gravity, until the
  packing carries half of σ3; the servo then compacts it to σ3; then gravity and friction
  come on and it relaxes under the servo.
- ``deposited``: the particles rain under gravity, frictionless, into a box whose width gives
  a square packing; the lid, moved to just above the deposit, comes down onto it; then
  friction comes on and it relaxes under the servo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from refdem.biaxial import criteria
from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.generation import generate, grid_positions, square_columns
from refdem.biaxial.scenes import StageSetting, cell_scene
from refdem.biaxial.stages import Handover, Stage, StartBox, run_stage
from refdem.io import read_csv

SAMPLE_EVERY = 250
"""Steps between two samples of a preparation stage (and two decisions of its wall control)."""
APPROACH_SPEED = 1.0
"""Closing speed of the cell's height far from jamming [m/s]."""
APPROACH_SLOW_FRACTION = 0.6
"""Packing fraction from which the approach slows down, linearly, to a twentieth at 0.85."""
APPROACH_LOAD = 0.5
"""The approach ends when the mean wall stress reaches this fraction of σ3."""
COMPACTION_TIME = 0.3
"""Longest servo compaction of the isotropic protocol [s]."""
DEPOSIT_PACKING_FRACTION = 0.87
"""Packing fraction the deposited protocol's box width assumes for a square deposit."""
DEPOSITION_TIME = 1.5
"""Longest fall of the deposited protocol [s]."""
DEPOSIT_SPEED = 0.01
"""The fall ends when the rms particle speed is below this [m/s] (after the free-fall time)."""


def _wall_box(width: float, height: float) -> np.ndarray:
    """Wall centres (4, 2) whose inner faces lie on [0, width] × [0, height]."""
    half = 0.5 * LAYOUT.thickness
    position = np.zeros((4, 2))
    position[LAYOUT.floor] = (0.5 * width, -half)
    position[LAYOUT.lid] = (0.5 * width, height + half)
    position[LAYOUT.left] = (-half, 0.5 * height)
    position[LAYOUT.right] = (width + half, 0.5 * height)
    return position


def start_box(cell: BiaxialCell, positions: np.ndarray, width: float, height: float) -> StartBox:
    """The particles at rest at ``positions`` (N, 2) with their random orientations, in a box
    of inner size ``width`` × ``height`` [m]."""
    particles = {"position": positions, "angle": generate(cell).orientation,
                 "velocity": np.zeros((cell.particles, 2)), "angular_velocity": np.zeros(cell.particles)}
    return StartBox(particles, _wall_box(width, height), 3.0 * max(width, height))


def _stress(row: dict) -> np.ndarray:
    return np.array([row["sigma1"], row["sigma3_left"], row["sigma3_right"]])


def _packing_fraction(cell: BiaxialCell, row: dict) -> float:
    return generate(cell).solid_area / (row["width"] * row["height"])


def approach_control(cell: BiaxialCell, lid: bool = True, sides: bool = True):
    """Wall control closing the cell at :data:`APPROACH_SPEED`, slowed as the packing fraction
    rises from :data:`APPROACH_SLOW_FRACTION` and as the walls take up load.

    With both: homothetically (the sides close the width at the rate the lid closes the
    height, in proportion), so the cell keeps its aspect ratio.
    """

    def control(row: dict, simulation) -> np.ndarray:
        fraction = _packing_fraction(cell, row)
        slow = np.clip((0.85 - fraction) / (0.85 - APPROACH_SLOW_FRACTION), 0.05, 1.0)
        load = np.clip(1.0 - np.max(_stress(row)) / cell.side_pressure, 0.0, 1.0)
        speed = APPROACH_SPEED * slow * load
        velocity = np.zeros((4, 2))
        if lid:
            velocity[LAYOUT.lid] = (0.0, -speed)
        if sides:
            side_speed = 0.5 * speed * row["width"] / row["height"]
            velocity[LAYOUT.left] = (side_speed, 0.0)
            velocity[LAYOUT.right] = (-side_speed, 0.0)
        return velocity

    return control


def loaded(cell: BiaxialCell, walls: slice = slice(None)):
    """End condition: the mean stress of ``walls`` (of lid, left, right) reaches
    :data:`APPROACH_LOAD` × σ3 once the packing fraction is above :data:`APPROACH_SLOW_FRACTION`
    (a lid that meets one grain of a loose grid does not end an approach)."""

    def done(columns: dict, elapsed: float) -> bool:
        row = {key: values[-1] for key, values in columns.items()}
        return (_packing_fraction(cell, row) >= APPROACH_SLOW_FRACTION
                and float(np.mean(_stress(row)[walls])) >= APPROACH_LOAD * cell.side_pressure)

    return done


def walls_at_pressure(cell: BiaxialCell):
    """End condition: every wall stress within the criteria's tolerance of σ3 over the window."""

    def done(columns: dict, elapsed: float) -> bool:
        if columns["time"][-1] - columns["time"][0] < criteria.WINDOW * (1.0 - 1e-9):
            return False
        deviation = np.abs(np.vstack([columns["sigma1"], columns["sigma3_left"], columns["sigma3_right"]])
                           / cell.side_pressure - 1.0)
        return bool(np.max(deviation) <= criteria.STRESS_TOLERANCE)

    return done


def at_rest_after(fall_time: float, speed: float):
    """End condition: the fall has lasted ``fall_time`` [s] and the rms speed is below ``speed``."""

    def done(columns: dict, elapsed: float) -> bool:
        return elapsed >= fall_time and columns["rms_speed"][-1] < speed

    return done


def relaxation(cell: BiaxialCell) -> Stage:
    """The last stage of every protocol: gravity and the cell's friction on, lid and side walls
    on the servo; it ends when every end criterion holds over the window."""

    def done(columns: dict, elapsed: float) -> bool:
        return criteria.all_held(criteria.measured_criteria(columns, cell.side_pressure, cell.lid_speed, elapsed))

    return Stage(StageSetting("preparation/relaxation", gravity=True, friction=True, lid="pressure", sides="pressure",
                              output_every=SAMPLE_EVERY), max_time=math.inf, done=done)


@dataclass(frozen=True)
class Protocol:
    """A preparation protocol: where the particles start and the stages that follow.

    Attributes
    ----------
    name : str
    start : callable
        ``start(cell) -> StartBox``: the particles at rest in the start box.
    stages : callable
        ``stages(cell) -> tuple of Stage``, the last one :func:`relaxation`.
    """

    name: str
    start: Callable[[BiaxialCell], StartBox]
    stages: Callable[[BiaxialCell], tuple[Stage, ...]]


def isotropic_start(cell: BiaxialCell) -> StartBox:
    """The loose grid of the most nearly square shape, the box on its bounding box."""
    particles = generate(cell)
    columns = square_columns(cell.particles)
    rows = math.ceil(cell.particles / columns)
    return start_box(cell, grid_positions(cell.particles, columns, particles.spacing),
                          columns * particles.spacing, rows * particles.spacing)


def isotropic_stages(cell: BiaxialCell) -> tuple[Stage, ...]:
    return (
        Stage(StageSetting("preparation/approach", gravity=False, friction=False, lid="driven", sides="driven",
                           output_every=SAMPLE_EVERY), max_time=math.inf, done=loaded(cell),
              control=approach_control(cell)),
        Stage(StageSetting("preparation/compaction", gravity=False, friction=False, lid="pressure", sides="pressure",
                           output_every=SAMPLE_EVERY), max_time=COMPACTION_TIME, done=walls_at_pressure(cell)),
        relaxation(cell),
    )


def deposit_width(cell: BiaxialCell) -> float:
    """Inner width [m] of the deposited protocol's box: a square of the particles' area at
    :data:`DEPOSIT_PACKING_FRACTION`."""
    return math.sqrt(generate(cell).solid_area / DEPOSIT_PACKING_FRACTION)


def deposited_start(cell: BiaxialCell) -> StartBox:
    """A tall loose grid centred between side walls :func:`deposit_width` apart."""
    particles = generate(cell)
    width = deposit_width(cell)
    columns = max(int(width // particles.spacing), 1)
    rows = math.ceil(cell.particles / columns)
    positions = grid_positions(cell.particles, columns, particles.spacing)
    positions[:, 0] += 0.5 * (width - columns * particles.spacing)
    return start_box(cell, positions, width, rows * particles.spacing)


def lid_above_deposit(cell: BiaxialCell):
    """Stage start: the lid lowered until its inner face is half a grid spacing (1.1 of the
    largest half-axis) above the highest grain centre, where no grain can touch it; never
    raised."""

    def begin(handover: Handover) -> Handover:
        state = handover.state
        top = float(state.position[LAYOUT.first_particle:, 1].max()) + 0.5 * generate(cell).spacing
        position = state.position.copy()
        position[LAYOUT.lid, 1] = min(position[LAYOUT.lid, 1], top + 0.5 * LAYOUT.thickness)
        return replace(handover, state=replace(state, position=position))

    return begin


def deposited_stages(cell: BiaxialCell) -> tuple[Stage, ...]:
    particles = generate(cell)
    columns = max(int(deposit_width(cell) // particles.spacing), 1)
    height = math.ceil(cell.particles / columns) * particles.spacing
    fall_time = math.sqrt(2.0 * height / cell.gravity) if cell.gravity > 0 else 0.0
    return (
        Stage(StageSetting("preparation/deposition", gravity=True, friction=False, lid="fixed", sides="fixed",
                           output_every=SAMPLE_EVERY), max_time=DEPOSITION_TIME,
              done=at_rest_after(fall_time, DEPOSIT_SPEED)),
        Stage(StageSetting("preparation/lid", gravity=True, friction=False, lid="driven", sides="fixed",
                           output_every=SAMPLE_EVERY), max_time=math.inf, done=loaded(cell, slice(0, 1)),
              control=approach_control(cell, sides=False), begin=lid_above_deposit(cell)),
        relaxation(cell),
    )


PROTOCOLS = {
    "isotropic": Protocol("isotropic", isotropic_start, isotropic_stages),
    "deposited": Protocol("deposited", deposited_start, deposited_stages),
}
"""Protocol name (``BiaxialCell.preparation``) -> :class:`Protocol`."""


@dataclass(frozen=True)
class Prepared:
    """A prepared packing.

    Attributes
    ----------
    handover : Handover
        The state of the preparation's last step.
    criteria : tuple of Criterion
        The end criteria over the last window.
    stages : dict
        Stage name -> ``{"ended", "start_time", "seconds", "cpu_seconds"}``.
    cpu_seconds : float
        CPU seconds of the preparation, summed over its stages and every process that ran a
        part of one (NaN when a stage's record lacks them).
    """

    handover: Handover
    criteria: tuple
    stages: dict
    cpu_seconds: float

    @property
    def held(self) -> bool:
        return criteria.all_held(self.criteria)

    def save(self, path: str | Path) -> Path:
        return self.handover.save(path, criteria=criteria.criteria_record(self.criteria), stages=self.stages,
                                  cpu_seconds=self.cpu_seconds)

    @classmethod
    def load(cls, path: str | Path) -> "Prepared":
        handover, extra = Handover.load(path)
        measured = tuple(criteria.Criterion(name, value["value"], value["limit"], value["held"])
                         for name, value in extra["criteria"].items())
        return cls(handover, measured, extra["stages"], extra["cpu_seconds"])


PREPARED = "prepared.npz"


def prepare(cell: BiaxialCell, out_dir: str | Path, engine: str | None = None, progress: bool = False,
            step_limit: int | None = None) -> Prepared | None:
    """Run (or reload, or resume) the preparation protocol ``cell.preparation`` in
    ``out_dir/preparation/<stage>/``; the prepared packing goes to ``out_dir/prepared.npz``.

    Returns the :class:`Prepared` packing whether or not it met its end criteria (see
    :attr:`Prepared.held`); the caller decides what a failed preparation means. With
    ``step_limit``, the preparation stops at that step at the latest and returns None if it
    has not ended by then (``refdem rerun``).
    """
    out_dir = Path(out_dir)
    if (out_dir / PREPARED).exists():
        return Prepared.load(out_dir / PREPARED)
    protocol = PROTOCOLS[cell.preparation]
    handover, stages = protocol.start(cell), {}
    for stage in protocol.stages(cell):
        handover, stages[stage.setting.name] = run_stage(cell, stage, handover, out_dir, cell.max_settle_time,
                                                         engine=engine, progress=progress, step_limit=step_limit)
        if stages[stage.setting.name].get("cut"):
            return None
    relaxation_folder = out_dir / "preparation" / "relaxation"
    columns = read_csv(relaxation_folder / "timeseries.csv")
    inside = criteria.window_rows(columns["time"], criteria.WINDOW)
    window = {key: np.asarray(values)[inside] for key, values in columns.items()}
    measured = criteria.measured_criteria(window, cell.side_pressure, cell.lid_speed,
                                          float(columns["time"][-1] - columns["time"][0]))
    cpu_seconds = sum(stage.get("cpu_seconds", float("nan")) for stage in stages.values())
    prepared = Prepared(handover, measured, stages, cpu_seconds)
    prepared.save(out_dir / PREPARED)
    return prepared


def start_scene(cell: BiaxialCell, setting: StageSetting | None = None):
    """The scene of ``setting`` on the start box of ``cell``'s protocol; by default the
    relaxation's (gravity, the cell's friction, the three walls on the servo), in which the
    loose grid falls and is compacted: a busy scene for engine comparisons and benchmarks."""
    box = PROTOCOLS[cell.preparation].start(cell)
    return cell_scene(cell, setting or relaxation(cell).setting, box.particle_state, box.wall_position,
                      box.wall_length)
