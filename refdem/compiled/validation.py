"""A compiled test that polygons are plainly valid, so that the list API can skip the
vectorised validation (:func:`refdem.geometry.validate_convex_polygons`) for them.

"Plainly" means valid with a margin: every coordinate finite, every edge longer than twice
the repeated-vertex tolerance (``2 · LENGTH_TOLERANCE`` × the polygon's extent), a positive
area larger than ``AREA_MARGIN`` × extent², every vertex turning left by more than twice the
convexity tolerance, and the edge direction passing +x exactly once (one winding). Each
margin is far above the rounding of the quantities it bounds, so a polygon that passes is
accepted by the vectorised validation too, whatever order either sums in. A polygon that
fails is not necessarily invalid: the caller then runs the vectorised validation, which
decides and names the problem.
"""

from __future__ import annotations

import math

import numpy as np

from refdem.compiled.jit import compiled
from refdem.geometry import CONVEXITY_TOLERANCE, LENGTH_TOLERANCE

AREA_MARGIN = 1e-9
"""Smallest area, in units of the squared extent, that counts as plainly positive."""


@compiled
def _plainly_valid(x, y, polygon, vertex_count):
    """Whether column ``polygon`` of ``x``, ``y`` (n, B) is plainly valid (module docstring)."""
    low_x = high_x = x[0, polygon]
    low_y = high_y = y[0, polygon]
    for vertex in range(vertex_count):
        if not (np.isfinite(x[vertex, polygon]) and np.isfinite(y[vertex, polygon])):
            return False
        low_x = min(low_x, x[vertex, polygon])
        high_x = max(high_x, x[vertex, polygon])
        low_y = min(low_y, y[vertex, polygon])
        high_y = max(high_y, y[vertex, polygon])
    extent = max(high_x - low_x, high_y - low_y)
    twice_area = 0.0
    crossings = 0
    last = vertex_count - 1
    incoming_x = x[0, polygon] - x[last, polygon]
    incoming_y = y[0, polygon] - y[last, polygon]
    incoming_length = math.hypot(incoming_x, incoming_y)
    for vertex in range(vertex_count):
        following = vertex + 1 if vertex < last else 0
        edge_x = x[following, polygon] - x[vertex, polygon]
        edge_y = y[following, polygon] - y[vertex, polygon]
        edge_length = math.hypot(edge_x, edge_y)
        if edge_length <= 2.0 * LENGTH_TOLERANCE * extent:
            return False
        cross = incoming_x * edge_y - incoming_y * edge_x
        if cross <= 2.0 * CONVEXITY_TOLERANCE * incoming_length * edge_length:
            return False
        if incoming_y < 0.0 and edge_y >= 0.0:
            crossings += 1
        relative_x = x[vertex, polygon] - x[0, polygon]
        relative_y = y[vertex, polygon] - y[0, polygon]
        twice_area += relative_x * (y[following, polygon] - y[0, polygon]) - (x[following, polygon] - x[0, polygon]) * relative_y
        incoming_x, incoming_y, incoming_length = edge_x, edge_y, edge_length
    return crossings == 1 and 0.5 * twice_area > AREA_MARGIN * extent * extent


@compiled
def all_plainly_valid(x, y):
    """Whether every polygon of ``x``, ``y`` (n, B), n vertices each, is plainly valid."""
    vertex_count, polygons = x.shape
    if vertex_count < 3:
        return False
    for polygon in range(polygons):
        if not _plainly_valid(x, y, polygon, vertex_count):
            return False
    return True
