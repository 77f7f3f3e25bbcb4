"""The one-pair convex overlap, compiled: the algorithm of :func:`refdem.geometry.overlap`,
and a closed form for pairs whose outlines cross exactly twice.

The compiled engine clips a candidate pair with the method of the readable plain overlap
(Sutherland–Hodgman clipping of P by the half-planes of Q, Green's theorem on the overlap
polygon O, every edge of O classified as lying on ∂P, on ∂Q or on both), written as loops
over one work buffer, unless the outlines cross exactly twice: nearly every contact of a
packing. Then O is the two crossing points c₁, c₂ and the vertices of each polygon between
them, verified exactly (:func:`_two_crossing_overlap`); its area and centroid are Green's sums
over those vertices, and its gradient and moment follow from c₁ and c₂ alone. The two methods
agree to rounding (about 1e-12 relative on the paper's packings); which one a pair gets
depends only on the pair, so the same pair gives the same bits in every call. To find the
two crossing edges without a search, each pair carries a hint from the step before
(:func:`pair_overlap`): told them, the 4031 listed pairs of the compressed solid paper cell
take 0.21 instead of 0.54 ms (``docs/engines.md``). The conventions are those of
``docs/model.md#overlap-geometry``:

* area A, centroid F and the area gradient ``G = ∇_{x_Q} A`` (coincident edges count ½, so
  that swapping P and Q gives ``-G`` and identical polygons give ``G = 0``);
* the area-rate moment K with ``dA/dt = U·G + Ω K`` for the relative rigid motion of Q;
* the unit normal ``n = -G/|G|`` from P towards Q; for containment (``|G| <= 1e-12 s``) the
  line between the polygon centroids, or zero if they coincide;
* touching (``A <= 1e-28 s²``) is no contact; s is the largest bounding-box side of the pair.

Everything is computed relative to a reference point on a power-of-two grid coarser than s,
so that coordinates offset by 1e4 m lose nothing (see :func:`refdem.geometry.overlap`).

Speed of the clipping, without changing its result:

* Front chains: with u the direction between the two bounding-box centres, the overlap lies
  in the slab min_Q u·x ≤ u·x ≤ max_P u·x (widened by 1e-9 s|u|; a gap wider than that is no
  contact). Only the edges of Q that reach below max_P u·x can cut P (the run around Q's
  lowest vertex, :func:`_front_chain`), and only the run of P above min_Q u·x, closed by a
  chord that lies outside Q, can hold the overlap (:func:`_front_polygon`): about three of
  twelve edges each for dodecagons at packing overlaps. If a piece of the chord survives
  the clipping, which exact arithmetic rules out, the pair is clipped again with all of P.
* A half-plane of Q that contains a disc around P with a margin cannot cut P (it is skipped),
  one that excludes the disc leaves nothing (no contact); clipping starts at the edge of Q
  that P's centre lies deepest outside of, which leaves a small cap for the other edges.
* Generic pairs take their edge classification from the clipping itself: an edge that leaves
  a half-plane continues on that line of Q, every other edge on the line it came from. An
  edge of O can lie on both outlines only if its end points are vertices of P or Q lying
  within 1e-12 s of a line of the other polygon; the clipping sees every vertex of P near a
  line of Q, and a vertex of Q inside P is an overlap vertex between two edges on ∂Q. Only
  such degenerate pairs (shared or collinear edges, a vertex on an edge, identical
  polygons) run the plain overlap's geometric classification and intersection points.
"""

from __future__ import annotations

import math

import numpy as np

from refdem.compiled.broad_phase import bounding_boxes
from refdem.compiled.jit import compiled, compiled_without_reference_counts
from refdem.compiled.law import vector_length
from refdem.geometry import LENGTH_TOLERANCE, TOUCHING_AREA_TOLERANCE

#: Number of values returned per pair by :func:`pair_overlap` (see its docstring).
RESULT_FIELDS = 10


#: Rows of the work buffer of :func:`pair_overlap` (see :func:`work_buffer`); ``_DISTANCE`` holds
#: the signed distances of :func:`_clip_half_plane`.
_P_X, _P_Y, _Q_X, _Q_Y, _P_LENGTH, _Q_LENGTH, _A_X, _A_Y, _B_X, _B_Y, _ON_BOTH = range(11)
_CANDIDATE_X, _CANDIDATE_Y, _CLUSTER_X, _CLUSTER_Y, _CLUSTER_SIZE, _CLUSTER_FIRST = range(11, 17)
_A_ON_Q, _B_ON_Q, _P_PROJECTION, _Q_PROJECTION, _CHAIN, _DISTANCE, _LENS_X, _LENS_Y = range(17, 25)
WORK_ROWS = 25
#: Fields of a pair's hint (see :func:`pair_overlap`): the edges of P and Q where ∂P enters Q
#: and where it leaves it, (i, j, k, l); -1 in the first field for none.
HINT_FIELDS = 4
#: Mark of the edge that closes the front chain of P (see :func:`_front_polygon`).
_CLOSING_EDGE = 2.0
#: Relative widening (× s·|u|) of the slab that selects the front chains: far above the
#: rounding of the projections, and harmless (an extra edge is merely clipped).
CHAIN_MARGIN = 1e-9


@compiled
def work_buffer(max_vertices):
    """Scratch space for :func:`pair_overlap` on polygons of up to ``max_vertices`` vertices."""
    return np.zeros((WORK_ROWS, 4 * max_vertices + 4))


@compiled(inline="always")
def _on_q_row(vertex_row):
    """Row of the "edge lies on ∂Q" marks that belongs to the vertex rows ``vertex_row``."""
    return _A_ON_Q if vertex_row == _A_X else _B_ON_Q


@compiled(inline="always")
def _clip_half_plane(work, source, target, count, start_x, start_y, end_x, end_y, tolerance):
    """Keep the part of a convex polygon left of the line start→end (Sutherland–Hodgman).

    The polygon is ``work[source]``, ``work[source + 1]`` (x and y rows, ``count`` vertices);
    row ``_on_q_row(source)`` marks the edges (vertex i → i + 1) that lie on a line of
    Q. Points on the line are kept; a crossing point is inserted only where an edge crosses
    the line strictly. A point leaving the half-plane starts an edge on the clipping line (a
    line of Q); every other output edge continues the input edge it came from.

    Two passes: the first takes every vertex's signed distance (row ``_DISTANCE``). A line
    that leaves every vertex inside cuts nothing, and the polygon stays where it is (the
    copy a single pass would write is skipped: 0–12 % faster for the whole kernel on the
    paper cells, every bit the same). Otherwise the second pass writes the kept points, and
    a crossing point (at most two per line) only where an edge crosses (a branch).

    Returns
    -------
    rows : int
        First row of the clipped polygon: ``source`` when the line cuts nothing, else
        ``target``.
    written : int
        Its vertices (below 3: nothing of the polygon is left).
    near : bool
        Some vertex lies within ``tolerance`` of the line (a degenerate pair).
    """
    direction_x = end_x - start_x
    direction_y = end_y - start_y
    near_limit = tolerance * tolerance * (direction_x * direction_x + direction_y * direction_y)
    near = False
    outside = False
    for index in range(count):
        distance = direction_x * (work[source + 1, index] - start_y) - direction_y * (work[source, index] - start_x)
        work[_DISTANCE, index] = distance
        near |= distance * distance <= near_limit
        outside |= distance < 0.0
    if not outside:
        return source, count, near
    source_on_q = _on_q_row(source)
    target_on_q = _on_q_row(target)
    written = 0
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        current_distance = work[_DISTANCE, index]
        following_distance = work[_DISTANCE, following]
        work[target, written] = work[source, index]
        work[target + 1, written] = work[source + 1, index]
        work[target_on_q, written] = work[source_on_q, index]
        written += current_distance >= 0.0
        if ((current_distance > 0.0 and following_distance < 0.0)
                or (current_distance < 0.0 and following_distance > 0.0)):
            fraction = current_distance / (current_distance - following_distance)
            work[target, written] = work[source, index] + fraction * (work[source, following] - work[source, index])
            work[target + 1, written] = work[source + 1, index] + fraction * (
                work[source + 1, following] - work[source + 1, index])
            work[target_on_q, written] = 1.0 if current_distance > 0.0 else work[source_on_q, index]
            written += 1
    return target, written, near


