"""An outside overlap code wrapped for the conformance kit: shapely (GEOS) intersection.

GEOS gives the overlap polygon, computed about a local origin (the first vertex of P): in world
coordinates 1e4 m from the origin the edges of the overlap could not be told to lie on an
outline within 1e-12 of the polygons' size. The area gradient G = ∇_{x_Q} A (the sum of the outward
edge normals × lengths of the overlap edges lying on Q's outline, ½ for an edge on both
outlines) and the normal n = −G/|G| are computed from its edges. Run from the repository
root::

    refdem conformance examples.conformance.shapely_overlap:shapely_overlap
"""

from __future__ import annotations

import numpy as np
import shapely

from refdem.conformance import conformance_kind


def _on_outline(start, end, outline, tolerance):
    """Whether the segment start → end lies on the outline (both ends and its midpoint)."""
    return all(outline.distance(shapely.Point(point)) <= tolerance
               for point in (start, end, 0.5 * (start + end)))


@conformance_kind("overlap")
def shapely_overlap(polygon_p, polygon_q):
    origin = polygon_p[0].copy()
    p, q = shapely.Polygon(polygon_p - origin), shapely.Polygon(polygon_q - origin)
    overlap = p.intersection(q)
    zero = {"area": 0.0, "centroid": [0.0, 0.0], "normal": [0.0, 0.0], "area_gradient": [0.0, 0.0]}
    if overlap.geom_type != "Polygon" or overlap.area == 0.0:
        return zero
    scale = max(np.ptp(polygon_p, axis=0).max(), np.ptp(polygon_q, axis=0).max())
    tolerance = 1e-12 * scale
    vertices = np.asarray(shapely.geometry.polygon.orient(overlap, 1.0).exterior.coords)[:-1]
    gradient = np.zeros(2)
    for start, end in zip(vertices, np.roll(vertices, -1, axis=0)):
        on_q = _on_outline(start, end, q.exterior, tolerance)
        if on_q:
            weight = 0.5 if _on_outline(start, end, p.exterior, tolerance) else 1.0
            edge = end - start
            gradient += weight * np.array([edge[1], -edge[0]])
    length = float(np.hypot(*gradient))
    if length > tolerance:
        normal = -gradient / length
    else:  # containment: along the line of the polygons' centroids
        line = np.array(q.centroid.coords[0]) - np.array(p.centroid.coords[0])
        distance = float(np.hypot(*line))
        normal = line / distance if distance > tolerance else np.zeros(2)
    centroid = np.array(overlap.centroid.coords[0]) + origin
    return {"area": overlap.area, "centroid": centroid.tolist(), "normal": normal.tolist(),
            "area_gradient": gradient.tolist()}
