"""Pictures of a biaxial run: observables against strain, force chains, contact-normal roses,
the force distribution, and the compression animation; and the recorder that collects what
they need at the output steps of the compression.

Files (in the run folder ``DIR``; the recorder's data in ``DIR/compression``):

- ``observables.png``: σ1, σ3 of the walls and the Love–Weber σ_yy, σ_xx; Z and Z_m; the
  fabric anisotropies, against the strain ε1;
- ``force_chains.png``: the contact network at the start of the compression, at the peak of
  σ1 and at the end: a line per touching pair of bodies from centre to centre (to the contact
  point for a wall), its width proportional to the pair's normal force, over faint outlines;
- ``contact_normals.png``: rose diagrams of the particle–particle contact normals at the
  start and at the peak (bars: share of contacts; line: share of the normal force);
- ``force_distribution.png``: the distribution of f/⟨f⟩ at the start, peak and end;
- ``compression.gif`` (with ``--animate``): particles coloured by Σ|f| (as in
  :mod:`refdem.render`), the strain in the title;
- ``prepared.png``: the prepared packing, particles coloured by the angle of their long axis,
  the normal forces as lines, the packing record in the title.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from refdem.io import load_npz, read_csv, save_npz, write_figure_png
from refdem.observables import ContactNetwork, contact_network, fabric
from refdem.paraview import ParaviewSeries, write_frame
from refdem.render import monomer_polygons, save_snapshot, snapshot, write_animation

MOMENTS = ("start", "peak", "end")
NETWORK_FILE = "network_{}.npz"
FRAMES_FOLDER = "frames"
ANIMATION_FRAMES = 60
"""Frames of ``compression.gif``, evenly spaced in strain."""
OUTLINE_COLOUR = "0.72"
WALL_COLOUR = "0.85"
CHAIN_COLOUR = "tab:red"
WIDEST_LINE = 4.0
"""Line width [points] of the largest normal force in a force-chain picture."""


@dataclass(frozen=True)
class NetworkPicture:
    """What a force-chain, rose or distribution picture shows of one state (C contacts).

    Attributes
    ----------
    polygons : list of ndarray, each (n_m, 2)
        Monomer outlines [m].
    monomer_is_wall : ndarray of bool, shape (M,)
    start, end : ndarray, shape (C, 2)
        Ends of each contact's line: the bodies' centres, or the contact point for a
        boundary body [m].
    body_p, body_q : ndarray of int, shape (C,)
    normal : ndarray, shape (C, 2)
    normal_force : ndarray, shape (C,)
        [N].
    between_particles : ndarray of bool, shape (C,)
    strain : float
    """

    polygons: list
    monomer_is_wall: np.ndarray
    start: np.ndarray
    end: np.ndarray
    body_p: np.ndarray
    body_q: np.ndarray
    normal: np.ndarray
    normal_force: np.ndarray
    between_particles: np.ndarray
    strain: float


def capture(simulation, network: ContactNetwork, strain: float) -> NetworkPicture:
    """The picture data of ``simulation`` now (``network``: its contact network)."""
    start = np.where(network.is_particle[network.body_p][:, None], network.position[network.body_p], network.point)
    model = simulation.model
    return NetworkPicture(monomer_polygons(simulation), np.asarray(model.is_wall)[model.monomer_body], start,
                          start + network.branch_vector(), network.body_p, network.body_q, network.normal,
                          network.normal_force, network.between_particles, float(strain))


def save_picture(picture: NetworkPicture, path: str | Path) -> Path:
    counts = np.array([len(polygon) for polygon in picture.polygons], dtype=np.int64)
    vertices = np.full((len(counts), int(counts.max(initial=0)), 2), np.nan)
    for index, polygon in enumerate(picture.polygons):
        vertices[index, : len(polygon)] = polygon
    return save_npz(path, {"vertices": vertices, "counts": counts, "monomer_is_wall": picture.monomer_is_wall,
                           "start": picture.start, "end": picture.end, "body_p": picture.body_p,
                           "body_q": picture.body_q, "normal": picture.normal, "normal_force": picture.normal_force,
                           "between_particles": picture.between_particles, "strain": np.array(picture.strain)})


def load_picture(path: str | Path) -> NetworkPicture:
    arrays = load_npz(path)
    polygons = [arrays["vertices"][index, :count] for index, count in enumerate(arrays["counts"])]
    return NetworkPicture(polygons, arrays["monomer_is_wall"].astype(bool), arrays["start"], arrays["end"],
                          arrays["body_p"], arrays["body_q"], arrays["normal"], arrays["normal_force"],
                          arrays["between_particles"].astype(bool), float(arrays["strain"]))


class CompressionRecorder:
    """``on_output`` of the compression (:func:`refdem.biaxial.compress`): one contact
    evaluation per output step serves

    - the force-chain data ``network_start.npz`` (step 0), ``network_peak.npz`` (rewritten
      whenever σ1 exceeds every earlier sample) and ``network_end.npz`` (every output step);
    - the ParaView series every ``vtk_every`` steps (``DIR/paraview``), if given;
    - with ``animate``, a snapshot whenever the strain passes the next of ``ANIMATION_FRAMES``
      even steps up to ``max_strain`` (``frames/``).

    Parameters
    ----------
    folder : path
        The compression folder.
    output_every : int
        The run's output interval (``vtk_every`` must be a multiple of it).
    """

    def __init__(self, folder: str | Path, max_strain: float, output_every: int, vtk_every: int = 0,
                 animate: bool = False):
        self.folder = Path(folder)
        self.max_strain = max_strain
        self.paraview = ParaviewSeries(self.folder / "paraview", vtk_every, output_every) if vtk_every else None
        self.animate = animate

    def __call__(self, simulation, rows) -> None:
        row = rows[-1]
        network = contact_network(simulation)
        picture = capture(simulation, network, row["strain"])
        step = simulation.state.step
        if step == 0:
            save_picture(picture, self.folder / NETWORK_FILE.format("start"))
        if all(row["sigma1"] > earlier["sigma1"] for earlier in rows[:-1]):
            save_picture(picture, self.folder / NETWORK_FILE.format("peak"))
        save_picture(picture, self.folder / NETWORK_FILE.format("end"))
        if self.paraview is not None and step % self.paraview.every == 0:
            write_frame(simulation, self.paraview.folder, network)
        if self.animate and self._frame_due(rows):
            save_snapshot(snapshot(simulation, network), self.folder / FRAMES_FOLDER / f"step_{step:08d}.npz")

    def _frame_due(self, rows) -> bool:
        """The strain has passed a frame mark since the previous row (or this is step 0)."""
        if len(rows) == 1:
            return True
        spacing = self.max_strain / ANIMATION_FRAMES
        return math.floor(rows[-1]["strain"] / spacing) > math.floor(rows[-2]["strain"] / spacing)


# ---------------------------------------------------------------------------- pictures
def write_observables_png(csv_path: str | Path, png_path: str | Path, title: str) -> Path:
    """σ1, σ3 and the Love–Weber components; Z and Z_m; anisotropies; against strain."""
    from matplotlib.figure import Figure

    columns = read_csv(csv_path)
    strain = 100 * columns["strain"]
    figure = Figure(figsize=(6.5, 8), layout="constrained")
    stress_axes, coordination_axes, fabric_axes = figure.subplots(3, 1, sharex=True)
    stress_axes.plot(strain, columns["sigma1"], color="tab:red", label="σ1 (lid)")
    stress_axes.plot(strain, columns["syy"], color="tab:red", linestyle="--", label="σ_yy (Love–Weber)")
    stress_axes.plot(strain, 0.5 * (columns["sigma3_left"] + columns["sigma3_right"]), color="tab:blue",
                     label="σ3 (side walls)")
    stress_axes.plot(strain, columns["sxx"], color="tab:blue", linestyle="--", label="σ_xx (Love–Weber)")
    stress_axes.set_ylabel("stress [N/m]\n(compression > 0)")
    stress_axes.legend(fontsize=8, ncols=2)
    stress_axes.set_title(title, fontsize=9)
    coordination_axes.plot(strain, columns["Z"], color="black", label="Z (all particles)")
    coordination_axes.plot(strain, columns["Z_m"], color="tab:green", label="Z_m (without rattlers)")
    coordination_axes.set_ylabel("contacts per particle")
    rattler_axes = coordination_axes.twinx()
    rattler_axes.plot(strain, 100 * columns["rattler_fraction"], color="0.6", linestyle=":", label="rattlers")
    rattler_axes.set_ylabel("rattlers [%]", color="0.4")
    handles = coordination_axes.get_legend_handles_labels()
    extra = rattler_axes.get_legend_handles_labels()
    coordination_axes.legend(handles[0] + extra[0], handles[1] + extra[1], fontsize=8)
    fabric_axes.plot(strain, columns["fabric_a"], color="tab:purple", label="a (contact normals)")
    fabric_axes.plot(strain, columns["force_fabric_a"], color="tab:orange", label="a_N (normal-force weighted)")
    fabric_axes.set_ylabel("fabric anisotropy")
    fabric_axes.set_xlabel("strain ε1 [%]")
    fabric_axes.legend(fontsize=8)
    return write_figure_png(png_path, figure, colours=64)


def _pair_lines(picture: NetworkPicture):
    """One line per touching body pair (a wall contact keeps its own line): ends (K, 2, 2)
    and the summed normal force (K,)."""
    keys = np.where(picture.between_particles, picture.body_p * (1 << 32) + picture.body_q, -1 - np.arange(
        len(picture.body_p)))
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    force = np.bincount(inverse.ravel(), picture.normal_force, len(first))
    return np.stack([picture.start[first], picture.end[first]], axis=1), force


def _particle_bounds(picture: NetworkPicture) -> tuple[np.ndarray, np.ndarray]:
    """Lower-left and upper-right corners (2,) of the particles' outlines [m]."""
    points = np.concatenate([polygon for polygon, wall in zip(picture.polygons, picture.monomer_is_wall) if not wall])
    return points.min(axis=0), points.max(axis=0)