@compiled(inline="always")
def _vertex_near_lines(work, point_x, point_y, outline, count, tolerance):
    """True when a point lies within ``tolerance`` of the line of an outline edge."""
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        line_x = work[outline, following] - work[outline, index]
        line_y = work[outline + 1, following] - work[outline + 1, index]
        value = line_x * (point_y - work[outline + 1, index]) - line_y * (point_x - work[outline, index])
        if value * value <= tolerance * tolerance * (line_x * line_x + line_y * line_y):
            return True
    return False


@compiled
def _edge_on_outline(work, start_x, start_y, end_x, end_y, outline, outline_length, count, tolerance):
    """True when the edge start→end lies on an edge line of ``outline``, same direction.

    Both end points within ``tolerance`` of the line of an outline edge that runs the same
    way (positive dot product); ``outline_length`` holds the outline's edge lengths.
    """
    edge_x = end_x - start_x
    edge_y = end_y - start_y
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        line_x = work[outline, following] - work[outline, index]
        line_y = work[outline + 1, following] - work[outline + 1, index]
        if edge_x * line_x + edge_y * line_y <= 0.0:
            continue
        length = work[outline_length, index]
        if abs(line_x * (start_y - work[outline + 1, index]) - line_y * (start_x - work[outline, index])) / length > tolerance:
            continue
        if abs(line_x * (end_y - work[outline + 1, index]) - line_y * (end_x - work[outline, index])) / length <= tolerance:
            return True
    return False


@compiled
def _distance_to_outline(work, point_x, point_y, outline, count):
    """Distance of a point to the nearest edge segment of ``outline``."""
    nearest = np.inf
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        segment_x = work[outline, following] - work[outline, index]
        segment_y = work[outline + 1, following] - work[outline + 1, index]
        offset_x = point_x - work[outline, index]
        offset_y = point_y - work[outline + 1, index]
        fraction = (offset_x * segment_x + offset_y * segment_y) / (segment_x * segment_x + segment_y * segment_y)
        fraction = min(max(fraction, 0.0), 1.0)
        nearest = min(nearest, math.hypot(offset_x - fraction * segment_x, offset_y - fraction * segment_y))
    return nearest


@compiled(inline="always")
def _shoelace(work, rows, count):
    """Green's sums of the polygon in rows ``rows`` (x), ``rows + 1`` (y) of ``work``.

    Returns (origin x, origin y, 2A, Σ (x_i + x_{i+1}) c_i, Σ (y_i + y_{i+1}) c_i) relative to
    the first vertex (the origin), c_i the cross product of consecutive vertices: relative
    coordinates keep the digits of a small polygon far from its reference point.
    """
    origin_x = work[rows, 0]
    origin_y = work[rows + 1, 0]
    twice_area = 0.0
    sum_x = 0.0
    sum_y = 0.0
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        ax = work[rows, index] - origin_x
        ay = work[rows + 1, index] - origin_y
        bx = work[rows, following] - origin_x
        by = work[rows + 1, following] - origin_y
        cross = ax * by - bx * ay
        twice_area += cross
        sum_x += (ax + bx) * cross
        sum_y += (ay + by) * cross
    return origin_x, origin_y, twice_area, sum_x, sum_y


@compiled
def _polygon_centroid(work, outline, count):
    """Area centroid of a polygon, relative to its first vertex and shifted back."""
    origin_x, origin_y, twice_area, sum_x, sum_y = _shoelace(work, outline, count)
    return origin_x + sum_x / (3.0 * twice_area), origin_y + sum_y / (3.0 * twice_area)


@compiled
def _merged_mean(work, candidates, tolerance):
    """Mean of the clusters of candidate points ``work[_CANDIDATE_X/_Y][:candidates]``.

    A candidate within ``tolerance`` of an earlier cluster's first point joins that cluster;
    each cluster counts once, at its mean. Returns (x, y, number of clusters).
    """
    clusters = 0
    for index in range(candidates):
        home = -1
        for cluster in range(clusters):
            first = int(work[_CLUSTER_FIRST, cluster])
            if math.hypot(work[_CANDIDATE_X, index] - work[_CANDIDATE_X, first], work[_CANDIDATE_Y, index] - work[_CANDIDATE_Y, first]) <= tolerance:
                home = cluster
                break
        if home < 0:
            home = clusters
            work[_CLUSTER_FIRST, home] = index
            work[_CLUSTER_X, home] = 0.0
            work[_CLUSTER_Y, home] = 0.0
            work[_CLUSTER_SIZE, home] = 0.0
            clusters += 1
        work[_CLUSTER_X, home] += work[_CANDIDATE_X, index]
        work[_CLUSTER_Y, home] += work[_CANDIDATE_Y, index]
        work[_CLUSTER_SIZE, home] += 1.0
    mean_x = 0.0
    mean_y = 0.0
    for cluster in range(clusters):
        mean_x += work[_CLUSTER_X, cluster] / work[_CLUSTER_SIZE, cluster]
        mean_y += work[_CLUSTER_Y, cluster] / work[_CLUSTER_SIZE, cluster]
    if clusters > 0:
        mean_x /= clusters
        mean_y /= clusters
    return mean_x, mean_y, clusters


