"""Running one stage of a biaxial run and handing its state to the next (docs/biaxial.md §3–4).

A stage is a scene (:class:`~refdem.biaxial.scenes.StageSetting`), a wall control that sets
the velocities of its driven walls at every sample, and an end condition checked at every
sample. Its output folder holds its CSV, its scene and, once it has ended,
``stage_end.npz``: a run that is resumed skips every stage that has ended and resumes the
others from their checkpoints.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.observer import cell_observer
from refdem.biaxial.scenes import StageSetting, cell_scene
from refdem.integrate import rescaled_nordsieck
from refdem.io import load_npz, save_npz
from refdem.runner import run_with_output
from refdem.simulation import Simulation, preferred_engine
from refdem.state import State

STAGE_END = "stage_end.npz"


@dataclass(frozen=True)
class Handover:
    """The full simulation state at the end of a stage, and which bodies its servo drove.

    Attributes
    ----------
    state : State
        Every body's state, the Nordsieck vectors, contact springs, ledger, servo speeds.
    servo_body : ndarray of int, shape (S,)
        The bodies of ``state.servo_speed``, in its order.
    wall_length : float
        Length of the cell's walls [m].
    """

    state: State
    servo_body: np.ndarray
    wall_length: float

    def save(self, path: str | Path, **extra) -> Path:
        arrays = {f"state_{key}": value for key, value in self.state.to_arrays().items()}
        return save_npz(path, {**arrays, "servo_body": np.asarray(self.servo_body, dtype=np.int64),
                               "wall_length": np.array(self.wall_length),
                               "extra": np.array(json.dumps(extra))})

    @classmethod
    def load(cls, path: str | Path) -> tuple["Handover", dict]:
        """The handover saved at ``path`` and the ``extra`` record saved with it."""
        arrays = load_npz(path)
        state = State.from_arrays({key[len("state_"):]: value for key, value in arrays.items()
                                   if key.startswith("state_")})
        return (cls(state, np.asarray(arrays["servo_body"]), float(arrays["wall_length"])),
                json.loads(str(arrays["extra"])))

    def particle_state(self) -> dict:
        """``position``, ``angle``, ``velocity``, ``angular_velocity`` of the particles."""
        particles = slice(LAYOUT.first_particle, None)
        state = self.state
        return {"position": state.position[particles], "angle": state.angle[particles],
                "velocity": state.velocity[particles], "angular_velocity": state.angular_velocity[particles]}


def continued_state(simulation: Simulation, previous: Handover, wall_velocity: np.ndarray | None = None,
                    restart_clock: bool = False, previous_dt: float | None = None) -> State:
    """``previous`` as the first state of ``simulation`` (same bodies in the same order).

    Everything carries over: positions, velocities, Nordsieck vectors, contact springs and
    areas, energy ledger, forces. A wall whose servo drove it before and still does keeps its
    servo speed; a wall that the servo takes over starts with the speed it had along the
    servo's direction. The driven walls move at ``wall_velocity`` (4, 2) [m/s] (default: at
    rest), the fixed ones not at all.

    Parameters
    ----------
    restart_clock : bool
        Step and time restart at 0 (the compression counts its own time).
    previous_dt : float, optional
        The previous stage's time step [s], when ``simulation`` runs another one: the
        Nordsieck vectors are then rescaled (:func:`refdem.integrate.rescaled_nordsieck`).
    """
    model, state = simulation.model, previous.state
    velocity = state.velocity.copy()
    kinds = np.array([body.kind for body in simulation.scene.bodies[:LAYOUT.first_particle]])
    velocity[np.flatnonzero(kinds == "fixed")] = 0.0
    driven = np.flatnonzero(kinds == "driven")
    velocity[driven] = 0.0 if wall_velocity is None else np.asarray(wall_velocity)[driven]
    servo_speed = np.zeros(0)
    if model.servo is not None:
        servo_speed_of = dict(zip(np.asarray(previous.servo_body).tolist(), state.servo_speed.tolist()))
        servo_speed = np.array([servo_speed_of.get(int(body), float(state.velocity[body] @ direction))
                                for body, direction in zip(model.servo.body, model.servo.direction)])
    nordsieck = state.nordsieck
    if previous_dt is not None:
        nordsieck = rescaled_nordsieck(nordsieck, simulation.dt / previous_dt, model.integrator.values)
    clock = {"step": 0, "time": 0.0} if restart_clock else {}
    return replace(state, velocity=velocity, servo_speed=servo_speed, nordsieck=nordsieck, **clock)


@dataclass(frozen=True)
class StartBox:
    """Where a protocol's first stage starts: the particles at rest in a box.

    Attributes
    ----------
    particle_state : dict
        ``position`` (N, 2), ``angle`` (N,), ``velocity`` (N, 2), ``angular_velocity`` (N,).
    wall_position : ndarray, shape (4, 2)
        Wall centres (floor, lid, left, right).
    wall_length : float
        Length of every wall [m].
    """

    particle_state: dict
    wall_position: np.ndarray
    wall_length: float


def stage_simulation(cell: BiaxialCell, setting: StageSetting, previous: Handover | StartBox, engine: str | None,
                     **handover) -> Simulation:
    """The simulation of stage ``setting`` starting from ``previous``: a start box, or the
    state another stage handed over (``handover``: the options of :func:`continued_state`)."""
    if isinstance(previous, StartBox):
        scene = cell_scene(cell, setting, previous.particle_state, previous.wall_position, previous.wall_length)
        return Simulation(scene, engine=engine or preferred_engine())
    scene = cell_scene(cell, setting, previous.particle_state(), previous.state.position[:LAYOUT.first_particle],
                       previous.wall_length)
    simulation = Simulation(scene, engine=engine or preferred_engine())
    simulation.state = continued_state(simulation, previous, **handover)
    return simulation


def servo_bodies(simulation: Simulation) -> np.ndarray:
    servo = simulation.model.servo
    return np.zeros(0, dtype=np.int64) if servo is None else np.asarray(servo.body)


class RecentRows:
    """The CSV rows of the last ``window`` seconds as columns
    (:func:`refdem.biaxial.criteria.window_rows`), kept up to date by a stage's on_output."""

    def __init__(self, window: float):
        self.window = window
        self.rows: list[dict] = []

    def update(self, rows: list[dict]) -> None:
        self.rows = rows

    def columns(self) -> dict:
        last = self.rows[-1]["time"]
        start = len(self.rows) - 1
        while start > 0 and self.rows[start]["time"] > last - self.window * (1.0 - 1e-9):
            start -= 1
        recent = self.rows[start:]
        return {key: np.array([row[key] for row in recent]) for key in recent[0]}


