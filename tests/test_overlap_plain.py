"""The plain overlap ``refdem.geometry.overlap`` against exact, shapely and finite-difference
oracles, on random pairs and on the degenerate catalogue of docs/model.md#degenerate-cases."""

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import polygon_pairs
from exact_clip import exact_overlap
from refdem.geometry import Overlap, overlap, pair_scale, signed_area

EPSILON = np.finfo(float).eps
UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _rotation(angle):
    return np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])


def _regular(angles_degrees):
    radians = np.radians(angles_degrees)
    return np.column_stack([np.cos(radians), np.sin(radians)])


DEPTH = 1e-10  # tiny corner penetration: overlap area DEPTH² = 1e-20 of the unit square

CATALOGUE = {
    "shared_vertex": (UNIT_SQUARE, UNIT_SQUARE + 1.0),
    "shared_vertex_diamond": (UNIT_SQUARE, np.array([[1.5, 1.0], [2.0, 1.5], [1.5, 2.0], [1.0, 1.5]]) - [0.5, 0.0]),
    "shared_edge_touching": (UNIT_SQUARE, UNIT_SQUARE + [1.0, 0.0]),
    "shared_partial_edge_touching": (UNIT_SQUARE, UNIT_SQUARE * 0.5 + [1.0, 0.25]),
    "collinear_edges_same_side": (UNIT_SQUARE, UNIT_SQUARE + [0.5, 0.0]),
    "collinear_edge_inside": (UNIT_SQUARE, np.array([[0.25, 0.0], [0.75, 0.0], [0.75, 0.5], [0.25, 0.5]])),
    "vertex_on_edge": (UNIT_SQUARE, np.array([[0.5, 0.0], [1.5, 0.5], [0.5, 1.0]])),
    "vertex_on_edge_touching": (UNIT_SQUARE, np.array([[0.0, -1.0], [1.0, -1.0], [0.5, 0.0]])),
    "contained_with_corner_on_edge": (UNIT_SQUARE, np.array([[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]])),
    "identical_squares": (UNIT_SQUARE, UNIT_SQUARE),
    "identical_hexagons": (_regular(np.arange(0, 360, 60) + 7.0), _regular(np.arange(0, 360, 60) + 7.0)),
    "contained": (UNIT_SQUARE, UNIT_SQUARE * 0.5 + 0.25),
    "containing": (UNIT_SQUARE * 0.5 + 0.25, UNIT_SQUARE),
    "hexagram": (_regular([90, 210, 330]), _regular([30, 150, 270])),
    "tiny_corner": (UNIT_SQUARE, np.array([[0.5, 1 - DEPTH], [1.5, 2 - DEPTH], [0.5, 3 - DEPTH], [-0.5, 2 - DEPTH]])),
    "grazing_sliver": (UNIT_SQUARE, np.array([[-1.0, 0.0], [2.0**-40, 0.0], [2.0**-40, 1.0], [-1.0, 1.0]])),
    "separated": (UNIT_SQUARE, UNIT_SQUARE + [1.5, 0.2]),
    # rotated coordinates are rounded: the shared edges are collinear only up to ~ε
    "collinear_edges_tilted": (UNIT_SQUARE @ _rotation(0.3).T, (UNIT_SQUARE + [0.5, 0.0]) @ _rotation(0.3).T),
    "identical_tilted": (UNIT_SQUARE @ _rotation(1.1).T + 0.2, UNIT_SQUARE @ _rotation(1.1).T + 0.2),
    # weakly convex P: its collinear vertex (0.5, 0) lies inside the shared bottom edge and
    # is a vertex of O on both outlines
    "collinear_vertex_on_shared_edge": (
        np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), UNIT_SQUARE + [0.25, 0.0]
    ),
    "deep_penetration_octagram": (UNIT_SQUARE, (UNIT_SQUARE - 0.5) @ _rotation(np.pi / 4).T + [0.55, 0.52]),
}

TRANSFORMS = {
    "unit": lambda polygon: polygon,
    "offset_1e4": lambda polygon: polygon + 1e4,
    "micro_1e-6": lambda polygon: polygon * 1e-6,
    "micro_2^-20": lambda polygon: polygon * 2.0**-20,
    "micro_1e-6_offset": lambda polygon: polygon * 1e-6 + [1e4, -3e3],
    "scaled_offset": lambda polygon: polygon * 0.73 - 5e3,
}