@compiled
def _mean_intersection_point(work, vertices, count, n, m, tolerance):
    """Mean of the outline intersection points, merged as in the plain overlap.

    Candidates: vertices of O (rows ``vertices``) within ``tolerance`` of both outlines and
    not between two coincident edges, vertices of P on ∂Q and of Q on ∂P. A candidate
    within ``tolerance`` of an earlier cluster's first point joins that cluster; each
    cluster counts once, at its mean. Returns (x, y, number of points).
    """
    candidates = 0
    for index in range(count):
        previous = index - 1 if index > 0 else count - 1
        if work[_ON_BOTH, index] > 0.0 and work[_ON_BOTH, previous] > 0.0:
            continue
        if (_distance_to_outline(work, work[vertices, index], work[vertices + 1, index], _P_X, n) <= tolerance
                and _distance_to_outline(work, work[vertices, index], work[vertices + 1, index], _Q_X, m) <= tolerance):
            work[_CANDIDATE_X, candidates] = work[vertices, index]
            work[_CANDIDATE_Y, candidates] = work[vertices + 1, index]
            candidates += 1
    for index in range(n):
        if _distance_to_outline(work, work[_P_X, index], work[_P_Y, index], _Q_X, m) <= tolerance:
            work[_CANDIDATE_X, candidates] = work[_P_X, index]
            work[_CANDIDATE_Y, candidates] = work[_P_Y, index]
            candidates += 1
    for index in range(m):
        if _distance_to_outline(work, work[_Q_X, index], work[_Q_Y, index], _P_X, n) <= tolerance:
            work[_CANDIDATE_X, candidates] = work[_Q_X, index]
            work[_CANDIDATE_Y, candidates] = work[_Q_Y, index]
            candidates += 1
    return _merged_mean(work, candidates, tolerance)


@compiled(inline="always")
def pair_overlap(x, y, lower, upper, p, n, q, m, disc_x, disc_y, p_radius, need_midpoint, work, results, row,
                 hints):
    """Overlap of the convex CCW polygons P = column p (n vertices) and Q = column q (m).

    Parameters
    ----------
    x, y : ndarray, shape (M, n_max)
        World vertices of M polygons, one row each (padded like ``PackedPolygons``, whose
        arrays are the transposes) [m].
    lower, upper : ndarray, shape (M, 2)
        Bounding boxes of the polygons (:func:`refdem.compiled.broad_phase.bounding_boxes`).
    p, q : int
        Rows of P and Q.
    n, m : int
        Their vertex counts.
    disc_x, disc_y, p_radius : float
        A disc that contains P (:func:`bounding_discs`) [m].
    need_midpoint : bool
        Also compute the chord midpoint (the force point ``"chord_midpoint"``).
    work : ndarray, shape (WORK_ROWS, >= 4 max(n, m) + 4)
        Scratch space (:func:`work_buffer`).
    results : ndarray, shape (B, RESULT_FIELDS); row : int
        Written to ``results[row]``: area A [m²], centroid F (x, y), unit normal n (x, y) from P towards Q, area
        gradient G (x, y) [m], area-rate moment K [m²] about the world origin, chord
        midpoint (x, y) (zero unless requested and ``|G| > 1e-12 s``). All zero when the
        polygons do not overlap.
    hints : ndarray of int64, shape (B, HINT_FIELDS)
        ``hints[row]``: the crossing edges (i, j, k, l) of the pair's two-crossing overlap
        (:func:`_two_crossing_overlap`), read as a guess and written with what this call
        found (-1 in the first field for none). Only the time depends on the guess: a pair
        whose outlines cross exactly twice gets the closed form whatever it says, every other
        pair the clipping.

    Returns
    -------
    bool
        Whether the pair is in contact (A > 1e-28 s²).
    """
    for field in range(RESULT_FIELDS):
        results[row, field] = 0.0
    separated, scale, reference_x, reference_y = _pair_frame(lower, upper, p, q)
    if separated:
        return False
    tolerance = LENGTH_TOLERANCE * scale
    if 0 <= hints[row, 0] < n and 0 <= hints[row, 1] < m and 0 <= hints[row, 2] < n and 0 <= hints[row, 3] < m:
        lens_count, first_x, first_y, second_x, second_y = _two_crossing_overlap(
            x, y, p, n, q, m, hints[row, 0], hints[row, 1], hints[row, 2], hints[row, 3], reference_x,
            reference_y, tolerance, work)
        if lens_count > 0:
            return _two_crossing_results(work, lens_count, first_x, first_y, second_x, second_y, reference_x,
                                         reference_y, scale, need_midpoint, results, row)
    return _clipped_pair(x, y, lower, upper, p, n, q, m, disc_x, disc_y, p_radius, need_midpoint, work, results,
                         row, hints, scale, reference_x, reference_y)


@compiled_without_reference_counts
def _clipped_pair(x, y, lower, upper, p, n, q, m, disc_x, disc_y, p_radius, need_midpoint, work, results, row,
                  hints, scale, reference_x, reference_y):
    """:func:`pair_overlap` of a pair its hint did not settle: clipped, then searched for two
    crossing edges; the closed form if there are two, else the clipping's results.

    Out of line, so that the inlined path of a pair told its edges stays short (with the
    clipping inlined too, that path measured 1.3 × slower), and without reference counts, as
    the loop that calls it (:func:`overlap_range`).
    """
    tolerance = LENGTH_TOLERANCE * scale
    vertices, count, degenerate, p_start, p_edges, chain = _clipped_overlap(
        x, y, lower, upper, p, n, q, m, disc_x, disc_y, p_radius, work, scale, reference_x, reference_y)
    hints[row, 0] = -1
    if count < 3:
        return False
    if _find_crossing_edges(work, n, m, p_start, p_edges, chain, tolerance, hints, row):
        lens_count, first_x, first_y, second_x, second_y = _two_crossing_overlap(
            x, y, p, n, q, m, hints[row, 0], hints[row, 1], hints[row, 2], hints[row, 3], reference_x,
            reference_y, tolerance, work)
        if lens_count > 0:
            return _two_crossing_results(work, lens_count, first_x, first_y, second_x, second_y, reference_x,
                                         reference_y, scale, need_midpoint, results, row)
        hints[row, 0] = -1
    origin_x, origin_y, twice_area, sum_x, sum_y = _shoelace(work, vertices, count)
    area = 0.5 * twice_area
    if area <= TOUCHING_AREA_TOLERANCE * scale * scale:
        return False
    gradient_x, gradient_y, moment, degenerate = _gradient_and_moment(work, vertices, count, n, m, degenerate,
                                                                      tolerance)
    chord_length = vector_length(gradient_x, gradient_y)
    normal_x, normal_y = _contact_normal(work, gradient_x, gradient_y, chord_length, n, m, tolerance)

    results[row, 0] = area
    results[row, 1] = origin_x + sum_x / (6.0 * area) + reference_x
    results[row, 2] = origin_y + sum_y / (6.0 * area) + reference_y
    results[row, 3] = normal_x
    results[row, 4] = normal_y
    results[row, 5] = gradient_x
    results[row, 6] = gradient_y
    results[row, 7] = moment + (reference_x * gradient_y - reference_y * gradient_x)
    if need_midpoint and chord_length > tolerance:
        if degenerate:
            mean_x, mean_y, points = _mean_intersection_point(work, vertices, count, n, m, tolerance)
        else:
            mean_x, mean_y, points = _mean_crossing_point(work, vertices, count, tolerance)
        if points > 0:
            shift = (moment - (mean_x * gradient_y - mean_y * gradient_x)) / chord_length
            results[row, 8] = mean_x + shift * gradient_y / chord_length + reference_x
            results[row, 9] = mean_y - shift * gradient_x / chord_length + reference_y
    return True