def draw_force_chains(picture: NetworkPicture, ax, largest_force: float, view) -> None:
    """Contact lines (width ∝ normal force, ``largest_force`` at ``WIDEST_LINE``) over faint
    particle outlines and light walls; ``view`` = (lower (2,), upper (2,)) corners [m]."""
    from matplotlib.collections import LineCollection, PolyCollection

    walls = [polygon for polygon, wall in zip(picture.polygons, picture.monomer_is_wall) if wall]
    particles = [polygon for polygon, wall in zip(picture.polygons, picture.monomer_is_wall) if not wall]
    ax.add_collection(PolyCollection(walls, facecolors=WALL_COLOUR, edgecolors="none"))
    ax.add_collection(PolyCollection(particles, facecolors="none", edgecolors=OUTLINE_COLOUR, linewidths=0.4))
    segments, force = _pair_lines(picture)
    ax.add_collection(LineCollection(segments, linewidths=WIDEST_LINE * force / largest_force, colors=CHAIN_COLOUR,
                                     capstyle="round"))
    _frame(ax, *view, 0.04)


def _frame(ax, lower, upper, margin_fraction: float) -> None:
    """Show the box from ``lower`` to ``upper`` (2,) [m] with a margin of ``margin_fraction`` of
    its larger side, to scale and without ticks."""
    margin = margin_fraction * float(np.max(upper - lower))
    ax.set_xlim(lower[0] - margin, upper[0] + margin)
    ax.set_ylim(lower[1] - margin, upper[1] + margin)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def load_moments(folder: str | Path) -> dict[str, NetworkPicture]:
    """The recorded start, peak and end pictures of a compression folder."""
    return {moment: load_picture(Path(folder) / NETWORK_FILE.format(moment)) for moment in MOMENTS}


