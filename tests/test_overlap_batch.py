"""Tests of the vectorised overlap kernel ``refdem.overlap_batch`` against the plain kernel
``refdem.geometry.overlap``, the exact rational oracle ``tests/exact_clip.py`` and shapely.

Tolerances follow the shared overlap conventions: the two kernels agree to 1e-12 relative to
the pair scale s (lengths 1e-12·s, areas 1e-12·s²). World coordinates additionally carry the
rounding of adding the reference point back (a few ulp of the coordinate), and quantities
divided by a small |G| inherit 1e-12·s/|G|; see ``Tolerance``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
import shapely

from exact_clip import exact_overlap
from refdem import overlap_batch
from refdem.overlap_batch import OverlapBatch, overlap_many, overlap_packed
from refdem.packed_polygons import PackedPolygons
from refdem.geometry import overlap, pair_scale, polygon_centroid

RELATIVE = 1e-12  # the conventions' agreement bound, × s for lengths, × s² for areas


# ----------------------------------------------------------------------------------------
# polygons


def square(x0: float, y0: float, width: float, height: float) -> np.ndarray:
    """Axis-aligned CCW rectangle with lower-left corner (x0, y0)."""
    return np.array(
        [[x0, y0], [x0 + width, y0], [x0 + width, y0 + height], [x0, y0 + height]], dtype=float
    )


def ellipse_polygon(
    half_axis_a: float, half_axis_b: float, vertex_count: int, angle: float, centre
) -> np.ndarray:
    """Regular polygon inscribed in a turned ellipse (the paper's dodecagon for n = 12)."""
    theta = 2.0 * np.pi * np.arange(vertex_count) / vertex_count
    vertices = np.stack([half_axis_a * np.cos(theta), half_axis_b * np.sin(theta)], axis=1)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return vertices @ rotation.T + np.asarray(centre, dtype=float)


def random_convex_polygon(rng: np.random.Generator, size: float, centre) -> np.ndarray:
    """3–16 vertices at sorted random angles on a random ellipse (strictly convex)."""
    vertex_count = int(rng.integers(3, 17))
    while True:
        theta = np.sort(rng.uniform(0.0, 2.0 * np.pi, vertex_count))
        gaps = np.diff(np.concatenate([theta, theta[:1] + 2.0 * np.pi]))
        if gaps.min() > 0.05 and gaps.max() < np.pi - 0.05:
            break
    half_axis_a = size * rng.uniform(0.5, 1.0)
    half_axis_b = size * rng.uniform(0.3, 1.0)
    angle = rng.uniform(0.0, 2.0 * np.pi)
    vertices = np.stack([half_axis_a * np.cos(theta), half_axis_b * np.sin(theta)], axis=1)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return vertices @ rotation.T + np.asarray(centre, dtype=float)


def random_pairs(seed: int, count: int, sizes=(1e-6, 1.0), offset: float = 0.0):
    """Random generic pairs, sizes log-uniform in ``sizes``, Q at a random distance ≤ 1.6 s."""
    rng = np.random.default_rng(seed)
    polygons_p, polygons_q = [], []
    for _ in range(count):
        size = float(np.exp(rng.uniform(np.log(sizes[0]), np.log(sizes[1]))))
        centre = offset + rng.uniform(-1.0, 1.0, 2) * size
        polygons_p.append(random_convex_polygon(rng, size, centre))
        polygons_q.append(random_convex_polygon(rng, size * rng.uniform(0.3, 1.5), centre + rng.normal(0.0, 0.8, 2) * size))
    return polygons_p, polygons_q


def row(batch: OverlapBatch, index: int) -> dict:
    """The fields of one pair of a batch, as a dict of arrays / floats (without
    ``chord_midpoint`` and ``points`` when the batch has none)."""
    fields = {
        "area": float(batch.area[index]),
        "centroid": batch.centroid[index],
        "area_gradient": batch.area_gradient[index],
        "area_rate_moment": float(batch.area_rate_moment[index]),
        "chord_length": float(batch.chord_length[index]),
        "normal": batch.normal[index],
    }
    if batch.points is not None:
        fields["chord_midpoint"] = batch.chord_midpoint[index]
        fields["points"] = batch.points[index, : int(batch.point_count[index])]
    return fields


# ----------------------------------------------------------------------------------------
# comparison


@dataclass(frozen=True)
class Tolerance:
    """Agreement bounds for one pair (scale s, reference point magnitude r, |G|).

    * lengths (G, L): 1e-12·s (conventions);
    * areas: 1e-12·s²;
    * world coordinates: 1e-12·s + 4 ulp(|coordinate|) — both kernels add the reference
      point back at the end, which rounds to the coordinate's ulp (1.8e-12 m at 1e4 m);
    * K: 1e-12·s·(s + r) — K_world = K_c + c × G, so the 1e-12·s of G is multiplied by |c|;
    * normal: 1e-12·s / |G| (n = −G/|G|);
    * chord midpoint: a coordinate plus 1e-12·s²/|G| — the shift (K_c − m̄ × G)/|G| divides
      the O(1e-12·s²) uncertainty of K_c by |G| (large where G nearly cancels, as in a
      hexagram, whose G is pure rounding).
    """

    scale: float
    reference: float
    gradient: float

    def length(self) -> float:
        return RELATIVE * self.scale

    def area(self) -> float:
        return RELATIVE * self.scale**2

    def coordinate(self, value) -> float:
        return RELATIVE * self.scale + 4.0 * float(np.spacing(np.max(np.abs(value)) + self.reference))

    def moment(self) -> float:
        return RELATIVE * self.scale * (self.scale + self.reference)

    def midpoint(self, value) -> float:
        return self.coordinate(value) + RELATIVE * self.scale**2 / max(self.gradient, RELATIVE * self.scale)

    def direction(self) -> float:
        return RELATIVE * self.scale / max(self.gradient, RELATIVE * self.scale) + 1e-15


def tolerance_for(polygon_p: np.ndarray, polygon_q: np.ndarray, gradient) -> Tolerance:
    both = np.concatenate([polygon_p, polygon_q])
    reference = float(np.abs(both).max())
    return Tolerance(pair_scale(polygon_p, polygon_q), reference, float(np.hypot(*gradient)))


def assert_same_points(points_a: np.ndarray, points_b: np.ndarray, tolerance: float) -> None:
    """Same point sets (each point of one within ``tolerance`` of one of the other).

    The angular order is compared separately: two points at angle ±π may swap ends.
    """
    assert len(points_a) == len(points_b)
    if len(points_a) == 0:
        return
    distance = np.hypot(*(points_a[:, None, :] - points_b[None, :, :]).transpose(2, 0, 1))
    assert distance.min(axis=1).max() <= tolerance
    assert distance.min(axis=0).max() <= tolerance


def assert_agrees_with_plain(batch_row: dict, polygon_p: np.ndarray, polygon_q: np.ndarray) -> None:
    plain = overlap(polygon_p, polygon_q)
    bound = tolerance_for(polygon_p, polygon_q, plain.area_gradient)
    assert batch_row["area"] == pytest.approx(plain.area, abs=bound.area())
    assert np.abs(batch_row["centroid"] - plain.centroid).max() <= bound.coordinate(plain.centroid)
    assert np.abs(batch_row["area_gradient"] - plain.area_gradient).max() <= bound.length()
    assert batch_row["chord_length"] == pytest.approx(plain.chord_length, abs=bound.length())
    assert batch_row["area_rate_moment"] == pytest.approx(plain.area_rate_moment, abs=bound.moment())
    if plain.chord_length > RELATIVE * bound.scale:
        assert np.abs(batch_row["normal"] - plain.normal).max() <= bound.direction()
    else:
        # Containment: the normal follows the centroid line, a difference of two centroids
        # that each carry a few ulp of the world coordinates.
        centre_distance = float(np.hypot(*(polygon_centroid(polygon_q) - polygon_centroid(polygon_p))))
        assert np.abs(batch_row["normal"] - plain.normal).max() <= 1e-15 + bound.coordinate(
            plain.centroid
        ) / max(centre_distance, bound.scale)
    if "points" not in batch_row:
        return
    midpoint_error = np.abs(batch_row["chord_midpoint"] - plain.chord_midpoint).max()
    assert midpoint_error <= bound.midpoint(plain.chord_midpoint)
    points_bound = bound.coordinate(plain.points) if len(plain.points) else 0.0
    assert_same_points(batch_row["points"], plain.points, points_bound)


def assert_agrees_with_exact(batch_row: dict, polygon_p: np.ndarray, polygon_q: np.ndarray) -> None:
    """Area, centroid, G, K and points against the rational oracle (same bounds as plain)."""
    exact = exact_overlap(polygon_p, polygon_q)
    bound = tolerance_for(polygon_p, polygon_q, [float(v) for v in exact.area_gradient])
    assert batch_row["area"] == pytest.approx(float(exact.area), abs=bound.area())
    if exact.area > 0:
        centroid = np.array([float(v) for v in exact.centroid])
        assert np.abs(batch_row["centroid"] - centroid).max() <= bound.coordinate(centroid)
    gradient = np.array([float(v) for v in exact.area_gradient])
    assert np.abs(batch_row["area_gradient"] - gradient).max() <= bound.length()
    assert batch_row["area_rate_moment"] == pytest.approx(float(exact.area_rate_moment), abs=bound.moment())
    if "points" not in batch_row:
        return
    points = np.array([[float(x), float(y)] for x, y in exact.points]).reshape(-1, 2)
    assert_same_points(batch_row["points"], points, bound.coordinate(points) if len(points) else 0.0)


# ----------------------------------------------------------------------------------------
# the degenerate catalogue of docs/model.md#degenerate-cases


TRIANGLE_UP = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3.0) / 2.0]])
TRIANGLE_DOWN = np.array(
    [[0.5, -np.sqrt(3.0) / 6.0], [1.0, np.sqrt(3.0) / 3.0], [0.0, np.sqrt(3.0) / 3.0]]
)
# Apex of a triangle poking a depth d into the unit square: overlap ≈ d²/2 = 1e-20 (× area 1).
TINY_DEPTH = np.sqrt(2e-20)
DODECAGON = ellipse_polygon(0.6, 0.4, 12, 0.3, (0.5, 0.5))