@compiled(inline="always")
def _pair_frame(lower, upper, p, q):
    """The box test and the frame of the pair P = p, Q = q (boxes ``lower``, ``upper`` (M, 2)).

    Returns
    -------
    separated : bool
        The boxes do not overlap (no contact; the other values are zero).
    scale : float
        s, the largest bounding-box side of the pair [m].
    reference_x, reference_y : float
        A point on a power-of-two grid coarser than s near the pair [m]: every coordinate of
        the kernel is taken relative to it.
    """
    p_low_x, p_low_y = lower[p, 0], lower[p, 1]
    p_high_x, p_high_y = upper[p, 0], upper[p, 1]
    q_low_x, q_low_y = lower[q, 0], lower[q, 1]
    q_high_x, q_high_y = upper[q, 0], upper[q, 1]
    if p_low_x > q_high_x or p_low_y > q_high_y or q_low_x > p_high_x or q_low_y > p_high_y:
        return True, 0.0, 0.0, 0.0
    scale = max(max(p_high_x - p_low_x, p_high_y - p_low_y), max(q_high_x - q_low_x, q_high_y - q_low_y))
    mantissa, exponent = math.frexp(scale)
    grid = math.ldexp(1.0, exponent if mantissa > 0.5 else exponent - 1)  # 2^ceil(log2(scale))
    reference_x = np.rint(0.25 * (p_low_x + p_high_x + q_low_x + q_high_x) / grid) * grid
    reference_y = np.rint(0.25 * (p_low_y + p_high_y + q_low_y + q_high_y) / grid) * grid
    return False, scale, reference_x, reference_y


@compiled(inline="always")
def _clipped_overlap(x, y, lower, upper, p, n, q, m, disc_x, disc_y, p_radius, work, scale, reference_x,
                     reference_y):
    """The overlap polygon O of P and Q (arguments as :func:`pair_overlap`), relative to the
    reference point of :func:`_pair_frame`, whose ``scale`` s it takes too.

    Returns
    -------
    vertices : int
        The first of the two rows of ``work`` that hold O's vertices.
    count : int
        Vertices of O (fewer than 3: no contact).
    degenerate : bool
        The clipping met a vertex of P near a line of Q (see the module docstring).
    p_start, p_edges : int
        The edges of P that reach into the slab of the front chains: ``p_edges`` edges from
        vertex ``p_start`` on. With Q's front chain (``chain`` edges, row ``_CHAIN``) they hold
        every point where the outlines cross, which lies in the overlap and so in the slab.
    chain : int
    """
    p_low_x, p_low_y = lower[p, 0], lower[p, 1]
    p_high_x, p_high_y = upper[p, 0], upper[p, 1]
    q_low_x, q_low_y = lower[q, 0], lower[q, 1]
    q_high_x, q_high_y = upper[q, 0], upper[q, 1]
    tolerance = LENGTH_TOLERANCE * scale

    # the overlap lies in the slab low <= u.x <= high, u the direction between the box centres
    direction_x = 0.5 * (q_low_x + q_high_x - p_low_x - p_high_x)
    direction_y = 0.5 * (q_low_y + q_high_y - p_low_y - p_high_y)
    margin = CHAIN_MARGIN * scale * vector_length(direction_x, direction_y)
    _, _, high, top = _projected_copy(work, x, y, p, n, reference_x, reference_y, direction_x, direction_y,
                                      _P_X, _P_PROJECTION)
    low, bottom, _, _ = _projected_copy(work, x, y, q, m, reference_x, reference_y, direction_x, direction_y,
                                        _Q_X, _Q_PROJECTION)
    high += margin
    low -= margin
    if high < low:
        return _A_X, 0, False, 0, 0, 0  # u separates them by more than the margin

    # P lies in the disc (centre, radius): a half-plane of Q that holds the whole disc with a
    # margin leaves P unchanged (and no vertex of P near its line); one that excludes it
    # leaves nothing
    centre_x = disc_x - reference_x
    centre_y = disc_y - reference_y
    reach = p_radius * (1.0 + 1e-9) + tolerance
    count, p_start = _front_polygon(work, n, low, top)
    p_edges = n if count == n else count - 1
    chain = _front_chain(work, m, high, bottom)
    vertices, count, degenerate = _clip_by_front_chain(work, count, chain, m, centre_x, centre_y, reach, tolerance)
    if count >= 3 and _closing_edge_survives(work, vertices, count):
        count = _whole_polygon(work, n)
        p_start, p_edges = 0, n
        vertices, count, degenerate = _clip_by_front_chain(work, count, chain, m, centre_x, centre_y, reach,
                                                           tolerance)
    return vertices, count, degenerate, p_start, p_edges, chain


@compiled(inline="always")
def _cross(a_x, a_y, b_x, b_y):
    """The cross product a × b of two plane vectors."""
    return a_x * b_y - a_y * b_x


@compiled(inline="always")
def _strictly_left(start_x, start_y, end_x, end_y, point_x, point_y, tolerance_squared):
    """The point lies left of the line start→end, farther from it than the tolerance."""
    line_x = end_x - start_x
    line_y = end_y - start_y
    side = _cross(line_x, line_y, point_x - start_x, point_y - start_y)
    return side > 0.0 and side * side > tolerance_squared * (line_x * line_x + line_y * line_y)


@compiled(inline="always")
def _strict_crossing(a_x, a_y, b_x, b_y, start_x, start_y, end_x, end_y, tolerance_squared):
    """Where the edge a→b of P crosses the edge start→end of Q, strictly, and which way.

    Strictly: each end of either edge lies farther than the tolerance from the other edge's
    line, on opposite sides. Returns the fraction t of a→b at the crossing a + t (b - a), or
    -1 for none, and whether ∂P enters Q there (a outside Q's line, right of it, b inside).
    """
    line_x = end_x - start_x
    line_y = end_y - start_y
    side_a = _cross(line_x, line_y, a_x - start_x, a_y - start_y)
    side_b = _cross(line_x, line_y, b_x - start_x, b_y - start_y)
    entering = side_a < 0.0 < side_b
    if not (entering or side_b < 0.0 < side_a):
        return -1.0, False
    limit = tolerance_squared * (line_x * line_x + line_y * line_y)
    if side_a * side_a <= limit or side_b * side_b <= limit:
        return -1.0, False
    edge_x = b_x - a_x
    edge_y = b_y - a_y
    side_start = _cross(edge_x, edge_y, start_x - a_x, start_y - a_y)
    side_end = _cross(edge_x, edge_y, end_x - a_x, end_y - a_y)
    limit = tolerance_squared * (edge_x * edge_x + edge_y * edge_y)
    if not (side_start * side_end < 0.0 and side_start * side_start > limit and side_end * side_end > limit):
        return -1.0, False
    return side_a / (side_a - side_b), entering


@compiled
def _inside_polygon(x, y, polygon, count, reference_x, reference_y, point_x, point_y, tolerance_squared):
    """The point lies strictly inside the polygon (row ``polygon`` of x, y, ``count``
    vertices, taken relative to the reference point): strictly left of every edge line."""
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        if not _strictly_left(x[polygon, index] - reference_x, y[polygon, index] - reference_y,
                              x[polygon, following] - reference_x, y[polygon, following] - reference_y,
                              point_x, point_y, tolerance_squared):
            return False
    return True


