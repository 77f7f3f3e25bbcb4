"""Rigid body templates and the flattened monomer table of the engine (docs/model.md#bodies-monomers-and-clusters).

A body is a rigid union of convex monomers (a *cluster* when there are several). Its
template holds the monomers in the body frame, where the centre of mass of the union is
the origin, together with the exact mass and moment of inertia of the union. The
:class:`MonomerTable` concatenates the monomers of many bodies into ragged arrays
(vertices + offsets), the layout the engine works on.

:func:`~refdem.shapes.rectangle` and :func:`~refdem.shapes.regular_polygon` are defined in
:mod:`refdem.shapes` and re-exported here for building wall and verification bodies.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from refdem.geometry import (
    overlap,
    polygon_centroid,
    polygon_second_moment,
    signed_area,
    validate_convex_polygon,
)
from refdem.shapes import rectangle, regular_polygon

__all__ = [
    "MONOMER_OVERLAP_TOLERANCE",
    "BodyTemplate",
    "MonomerTable",
    "make_body_template",
    "monomer_table",
    "rectangle",
    "regular_polygon",
]

MONOMER_OVERLAP_TOLERANCE = 1e-9
"""Largest overlap area of two monomers of one body, relative to the smaller monomer.

Monomers of one body share edges only (docs/model.md#bodies-monomers-and-clusters); the tolerance leaves room for the
rounding of shared edges computed in floating point."""


def _read_only(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class BodyTemplate:
    """Shape, mass and inertia of one rigid body in its body frame (docs/model.md#bodies-monomers-and-clusters).

    Attributes
    ----------
    monomers : tuple of ndarray, each shape (n_k, 2)
        Convex CCW monomers in the body frame; the centre of mass of their union is the
        origin. Arrays are read-only.
    monomer_centroids : ndarray, shape (k, 2)
        Centroid of each monomer in the body frame [m].
    monomer_areas : ndarray, shape (k,)
        Area of each monomer [m²].
    area : float
        Area of the union, Σ monomer_areas [m²].
    mass : float
        density × area [kg] (2D density in kg/m²).
    inertia : float
        Moment of inertia about the centre of mass, density × ∫(x² + y²) dA [kg m²].
    """

    monomers: tuple[np.ndarray, ...]
    monomer_centroids: np.ndarray
    monomer_areas: np.ndarray
    area: float
    mass: float
    inertia: float

    @property
    def monomer_count(self) -> int:
        """Number of monomers k."""
        return len(self.monomers)


def _bounding_box_overlap_area(first: np.ndarray, second: np.ndarray) -> float:
    """Area of the intersection of the axis-aligned bounding boxes of two polygons."""
    lower = np.maximum(first.min(axis=0), second.min(axis=0))
    upper = np.minimum(first.max(axis=0), second.max(axis=0))
    extent = np.clip(upper - lower, 0.0, None)
    return float(extent[0] * extent[1])


def _check_monomers_disjoint(
    monomers: list[np.ndarray], areas: np.ndarray, name: str
) -> None:
    """Raise ValueError if two monomers of one body share more than rounding-level area."""
    for first in range(len(monomers)):
        for second in range(first + 1, len(monomers)):
            allowed = MONOMER_OVERLAP_TOLERANCE * min(areas[first], areas[second])
            if _bounding_box_overlap_area(monomers[first], monomers[second]) <= allowed:
                continue
            shared_area = overlap(monomers[first], monomers[second]).area
            if shared_area > allowed:
                relative = shared_area / min(areas[first], areas[second])
                raise ValueError(
                    f"body '{name}': monomers {first} and {second} overlap (area "
                    f"{shared_area:.3e} m^2, {relative:.3e} of the smaller); monomers of "
                    f"one body may share edges only"
                )


def make_body_template(
    monomers: Sequence[np.ndarray], density: float, name: str = "body"
) -> tuple[BodyTemplate, np.ndarray]:
    """Build the template of a rigid body from its convex monomers (docs/model.md#bodies-monomers-and-clusters).

    Exact polygon formulas: mass = density Σ A_k; centre of mass = Σ A_k c_k / Σ A_k;
    inertia = density Σ (J_k + A_k |c_k − c|²), J_k the polar second moment of monomer k
    about its own centroid c_k (parallel-axis theorem).

    Parameters
    ----------
    monomers : sequence of array_like, each shape (n_k, 2)
        Convex CCW polygons in any common frame (the particle frame of
        :mod:`refdem.shapes`, or world coordinates).
    density : float
        2D density > 0 [kg/m²].
    name : str
        Name of the body used in error messages, e.g. ``"p17"``.

    Returns
    -------
    template : BodyTemplate
        The monomers shifted so that the centre of mass of their union is the origin.
    centre_of_mass : ndarray, shape (2,)
        That centre of mass in the input frame; the body's position when the template is
        placed with orientation 0 where the input monomers are.

    Raises
    ------
    ValueError
        No monomers, a monomer that is not a convex CCW polygon (message names
        ``body '<name>' monomer <k>``), density not finite or ≤ 0, or two monomers whose
        overlap exceeds :data:`MONOMER_OVERLAP_TOLERANCE` of the smaller one.
    """
    if len(monomers) == 0:
        raise ValueError(f"body '{name}' has no monomers")
    density = float(density)
    if not math.isfinite(density) or density <= 0.0:
        raise ValueError(f"body '{name}': density must be a finite number > 0, got {density!r}")
    polygons = [
        validate_convex_polygon(monomer, f"body '{name}' monomer {index}")
        for index, monomer in enumerate(monomers)
    ]
    areas = np.array([signed_area(polygon) for polygon in polygons])
    _check_monomers_disjoint(polygons, areas, name)
    centroids = np.array([polygon_centroid(polygon) for polygon in polygons])
    area = float(areas.sum())
    centre_of_mass = areas @ centroids / area
    body_centroids = centroids - centre_of_mass
    second_moment = sum(
        polygon_second_moment(polygon) + monomer_area * float(offset @ offset)
        for polygon, monomer_area, offset in zip(polygons, areas, body_centroids)
    )
    template = BodyTemplate(
        monomers=tuple(_read_only(polygon - centre_of_mass) for polygon in polygons),
        monomer_centroids=_read_only(body_centroids),
        monomer_areas=_read_only(areas),
        area=area,
        mass=density * area,
        inertia=density * float(second_moment),
    )
    return template, centre_of_mass


@dataclass(frozen=True, eq=False)
class MonomerTable:
    """Monomers of many bodies as ragged arrays, the engine's layout (docs/model.md#bodies-monomers-and-clusters).

    With B bodies, M monomers in total and V vertices in total. All arrays are read-only.

    Attributes
    ----------
    vertices : ndarray, shape (V, 2)
        Body-frame vertices of all monomers concatenated, CCW per monomer [m].
    vertex_offsets : ndarray of int, shape (M + 1,)
        Monomer m has vertices ``vertices[vertex_offsets[m]:vertex_offsets[m + 1]]``.
    body_of_monomer : ndarray of int, shape (M,)
        Index of the body each monomer belongs to.
    monomer_offsets : ndarray of int, shape (B + 1,)
        Body b has monomers ``monomer_offsets[b]:monomer_offsets[b + 1]``.
    centroids : ndarray, shape (M, 2)
        Monomer centroids in the body frame [m].
    areas : ndarray, shape (M,)
        Monomer areas [m²].
    bounding_radius : ndarray, shape (M,)
        Largest distance of a monomer's vertices from its body's centre of mass [m]; a
        disc of this radius about the body position contains the monomer at any
        orientation.
    """

    vertices: np.ndarray
    vertex_offsets: np.ndarray
    body_of_monomer: np.ndarray
    monomer_offsets: np.ndarray
    centroids: np.ndarray
    areas: np.ndarray
    bounding_radius: np.ndarray

    @property
    def body_count(self) -> int:
        """Number of bodies B."""
        return len(self.monomer_offsets) - 1

    @property
    def monomer_count(self) -> int:
        """Number of monomers M."""
        return len(self.vertex_offsets) - 1

    def monomer_vertices(self, monomer: int) -> np.ndarray:
        """Body-frame vertices of monomer ``monomer``, shape (n, 2) (a read-only view)."""
        return self.vertices[self.vertex_offsets[monomer] : self.vertex_offsets[monomer + 1]]


def _read_only_indices(values: Sequence[int]) -> np.ndarray:
    array = np.array(values, dtype=np.int64)
    array.flags.writeable = False
    return array


def monomer_table(templates: Sequence[BodyTemplate]) -> MonomerTable:
    """Flatten the monomers of ``templates`` (body b = ``templates[b]``) into a table.

    Parameters
    ----------
    templates : sequence of BodyTemplate
        B ≥ 1 templates, e.g. from :func:`make_body_template`; one template may appear
        several times (bodies of identical shape).

    Returns
    -------
    MonomerTable
    """
    if len(templates) == 0:
        raise ValueError("monomer table needs at least one body template")
    monomers = [monomer for template in templates for monomer in template.monomers]
    vertex_counts = [len(monomer) for monomer in monomers]
    monomer_counts = [template.monomer_count for template in templates]
    vertices = np.concatenate(monomers)
    vertex_offsets = np.concatenate(([0], np.cumsum(vertex_counts)))
    monomer_body = np.repeat(np.arange(len(templates)), monomer_counts)
    vertex_distance = np.hypot(vertices[:, 0], vertices[:, 1])
    bounding_radius = np.maximum.reduceat(vertex_distance, vertex_offsets[:-1])
    return MonomerTable(
        vertices=_read_only(vertices),
        vertex_offsets=_read_only_indices(vertex_offsets),
        body_of_monomer=_read_only_indices(monomer_body),
        monomer_offsets=_read_only_indices(np.concatenate(([0], np.cumsum(monomer_counts)))),
        centroids=_read_only(np.concatenate([t.monomer_centroids for t in templates])),
        areas=_read_only(np.concatenate([t.monomer_areas for t in templates])),
        bounding_radius=_read_only(bounding_radius),
    )
