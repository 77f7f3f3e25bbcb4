"""ParaView time series: particles as polygons, contacts as lines, listed in ``.pvd`` files.

A frame at step n writes two VTK XML PolyData files into the series folder (format in
``docs/paraview.md``):

- ``particles_<n>.vtp``: one polygon per monomer, cell data ``body``, ``wall``, ``velocity``
  (3 components, z = 0), ``angular_velocity``, ``contact_force`` (vector sum of the contact
  forces on the body, 3 components) and ``contact_force_magnitude`` (Σ |f_c| on the body);
- ``contacts_<n>.vtp``: one line per monomer contact, from the centre of the first body to
  the centre of the second (a wall's end is the contact point), cell data ``body_p``,
  ``body_q``, ``normal_force``, ``tangential_force``, ``normal`` and ``force`` (on Q, 3
  components);

and rewrites ``particles.pvd`` and ``contacts.pvd``, which list every frame in the folder with
its time (step × dt). Rewriting the lists from the files present keeps them right after an
interrupted and resumed run (a resumed run writes the frames after its checkpoint again).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from refdem.io import atomic_write_text, write_vtp
from refdem.observables import ContactNetwork, contact_network
from refdem.render import monomer_polygons

SERIES = ("particles", "contacts")
FRAME_NAME = re.compile(r"^(particles|contacts)_(\d+)\.vtp$")


def _vectors(planar: np.ndarray) -> np.ndarray:
    """(K, 2) -> (K, 3) with z = 0, the form ParaView's glyphs expect."""
    return np.column_stack([planar, np.zeros(len(planar))])


def write_frame(simulation, folder: str | Path, network: ContactNetwork | None = None) -> tuple[Path, Path]:
    """Write the frame of the current step into ``folder`` and update the two ``.pvd`` lists.

    Returns the paths of the particle and the contact file.
    """
    folder = Path(folder)
    model, state = simulation.model, simulation.state
    network = network or contact_network(simulation)
    monomer_body = np.asarray(model.monomer_body)
    body_force = network.body_force()
    particles = write_vtp(folder / f"particles_{state.step:08d}.vtp", monomer_polygons(simulation), {
        "body": monomer_body,
        "wall": np.asarray(model.is_wall)[monomer_body],
        "velocity": _vectors(state.velocity[monomer_body]),
        "angular_velocity": state.angular_velocity[monomer_body],
        "contact_force": _vectors(body_force[monomer_body]),
        "contact_force_magnitude": network.body_force_magnitude()[monomer_body],
    })
    branch = network.branch_vector()
    start = np.where(network.is_particle[network.body_p][:, None], network.position[network.body_p], network.point)
    segments = [np.array([begin, begin + step]) for begin, step in zip(start, branch)]
    contacts = write_vtp(folder / f"contacts_{state.step:08d}.vtp", segments, {
        "body_p": network.body_p,
        "body_q": network.body_q,
        "normal_force": network.normal_force,
        "tangential_force": network.tangential_force,
        "normal": _vectors(network.normal),
        "force": _vectors(network.force),
    }, cell_type="lines")
    write_collections(folder, simulation.dt)
    return particles, contacts


def write_collections(folder: str | Path, dt: float) -> list[Path]:
    """Rewrite ``particles.pvd`` and ``contacts.pvd`` from the frames in ``folder``."""
    folder = Path(folder)
    frames = {name: [] for name in SERIES}
    for path in folder.glob("*_*.vtp"):
        match = FRAME_NAME.match(path.name)
        if match:
            frames[match.group(1)].append((int(match.group(2)), path.name))
    written = []
    for name in SERIES:
        entries = [f'    <DataSet timestep="{step * dt!r}" group="" part="0" file="{file}"/>'
                   for step, file in sorted(frames[name])]
        text = "\n".join(['<?xml version="1.0"?>',
                          '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                          "  <Collection>", *entries, "  </Collection>", "</VTKFile>", ""])
        written.append(atomic_write_text(folder / f"{name}.pvd", text))
    return written


class ParaviewSeries:
    """``on_output`` callback of :func:`refdem.runner.run_with_output`: a frame every
    ``every`` steps (at the output steps that are multiples of it), into ``folder``.

    Raises
    ------
    ValueError
        When ``every`` is not a positive multiple of the run's output interval ``output_every``
        (frames are written at output steps only, so that nothing costs time in the step).
    """

    def __init__(self, folder: str | Path, every: int, output_every: int):
        if every <= 0 or every % output_every:
            raise ValueError(f"--vtk-every must be a positive multiple of the output interval {output_every}, "
                             f"got {every}")
        self.folder = Path(folder)
        self.every = every

    def __call__(self, simulation, rows) -> None:
        if simulation.state.step % self.every == 0:
            write_frame(simulation, self.folder)