CATALOGUE = {
    # name: (P, Q, expected point count or None when no contact)
    "shared vertex (touching)": (square(0, 0, 1, 1), square(1, 1, 1, 1), None),
    "shared edge (touching)": (square(0, 0, 1, 1), square(1, 0, 1, 1), None),
    "partly shared edge (touching)": (square(0, 0, 1, 1), square(1, 0.5, 1, 1), None),
    "collinear overlapping edges": (square(0, 0, 1, 1), square(0.5, 0, 1, 0.5), 3),
    "shared edge line, Q wider than P": (square(0, 0, 1, 1), square(-0.5, 0, 2, 0.5), 4),
    "vertex on an edge, inside": (square(0, 0, 1, 1), np.array([[0.5, 0.0], [1.5, 0.5], [0.5, 1.0]]), 4),
    "vertex on an edge, crossing": (square(0, 0, 1, 1), np.array([[0.5, 1.0], [1.5, 0.25], [1.5, 1.75]]), 2),
    "identical squares": (square(0, 0, 1, 1), square(0, 0, 1, 1), 4),
    "identical dodecagons": (DODECAGON, DODECAGON.copy(), 12),
    "Q inside P": (square(0, 0, 1, 1), square(0.2, 0.3, 0.3, 0.3), 0),
    "P inside Q": (square(0.2, 0.3, 0.3, 0.3), square(0, 0, 1, 1), 0),
    "inside, touching from within": (square(0, 0, 1, 1), square(0.0, 0.3, 0.3, 0.3), 2),
    "hexagram (six crossings)": (TRIANGLE_UP, TRIANGLE_DOWN, 6),
    "tiny overlap 1e-20": (
        square(0, 0, 1, 1),
        np.array([[1.0 - TINY_DEPTH, 0.5], [2.0, 0.0], [2.0, 1.0]]),
        2,
    ),
    "triangle with dodecagon": (TRIANGLE_UP, DODECAGON, 2),
    "generic dodecagons": (DODECAGON, ellipse_polygon(0.5, 0.3, 12, 1.1, (1.2, 0.9)), 2),
}

