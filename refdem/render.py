"""Pictures of a simulation: force-coloured snapshots (PNG), animations (GIF), VTK files.

The colour of a particle is the sum of the magnitudes of the contact forces acting on its
monomers, ``sum_c |f_c|`` [N] over all contacts c of the body, from a fresh contact
evaluation (detection + force law) at the current state — the net force
``state.body_force`` would be near zero for a particle in a static packing.
Walls (``is_wall``) are drawn grey.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from refdem.io import load_npz, save_npz, write_figure_png, write_vtp
from refdem.kinematics import world_polygons
from refdem.observables import contact_network

WALL_COLOUR = "0.55"
COLOUR_MAP = "viridis"


@dataclass(frozen=True)
class Snapshot:
    """What a picture shows, for M monomers of B bodies.

    Attributes
    ----------
    polygons : list of ndarray, each (n_m, 2)
        World vertices of every monomer [m].
    monomer_body : ndarray of int, shape (M,)
    is_wall : ndarray of bool, shape (B,)
    force_magnitude : ndarray, shape (B,)
        Sum of contact force magnitudes on each body [N].
    time : float
        Simulated time [s].
    """

    polygons: list
    monomer_body: np.ndarray
    is_wall: np.ndarray
    force_magnitude: np.ndarray
    time: float


def contact_force_magnitude(simulation) -> np.ndarray:
    """Sum of |contact force| on each body (B,) [N] at the current state of ``simulation``.

    The contact springs (tangential memory) are taken from ``simulation.state.memory``,
    so the friction forces are those the next step would start from.
    """
    return contact_network(simulation).body_force_magnitude()


def monomer_polygons(simulation) -> list[np.ndarray]:
    """World vertices (n_m, 2) of every monomer of ``simulation`` now [m]."""
    model, state = simulation.model, simulation.state
    world = world_polygons(model.body_frame, model.monomer_body, state.position, state.angle)
    return [np.column_stack([world.x[: world.count[m], m], world.y[: world.count[m], m]])
            for m in range(model.monomer_count)]


def snapshot(simulation, network=None) -> Snapshot:
    """The current state of ``simulation`` as a :class:`Snapshot` (``network``: its
    :func:`~refdem.observables.contact_network` if already evaluated)."""
    model, state = simulation.model, simulation.state
    network = network or contact_network(simulation)
    return Snapshot(monomer_polygons(simulation), np.asarray(model.monomer_body), np.asarray(model.is_wall),
                    network.body_force_magnitude(), float(state.time))


def draw_snapshot(shot: Snapshot, ax, force_limit: float | None = None, view=None):
    """Draw ``shot`` on the matplotlib axes ``ax``; returns the particles' PolyCollection.

    Parameters
    ----------
    force_limit : float, optional
        Upper end of the colour scale [N]; default the largest particle value.
    view : (x_min, x_max, y_min, y_max), optional
        Axis limits [m]; default the particles' bounding box with a margin.
    """
    from matplotlib.collections import PolyCollection

    wall_monomer = shot.is_wall[shot.monomer_body]
    particle_polygons = [polygon for polygon, wall in zip(shot.polygons, wall_monomer) if not wall]
    wall_polygons = [polygon for polygon, wall in zip(shot.polygons, wall_monomer) if wall]
    values = shot.force_magnitude[shot.monomer_body[~wall_monomer]]
    limit = force_limit or float(values.max(initial=0.0)) or 1.0
    ax.add_collection(PolyCollection(wall_polygons, facecolors=WALL_COLOUR, edgecolors="none"))
    particles = PolyCollection(particle_polygons, array=values, cmap=COLOUR_MAP, clim=(0.0, limit),
                               edgecolors="none")
    ax.add_collection(particles)
    if view is None:
        points = np.concatenate(particle_polygons) if particle_polygons else np.zeros((1, 2))
        lower, upper = points.min(axis=0), points.max(axis=0)
        margin = 0.08 * float(np.max(upper - lower)) or 1.0
        view = (lower[0] - margin, upper[0] + margin, lower[1] - margin, upper[1] + margin)
    ax.set_xlim(view[0], view[1])
    ax.set_ylim(view[2], view[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return particles


def write_snapshot_png(shot: Snapshot, path: str | Path, title: str = "") -> Path:
    """PNG of ``shot`` with a colour bar of the contact force sum [N]."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6, 6), layout="constrained")
    ax = figure.subplots()
    particles = draw_snapshot(shot, ax)
    figure.colorbar(particles, ax=ax, label="Σ |contact force| per particle [N]")
    ax.set_title(title or f"t = {shot.time:.4g} s", fontsize=9)
    return write_figure_png(path, figure)


