"""Polygon geometry and the plain (one pair at a time) convex–convex overlap.

Conventions
-----------
Polygons are ``(n, 2)`` float64 arrays of vertices, counter-clockwise (CCW) for a positive
signed area, not closed (the first vertex is not repeated at the end). The overlap of two
convex polygons follows docs/model.md#overlap-geometry, paper Fig. 1, and the
overlap conventions shared with the vectorised kernel ``refdem.overlap_batch`` (summarised in
:class:`Overlap`), which computes the same quantities independently and must agree with
this one to 1e-12 of the pair's scale.

This module is the readable oracle: Sutherland–Hodgman clipping of P by the half-planes of
Q, then a walk over the edges of the overlap polygon O attributing each edge to ∂P, ∂Q or
both. It is the bottom layer: it imports no other refdem module, and the kernels that follow
its conventions (``refdem.overlap_batch``, whose ``overlap_many`` is the list API of many
pairs, and ``refdem.compiled.overlap``) import it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Relative length tolerance: a point is "on" a line or edge when its distance is at most
#: ``LENGTH_TOLERANCE * s``, with s the scale of the pair (see :func:`pair_scale`).
LENGTH_TOLERANCE = 1e-12

#: Relative area threshold: an overlap with area ``<= TOUCHING_AREA_TOLERANCE * s**2`` is
#: touching, treated as no contact.
TOUCHING_AREA_TOLERANCE = 1e-28

#: Relative tolerance of the convexity test: a vertex is reflex when the cross product of its
#: incoming and outgoing edge vectors is below ``-CONVEXITY_TOLERANCE * |e_in| * |e_out|``
#: (i.e. it turns right by more than about 1e-12 rad).
CONVEXITY_TOLERANCE = 1e-12


def _as_vertex_array(vertices, name: str = "polygon") -> np.ndarray:
    """Return ``vertices`` as a float64 ``(n, 2)`` array or raise ValueError naming ``name``."""
    try:
        array = np.array(vertices, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be an (n, 2) array of numbers: {error}") from error
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"{name} must be an (n, 2) array of vertices, got shape {array.shape}")
    return array


def _next_vertices(vertices: np.ndarray) -> np.ndarray:
    """Vertices shifted by one along the first axis: row i holds vertex i + 1 (cyclic)."""
    return np.concatenate((vertices[1:], vertices[:1]))


def _shoelace_terms(vertices: np.ndarray):
    """Return ``(x, y, x_next, y_next, cross)`` for the edges of a polygon, ``cross`` (n,)."""
    x = vertices[:, 0]
    y = vertices[:, 1]
    following = _next_vertices(vertices)
    x_next = following[:, 0]
    y_next = following[:, 1]
    cross = x * y_next - x_next * y
    return x, y, x_next, y_next, cross


def signed_area(vertices) -> float:
    """Signed area of a simple polygon (shoelace formula).

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Polygon vertices in order, not closed.

    Returns
    -------
    float
        ``A = ½ Σ_i (x_i y_{i+1} − x_{i+1} y_i)``; positive for counter-clockwise order,
        negative for clockwise. Computed relative to the first vertex so that large
        coordinate offsets do not cost precision.
    """
    array = _as_vertex_array(vertices)
    relative = array - array[0]
    return float(0.5 * _shoelace_terms(relative)[4].sum())


def polygon_centroid(vertices) -> np.ndarray:
    """Centroid (centre of area) of a simple polygon.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Polygon vertices in order (either orientation), not closed.

    Returns
    -------
    numpy.ndarray, shape (2,)
        ``C = Σ_i (v_i + v_{i+1}) (v_i × v_{i+1}) / (6 A)``, evaluated relative to the first
        vertex (for precision at large offsets) and shifted back.

    Raises
    ------
    ValueError
        If the polygon has zero signed area (the centroid is undefined).
    """
    array = _as_vertex_array(vertices)
    origin = array[0]
    x, y, x_next, y_next, cross = _shoelace_terms(array - origin)
    area = 0.5 * cross.sum()
    if area == 0.0:
        raise ValueError("polygon has zero area: its centroid is undefined")
    centroid_relative = np.array(
        [((x + x_next) * cross).sum(), ((y + y_next) * cross).sum()]
    ) / (6.0 * area)
    return centroid_relative + origin


def polygon_second_moment(vertices, about=None) -> float:
    """Polar second moment of area ``∫ (x² + y²) dA`` of a simple polygon [m⁴].

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Polygon vertices in order, not closed.
    about : array_like, shape (2,), optional
        Reference point; the polygon's centroid by default. The moment of inertia of a
        lamina of areal density ρ about that point is ``ρ ×`` this value (docs/model.md#bodies-monomers-and-clusters).

    Returns
    -------
    float
        ``J = (1/12) Σ_i (v_i × v_{i+1}) (x_i² + x_i x_{i+1} + x_{i+1}² + y_i² + y_i y_{i+1}
        + y_{i+1}²)`` with coordinates relative to ``about`` (Green's theorem applied to the
        triangle fan from the reference point). Signed like :func:`signed_area`: positive
        for counter-clockwise polygons.
    """
    array = _as_vertex_array(vertices)
    if about is None:
        reference = polygon_centroid(array)
    else:
        reference = np.asarray(about, dtype=np.float64)
        if reference.shape != (2,) or not np.all(np.isfinite(reference)):
            raise ValueError(f"about must be a finite point of shape (2,), got {about!r}")
    x, y, x_next, y_next, cross = _shoelace_terms(array - reference)
    bracket = x * x + x * x_next + x_next * x_next + y * y + y * y_next + y_next * y_next
    return float((cross * bracket).sum() / 12.0)


def _edges(x: np.ndarray, y: np.ndarray):
    """Edge vectors e_k = v_{k+1} − v_k and their lengths of polygons given as (n, B) arrays."""
    edge_x = np.empty_like(x)
    edge_y = np.empty_like(y)
    np.subtract(x[1:], x[:-1], out=edge_x[:-1])
    np.subtract(x[:1], x[-1:], out=edge_x[-1:])
    np.subtract(y[1:], y[:-1], out=edge_y[:-1])
    np.subtract(y[:1], y[-1:], out=edge_y[-1:])
    return edge_x, edge_y, np.hypot(edge_x, edge_y)


def _previous(values: np.ndarray) -> np.ndarray:
    """Rows shifted by one along the first axis: row k holds row k − 1 (cyclic)."""
    return np.concatenate((values[-1:], values[:-1]))


def _first_reflex_vertices(edge_x: np.ndarray, edge_y: np.ndarray, edge_length: np.ndarray) -> np.ndarray:
    """Index of the first vertex where each CCW polygon fails to be weakly convex, else −1.

    Parameters
    ----------
    edge_x, edge_y, edge_length : numpy.ndarray, shape (n, B)
        Edges of B counter-clockwise polygons of n vertices each (:func:`_edges`), the
        polygon index last.

    Returns
    -------
    numpy.ndarray of int, shape (B,)

    Notes
    -----
    A vertex fails when it turns clockwise by more than the tolerance, or when the boundary
    doubles back on itself (a collinear reversal, turn angle π). A polygon whose vertices all
    turn left but whose boundary winds around more than once (a star polygon) fails at the
    vertex where the accumulated turning first exceeds 2π. The accumulated turning (arctan2
    of every turn) is computed only for the polygons that do not turn strictly left at every
    vertex with their edge direction passing the +x direction exactly once: those wind once.
    """
    incoming_x, incoming_y = _previous(edge_x), _previous(edge_y)
    cross = incoming_x * edge_y - incoming_y * edge_x
    # 0.0 + …: a turn at a zero-length edge has dot = +0, so that arctan2(0, dot) = 0
    dot = 0.0 + incoming_x * edge_x + incoming_y * edge_y
    tolerance = CONVEXITY_TOLERANCE * _previous(edge_length) * edge_length
    bad = (cross < -tolerance) | ((np.abs(cross) <= tolerance) & (dot < 0.0))
    first = np.where(bad.any(axis=0), np.argmax(bad, axis=0), -1)
    # Every turn strictly left (by less than π): the edge direction passes +x once per turn
    # of winding, each time from y < 0 to y ≥ 0; exactly once means it winds once.
    winds_once = (cross > 0.0).all(axis=0) & (
        np.count_nonzero((incoming_y < 0.0) & (edge_y >= 0.0), axis=0) == 1)
    winding_check = np.flatnonzero((first < 0) & ~winds_once)
    if len(winding_check):
        turning = np.cumsum(np.arctan2(cross[:, winding_check], dot[:, winding_check]), axis=0)
        over_one_turn = turning > 2.0 * math.pi + 1e-9
        first[winding_check] = np.where(over_one_turn.any(axis=0), np.argmax(over_one_turn, axis=0), -1)
    return first


def _first_reflex_vertex(vertices: np.ndarray) -> int | None:
    """Index of the first vertex where a CCW polygon (n, 2) fails to be weakly convex, else
    None (see :func:`_first_reflex_vertices`)."""
    index = int(_first_reflex_vertices(*_edges(vertices[:, :1], vertices[:, 1:]))[0])
    return None if index < 0 else index


def is_counter_clockwise(vertices) -> bool:
    """True if the polygon's vertices are in counter-clockwise order (signed area > 0).

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
    """
    return signed_area(vertices) > 0.0


def is_convex(vertices) -> bool:
    """True if the polygon is weakly convex, in either orientation.

    Collinear vertices (turn angle 0) are allowed; a reversal of direction, a turn against
    the orientation, or winding more than once around the interior is not.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
    """
    array = _as_vertex_array(vertices)
    if len(array) < 3 or not np.all(np.isfinite(array)):
        return False
    area = signed_area(array)
    if area == 0.0:
        return False
    counter_clockwise = array if area > 0.0 else array[::-1]
    return _first_reflex_vertex(counter_clockwise) is None


def validate_convex_polygon(vertices, name: str = "polygon") -> np.ndarray:
    """Check that ``vertices`` is a valid convex CCW polygon and return a float64 copy.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Candidate polygon, not closed (first vertex not repeated at the end).
    name : str
        How the polygon is called in error messages, e.g. ``"polygon P"``.

    Returns
    -------
    numpy.ndarray, shape (n, 2)
        A float64 copy of the vertices.

    Raises
    ------
    ValueError
        With a message naming ``name`` and the problem: wrong shape, fewer than 3
        vertices, NaN or infinite coordinates, a repeated consecutive vertex (within
        1e-12 of the polygon's extent; includes a closing copy of the first vertex), zero
        area, clockwise order, not convex (naming the reflex vertex).
    """
    array = _as_vertex_array(vertices, name)
    validate_convex_polygons(array[:, :1], array[:, 1:], lambda index: name)
    return array


def validate_convex_polygons(x: np.ndarray, y: np.ndarray, name_of) -> None:
    """Check B polygons of n vertices each at once, as :func:`validate_convex_polygon` does.

    Parameters
    ----------
    x, y : numpy.ndarray, shape (n, B), float64
        Vertex coordinates, the polygon index last (the layout of
        :class:`refdem.packed_polygons.PackedPolygons` with equal vertex counts).
    name_of : callable
        ``name_of(b)`` is how polygon b is called in the error message, e.g.
        ``lambda b: f"polygons_q[{b}]"``.

    Raises
    ------
    ValueError
        For the first invalid polygon (lowest b), with the message of
        :func:`validate_convex_polygon`.
    """
    vertex_count, count = x.shape
    if count == 0:
        return
    if vertex_count < 3:
        raise ValueError(f"{name_of(0)} has fewer than 3 vertices ({vertex_count})")
    finite = np.isfinite(x).all(axis=0) & np.isfinite(y).all(axis=0)
    with np.errstate(invalid="ignore", over="ignore"):
        extent = np.maximum(x.max(axis=0) - x.min(axis=0), y.max(axis=0) - y.min(axis=0))
        edge_x, edge_y, edge_length = _edges(x, y)
        repeated = edge_length <= LENGTH_TOLERANCE * extent
        relative_x, relative_y = x - x[0], y - y[0]
        following_x = np.concatenate((relative_x[1:], relative_x[:1]))
        following_y = np.concatenate((relative_y[1:], relative_y[:1]))
        area = 0.5 * (relative_x * following_y - following_x * relative_y).sum(axis=0)
        reflex = _first_reflex_vertices(edge_x, edge_y, edge_length)
    invalid = ~finite | repeated.any(axis=0) | ~(area > 0.0) | (reflex >= 0)
    if not invalid.any():
        return
    index = int(np.argmax(invalid))
    name = name_of(index)
    if not finite[index]:
        raise ValueError(f"{name} contains NaN or infinite coordinates")
    if repeated[:, index].any():
        vertex = int(np.argmax(repeated[:, index]))
        raise ValueError(f"{name} has a repeated vertex {(vertex + 1) % vertex_count} (equal to vertex {vertex})")
    if area[index] == 0.0:
        raise ValueError(f"{name} has zero area (all vertices collinear)")
    if area[index] < 0.0:
        raise ValueError(f"{name} is clockwise (signed area {area[index]:.6g} < 0)")
    raise ValueError(f"{name} is not convex (reflex vertex {int(reflex[index])})")


@dataclass(frozen=True)
class Overlap:
    """Overlap O = P ∩ Q of two convex polygons (docs/model.md#overlap-geometry, paper Fig. 1).

    All vectors are in world coordinates. When P and Q do not touch, or only touch
    (``area <= 1e-28 s²``), every field is zero and ``points`` is empty.

    Attributes
    ----------
    area : float
        A ≥ 0, area of O [m²].
    centroid : numpy.ndarray, shape (2,)
        F, centroid of O (the paper's force point).
    normal : numpy.ndarray, shape (2,)
        n, unit vector from P towards Q: ``-area_gradient / chord_length``; when
        ``chord_length <= 1e-12 s`` (containment, identical polygons) the unit vector from
        centroid(P) to centroid(Q), or (0, 0) if these coincide within 1e-12 s.
    chord_length : float
        L = |G| [m]; in the generic case the distance between the two outline intersection
        points.
    chord_midpoint : numpy.ndarray, shape (2,)
        Point of the line of action ``{p : p × G = K}`` closest to the mean of ``points``;
        the chord midpoint (s1 + s2)/2 in the generic case. Zero when L ≤ 1e-12 s or there
        are no points.
    points : numpy.ndarray, shape (k, 2)
        Outline intersection points: vertices of O, P or Q on both ∂P and ∂Q (within
        1e-12 s), duplicates merged into their mean, sorted CCW by angle about
        ``centroid`` starting at −π. Not a point: a clipping vertex between two coincident
        edges (outlines that run together, crossing at a rounding-level angle).
    area_gradient : numpy.ndarray, shape (2,)
        G = ∇_{x_Q} A = Σ_{edges e of ∂O on ∂Q} |e| n_out(e) [m], pointing from Q into P;
        edges on both ∂P and ∂Q count ½.
    area_rate_moment : float
        K = Σ (same edges, same weights) |e| (m_e × n_out(e)) [m²], m_e the edge midpoint
        in world coordinates, so that the area rate under a relative rigid motion
        Δv(x) = U + Ω ẑ × x of Q with respect to P is Ȧ = U·G + Ω K.
    """

    area: float
    centroid: np.ndarray
    normal: np.ndarray
    chord_length: float
    chord_midpoint: np.ndarray
    points: np.ndarray
    area_gradient: np.ndarray
    area_rate_moment: float

    def __post_init__(self):
        for field_name in ("centroid", "normal", "chord_midpoint", "points", "area_gradient"):
            getattr(self, field_name).setflags(write=False)


def _no_contact() -> Overlap:
    """The Overlap of two polygons that do not (or only) touch: all fields zero."""
    return Overlap(
        area=0.0,
        centroid=np.zeros(2),
        normal=np.zeros(2),
        chord_length=0.0,
        chord_midpoint=np.zeros(2),
        points=np.zeros((0, 2)),
        area_gradient=np.zeros(2),
        area_rate_moment=0.0,
    )


def pair_scale(polygon_p: np.ndarray, polygon_q: np.ndarray) -> float:
    """Length scale s of a pair: the largest side of the two polygons' bounding boxes.

    Parameters
    ----------
    polygon_p, polygon_q : numpy.ndarray, shapes (n, 2) and (m, 2)

    Returns
    -------
    float
        ``s = max(width_P, height_P, width_Q, height_Q)``; all tolerances of the overlap
        are relative to s (lengths) or s² (areas).
    """
    return float(max(np.ptp(polygon_p, axis=0).max(), np.ptp(polygon_q, axis=0).max()))


def _reference_point(centre: np.ndarray, scale: float) -> np.ndarray:
    """``centre`` (2,) rounded to a multiple of the power of two 2^k ≥ ``scale``.

    Subtracting a point of this coarse binary grid is exact for every coordinate within a
    few ``scale`` of it that is either large (Sterbenz's lemma or common binary grid) or,
    when the grid point is 0, small: inputs that are exactly representable stay so.
    """
    grid = 2.0 ** math.ceil(math.log2(scale))
    return np.round(centre / grid) * grid


def _clip_by_half_plane(vertices: list, start: tuple, end: tuple) -> list:
    """Sutherland–Hodgman step: keep the part of a convex polygon left of the line start→end.

    Points exactly on the line are kept; an intersection point is inserted only where an
    edge crosses the line strictly, so exact zeros never create duplicate vertices.
    """
    direction_x = end[0] - start[0]
    direction_y = end[1] - start[1]
    distances = [
        direction_x * (y - start[1]) - direction_y * (x - start[0]) for x, y in vertices
    ]
    if min(distances) >= 0.0:
        return vertices
    if max(distances) <= 0.0:
        return []
    clipped = []
    count = len(vertices)
    for index in range(count):
        current = vertices[index]
        following = vertices[(index + 1) % count]
        distance_current = distances[index]
        distance_following = distances[(index + 1) % count]
        if distance_current >= 0.0:
            clipped.append(current)
        if (distance_current > 0.0 > distance_following) or (
            distance_current < 0.0 < distance_following
        ):
            fraction = distance_current / (distance_current - distance_following)
            clipped.append(
                (
                    current[0] + fraction * (following[0] - current[0]),
                    current[1] + fraction * (following[1] - current[1]),
                )
            )
    return clipped


def _clip_convex(polygon_p: np.ndarray, polygon_q: np.ndarray) -> np.ndarray:
    """Vertices of P ∩ Q (Sutherland–Hodgman: P clipped by each half-plane of Q), (k, 2)."""
    clipped = [tuple(vertex) for vertex in polygon_p.tolist()]
    q_vertices = [tuple(vertex) for vertex in polygon_q.tolist()]
    for index in range(len(q_vertices)):
        clipped = _clip_by_half_plane(
            clipped, q_vertices[index], q_vertices[(index + 1) % len(q_vertices)]
        )
        if len(clipped) < 3:
            return np.zeros((0, 2))
    return np.array(clipped, dtype=np.float64)


def _edges_on_polygon(
    starts: np.ndarray, ends: np.ndarray, polygon: np.ndarray, tolerance: float
) -> np.ndarray:
    """Which edges start→end lie on the boundary of ``polygon``, boolean (k,).

    An edge lies on the boundary when both end points are within ``tolerance`` of the line
    of one edge of ``polygon`` and it runs in the same direction (positive dot product).
    For a convex polygon that contains the edge, the supporting line meets the polygon
    only in that edge, so line distance suffices.
    """
    line_start = polygon
    line_direction = _next_vertices(polygon) - polygon
    line_length = np.hypot(line_direction[:, 0], line_direction[:, 1])

    def distance_to_lines(points: np.ndarray) -> np.ndarray:
        offset = points[:, None, :] - line_start[None, :, :]
        cross = line_direction[None, :, 0] * offset[..., 1] - line_direction[None, :, 1] * offset[..., 0]
        return np.abs(cross) / line_length[None, :]

    edge = ends - starts
    same_direction = edge @ line_direction.T > 0.0
    on_line = (
        (distance_to_lines(starts) <= tolerance)
        & (distance_to_lines(ends) <= tolerance)
        & same_direction
    )
    return on_line.any(axis=1)


def _distance_to_boundary(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Euclidean distance of each point (k, 2) to the nearest edge segment of ``polygon``."""
    segment_start = polygon
    segment = _next_vertices(polygon) - polygon
    offset = points[:, None, :] - segment_start[None, :, :]
    squared_length = (segment * segment).sum(axis=1)
    fraction = np.clip((offset * segment[None]).sum(axis=2) / squared_length[None], 0.0, 1.0)
    nearest = segment_start[None] + fraction[..., None] * segment[None]
    gap = points[:, None, :] - nearest
    return np.hypot(gap[..., 0], gap[..., 1]).min(axis=1)


def _merge_close_points(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Merge points closer than ``tolerance`` to an earlier cluster (cluster mean), (k', 2)."""
    clusters: list[list[np.ndarray]] = []
    for point in points:
        for cluster in clusters:
            if np.hypot(*(point - cluster[0])) <= tolerance:
                cluster.append(point)
                break
        else:
            clusters.append([point])
    return np.array([np.mean(cluster, axis=0) for cluster in clusters]).reshape(-1, 2)


def _outline_intersection_points(
    vertices: np.ndarray,
    edge_on_both: np.ndarray,
    polygon_p: np.ndarray,
    polygon_q: np.ndarray,
    tolerance: float,
) -> np.ndarray:
    """Points where the outlines of P and Q meet, merged, unsorted, shape (k, 2).

    The candidates are the vertices of O within ``tolerance`` of both ∂P and ∂Q, and the
    vertices of P on ∂Q and of Q on ∂P (so that a collinear vertex of either polygon inside a
    shared edge counts whichever polygon is clipped). A clipping vertex between two
    coincident edges of O (both on ∂P and ∂Q) is dropped: there the outlines run together
    and cross only at a rounding-level angle; if it is a vertex of P or Q, it is among the
    candidates anyway.
    """
    on_both = (_distance_to_boundary(vertices, polygon_p) <= tolerance) & (
        _distance_to_boundary(vertices, polygon_q) <= tolerance
    )
    previous_edge_on_both = np.concatenate((edge_on_both[-1:], edge_on_both[:-1]))
    between_coincident_edges = edge_on_both & previous_edge_on_both
    candidates = np.concatenate(
        (
            vertices[on_both & ~between_coincident_edges],
            polygon_p[_distance_to_boundary(polygon_p, polygon_q) <= tolerance],
            polygon_q[_distance_to_boundary(polygon_q, polygon_p) <= tolerance],
        )
    )
    return _merge_close_points(candidates, tolerance)


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    """Scalar 2D cross product a × b = a_x b_y − a_y b_x."""
    return float(a[0] * b[1] - a[1] * b[0])


def overlap_unchecked(polygon_p, polygon_q) -> Overlap:
    """Overlap of two convex CCW polygons without validating them (engine inner loop).

    Same result as :func:`overlap`; the caller guarantees that both inputs are valid
    (:func:`validate_convex_polygon`), e.g. once when a scene is built.

    Parameters
    ----------
    polygon_p, polygon_q : numpy.ndarray, shapes (n, 2) and (m, 2)
        Convex CCW polygons in world coordinates.

    Returns
    -------
    Overlap

    Notes
    -----
    All computation happens relative to the reference point c = midpoint of the centres of
    the two bounding boxes rounded to a power-of-two grid of spacing ≥ s (coordinates
    offset by 1e4 m lose nothing: the subtraction is exact). Every edge of O lies on ∂Q only, on ∂P only or on both
    (coincident). Since the edge vectors d_e of a closed polygon sum to zero, and
    Σ_e m_e·d_e = ½ Σ_e (|b_e|² − |a_e|²) = 0 as well,

        G = R₋₉₀ [Σ_{∂Q only} d_e + ½ Σ_{both} d_e] = ½ R₋₉₀ [Σ_{∂Q only} d_e − Σ_{∂P only} d_e],
        K = Σ_{∂Q only} (−m_e·d_e) + ½ Σ_{both} (−m_e·d_e)
          = ½ [Σ_{∂Q only} (−m_e·d_e) − Σ_{∂P only} (−m_e·d_e)],

    using |e| n_out = R₋₉₀ d_e and m_e × R₋₉₀ d_e = −m_e·d_e. The right-hand forms are used:
    coincident edges drop out, identical polygons give G = 0 exactly, and swapping P and Q
    only exchanges the two sums (antisymmetry up to the rounding of the clipping). K is
    shifted back to world coordinates with K_world = K_c + c × G.
    """
    polygon_p = np.asarray(polygon_p, dtype=np.float64)
    polygon_q = np.asarray(polygon_q, dtype=np.float64)
    p_low, p_high = polygon_p.min(axis=0), polygon_p.max(axis=0)
    q_low, q_high = polygon_q.min(axis=0), polygon_q.max(axis=0)
    if np.any(p_low > q_high) or np.any(q_low > p_high):
        return _no_contact()
    scale = pair_scale(polygon_p, polygon_q)
    tolerance = LENGTH_TOLERANCE * scale
    reference = _reference_point(0.25 * (p_low + p_high + q_low + q_high), scale)
    p_relative = polygon_p - reference
    q_relative = polygon_q - reference

    vertices = _clip_convex(p_relative, q_relative)
    if len(vertices) < 3:
        return _no_contact()
    # area and centroid relative to a vertex of O: a small overlap far from the reference
    # point would otherwise lose digits to cancellation in the shoelace sums
    local_origin = vertices[0]
    x, y, x_next, y_next, cross = _shoelace_terms(vertices - local_origin)
    area = 0.5 * float(cross.sum())
    if area <= TOUCHING_AREA_TOLERANCE * scale * scale:
        return _no_contact()
    centroid_relative = local_origin + np.array(
        [((x + x_next) * cross).sum(), ((y + y_next) * cross).sum()]
    ) / (6.0 * area)

    starts = vertices
    ends = _next_vertices(vertices)
    on_p = _edges_on_polygon(starts, ends, p_relative, tolerance)
    on_q = _edges_on_polygon(starts, ends, q_relative, tolerance)
    only_q = on_q & ~on_p
    only_p = on_p & ~on_q
    edge = ends - starts
    midpoint = 0.5 * (starts + ends)
    edge_sum = 0.5 * (edge[only_q].sum(axis=0) - edge[only_p].sum(axis=0))
    area_gradient = np.array([edge_sum[1], -edge_sum[0]])
    moment_terms = -(midpoint * edge).sum(axis=1)
    rate_moment_relative = 0.5 * float(moment_terms[only_q].sum() - moment_terms[only_p].sum())
    chord_length = float(np.hypot(area_gradient[0], area_gradient[1]))

    points_relative = _outline_intersection_points(
        vertices, on_p & on_q, p_relative, q_relative, tolerance
    )
    if len(points_relative) > 0:
        angle = np.arctan2(
            points_relative[:, 1] - centroid_relative[1],
            points_relative[:, 0] - centroid_relative[0],
        )
        points_relative = points_relative[np.argsort(angle, kind="stable")]

    if chord_length > tolerance:
        normal = -area_gradient / chord_length
    else:
        centre_line = polygon_centroid(q_relative) - polygon_centroid(p_relative)
        centre_distance = float(np.hypot(centre_line[0], centre_line[1]))
        normal = centre_line / centre_distance if centre_distance > tolerance else np.zeros(2)

    if chord_length > tolerance and len(points_relative) > 0:
        mean_point = points_relative.mean(axis=0)
        along_chord = np.array([area_gradient[1], -area_gradient[0]]) / chord_length
        shift = (rate_moment_relative - _cross(mean_point, area_gradient)) / chord_length
        chord_midpoint = mean_point + shift * along_chord + reference
    else:
        chord_midpoint = np.zeros(2)

    return Overlap(
        area=area,
        centroid=centroid_relative + reference,
        normal=normal,
        chord_length=chord_length,
        chord_midpoint=chord_midpoint,
        points=points_relative + reference,
        area_gradient=area_gradient,
        area_rate_moment=rate_moment_relative + _cross(reference, area_gradient),
    )


def overlap(polygon_p, polygon_q) -> Overlap:
    """Overlap of two convex CCW polygons P and Q (docs/model.md#overlap-geometry, paper Fig. 1).

    Parameters
    ----------
    polygon_p, polygon_q : array_like, shapes (n, 2) and (m, 2)
        Convex (collinear vertices allowed) counter-clockwise polygons in world coordinates,
        n, m ≥ 3, not closed.

    Returns
    -------
    Overlap
        Area, centroid, normal (from P towards Q), chord length, chord midpoint,
        intersection points, area gradient G = ∇_{x_Q} A and area-rate moment K.

    Raises
    ------
    ValueError
        If either polygon is invalid; the message names "polygon P" or "polygon Q" and the
        problem (see :func:`validate_convex_polygon`).
    """
    return overlap_unchecked(
        validate_convex_polygon(polygon_p, "polygon P"),
        validate_convex_polygon(polygon_q, "polygon Q"),
    )