@compiled(inline="always")
def _append_inner_run(x, y, polygon, first_vertex, run, size, chord_start_x, chord_start_y, chord_end_x, chord_end_y,
                      a_start_x, a_start_y, a_end_x, a_end_y, b_start_x, b_start_y, b_end_x, b_end_y, adjacent,
                      other, other_size, reference_x, reference_y, tolerance_squared, work, count):
    """Append the ``run`` vertices of one polygon from ``first_vertex`` on (row ``polygon``
    of x, y, ``size`` vertices) to the overlap in rows ``_LENS_X``, ``_LENS_Y`` of ``work``
    from slot ``count`` on, each verified as :func:`_two_crossing_overlap` requires.

    Each vertex must lie strictly left of the chord line start→end and strictly inside the
    other polygon (row ``other``, ``other_size`` vertices): first tested against the
    quadrilateral inside it bounded by its crossed edge lines a and b and the line from a's
    end to b's start (no such line when those are one vertex, ``adjacent``), then, outside
    it, against every edge. Returns the slots filled after the run, 0 when a vertex fails.
    """
    for offset in range(run):
        vertex = first_vertex + offset
        vertex = vertex - size if vertex >= size else vertex
        vertex_x, vertex_y = x[polygon, vertex] - reference_x, y[polygon, vertex] - reference_y
        if not _strictly_left(chord_start_x, chord_start_y, chord_end_x, chord_end_y, vertex_x, vertex_y,
                              tolerance_squared):
            return 0
        if not (_strictly_left(a_start_x, a_start_y, a_end_x, a_end_y, vertex_x, vertex_y, tolerance_squared)
                and _strictly_left(b_start_x, b_start_y, b_end_x, b_end_y, vertex_x, vertex_y, tolerance_squared)
                and (adjacent
                     or _strictly_left(a_end_x, a_end_y, b_start_x, b_start_y, vertex_x, vertex_y,
                                       tolerance_squared))):
            if not _inside_polygon(x, y, other, other_size, reference_x, reference_y, vertex_x, vertex_y,
                                   tolerance_squared):
                return 0
        work[_LENS_X, count] = vertex_x
        work[_LENS_Y, count] = vertex_y
        count += 1
    return count


@compiled(inline="always")
def _two_crossing_overlap(x, y, p, n, q, m, i, j, k, l, reference_x, reference_y, tolerance, work):
    """The overlap polygon of P and Q when ∂P enters Q across edge j of Q on its edge i and
    leaves it across edge l on its edge k, and their outlines cross nowhere else: verified.

    The overlap O is then c₁, the vertices i + 1 … k of P, c₂, the vertices l + 1 … j of Q,
    with c₁ and c₂ the two crossing points. It is verified, each test strict by the
    tolerance (1e-12 s), so that rounding cannot change its outcome:

    * both crossings lie strictly inside their edges (:func:`_strict_crossing`), and the
      chord c₁c₂ is longer than the tolerance;
    * the vertices i + 1 … k of P lie strictly inside Q and strictly right of the line
      c₁→c₂, and the vertices l + 1 … j of Q strictly inside P and strictly left of it.

    These make O = P ∩ Q: the chord cuts P into the piece of its run i + 1 … k, on the right,
    which the vertices inside Q put inside Q, and a piece on the left; it cuts Q likewise, its
    run l + 1 … j on the left, inside P. So P ∩ Q right of the chord is P's piece and left of
    it Q's piece, and their union is O. A vertex's test against Q is first the quadrilateral
    c₁, Q[j + 1], Q[l], c₂, which lies inside Q; only a vertex outside it is tested against
    every edge of Q (and likewise against P).

    Returns
    -------
    count : int
        Vertices of O, written relative to the reference point to the rows ``_LENS_X``,
        ``_LENS_Y`` of ``work``; 0 when the test fails (not such a pair, or not these edges).
    first_x, first_y, second_x, second_y : float
        c₁ and c₂, relative to the reference point.
    """
    tolerance_squared = tolerance * tolerance
    i_next = i + 1 if i + 1 < n else 0
    j_next = j + 1 if j + 1 < m else 0
    k_next = k + 1 if k + 1 < n else 0
    l_next = l + 1 if l + 1 < m else 0
    p_i_x, p_i_y = x[p, i] - reference_x, y[p, i] - reference_y
    p_in_x, p_in_y = x[p, i_next] - reference_x, y[p, i_next] - reference_y
    p_k_x, p_k_y = x[p, k] - reference_x, y[p, k] - reference_y
    p_kn_x, p_kn_y = x[p, k_next] - reference_x, y[p, k_next] - reference_y
    q_j_x, q_j_y = x[q, j] - reference_x, y[q, j] - reference_y
    q_jn_x, q_jn_y = x[q, j_next] - reference_x, y[q, j_next] - reference_y
    q_l_x, q_l_y = x[q, l] - reference_x, y[q, l] - reference_y
    q_ln_x, q_ln_y = x[q, l_next] - reference_x, y[q, l_next] - reference_y
    fraction, entering = _strict_crossing(p_i_x, p_i_y, p_in_x, p_in_y, q_j_x, q_j_y, q_jn_x, q_jn_y,
                                          tolerance_squared)
    if fraction < 0.0 or not entering:
        return 0, 0.0, 0.0, 0.0, 0.0
    first_x = p_i_x + fraction * (p_in_x - p_i_x)
    first_y = p_i_y + fraction * (p_in_y - p_i_y)
    fraction, entering = _strict_crossing(p_k_x, p_k_y, p_kn_x, p_kn_y, q_l_x, q_l_y, q_ln_x, q_ln_y,
                                          tolerance_squared)
    if fraction < 0.0 or entering:
        return 0, 0.0, 0.0, 0.0, 0.0
    second_x = p_k_x + fraction * (p_kn_x - p_k_x)
    second_y = p_k_y + fraction * (p_kn_y - p_k_y)
    chord_x = second_x - first_x
    chord_y = second_y - first_y
    if chord_x * chord_x + chord_y * chord_y <= tolerance_squared:
        return 0, 0.0, 0.0, 0.0, 0.0
    p_run = k - i if k >= i else k - i + n
    q_run = j - l if j >= l else j - l + m
    work[_LENS_X, 0] = first_x
    work[_LENS_Y, 0] = first_y
    count = _append_inner_run(x, y, p, i + 1, p_run, n, second_x, second_y, first_x, first_y, q_j_x, q_j_y,
                              q_jn_x, q_jn_y, q_l_x, q_l_y, q_ln_x, q_ln_y, j_next == l, q, m, reference_x,
                              reference_y, tolerance_squared, work, 1)
    if count == 0:
        return 0, 0.0, 0.0, 0.0, 0.0
    work[_LENS_X, count] = second_x
    work[_LENS_Y, count] = second_y
    count = _append_inner_run(x, y, q, l + 1, q_run, m, first_x, first_y, second_x, second_y, p_k_x, p_k_y,
                              p_kn_x, p_kn_y, p_i_x, p_i_y, p_in_x, p_in_y, k_next == i, p, n, reference_x,
                              reference_y, tolerance_squared, work, count + 1)
    if count == 0:
        return 0, 0.0, 0.0, 0.0, 0.0
    return count, first_x, first_y, second_x, second_y