TRANSFORMS = {
    # name: (size, offset): x → size·x + offset (offsets keep axis-aligned degeneracies exact)
    "unit": (1.0, 0.0),
    "1e-6 m": (1e-6, 0.0),
    "1e-3 m offset 1e4 m": (1e-3, 1e4),
    "1e-6 m offset 1e4 m": (1e-6, 1e4),
    "1 m offset -1e4 m": (1.0, -1e4),
}


def transformed_catalogue(size: float, offset: float):
    names, polygons_p, polygons_q, counts = [], [], [], []
    for name, (polygon_p, polygon_q, count) in CATALOGUE.items():
        polygon_p = size * polygon_p + offset
        polygon_q = size * polygon_q + offset
        if name == "tiny overlap 1e-20" and polygon_q[0, 0] >= polygon_p[1, 0]:
            count = None  # the depth 1.4e-10·size is below the ulp of the offset: touching
        names.append(name)
        polygons_p.append(polygon_p)
        polygons_q.append(polygon_q)
        counts.append(count)
    return names, polygons_p, polygons_q, counts


@pytest.mark.parametrize("with_points", [True, False], ids=["with points", "without points"])
@pytest.mark.parametrize("transform", list(TRANSFORMS))
def test_catalogue_agrees_with_plain_and_exact(transform, with_points):
    size, offset = TRANSFORMS[transform]
    names, polygons_p, polygons_q, counts = transformed_catalogue(size, offset)
    # One batch with mixed vertex counts (triangles, squares, dodecagons).
    batch = overlap_many(polygons_p, polygons_q, with_points=with_points)
    for index, name in enumerate(names):
        batch_row = row(batch, index)
        assert all(np.all(np.isfinite(value)) for value in batch_row.values()), name
        assert_agrees_with_plain(batch_row, polygons_p[index], polygons_q[index])
        assert_agrees_with_exact(batch_row, polygons_p[index], polygons_q[index])
        if counts[index] is None:
            assert batch_row["area"] == 0.0, name
        else:
            assert batch_row["area"] > 0.0, name
            if with_points:
                assert len(batch_row["points"]) == counts[index], name