def write_force_chains_png(pictures: dict[str, NetworkPicture], png_path: str | Path, title: str) -> Path:
    """Force chains at the start, peak and end side by side, one width scale for all."""
    from matplotlib.figure import Figure

    largest = max(float(_pair_lines(picture)[1].max(initial=0.0)) for picture in pictures.values()) or 1.0
    bounds = [_particle_bounds(picture) for picture in pictures.values()]
    view = (np.min([lower for lower, _ in bounds], axis=0), np.max([upper for _, upper in bounds], axis=0))
    figure = Figure(figsize=(4.2 * len(pictures), 4.8), layout="constrained")
    for ax, (moment, picture) in zip(np.atleast_1d(figure.subplots(1, len(pictures))), pictures.items()):
        draw_force_chains(picture, ax, largest, view)
        ax.set_title(f"{moment}: ε1 = {100 * picture.strain:.2f} %", fontsize=9)
    figure.suptitle(f"{title}: line width ∝ normal force (widest {largest:.3g} N)", fontsize=9)
    return write_figure_png(png_path, figure, colours=64)


ROSE_BINS = 36


def write_rose_png(pictures: dict[str, NetworkPicture], png_path: str | Path, title: str) -> Path:
    """Rose diagrams of the particle–particle contact normals (each normal n counted as n
    and -n): bars the share of contacts per direction, line the share of normal force."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    figure = Figure(figsize=(4.2 * len(pictures), 4.6), layout="constrained")
    axes = [figure.add_subplot(1, len(pictures), index + 1, projection="polar") for index in range(len(pictures))]
    edges = np.linspace(0.0, 2 * np.pi, ROSE_BINS + 1)
    width = edges[1] - edges[0]
    for ax, (moment, picture) in zip(axes, pictures.items()):
        normal = picture.normal[picture.between_particles]
        force = picture.normal_force[picture.between_particles]
        angle = np.arctan2(normal[:, 1], normal[:, 0])
        both = np.concatenate([angle, angle + np.pi]) % (2 * np.pi)
        counts, _ = np.histogram(both, edges)
        forces, _ = np.histogram(both, edges, weights=np.concatenate([force, force]))
        ax.bar(edges[:-1] + width / 2, counts / max(counts.sum(), 1), width=width, color="tab:purple", alpha=0.6,
               label="contacts")
        closed = np.append(forces, forces[0]) / max(forces.sum(), 1e-300)
        ax.plot(np.append(edges[:-1] + width / 2, edges[0] + width / 2), closed, color="tab:orange",
                label="normal force")
        _, anisotropy, direction = fabric(normal)
        ax.set_title(f"{moment}: ε1 = {100 * picture.strain:.2f} %\na = {anisotropy:.3f} at {direction:.0f}°",
                     fontsize=9)
        ax.yaxis.set_major_locator(MaxNLocator(3))  # few radial labels: they share the plot with the bars
        ax.set_rlabel_position(67.5)
        ax.tick_params(labelsize=7)
    axes[-1].legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.15, -0.12))
    figure.suptitle(f"{title}: contact-normal directions (share per {360 / ROSE_BINS:.0f}° bin)", fontsize=9)
    return write_figure_png(png_path, figure, colours=64)


def write_force_distribution_png(pictures: dict[str, NetworkPicture], png_path: str | Path, title: str) -> Path:
    """Probability density of f/⟨f⟩ of the particle–particle normal forces (log scale)."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogLocator, NullFormatter

    figure = Figure(figsize=(6, 4), layout="constrained")
    ax = figure.subplots()
    ratios = {}
    for moment, picture in pictures.items():
        force = picture.normal_force[picture.between_particles]
        ratios[moment] = force / force.mean() if len(force) and force.mean() > 0 else np.zeros(0)
    largest = max(float(ratio.max(initial=1.0)) for ratio in ratios.values())
    edges = np.linspace(0.0, math.ceil(largest * 4) / 4, max(8, math.ceil(largest * 4)) + 1)
    styles = {"start": dict(linewidth=1.2), "peak": dict(linewidth=3.0, alpha=0.6), "end": dict(linewidth=1.2)}
    for moment, ratio in ratios.items():
        density, _ = np.histogram(ratio, edges, density=True)
        ax.stairs(np.where(density > 0, density, np.nan), edges, label=f"{moment} ({len(ratio)} contacts)",
                  **styles.get(moment, {}))
    densities = [value for ratio in ratios.values() for value in np.histogram(ratio, edges, density=True)[0]
                 if value > 0]
    ax.set_yscale("log")
    if densities:  # whole decades, so that at least two are labelled
        ax.set_ylim(10.0 ** math.floor(math.log10(min(densities))), 10.0 ** math.ceil(math.log10(max(densities))))
    ax.yaxis.set_major_locator(LogLocator(base=10))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("f / ⟨f⟩ (normal force, particle–particle contacts)")
    ax.set_ylabel("probability density")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return write_figure_png(png_path, figure, colours=64)