def write_snapshot_vtp(shot: Snapshot, path: str | Path) -> Path:
    """VTK PolyData of ``shot``: one cell per monomer with ``body``, ``wall`` and ``force``."""
    return write_vtp(path, shot.polygons, {
        "body": shot.monomer_body.astype(float),
        "wall": shot.is_wall[shot.monomer_body].astype(float),
        "force": shot.force_magnitude[shot.monomer_body],
    })


class SnapshotRecorder:
    """``on_output`` callback of :func:`refdem.runner.run_with_output`.

    At every output step it writes ``folder/step_<NNNNNNNN>.vtp`` (ParaView) and
    ``folder/step_<NNNNNNNN>.npz`` (for :func:`write_animation`).
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def __call__(self, simulation, rows) -> None:
        shot = snapshot(simulation)
        stem = self.folder / f"step_{simulation.state.step:08d}"
        write_snapshot_vtp(shot, stem.with_suffix(".vtp"))
        save_snapshot(shot, stem.with_suffix(".npz"))


def save_snapshot(shot: Snapshot, path: str | Path) -> Path:
    """``shot`` as npz (padded vertex arrays and vertex counts)."""
    counts = np.array([len(polygon) for polygon in shot.polygons], dtype=np.int64)
    vertices = np.full((len(shot.polygons), int(counts.max(initial=0)), 2), np.nan)
    for index, polygon in enumerate(shot.polygons):
        vertices[index, : len(polygon)] = polygon
    return save_npz(path, {"vertices": vertices, "counts": counts, "monomer_body": shot.monomer_body,
                           "is_wall": shot.is_wall, "force_magnitude": shot.force_magnitude,
                           "time": np.array(shot.time)})


def load_snapshot(path: str | Path) -> Snapshot:
    """Read a snapshot written by :func:`save_snapshot`."""
    arrays = load_npz(path)
    polygons = [arrays["vertices"][index, :count] for index, count in enumerate(arrays["counts"])]
    return Snapshot(polygons, arrays["monomer_body"], arrays["is_wall"].astype(bool),
                    arrays["force_magnitude"], float(arrays["time"]))


def write_animation(folder: str | Path, path: str | Path, fps: int = 10, title=None) -> Path:
    """Animated GIF of the snapshots ``folder/step_*.npz`` in step order (one colour scale).

    ``title(step, shot) -> str`` gives each frame's title (default: the time).
    """
    from matplotlib.animation import PillowWriter
    from matplotlib.figure import Figure

    files = sorted(Path(folder).glob("step_*.npz"))
    if not files:
        raise ValueError(f"no snapshots step_*.npz in {folder}")
    shots = [load_snapshot(file) for file in files]
    limit = max(float(shot.force_magnitude[~shot.is_wall].max(initial=0.0)) for shot in shots) or 1.0
    all_points = np.concatenate([np.concatenate([polygon for polygon, wall in
                                                 zip(shot.polygons, shot.is_wall[shot.monomer_body]) if not wall])
                                 for shot in shots])
    lower, upper = all_points.min(axis=0), all_points.max(axis=0)
    margin = 0.08 * float(np.max(upper - lower)) or 1.0
    view = (lower[0] - margin, upper[0] + margin, lower[1] - margin, upper[1] + margin)
    figure = Figure(figsize=(5, 5), layout="constrained")
    ax = figure.subplots()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps)
    with writer.saving(figure, str(path), dpi=80):
        for file, shot in zip(files, shots):
            ax.clear()
            draw_snapshot(shot, ax, force_limit=limit, view=view)
            step = int(file.stem.split("_")[1])
            ax.set_title(title(step, shot) if title else f"t = {shot.time:.4g} s", fontsize=9)
            writer.grab_frame()
    return path
