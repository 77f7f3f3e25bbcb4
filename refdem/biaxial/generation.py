"""Generation of a cell's particles (docs/biaxial.md §2): pure, no I/O.

One generator ``numpy.random.default_rng(seed)`` draws the particles' sizes and orientations
(:func:`refdem.shapes.paper_random_draws`), so the same seed gives the same areas and
orientations for every elongation and constriction (paper §3). The particles start at rest
on a loose square grid whose spacing, 2.2 of the largest half-axis, keeps any two of them
apart whatever their orientation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from refdem import shapes
from refdem.bodies import BodyTemplate, make_body_template
from refdem.biaxial.cell import BiaxialCell

GRID_SPACING_FACTOR = 2.2
"""Grid spacing in units of the largest half-axis of all particles."""


@dataclass(frozen=True)
class Particles:
    """The generated particles of a cell.

    Attributes
    ----------
    templates : tuple of BodyTemplate, length N
        Rigid bodies of one or more convex monomers (paper eqs. 6–7).
    orientation : ndarray, shape (N,)
        Initial angles [rad]; the long axis of particle i makes the angle ``orientation[i]``
        with the horizontal.
    spacing : float
        Grid spacing [m].
    solid_area : float
        Total particle area [m²].
    """

    templates: tuple[BodyTemplate, ...]
    orientation: np.ndarray
    spacing: float
    solid_area: float


@lru_cache(maxsize=4)
def generate(cell: BiaxialCell) -> Particles:
    """The particles of ``cell`` (cached: every stage of a run uses the same ones)."""
    draws = shapes.paper_random_draws(cell.particles, cell.seed)
    axes = shapes.paper_half_axes(draws, cell.elongation)
    templates = tuple(
        make_body_template(shapes.constricted_monomers(axes.a[index], axes.b[index], cell.constriction,
                                                       monomers=cell.monomers), cell.density, name=f"p{index}")[0]
        for index in range(cell.particles))
    largest_axis = max(float(axes.a.max()), float(axes.b.max()))
    return Particles(templates, draws.orientation, GRID_SPACING_FACTOR * largest_axis,
                     float(sum(template.area for template in templates)))


def grid_positions(count: int, columns: int, spacing: float) -> np.ndarray:
    """Centres (count, 2) [m] of a grid filled row by row from the bottom left, its lower left
    corner at the origin: particle i at ((i mod columns + ½), (i div columns + ½)) · spacing."""
    index = np.arange(count)
    return np.column_stack([(index % columns + 0.5) * spacing, (index // columns + 0.5) * spacing])


def square_columns(count: int) -> int:
    """Columns of the most nearly square grid of ``count`` particles."""
    return math.ceil(math.sqrt(count))