def write_compression_gif(folder: str | Path, gif_path: str | Path, title: str) -> Path:
    """``compression.gif`` from the recorded frames, the strain of each in its title."""
    columns = read_csv(Path(folder) / "timeseries.csv")
    strain = dict(zip(columns["step"].astype(int).tolist(), columns["strain"].tolist()))
    return write_animation(Path(folder) / FRAMES_FOLDER, gif_path,
                           title=lambda step, shot: f"{title}\nε1 = {100 * strain[step]:.2f} %")


def write_run_pictures(compression_folder: str | Path, out_dir: str | Path, title: str,
                       animate: bool = False) -> list[Path]:
    """Every picture of a recorded compression into ``out_dir``; returns the files."""
    compression_folder, out_dir = Path(compression_folder), Path(out_dir)
    written = [write_observables_png(compression_folder / "timeseries.csv", out_dir / "observables.png", title)]
    missing = [moment for moment in MOMENTS if not (compression_folder / NETWORK_FILE.format(moment)).exists()]
    if missing:
        print(f"[refdem] {compression_folder} has no recorded network at the {', '.join(missing)} (a run resumed "
              "from one that did not record it): no force-chain, rose and distribution pictures", file=sys.stderr)
    else:
        moments = load_moments(compression_folder)
        written += [
            write_force_chains_png(moments, out_dir / "force_chains.png", title),
            write_rose_png({moment: moments[moment] for moment in ("start", "peak")},
                           out_dir / "contact_normals.png", title),
            write_force_distribution_png(moments, out_dir / "force_distribution.png", title),
        ]
    if animate:
        written.append(write_compression_gif(compression_folder, out_dir / "compression.gif", title))
    return written


