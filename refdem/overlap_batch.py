"""Batched (vectorised) overlap of convex polygon pairs: Cyrus–Beck clipping plus Green's theorem.

For B pairs (P_b, Q_b) of convex counter-clockwise polygons this module computes the overlap
polygon O = P ∩ Q of every pair at once (docs/model.md#overlap-geometry; paper
Fig. 1), following the shared conventions of the plain kernel ``refdem.geometry.overlap``.

:func:`overlap_many` is the public list API: two sequences of polygons, validated and packed,
one :class:`OverlapBatch` back. :func:`overlap_packed` is the kernel on polygons already packed
(:class:`refdem.packed_polygons.PackedPolygons`), as the vectorised engine calls it every step.

Method
------
Every edge of P is clipped against the half-planes of Q (Cyrus–Beck) and every edge of Q
against the half-planes of P. The surviving pieces are exactly the pieces of ∂O that lie on ∂P
and on ∂Q, so that, with Green's theorem over the closed chain of pieces,

* area        A = ½ Σ_pieces (a × b),
* centroid    F = Σ_pieces (a × b)(a + b) / (6A),
* gradient    G = ∇_{x_Q} A = R₋₉₀ [Σ_{Q only} (b − a) + ½ Σ_{shared} (b − a)],  R₋₉₀(x, y) = (y, −x),
* moment      K = Σ |e| (m_e × n_out) over the same pieces and weights, with
  |e| m_e × n_out = −½ (|b|² − |a|²),

with a, b the piece end points (CCW orientation of O). A *shared* piece lies on both
outlines (collinear coincident edges of the same orientation); it is listed once, with P.
Since the pieces close (Σ (b − a) = 0, Σ (|b|² − |a|²) = 0), G = ½ R₋₉₀ [Σ_{Q only} − Σ_{P only}]
and likewise K: shared pieces drop out, and swapping P and Q gives exactly −G and −K.
The exact area rate under a relative rigid motion Δv(x) = U + Ω ẑ × x is Ȧ = U·G + Ω·K.

Speed (the engine calls this every step):

* Layout: vertex arrays are ``(n_max, B)`` with the pair index last and contiguous, so the
  reductions over the edges run across contiguous slices.
* Edge chains: with u the direction between the two bounding-box centres, O lies in the slab
  min_Q u·x ≤ u·x ≤ max_P u·x. Only the contiguous chain of edges of each polygon that
  reaches into the slab is clipped, against the chain of the other (about 3 of 12 edges of a
  dodecagon at 0.1–3 % overlap); see :func:`_front_chains` for why that is exact.
* Cyrus–Beck without masks or branches (:func:`_clip_parameters`).
* Width groups: a batch where a few deep overlaps have long chains is clipped in two groups.
* Degenerate pairs (a vertex within 1e-12·s of an edge line of the other polygon: shared
  vertices, collinear edges, identical polygons, a vertex on an edge) are recomputed on the
  small subset (:func:`_clip_degenerate`); every other pair takes the generic path.

Robustness:

* Green's sums relative to an anchor inside O (the mean piece start), so that an overlap of
  1e-20 of the polygon area keeps its relative digits.
* Crossings of nearly parallel edges (θ < 1e-3 rad) are ill-conditioned along the edges
  (ε·s/θ); the pieces computed from P and from Q would leave gaps in the chain, which
  :func:`_gap_pieces` closes on the few pairs concerned, so that area and centroid stay
  exact to rounding. G itself is ill-conditioned there (it follows the crossing points), in
  this kernel as in the plain one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from refdem.geometry import validate_convex_polygon, validate_convex_polygons
from refdem.packed_polygons import PackedPolygons

#: Relative distance below which a vertex is taken to lie on an edge line (× scale s).
BOUNDARY_TOLERANCE = 1e-12
#: Area ratio A / s² at or below which two polygons only touch (no contact).
TOUCHING_AREA_RATIO = 1e-28
#: Relative widening (× s·|u|) of the slab cut-off that selects the edge chains, far above
#: the rounding of the projections (a few ulp) and harmless: extra edges are merely clipped.
CHAIN_MARGIN = 1e-9
#: Width groups: the short group holds at least this fraction of the pairs; batches of fewer
#: pairs than ``MIN_GROUP_SPLIT_PAIRS`` are never split (the second pass would not pay).
SHORT_GROUP_FRACTION = 0.9
MIN_GROUP_SPLIT_PAIRS = 256
MIN_GROUP_SPLIT_SAVING = 0.7
#: Pieces on edges closer to parallel than this angle [rad] get their crossings joined
#: (gap ε·s/θ, up to the whole edge for edges parallel up to rounding, θ ~ 1e-12): each run
#: start of Q is joined to the nearest run end of P; piece ends within CLOSURE_TOLERANCE·s
#: of a start of the same polygon continue the same run.
GRAZING_ANGLE = 1e-3
CLOSURE_TOLERANCE = 1e-13
#: Added to |D_a − D_b| so that zero-length or parallel edges divide without NaN; far below
#: any distance product of a polygon of size ≥ 1e-100 m.
_TINY = 1e-300


@dataclass(frozen=True)
class OverlapBatch:
    """Overlap of B polygon pairs (P_b, Q_b); field conventions as ``refdem.geometry.Overlap``.

    Rows without contact (area ≤ 1e-28·s²) are all zeros, ``point_count`` 0 and ``points`` NaN.

    Attributes
    ----------
    area : ndarray, shape (B,)
        Overlap area A ≥ 0.
    centroid : ndarray, shape (B, 2)
        Centroid F of the overlap polygon (the paper's force point, Fig. 1).
    area_gradient : ndarray, shape (B, 2)
        G = ∇_{x_Q} A (docs/model.md#overlap-geometry); points from Q into P.
    area_rate_moment : ndarray, shape (B,)
        K, so that Ȧ = U·G + Ω·K for the relative rigid motion Δv(x) = U + Ω ẑ × x (world
        coordinates, moments about the world origin).
    chord_length : ndarray, shape (B,)
        L = |G|.
    normal : ndarray, shape (B, 2)
        Unit normal from P towards Q, n = −G/|G|; along the centroid line for containment;
        zero when those centroids coincide as well.
    chord_midpoint : ndarray, shape (B, 2), or None
        Point of the line of action {p : p × G = K} closest to the mean of ``points``; zero when
        |G| ≈ 0 or there are no points. None unless requested.
    point_count : ndarray, shape (B,), int64, or None
        Number k_b of outline intersection points.
    points : ndarray, shape (B, 2·n_max, 2), or None
        Outline intersection points sorted by angle about the centroid (CCW from −π), NaN past
        ``point_count``.
    """

    area: np.ndarray
    centroid: np.ndarray
    area_gradient: np.ndarray
    area_rate_moment: np.ndarray
    chord_length: np.ndarray
    normal: np.ndarray
    chord_midpoint: np.ndarray | None
    point_count: np.ndarray | None
    points: np.ndarray | None


class _Frame(NamedTuple):
    """Per-pair reference point c (midpoint of the two bounding-box centres) and scale s, (B,)."""

    reference_x: np.ndarray
    reference_y: np.ndarray
    scale: np.ndarray
    p_centre_x: np.ndarray  # bounding-box centres relative to c
    p_centre_y: np.ndarray
    q_centre_x: np.ndarray
    q_centre_y: np.ndarray


def _frame(p: PackedPolygons, q: PackedPolygons) -> _Frame:
    """Reference point and scale s = max extent of the two bounding boxes (conventions)."""
    p_min_x, p_max_x = p.x.min(axis=0), p.x.max(axis=0)
    p_min_y, p_max_y = p.y.min(axis=0), p.y.max(axis=0)
    q_min_x, q_max_x = q.x.min(axis=0), q.x.max(axis=0)
    q_min_y, q_max_y = q.y.min(axis=0), q.y.max(axis=0)
    scale = np.maximum(
        np.maximum(p_max_x - p_min_x, p_max_y - p_min_y),
        np.maximum(q_max_x - q_min_x, q_max_y - q_min_y),
    )
    # Commutative sums: swapping P and Q gives bitwise the same reference point.
    p_sum_x, p_sum_y = p_min_x + p_max_x, p_min_y + p_max_y
    q_sum_x, q_sum_y = q_min_x + q_max_x, q_min_y + q_max_y
    reference_x = 0.25 * (p_sum_x + q_sum_x)
    reference_y = 0.25 * (p_sum_y + q_sum_y)
    return _Frame(
        reference_x,
        reference_y,
        scale,
        0.5 * p_sum_x - reference_x,
        0.5 * p_sum_y - reference_y,
        0.5 * q_sum_x - reference_x,
        0.5 * q_sum_y - reference_y,
    )


def _length(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """√(x² + y²) (np.hypot is ten times slower; no overflow at polygon scales)."""
    return np.sqrt(x * x + y * y)


def _front_chain(
    x: np.ndarray, y: np.ndarray, candidate: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices of the contiguous chain of candidate edges of every polygon.

    Parameters
    ----------
    x, y : (n, B)
        Padded vertex rows; edge k runs from slot k to slot (k + 1) mod n.
    candidate : (n, B) bool
        Edges that may touch the other polygon; per column a cyclically contiguous run (a
        column with several runs, possible only through rounding, keeps all its edges).

    Returns
    -------
    chain_x, chain_y : (W + 1, B)
        Vertices start, start + 1, …, start + length (mod n) of the run, W the longest run;
        shorter runs repeat their last vertex (zero-length edges that contribute nothing).
    length : (B,) int
        Number of edges of every chain.
    """
    n, pair_count = x.shape
    first = candidate & ~np.roll(candidate, 1, axis=0)
    runs = first.sum(axis=0)
    slot_index = np.arange(n)[:, None]
    start = (first * slot_index).sum(axis=0)
    length = candidate.sum(axis=0)
    several = runs > 1
    if several.any():
        start[several] = 0
        length[several] = n
    width = max(int(length.max()), 1)
    position = np.minimum(np.arange(width + 1)[:, None], length[None, :])
    # Rows of the doubled arrays [x; x] up to start + n < 2n: no modulo needed.
    flat_index = (start + position) * pair_count + np.arange(pair_count)
    chain_x = np.take(np.concatenate([x, x]).ravel(), flat_index)
    chain_y = np.take(np.concatenate([y, y]).ravel(), flat_index)
    return chain_x, chain_y, length


class _Chains(NamedTuple):
    """Edge chains of P and Q (relative coordinates, (W_P + 1, B) and (W_Q + 1, B)) and lengths."""

    p_x: np.ndarray
    p_y: np.ndarray
    q_x: np.ndarray
    q_y: np.ndarray
    p_length: np.ndarray
    q_length: np.ndarray


def _front_chains(p: PackedPolygons, q: PackedPolygons, frame: _Frame) -> _Chains:
    """Relative coordinates of the edge chains of P and Q that can touch the other polygon.

    With u the direction between the bounding-box centres (any direction would be exact;
    this one keeps the chains short), h_P = max_P u·x and h_Q = min_Q u·x, the overlap lies
    in the slab h_Q ≤ u·x ≤ h_P.

    * An edge of P entirely below h_Q (of Q entirely above h_P) cannot touch the other
      polygon: it contributes no piece.
    * The edges of Q that reach below h_P form one contiguous chain J around Q's lowest
      vertex v (a level set of a linear function on a convex outline is one arc). The
      region ∩_{j∈J} H_j agrees with Q below h_P: its boundary there is the part of the
      chain below h_P, and the rays that continue the two end edges of the chain point
      upwards. Every edge of P lies below h_P, so clipping it by the half-planes of J
      gives the same piece as clipping it by all of Q. Likewise for Q's edges and the
      chain of P above h_Q. If all edges qualify (deep overlap, or u = 0 for coinciding
      centres), the chain is the whole polygon.

    The cut-offs are widened by 1e-9·s·|u| (``CHAIN_MARGIN``), so rounding never drops an
    edge; extra edges are exact too (more half-planes that contain the polygon).
    """
    px = p.x - frame.reference_x
    py = p.y - frame.reference_y
    qx = q.x - frame.reference_x
    qy = q.y - frame.reference_y
    direction_x = frame.q_centre_x - frame.p_centre_x
    direction_y = frame.q_centre_y - frame.p_centre_y
    margin = CHAIN_MARGIN * frame.scale * _length(direction_x, direction_y)
    p_projection = direction_x * px + direction_y * py
    q_projection = direction_x * qx + direction_y * qy
    p_high = p_projection.max(axis=0) + margin
    q_low = q_projection.min(axis=0) - margin
    p_candidate = np.maximum(p_projection, np.roll(p_projection, -1, axis=0)) >= q_low
    q_candidate = np.minimum(q_projection, np.roll(q_projection, -1, axis=0)) <= p_high
    p_chain_x, p_chain_y, p_length = _front_chain(px, py, p_candidate)
    q_chain_x, q_chain_y, q_length = _front_chain(qx, qy, q_candidate)
    return _Chains(p_chain_x, p_chain_y, q_chain_x, q_chain_y, p_length, q_length)


def _signed_distances(
    edges_x: np.ndarray, edges_y: np.ndarray, planes_x: np.ndarray, planes_y: np.ndarray
) -> np.ndarray:
    """D[j, k, b] = e_j × (v_k − q_j): vertex k of the clipped chain against edge j of the other.

    Parameters
    ----------
    edges_x, edges_y : (V, B)
        Vertex rows of the chain whose edges (rows k → k + 1) are clipped (vertices v_k).
    planes_x, planes_y : (m + 1, B)
        Vertex rows of the chain giving the half-planes (vertices q_j, edges e_j = q_{j+1} − q_j).

    Returns
    -------
    ndarray, shape (m, V, B)
        |e_j| times the signed distance of v_k to the line of edge j; ≥ 0 inside (left side).
    """
    plane_dx = planes_x[1:] - planes_x[:-1]
    plane_dy = planes_y[1:] - planes_y[:-1]
    plane_offset = plane_dx * planes_y[:-1] - plane_dy * planes_x[:-1]
    distances = plane_dx[:, None, :] * edges_y[None, :, :]
    distances -= plane_dy[:, None, :] * edges_x[None, :, :]
    distances -= plane_offset[:, None, :]
    return distances


def _interval(
    negative_at_start: np.ndarray, negative_at_end: np.ndarray, denominator: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Cyrus–Beck interval from max(−D_a, 0), max(−D_b, 0) and |D_a − D_b| + tiny, all (m, W, B).

    Half-plane j is entered at t = D_a/(D_a − D_b) when D_a < 0 ≤ D_b and left there when
    D_b < 0 ≤ D_a. Without masks: t_enter = max(−D_a, 0)/|D_a − D_b| and
    1 − t_leave = max(−D_b, 0)/|D_a − D_b| (both 0 for a half-plane that does not constrain the
    edge); when D_a, D_b < 0 their sum exceeds 1 (|D_a| + |D_b| > |D_a − D_b|), so the
    interval comes out empty. Empty intervals are returned as t_end = t_start ∈ [0, 1].
    ``denominator`` is overwritten.

    Returns
    -------
    t_start, t_end : (W, B)
    """
    with np.errstate(over="ignore"):
        entering = np.divide(negative_at_start, denominator)
        np.divide(negative_at_end, denominator, out=denominator)
    t_start = entering.max(axis=0)
    np.minimum(t_start, 1.0, out=t_start)
    t_end = denominator.max(axis=0)
    np.subtract(1.0, t_end, out=t_end)
    np.maximum(t_end, t_start, out=t_end)
    return t_start, t_end


def _clip_parameters(
    distances: np.ndarray, grazing_limit: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Cyrus–Beck intervals of all edges from the vertex distances D (m, V, B), see :func:`_interval`.

    Edge k runs from vertex k (D_a = D[:, k]) to vertex k + 1 (D_b = D[:, k + 1]); the
    per-vertex arrays are shared by the two edges of every vertex.

    Since D_a − D_b = d_k × e_j, |D_a − D_b| = |d_k||e_j| sin θ_jk: compared with
    ``grazing_limit`` (m, V − 1, B), it flags nearly parallel edges (:func:`_gap_pieces`).

    Returns
    -------
    t_start, t_end : (V − 1, B)
    absolute_distances : (m, V, B)
        |D| (for the degeneracy test).
    grazing : (B,) bool, or None without ``grazing_limit``
    """
    positive = np.maximum(distances, 0.0)
    negative = np.subtract(positive, distances)
    denominator = np.subtract(distances[:, :-1], distances[:, 1:])
    np.abs(denominator, out=denominator)
    grazing = None if grazing_limit is None else (denominator < grazing_limit).any(axis=(0, 1))
    denominator += _TINY
    t_start, t_end = _interval(negative[:, :-1], negative[:, 1:], denominator)
    np.add(positive, negative, out=positive)
    return t_start, t_end, positive, grazing


class _ClippedEdges(NamedTuple):
    """Cyrus–Beck result for the chain edges of one polygon, all of shape (W, B).

    Piece = a + t·(b − a) for t in [t_start, t_end]; weight 1 (a piece of ∂O) or 0;
    ``shared``: the piece lies on both outlines (coincident edges), so it counts for area
    and centroid but not for G and K.
    """

    t_start: np.ndarray
    t_end: np.ndarray
    weight: np.ndarray
    start_on_other: np.ndarray
    end_on_other: np.ndarray
    shared: np.ndarray


def _plane_tolerance(planes_x: np.ndarray, planes_y: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """1e-12·s·|e_j| (m, B): the bound on |D| of a vertex within 1e-12·s of the line of edge j."""
    return BOUNDARY_TOLERANCE * scale * _length(planes_x[1:] - planes_x[:-1], planes_y[1:] - planes_y[:-1])


def _edge_weight(valid: np.ndarray, edges_x: np.ndarray, edges_y: np.ndarray) -> np.ndarray:
    """1.0 for non-empty pieces of edges of non-zero length, else 0.0, shape (W, B)."""
    nonzero = (edges_x[1:] != edges_x[:-1]) | (edges_y[1:] != edges_y[:-1])
    return (valid & nonzero).astype(np.float64)


def _clip_generic(
    edges_x: np.ndarray,
    edges_y: np.ndarray,
    planes_x: np.ndarray,
    planes_y: np.ndarray,
    scale: np.ndarray,
    with_grazing: bool = False,
) -> tuple[_ClippedEdges, np.ndarray, np.ndarray | None]:
    """Clip the chain edges (V, B) by the chain half-planes (m + 1, B), generic path.

    Returns the clipped edges, a (B,) mask of the pairs with a vertex within 1e-12·s of a
    half-plane line (those must be recomputed by :func:`_clip_degenerate`) and, if asked
    for, a (B,) mask of the pairs with an edge within ``GRAZING_ANGLE`` of parallel to an
    edge of the other chain.
    """
    distances = _signed_distances(edges_x, edges_y, planes_x, planes_y)
    plane_length = _length(planes_x[1:] - planes_x[:-1], planes_y[1:] - planes_y[:-1])
    grazing_limit = None
    if with_grazing:
        edge_length = _length(edges_x[1:] - edges_x[:-1], edges_y[1:] - edges_y[:-1])
        # Strict comparison: zero-length (padding) edges are never flagged.
        grazing_limit = (np.sin(GRAZING_ANGLE) * plane_length)[:, None, :] * edge_length[None]
    t_start, t_end, absolute_distances, grazing = _clip_parameters(distances, grazing_limit)
    tolerance = BOUNDARY_TOLERANCE * scale * plane_length
    near_line = (absolute_distances.min(axis=1) <= tolerance) & (tolerance > 0.0)
    weight = _edge_weight(t_end > t_start, edges_x, edges_y)
    clipped = _ClippedEdges(t_start, t_end, weight, t_start > 0.0, t_end < 1.0, np.zeros(weight.shape, dtype=bool))
    return clipped, near_line.any(axis=0), grazing


def _clip_ignoring(
    distances: np.ndarray,
    coincident: np.ndarray,
    near_line: np.ndarray,
    edges_x: np.ndarray,
    edges_y: np.ndarray,
    keep_coincident: bool,
) -> _ClippedEdges:
    """Clip edges (V, S) by the other chain, ignoring the line each edge coincides with.

    Parameters
    ----------
    distances : (m, V, S)
        Vertex distances to the other chain's lines, :func:`_signed_distances`.
    coincident : (m, V − 1, S) bool
        Edge k lies on line j (same orientation): that constraint is dropped, so that edge k,
        clipped by the remaining lines, is the common segment of the two edges (the part of
        ∂O on that line). It is kept, as a shared piece, in the list of P only
        (``keep_coincident``), so that it is counted once.
    near_line : (m, V, S) bool
        Vertex within 1e-12·s of a line: where it ends a piece, it lies on the other outline.
    """
    at_start = distances[:, :-1].copy()
    at_end = distances[:, 1:].copy()
    at_start[coincident] = 1.0  # any positive value: inside, no constraint
    at_end[coincident] = 1.0
    denominator = np.abs(at_start - at_end) + _TINY
    t_start, t_end = _interval(np.maximum(-at_start, 0.0), np.maximum(-at_end, 0.0), denominator)
    on_common_line = coincident.any(axis=0)
    valid = t_end > t_start
    if not keep_coincident:
        valid &= ~on_common_line
    weight = _edge_weight(valid, edges_x, edges_y)
    vertex_on_other = near_line.any(axis=0)
    start_on_other = (t_start > 0.0) | vertex_on_other[:-1]
    end_on_other = (t_end < 1.0) | vertex_on_other[1:]
    shared = on_common_line if keep_coincident else np.zeros_like(on_common_line)
    return _ClippedEdges(t_start, t_end, weight, start_on_other, end_on_other, shared)


def _clip_degenerate(
    p_x: np.ndarray, p_y: np.ndarray, q_x: np.ndarray, q_y: np.ndarray, scale: np.ndarray
) -> tuple[_ClippedEdges, _ClippedEdges]:
    """Both clippings for pairs with a vertex within 1e-12·s of a line of the other polygon.

    Such distances are set to zero (the vertex is on the line: inside, and on the other
    outline where it ends a piece; an overlap thinner than 1e-12·s may vanish, an area error
    below 1e-12·s²). Edge k of P and edge j of Q are *coincident* when all four
    end points lie within 1e-12·s of the other edge's line and the edges point the same way
    — a symmetric test; see :func:`_clip_ignoring`.
    """
    distances_pq = _signed_distances(p_x, p_y, q_x, q_y)  # [j, k]: P vertex k, Q line j
    distances_qp = _signed_distances(q_x, q_y, p_x, p_y)  # [k, j]: Q vertex j, P line k
    tolerance_q = _plane_tolerance(q_x, q_y, scale)[:, None, :]
    tolerance_p = _plane_tolerance(p_x, p_y, scale)[:, None, :]
    near_pq = (np.abs(distances_pq) <= tolerance_q) & (tolerance_q > 0.0)
    near_qp = (np.abs(distances_qp) <= tolerance_p) & (tolerance_p > 0.0)
    p_edge_on_q_line = near_pq[:, :-1] & near_pq[:, 1:]
    q_edge_on_p_line = (near_qp[:, :-1] & near_qp[:, 1:]).transpose(1, 0, 2)
    p_dx, p_dy = p_x[1:] - p_x[:-1], p_y[1:] - p_y[:-1]
    q_dx, q_dy = q_x[1:] - q_x[:-1], q_y[1:] - q_y[:-1]
    same_direction = q_dx[:, None, :] * p_dx[None] + q_dy[:, None, :] * p_dy[None] > 0.0
    coincident = p_edge_on_q_line & q_edge_on_p_line & same_direction  # [j, k]
    # A vertex on a line (e.g. a shared vertex) is exactly on it: rounding noise in its
    # distance would otherwise move the crossing along a grazing line by ε·s/θ.
    distances_pq[near_pq] = 0.0
    distances_qp[near_qp] = 0.0
    clipped_p = _clip_ignoring(distances_pq, coincident, near_pq, p_x, p_y, keep_coincident=True)
    clipped_q = _clip_ignoring(distances_qp, coincident.transpose(1, 0, 2), near_qp, q_x, q_y, keep_coincident=False)
    return clipped_p, clipped_q


def _replace_columns(clipped: _ClippedEdges, columns: np.ndarray, part: _ClippedEdges) -> _ClippedEdges:
    """``clipped`` with the pair columns ``columns`` replaced by ``part``."""
    merged = []
    for full, replacement in zip(clipped, part):
        full = full.copy()
        full[:, columns] = replacement
        merged.append(full)
    return _ClippedEdges(*merged)


class _Pieces(NamedTuple):
    """Boundary pieces of O on one polygon's chain edges, relative coordinates, shape (W, B)."""

    start_x: np.ndarray
    start_y: np.ndarray
    end_x: np.ndarray
    end_y: np.ndarray
    weight: np.ndarray
    start_on_other: np.ndarray
    end_on_other: np.ndarray
    shared: np.ndarray


def _pieces(clipped: _ClippedEdges, chain_x: np.ndarray, chain_y: np.ndarray) -> _Pieces:
    """Piece end points a + t·(b − a) from the clip parameters."""
    vertex_x, vertex_y = chain_x[:-1], chain_y[:-1]
    edge_dx = chain_x[1:] - vertex_x
    edge_dy = chain_y[1:] - vertex_y
    present = clipped.weight > 0.0
    return _Pieces(
        start_x=vertex_x + clipped.t_start * edge_dx,
        start_y=vertex_y + clipped.t_start * edge_dy,
        end_x=vertex_x + clipped.t_end * edge_dx,
        end_y=vertex_y + clipped.t_end * edge_dy,
        weight=clipped.weight,
        start_on_other=clipped.start_on_other & present,
        end_on_other=clipped.end_on_other & present,
        shared=clipped.shared,
    )


def _chain_ends(
    start_x: np.ndarray, start_y: np.ndarray, end_x: np.ndarray, end_y: np.ndarray, valid: np.ndarray, tolerance: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Which piece starts (ends) are not the end (start) of another piece of the same list, (W, S).

    Those are the points where ∂O passes from one polygon's outline to the other's.
    """
    gap_x = start_x[:, None, :] - end_x[None, :, :]
    gap_y = start_y[:, None, :] - end_y[None, :, :]
    joined = (gap_x * gap_x + gap_y * gap_y <= tolerance * tolerance) & valid[:, None, :] & valid[None, :, :]
    return valid & ~joined.any(axis=1), valid & ~joined.any(axis=0)


def _nearest(
    target_x: np.ndarray, target_y: np.ndarray, source_x: np.ndarray, source_y: np.ndarray, source_ok: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every target point (m, S) the nearest admissible source point (n, S) and its distance."""
    dx = target_x[:, None, :] - source_x[None, :, :]
    dy = target_y[:, None, :] - source_y[None, :, :]
    distance = np.where(source_ok[None, :, :], np.sqrt(dx * dx + dy * dy), np.inf)
    nearest = distance.argmin(axis=1)
    return (
        np.take_along_axis(source_x, nearest, axis=0),
        np.take_along_axis(source_y, nearest, axis=0),
        np.take_along_axis(distance, nearest[:, None, :], axis=1)[:, 0],
    )


class _Gaps(NamedTuple):
    """Joining segments (:func:`_gap_pieces`) of the pair columns ``columns`` only."""

    columns: np.ndarray
    pieces: _Pieces


def _gap_pieces(pieces_p: _Pieces, pieces_q: _Pieces, grazing: np.ndarray, scale: np.ndarray) -> _Gaps | None:
    """Segments that close the chain of pieces where nearly parallel edges cross.

    A crossing point is computed twice: as the end (start) of a P piece and as the start
    (end) of a Q piece. Where two edges cross at a small angle θ the two results differ
    along the (nearly common) line by about ε·s/θ, up to a whole edge for edges parallel up
    to rounding (then a piece may even come out empty), and the open chain would shift the
    area by that gap times the size of O. For the pairs with nearly parallel edges
    (``grazing``, from :func:`_clip_generic`: within ``GRAZING_ANGLE``, where the gaps could
    exceed 4ε·s/sin θ ≈ 4e-13·s, i.e. 2e-13·s² of area), the pieces of both lists are grouped into runs (a piece whose end
    is the start of another piece of the same list continues the run) and every run end is
    joined to the nearest run start of either list, ∂O being one closed loop of runs. The
    joining segment lies along both lines (it is a piece of ∂O on both outlines): a shared
    piece, counted for area and centroid but not for G and K.
    Returns None when no pair needs a join.
    """
    columns = np.flatnonzero(grazing)
    if columns.size == 0:
        return None
    both = _Pieces(*(np.concatenate([field_p[:, columns], field_q[:, columns]]) for field_p, field_q in zip(pieces_p, pieces_q)))
    join_tolerance = CLOSURE_TOLERANCE * scale[columns]
    valid = both.weight > 0.0
    # Runs within each list only: the two outlines meet only through the gaps.
    rows_p = pieces_p.weight.shape[0]
    run_start = np.zeros_like(valid)
    run_end = np.zeros_like(valid)
    for part in (slice(0, rows_p), slice(rows_p, None)):
        run_start[part], run_end[part] = _chain_ends(
            both.start_x[part], both.start_y[part], both.end_x[part], both.end_y[part], valid[part], join_tolerance
        )
    next_x, next_y, distance = _nearest(both.end_x, both.end_y, both.start_x, both.start_y, run_start)
    join = run_end & np.isfinite(distance)
    no_points = np.zeros(join.shape, dtype=bool)
    gap = _Pieces(both.end_x, both.end_y, next_x, next_y, join.astype(np.float64), no_points, no_points, join)
    return _Gaps(columns, gap)


class _GreenSums(NamedTuple):
    """Sums over one piece list relative to the anchor c, each of shape (B,)."""

    twice_area: np.ndarray      # Σ w (a × b)
    first_moment_x: np.ndarray  # Σ w (a × b)(a_x + b_x)
    first_moment_y: np.ndarray  # Σ w (a × b)(a_y + b_y)
    edge_sum_x: np.ndarray      # Σ' w (b_x − a_x), Σ' over the pieces not shared
    edge_sum_y: np.ndarray      # Σ' w (b_y − a_y)
    rate_moment: np.ndarray     # −½ Σ' w (|b|² − |a|²) = Σ' w m × R₋₉₀(b − a)


def _green_sums(pieces: _Pieces, anchor_x: np.ndarray, anchor_y: np.ndarray) -> _GreenSums:
    """Green's-theorem sums of one piece list, coordinates taken relative to the anchor."""
    weight = pieces.weight
    ax = pieces.start_x - anchor_x
    ay = pieces.start_y - anchor_y
    bx = pieces.end_x - anchor_x
    by = pieces.end_y - anchor_y
    weighted_cross = weight * (ax * by - ay * bx)
    own_weight = np.where(pieces.shared, 0.0, weight)
    return _GreenSums(
        twice_area=weighted_cross.sum(axis=0),
        first_moment_x=(weighted_cross * (ax + bx)).sum(axis=0),
        first_moment_y=(weighted_cross * (ay + by)).sum(axis=0),
        edge_sum_x=(own_weight * (bx - ax)).sum(axis=0),
        edge_sum_y=(own_weight * (by - ay)).sum(axis=0),
        rate_moment=-0.5 * (own_weight * ((bx * bx + by * by) - (ax * ax + ay * ay))).sum(axis=0),
    )


def _empty_batch(point_slots: int | None) -> OverlapBatch:
    """The OverlapBatch of zero pairs."""
    return OverlapBatch(
        area=np.zeros(0),
        centroid=np.zeros((0, 2)),
        area_gradient=np.zeros((0, 2)),
        area_rate_moment=np.zeros(0),
        chord_length=np.zeros(0),
        normal=np.zeros((0, 2)),
        chord_midpoint=None if point_slots is None else np.zeros((0, 2)),
        point_count=None if point_slots is None else np.zeros(0, dtype=np.int64),
        points=None if point_slots is None else np.zeros((0, point_slots, 2)),
    )


def _clip_chains(
    p_x: np.ndarray, p_y: np.ndarray, q_x: np.ndarray, q_y: np.ndarray, scale: np.ndarray
) -> tuple[_ClippedEdges, _ClippedEdges, np.ndarray]:
    """Clip the chain of P by that of Q and vice versa; degenerate pairs by :func:`_clip_degenerate`.

    Also returns the (B,) grazing mask (:func:`_clip_generic`).
    """
    clipped_p, degenerate_p, grazing = _clip_generic(p_x, p_y, q_x, q_y, scale, with_grazing=True)
    clipped_q, degenerate_q, _ = _clip_generic(q_x, q_y, p_x, p_y, scale)
    degenerate = np.flatnonzero(degenerate_p | degenerate_q)
    if degenerate.size:
        part_p, part_q = _clip_degenerate(
            p_x[:, degenerate], p_y[:, degenerate], q_x[:, degenerate], q_y[:, degenerate], scale[degenerate]
        )
        clipped_p = _replace_columns(clipped_p, degenerate, part_p)
        clipped_q = _replace_columns(clipped_q, degenerate, part_q)
    return clipped_p, clipped_q, grazing


def _short_width(width: np.ndarray) -> int | None:
    """Chain width covering ``SHORT_GROUP_FRACTION`` of the pairs, if a split into two groups pays.

    The clipping cost grows like W² per pair; a few deep overlaps (long chains) would
    otherwise set W for the whole batch. The split costs a second pass and the gathering
    of columns, so it is taken only when it saves at least ``MIN_GROUP_SPLIT_SAVING`` of
    the W² estimate (measured: no gain at W 6 → 4, a 40 % gain at W 12 → 4).
    """
    if width.size < MIN_GROUP_SPLIT_PAIRS:
        return None
    counts = np.bincount(width)
    short = int(np.searchsorted(np.cumsum(counts), SHORT_GROUP_FRACTION * width.size))
    longest = len(counts) - 1
    short_count = counts[: short + 1].sum()
    saving = short_count * (longest**2 - short**2) / (width.size * max(longest, 1) ** 2)
    return short if saving >= MIN_GROUP_SPLIT_SAVING else None


def _empty_clipped(edge_count: int, pair_count: int) -> _ClippedEdges:
    """Clip result with no pieces, shape (edge_count, pair_count)."""
    zeros = np.zeros((edge_count, pair_count))
    no = np.zeros((edge_count, pair_count), dtype=bool)
    return _ClippedEdges(zeros, zeros.copy(), zeros.copy(), no, no.copy(), no.copy())


def _clip_in_width_groups(
    chains: _Chains, scale: np.ndarray
) -> tuple[_ClippedEdges, _ClippedEdges, np.ndarray]:
    """:func:`_clip_chains` on all pairs, or separately on the pairs with short and long chains.

    Rows beyond a short chain only repeat its last vertex (zero-length edges), so the short
    group is clipped with its first rows only and the rest of its rows stay empty.
    """
    width = np.maximum(chains.p_length, chains.q_length)
    short_width = _short_width(width)
    if short_width is None:
        return _clip_chains(chains.p_x, chains.p_y, chains.q_x, chains.q_y, scale)
    short = width <= short_width
    results_p = _empty_clipped(chains.p_x.shape[0] - 1, width.size)
    results_q = _empty_clipped(chains.q_x.shape[0] - 1, width.size)
    grazing = np.zeros(width.size, dtype=bool)
    for columns, rows in ((np.flatnonzero(short), short_width + 1), (np.flatnonzero(~short), None)):
        part_p, part_q, grazing[columns] = _clip_chains(
            chains.p_x[:rows, columns],
            chains.p_y[:rows, columns],
            chains.q_x[:rows, columns],
            chains.q_y[:rows, columns],
            scale[columns],
        )
        for full, part in zip(results_p + results_q, part_p + part_q):
            full[: part.shape[0], columns] = part
    return results_p, results_q, grazing


def overlap_packed(
    p: PackedPolygons,
    q: PackedPolygons,
    *,
    p_centroid: np.ndarray | None = None,
    q_centroid: np.ndarray | None = None,
    with_points: bool = False,
) -> OverlapBatch:
    """Overlap of the pairs (P_b, Q_b) = (column b of p, column b of q); no input validation.

    Parameters
    ----------
    p, q : PackedPolygons
        B convex CCW polygons each (columns paired by index); vertex counts may differ.
    p_centroid, q_centroid : ndarray, shape (B, 2), optional
        Polygon centroids, used only for the containment normal; computed when None.
    with_points : bool
        Also compute ``points``, ``point_count`` and ``chord_midpoint`` (slower).

    Returns
    -------
    OverlapBatch
        See its docstring; conventions of docs/model.md#overlap-geometry and the shared overlap conventions.
    """
    if p.x.shape[1] != q.x.shape[1]:
        raise ValueError(f"p and q hold different numbers of polygons ({p.x.shape[1]} != {q.x.shape[1]})")
    if p.x.shape[1] == 0:
        return _empty_batch(2 * max(p.x.shape[0], q.x.shape[0]) if with_points else None)
    frame = _frame(p, q)
    chains = _front_chains(p, q, frame)
    clipped_p, clipped_q, grazing = _clip_in_width_groups(chains, frame.scale)
    p_chain_x, p_chain_y, q_chain_x, q_chain_y = chains.p_x, chains.p_y, chains.q_x, chains.q_y
    pieces_p = _pieces(clipped_p, p_chain_x, p_chain_y)
    pieces_q = _pieces(clipped_q, q_chain_x, q_chain_y)
    gaps = _gap_pieces(pieces_p, pieces_q, grazing, frame.scale)
    return _assemble(
        pieces_p,
        pieces_q,
        gaps,
        frame,
        p,
        q,
        p_centroid,
        q_centroid,
        2 * max(p.x.shape[0], q.x.shape[0]) if with_points else None,
    )


def _assemble(
    pieces_p: _Pieces,
    pieces_q: _Pieces,
    gaps: _Gaps | None,
    frame: _Frame,
    p: PackedPolygons,
    q: PackedPolygons,
    p_centroid: np.ndarray | None,
    q_centroid: np.ndarray | None,
    point_slots: int | None,
) -> OverlapBatch:
    """Green's-theorem sums over the pieces and the derived normal, chord and points.

    Every sum is formed per piece list and then combined with commutative operations. With
    the closed chain of pieces (Σ d = 0, Σ m·d = 0), G = ½ R₋₉₀ (Σ'_Q d − Σ'_P d) and
    K = ½ (K'_Q − K'_P), the primes leaving out shared pieces (module docstring): swapping P
    and Q gives exactly −G and −K, and the same area and centroid up to the rounding of the
    shared pieces (exactly, without them). ``gaps`` (:func:`_gap_pieces`) close the chain
    where nearly parallel edges cross. ``point_slots`` None skips the outline points and the
    chord midpoint.
    """
    scale = frame.scale
    # Anchor inside O (mean of the piece start points), so that tiny overlaps keep their digits.
    weight_p, weight_q = pieces_p.weight, pieces_q.weight
    weight_sum = weight_p.sum(axis=0) + weight_q.sum(axis=0)
    safe_weight_sum = np.where(weight_sum > 0.0, weight_sum, 1.0)
    anchor_x = ((weight_p * pieces_p.start_x).sum(axis=0) + (weight_q * pieces_q.start_x).sum(axis=0)) / safe_weight_sum
    anchor_y = ((weight_p * pieces_p.start_y).sum(axis=0) + (weight_q * pieces_q.start_y).sum(axis=0)) / safe_weight_sum
    sums_p = _green_sums(pieces_p, anchor_x, anchor_y)
    sums_q = _green_sums(pieces_q, anchor_x, anchor_y)
    twice_area = sums_p.twice_area + sums_q.twice_area
    first_moment_x = sums_p.first_moment_x + sums_q.first_moment_x
    first_moment_y = sums_p.first_moment_y + sums_q.first_moment_y
    if gaps is not None:
        columns = gaps.columns
        sums_gap = _green_sums(gaps.pieces, anchor_x[columns], anchor_y[columns])
        twice_area[columns] += sums_gap.twice_area
        first_moment_x[columns] += sums_gap.first_moment_x
        first_moment_y[columns] += sums_gap.first_moment_y
    area = 0.5 * twice_area
    contact = area > TOUCHING_AREA_RATIO * scale * scale
    safe_twice_area = np.where(contact, twice_area, 1.0)
    centroid_x = first_moment_x / (3.0 * safe_twice_area) + anchor_x
    centroid_y = first_moment_y / (3.0 * safe_twice_area) + anchor_y

    gradient_x = 0.5 * (sums_q.edge_sum_y - sums_p.edge_sum_y)
    gradient_y = -0.5 * (sums_q.edge_sum_x - sums_p.edge_sum_x)
    moment_about_anchor = 0.5 * (sums_q.rate_moment - sums_p.rate_moment)
    # K about the reference point, then about the world origin: K_o = K_c + c × G.
    moment_relative = moment_about_anchor + (anchor_x * gradient_y - anchor_y * gradient_x)
    moment = moment_relative + (frame.reference_x * gradient_y - frame.reference_y * gradient_x)
    chord_length = _length(gradient_x, gradient_y)

    has_gradient = chord_length > BOUNDARY_TOLERANCE * scale
    safe_length = np.where(has_gradient, chord_length, 1.0)
    normal_x = -gradient_x / safe_length
    normal_y = -gradient_y / safe_length
    if not has_gradient[contact].all():
        if p_centroid is None:
            p_centroid = p.centroids()
        if q_centroid is None:
            q_centroid = q.centroids()
        line_x = q_centroid[:, 0] - p_centroid[:, 0]
        line_y = q_centroid[:, 1] - p_centroid[:, 1]
        line_length = _length(line_x, line_y)
        has_line = line_length > BOUNDARY_TOLERANCE * scale
        safe_line = np.where(has_line, line_length, 1.0)
        normal_x = np.where(has_gradient, normal_x, np.where(has_line, line_x / safe_line, 0.0))
        normal_y = np.where(has_gradient, normal_y, np.where(has_line, line_y / safe_line, 0.0))

    chord_midpoint = point_count = points = None
    if point_slots is not None:
        point_count, points, chord_midpoint = _outline_points(
            pieces_p,
            pieces_q,
            contact,
            centroid_x,
            centroid_y,
            gradient_x,
            gradient_y,
            moment_relative,
            chord_length,
            has_gradient,
            frame,
            point_slots,
        )

    zero = ~contact
    centroid = np.stack([centroid_x + frame.reference_x, centroid_y + frame.reference_y], axis=1)
    gradient = np.stack([gradient_x, gradient_y], axis=1)
    normal = np.stack([normal_x, normal_y], axis=1)
    centroid[zero] = 0.0
    gradient[zero] = 0.0
    normal[zero] = 0.0
    return OverlapBatch(
        area=np.where(contact, area, 0.0),
        centroid=centroid,
        area_gradient=gradient,
        area_rate_moment=np.where(contact, moment, 0.0),
        chord_length=np.where(contact, chord_length, 0.0),
        normal=normal,
        chord_midpoint=chord_midpoint,
        point_count=point_count,
        points=points,
    )


def _outline_points(
    pieces_p: _Pieces,
    pieces_q: _Pieces,
    contact: np.ndarray,
    centroid_x: np.ndarray,
    centroid_y: np.ndarray,
    gradient_x: np.ndarray,
    gradient_y: np.ndarray,
    moment_relative: np.ndarray,
    chord_length: np.ndarray,
    has_gradient: np.ndarray,
    frame: _Frame,
    point_slots: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Outline intersection points (vertices of O on both boundaries) and the chord midpoint.

    Candidates are the piece end points flagged as lying on the other boundary; they are
    sorted by angle about the centroid, and a candidate within 1e-12·s of its predecessor in
    that order is a duplicate (the same vertex of O reached from both piece lists).
    All inputs are relative to the reference point except the returned world coordinates.
    """
    candidate_x = np.concatenate([pieces_p.start_x, pieces_p.end_x, pieces_q.start_x, pieces_q.end_x])
    candidate_y = np.concatenate([pieces_p.start_y, pieces_p.end_y, pieces_q.start_y, pieces_q.end_y])
    flagged = np.concatenate(
        [pieces_p.start_on_other, pieces_p.end_on_other, pieces_q.start_on_other, pieces_q.end_on_other]
    )
    flagged &= contact
    angle = np.arctan2(candidate_y - centroid_y, candidate_x - centroid_x)
    angle = np.where(flagged, angle, np.inf)
    order = np.argsort(angle, axis=0, kind="stable")
    candidate_x = np.take_along_axis(candidate_x, order, axis=0)
    candidate_y = np.take_along_axis(candidate_y, order, axis=0)
    flagged = np.take_along_axis(flagged, order, axis=0)

    tolerance = BOUNDARY_TOLERANCE * frame.scale
    step = _length(candidate_x[1:] - candidate_x[:-1], candidate_y[1:] - candidate_y[:-1])
    duplicate = np.zeros_like(flagged)
    duplicate[1:] = flagged[1:] & flagged[:-1] & (step <= tolerance)
    keep = flagged & ~duplicate
    # The last kept point may repeat the first one across the −π/π cut.
    last = keep.shape[0] - 1 - np.argmax(keep[::-1], axis=0)
    columns = np.arange(keep.shape[1])
    wrap = _length(candidate_x[last, columns] - candidate_x[0], candidate_y[last, columns] - candidate_y[0])
    drop_last = (keep.sum(axis=0) > 1) & (wrap <= tolerance)
    keep[last[drop_last], columns[drop_last]] = False

    point_count = keep.sum(axis=0).astype(np.int64)
    compact = np.argsort(~keep, axis=0, kind="stable")
    candidate_x = np.take_along_axis(candidate_x, compact, axis=0)
    candidate_y = np.take_along_axis(candidate_y, compact, axis=0)
    rows = min(point_slots, candidate_x.shape[0])
    present = np.arange(point_slots)[:, None] < point_count[None, :]
    points_x = np.full((point_slots, keep.shape[1]), np.nan)
    points_y = np.full((point_slots, keep.shape[1]), np.nan)
    points_x[:rows] = np.where(present[:rows], candidate_x[:rows], np.nan)
    points_y[:rows] = np.where(present[:rows], candidate_y[:rows], np.nan)

    safe_count = np.maximum(point_count, 1)
    mean_x = np.where(present, points_x, 0.0).sum(axis=0) / safe_count
    mean_y = np.where(present, points_y, 0.0).sum(axis=0) / safe_count
    safe_length = np.where(has_gradient, chord_length, 1.0)
    shift = (moment_relative - (mean_x * gradient_y - mean_y * gradient_x)) / safe_length
    midpoint_x = mean_x + shift * gradient_y / safe_length + frame.reference_x
    midpoint_y = mean_y - shift * gradient_x / safe_length + frame.reference_y
    has_midpoint = has_gradient & (point_count > 0)
    chord_midpoint = np.stack(
        [np.where(has_midpoint, midpoint_x, 0.0), np.where(has_midpoint, midpoint_y, 0.0)], axis=1
    )
    points = np.stack([points_x + frame.reference_x, points_y + frame.reference_y], axis=2).transpose(1, 0, 2)
    return point_count, np.ascontiguousarray(points), chord_midpoint


def overlap_many(
    polygons_p: Sequence[np.ndarray], polygons_q: Sequence[np.ndarray], with_points: bool = True
) -> OverlapBatch:
    """Validated overlap of the pairs (polygons_p[b], polygons_q[b]).

    Parameters
    ----------
    polygons_p, polygons_q : sequences of array_like, each (n, 2), or arrays (B, n, 2)
        Convex counter-clockwise polygons in world coordinates, paired by index. When all
        polygons of a sequence have the same vertex count, it is packed with array
        operations and validated by a compiled test that accepts plainly valid polygons
        (:mod:`refdem.compiled.validation`, with numba), else with array operations (no
        Python loop per polygon); otherwise polygon by polygon.
    with_points : bool
        Also compute the outline intersection points and the chord midpoint (about four
        times the cost of the other fields); ``False`` leaves them None, and the other fields
        come from the compiled one-pair overlap when numba is installed (a few times faster
        than the vectorised kernel, within the same overlap tolerances).

    Returns
    -------
    OverlapBatch
        ``overlap_packed(..., with_points=with_points)`` of the packed pairs, or the same
        fields from :func:`refdem.compiled.overlap.overlap_pairs`.

    Raises
    ------
    ValueError
        If the sequences differ in length or are empty, or a polygon is invalid; the message
        names the first invalid one, e.g. "polygons_q[17] is clockwise".
    """
    if len(polygons_p) != len(polygons_q):
        raise ValueError(
            f"polygons_p and polygons_q differ in length ({len(polygons_p)} != {len(polygons_q)})"
        )
    if len(polygons_p) == 0:
        raise ValueError("polygons_p and polygons_q are empty: need at least one pair")
    packed_p = _validated_packing(polygons_p, "polygons_p")
    packed_q = _validated_packing(polygons_q, "polygons_q")
    if not with_points:
        try:
            from refdem.compiled.overlap import overlap_pairs
        except ImportError:  # without numba: the vectorised kernel
            pass
        else:
            return _compiled_overlaps(overlap_pairs, packed_p, packed_q)
    return overlap_packed(packed_p, packed_q, with_points=with_points)


def _compiled_overlaps(overlap_pairs, packed_p: PackedPolygons, packed_q: PackedPolygons) -> OverlapBatch:
    """The fields without points of the pairs (P_b, Q_b) from the compiled one-pair overlap
    :func:`refdem.compiled.overlap.overlap_pairs` (the plain overlap's algorithm, the same
    conventions; results within the overlap tolerances of the vectorised kernel's)."""
    vertex_slots = max(packed_p.x.shape[0], packed_q.x.shape[0])
    x = np.concatenate([_padded(packed_p.x, vertex_slots).T, _padded(packed_q.x, vertex_slots).T])
    y = np.concatenate([_padded(packed_p.y, vertex_slots).T, _padded(packed_q.y, vertex_slots).T])
    pairs = len(packed_p.count)
    rows = overlap_pairs(x, y, np.concatenate([packed_p.count, packed_q.count]).astype(np.int64),
                         np.arange(pairs, dtype=np.int64), np.arange(pairs, 2 * pairs, dtype=np.int64), False)
    gradient = rows[:, 5:7]
    return OverlapBatch(
        area=rows[:, 0],
        centroid=rows[:, 1:3],
        area_gradient=gradient,
        area_rate_moment=rows[:, 7],
        chord_length=_length(gradient[:, 0], gradient[:, 1]),
        normal=rows[:, 3:5],
        chord_midpoint=None,
        point_count=None,
        points=None,
    )


def _padded(coordinates: np.ndarray, vertex_slots: int) -> np.ndarray:
    """Packed coordinates (n_max, M) padded to ``vertex_slots`` rows with copies of vertex 0."""
    missing = vertex_slots - coordinates.shape[0]
    return coordinates if missing == 0 else np.concatenate([coordinates, np.repeat(coordinates[:1], missing, axis=0)])


def _validated_packing(polygons, name: str) -> PackedPolygons:
    """Validate and pack a sequence of polygons; ValueError naming ``name[b]`` if one is invalid."""
    try:
        stacked = np.asarray(polygons, dtype=np.float64)
    except (TypeError, ValueError):  # ragged vertex counts, or not numbers
        stacked = None
    if stacked is None or stacked.ndim != 3 or stacked.shape[2] != 2:
        checked = [validate_convex_polygon(polygon, f"{name}[{index}]") for index, polygon in enumerate(polygons)]
        return PackedPolygons.from_polygons(checked)
    packed = PackedPolygons.from_stacked(stacked)
    if not _plainly_valid(packed):
        validate_convex_polygons(packed.x, packed.y, lambda index: f"{name}[{index}]")
    return packed


def _plainly_valid(packed: PackedPolygons) -> bool:
    """Whether every polygon passes :func:`refdem.compiled.validation.all_plainly_valid` (a
    compiled test that only accepts polygons the vectorised validation accepts too); False
    without numba."""
    try:
        from refdem.compiled.validation import all_plainly_valid
    except ImportError:
        return False
    return bool(all_plainly_valid(packed.x, packed.y))