@compiled(inline="always")
def _two_crossing_results(work, count, first_x, first_y, second_x, second_y, reference_x, reference_y, scale,
                          need_midpoint, results, row):
    """Write the results of a verified two-crossing overlap (:func:`_two_crossing_overlap`) to
    ``results[row]`` as :func:`pair_overlap` does; returns whether it is a contact.

    Its edges on ∂Q run from c₂ to c₁ and those on ∂P from c₁ to c₂, so the sums of
    ``docs/model.md#overlap-geometry`` close: G = (c₁ − c₂) rotated by −90°,
    ``G = (c₁y − c₂y, c₂x − c₁x)``, and K = (|c₂|² − |c₁|²)/2 about the reference point;
    the normal is −G/|G| (|G| = |c₁c₂| exceeds the tolerance) and the outlines' crossing
    points are c₁ and c₂.
    """
    origin_x, origin_y, twice_area, sum_x, sum_y = _shoelace(work, _LENS_X, count)
    area = 0.5 * twice_area
    if area <= TOUCHING_AREA_TOLERANCE * scale * scale:
        return False
    gradient_x = first_y - second_y
    gradient_y = second_x - first_x
    moment = 0.5 * ((second_x * second_x + second_y * second_y) - (first_x * first_x + first_y * first_y))
    chord_length = vector_length(gradient_x, gradient_y)
    results[row, 0] = area
    results[row, 1] = origin_x + sum_x / (6.0 * area) + reference_x
    results[row, 2] = origin_y + sum_y / (6.0 * area) + reference_y
    results[row, 3] = -gradient_x / chord_length
    results[row, 4] = -gradient_y / chord_length
    results[row, 5] = gradient_x
    results[row, 6] = gradient_y
    results[row, 7] = moment + (reference_x * gradient_y - reference_y * gradient_x)
    if need_midpoint:
        mean_x = 0.5 * (first_x + second_x)
        mean_y = 0.5 * (first_y + second_y)
        shift = (moment - (mean_x * gradient_y - mean_y * gradient_x)) / chord_length
        results[row, 8] = mean_x + shift * gradient_y / chord_length + reference_x
        results[row, 9] = mean_y - shift * gradient_x / chord_length + reference_y
    return True


@compiled
def _find_crossing_edges(work, n, m, p_start, p_edges, chain, tolerance, hints, row):
    """Search the edge pairs that can cross (``p_edges`` edges of P from vertex ``p_start``,
    Q's front chain of ``chain`` edges in row ``_CHAIN``; :func:`_clipped_overlap`) for strict
    crossings (:func:`_strict_crossing`, on the copies of P and Q in rows ``_P_X``, ``_Q_X``,
    relative to the reference point); when there are exactly one where ∂P enters Q and one
    where it leaves, write their edges (i, j, k, l) to ``hints[row]`` and return True.

    A pair that :func:`_two_crossing_overlap` verifies for some edges has no other strict
    crossing, and its two lie among these edges, so this finds those edges: the kernel's
    result does not depend on its hint.
    """
    tolerance_squared = tolerance * tolerance
    entering = 0
    leaving = 0
    for offset in range(p_edges):
        i = p_start + offset
        i = i - n if i >= n else i
        i_next = i + 1 if i + 1 < n else 0
        a_x, a_y = work[_P_X, i], work[_P_Y, i]
        b_x, b_y = work[_P_X, i_next], work[_P_Y, i_next]
        for slot in range(chain):
            j = int(work[_CHAIN, slot])
            j_next = j + 1 if j + 1 < m else 0
            start_x, start_y = work[_Q_X, j], work[_Q_Y, j]
            end_x, end_y = work[_Q_X, j_next], work[_Q_Y, j_next]
            fraction, enters = _strict_crossing(a_x, a_y, b_x, b_y, start_x, start_y, end_x, end_y,
                                                tolerance_squared)
            if fraction < 0.0:
                continue
            if enters:
                entering += 1
                hints[row, 0] = i
                hints[row, 1] = j
            else:
                leaving += 1
                hints[row, 2] = i
                hints[row, 3] = j
    if entering == 1 and leaving == 1:
        return True
    hints[row, 0] = -1
    return False


@compiled(inline="always")
def _gradient_and_moment(work, vertices, count, n, m, degenerate, tolerance):
    """The area gradient G (x, y) [m] and the area-rate moment K [m²] about the reference
    point, from the edges of O on one outline only (``docs/model.md#overlap-geometry``), and
    whether the pair is degenerate (an edge of O on both outlines)."""
    edge_on_q = _on_q_row(vertices)
    if not degenerate:
        # a vertex of Q inside P (an overlap vertex between two edges on ∂Q) within tolerance
        # of a line of P: with the near-line test of the clipping, this finds every edge of
        # the overlap that lies on both outlines (see the module docstring)
        for index in range(count):
            previous = index - 1 if index > 0 else count - 1
            if (work[edge_on_q, index] > 0.0 and work[edge_on_q, previous] > 0.0
                    and _vertex_near_lines(work, work[vertices, index], work[vertices + 1, index], _P_X, n, tolerance)):
                degenerate = True
                break
    if degenerate:
        _classify_edges(work, vertices, count, n, m, tolerance)
    else:
        # generic pair: every overlap edge lies on exactly one outline, known from the clipping
        for index in range(count):
            work[_ON_BOTH, index] = 0.0
    edge_sum_x = 0.0
    edge_sum_y = 0.0
    moment = 0.0
    for index in range(count):
        if work[_ON_BOTH, index] > 0.0:
            continue
        following = index + 1 if index + 1 < count else 0
        start_x, start_y = work[vertices, index], work[vertices + 1, index]
        end_x, end_y = work[vertices, following], work[vertices + 1, following]
        sign = 1.0 if work[edge_on_q, index] > 0.0 else -1.0
        edge_x = end_x - start_x
        edge_y = end_y - start_y
        edge_sum_x += sign * edge_x
        edge_sum_y += sign * edge_y
        moment -= sign * (0.5 * (start_x + end_x) * edge_x + 0.5 * (start_y + end_y) * edge_y)
    return 0.5 * edge_sum_y, -0.5 * edge_sum_x, 0.5 * moment, degenerate


@compiled(inline="always")
def _contact_normal(work, gradient_x, gradient_y, chord_length, n, m, tolerance):
    """The unit normal from P towards Q: ``-G/|G|``, or for containment (``|G|`` within the
    tolerance) the line between the polygons' centroids, zero if they coincide."""
    if chord_length > tolerance:
        return -gradient_x / chord_length, -gradient_y / chord_length
    q_centre_x, q_centre_y = _polygon_centroid(work, _Q_X, m)
    p_centre_x, p_centre_y = _polygon_centroid(work, _P_X, n)
    line_x = q_centre_x - p_centre_x
    line_y = q_centre_y - p_centre_y
    centre_distance = math.hypot(line_x, line_y)
    if centre_distance > tolerance:
        return line_x / centre_distance, line_y / centre_distance
    return 0.0, 0.0