# catalogue entries that only touch (or are apart): no contact
TOUCHING = {"shared_vertex", "shared_vertex_diamond", "shared_edge_touching",
            "shared_partial_edge_touching", "vertex_on_edge_touching", "separated"}
EXPECTED_POINT_COUNT = {
    "collinear_edges_same_side": 4,
    "collinear_edge_inside": 2,
    "vertex_on_edge": 4,
    "contained_with_corner_on_edge": 1,
    "identical_squares": 4,
    "identical_hexagons": 6,
    "contained": 0,
    "containing": 0,
    "hexagram": 6,
    "tiny_corner": 2,
    "grazing_sliver": 2,
    "deep_penetration_octagram": 8,
    "collinear_edges_tilted": 4,
    "identical_tilted": 4,
    "collinear_vertex_on_shared_edge": 5,
}


def _as_float(vector):
    return np.array([float(value) for value in vector])


def _exact_chord_midpoint(exact):
    """Exact chord midpoint from exact points, G and K (the conventions' formula, rational)."""
    gradient_x, gradient_y = exact.area_gradient
    count = len(exact.points)
    mean_x = sum(point[0] for point in exact.points) / count
    mean_y = sum(point[1] for point in exact.points) / count
    shift = (exact.area_rate_moment - (mean_x * gradient_y - mean_y * gradient_x)) / (
        gradient_x**2 + gradient_y**2
    )
    return np.array([float(mean_x + shift * gradient_y), float(mean_y - shift * gradient_x)])


def _perimeter_and_diameter(vertices):
    closed = np.vstack([vertices, vertices[:1]])
    perimeter = np.hypot(*np.diff(closed, axis=0).T).sum()
    diameter = np.hypot(*(vertices[:, None, :] - vertices[None, :, :]).transpose(2, 0, 1)).max()
    return perimeter, diameter


@dataclass(frozen=True)
class Tolerances:
    """Rounding bounds of the float overlap against the exact one, per field."""

    area: float
    centroid: float
    gradient: float
    rate_moment: float
    direction: float
    position: float
    chord_midpoint: float


def _exact_polygon_centroid(polygon):
    """Exact centroid of a float polygon (the oracle's overlap of the polygon with itself)."""
    return _as_float(exact_overlap(polygon, polygon).centroid)


def _tolerances(polygon_p, polygon_q, exact) -> Tolerances:
    scale = pair_scale(polygon_p, polygon_q)
    offset = max(np.abs(polygon_p).max(), np.abs(polygon_q).max())
    exact_vertices = np.array([[float(x), float(y)] for x, y in exact.vertices])
    perimeter, diameter = _perimeter_and_diameter(exact_vertices)
    # vertices of O carry rounding errors η ≲ a few ε·s (coordinates relative to a point
    # within ~s); a boundary displacement η changes A by ≤ perimeter·η and the centroid by
    # ≤ η·perimeter·diameter/A (ill-conditioned for slivers) — 16ε·s covers η with margin
    boundary_error = 16 * EPSILON * scale
    # world positions are returned as floats of magnitude ≤ offset: + one ulp there
    output_rounding = 2 * EPSILON * offset
    # G is a sum of ≤ 32 edge vectors of length ≤ s, each rounded at ~ε·s
    gradient = 64 * EPSILON * scale
    length = float(np.hypot(*_as_float(exact.area_gradient)))
    return Tolerances(
        area=boundary_error * perimeter,
        centroid=boundary_error * max(1.0, perimeter * diameter / float(exact.area)) + output_rounding,
        gradient=gradient,
        # K ~ Σ |x| |d| with |x| ≤ offset + s: same relative rounding, absolute in s·(s + offset)
        rate_moment=gradient * (scale + offset),
        # direction of a vector known to 64ε·s, of length L
        direction=2 * gradient / max(length, 1e-300),
        # intersection points are well conditioned here (edges cross at ≥ 30°, or coincide)
        position=gradient + output_rounding,
        # m = m̄ + (K − m̄ × G)/|G|² G⊥: rounding ≲ ε·s·(s + offset)/|G|
        chord_midpoint=2 * gradient * max(1.0, (scale + offset) / max(length, 1e-300)) + output_rounding,
    )


