"""Exact clipping of convex polygons in rational arithmetic (test oracle).

Every float64 input is converted exactly to a ``fractions.Fraction``; Sutherland–Hodgman
clipping then needs only +, −, ×, ÷, so the overlap polygon O, its area, centroid, the area
gradient G, the area-rate moment K and the outline intersection points are exact. The
tolerances of the overlap conventions (``docs/model.md#overlap-geometry``) are applied exactly
too: with s the largest bounding-box side, touching means A ≤ 1e-28 s², "on a line or edge"
means an exact distance ≤ 1e-12 s, and intersection points closer than 1e-12 s are merged.
Written independently of ``refdem.geometry``.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

LENGTH_TOLERANCE = Fraction(1e-12)
TOUCHING_AREA_TOLERANCE = Fraction(1e-28)


@dataclass(frozen=True)
class ExactOverlap:
    """Exact overlap quantities; vectors and points are tuples of Fractions."""

    vertices: list
    area: Fraction
    centroid: tuple
    area_gradient: tuple
    area_rate_moment: Fraction
    points: list


def to_exact(polygon) -> list:
    """Convert an (n, 2) float polygon to a list of Fraction pairs (exactly)."""
    return [(Fraction(float(x)), Fraction(float(y))) for x, y in polygon]


def _side(start, end, point) -> Fraction:
    """(end − start) × (point − start): > 0 when point is left of the line start→end."""
    return (end[0] - start[0]) * (point[1] - start[1]) - (end[1] - start[1]) * (point[0] - start[0])


def _squared_length(vector) -> Fraction:
    return vector[0] * vector[0] + vector[1] * vector[1]


def _difference(a, b) -> tuple:
    return (a[0] - b[0], a[1] - b[1])


def clip(subject: list, clipper: list) -> list:
    """Exact Sutherland–Hodgman: vertices of subject ∩ clipper (both convex CCW)."""
    result = list(subject)
    for index, start in enumerate(clipper):
        end = clipper[(index + 1) % len(clipper)]
        clipped = []
        for position, current in enumerate(result):
            following = result[(position + 1) % len(result)]
            side_current = _side(start, end, current)
            side_following = _side(start, end, following)
            if side_current >= 0:
                clipped.append(current)
            if side_current * side_following < 0:
                fraction = side_current / (side_current - side_following)
                clipped.append(
                    (
                        current[0] + fraction * (following[0] - current[0]),
                        current[1] + fraction * (following[1] - current[1]),
                    )
                )
        result = clipped
        if len(result) < 3:
            return []
    return result


def _edge_on_boundary(start, end, polygon, tolerance) -> bool:
    """Segment start→end within ``tolerance`` of an edge line of polygon, same direction."""
    edge = _difference(end, start)
    for index, line_start in enumerate(polygon):
        line_end = polygon[(index + 1) % len(polygon)]
        line = _difference(line_end, line_start)
        limit = tolerance * tolerance * _squared_length(line)
        if (
            edge[0] * line[0] + edge[1] * line[1] > 0
            and _side(line_start, line_end, start) ** 2 <= limit
            and _side(line_start, line_end, end) ** 2 <= limit
        ):
            return True
    return False


def _squared_distance_to_boundary(point, polygon) -> Fraction:
    """Exact squared distance from point to the nearest edge segment of polygon."""
    best = None
    for index, start in enumerate(polygon):
        segment = _difference(polygon[(index + 1) % len(polygon)], start)
        offset = _difference(point, start)
        fraction = (offset[0] * segment[0] + offset[1] * segment[1]) / _squared_length(segment)
        fraction = min(max(fraction, Fraction(0)), Fraction(1))
        gap = (offset[0] - fraction * segment[0], offset[1] - fraction * segment[1])
        distance = _squared_length(gap)
        best = distance if best is None else min(best, distance)
    return best


def exact_overlap(polygon_p, polygon_q) -> ExactOverlap:
    """Exact overlap of two convex CCW float polygons, shapes (n, 2) and (m, 2).

    G = Σ over edges of O on ∂Q of R₋₉₀ d_e, weight ½ for edges on both ∂P and ∂Q;
    K = Σ of |e| (m_e × n_out) over the same edges. Points: vertices of O within the
    tolerance of both ∂P and ∂Q, except those between two coincident edges of O (outlines
    that run together and cross only at a rounding-level angle, as edges collinear up to
    the rounding of their float coordinates do), plus the vertices of P on ∂Q and of Q on
    ∂P; merged into cluster means (first-come clusters).
    """
    p = to_exact(polygon_p)
    q = to_exact(polygon_q)
    scale = max(
        max(v[axis] for v in polygon) - min(v[axis] for v in polygon)
        for polygon in (p, q)
        for axis in (0, 1)
    )
    tolerance = LENGTH_TOLERANCE * scale
    vertices = clip(p, q)
    edges = list(zip(vertices, vertices[1:] + vertices[:1]))
    twice_area = sum((a[0] * b[1] - b[0] * a[1]) for a, b in edges)
    if twice_area / 2 <= TOUCHING_AREA_TOLERANCE * scale * scale:
        zero = (Fraction(0), Fraction(0))
        return ExactOverlap([], Fraction(0), zero, zero, Fraction(0), [])
    area = twice_area / 2
    centroid = tuple(
        sum((a[axis] + b[axis]) * (a[0] * b[1] - b[0] * a[1]) for a, b in edges) / (6 * area)
        for axis in (0, 1)
    )
    gradient_x = gradient_y = moment = Fraction(0)
    for a, b in edges:
        if not _edge_on_boundary(a, b, q, tolerance):
            continue
        weight = Fraction(1, 2) if _edge_on_boundary(a, b, p, tolerance) else Fraction(1)
        normal_x, normal_y = b[1] - a[1], -(b[0] - a[0])  # |e| n_out = R₋₉₀ d
        middle_x, middle_y = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
        gradient_x += weight * normal_x
        gradient_y += weight * normal_y
        moment += weight * (middle_x * normal_y - middle_y * normal_x)
    squared_tolerance = tolerance * tolerance
    coincident = [
        _edge_on_boundary(a, b, p, tolerance) and _edge_on_boundary(a, b, q, tolerance)
        for a, b in edges
    ]
    candidates = []
    for index, vertex in enumerate(vertices):
        between_coincident_edges = coincident[index] and coincident[index - 1]
        if not between_coincident_edges and (
            _squared_distance_to_boundary(vertex, p) <= squared_tolerance
            and _squared_distance_to_boundary(vertex, q) <= squared_tolerance
        ):
            candidates.append(vertex)
    candidates += [v for v in p if _squared_distance_to_boundary(v, q) <= squared_tolerance]
    candidates += [v for v in q if _squared_distance_to_boundary(v, p) <= squared_tolerance]
    clusters: list = []
    for vertex in candidates:
        for cluster in clusters:
            if _squared_length(_difference(vertex, cluster[0])) <= squared_tolerance:
                cluster.append(vertex)
                break
        else:
            clusters.append([vertex])
    points = [
        (sum(v[0] for v in cluster) / len(cluster), sum(v[1] for v in cluster) / len(cluster))
        for cluster in clusters
    ]
    return ExactOverlap(vertices, area, centroid, (gradient_x, gradient_y), moment, points)