@compiled(inline="always")
def _projected_copy(work, x, y, polygon, count, reference_x, reference_y, direction_x, direction_y, rows,
                    projection_row):
    """Copy a polygon's vertices relative to the reference point into rows ``rows``,
    ``rows + 1`` of ``work``, and their projections on the direction u into ``projection_row``.

    Returns
    -------
    lowest, lowest_index, highest, highest_index
        The smallest and largest projection and the first vertex that has each.
    """
    lowest, lowest_index = np.inf, 0
    highest, highest_index = -np.inf, 0
    for index in range(count):
        vertex_x = x[polygon, index] - reference_x
        vertex_y = y[polygon, index] - reference_y
        work[rows, index] = vertex_x
        work[rows + 1, index] = vertex_y
        projection = direction_x * vertex_x + direction_y * vertex_y
        work[projection_row, index] = projection
        if projection < lowest:
            lowest, lowest_index = projection, index
        if projection > highest:
            highest, highest_index = projection, index
    return lowest, lowest_index, highest, highest_index


@compiled(inline="always")
def _front_polygon(work, n, low, top):
    """Write P' = the front chain of P, closed by a chord, to the rows ``_A_X``, ``_A_Y``.

    The front chain is the run of vertices with projection u·x >= ``low`` (rows
    ``_P_PROJECTION``) around the highest vertex ``top``, and one vertex more at each end.
    The projections along a convex outline rise to ``top`` and fall after it, so every other
    vertex of P lies below ``low`` (or, through rounding, within rounding of it), and so
    does the part of P that the chord cuts off: it lies outside Q, and P' ∩ Q = P ∩ Q. The
    chord is marked ``_CLOSING_EDGE``; it lies about the margin outside Q and is clipped away
    (:func:`_closing_edge_survives` checks that). When the run is all of P but one or two
    vertices, P' is P.

    Returns
    -------
    count : int
        Vertices of P'.
    start : int
        The vertex of P that P' starts at: its edges on ∂P are the ``count - 1`` edges of P
        from there (all n edges when P' is P, which starts at vertex 0).
    """
    before = 0
    while before < n - 1:
        index = top - before - 1
        if work[_P_PROJECTION, index + n if index < 0 else index] < low:
            break
        before += 1
    after = 0
    while before + after < n - 1:
        index = top + after + 1
        if work[_P_PROJECTION, index - n if index >= n else index] < low:
            break
        after += 1
    count = before + after + 3
    if count >= n:
        return _whole_polygon(work, n), 0
    for slot in range(count):
        index = top - before - 1 + slot
        index = index + n if index < 0 else (index - n if index >= n else index)
        work[_A_X, slot] = work[_P_X, index]
        work[_A_Y, slot] = work[_P_Y, index]
        work[_A_ON_Q, slot] = 0.0
    work[_A_ON_Q, count - 1] = _CLOSING_EDGE
    start = top - before - 1
    return count, start + n if start < 0 else start


@compiled(inline="always")
def _front_chain(work, m, high, bottom):
    """Edges of Q that reach below ``high``: the run around the lowest vertex ``bottom``.

    Writes the edge indices (edge j runs from vertex j to j + 1) to row ``_CHAIN``, from the
    first to the last edge of the run, and returns their number. The projections (rows
    ``_Q_PROJECTION``) fall to ``bottom`` and rise after it, so the edges off the run lie
    above ``high`` (up to rounding, far inside the margin of ``high``).
    """
    before = 0
    while before < m - 1:
        index = bottom - before - 1
        if work[_Q_PROJECTION, index + m if index < 0 else index] > high:
            break
        before += 1
    after = 0
    while before + after < m - 1:
        index = bottom + after + 1
        if work[_Q_PROJECTION, index - m if index >= m else index] > high:
            break
        after += 1
    # vertices bottom - before ... bottom + after are below high; the edges touching them
    edges = min(before + after + 2, m)
    for slot in range(edges):
        index = bottom - before - 1 + slot
        work[_CHAIN, slot] = index + m if index < 0 else (index - m if index >= m else index)
    return edges


@compiled(inline="always")
def _whole_polygon(work, n):
    """Write P itself to the rows ``_A_X``, ``_A_Y`` (no edge on Q); returns n."""
    for index in range(n):
        work[_A_X, index] = work[_P_X, index]
        work[_A_Y, index] = work[_P_Y, index]
        work[_A_ON_Q, index] = 0.0
    return n


@compiled(inline="always")
def _closing_edge_survives(work, vertices, count):
    """True when an edge of the clipped polygon continues the chord of :func:`_front_polygon`."""
    marks = _on_q_row(vertices)
    for index in range(count):
        if work[marks, index] == _CLOSING_EDGE:
            return True
    return False


@compiled(inline="always")
def _clip_by_front_chain(work, count, chain, m, centre_x, centre_y, reach, tolerance):
    """Clip the polygon in rows ``_A_X``, ``_A_Y`` by the half-planes of Q's front chain.

    The front chain J (``chain`` edge indices in row ``_CHAIN``, :func:`_front_chain`) holds
    the edges of Q that reach below the top h of the slab; ∩_J H_j agrees with Q below h
    (the rays continuing the chain's end edges point upwards), and the polygon lies below h,
    so clipping by J is clipping by Q. A half-plane that holds the disc (centre, reach) leaves
    the polygon unchanged and is skipped; one that excludes the disc leaves nothing.
    Clipping starts at the edge that the disc centre lies deepest outside of, which leaves a
    small cap for the other edges (the order only changes rounding).

    Returns
    -------
    vertices : int
        First row of the clipped polygon (``_A_X`` or ``_B_X``).
    count : int
        Its vertices (below 3: no overlap).
    degenerate : bool
        Some vertex came within ``tolerance`` of a clipping line.
    """
    # (the depth side / |line| is compared as side |side| / |line|², cross-multiplied)
    first = 0
    deepest = 0.0
    deepest_length = 1.0
    for slot in range(chain):
        index = int(work[_CHAIN, slot])
        following = index + 1 if index + 1 < m else 0
        line_x = work[_Q_X, following] - work[_Q_X, index]
        line_y = work[_Q_Y, following] - work[_Q_Y, index]
        side = line_x * (centre_y - work[_Q_Y, index]) - line_y * (centre_x - work[_Q_X, index])
        length_squared = line_x * line_x + line_y * line_y
        if side < 0.0 and side * side * deepest_length > deepest * length_squared:
            deepest = side * side
            deepest_length = length_squared
            first = slot
    vertices, spare = _A_X, _B_X
    degenerate = False
    for step in range(chain):
        slot = first + step if first + step < chain else first + step - chain
        index = int(work[_CHAIN, slot])
        following = index + 1 if index + 1 < m else 0
        start_x, start_y = work[_Q_X, index], work[_Q_Y, index]
        end_x, end_y = work[_Q_X, following], work[_Q_Y, following]
        line_x = end_x - start_x
        line_y = end_y - start_y
        side = line_x * (centre_y - start_y) - line_y * (centre_x - start_x)
        if side * side > reach * reach * (line_x * line_x + line_y * line_y):
            if side > 0.0:
                continue
            return vertices, 0, degenerate
        result, count, near = _clip_half_plane(work, vertices, spare, count, start_x, start_y, end_x, end_y,
                                               tolerance)
        degenerate = degenerate or near
        if result != vertices:
            vertices, spare = spare, vertices
        if count < 3:
            return vertices, count, degenerate
    return vertices, count, degenerate