def _assert_finite(result: Overlap):
    for value in (result.area, result.chord_length, result.area_rate_moment):
        assert np.isfinite(value)
    for array in (result.centroid, result.normal, result.chord_midpoint, result.points, result.area_gradient):
        assert np.all(np.isfinite(array))


def _assert_no_contact(result: Overlap):
    assert result.area == 0.0
    assert len(result.points) == 0
    for array in (result.centroid, result.normal, result.chord_midpoint, result.area_gradient):
        assert np.all(array == 0.0)
    assert result.chord_length == 0.0 and result.area_rate_moment == 0.0


def _assert_matches_exact(result: Overlap, polygon_p, polygon_q, exact):
    """Compare every field with the exact oracle."""
    _assert_finite(result)
    if exact.area == 0:
        _assert_no_contact(result)
        return
    tolerance = _tolerances(polygon_p, polygon_q, exact)
    scale = pair_scale(polygon_p, polygon_q)
    assert abs(result.area - float(exact.area)) <= tolerance.area
    assert np.abs(result.centroid - _as_float(exact.centroid)).max() <= tolerance.centroid
    exact_gradient = _as_float(exact.area_gradient)
    assert np.abs(result.area_gradient - exact_gradient).max() <= tolerance.gradient
    assert abs(result.area_rate_moment - float(exact.area_rate_moment)) <= tolerance.rate_moment
    exact_length = float(np.hypot(*exact_gradient))
    assert abs(result.chord_length - exact_length) <= tolerance.gradient
    if exact_length > 1e-12 * scale:
        assert np.abs(result.normal + exact_gradient / exact_length).max() <= tolerance.direction
    else:
        centre_line = _exact_polygon_centroid(polygon_q) - _exact_polygon_centroid(polygon_p)
        centre_distance = float(np.hypot(*centre_line))
        if centre_distance > 1e-12 * scale:
            # float centroids relative to a reference point: errors ~ε·s over the distance
            assert np.abs(result.normal - centre_line / centre_distance).max() <= 64 * EPSILON * scale / centre_distance
        else:
            assert np.all(result.normal == 0.0)
    assert len(result.points) == len(exact.points)
    for x, y in exact.points:
        assert np.hypot(*(result.points - [float(x), float(y)]).T).min() <= tolerance.position
    if len(result.points) > 0:
        # CCW about the centroid from −π; recomputing the angle in world coordinates may
        # put a point at exactly ±π on the other side, hence unwrap
        angle = np.arctan2(*(result.points - result.centroid).T[::-1])
        assert np.all(np.diff(np.unwrap(angle)) >= 0.0)
    if exact_length > 1e-12 * scale and len(exact.points) > 0:
        assert np.abs(result.chord_midpoint - _exact_chord_midpoint(exact)).max() <= tolerance.chord_midpoint
    else:
        assert np.all(result.chord_midpoint == 0.0)


def _assert_swap_antisymmetric(forward: Overlap, backward: Overlap, tolerance: Tolerances):
    """P↔Q: same area, centroid, points and chord midpoint; opposite G, K and normal.

    Both directions are within ``tolerance`` of the exact overlap, hence within twice it
    of each other; identical inputs are checked for exact antisymmetry elsewhere.
    """
    assert abs(backward.area - forward.area) <= 2 * tolerance.area
    assert np.abs(backward.centroid - forward.centroid).max() <= 2 * tolerance.centroid
    assert np.abs(backward.area_gradient + forward.area_gradient).max() <= 2 * tolerance.gradient
    assert abs(backward.area_rate_moment + forward.area_rate_moment) <= 2 * tolerance.rate_moment
    assert np.abs(backward.normal + forward.normal).max() <= 2 * tolerance.direction
    assert len(backward.points) == len(forward.points)
    assert np.abs(np.sort(backward.points, axis=0) - np.sort(forward.points, axis=0)).max(initial=0.0) <= 2 * tolerance.position
    assert np.abs(backward.chord_midpoint - forward.chord_midpoint).max() <= 2 * tolerance.chord_midpoint