@dataclass(frozen=True)
class Stage:
    """One stage of a preparation protocol.

    Attributes
    ----------
    setting : StageSetting
    max_time : float
        Longest the stage may run [s]; the protocol's budget may cut it shorter.
    done : callable
        ``done(columns, elapsed) -> bool`` on the CSV columns of the last ``window`` seconds
        and the seconds since the stage began; the stage ends at the first sample where it
        is True.
    control : callable, optional
        ``control(row, simulation) -> (4, 2) ndarray``: the driven walls' velocities [m/s]
        after the sample ``row`` (the walls of other kinds ignore theirs).
    window : float
        Seconds of rows ``done`` sees.
    begin : callable, optional
        ``begin(handover) -> Handover``: the state the stage starts from, made from the one
        the previous stage handed over (e.g. a wall moved where no grain touches it).
    """

    setting: StageSetting
    max_time: float
    done: Callable[[dict, float], bool]
    control: Callable[[dict, Simulation], np.ndarray] | None = None
    window: float = 0.05
    begin: Callable[[Handover], Handover] | None = None


def run_stage(cell: BiaxialCell, stage: Stage, previous: Handover | StartBox, out_dir: Path, deadline: float,
              engine: str | None = None, progress: bool = False,
              step_limit: int | None = None) -> tuple[Handover, dict]:
    """Run ``stage`` from ``previous`` in ``out_dir / stage.setting.name`` until its end
    condition holds, ``stage.max_time`` has passed or the preparation's time reaches
    ``deadline`` [s]; returns its last state and ``{"ended", "start_time", "seconds",
    "cpu_seconds"}`` (wall and CPU seconds over every process that ran a part of the stage).

    A stage that has ended before (its ``stage_end.npz`` exists) is not run again. With
    ``step_limit`` the stage stops at that step (counted from the preparation's start) at the
    latest; a stage cut short so is not saved as ended, and its record has ``"cut": True``.
    """
    folder = Path(out_dir) / stage.setting.name
    if (folder / STAGE_END).exists():
        return Handover.load(folder / STAGE_END)
    if stage.begin is not None and isinstance(previous, Handover):
        previous = stage.begin(previous)
    simulation = stage_simulation(cell, stage.setting, previous, engine)
    start_time = simulation.state.time
    end_time = min(start_time + stage.max_time, deadline)
    steps = simulation.state.step + max(int(round((end_time - start_time) / simulation.dt)), 0)
    steps -= (steps - simulation.state.step) % stage.setting.output_every
    cut = step_limit is not None and step_limit < steps
    if cut:
        steps = step_limit
    recent = RecentRows(stage.window)
    ended = []

    def on_output(simulation, rows):
        recent.update(rows)
        if stage.control is not None:
            driven = simulation.model.driven
            velocity = simulation.state.velocity.copy()
            velocity[driven] = stage.control(rows[-1], simulation)[driven]
            simulation.state = replace(simulation.state, velocity=velocity)

    def stop_when(simulation):
        if stage.done(recent.columns(), simulation.state.time - start_time):
            ended.append(True)
        return bool(ended)

    result = run_with_output(simulation, folder, steps, resume=True, observers=(cell_observer(),), progress=progress,
                             on_output=on_output, stop_when=stop_when,
                             describe=lambda s: f"{stage.setting.name}, t = {s.state.time:.3f} s")
    handover = Handover(simulation.state, servo_bodies(simulation), previous.wall_length)
    extra = {"ended": bool(ended), "start_time": start_time, "seconds": result.seconds,
             "cpu_seconds": result.cpu_seconds}
    if cut and not ended:
        return handover, {**extra, "cut": True}
    handover.save(folder / STAGE_END, **extra)
    return handover, extra
