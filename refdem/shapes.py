"""Particle shapes of the paper: dodecagons in ellipses and their constricted clusters.

docs/model.md#particle-shapes (paper §4, eqs. 6–7, Fig. 4). All polygons are returned counter-clockwise (CCW),
as float64 arrays of shape ``(n, 2)``, in the particle frame: the centre of the ellipse is
the origin, the half-axis ``a`` lies along x and ``b`` along y.

Also holds the two plain shapes used for walls and verification scenes, :func:`rectangle`
and :func:`regular_polygon`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "BASE_RADIUS",
    "CONSTRICTIONS",
    "ELONGATIONS",
    "HALVES_CONVEX_LIMIT",
    "HalfAxes",
    "RandomDraws",
    "constricted_monomers",
    "constricted_outline",
    "dodecagon",
    "paper_half_axes",
    "paper_random_draws",
    "rectangle",
    "regular_polygon",
]

BASE_RADIUS = 0.0055
"""Base radius r of eqs. 6–7 [m]."""

ELONGATIONS = (1.0, 1.4, 1.8)
"""Elongations ε = a/b (before the size dispersion) studied in the paper."""

CONSTRICTIONS = (0.0, 0.15, 0.20, 0.30)
"""Constrictions of the composite particles c-0%, c-15%, c-20%, c-30% (paper Fig. 4)."""

_HALF_SQRT3 = 0.5 * math.sqrt(3.0)
_UNIT_DODECAGON_COS = np.array(
    [1.0, _HALF_SQRT3, 0.5, 0.0, -0.5, -_HALF_SQRT3]
    + [-1.0, -_HALF_SQRT3, -0.5, 0.0, 0.5, _HALF_SQRT3]
)
"""cos(2πk/12), k = 0…11, written out so that the axis vertices and the symmetry are exact."""
_UNIT_DODECAGON_SIN = np.roll(_UNIT_DODECAGON_COS, 3)
"""sin(2πk/12) = cos(2π(k − 3)/12)."""

HALVES_CONVEX_LIMIT = 1.0 - math.cos(math.pi / 6.0)
"""Largest constriction 1 − cos 30° (≈ 0.134) for which the union of the constricted
dodecagon (and each of its two halves) is still convex."""


class RandomDraws(NamedTuple):
    """Uniform random numbers of one particle sample (docs/model.md#particle-shapes).

    Attributes
    ----------
    rand_a : ndarray, shape (N,)
        Uniform numbers in [0, 1) for the half-axis ``a`` (eq. 6).
    rand_b : ndarray, shape (N,)
        Uniform numbers in [0, 1) for the half-axis ``b`` (eq. 7).
    orientation : ndarray, shape (N,)
        Initial orientations in [0, 2π) [rad].
    """

    rand_a: np.ndarray
    rand_b: np.ndarray
    orientation: np.ndarray


class HalfAxes(NamedTuple):
    """Half-axes of the ellipses the dodecagons are inscribed in.

    Attributes
    ----------
    a : ndarray, shape (N,)
        Half-axis along the particle-frame x axis [m].
    b : ndarray, shape (N,)
        Half-axis along the particle-frame y axis [m].
    """

    a: np.ndarray
    b: np.ndarray


def _require_positive(value: float, name: str) -> float:
    """Return ``value`` as float; raise ValueError unless it is finite and > 0."""
    number = float(value)
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return number


def paper_random_draws(count: int, seed: int) -> RandomDraws:
    """Draw the random numbers of eqs. 6–7 and the initial orientations.

    One ``numpy.random.default_rng(seed)`` generator is drawn in the fixed order
    ``rand_a`` (count), ``rand_b`` (count), orientation (count), so the same seed gives the
    same numbers whatever elongation or constriction they are used for (paper §4: "the same
    sequence of random numbers is used").

    Parameters
    ----------
    count : int
        Number of particles N ≥ 1.
    seed : int
        Seed of the generator.

    Returns
    -------
    RandomDraws
        ``rand_a``, ``rand_b`` in [0, 1) and ``orientation`` in [0, 2π), each shape (N,).
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"particle count must be an integer >= 1, got {count!r}")
    generator = np.random.default_rng(seed)
    rand_a = generator.uniform(size=count)
    rand_b = generator.uniform(size=count)
    orientation = 2.0 * math.pi * generator.uniform(size=count)
    return RandomDraws(rand_a=rand_a, rand_b=rand_b, orientation=orientation)


def paper_half_axes(
    draws: RandomDraws, elongation: float, base_radius: float = BASE_RADIUS
) -> HalfAxes:
    """Half-axes of the size distribution, paper eqs. 6–7.

    ``a = r (1 + 0.5 (rand_a − 0.5)) √ε`` and ``b = r (1 + 0.5 (rand_b − 0.5)) / √ε``, so
    the product ``a b`` (hence the area ``3ab`` of the dodecagon) does not depend on ε.

    Parameters
    ----------
    draws : RandomDraws
        From :func:`paper_random_draws`.
    elongation : float
        ε > 0.
    base_radius : float
        r > 0 [m], default :data:`BASE_RADIUS`.

    Returns
    -------
    HalfAxes
        ``a`` and ``b``, each shape (N,) [m].
    """
    elongation = _require_positive(elongation, "elongation")
    base_radius = _require_positive(base_radius, "base radius")
    rand_a = np.asarray(draws.rand_a, dtype=float)
    rand_b = np.asarray(draws.rand_b, dtype=float)
    if rand_a.ndim != 1 or rand_a.shape != rand_b.shape:
        raise ValueError(
            f"rand_a and rand_b must be 1-D arrays of equal length, got shapes "
            f"{rand_a.shape} and {rand_b.shape}"
        )
    stretch = math.sqrt(elongation)
    a = base_radius * (1.0 + 0.5 * (rand_a - 0.5)) * stretch
    b = base_radius * (1.0 + 0.5 * (rand_b - 0.5)) / stretch
    return HalfAxes(a=a, b=b)


def _validated_half_axes(a: float, b: float) -> tuple[float, float]:
    return _require_positive(a, "half-axis a"), _require_positive(b, "half-axis b")


def dodecagon(a: float, b: float) -> np.ndarray:
    """Dodecagon inscribed in the ellipse with half-axes ``a`` (x) and ``b`` (y).

    Vertices ``(a cos θk, b sin θk)``, ``θk = 2πk/12``, k = 0…11, CCW, centre at the origin
    (docs/model.md#particle-shapes). Its area is ``3ab``.

    Returns
    -------
    ndarray, shape (12, 2)
    """
    a, b = _validated_half_axes(a, b)
    return np.column_stack((a * _UNIT_DODECAGON_COS, b * _UNIT_DODECAGON_SIN))


def _validated_constriction(constriction: float) -> float:
    value = float(constriction)
    if not math.isfinite(value) or not 0.0 <= value < 1.0:
        raise ValueError(f"constriction must lie in [0, 1), got {constriction!r}")
    return value


def constricted_outline(a: float, b: float, constriction: float) -> np.ndarray:
    """Outline of the constricted particle c-X% (union of its monomers).

    The dodecagon of :func:`dodecagon` with its four axis vertices (k = 0, 3, 6, 9, i.e.
    θ = 0°, 90°, 180°, 270°) pulled towards the centre by the fraction ``constriction``.
    Non-convex exactly when ``constriction > 1 − cos 30°`` (:data:`HALVES_CONVEX_LIMIT`).

    Returns
    -------
    ndarray, shape (12, 2)
        CCW; the polygon is simple but in general not convex.
    """
    constriction = _validated_constriction(constriction)
    outline = dodecagon(a, b)
    outline[0::3] *= 1.0 - constriction
    return outline


def constricted_monomers(
    a: float, b: float, constriction: float, monomers: int = 4
) -> list[np.ndarray]:
    """Convex monomers of the composite particle c-X% (docs/model.md#particle-shapes, paper Fig. 4).

    Parameters
    ----------
    a, b : float
        Half-axes (> 0) of the ellipse along x and y [m].
    constriction : float
        Fraction X ∈ [0, 1) by which the four axis vertices are pulled towards the centre.
    monomers : {4, 2, 1}
        * 4 — the constricted outline split along both symmetry axes into four convex
          quadrants; quadrant q is (centre, axis vertex 3q, rim vertices 3q+1 and 3q+2,
          axis vertex 3q+3), q = 0…3. Convex for every X < 1.
        * 2 — two halves split along the minor axis (the y axis when a ≥ b, else the x
          axis); each half contains one end of the major axis and is convex only for
          X ≤ 1 − cos 30° ≈ 13.4 %.
        * 1 — the dodecagon itself (X must be 0).

    Returns
    -------
    list of ndarray, each shape (n, 2)
        CCW polygons in the particle frame. With X = 0 they tile the dodecagon exactly.

    Raises
    ------
    ValueError
        For non-positive axes, X outside [0, 1), an unknown monomer count, X > 0 with one
        monomer, or X > 1 − cos 30° with two halves (they would not be convex).
    """
    a, b = _validated_half_axes(a, b)
    constriction = _validated_constriction(constriction)
    outline = constricted_outline(a, b, constriction)
    if monomers == 4:
        centre = np.zeros((1, 2))
        return [
            np.concatenate((centre, outline[np.arange(3 * q, 3 * q + 4) % 12]))
            for q in range(4)
        ]
    if monomers == 2:
        if constriction > HALVES_CONVEX_LIMIT:
            raise ValueError(
                f"two halves are convex only for constriction <= 1 - cos 30 deg "
                f"= {HALVES_CONVEX_LIMIT:.4f}, got {constriction!r}; use monomers=4"
            )
        first_cut_vertex = 3 if a >= b else 0
        return [
            outline[(first_cut_vertex + 6 * half + np.arange(7)) % 12] for half in range(2)
        ]
    if monomers == 1:
        if constriction != 0.0:
            raise ValueError(
                f"a single monomer is the convex dodecagon: constriction must be 0, "
                f"got {constriction!r}"
            )
        return [outline]
    raise ValueError(f"monomer count must be 4, 2 or 1, got {monomers!r}")


def rectangle(width: float, height: float) -> np.ndarray:
    """Axis-aligned rectangle centred at the origin (walls, verification squares).

    Returns
    -------
    ndarray, shape (4, 2)
        CCW vertices starting at the lower-left corner.
    """
    half_width = 0.5 * _require_positive(width, "rectangle width")
    half_height = 0.5 * _require_positive(height, "rectangle height")
    return np.array(
        [
            [-half_width, -half_height],
            [half_width, -half_height],
            [half_width, half_height],
            [-half_width, half_height],
        ]
    )


def regular_polygon(vertex_count: int, circumradius: float) -> np.ndarray:
    """Regular polygon centred at the origin, first vertex on the positive x axis.

    Parameters
    ----------
    vertex_count : int
        n ≥ 3.
    circumradius : float
        Distance R > 0 of the vertices from the centre [m].

    Returns
    -------
    ndarray, shape (n, 2)
        CCW vertices ``R (cos 2πk/n, sin 2πk/n)``.
    """
    if (
        isinstance(vertex_count, bool)
        or not isinstance(vertex_count, (int, np.integer))
        or vertex_count < 3
    ):
        raise ValueError(
            f"regular polygon vertex count must be an integer >= 3, got {vertex_count!r}"
        )
    circumradius = _require_positive(circumradius, "circumradius")
    angles = 2.0 * math.pi * np.arange(vertex_count) / vertex_count
    return circumradius * np.column_stack((np.cos(angles), np.sin(angles)))