@pytest.mark.parametrize("transform_name", TRANSFORMS)
@pytest.mark.parametrize("case_name", CATALOGUE)
def test_degenerate_catalogue_matches_exact_oracle(case_name, transform_name):
    transform = TRANSFORMS[transform_name]
    polygon_p, polygon_q = (transform(polygon) for polygon in CATALOGUE[case_name])
    forward = overlap(polygon_p, polygon_q)
    backward = overlap(polygon_q, polygon_p)
    exact_forward = exact_overlap(polygon_p, polygon_q)
    _assert_matches_exact(forward, polygon_p, polygon_q, exact_forward)
    _assert_matches_exact(backward, polygon_q, polygon_p, exact_overlap(polygon_q, polygon_p))
    if exact_forward.area > 0:
        _assert_swap_antisymmetric(forward, backward, _tolerances(polygon_p, polygon_q, exact_forward))


@pytest.mark.parametrize("case_name", CATALOGUE)
def test_degenerate_catalogue_expected_structure(case_name):
    polygon_p, polygon_q = CATALOGUE[case_name]
    result = overlap(polygon_p, polygon_q)
    if case_name in TOUCHING:
        assert result.area == 0.0
        return
    assert len(result.points) == EXPECTED_POINT_COUNT[case_name]
    if case_name.startswith("identical"):
        assert np.all(result.area_gradient == 0.0)  # coincident edges drop out exactly
        assert np.all(result.normal == 0.0)
        # O = P vertex for vertex; only the shoelace summation order differs: a few ε
        assert result.area == pytest.approx(signed_area(polygon_p), rel=4 * EPSILON)


def test_known_values_square_pair():
    # P = [0,1]², Q = P + (0.5, 0.25): O = [0.5,1]×[0.25,1]; the outline crossings are
    # (1, 0.25) and (0.5, 1); ∂O ∩ ∂Q = left and bottom edges of O
    result = overlap(UNIT_SQUARE, UNIT_SQUARE + [0.5, 0.25])
    assert result.area == 0.375
    assert np.array_equal(result.centroid, [0.75, 0.625])
    assert np.array_equal(result.area_gradient, [-0.75, -0.5])
    assert np.array_equal(result.points, [[1.0, 0.25], [0.5, 1.0]])
    assert np.allclose(result.chord_midpoint, [0.75, 0.625], rtol=0, atol=1e-16)
    assert result.chord_length == pytest.approx(np.hypot(0.5, 0.75), rel=1e-15)
    assert np.allclose(result.normal, np.array([0.75, 0.5]) / np.hypot(0.5, 0.75), rtol=0, atol=1e-16)


def test_shared_collinear_edge_gets_half_weight():
    # O = [0.5, 1] × [0, 1]; bottom and top edges of O lie on both ∂P and ∂Q (weight ½, they
    # cancel), the left edge on ∂Q only: G = R₋₉₀(0, −1) = (−1, 0)
    result = overlap(UNIT_SQUARE, UNIT_SQUARE + [0.5, 0.0])
    assert np.array_equal(result.area_gradient, [-1.0, 0.0])
    assert np.array_equal(result.normal, [1.0, 0.0])
    # a Q sharing only the bottom line, inside P: exact one-sided rates 0 (up) and 0.5 (down)
    inner = np.array([[0.25, 0.0], [0.75, 0.0], [0.75, 0.5], [0.25, 0.5]])
    assert np.array_equal(overlap(UNIT_SQUARE, inner).area_gradient, [0.0, 0.25])


def test_no_contact_is_all_zero_and_immutable():
    result = overlap(UNIT_SQUARE, UNIT_SQUARE + [3.0, 0.0])
    assert result.area == 0.0 and result.points.shape == (0, 2)
    with pytest.raises(ValueError):
        result.centroid[0] = 1.0
    with pytest.raises(AttributeError):
        result.area = 1.0


