"""The normal law's net work per impact: a map over impact angle, speed, shape and force point.

The paper's elastic force F = Y A / l along −∇A/|∇A| (docs/model.md#contact-law) is not the
gradient of a potential: the characteristic length l and the point of action move with the
overlap. After a contact has ended no energy is stored, so the ledger's ``law_net_work``
(docs/model.md#energy-ledger, eq. M18) is then the kinetic energy the law has created (> 0)
or removed (< 0) in that impact. This module measures it for frictionless, undamped binary
impacts and writes ``law_net_work.csv`` and ``law_net_work.png``::

    python -m refdem.verification.law_net_work --out docs/verification

The impact (:func:`impact_scene`): a target at rest and a projectile of the same shape, both
free. The target is turned so that its longest face (the first of them) faces up (+y). The
projectile is turned so that the same face faces down and then clockwise by a third of the
exterior angle at the face's right-hand vertex, so that this vertex leads and its two faces
meet the target's face at one third and two thirds of that angle (30° and 60° for the
square, as in check 4c; 10° and 20° for the dodecagon): a corner-on-face impact off the
centre line. The leading vertex first touches the middle of the target's face, 2.5 steps
after the start (a touch in the middle of a step). The projectile moves at ``speed`` along a
direction at ``angle`` from the face's inward normal, with its tangential component along +x
(0° is a normal impact, 90° grazing: the bodies would not meet, so the map stops at 85°).

Each value is converged in dt: it is computed at dt = T/50 and T/100 (T = π √(m / Y), m the
body mass, eq. M14) and at halved steps, down to T/800, until two successive values differ by
at most :data:`RELATIVE_TOLERANCE` of the finer one plus :data:`ABSOLUTE_TOLERANCE`; the finer
value is reported, with the coarser one and whether the criterion was met.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from refdem import paper_defaults, shapes
from refdem.io import read_csv, write_csv, write_figure_png
from refdem.model import contact_time
from refdem.scene import Scene
from refdem.simulation import ENGINES, Simulation, preferred_engine
from refdem.verification import core

SHAPES = ("square", "dodecagon", "elongated_dodecagon")
"""The shapes: a 1 cm square, the paper's dodecagon of base radius r = 5.5 mm (ε = 1), and
the elongated dodecagon ε = 1.8 (half axes r √ε and r / √ε, the same area)."""
SQUARE_SIDE = 0.01
"""Side of the square [m] (the verification checks' square)."""
ELONGATION = 1.8
"""Elongation ε of the elongated dodecagon (the paper's largest, refdem.shapes.ELONGATIONS)."""
ANGLES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0)
"""Impact angles [°] between the approach direction and the target face's inward normal."""
SPEEDS = (1e-3, 1e-2, 1e-1, 1.0)
"""Projectile speeds [m/s]."""
FORCE_POINTS = ("centroid", "chord_midpoint")
"""The two options ``force_point`` of the scene format."""
GEAR_VALUES = 5
"""Gear predictor–corrector with 5 values (4th order, the recommendation for elastic studies)."""
FIRST_FRACTION = 1 / 50
"""The coarsest step, dt = T/50."""
FINEST_FRACTION = 1 / 800
"""The finest step tried when the values have not converged before."""
RELATIVE_TOLERANCE = 1e-3
"""Converged: two successive values (dt and dt/2) differ by at most 0.1 % of the finer one …"""
ABSOLUTE_TOLERANCE = 1e-9
"""… plus 1e-9 of the initial kinetic energy (the smallest values, of near-symmetric slow
impacts, are ~1e-8; the rounding of the kinetic energy over ~1e4 steps is ~1e-12)."""
MAXIMUM_CONTACT_STEPS = 200_000
"""An impact whose contact lasts longer is refused (it would not be one impact)."""
TOUCH_STEPS = 2.5
"""Steps of free flight before the first touch."""