ORIENTATION_COLOURS = "twilight"
"""Cyclic colour map of the long axes' angle (mod 180°) in ``prepared.png``."""


def draw_prepared(ax, simulation):
    """Draw the state of ``simulation`` on ``ax``: particles coloured by the angle of their long
    axis (mod 180°), the normal forces as black lines (width ∝ force; the widest
    :data:`WIDEST_LINE` up to 400 particles, thinner as 1/√N above), the walls light grey;
    returns the colour scale (a ScalarMappable, for a colour bar)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import Normalize

    picture = capture(simulation, contact_network(simulation), 0.0)
    angle = np.degrees(simulation.state.angle[simulation.model.monomer_body]) % 180.0
    colours = ScalarMappable(Normalize(0.0, 180.0), ORIENTATION_COLOURS)
    particles = [index for index, wall in enumerate(picture.monomer_is_wall) if not wall]
    ax.add_collection(PolyCollection([picture.polygons[index] for index in particles],
                                     facecolors=colours.to_rgba(angle[particles]), edgecolors="none"))
    ax.add_collection(PolyCollection([polygon for polygon, wall in zip(picture.polygons, picture.monomer_is_wall)
                                      if wall], facecolors=WALL_COLOUR, edgecolors="none"))
    segments, force = _pair_lines(picture)
    widest = WIDEST_LINE * min(1.0, 20.0 / np.sqrt(len(simulation.model.free)))
    ax.add_collection(LineCollection(segments, linewidths=widest * force / (force.max(initial=0.0) or 1.0),
                                     colors="black", capstyle="round"))
    _frame(ax, *_particle_bounds(picture), 0.05)
    return colours


def write_prepared_png(simulation, png_path: str | Path, title: str, packing: dict, dpi: int = 90) -> Path:
    """``prepared.png``: the prepared packing (the compression's first state ``simulation``,
    :func:`draw_prepared`) with the packing record ``packing``
    (:func:`refdem.biaxial.evaluation.packing_record`) in the title."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(5.6, 5.4), layout="constrained")
    ax = figure.subplots()
    colours = draw_prepared(ax, simulation)
    figure.colorbar(colours, ax=ax, shrink=0.6, label="long axis from the horizontal [°]")
    ax.set_title(f"{title}\nφ {packing['packing_fraction']:.3f}, h/w {packing['aspect']:.3f}, "
                 f"⟨cos 2θ⟩ {packing['orientation_order']:+.2f}, fabric a {packing['fabric_a']:.3f}, "
                 f"Z {packing['coordination']:.2f}\nσ1 {packing['sigma1']:.0f}, σ3 {packing['sigma3_left']:.0f} / "
                 f"{packing['sigma3_right']:.0f} N/m, rms speed {packing['rms_speed']:.1e} m/s", fontsize=8)
    return write_figure_png(png_path, figure, dpi=dpi, colours=64)


def write_prepared_picture(cell, folder: str | Path, engine: str | None = None) -> Path:
    """``folder/prepared.png`` of the finished run of ``cell`` in ``folder`` (its
    ``prepared.npz`` and ``summary.json``)."""
    from refdem.biaxial.compression import compression_simulation
    from refdem.biaxial.preparation import PREPARED, Prepared
    from refdem.biaxial.summary import read_summary

    folder = Path(folder)
    simulation = compression_simulation(cell, Prepared.load(folder / PREPARED), engine)
    return write_prepared_png(simulation, folder / "prepared.png", folder.name,
                              read_summary(folder)["preparation"]["packing"])