def _min_vertex_edge_distance(polygon_p, polygon_q) -> float:
    """Smallest distance from a vertex of one polygon to an edge of the other."""
    def distances(points, polygon):
        start = polygon
        segment = np.roll(polygon, -1, axis=0) - polygon
        offset = points[:, None, :] - start[None]
        fraction = np.clip((offset * segment[None]).sum(-1) / (segment**2).sum(-1), 0.0, 1.0)
        gap = offset - fraction[..., None] * segment[None]
        return np.hypot(gap[..., 0], gap[..., 1]).min()

    return min(distances(polygon_p, polygon_q), distances(polygon_q, polygon_p))


def _generic(polygon_p, polygon_q, separation=1e-6):
    """Reject pairs with a vertex within ``separation``·s of the other polygon's boundary."""
    return _min_vertex_edge_distance(polygon_p, polygon_q) > separation * pair_scale(polygon_p, polygon_q)


@settings(max_examples=200, deadline=None)
@given(polygon_pairs())
def test_area_and_centroid_match_shapely(pair):
    polygon_p, polygon_q = pair
    # GEOS is unreliable for near-coincident edges (shapely issue #1871)
    assume(_generic(polygon_p, polygon_q))
    result = overlap(polygon_p, polygon_q)
    reference = shapely.Polygon(polygon_p).intersection(shapely.Polygon(polygon_q))
    scale = pair_scale(polygon_p, polygon_q)
    # the target accuracy for shapely (GEOS works in absolute coordinates, with
    # offsets of 1e3·s it loses ~1e-13 relative)
    assert result.area == pytest.approx(reference.area, rel=1e-10, abs=1e-10 * scale**2)
    if reference.area > 1e-6 * scale**2:
        centroid = np.array(reference.centroid.coords[0])
        assert np.abs(result.centroid - centroid).max() <= 1e-10 * scale


@settings(max_examples=60, deadline=None)
@given(polygon_pairs(max_vertices=10))
def test_random_pairs_match_exact_oracle(pair):
    polygon_p, polygon_q = pair
    assume(_generic(polygon_p, polygon_q))
    exact = exact_overlap(polygon_p, polygon_q)
    result = overlap(polygon_p, polygon_q)
    _assert_finite(result)
    if exact.area > 0:
        # crossings of random edges can be near-parallel; points and chord midpoint then
        # carry ε·s/sin(angle) errors: compare area, centroid, G, K and the count here
        tolerance = _tolerances(polygon_p, polygon_q, exact)
        assert abs(result.area - float(exact.area)) <= tolerance.area
        assert np.abs(result.centroid - _as_float(exact.centroid)).max() <= tolerance.centroid
        assert np.abs(result.area_gradient - _as_float(exact.area_gradient)).max() <= tolerance.gradient
        assert abs(result.area_rate_moment - float(exact.area_rate_moment)) <= tolerance.rate_moment
        assert len(result.points) == len(exact.points)
    else:
        _assert_no_contact(result)