COLUMNS = ("shape", "force_point", "angle_degrees", "speed", "initial_kinetic_energy", "law_net_work",
           "relative_law_net_work", "relative_kinetic_change", "dt_over_T", "coarser_relative_law_net_work",
           "converged", "contact_steps", "contact_duration_over_T", "elastic_after_contact")
"""Columns of ``law_net_work.csv``: energies in J, ``relative_*`` divided by the initial kinetic
energy, ``relative_kinetic_change`` the kinetic energy change measured from the velocities
(the same net work, independent of the ledger), ``coarser_relative_law_net_work`` the value at
twice the reported step, ``elastic_after_contact`` the stored energy ``energy()["elastic"]``
at the end (0 once no contact is left)."""


class Impact(NamedTuple):
    """One impact run to the end of its contact.

    Attributes
    ----------
    initial_kinetic_energy, law_net_work, kinetic_change : float
        [J]; ``law_net_work`` from :meth:`Simulation.energy` after the contact,
        ``kinetic_change`` from the velocities.
    elastic_after : float
        ``energy()["elastic"]`` after the contact [J] (0 without a contact).
    contact_steps : int
        Steps with a contact.
    dt, period : float
        The step and T = π √(m / Y) [s].
    """

    initial_kinetic_energy: float
    law_net_work: float
    kinetic_change: float
    elastic_after: float
    contact_steps: int
    dt: float
    period: float

    @property
    def relative_law_net_work(self) -> float:
        return self.law_net_work / self.initial_kinetic_energy

    @property
    def relative_kinetic_change(self) -> float:
        return self.kinetic_change / self.initial_kinetic_energy


def shape_outline(shape: str) -> tuple[np.ndarray, dict]:
    """The polygon (n, 2) in the body frame and the scene-format shape table of ``shape``."""
    if shape == "square":
        return shapes.rectangle(SQUARE_SIDE, SQUARE_SIDE), {"rectangle": [SQUARE_SIDE, SQUARE_SIDE]}
    if shape not in SHAPES:
        raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {shape!r}")
    elongation = 1.0 if shape == "dodecagon" else ELONGATION
    a = shapes.BASE_RADIUS * math.sqrt(elongation)
    b = shapes.BASE_RADIUS / math.sqrt(elongation)
    return shapes.dodecagon(a, b), {"dodecagon": [a, b]}


