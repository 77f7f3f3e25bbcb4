"""Generate the high-precision convex-overlap reference set ``overlaps.json``.

Each case is a pair of convex counter-clockwise polygons P and Q given as float64 vertices.
For every case this script computes, independently of ``refdem.geometry`` and
``refdem.overlap_batch``, the quantities of refdem's overlap conventions (documented field by field in
``README.md`` beside this file; docs/model.md#overlap-geometry):

* the overlap polygon O = P ∩ Q by Sutherland–Hodgman clipping in **exact rational
  arithmetic** (``fractions.Fraction``; every float64 is a dyadic rational, so the inputs
  enter without rounding and every orientation test is decided exactly);
* area A, centroid F, area gradient G = ∇_{x_Q} A (edges of ∂O on both ∂P and ∂Q weigh ½),
  area-rate moment K, outline intersection points and chord midpoint — all rational, so exact;
* chord length L = |G| and normal n = −G/|G| (or the centroid-line fallback) — irrational,
  evaluated with mpmath at ``mp.dps = 60``.

Outputs are written as 40-significant-digit decimal strings and as the correctly rounded
float64. Generation is seeded (Python's ``random.Random``, whose ``random()`` stream is stable
across versions) and all trigonometry is done in mpmath, so rerunning the script reproduces
the file byte for byte::

    python verification/reference/make_overlaps.py            # writes overlaps.json here
    python verification/reference/make_overlaps.py --check    # verifies the stored file

Every case is also checked for the absence of near-degeneracies (guard band
``GUARD_RATIO``): each distance that decides a tolerance rule of the conventions is either
exactly zero or more than 1e-11·s, so the exact classification used here coincides with the
conventions' 1e-12·s tolerance rules. Contact cases are cross-checked against exact central
finite differences of the area under translation and rotation of Q.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Sequence

import mpmath as mp

mp.mp.dps = 60

SEED = 20240611
DECIMAL_DIGITS = 40
OUTPUT_PATH = Path(__file__).with_name("overlaps.json")

TOUCHING_AREA_RATIO = Fraction(1, 10**28)
"""A ≤ TOUCHING_AREA_RATIO·s² counts as no contact (conventions: "touching")."""
GUARD_RATIO = Fraction(1, 10**11)
"""Every deciding distance is 0 or > GUARD_RATIO·s (10× the conventions' 1e-12·s)."""
AREA_GUARD_RATIO = Fraction(1, 10**27)
"""Every contact area is > AREA_GUARD_RATIO·s² (10× the touching threshold)."""
FINITE_DIFFERENCE_STEP_RATIO = Fraction(1, 2**100)
"""Exact central differences use a step of this size relative to s (error O(step))."""

BASE_RADIUS = 0.0055
"""Paper §4: base radius r of the dodecagon particles [m]."""

Point = tuple[Fraction, Fraction]


class AmbiguousCaseError(ValueError):
    """Raised when a pair is too close to a degeneracy to serve as reference data."""


# --------------------------------------------------------------------------------------
# exact polygon primitives


def _as_exact_polygon(vertices: Sequence[Sequence[float]], name: str) -> tuple[Point, ...]:
    """Return the float64 vertices as exact rationals after validating them.

    Parameters
    ----------
    vertices : sequence of (x, y), length n ≥ 3
        Float64 coordinates of a strictly convex counter-clockwise polygon.
    name : str
        "P" or "Q", used in error messages.

    Raises
    ------
    ValueError
        If the polygon has fewer than 3 vertices, non-finite coordinates, is clockwise,
        has repeated consecutive or collinear vertices, or is not convex.
    """
    if len(vertices) < 3:
        raise ValueError(f"polygon {name} has fewer than 3 vertices")
    for vertex in vertices:
        if len(vertex) != 2:
            raise ValueError(f"polygon {name} has a vertex that is not an (x, y) pair")
        if not all(isinstance(c, (int, float)) and math.isfinite(c) for c in vertex):
            raise ValueError(f"polygon {name} contains NaN or infinite coordinates")
    polygon = tuple((Fraction(float(x)), Fraction(float(y))) for x, y in vertices)
    count = len(polygon)
    for index in range(count):
        if polygon[index] == polygon[(index + 1) % count]:
            raise ValueError(f"polygon {name} has a repeated vertex {index}")
    if _twice_signed_area(polygon) <= 0:
        raise ValueError(f"polygon {name} is clockwise")
    for index in range(count):
        turn = _orientation(polygon[index - 1], polygon[index], polygon[(index + 1) % count])
        if turn < 0:
            raise ValueError(f"polygon {name} is not convex (reflex vertex {index})")
        if turn == 0:
            raise ValueError(
                f"polygon {name} has a collinear vertex {index} (the reference set uses "
                "strictly convex polygons only)"
            )
    return polygon


def _orientation(a: Point, b: Point, p: Point) -> Fraction:
    """Twice the signed area of triangle (a, b, p): > 0 when p is left of a → b."""
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def _twice_signed_area(polygon: Sequence[Point]) -> Fraction:
    """Shoelace sum Σ v_k × v_{k+1} (twice the signed area; > 0 for CCW)."""
    count = len(polygon)
    return sum(
        (polygon[k][0] * polygon[(k + 1) % count][1] - polygon[k][1] * polygon[(k + 1) % count][0]
         for k in range(count)),
        Fraction(0),
    )


def _polygon_centroid(polygon: Sequence[Point]) -> Point:
    """Area centroid Σ (v_k × v_{k+1})(v_k + v_{k+1}) / (6A), relative to the first vertex."""
    origin = polygon[0]
    shifted = [(x - origin[0], y - origin[1]) for x, y in polygon]
    count = len(shifted)
    twice_area = Fraction(0)
    moment_x = Fraction(0)
    moment_y = Fraction(0)
    for k in range(count):
        (ax, ay), (bx, by) = shifted[k], shifted[(k + 1) % count]
        cross = ax * by - ay * bx
        twice_area += cross
        moment_x += cross * (ax + bx)
        moment_y += cross * (ay + by)
    return (origin[0] + moment_x / (3 * twice_area), origin[1] + moment_y / (3 * twice_area))


def _edges(polygon: Sequence[Point]):
    """Yield the directed edges (v_k, v_{k+1}) of a closed polygon."""
    count = len(polygon)
    for k in range(count):
        yield polygon[k], polygon[(k + 1) % count]


def _remove_degenerate_vertices(polygon: list[Point]) -> list[Point]:
    """Drop repeated and collinear (180° or spike) vertices; [] if no area remains."""
    changed = True
    while changed and len(polygon) >= 3:
        changed = False
        count = len(polygon)
        for k in range(count):
            before, here, after = polygon[k - 1], polygon[k], polygon[(k + 1) % count]
            if here == after or _orientation(before, here, after) == 0:
                del polygon[k]
                changed = True
                break
    return polygon if len(polygon) >= 3 else []


def clip_convex_exact(subject: Sequence[Point], clipper: Sequence[Point]) -> list[Point]:
    """Exact Sutherland–Hodgman clipping of a convex polygon by a convex CCW polygon.

    Parameters
    ----------
    subject, clipper : sequence of (Fraction, Fraction)
        Convex counter-clockwise polygons.

    Returns
    -------
    list of (Fraction, Fraction)
        Vertices of subject ∩ clipper, CCW, without repeated or collinear vertices;
        empty when the intersection has zero area (touching or disjoint).
    """
    output = list(subject)
    for line_start, line_end in _edges(clipper):
        if not output:
            break
        current_polygon, output = output, []
        for current, following in _edges(current_polygon):
            side_current = _orientation(line_start, line_end, current)
            side_following = _orientation(line_start, line_end, following)
            if side_current >= 0:
                output.append(current)
            if (side_current > 0 > side_following) or (side_current < 0 < side_following):
                fraction = side_current / (side_current - side_following)
                output.append((current[0] + fraction * (following[0] - current[0]),
                               current[1] + fraction * (following[1] - current[1])))
    return _remove_degenerate_vertices(output)


def _lies_on_boundary(point: Point, polygon: Sequence[Point]) -> bool:
    """Whether a point of the polygon lies exactly on its boundary."""
    return any(_orientation(a, b, point) == 0 for a, b in _edges(polygon))


def _is_on_edge_line(start: Point, end: Point, polygon: Sequence[Point]) -> bool:
    """Whether the segment start → end lies on the supporting line of an edge of polygon."""
    return any(_orientation(a, b, start) == 0 and _orientation(a, b, end) == 0
               for a, b in _edges(polygon))


def _rotate_minus_90(vector: Point) -> Point:
    """R₋₉₀(x, y) = (y, −x): the outward normal direction of a CCW edge vector."""
    return (vector[1], -vector[0])


def _cross(a: Point, b: Point) -> Fraction:
    """Scalar 2D cross product a × b = a_x b_y − a_y b_x."""
    return a[0] * b[1] - a[1] * b[0]


def bounding_scale(polygon_p: Sequence[Point], polygon_q: Sequence[Point]) -> Fraction:
    """s = the largest width or height of the bounding boxes of P and Q (exact)."""
    extents = []
    for polygon in (polygon_p, polygon_q):
        xs = [x for x, _ in polygon]
        ys = [y for _, y in polygon]
        extents.extend((max(xs) - min(xs), max(ys) - min(ys)))
    return max(extents)


# --------------------------------------------------------------------------------------
# the reference overlap


@dataclass(frozen=True)
class ReferenceOverlap:
    """Overlap quantities of the conventions, exact where rational.

    Attributes
    ----------
    area : Fraction
        A ≥ 0 [m²]; 0 when touching (A ≤ 1e-28·s²) or disjoint.
    centroid : (Fraction, Fraction)
        Centroid F of O [m]; (0, 0) without contact.
    area_gradient : (Fraction, Fraction)
        G = ∇_{x_Q} A = R₋₉₀ Σ w_e d_e over edges of ∂O on ∂Q (w_e = ½ if also on ∂P)
        [m]; points from Q into P.
    area_rate_moment : Fraction
        K = Σ w_e m_e × R₋₉₀ d_e [m²] (world origin); Ȧ = U·G + Ω K.
    chord_length : mpmath.mpf
        L = |G| [m].
    normal : (mpf, mpf)
        Unit normal from P towards Q: −G/|G|; if G = 0 the unit vector from centroid(P) to
        centroid(Q); (0, 0) if those coincide or without contact.
    points : tuple of (Fraction, Fraction), shape (k, 2)
        Vertices of O on both ∂P and ∂Q, sorted by angle about F (CCW from −π).
    chord_midpoint : (Fraction, Fraction)
        Point of the line of action {p : p × G = K} closest to the mean of ``points``;
        (0, 0) when G = 0 or k = 0.
    scale : Fraction
        s, the largest bounding-box extent of P and Q [m].
    overlap_polygon : tuple of (Fraction, Fraction)
        Vertices of O (CCW), empty without contact.
    coincident_edge_count : int
        Number of edges of ∂O lying on both ∂P and ∂Q (weight ½ in G and K).
    crossing_condition : mpf
        max 1/|sin θ| over the vertices of O that are proper crossings of a P edge and a
        Q edge at angle θ (1 if none): the amplification of rounding in the crossing points.
    """

    area: Fraction
    centroid: Point
    area_gradient: Point
    area_rate_moment: Fraction
    chord_length: mp.mpf
    normal: tuple[mp.mpf, mp.mpf]
    points: tuple[Point, ...]
    chord_midpoint: Point
    scale: Fraction
    overlap_polygon: tuple[Point, ...]
    coincident_edge_count: int
    crossing_condition: mp.mpf


def _unit_vector(vector: Point) -> tuple[mp.mpf, mp.mpf]:
    """vector / |vector| at mp.dps digits, (0, 0) for the zero vector."""
    if vector == (0, 0):
        return (mp.mpf(0), mp.mpf(0))
    x, y = _to_mpf(vector[0]), _to_mpf(vector[1])
    length = mp.sqrt(x * x + y * y)
    return (x / length, y / length)


def _to_mpf(value: Fraction) -> mp.mpf:
    """Correctly rounded mpf (at mp.dps) of an exact rational."""
    return mp.mpf(value.numerator) / value.denominator


def _crossing_condition(overlap_polygon, polygon_p, polygon_q) -> mp.mpf:
    """max 1/|sin θ| over O vertices that cross a P edge and a Q edge at angle θ."""
    worst = mp.mpf(1)
    input_vertices = set(polygon_p) | set(polygon_q)
    for vertex in overlap_polygon:
        if vertex in input_vertices:
            continue
        p_edges = [(a, b) for a, b in _edges(polygon_p) if _orientation(a, b, vertex) == 0]
        q_edges = [(a, b) for a, b in _edges(polygon_q) if _orientation(a, b, vertex) == 0]
        for p_start, p_end in p_edges:
            for q_start, q_end in q_edges:
                p_direction = (p_end[0] - p_start[0], p_end[1] - p_start[1])
                q_direction = (q_end[0] - q_start[0], q_end[1] - q_start[1])
                cross = _cross(p_direction, q_direction)
                if cross == 0:
                    continue
                sine_squared = _to_mpf(cross * cross / (
                    (p_direction[0] ** 2 + p_direction[1] ** 2)
                    * (q_direction[0] ** 2 + q_direction[1] ** 2)))
                worst = max(worst, 1 / mp.sqrt(sine_squared))
    return worst


def _check_guard_band(overlap_polygon, polygon_p, polygon_q, scale, gradient,
                      centroid_p, centroid_q) -> None:
    """Raise AmbiguousCaseError if a deciding quantity of a contact lies in the guard band.

    Deciding quantities (conventions): the vertex-to-edge distances that classify points and
    coincident edges, point-to-point distances (merging), |G| against the zero-gradient
    threshold, and |C_Q − C_P| for the containment normal.
    """
    guard_squared = (GUARD_RATIO * scale) ** 2
    for polygon in (polygon_p, polygon_q):
        for a, b in _edges(polygon):
            length_squared = (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2
            for vertex in overlap_polygon:
                side = _orientation(a, b, vertex)
                if side != 0 and side * side <= guard_squared * length_squared:
                    raise AmbiguousCaseError("an overlap vertex nearly lies on an edge line")
    count = len(overlap_polygon)
    for i in range(count):
        for j in range(i + 1, count):
            (xi, yi), (xj, yj) = overlap_polygon[i], overlap_polygon[j]
            if (xi - xj) ** 2 + (yi - yj) ** 2 <= guard_squared:
                raise AmbiguousCaseError("two overlap vertices nearly coincide")
    gradient_squared = gradient[0] ** 2 + gradient[1] ** 2
    if gradient_squared != 0 and gradient_squared <= guard_squared:
        raise AmbiguousCaseError("|G| within the guard band of the zero-gradient threshold")
    if gradient_squared == 0:
        offset_squared = (centroid_q[0] - centroid_p[0]) ** 2 + (centroid_q[1] - centroid_p[1]) ** 2
        if offset_squared != 0 and offset_squared <= guard_squared:
            raise AmbiguousCaseError("polygon centroids nearly coincide in a containment case")


def _no_contact(scale: Fraction) -> ReferenceOverlap:
    """The all-zero result of a touching or disjoint pair."""
    zero = Fraction(0)
    return ReferenceOverlap(
        area=zero, centroid=(zero, zero), area_gradient=(zero, zero), area_rate_moment=zero,
        chord_length=mp.mpf(0), normal=(mp.mpf(0), mp.mpf(0)), points=(),
        chord_midpoint=(zero, zero), scale=scale, overlap_polygon=(), coincident_edge_count=0,
        crossing_condition=mp.mpf(1),
    )


def exact_overlap_area(polygon_p: Sequence[Point], polygon_q: Sequence[Point]) -> Fraction:
    """Exact area of P ∩ Q for exact rational CCW convex polygons (no validation)."""
    overlap_polygon = clip_convex_exact(polygon_p, polygon_q)
    return _twice_signed_area(overlap_polygon) / 2 if overlap_polygon else Fraction(0)


def gradient_and_moment(overlap_polygon: Sequence[Point], exact_p: Sequence[Point],
                        exact_q: Sequence[Point]) -> tuple[Point, Fraction, int]:
    """Exact G = ∇_{x_Q} A and K of an overlap polygon O = P ∩ Q (all rational, CCW).

    Returns ``(G, K, coincident_edge_count)``: the sums over the edges of ∂O lying on ∂Q of
    w_e R₋₉₀ d_e and w_e m_e × R₋₉₀ d_e, w_e = ½ for an edge on both ∂P and ∂Q, else 1.
    """
    gradient_x = gradient_y = moment = Fraction(0)
    coincident_edge_count = 0
    for start, end in _edges(overlap_polygon):
        on_p = _is_on_edge_line(start, end, exact_p)
        on_q = _is_on_edge_line(start, end, exact_q)
        if not (on_p or on_q):
            raise RuntimeError("an overlap edge lies on neither polygon: clipping is broken")
        if not on_q:
            continue
        weight = Fraction(1, 2) if on_p else Fraction(1)
        coincident_edge_count += on_p
        outward = _rotate_minus_90((end[0] - start[0], end[1] - start[1]))
        midpoint = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
        gradient_x += weight * outward[0]
        gradient_y += weight * outward[1]
        moment += weight * _cross(midpoint, outward)
    return (gradient_x, gradient_y), moment, coincident_edge_count


def reference_overlap(polygon_p: Sequence[Sequence[float]],
                      polygon_q: Sequence[Sequence[float]]) -> ReferenceOverlap:
    """Compute the reference overlap of two float64 convex CCW polygons.

    Parameters
    ----------
    polygon_p, polygon_q : sequence of (float, float), shapes (n_P, 2) and (n_Q, 2)
        Strictly convex counter-clockwise polygons in world coordinates [m].

    Returns
    -------
    ReferenceOverlap
        Exact (rational) area, centroid, G, K, points, chord midpoint; L and n at 60 digits.

    Raises
    ------
    ValueError
        For invalid polygons; AmbiguousCaseError (a ValueError) for pairs inside the guard
        band of a degeneracy (see module docstring).
    """
    exact_p = _as_exact_polygon(polygon_p, "P")
    exact_q = _as_exact_polygon(polygon_q, "Q")
    scale = bounding_scale(exact_p, exact_q)
    overlap_polygon = clip_convex_exact(exact_p, exact_q)
    area = _twice_signed_area(overlap_polygon) / 2 if overlap_polygon else Fraction(0)
    if 0 < area <= AREA_GUARD_RATIO * scale * scale:
        raise AmbiguousCaseError("overlap area within the guard band of the touching threshold")
    if area <= TOUCHING_AREA_RATIO * scale * scale:
        return _no_contact(scale)
    centroid = _polygon_centroid(overlap_polygon)

    gradient, moment, coincident_edge_count = gradient_and_moment(overlap_polygon, exact_p, exact_q)
    gradient_x, gradient_y = gradient

    centroid_p = _polygon_centroid(exact_p)
    centroid_q = _polygon_centroid(exact_q)
    _check_guard_band(overlap_polygon, exact_p, exact_q, scale, gradient, centroid_p, centroid_q)

    points = [vertex for vertex in overlap_polygon
              if _lies_on_boundary(vertex, exact_p) and _lies_on_boundary(vertex, exact_q)]
    centroid_mp = (_to_mpf(centroid[0]), _to_mpf(centroid[1]))
    points.sort(key=lambda p: mp.atan2(_to_mpf(p[1]) - centroid_mp[1],
                                       _to_mpf(p[0]) - centroid_mp[0]))

    gradient_squared = gradient_x**2 + gradient_y**2
    if gradient_squared == 0:
        normal = _unit_vector((centroid_q[0] - centroid_p[0], centroid_q[1] - centroid_p[1]))
        chord_midpoint = (Fraction(0), Fraction(0))
    else:
        normal = _unit_vector((-gradient_x, -gradient_y))
        if points:
            mean = (sum(p[0] for p in points) / len(points),
                    sum(p[1] for p in points) / len(points))
            shift = (moment - _cross(mean, gradient)) / gradient_squared
            chord_midpoint = (mean[0] + shift * gradient_y, mean[1] - shift * gradient_x)
        else:
            chord_midpoint = (Fraction(0), Fraction(0))

    return ReferenceOverlap(
        area=area,
        centroid=centroid,
        area_gradient=gradient,
        area_rate_moment=moment,
        chord_length=mp.sqrt(_to_mpf(gradient_squared)),
        normal=normal,
        points=tuple(points),
        chord_midpoint=chord_midpoint,
        scale=scale,
        overlap_polygon=tuple(overlap_polygon),
        coincident_edge_count=coincident_edge_count,
        crossing_condition=_crossing_condition(overlap_polygon, exact_p, exact_q),
    )


@dataclass(frozen=True)
class FiniteDifferenceDerivatives:
    """Exact central differences of the overlap area (see ``finite_difference_derivatives``).

    Attributes
    ----------
    area_gradient : (Fraction, Fraction)
        ((A(Q + h e_x) − A(Q − h e_x))/2h, (A(Q + h e_y) − A(Q − h e_y))/2h) [m].
    area_rate_moment : mpf
        (A(R(θ)Q) − A(R(−θ)Q))/2θ, Q rotated about the world origin [m²].
    translation_step : Fraction
        h [m].
    rotation_angle : mpf
        θ [rad].
    """

    area_gradient: Point
    area_rate_moment: mp.mpf
    translation_step: Fraction
    rotation_angle: mp.mpf


def finite_difference_derivatives(polygon_p: Sequence[Sequence[float]],
                                  polygon_q: Sequence[Sequence[float]]) -> FiniteDifferenceDerivatives:
    """Central differences of A under translation and rotation of Q, in exact arithmetic.

    Translating Q by ±h changes the area piecewise quadratically in h, so the central
    difference equals the mean of the one-sided derivatives (which is what the ½ rule for
    coincident edges encodes) up to a term O(h/s) relative. The rotation uses the rational
    rotation cos θ = (1 − t²)/(1 + t²), sin θ = 2t/(1 + t²), about the world origin, so that
    dA/dθ = K (docs/model.md#overlap-geometry, conventions: Ȧ = U·G + Ω K). With h = 2⁻¹⁰⁰ s and t chosen so that
    |x|·θ ≈ 2⁻¹⁰⁰ s, both differences match G and K to about 1e-30 relative.
    """
    exact_p = _as_exact_polygon(polygon_p, "P")
    exact_q = _as_exact_polygon(polygon_q, "Q")
    scale = bounding_scale(exact_p, exact_q)
    step = FINITE_DIFFERENCE_STEP_RATIO * scale

    def translated_area(dx: Fraction, dy: Fraction) -> Fraction:
        return exact_overlap_area(exact_p, [(x + dx, y + dy) for x, y in exact_q])

    gradient = ((translated_area(step, 0) - translated_area(-step, 0)) / (2 * step),
                (translated_area(0, step) - translated_area(0, -step)) / (2 * step))

    reach = max(max(abs(x), abs(y)) for x, y in exact_p + exact_q)
    half_tangent = FINITE_DIFFERENCE_STEP_RATIO * scale / (2 * (scale + reach))

    def rotated_area(tangent: Fraction) -> Fraction:
        denominator = 1 + tangent * tangent
        cosine = (1 - tangent * tangent) / denominator
        sine = 2 * tangent / denominator
        return exact_overlap_area(exact_p, [(cosine * x - sine * y, sine * x + cosine * y)
                                            for x, y in exact_q])

    angle = 2 * mp.atan(_to_mpf(half_tangent))
    moment = _to_mpf(rotated_area(half_tangent) - rotated_area(-half_tangent)) / (2 * angle)
    return FiniteDifferenceDerivatives(area_gradient=gradient, area_rate_moment=moment,
                                       translation_step=step, rotation_angle=angle)


# --------------------------------------------------------------------------------------
# output formatting


def decimal_string(value) -> str:
    """A Fraction or mpf as a decimal string with DECIMAL_DIGITS significant digits."""
    if isinstance(value, Fraction):
        value = _to_mpf(value)
    return mp.nstr(value, DECIMAL_DIGITS)


def to_float(value) -> float:
    """Correctly rounded float64 of a Fraction (exact) or an mpf (60 digits)."""
    return float(value)


def _pair(values, convert):
    """A 2-vector converted component by component."""
    return [convert(values[0]), convert(values[1])]


def result_fields(result: ReferenceOverlap) -> tuple[dict, dict]:
    """The decimal and float64 dictionaries of a reference result (same keys)."""
    decimal = {}
    binary = {}
    for convert, target in ((decimal_string, decimal), (to_float, binary)):
        target["area"] = convert(result.area)
        target["centroid"] = _pair(result.centroid, convert)
        target["area_gradient"] = _pair(result.area_gradient, convert)
        target["area_rate_moment"] = convert(result.area_rate_moment)
        target["chord_length"] = convert(result.chord_length)
        target["normal"] = _pair(result.normal, convert)
        target["points"] = [_pair(point, convert) for point in result.points]
        target["chord_midpoint"] = _pair(result.chord_midpoint, convert)
    return decimal, binary


def case_record(case_id: str, category: str, description: str,
                polygon_p: Sequence[Sequence[float]], polygon_q: Sequence[Sequence[float]],
                swapped_from: str | None = None) -> dict:
    """One JSON case: inputs (decimal repr and hex), metadata and reference outputs."""
    result = reference_overlap(polygon_p, polygon_q)
    decimal, binary = result_fields(result)
    return {
        "id": case_id,
        "category": category,
        "description": description,
        "swapped_from": swapped_from,
        "P": [[float(x), float(y)] for x, y in polygon_p],
        "Q": [[float(x), float(y)] for x, y in polygon_q],
        "P_hex": [[float(x).hex(), float(y).hex()] for x, y in polygon_p],
        "Q_hex": [[float(x).hex(), float(y).hex()] for x, y in polygon_q],
        "scale": to_float(result.scale),
        "max_abs_coordinate": max(abs(float(c)) for vertex in (*polygon_p, *polygon_q)
                                  for c in vertex),
        "contact": result.area > 0,
        "point_count": len(result.points),
        "coincident_edge_count": result.coincident_edge_count,
        "gradient_is_zero": result.area > 0 and result.area_gradient == (0, 0),
        "crossing_condition": to_float(result.crossing_condition),
        "decimal": decimal,
        "float64": binary,
    }


def polygon_from_hex(hex_vertices: Sequence[Sequence[str]]) -> list[tuple[float, float]]:
    """Float64 vertices from the stored hex strings (exact round trip)."""
    return [(float.fromhex(x), float.fromhex(y)) for x, y in hex_vertices]


# --------------------------------------------------------------------------------------
# case generation (all trigonometry in mpmath so the floats are platform independent)


def _rounded(x) -> float:
    """The float64 nearest to a number given as mpf, float, int or decimal string."""
    return float(mp.mpf(x))


def ellipse_polygon(center, half_axis_a, half_axis_b, rotation, angles) -> list[tuple[float, float]]:
    """Vertices center + R(rotation)(a cos θ, b sin θ) rounded to float64, CCW for θ ascending."""
    cos_r, sin_r = mp.cos(rotation), mp.sin(rotation)
    vertices = []
    for angle in angles:
        x = half_axis_a * mp.cos(angle)
        y = half_axis_b * mp.sin(angle)
        vertices.append((_rounded(center[0] + cos_r * x - sin_r * y),
                         _rounded(center[1] + sin_r * x + cos_r * y)))
    return vertices


def dodecagon(center, half_axis_a, half_axis_b, rotation) -> list[tuple[float, float]]:
    """Paper §4 / docs/model.md#particle-shapes: vertices (a cos 2πk/12, b sin 2πk/12), rotated, translated."""
    return ellipse_polygon(center, half_axis_a, half_axis_b, rotation,
                           [2 * mp.pi * k / 12 for k in range(12)])


def cluster_monomers(center, half_axis_a, half_axis_b, rotation, constriction):
    """The composite particle c-X% (docs/model.md, shapes): the dodecagon's four convex quadrant monomers.

    Quadrant k has the vertices (centre, axis vertex θ = 90k°, θ = 90k° + 30°, 90k° + 60°,
    axis vertex θ = 90(k + 1)°), CCW; the four axis vertices are pulled towards the centre by
    the fraction ``constriction``. Rotated by ``rotation`` about ``center``, rounded to float64.
    Returns a list of 4 polygons.
    """
    cos_r, sin_r = mp.cos(rotation), mp.sin(rotation)
    pull = 1 - mp.mpf(constriction)

    def vertex(step, factor):
        angle = 2 * mp.pi * step / 12
        x, y = factor * half_axis_a * mp.cos(angle), factor * half_axis_b * mp.sin(angle)
        return (_rounded(center[0] + cos_r * x - sin_r * y),
                _rounded(center[1] + sin_r * x + cos_r * y))

    centre = (_rounded(center[0]), _rounded(center[1]))
    return [[centre, vertex(3 * k, pull), vertex(3 * k + 1, 1), vertex(3 * k + 2, 1),
             vertex(3 * k + 3, pull)] for k in range(4)]


def paper_half_axes(rng: random.Random, elongation: float) -> tuple[mp.mpf, mp.mpf]:
    """Paper eqs. 6–7: a = r(1 + 0.5(u − 0.5))√ε, b = r(1 + 0.5(u' − 0.5))/√ε."""
    root = mp.sqrt(mp.mpf(elongation))
    a = BASE_RADIUS * (1 + mp.mpf(0.5) * (rng.random() - mp.mpf(0.5))) * root
    b = BASE_RADIUS * (1 + mp.mpf(0.5) * (rng.random() - mp.mpf(0.5))) / root
    return a, b


def random_convex_polygon(rng: random.Random, vertex_count: int, radius, center):
    """A strictly convex polygon with vertices on a random ellipse of mean radius ``radius``."""
    weights = [mp.mpf(0.3) + rng.random() for _ in range(vertex_count)]
    total = sum(weights)
    start = 2 * mp.pi * rng.random()
    angles = []
    running = mp.mpf(0)
    for weight in weights:
        angles.append(start + 2 * mp.pi * running / total)
        running += weight
    aspect = 1 + 2 * mp.mpf(rng.random())
    return ellipse_polygon(center, radius * mp.sqrt(aspect), radius / mp.sqrt(aspect),
                           2 * mp.pi * rng.random(), angles)


def translate(polygon, dx, dy):
    """Polygon translated by (dx, dy), each coordinate rounded to float64."""
    return [(_rounded(mp.mpf(x) + dx), _rounded(mp.mpf(y) + dy)) for x, y in polygon]


def axis_aligned_rectangle(x0, y0, x1, y1):
    """CCW rectangle [x0, x1] × [y0, y1] (exact float64 corners)."""
    return [(float(x0), float(y0)), (float(x1), float(y0)), (float(x1), float(y1)),
            (float(x0), float(y1))]


def _overlap_fraction(polygon_p, polygon_q) -> Fraction:
    """Exact overlap area divided by the smaller polygon area (float64 inputs)."""
    exact_p = tuple((Fraction(x), Fraction(y)) for x, y in polygon_p)
    exact_q = tuple((Fraction(x), Fraction(y)) for x, y in polygon_q)
    smaller = min(_twice_signed_area(exact_p), _twice_signed_area(exact_q)) / 2
    return exact_overlap_area(exact_p, exact_q) / smaller


def place_at_overlap_fraction(polygon_p, shape_q, direction, target, far_distance):
    """Translate ``shape_q`` (centred at the origin) along ``direction`` from P's centroid
    so that the overlap is ``target`` of the smaller area, by bisection on the distance."""
    exact_p = tuple((Fraction(x), Fraction(y)) for x, y in polygon_p)
    center = _polygon_centroid(exact_p)
    near, far = mp.mpf(0), mp.mpf(far_distance)
    candidate = None
    for _ in range(200):
        middle = (near + far) / 2
        candidate = translate(shape_q, _to_mpf(center[0]) + middle * direction[0],
                              _to_mpf(center[1]) + middle * direction[1])
        fraction = _to_mpf(_overlap_fraction(polygon_p, candidate))
        if fraction > 0 and abs(mp.log(fraction / target)) < 0.05:
            return candidate
        if fraction > target:
            near = middle
        else:
            far = middle
    raise RuntimeError("bisection for the overlap fraction did not converge")


def _generated_case(cases, case_id, category, description, polygon_p, polygon_q):
    """Append a case; return False (and append nothing) if it is ambiguous."""
    try:
        cases.append(case_record(case_id, category, description, polygon_p, polygon_q))
    except AmbiguousCaseError:
        return False
    return True


def random_cases(rng: random.Random) -> list[dict]:
    """Random convex pairs, 3–16 vertices, scales 1e-6…10 m, some offset by ~1e4 m."""
    cases: list[dict] = []
    scales = [1e-6, 1e-3, BASE_RADIUS, 1.0, 10.0]
    while len(cases) < 100:
        index = len(cases)
        scale = mp.mpf(scales[index % len(scales)])
        count_p = 3 + int(rng.random() * 14)
        count_q = 3 + int(rng.random() * 14)
        size_ratio = mp.mpf(0.1) + mp.mpf(1.4) * rng.random()
        far = index % 4 == 3
        center_p = ((1 + rng.random()) * 1e4 * (1 if rng.random() < 0.5 else -1),
                    (1 + rng.random()) * 1e4 * (1 if rng.random() < 0.5 else -1)) if far \
            else (scale * (rng.random() - 0.5), scale * (rng.random() - 0.5))
        polygon_p = random_convex_polygon(rng, count_p, scale, center_p)
        heading = 2 * mp.pi * rng.random()
        distance = (mp.mpf(0.05) + mp.mpf(0.85) * rng.random()) * scale * (1 + size_ratio)
        center_q = (center_p[0] + distance * mp.cos(heading),
                    center_p[1] + distance * mp.sin(heading))
        polygon_q = random_convex_polygon(rng, count_q, scale * size_ratio, center_q)
        offset = "offset ~1e4 m" if far else "near the origin"
        _generated_case(
            cases, f"random-{index:03d}", "random",
            f"random convex pair, {count_p} and {count_q} vertices, scale {mp.nstr(scale, 3)} m, "
            f"{offset}", polygon_p, polygon_q)
    return cases


def dodecagon_cases(rng: random.Random) -> list[dict]:
    """Dodecagon pairs per paper eqs. 6–7 at overlap fractions 0.1–3 % (and a few deeper)."""
    cases: list[dict] = []
    elongations = [1.0, 1.4, 1.8]
    while len(cases) < 60:
        index = len(cases)
        elongation = elongations[index % 3]
        a_p, b_p = paper_half_axes(rng, elongation)
        a_q, b_q = paper_half_axes(rng, elongation)
        center_p = (mp.mpf(0.2) * (rng.random() - 0.5), mp.mpf(0.2) * (rng.random() - 0.5))
        polygon_p = dodecagon(center_p, a_p, b_p, 2 * mp.pi * rng.random())
        shape_q = dodecagon((0, 0), a_q, b_q, 2 * mp.pi * rng.random())
        heading = 2 * mp.pi * rng.random()
        deep = index % 10 == 9
        target = (mp.mpf(0.03) + mp.mpf(0.27) * rng.random()) if deep \
            else (mp.mpf(0.001) + mp.mpf(0.029) * rng.random())
        polygon_q = place_at_overlap_fraction(
            polygon_p, shape_q, (mp.cos(heading), mp.sin(heading)), target,
            2 * (max(a_p, b_p) + max(a_q, b_q)))
        _generated_case(
            cases, f"dodecagon-{index:03d}", "dodecagon",
            f"paper dodecagons, elongation {elongation}, overlap {mp.nstr(100 * target, 3)} % "
            "of the smaller area", polygon_p, polygon_q)
    return cases


def _point_reflection(polygon, pivot):
    """Polygon reflected through ``pivot`` (2·pivot − v, rounded; stays CCW)."""
    return [(_rounded(2 * mp.mpf(pivot[0]) - x), _rounded(2 * mp.mpf(pivot[1]) - y))
            for x, y in polygon]


def _triangle_on_edge(start, end, height):
    """CCW triangle (end, start, apex) on the right of start → end, apex at ``height``·|e|."""
    dx, dy = mp.mpf(end[0]) - start[0], mp.mpf(end[1]) - start[1]
    apex = (_rounded((mp.mpf(start[0]) + end[0]) / 2 + height * dy),
            _rounded((mp.mpf(start[1]) + end[1]) / 2 - height * dx))
    return [end, start, apex]


def _rotated_about(polygon, pivot, angle):
    """Polygon rotated by ``angle`` about ``pivot`` (rounded to float64)."""
    c, s = mp.cos(angle), mp.sin(angle)
    return [(_rounded(pivot[0] + c * (x - pivot[0]) - s * (y - pivot[1])),
             _rounded(pivot[1] + s * (x - pivot[0]) + c * (y - pivot[1]))) for x, y in polygon]


def catalogue_pairs() -> list[tuple[str, str, str, list, list]]:
    """The degenerate catalogue of docs/model.md#degenerate-cases: (id, category, description, P, Q)."""
    pairs = []

    def add(case_id, category, description, polygon_p, polygon_q):
        pairs.append((case_id, category, description, polygon_p, polygon_q))

    unit = axis_aligned_rectangle(0, 0, 1, 1)
    dodecagon_p = dodecagon((mp.mpf("0.013"), mp.mpf("-0.021")), mp.mpf("0.0061"),
                            mp.mpf("0.0047"), mp.mpf("0.37"))

    add("shared-vertex-squares", "touching", "unit squares sharing one corner",
        unit, axis_aligned_rectangle(1, 1, 2, 2))
    add("shared-vertex-dodecagons", "touching",
        "dodecagon and its point reflection through its vertex 2 (touching at that vertex)",
        dodecagon_p, _point_reflection(dodecagon_p, dodecagon_p[2]))
    add("shared-edge-squares", "touching", "unit squares sharing a full edge",
        unit, axis_aligned_rectangle(1, 0, 2, 1))
    add("shared-edge-partial", "touching", "unit squares sharing half an edge",
        unit, axis_aligned_rectangle(1, 0.5, 2, 1.5))
    add("shared-edge-rotated", "touching",
        "rotated dodecagon and a triangle built on its edge 4 from outside",
        dodecagon_p, _triangle_on_edge(dodecagon_p[4], dodecagon_p[5], mp.mpf(0.8)))
    add("vertex-on-edge-touching", "touching",
        "diamond whose bottom vertex lies on the top edge of a unit square",
        unit, [(0.5, 1.0), (1.0, 1.5), (0.5, 2.0), (0.0, 1.5)])
    add("shared-edge-offset", "touching", "squares sharing an edge, offset by 1e4 m",
        axis_aligned_rectangle(1e4, 1e4, 1e4 + 0.25, 1e4 + 0.25),
        axis_aligned_rectangle(1e4 + 0.25, 1e4, 1e4 + 0.5, 1e4 + 0.25))
    add("separated-dodecagons", "separated", "dodecagons far apart (no contact)",
        dodecagon_p, translate(dodecagon_p, mp.mpf("0.05"), mp.mpf("0.01")))

    add("collinear-rectangles", "collinear",
        "rectangles overlapping along both their top and bottom edges (collinear, same side)",
        axis_aligned_rectangle(0, 0, 2, 1), axis_aligned_rectangle(1, 0, 3, 1))
    add("collinear-bottom", "collinear", "rectangles sharing a collinear bottom edge segment",
        axis_aligned_rectangle(0, 0, 2, 1), axis_aligned_rectangle(1, 0, 3, 0.5))
    add("collinear-triangles", "collinear", "triangles with collinear overlapping bases",
        [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0)], [(1.0, 0.0), (3.0, 0.0), (2.0, 1.0)])
    eighth = 0.125
    add("collinear-slanted", "collinear",
        "triangles with overlapping bases on the slanted line 4x = 3y (exact dyadic points)",
        [(0.0, 0.0), (6 * eighth, 8 * eighth), (-4 * eighth, 3 * eighth)],
        [(3 * eighth, 4 * eighth), (9 * eighth, 12 * eighth), (-1 * eighth, 7 * eighth)])
    add("collinear-offset", "collinear", "collinear overlapping rectangles offset by 1e4 m",
        axis_aligned_rectangle(1e4, -1e4, 1e4 + 0.5, -1e4 + 0.25),
        axis_aligned_rectangle(1e4 + 0.25, -1e4, 1e4 + 0.75, -1e4 + 0.125))
    add("internal-shared-edge", "collinear",
        "small square inside a big one, sharing part of its bottom edge",
        axis_aligned_rectangle(0, 0, 4, 4), axis_aligned_rectangle(1, 0, 2, 1))

    add("vertex-on-edge-inside", "vertex-on-edge",
        "triangle inside a square with one vertex on the square's bottom edge",
        axis_aligned_rectangle(0, 0, 2, 2), [(1.0, 0.0), (1.5, 1.0), (0.5, 1.0)])
    add("vertex-on-edge-crossing", "vertex-on-edge",
        "triangle with a vertex on the square's bottom edge, crossing it; a square corner "
        "lies on a triangle edge",
        axis_aligned_rectangle(0, 0, 2, 2), [(1.0, 0.0), (3.0, 1.0), (1.0, 3.0)])
    add("vertex-on-edge-diamond", "vertex-on-edge",
        "diamond crossing a square's top edge, its left and right vertices on the side edges",
        axis_aligned_rectangle(0, 0, 2, 2), [(1.0, 1.0), (2.0, 1.5), (1.0, 2.5), (0.0, 1.5)])

    add("identical-squares", "identical", "two identical unit squares", unit, list(unit))
    add("identical-dodecagons", "identical", "two identical rotated dodecagons",
        dodecagon_p, list(dodecagon_p))
    triangle_far = translate([(0.0, 0.0), (0.003, 0.0005), (0.001, 0.004)], 1e4, 1e4)
    add("identical-offset-triangles", "identical", "identical triangles offset by 1e4 m",
        triangle_far, list(triangle_far))

    add("containment-squares", "containment", "small square strictly inside a big one",
        axis_aligned_rectangle(0, 0, 4, 4), axis_aligned_rectangle(1, 1, 2, 2))
    add("containment-dodecagons", "containment",
        "small rotated dodecagon strictly inside a large one, off centre",
        dodecagon((0, 0), mp.mpf("0.011"), mp.mpf("0.009"), mp.mpf("0.2")),
        dodecagon((mp.mpf("0.002"), mp.mpf("-0.001")), mp.mpf("0.004"), mp.mpf("0.003"),
                  mp.mpf("1.1")))
    add("containment-concentric", "containment",
        "concentric squares (centroids coincide: normal is the zero vector)",
        axis_aligned_rectangle(-1, -1, 1, 1), axis_aligned_rectangle(-0.5, -0.5, 0.5, 0.5))

    triangle_angles = [mp.pi / 2 + 2 * mp.pi * k / 3 for k in range(3)]
    inverted_angles = [mp.pi / 6 + 2 * mp.pi * k / 3 for k in range(3)]
    for case_id, shift, radius in (("hexagram", ("0.05", "0.02"), "1"),
                                   ("hexagram-small-shift", ("0.0003", "-0.0007"), "1"),
                                   ("hexagram-small", ("0.04", "0.01"), "0.0001")):
        size = mp.mpf(radius)
        first = ellipse_polygon((0, 0), size, size, 0, triangle_angles)
        second = ellipse_polygon((size * mp.mpf(shift[0]), size * mp.mpf(shift[1])),
                                 size, size, 0, inverted_angles)
        add(case_id, "multi-crossing",
            f"two triangles of circumradius {radius} m forming a hexagram, shifted by "
            f"({shift[0]}, {shift[1]}) × radius (six intersection points)", first, second)
    square_angles = [mp.pi / 4 + mp.pi * k / 2 for k in range(4)]
    diamond_angles = [mp.pi * k / 2 for k in range(4)]
    add("octagram", "multi-crossing",
        "square and 45°-rotated square, slightly shifted (eight intersection points)",
        ellipse_polygon((0, 0), 1, 1, 0, square_angles),
        ellipse_polygon((mp.mpf("0.01"), mp.mpf("0.004")), 1, 1, 0, diamond_angles))

    height = mp.mpf("1e-10")
    add("tiny-diamond", "tiny",
        "diamond vertex poking 1e-10 into a unit square's top edge (area ≈ 1e-20 of the square)",
        unit, [(0.5, _rounded(1 - height)), (1.0, _rounded(mp.mpf("1.5") - height)),
               (0.5, _rounded(2 - height)), (0.0, _rounded(mp.mpf("1.5") - height))])
    shape_q = dodecagon((0, 0), mp.mpf("0.0052"), mp.mpf("0.0058"), mp.mpf("0.9"))
    add("tiny-dodecagons", "tiny", "rotated dodecagons overlapping by about 1e-20 of the area",
        dodecagon_p, place_at_overlap_fraction(dodecagon_p, shape_q,
                                               (mp.cos(2.1), mp.sin(2.1)),
                                               mp.mpf("1e-20"), mp.mpf("0.03")))

    far_p = dodecagon((mp.mpf(1e4), mp.mpf(1e4)), mp.mpf("0.0061"), mp.mpf("0.0047"),
                      mp.mpf("0.37"))
    far_shape = dodecagon((0, 0), mp.mpf("0.0055"), mp.mpf("0.0050"), mp.mpf("1.3"))
    add("offset-dodecagons", "offset", "dodecagons overlapping 2 % at (1e4, 1e4) m",
        far_p, place_at_overlap_fraction(far_p, far_shape, (mp.cos(0.4), mp.sin(0.4)),
                                         mp.mpf("0.02"), mp.mpf("0.03")))
    far_small = dodecagon((mp.mpf(1e4), mp.mpf(-1e4)), mp.mpf("1.1e-6"), mp.mpf("0.9e-6"),
                          mp.mpf("0.1"))
    small_shape = dodecagon((0, 0), mp.mpf("1.0e-6"), mp.mpf("1.0e-6"), mp.mpf("0.5"))
    add("offset-micro-dodecagons", "offset",
        "1e-6 m dodecagons overlapping 5 % at (1e4, −1e4) m",
        far_small, place_at_overlap_fraction(far_small, small_shape, (mp.cos(4), mp.sin(4)),
                                             mp.mpf("0.05"), mp.mpf("5e-6")))

    micro = dodecagon((0, 0), mp.mpf("1.2e-6"), mp.mpf("0.8e-6"), mp.mpf("0.7"))
    add("size-micro", "size", "1e-6 m dodecagons overlapping 1 %",
        micro, place_at_overlap_fraction(micro, dodecagon((0, 0), mp.mpf("1e-6"),
                                                          mp.mpf("1.1e-6"), mp.mpf("0.2")),
                                         (mp.cos(1), mp.sin(1)), mp.mpf("0.01"),
                                         mp.mpf("5e-6")))
    metre = dodecagon((0, 0), mp.mpf("1.1"), mp.mpf("0.9"), mp.mpf("0.3"))
    add("size-metre", "size", "1 m dodecagons overlapping 1 %",
        metre, place_at_overlap_fraction(metre, dodecagon((0, 0), mp.mpf("1"), mp.mpf("1"),
                                                          mp.mpf("0.1")),
                                         (mp.cos(5), mp.sin(5)), mp.mpf("0.01"), mp.mpf("5")))
    add("size-mixed", "size",
        "1e-6 m dodecagon crossing the edge of a 1 m square (six orders of magnitude)",
        axis_aligned_rectangle(0, 0, 1, 1),
        dodecagon((mp.mpf("0.5"), mp.mpf("1.0000003")), mp.mpf("1e-6"), mp.mpf("1e-6"),
                  mp.mpf("0.3")))

    box = [(-1, 0), (1, 0), (1, 1), (-1, 1)]
    for angle_text in ("1e-2", "1e-4", "1e-6"):
        angle = mp.mpf(angle_text)
        grazing_q = _rotated_about([(0.5 + x, 1.0 + y) for x, y in box], (0.5, 1.0), angle)
        add(f"grazing-{angle_text}", "grazing",
            f"wide square whose bottom edge crosses a unit square's top edge at {angle_text} rad",
            unit, grazing_q)
    tilt = mp.mpf("0.3")
    grazing_q = _rotated_about([(0.5 + x, 1.0 + y) for x, y in box], (0.5, 1.0), mp.mpf("1e-3"))
    add("grazing-tilted-1e-3", "grazing",
        "the 1e-3 rad grazing pair rotated by 0.3 rad as a whole (generic float coordinates)",
        _rotated_about(unit, (0, 0), tilt), _rotated_about(grazing_q, (0, 0), tilt))
    return pairs


def hard_cases(rng: random.Random) -> list[dict]:
    """Deep penetrations after a fast impact and the monomer pairs of interlocked clusters.

    ``deep``: paper dodecagons placed at 40–90 % overlap of the smaller area (the overlap an
    impact far too fast for its time step leaves behind), and a square driven 95 % into a
    larger one. ``interlocking``: two c-30% clusters pressed into each other so that a
    quadrant of one sits in the notch of the other; every overlapping monomer pair is a case.
    """
    cases: list[dict] = []
    for index, target in enumerate(("0.4", "0.6", "0.75", "0.9")):
        a_p, b_p = paper_half_axes(rng, (1.0, 1.4, 1.8, 1.4)[index])
        rotation = 2 * mp.pi * rng.random()
        polygon_p = dodecagon((0, 0), a_p, b_p, rotation)
        # a slightly smaller, slightly turned copy: overlaps up to ~100 % are reachable
        shape_q = dodecagon((0, 0), mp.mpf("0.85") * a_p, mp.mpf("0.85") * b_p,
                            rotation + mp.mpf("0.3") * rng.random())
        heading = 2 * mp.pi * rng.random()
        polygon_q = place_at_overlap_fraction(
            polygon_p, shape_q, (mp.cos(heading), mp.sin(heading)), mp.mpf(target),
            4 * max(a_p, b_p))
        _generated_case(cases, f"deep-dodecagons-{index}", "deep",
                        f"paper dodecagons at {mp.nstr(100 * mp.mpf(target), 3)} % overlap of the "
                        "smaller area", polygon_p, polygon_q)
    big = _rotated_about(axis_aligned_rectangle(0, 0, 0.02, 0.02), (0.01, 0.01), mp.mpf("0.2"))
    small = _rotated_about(axis_aligned_rectangle(0.0187, 0.004, 0.0287, 0.014), (0.0237, 0.009),
                           mp.mpf("0.2"))
    _generated_case(cases, "deep-squares", "deep",
                    "1 cm square driven 95 % of its width into a 2 cm square (rotated 0.2 rad)",
                    big, small)
    radius = mp.mpf("0.0062")
    first = cluster_monomers((0, 0), radius, radius, 0, "0.3")
    for depth in ("1.5", "1.4"):
        # the second cluster, turned by 45°, points the bulge of its quadrant 1 (at 180°) into
        # the first one's notch at 0°, where it presses on quadrants 0 and 3
        second = cluster_monomers((mp.mpf(depth) * radius, mp.mpf("0.0003")), radius, radius,
                                  mp.pi / 4 + mp.mpf("0.02"), "0.3")
        for index_p, polygon_p in enumerate(first):
            for index_q, polygon_q in enumerate(second):
                if exact_overlap_area(_as_exact_polygon(polygon_p, "P"),
                                      _as_exact_polygon(polygon_q, "Q")) == 0:
                    continue
                _generated_case(cases, f"interlocking-{depth}-{index_p}-{index_q}", "interlocking",
                                f"c-30% clusters {depth} r apart, a bulge in the other's notch: "
                                f"quadrant {index_p} of the first, quadrant {index_q} of the second",
                                polygon_p, polygon_q)
    return cases


def catalogue_cases() -> list[dict]:
    """Degenerate catalogue cases, each also with P and Q swapped."""
    cases = []
    for case_id, category, description, polygon_p, polygon_q in catalogue_pairs():
        full_id = f"catalogue-{case_id}"
        cases.append(case_record(full_id, category, description, polygon_p, polygon_q))
        cases.append(case_record(f"{full_id}-swapped", category,
                                 f"{description} (P and Q swapped)", polygon_q, polygon_p,
                                 swapped_from=full_id))
    return cases


def build_reference_set() -> dict:
    """The whole reference set as a JSON-ready dictionary (deterministic)."""
    rng = random.Random(SEED)
    cases = catalogue_cases() + dodecagon_cases(rng) + random_cases(rng)
    cases += hard_cases(random.Random(SEED + 1))
    return {
        "format": "refdem convex overlap reference set",
        "version": 1,
        "generator": "verification/reference/make_overlaps.py",
        "seed": SEED,
        "decimal_digits": DECIMAL_DIGITS,
        "conventions": "verification/reference/README.md",
        "case_count": len(cases),
        "cases": cases,
    }


def check_finite_differences(cases: Sequence[dict]) -> None:
    """Assert that G and K of every contact case match exact central differences.

    The translation difference differs from G by O(h) = 2⁻¹⁰⁰ s relative and the rotation
    difference from K by a similar amount; 1e-25 relative leaves a wide margin for both.
    """
    for case in cases:
        if not case["contact"]:
            continue
        polygon_p = polygon_from_hex(case["P_hex"])
        polygon_q = polygon_from_hex(case["Q_hex"])
        derivatives = finite_difference_derivatives(polygon_p, polygon_q)
        scale = mp.mpf(case["scale"])
        reach = mp.mpf(case["max_abs_coordinate"])
        for axis in range(2):
            stored = mp.mpf(case["decimal"]["area_gradient"][axis])
            difference = _to_mpf(derivatives.area_gradient[axis])
            if abs(stored - difference) > mp.mpf("1e-25") * scale:
                raise AssertionError(f"{case['id']}: G[{axis}] disagrees with the central "
                                     f"difference {mp.nstr(difference, 30)}")
        stored_moment = mp.mpf(case["decimal"]["area_rate_moment"])
        if abs(stored_moment - derivatives.area_rate_moment) > mp.mpf("1e-25") * scale * (scale + reach):
            raise AssertionError(f"{case['id']}: K disagrees with the central difference "
                                 f"{mp.nstr(derivatives.area_rate_moment, 30)}")


def _json_lines(value, indent: int) -> str:
    """JSON text with one key per line and innermost lists (vertex pairs) kept on one line."""
    pad = " " * indent
    if isinstance(value, dict):
        items = [f'{pad} {json.dumps(key)}: {_json_lines(item, indent + 1).lstrip()}'
                 for key, item in value.items()]
        return pad + "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and any(isinstance(item, (dict, list)) for item in value):
        if all(isinstance(item, list) and not any(isinstance(x, (dict, list)) for x in item)
               for item in value):
            return pad + "[" + ", ".join(json.dumps(item, ensure_ascii=False) for item in value) + "]"
        items = [_json_lines(item, indent + 1) for item in value]
        return pad + "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return pad + json.dumps(value, ensure_ascii=False)


def serialise(reference_set: dict) -> str:
    """The JSON text written to overlaps.json (stable, diff-friendly formatting)."""
    return _json_lines(reference_set, 0) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: write overlaps.json, or with --check verify it is reproduced."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=OUTPUT_PATH)
    parser.add_argument("--check", action="store_true",
                        help="regenerate and compare byte for byte with --output")
    parser.add_argument("--skip-finite-differences", action="store_true",
                        help="do not re-verify G and K by exact central differences")
    arguments = parser.parse_args(argv)
    reference_set = build_reference_set()
    if not arguments.skip_finite_differences:
        check_finite_differences(reference_set["cases"])
    return write_or_check(reference_set, arguments.output, arguments.check)


def generator_main(description: str, default_output: Path, build, argv: Sequence[str] | None) -> int:
    """The command line of a reference generator without options of its own: write the set
    that ``build()`` returns to ``--output``, or with ``--check`` compare it byte for byte."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--output", type=Path, default=default_output)
    parser.add_argument("--check", action="store_true", help="regenerate and compare byte for byte with --output")
    arguments = parser.parse_args(argv)
    return write_or_check(build(), arguments.output, arguments.check)


def write_or_check(reference_set: dict, output: Path, check: bool) -> int:
    """Write ``reference_set`` to ``output``, or with ``check`` compare it with the file byte
    for byte; returns the exit status (1 when the check finds a difference)."""
    text = serialise(reference_set)
    if check:
        identical = output.read_text(encoding="utf-8") == text
        print(f"{output}: {'reproduced byte for byte' if identical else 'DIFFERS'}")
        return 0 if identical else 1
    output.write_text(text, encoding="utf-8")
    print(f"wrote {reference_set['case_count']} cases to {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