@compiled
def _classify_edges(work, vertices, count, n, m, tolerance):
    """Degenerate pairs: which overlap edges lie on ∂P, on ∂Q, on both (geometric test).

    Overwrites the clipping's edge marks (row ``_on_q_row(vertices)``) with
    "on ∂Q" and writes ``work[_ON_BOTH]``; an edge on both outlines drops out of the sums.
    """
    for index in range(n):
        following = index + 1 if index + 1 < n else 0
        work[_P_LENGTH, index] = math.hypot(work[_P_X, following] - work[_P_X, index], work[_P_Y, following] - work[_P_Y, index])
    for index in range(m):
        following = index + 1 if index + 1 < m else 0
        work[_Q_LENGTH, index] = math.hypot(work[_Q_X, following] - work[_Q_X, index], work[_Q_Y, following] - work[_Q_Y, index])
    for index in range(count):
        following = index + 1 if index + 1 < count else 0
        start_x, start_y = work[vertices, index], work[vertices + 1, index]
        end_x, end_y = work[vertices, following], work[vertices + 1, following]
        on_p = _edge_on_outline(work, start_x, start_y, end_x, end_y, _P_X, _P_LENGTH, n, tolerance)
        on_q = _edge_on_outline(work, start_x, start_y, end_x, end_y, _Q_X, _Q_LENGTH, m, tolerance)
        work[_ON_BOTH, index] = 1.0 if on_p == on_q else 0.0
        work[_on_q_row(vertices), index] = 1.0 if on_q else 0.0


@compiled
def _mean_crossing_point(work, vertices, count, tolerance):
    """Generic pairs: mean of the overlap vertices where ∂P and ∂Q cross (merged).

    A crossing is a vertex whose incoming and outgoing edges lie on different outlines.
    Crossings within ``tolerance`` of an earlier one's first point join it (as in the plain
    overlap). Returns (x, y, number of points).
    """
    candidates = 0
    for index in range(count):
        previous = index - 1 if index > 0 else count - 1
        if work[_on_q_row(vertices), index] != work[_on_q_row(vertices), previous]:
            work[_CANDIDATE_X, candidates] = work[vertices, index]
            work[_CANDIDATE_Y, candidates] = work[vertices + 1, index]
            candidates += 1
    return _merged_mean(work, candidates, tolerance)


@compiled_without_reference_counts
def overlap_range(x, y, lower, upper, count, first, second, need_midpoint, centre, radius, results, touching, hints,
                  work, start, stop):
    """:func:`pair_overlap` of the pairs ``start`` to ``stop - 1``, without reference counts.

    Parameters
    ----------
    x, y : ndarray, shape (M, n_max)
        World vertices of M polygons, one row each.
    lower, upper : ndarray, shape (M, 2)
        Their bounding boxes; ``centre`` (M, 2), ``radius`` (M,) their discs
        (:func:`bounding_discs`).
    count : ndarray of int64, shape (M,)
    first, second : ndarray of int64, shape (B,)
        P and Q of every pair.
    need_midpoint : bool
    results : ndarray, shape (B, RESULT_FIELDS); touching : ndarray of bool, shape (B,)
        Written for the pairs of the range: the rows and the return value of :func:`pair_overlap`.
    hints : ndarray of int64, shape (B, HINT_FIELDS)
        The pairs' hints, read and written (:func:`pair_overlap`).
    work : ndarray
        A work buffer (:func:`work_buffer`).

    The loop allocates nothing, so it is compiled without numba's reference counts
    (:data:`refdem.compiled.jit.compiled_without_reference_counts`): each of the dozen inlined
    helpers a pair calls would otherwise count its array arguments up and down, about 30 %
    of the time, for the same results.
    """
    for row in range(start, stop):
        p = first[row]
        q = second[row]
        touching[row] = pair_overlap(x, y, lower, upper, p, count[p], q, count[q], centre[p, 0], centre[p, 1],
                                     radius[p], need_midpoint, work, results, row, hints)


@compiled
def overlap_pairs(x, y, count, first, second, need_midpoint):
    """Overlaps of the pairs (first[b], second[b]) of packed polygons, shape (B, RESULT_FIELDS).

    Parameters
    ----------
    x, y : ndarray, shape (M, n_max)
        World vertices of M polygons, one row each (``PackedPolygons.x.T``).
    count : ndarray of int64, shape (M,)
    first, second : ndarray of int64, shape (B,)
        P and Q of every pair.
    need_midpoint : bool

    Returns
    -------
    ndarray, shape (B, RESULT_FIELDS)
        Rows as written by :func:`pair_overlap`.
    """
    results = np.empty((len(first), RESULT_FIELDS))
    centre, radius = bounding_discs(x, y, count)
    lower, upper = bounding_boxes(x, y, count)
    overlap_range(x, y, lower, upper, count, first, second, need_midpoint, centre, radius, results,
                  np.empty(len(first), dtype=np.bool_), np.full((len(first), HINT_FIELDS), -1, dtype=np.int64),
                  work_buffer(x.shape[1]), 0, len(first))
    return results


@compiled(inline="always")
def disc_of(x, y, count, monomer, centre, radius):
    """Write the disc of polygon ``monomer`` (row of x, y) into ``centre`` (M, 2), ``radius`` (M,)."""
    sum_x = 0.0
    sum_y = 0.0
    for index in range(count[monomer]):
        sum_x += x[monomer, index]
        sum_y += y[monomer, index]
    disc_around_mean(x, y, count, monomer, sum_x, sum_y, centre, radius)


@compiled(inline="always")
def disc_around_mean(x, y, count, monomer, sum_x, sum_y, centre, radius):
    """Write the disc of polygon ``monomer`` whose vertex coordinates sum to ``sum_x``,
    ``sum_y`` (summed in vertex order): centre the vertex mean, radius the largest vertex
    distance from it, as one square root of the largest squared distance."""
    centre_x = sum_x / count[monomer]
    centre_y = sum_y / count[monomer]
    largest = 0.0
    for index in range(count[monomer]):
        offset_x = x[monomer, index] - centre_x
        offset_y = y[monomer, index] - centre_y
        largest = max(largest, offset_x * offset_x + offset_y * offset_y)
    centre[monomer, 0] = centre_x
    centre[monomer, 1] = centre_y
    radius[monomer] = math.sqrt(largest)


@compiled
def bounding_discs(x, y, count):
    """Discs that contain the polygons (rows of x, y): vertex means (M, 2) and radii (M,) [m].

    The radius is the largest vertex distance, taken as one square root of the largest
    squared distance (a disc used with the relative margin of :func:`pair_overlap`).
    """
    monomers = len(count)
    centre = np.empty((monomers, 2))
    radius = np.empty(monomers)
    for monomer in range(monomers):
        disc_of(x, y, count, monomer, centre, radius)
    return centre, radius
