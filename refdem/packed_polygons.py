"""Convex polygons packed into padded vertex arrays, the input of the batched overlap kernel.

Shared by the batched kernel (:mod:`refdem.overlap_batch`), the contact detection and the
kinematics, which all work on many polygons at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class PackedPolygons:
    """Convex polygons padded to a common vertex count, polygon index LAST (contiguous).

    Attributes
    ----------
    x, y : ndarray, shape (n_max, M), float64
        Vertex coordinates, counter-clockwise. Slots ``k >= count[m]`` hold copies of vertex 0
        of polygon m, so that padded edges have zero length and contribute nothing.
    count : ndarray, shape (M,), int64
        Number of real vertices of every polygon.
    """

    x: np.ndarray
    y: np.ndarray
    count: np.ndarray

    @classmethod
    def from_polygons(cls, polygons: Sequence[np.ndarray]) -> "PackedPolygons":
        """Pack a sequence of (n_m, 2) vertex arrays (not validated beyond their shape).

        Parameters
        ----------
        polygons : sequence of array_like, each of shape (n_m, 2)
            Counter-clockwise convex polygons, n_m may differ.

        Returns
        -------
        PackedPolygons
            With ``n_max = max(n_m)`` rows and ``M = len(polygons)`` columns.
        """
        arrays = [np.asarray(polygon, dtype=np.float64) for polygon in polygons]
        if len(arrays) == 0:
            raise ValueError("polygons is empty: need at least one polygon to pack")
        for index, array in enumerate(arrays):
            if array.ndim != 2 or array.shape[1] != 2 or array.shape[0] < 1:
                raise ValueError(
                    f"polygons[{index}] must have shape (n, 2), got {array.shape}"
                )
        count = np.array([array.shape[0] for array in arrays], dtype=np.int64)
        n_max = int(count.max())
        x = np.empty((n_max, len(arrays)))
        y = np.empty((n_max, len(arrays)))
        for column, array in enumerate(arrays):
            n = array.shape[0]
            x[:n, column] = array[:, 0]
            y[:n, column] = array[:, 1]
            x[n:, column] = array[0, 0]
            y[n:, column] = array[0, 1]
        return cls(x=x, y=y, count=count)

    @classmethod
    def from_stacked(cls, vertices: np.ndarray) -> "PackedPolygons":
        """Pack M polygons of n vertices each, given as one array (no copy per polygon).

        Parameters
        ----------
        vertices : ndarray, shape (M, n, 2)
            Counter-clockwise convex polygons (not validated).

        Returns
        -------
        PackedPolygons
            With n rows and M columns, ``count`` all n.
        """
        vertices = np.asarray(vertices, dtype=np.float64)
        if vertices.ndim != 3 or vertices.shape[2] != 2 or vertices.shape[0] == 0 or vertices.shape[1] == 0:
            raise ValueError(f"vertices must have shape (M, n, 2) with M, n >= 1, got {vertices.shape}")
        return cls(
            x=np.ascontiguousarray(vertices[:, :, 0].T),
            y=np.ascontiguousarray(vertices[:, :, 1].T),
            count=np.full(vertices.shape[0], vertices.shape[1], dtype=np.int64),
        )

    def take(self, indices: np.ndarray) -> "PackedPolygons":
        """Gather the polygons ``indices`` (shape (K,)) into a new PackedPolygons with K columns."""
        return PackedPolygons(
            x=np.take(self.x, indices, axis=1),
            y=np.take(self.y, indices, axis=1),
            count=np.take(self.count, indices),
        )

    def centroids(self) -> np.ndarray:
        """Area centroids of all polygons, shape (M, 2) (shoelace; padded edges add zero)."""
        x_next = np.roll(self.x, -1, axis=0)
        y_next = np.roll(self.y, -1, axis=0)
        reference_x = self.x[0]
        reference_y = self.y[0]
        ax = self.x - reference_x
        ay = self.y - reference_y
        bx = x_next - reference_x
        by = y_next - reference_y
        cross = ax * by - ay * bx
        twice_area = cross.sum(axis=0)
        centroid_x = (cross * (ax + bx)).sum(axis=0) / (3.0 * twice_area) + reference_x
        centroid_y = (cross * (ay + by)).sum(axis=0) / (3.0 * twice_area) + reference_y
        return np.stack([centroid_x, centroid_y], axis=1)