def test_catalogue_one_pair_per_call_equals_batch():
    names, polygons_p, polygons_q, _ = transformed_catalogue(1.0, 0.0)
    batch = overlap_many(polygons_p, polygons_q)
    for index in range(len(names)):
        single = overlap_many([polygons_p[index]], [polygons_q[index]])
        for field in ("area", "centroid", "area_gradient", "area_rate_moment", "normal", "chord_midpoint"):
            # The padding width of a batch may change the order of a few sums: rounding only.
            np.testing.assert_allclose(getattr(single, field)[0], getattr(batch, field)[index], rtol=1e-14, atol=1e-15)


def test_identical_polygons_have_zero_gradient_and_normal():
    batch = overlap_many([DODECAGON, square(0, 0, 1, 1)], [DODECAGON.copy(), square(0, 0, 1, 1)])
    np.testing.assert_array_equal(batch.area_gradient, 0.0)
    np.testing.assert_array_equal(batch.normal, 0.0)
    np.testing.assert_array_equal(batch.chord_midpoint, 0.0)
    assert batch.area[1] == 1.0


def test_containment_normal_follows_centroid_line():
    outer = square(0, 0, 1, 1)
    inner = square(0.6, 0.1, 0.2, 0.2)
    batch = overlap_many([outer, inner], [inner, outer])
    line = polygon_centroid(inner) - polygon_centroid(outer)
    np.testing.assert_allclose(batch.normal[0], line / np.hypot(*line), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(batch.normal[1], -batch.normal[0])
    np.testing.assert_array_equal(batch.area_gradient, 0.0)
    assert batch.area[0] == pytest.approx(0.04, rel=1e-15)  # a few roundings of 0.2 × 0.2


def test_tiny_overlap_keeps_its_relative_accuracy():
    polygon_p, polygon_q, _ = CATALOGUE["tiny overlap 1e-20"]
    exact = float(exact_overlap(polygon_p, polygon_q).area)
    batch = overlap_many([polygon_p], [polygon_q])
    assert exact == pytest.approx(1e-20, rel=1e-6)
    # The crossing points carry ~1 ulp of the unit square (2e-16) against a depth of
    # 1.4e-10, i.e. ~1e-6 relative per point; the area (∝ depth²) is good to a few 1e-6.
    assert batch.area[0] == pytest.approx(exact, rel=1e-5)


def test_hexagram_points_alternate_between_the_triangles():
    batch = overlap_many([TRIANGLE_UP], [TRIANGLE_DOWN])
    points = batch.points[0, : batch.point_count[0]]
    centroid = batch.centroid[0]
    angle = np.arctan2(points[:, 1] - centroid[1], points[:, 0] - centroid[0])
    # Sorted by angle, CCW from −π: the six crossings are 60° apart (regular hexagon).
    assert np.all(np.diff(angle) > 0)
    np.testing.assert_allclose(np.diff(angle), np.pi / 3.0, atol=1e-12)  # rounding of arctan2
    assert np.all(np.isnan(batch.points[0, 6:]))


# ----------------------------------------------------------------------------------------
# random generic pairs


@pytest.mark.parametrize("with_points", [True, False], ids=["with points", "without points"])
@pytest.mark.parametrize("offset", [0.0, 1e4])
def test_random_pairs_agree_with_plain(offset, with_points):
    polygons_p, polygons_q = random_pairs(seed=11 if offset else 7, count=300, offset=offset)
    batch = overlap_many(polygons_p, polygons_q, with_points=with_points)
    assert np.count_nonzero(batch.area) > 100  # most pairs overlap, some do not
    for index in range(len(polygons_p)):
        assert_agrees_with_plain(row(batch, index), polygons_p[index], polygons_q[index])


def test_random_pairs_agree_with_shapely():
    polygons_p, polygons_q = random_pairs(seed=3, count=400, sizes=(1e-3, 10.0))
    geometry_p = [shapely.Polygon(p) for p in polygons_p]
    geometry_q = [shapely.Polygon(q) for q in polygons_q]
    batch = overlap_many(polygons_p, polygons_q)
    checked = 0
    for index, (shape_p, shape_q) in enumerate(zip(geometry_p, geometry_q)):
        scale = pair_scale(polygons_p[index], polygons_q[index])
        # GEOS loses digits at near-coincident vertices and edges (shapely #1871): keep the
        # well-separated cases, every vertex of one polygon ≥ 1e-6·s from the other outline.
        gap = min(
            min(shape_q.exterior.distance(shapely.Point(v)) for v in polygons_p[index]),
            min(shape_p.exterior.distance(shapely.Point(v)) for v in polygons_q[index]),
        )
        if gap < 1e-6 * scale:
            continue
        intersection = shape_p.intersection(shape_q)
        assert batch.area[index] == pytest.approx(intersection.area, rel=1e-10, abs=1e-10 * scale**2)
        if intersection.area > 1e-6 * scale**2:
            centroid = np.array(intersection.centroid.coords[0])
            np.testing.assert_allclose(batch.centroid[index], centroid, rtol=0, atol=1e-10 * scale)
        checked += 1
    assert checked > 300


def test_swap_is_exactly_antisymmetric():
    polygons_p, polygons_q = random_pairs(seed=5, count=200)
    names, catalogue_p, catalogue_q, _ = transformed_catalogue(1e-3, 1e4)
    polygons_p += catalogue_p
    polygons_q += catalogue_q
    forward = overlap_many(polygons_p, polygons_q)
    backward = overlap_many(polygons_q, polygons_p)
    # G and K leave shared pieces out and combine per-polygon sums commutatively: exactly
    # antisymmetric. Area and centroid take a shared (coincident) piece from P, i.e. from
    # the other polygon after the swap: equal up to the rounding of that piece.
    np.testing.assert_allclose(forward.area, backward.area, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(forward.centroid, backward.centroid, rtol=1e-15, atol=1e-18)
    np.testing.assert_array_equal(forward.area_gradient, -backward.area_gradient)
    np.testing.assert_array_equal(forward.area_rate_moment, -backward.area_rate_moment)
    np.testing.assert_array_equal(forward.normal, -backward.normal)
    np.testing.assert_array_equal(forward.chord_length, backward.chord_length)
    np.testing.assert_array_equal(forward.point_count, backward.point_count)


def test_no_contact_rows_are_all_zero():
    polygons_p = [square(0, 0, 1, 1), square(0, 0, 1, 1), square(0, 0, 1, 1), TRIANGLE_UP]
    polygons_q = [square(3, 0, 1, 1), square(1, 1, 1, 1), square(1, 0, 1, 1), TRIANGLE_UP + [1.0, 0.0]]
    batch = overlap_many(polygons_p, polygons_q)
    for field in ("area", "centroid", "area_gradient", "area_rate_moment", "chord_length", "normal", "chord_midpoint"):
        np.testing.assert_array_equal(getattr(batch, field), 0.0)
    np.testing.assert_array_equal(batch.point_count, 0)
    assert np.all(np.isnan(batch.points))
    assert batch.points.shape == (4, 8, 2)


def test_grazing_incidence_stays_finite_and_symmetric():
    # Q's lower edge crosses P's upper edge at angle 1e-9 rad: the crossing point is
    # ill-conditioned along the edges (ε·s/θ ≈ 1e-7·s) but area and centroid are not.
    polygon_p = square(0, 0, 1, 1)
    angle = 1e-9
    polygon_q = np.array([[0.2, 1.0 - 0.5 * angle], [1.8, 1.0 + 1.1 * angle], [1.8, 2.0], [0.2, 2.0]])
    forward = overlap_many([polygon_p], [polygon_q])
    backward = overlap_many([polygon_q], [polygon_p])
    exact = exact_overlap(polygon_p, polygon_q)
    assert np.all(np.isfinite(forward.centroid)) and np.all(np.isfinite(forward.points[0, :2]))
    bound = tolerance_for(polygon_p, polygon_q, forward.area_gradient[0])
    assert forward.area[0] == pytest.approx(float(exact.area), abs=bound.area())
    exact_centroid = np.array([float(v) for v in exact.centroid])
    assert np.abs(forward.centroid[0] - exact_centroid).max() <= bound.coordinate(exact_centroid)
    np.testing.assert_array_equal(forward.area_gradient, -backward.area_gradient)
    # G points from Q into P: downwards, of length ≈ the chord (a little less than 0.8).
    assert forward.normal[0] == pytest.approx([0.0, 1.0], abs=1e-6)
    assert forward.point_count[0] == 2


# ----------------------------------------------------------------------------------------
# area rate identity (independent of the plain kernel)


def test_area_rate_matches_finite_differences():
    polygons_p, polygons_q = random_pairs(seed=17, count=60, sizes=(1.0, 1.0), offset=3.0)
    batch = overlap_many(polygons_p, polygons_q)
    step = 1e-6
    turn = np.array([[np.cos(step), -np.sin(step)], [np.sin(step), np.cos(step)]])
    overlapping = np.flatnonzero(batch.area > 1e-3)
    assert overlapping.size > 20
    for index in overlapping:
        polygon_p, polygon_q = polygons_p[index], polygons_q[index]
        moved = overlap_many(
            [polygon_p] * 6,
            [
                polygon_q + [step, 0.0],
                polygon_q - [step, 0.0],
                polygon_q + [0.0, step],
                polygon_q - [0.0, step],
                polygon_q @ turn.T,  # rotation by +step about the world origin
                polygon_q @ turn,  # rotation by -step
            ],
        ).area
        # Central differences: truncation O(h^2 A''') ~ 1e-12, rounding eps*A/h ~ 1e-10.
        assert (moved[0] - moved[1]) / (2 * step) == pytest.approx(batch.area_gradient[index, 0], abs=1e-8)
        assert (moved[2] - moved[3]) / (2 * step) == pytest.approx(batch.area_gradient[index, 1], abs=1e-8)
        # Q turning about the origin: dv = z x x, so dA/dtheta = K; |x| ~ 4 scales the rounding.
        assert (moved[4] - moved[5]) / (2 * step) == pytest.approx(batch.area_rate_moment[index], abs=4e-8)


# ----------------------------------------------------------------------------------------
# API: packing, options, validation


def test_packed_polygons_pad_with_vertex_zero_and_take_columns():
    packed = PackedPolygons.from_polygons([TRIANGLE_UP, square(2, 3, 1, 1)])
    assert packed.x.shape == (4, 2) and packed.count.tolist() == [3, 4]
    assert packed.x[3, 0] == TRIANGLE_UP[0, 0] and packed.y[3, 0] == TRIANGLE_UP[0, 1]
    taken = packed.take(np.array([1, 1, 0]))
    assert taken.count.tolist() == [4, 4, 3]
    np.testing.assert_array_equal(taken.x[:, 2], packed.x[:, 0])
    np.testing.assert_allclose(packed.centroids()[1], [2.5, 3.5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(packed.centroids()[0], polygon_centroid(TRIANGLE_UP), rtol=0, atol=1e-15)


def test_packed_polygons_reject_bad_shapes():
    with pytest.raises(ValueError, match=r"polygons\[1\] must have shape \(n, 2\)"):
        PackedPolygons.from_polygons([TRIANGLE_UP, np.zeros((4, 3))])
    with pytest.raises(ValueError, match="empty"):
        PackedPolygons.from_polygons([])


def test_points_are_optional_and_do_not_change_the_rest():
    polygons_p, polygons_q = random_pairs(seed=23, count=50)
    packed_p = PackedPolygons.from_polygons(polygons_p)
    packed_q = PackedPolygons.from_polygons(polygons_q)
    lean = overlap_packed(packed_p, packed_q)
    full = overlap_packed(packed_p, packed_q, with_points=True)
    assert lean.points is None and lean.point_count is None and lean.chord_midpoint is None
    for field in ("area", "centroid", "area_gradient", "area_rate_moment", "chord_length", "normal"):
        np.testing.assert_array_equal(getattr(lean, field), getattr(full, field))
    assert full.points.shape == (50, 2 * packed_p.x.shape[0], 2) or full.points.shape == (
        50,
        2 * max(packed_p.x.shape[0], packed_q.x.shape[0]),
        2,
    )


def test_given_centroids_are_used_for_the_containment_normal():
    outer, inner = square(0, 0, 1, 1), square(0.6, 0.1, 0.2, 0.2)
    packed_p = PackedPolygons.from_polygons([outer])
    packed_q = PackedPolygons.from_polygons([inner])
    given = overlap_packed(packed_p, packed_q, p_centroid=np.array([[0.0, 0.0]]), q_centroid=np.array([[0.0, 1.0]]))
    np.testing.assert_array_equal(given.normal, [[0.0, 1.0]])


@pytest.mark.parametrize(
    "bad, message",
    [
        (square(0, 0, 1, 1)[::-1], r"polygons_q\[1\] is clockwise"),
        (np.array([[0, 0], [2, 0], [1, 0.2], [1, 2.0]]), r"polygons_q\[1\] is not convex \(reflex vertex"),
        (np.array([[0, 0], [1, 0.0]]), r"polygons_q\[1\] has fewer than 3 vertices"),
        (np.array([[0, 0], [1, np.nan], [0, 1.0]]), r"polygons_q\[1\] contains NaN or infinite"),
    ],
)
def test_overlap_many_names_the_bad_polygon(bad, message):
    with pytest.raises(ValueError, match=message):
        overlap_many([TRIANGLE_UP, TRIANGLE_UP], [TRIANGLE_UP, bad])


def test_overlap_many_names_bad_p_and_length_mismatch():
    with pytest.raises(ValueError, match=r"polygons_p\[0\] is clockwise"):
        overlap_many([TRIANGLE_UP[::-1]], [TRIANGLE_UP])
    with pytest.raises(ValueError, match="differ in length"):
        overlap_many([TRIANGLE_UP], [TRIANGLE_UP, TRIANGLE_UP])


def test_batch_of_shallow_and_deep_overlaps_agrees_with_plain():
    # 360 dodecagon pairs, most barely overlapping (short edge chains), every tenth deep:
    # the kernel clips the two groups separately (``_short_width`` splits the batch).
    rng = np.random.default_rng(29)
    polygons_p, polygons_q = [], []
    for index in range(360):
        polygon_p = ellipse_polygon(rng.uniform(0.8, 1.2), rng.uniform(0.5, 0.8), 12, rng.uniform(0, 6.3), (0, 0))
        shape_q = ellipse_polygon(rng.uniform(0.8, 1.2), rng.uniform(0.5, 0.8), 12, rng.uniform(0, 6.3), (0, 0))
        direction = rng.normal(size=2)
        direction /= np.hypot(*direction)
        # Support distances along the direction: touching at their sum, shallow just below.
        touching = (polygon_p @ direction).max() - (shape_q @ direction).min()
        depth = 0.8 if index % 10 == 0 else rng.uniform(0.005, 0.03)
        polygons_p.append(polygon_p)
        polygons_q.append(shape_q + (touching - depth * touching) * direction)
    packed_p = PackedPolygons.from_polygons(polygons_p)
    packed_q = PackedPolygons.from_polygons(polygons_q)
    chains = overlap_batch._front_chains(packed_p, packed_q, overlap_batch._frame(packed_p, packed_q))
    assert overlap_batch._short_width(np.maximum(chains.p_length, chains.q_length)) is not None
    batch = overlap_many(polygons_p, polygons_q)
    # Overlapping support slabs do not always mean overlapping polygons: ~160 of 360 touch.
    assert np.count_nonzero(batch.area) > 120
    assert np.all(batch.area[::10] > 0.0)
    for index in range(len(polygons_p)):
        assert_agrees_with_plain(row(batch, index), polygons_p[index], polygons_q[index])


def test_empty_batch_and_mismatched_batches():
    packed = PackedPolygons.from_polygons([TRIANGLE_UP, square(0, 0, 1, 1)])
    empty = overlap_packed(packed.take(np.array([], dtype=np.int64)), packed.take(np.array([], dtype=np.int64)), with_points=True)
    assert empty.area.shape == (0,) and empty.normal.shape == (0, 2) and empty.points.shape == (0, 8, 2)
    with pytest.raises(ValueError, match="different numbers of polygons"):
        overlap_packed(packed, packed.take(np.array([0])))


def grid_configuration(rng, index, hexagon):
    """Pair ``index`` of the exact grid degeneracies: shared, collinear, reflected, mirrored,
    identical and triangle-on-grid placements of a unit square or ``hexagon``."""
    polygon_p = square(0, 0, 1, 1) if index % 2 else hexagon
    variant = index // 2 % 6
    if variant == 0:
        polygon_q = polygon_p + rng.integers(-2, 3, 2) * 0.5
    elif variant == 1:
        polygon_q = polygon_p * 0.5 + rng.integers(0, 3, 2) * 0.25
    elif variant == 2:
        polygon_q = -polygon_p + rng.integers(0, 4, 2) * 0.5
    elif variant == 3:
        polygon_q = polygon_p[::-1] * [1, -1] + [0, rng.integers(0, 3)]
    elif variant == 4:
        polygon_q = polygon_p.copy()
    else:
        polygon_q = np.array([[0.5, 0], [1.5, 0.5], [0.5, 1]]) * rng.integers(1, 3) + rng.integers(-1, 2, 2) * 0.5
    return polygon_p, polygon_q


def test_grid_polygons_with_exact_degeneracies_agree_with_plain_and_exact():
    # Polygons on a grid of quarters, scaled by powers of two and offset by 1e4 m, so that
    # every coordinate is exact: shifted, scaled, reflected, mirrored and identical copies
    # give exact shared vertices and edges, collinear overlaps, vertices on edges and
    # containment in every combination, in one batch.
    rng = np.random.default_rng(123)
    hexagon = np.array([[0, 0], [2, 0], [3, 1], [2, 2], [0, 2], [-1, 1]], dtype=float)
    polygons_p, polygons_q = [], []
    for index in range(240):
        size = 2.0 ** rng.integers(-20, 1)  # 1e-6 … 1 m; size/4 ≥ 2.4e-7 ≫ ulp(1e4) = 1.8e-12
        offset = rng.choice([0.0, 1e4])
        polygon_p, polygon_q = grid_configuration(rng, index, hexagon)
        polygons_p.append(polygon_p * size + offset)
        polygons_q.append(polygon_q * size + offset)
    batch = overlap_many(polygons_p, polygons_q)
    assert np.count_nonzero(batch.area) > 150
    for index in range(len(polygons_p)):
        assert_agrees_with_plain(row(batch, index), polygons_p[index], polygons_q[index])
        assert_agrees_with_exact(row(batch, index), polygons_p[index], polygons_q[index])


def test_nearly_parallel_edges_keep_area_and_centroid():
    # The grid configurations again, but Q turned by 1e-12 … 1e-6 rad about its centre and
    # sizes/offsets that round the coordinates: shared and collinear edges become edges
    # crossing at grazing angles, whose crossing points are ill-conditioned (ε·s/θ along the
    # edges, up to a whole edge), while area and centroid stay well-conditioned.
    rng = np.random.default_rng(1)
    hexagon = np.array([[0, 0], [2, 0], [3, 1], [2, 2], [0, 2], [-1, 1]], dtype=float)
    polygons_p, polygons_q = [], []
    for index in range(300):
        size = 10 ** rng.uniform(-6, 0)
        offset = rng.choice([0.0, 1e4, -3e3])
        polygon_p, polygon_q = grid_configuration(rng, index, hexagon)
        angle = rng.choice([1e-12, 1e-9, 1e-6])
        turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        centre = polygon_q.mean(axis=0)
        polygons_p.append(polygon_p * size + offset)
        polygons_q.append(((polygon_q - centre) @ turn.T + centre) * size + offset)
    batch = overlap_many(polygons_p, polygons_q)
    forward_gradient = batch.area_gradient
    backward = overlap_many(polygons_q, polygons_p)
    np.testing.assert_array_equal(forward_gradient, -backward.area_gradient)
    for index in range(len(polygons_p)):
        exact = exact_overlap(polygons_p[index], polygons_q[index])
        bound = tolerance_for(polygons_p[index], polygons_q[index], [0.0, 0.0])
        assert batch.area[index] == pytest.approx(float(exact.area), abs=bound.area())
        if exact.area > 1e-6 * bound.scale**2:
            # The first moment is good to 1e-12·s³; divided by A it bounds the centroid.
            centroid = np.array([float(v) for v in exact.centroid])
            centroid_bound = bound.coordinate(centroid) + RELATIVE * bound.scale**3 / float(exact.area)
            assert np.abs(batch.centroid[index] - centroid).max() <= centroid_bound


def _dodecagon_pairs(count, seed=5):
    generator = np.random.default_rng(seed)
    theta = 2.0 * np.pi * np.arange(12) / 12.0
    polygons_p, polygons_q = [], []
    for _ in range(count):
        a, b = generator.uniform(0.5, 1.5, 2)
        shape = np.stack([a * np.cos(theta), b * np.sin(theta)], axis=1)
        polygons_p.append(shape + generator.uniform(-1.0, 1.0, 2))
        polygons_q.append(0.9 * shape + generator.uniform(-1.0, 1.0, 2))
    return polygons_p, polygons_q


def test_overlap_many_with_equal_vertex_counts_equals_the_packed_kernel():
    # The array path (one validation and packing for all polygons) gives exactly the kernel's
    # result on the same polygons packed one by one; so does an (B, n, 2) array argument.
    polygons_p, polygons_q = _dodecagon_pairs(40)
    expected = overlap_packed(PackedPolygons.from_polygons(polygons_p), PackedPolygons.from_polygons(polygons_q),
                              with_points=True)
    assert expected.area.max() > 0.0 and (expected.area == 0.0).any()
    for batch in (overlap_many(polygons_p, polygons_q), overlap_many(np.array(polygons_p), np.array(polygons_q))):
        for field in ("area", "centroid", "area_gradient", "area_rate_moment", "normal", "chord_length",
                      "chord_midpoint", "point_count", "points"):
            np.testing.assert_array_equal(getattr(batch, field), getattr(expected, field), err_msg=field)


def test_overlap_many_without_points_leaves_them_out():
    # without points the fields come from the compiled one-pair overlap (numba installed):
    # the same overlaps as the vectorised kernel within the overlap tolerances
    polygons_p, polygons_q = _dodecagon_pairs(40)
    with_points = overlap_many(polygons_p, polygons_q)
    without = overlap_many(polygons_p, polygons_q, with_points=False)
    assert without.points is None and without.point_count is None and without.chord_midpoint is None
    assert with_points.area.max() > 0.0 and (with_points.area == 0.0).any()
    for index in range(len(polygons_p)):
        assert_agrees_with_plain(row(without, index), polygons_p[index], polygons_q[index])
        np.testing.assert_array_equal(without.area[index] > 0.0, with_points.area[index] > 0.0)


@pytest.mark.parametrize("ragged", [False, True])
def test_overlap_many_names_the_first_invalid_polygon(ragged):
    polygons_p, polygons_q = _dodecagon_pairs(6)
    polygons_q[4] = polygons_q[4][::-1]
    polygons_q[5] = polygons_q[5][::-1]
    if ragged:
        polygons_q[0] = square(0, 0, 1, 1)
    with pytest.raises(ValueError, match=r"^polygons_q\[4\] is clockwise"):
        overlap_many(polygons_p, polygons_q)