@settings(max_examples=150, deadline=None)
@given(polygon_pairs(), st.floats(-np.pi, np.pi), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_rigid_motion_invariance(pair, angle, shift_x, shift_y):
    polygon_p, polygon_q = pair
    assume(_generic(polygon_p, polygon_q))
    scale = pair_scale(polygon_p, polygon_q)
    result = overlap(polygon_p, polygon_q)
    assume(result.area > 1e-6 * scale**2 and result.chord_length > 1e-3 * scale)
    pivot = polygon_p.mean(axis=0)
    rotation = _rotation(angle)
    shift = np.array([shift_x, shift_y]) * 10 * scale

    def move(points):
        return (points - pivot) @ rotation.T + pivot + shift

    moved = overlap(move(polygon_p), move(polygon_q))
    # moving rounds every vertex by η ≲ 4ε·max|x| (|x| up to ~1e3·s): such a perturbation
    # changes A by ≲ perimeter·η (perimeters ≤ ~10 s), G and L by a few η, the centroid by
    # ≲ η·s²/A and the normal by ≲ η/L; the factors 20 and 40 are that margin
    perturbation = 8 * EPSILON * (np.abs(polygon_p).max() + np.abs(polygon_q).max() + 20 * scale)
    assert moved.area == pytest.approx(result.area, abs=20 * perturbation * scale)
    assert moved.chord_length == pytest.approx(result.chord_length, abs=20 * perturbation)
    assert len(moved.points) == len(result.points)
    assert np.abs(moved.centroid - move(result.centroid[None])[0]).max() <= 20 * perturbation * scale**2 / result.area
    assert np.abs(moved.normal - rotation @ result.normal).max() <= 40 * perturbation / result.chord_length
    assert np.abs(moved.area_gradient - rotation @ result.area_gradient).max() <= 20 * perturbation
    # m = m̄ + (K − m̄ × G)/|G|² G⊥ moves with the pair; its error is that of K/|G|
    assert np.abs(moved.chord_midpoint - move(result.chord_midpoint[None])[0]).max() <= (
        40 * perturbation * scale / result.chord_length
    )


def _central_difference(function, step):
    return (function(step) - function(-step)) / (2.0 * step)


HEXAGRAM_P, HEXAGRAM_Q = CATALOGUE["hexagram"]


def _power_of_two_step(length: float) -> float:
    """A power of two near ``length``: adding it to the coordinates is exact (rigid motion)."""
    return 2.0 ** np.round(np.log2(length))


def _check_translation_gradient(polygon_p, polygon_q):
    scale = pair_scale(polygon_p, polygon_q)
    result = overlap(polygon_p, polygon_q)
    step = _power_of_two_step(1e-6 * scale)
    gradient = np.array([
        _central_difference(lambda h: overlap(polygon_p, polygon_q + h * axis).area, step)
        for axis in np.eye(2)
    ])
    # A is piecewise quadratic in the translation, so the central difference is exact up
    # to the rounding of A (~ε·s²) over h: ≈ 1e-10·s, far inside the required 1e-6 relative
    assert np.abs(gradient - result.area_gradient).max() <= 1e-6 * result.chord_length
    # G = −L n with n = −G/L: equal up to a few ε relative
    assert np.allclose(
        result.area_gradient, -result.chord_length * result.normal, rtol=0, atol=4 * EPSILON * result.chord_length
    )


def _check_rotation_rate(polygon_p, polygon_q):
    result = overlap(polygon_p, polygon_q)
    scale = pair_scale(polygon_p, polygon_q)
    radius = max(np.abs(polygon_q).max(), scale)
    step = 1e-5 * scale / radius  # Q's vertices move by ≤ 1e-5·s

    def rotated_area(angle):
        return overlap(polygon_p, polygon_q @ _rotation(angle).T).area

    rate = _central_difference(rotated_area, step)
    # truncation O(step² × third derivative) ~ 1e-10 relative; rounding of the rotated
    # vertices (ε·radius) perturbs A by ~ε·radius·s, i.e. the rate by ~ε·radius²/1e-5 ≈
    # 2e-11·radius·(radius/s): both ≪ 1e-6 of K's magnitude scale·radius for radius ≤ 1e3·s
    # (K itself can be small when the line of action passes near the origin, hence this
    # absolute form)
    assert abs(rate - result.area_rate_moment) <= 1e-6 * scale * radius


@settings(max_examples=60, deadline=None)
@given(polygon_pairs())
def test_area_gradient_is_finite_difference_of_area(pair):
    polygon_p, polygon_q = pair
    # no vertex event within the finite-difference steps (≤ 1e-5·s) of the current position
    assume(_generic(polygon_p, polygon_q, separation=1e-4))
    result = overlap(polygon_p, polygon_q)
    scale = pair_scale(polygon_p, polygon_q)
    assume(result.chord_length > 1e-3 * scale)
    _check_translation_gradient(polygon_p, polygon_q)
    _check_rotation_rate(polygon_p, polygon_q)


@pytest.mark.parametrize("offset", [0.0, 1e4])
def test_area_gradient_hexagram(offset):
    # off-centre so that G ≠ 0 (a centred hexagram has G = 0 by symmetry)
    polygon_p = HEXAGRAM_P + offset
    polygon_q = HEXAGRAM_Q @ _rotation(0.1).T + [0.06, 0.03] + offset
    result = overlap(polygon_p, polygon_q)
    assert len(result.points) == 6
    assert result.chord_length > 0.1
    _check_translation_gradient(polygon_p, polygon_q)
    _check_rotation_rate(polygon_p, polygon_q)


@pytest.mark.parametrize("angle", np.linspace(0.05, 6.2, 25))
def test_shared_edge_at_any_angle_has_four_points(angle):
    # rounding of the rotated coordinates must not create extra points along the shared
    # edges (a crossing at a rounding-level angle is not an outline intersection)
    polygon_p = UNIT_SQUARE @ _rotation(angle).T
    polygon_q = (UNIT_SQUARE + [0.5, 0.0]) @ _rotation(angle).T
    result = overlap(polygon_p, polygon_q)
    assert len(result.points) == 4
    assert result.area == pytest.approx(0.5, rel=1e-14)  # rounding of the rotated vertices
    # ∂O ∩ ∂Q = the left edge of O (length 1, normal −x̂ rotated); shared edges cancel
    assert np.allclose(result.normal, _rotation(angle) @ [1.0, 0.0], rtol=0, atol=1e-14)


@pytest.mark.parametrize("tilt", [1e-6, 1e-9, 1e-12])
@pytest.mark.parametrize("offset", [0.0, 1e4])
def test_grazing_incidence(tilt, offset):
    # Q's bottom edge crosses P's top edge y = 1 at x = 0.5 under the small angle ``tilt``:
    # the overlap is a thin wedge of area ≈ tilt/8
    polygon_p = UNIT_SQUARE + offset
    big_square = np.array([[-1.0, 0.0], [2.0, 0.0], [2.0, 3.0], [-1.0, 3.0]]) - [0.5, 0.0]
    polygon_q = big_square @ _rotation(tilt).T + [0.5, 1.0] + offset
    exact = exact_overlap(polygon_p, polygon_q)
    for forward, backward, exact_result, (first, second) in (
        (overlap(polygon_p, polygon_q), overlap(polygon_q, polygon_p), exact, (polygon_p, polygon_q)),
        (overlap(polygon_q, polygon_p), overlap(polygon_p, polygon_q), exact_overlap(polygon_q, polygon_p), (polygon_q, polygon_p)),
    ):
        _assert_finite(forward)
        tolerance = _tolerances(first, second, exact_result)
        assert float(exact_result.area) == pytest.approx(tilt / 8, rel=1e-3)  # the wedge
        assert abs(forward.area - float(exact_result.area)) <= tolerance.area
        assert np.abs(forward.centroid - _as_float(exact_result.centroid)).max() <= tolerance.centroid
        # the grazing crossing point is ill-conditioned along the edge: its position, hence
        # the edge vectors forming G, carry errors ~ε·s/tilt
        assert np.abs(forward.area_gradient - _as_float(exact_result.area_gradient)).max() <= tolerance.gradient / tilt
        assert np.abs(forward.area_gradient + backward.area_gradient).max() <= 2 * tolerance.gradient / tilt
        assert abs(forward.area - backward.area) <= 2 * tolerance.area
        assert len(forward.points) == len(exact_result.points) == len(backward.points)


@pytest.mark.parametrize(
    "polygon_p, polygon_q, message",
    [
        (UNIT_SQUARE, [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], r"polygon Q is not convex \(reflex vertex 3\)"),
        (UNIT_SQUARE[::-1], UNIT_SQUARE, "polygon P is clockwise"),
        (UNIT_SQUARE[:2], UNIT_SQUARE, "polygon P has fewer than 3 vertices"),
        (UNIT_SQUARE, [[0.0, 0.0], [np.nan, 0.0], [0.0, 1.0]], "polygon Q contains NaN or infinite coordinates"),
    ],
)
def test_bad_input_is_named(polygon_p, polygon_q, message):
    with pytest.raises(ValueError, match=message):
        overlap(polygon_p, polygon_q)


def test_exact_oracle_self_check():
    # the oracle itself on a hand-computed case: O = [0.5,1]×[0.25,1]
    exact = exact_overlap(UNIT_SQUARE, UNIT_SQUARE + [0.5, 0.25])
    assert exact.area == Fraction(3, 8)
    assert exact.centroid == (Fraction(3, 4), Fraction(5, 8))
    assert exact.area_gradient == (Fraction(-3, 4), Fraction(-1, 2))
    assert sorted(exact.points) == [(Fraction(1, 2), Fraction(1)), (Fraction(1), Fraction(1, 4))]