@lru_cache(maxsize=None)
def period(shape: str) -> float:
    """T = π √(m / Y) [s] of one body of ``shape`` (eq. M14), m = density × area."""
    outline, _ = shape_outline(shape)
    x, y = outline[:, 0], outline[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return contact_time(paper_defaults.DENSITY * area, paper_defaults.YOUNGS_MODULUS)


def _turned(points: np.ndarray, angle: float) -> np.ndarray:
    """``points`` (n, 2) rotated counter-clockwise by ``angle`` [rad]."""
    cosine, sine = math.cos(angle), math.sin(angle)
    return points @ np.array([[cosine, sine], [-sine, cosine]])


def impact_scene(shape: str, angle_degrees: float, speed: float, dt_fraction: float,
                 force_point: str = "centroid", gear_values: int = GEAR_VALUES) -> Scene:
    """The corner-on-face impact of the module description, frictionless and undamped.

    Parameters
    ----------
    shape : {"square", "dodecagon", "elongated_dodecagon"}
    angle_degrees : float
        Angle between the approach direction and the target face's inward normal, in [0, 90).
    speed : float
        Projectile speed [m/s] (the target is at rest).
    dt_fraction : float
        dt / T, T = :func:`period`.
    force_point : {"centroid", "chord_midpoint"}
    gear_values : int

    Returns
    -------
    Scene
        Bodies ``"target"`` (index 0) and ``"projectile"`` (index 1), effect ``normal_elastic`` only.
    """
    if not 0.0 <= angle_degrees < 90.0:
        raise ValueError(f"angle_degrees must lie in [0, 90), got {angle_degrees}")
    outline, table = shape_outline(shape)
    count = len(outline)
    edges = np.roll(outline, -1, axis=0) - outline
    face = int(np.argmax(np.hypot(edges[:, 0], edges[:, 1])))
    direction = math.atan2(edges[face, 1], edges[face, 0])
    # a counter-clockwise edge of direction d has the outward normal d − 90°: d = 180° faces up
    target_angle = math.pi - direction
    target = _turned(outline, target_angle)
    touch = 0.5 * (target[face] + target[(face + 1) % count])
    leading = (face + 1) % count
    exterior = (math.atan2(edges[leading, 1], edges[leading, 0]) - direction + math.pi) % (2 * math.pi) - math.pi
    projectile_angle = -direction - exterior / 3.0
    projectile = _turned(outline, projectile_angle)
    dt = dt_fraction * period(shape)
    angle = math.radians(angle_degrees)
    heading = np.array([math.sin(angle), -math.cos(angle)])
    vertex = touch - heading * TOUCH_STEPS * speed * dt
    centre = vertex - projectile[leading]
    bodies = [
        core.body("target", table, (0.0, 0.0), angle=target_angle),
        core.body("projectile", table, centre, speed * heading, angle=projectile_angle),
    ]
    return core.scene(bodies, ["normal_elastic"], dt=dt, gear_values=int(gear_values), force_point=force_point)


def impact(shape: str, angle_degrees: float, speed: float, dt_fraction: float, force_point: str = "centroid",
           engine: str | None = None, gear_values: int = GEAR_VALUES) -> Impact:
    """Run one impact until the first step without contact after the contact.

    Parameters are those of :func:`impact_scene`; ``engine`` defaults to
    :func:`refdem.simulation.preferred_engine`.

    Raises
    ------
    RuntimeError
        If the bodies never touch, or the contact lasts more than :data:`MAXIMUM_CONTACT_STEPS`.
    """
    simulation = Simulation(impact_scene(shape, angle_degrees, speed, dt_fraction, force_point, gear_values),
                            engine=engine or preferred_engine())
    start = simulation.energy()
    contact_steps = 0
    flight_steps = 0
    while True:
        simulation.step()
        if simulation.state.contact_count:
            contact_steps += 1
            if contact_steps > MAXIMUM_CONTACT_STEPS:
                raise RuntimeError(f"{shape}, {angle_degrees}°, {speed} m/s: contact longer than "
                                   f"{MAXIMUM_CONTACT_STEPS} steps")
        elif contact_steps:
            break
        else:
            flight_steps += 1
            if flight_steps > 10 * TOUCH_STEPS:
                raise RuntimeError(f"{shape}, {angle_degrees}°, {speed} m/s: the bodies never touched")
    end = simulation.energy()
    return Impact(start["kinetic"], end["law_net_work"], end["kinetic"] - start["kinetic"], end["elastic"],
                  contact_steps, simulation.dt, period(shape))


def converged_impact(shape: str, angle_degrees: float, speed: float, force_point: str,
                     engine: str | None = None) -> dict:
    """The impact at halved steps from T/50 until converged (or T/800): one CSV row (:data:`COLUMNS`)."""
    fraction = FIRST_FRACTION
    coarse = impact(shape, angle_degrees, speed, fraction, force_point, engine)
    while True:
        fraction /= 2
        fine = impact(shape, angle_degrees, speed, fraction, force_point, engine)
        change = abs(fine.relative_law_net_work - coarse.relative_law_net_work)
        converged = change <= RELATIVE_TOLERANCE * abs(fine.relative_law_net_work) + ABSOLUTE_TOLERANCE
        if converged or fraction <= FINEST_FRACTION * (1 + 1e-9):
            break
        coarse = fine
    return {
        "shape": shape, "force_point": force_point, "angle_degrees": float(angle_degrees), "speed": float(speed),
        "initial_kinetic_energy": fine.initial_kinetic_energy, "law_net_work": fine.law_net_work,
        "relative_law_net_work": fine.relative_law_net_work,
        "relative_kinetic_change": fine.relative_kinetic_change, "dt_over_T": fraction,
        "coarser_relative_law_net_work": coarse.relative_law_net_work, "converged": bool(converged),
        "contact_steps": fine.contact_steps, "contact_duration_over_T": fine.contact_steps * fraction,
        "elastic_after_contact": fine.elastic_after,
    }


def law_net_work_map(engine: str | None = None, shape_names=SHAPES, force_points=FORCE_POINTS, angles=ANGLES,
                     speeds=SPEEDS, progress=None) -> list[dict]:
    """Rows (:func:`converged_impact`) for every shape, force point, angle and speed.

    ``progress(row)`` is called after each row if given.
    """
    rows = []
    for shape in shape_names:
        for force_point in force_points:
            for angle in angles:
                for speed in speeds:
                    row = converged_impact(shape, angle, speed, force_point, engine)
                    rows.append(row)
                    if progress is not None:
                        progress(row)
    return rows


def read_map(path) -> list[dict]:
    """The rows of a ``law_net_work.csv`` written by :func:`write_map`."""
    columns = read_csv(path)
    count = len(columns["shape"])
    rows = []
    for index in range(count):
        row = {}
        for name in COLUMNS:
            value = columns[name][index]
            if name == "converged":
                row[name] = str(value) == "True"
            elif name == "contact_steps":
                row[name] = int(value)
            elif isinstance(value, np.floating):
                row[name] = float(value)
            else:
                row[name] = str(value)
        rows.append(row)
    return rows


def largest_values(rows: list[dict]) -> list[dict]:
    """Per shape and force point (in map order), the row of the largest |relative net work|."""
    groups = {}
    for row in rows:
        key = (row["shape"], row["force_point"])
        if key not in groups or abs(row["relative_law_net_work"]) > abs(groups[key]["relative_law_net_work"]):
            groups[key] = row
    return list(groups.values())


def speed_exponent(rows: list[dict], shape: str, force_point: str, slow: float = 1e-3, fast: float = 1e-1) -> float:
    """Median over the angles of d ln|W| / d ln v between the speeds ``slow`` and ``fast`` [m/s]
    (NaN when the map lacks them)."""
    values = {(row["angle_degrees"], row["speed"]): abs(row["relative_law_net_work"]) for row in rows
              if row["shape"] == shape and row["force_point"] == force_point}
    exponents = [math.log(values[(angle, fast)] / values[(angle, slow)]) / math.log(fast / slow)
                 for angle, speed in values if speed == slow and (angle, fast) in values
                 and values[(angle, slow)] > 0 and values[(angle, fast)] > 0]
    return float(np.median(exponents)) if exponents else math.nan


def largest_values_table(rows: list[dict]) -> str:
    """A markdown table of :func:`largest_values`, the growth with speed (:func:`speed_exponent`)
    and the range of the whole map."""
    lines = ["| shape | force point | largest law_net_work / KE0 | angle | speed | growth ∝ v^k, 0.001–0.1 m/s |",
             "|---|---|---|---|---|---|"]
    for row in largest_values(rows):
        exponent = speed_exponent(rows, row["shape"], row["force_point"])
        lines.append(f"| {row['shape'].replace('_', ' ')} | `{row['force_point']}` | "
                     f"{row['relative_law_net_work']:+.2e} | {row['angle_degrees']:g}° | {row['speed']:g} m/s | "
                     f"k = {exponent:.2f} |")
    values = np.array([row["relative_law_net_work"] for row in rows])
    converged = sum(row["converged"] for row in rows)
    empty = sum(row["elastic_after_contact"] == 0.0 for row in rows)
    finest = min(row["dt_over_T"] for row in rows)
    lines += ["", f"Over all {len(rows)} impacts the relative net work lies in [{values.min():+.2e}, "
              f"{values.max():+.2e}]; {converged} of {len(rows)} values met the convergence criterion "
              f"(finest step used: T/{round(1 / finest)}); after {empty} of {len(rows)} contacts the stored "
              "energy `elastic` is exactly 0. k is the median over the angles."]
    return "\n".join(lines)


def write_map(rows: list[dict], out_dir) -> tuple[Path, Path]:
    """Write ``law_net_work.csv`` and ``law_net_work.png`` into ``out_dir``; return their paths."""
    out_dir = Path(out_dir)
    csv_path = write_csv(out_dir / "law_net_work.csv", [{name: row[name] for name in COLUMNS} for row in rows])
    return csv_path, _plot(rows, out_dir)


def _plot(rows: list[dict], out_dir) -> Path:
    shape_names = list(dict.fromkeys(row["shape"] for row in rows))
    force_points = list(dict.fromkeys(row["force_point"] for row in rows))
    speeds = sorted({row["speed"] for row in rows})
    figure, axes = core.new_figure(len(shape_names), len(force_points), figsize=(4.6 * len(force_points),
                                                                             3.0 * len(shape_names)),
                                   sharex=True, sharey=True, squeeze=False)
    import matplotlib.pyplot as pyplot

    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    for row_index, shape in enumerate(shape_names):
        for column_index, force_point in enumerate(force_points):
            panel = axes[row_index, column_index]
            for speed_index, speed in enumerate(speeds):
                selected = sorted((row for row in rows if row["shape"] == shape and row["force_point"] == force_point
                                   and row["speed"] == speed), key=lambda row: row["angle_degrees"])
                if not selected:
                    continue
                angle = np.array([row["angle_degrees"] for row in selected])
                value = np.array([row["relative_law_net_work"] for row in selected])
                colour = colours[speed_index % len(colours)]
                panel.plot(angle, np.abs(value), "-", color=colour, linewidth=1, label=f"{speed:g} m/s")
                positive = value > 0
                panel.plot(angle[positive], np.abs(value[positive]), "o", color=colour, markersize=4)
                panel.plot(angle[~positive], np.abs(value[~positive]), "o", markerfacecolor="white",
                           color=colour, markersize=4)
            panel.set_yscale("log")
            panel.set_title(f"{shape.replace('_', ' ')}, {force_point}", fontsize=10)
            panel.grid(True, which="major", alpha=0.3)
            if row_index == len(shape_names) - 1:
                panel.set_xlabel("impact angle from the face normal [°]")
            if column_index == 0:
                panel.set_ylabel("|law_net_work| / KE0")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=len(speeds), fontsize=9,
                  title="projectile speed; filled marker: the law created energy, open: it removed energy",
                  title_fontsize=9)
    figure.suptitle("Net work of the normal law per frictionless corner-on-face impact", fontsize=11)
    figure.tight_layout(rect=(0, 0.07, 1, 1))
    path = write_figure_png(Path(out_dir) / "law_net_work.png", figure, dpi=90)
    pyplot.close(figure)
    return path


def main(argv=None) -> int:
    """Compute the map, write the CSV and PNG into ``--out`` and print the largest values."""
    parser = argparse.ArgumentParser(prog="python -m refdem.verification.law_net_work",
                                     description="map the normal law's net work per impact")
    parser.add_argument("--out", default="docs/verification", help="output folder (default docs/verification)")
    parser.add_argument("--engine", choices=ENGINES, default=None,
                        help="simulation engine (default: compiled when numba can be imported)")
    arguments = parser.parse_args(argv)
    start = time.perf_counter()
    total = len(SHAPES) * len(FORCE_POINTS) * len(ANGLES) * len(SPEEDS)
    done = []

    def progress(row):
        done.append(row)
        print(f"\r[law_net_work] {len(done)}/{total} impacts, {time.perf_counter() - start:.0f} s", end="",
              file=sys.stderr, flush=True)

    rows = law_net_work_map(arguments.engine, progress=progress)
    print(file=sys.stderr)
    csv_path, png_path = write_map(rows, arguments.out)
    print(largest_values_table(rows))
    print(f"wrote {csv_path} and {png_path} in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
