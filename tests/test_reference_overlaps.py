"""The high-precision overlap reference set (verification/reference/overlaps.json).

(a) the stored data agree with its recipe (make_overlaps.py) and with theory;
(b) the plain kernel ``refdem.geometry.overlap`` and the vectorised kernel
    ``refdem.overlap_batch.overlap_many`` reproduce every case within the tolerances documented in
    verification/reference/README.md ("How to compare").
"""

from __future__ import annotations

import json
import random
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
import shapely

from refdem.geometry import overlap
from refdem.overlap_batch import overlap_many
from refdem.verification.reference import make_overlaps

REFERENCE = json.loads(make_overlaps.OUTPUT_PATH.read_text(encoding="utf-8"))
CASES = REFERENCE["cases"]
CASES_BY_ID = {case["id"]: case for case in CASES}
CASE_IDS = [case["id"] for case in CASES]
SAMPLE_IDS = random.Random(7).sample(CASE_IDS, 10)
CONTACT_SAMPLE_IDS = [
    "catalogue-collinear-rectangles", "catalogue-identical-dodecagons",
    "catalogue-internal-shared-edge", "catalogue-hexagram", "catalogue-offset-dodecagons",
    "dodecagon-004", "random-010",
]

RECIPE_RELATIVE_TOLERANCE = mp.mpf("1e-25")
# The recipe is exact for rational fields and 60-digit for L and n, the strings carry 40
# digits: 1e-25 (the required ≥ 25 digits) is far above both rounding levels.

KERNEL_RELATIVE_TOLERANCE = 1e-12
# Conventions: the float kernels must agree with each other (and the reference) to 1e-12
# relative to the polygon scale s; rounding in a well-conditioned float64 kernel is ~1e-15.

CROSSING_CONDITION_ALLOWANCE = 100.0
# A crossing point of two edges at angle θ moves by δ/|sin θ| when a line moves by δ
# (δ ≈ 4 ulp·s ≈ 1e-15 s): tolerances on crossing-dependent fields grow ∝ κ = 1/|sin θ|
# once κ exceeds 100, i.e. 1e-14·κ·s, a factor ~10 above the expected rounding.


def _points(case, key="decimal"):
    return case[key]["points"]


def _as_mpf(values):
    if isinstance(values, list):
        return [_as_mpf(value) for value in values]
    return mp.mpf(values)


def _field_scales(case):
    """Scale of each field for relative comparisons: s², s, s + R, s(s + R), 1."""
    scale = mp.mpf(case["scale"])
    position = scale + mp.mpf(case["max_abs_coordinate"])
    return {"area": scale * scale, "centroid": position, "area_gradient": scale,
            "area_rate_moment": scale * position, "chord_length": scale, "normal": mp.mpf(1),
            "points": position, "chord_midpoint": position}


def _assert_close_decimal(name, stored, recomputed, tolerance):
    if isinstance(stored, list):
        assert len(stored) == len(recomputed), f"{name}: lengths differ"
        for index, (a, b) in enumerate(zip(stored, recomputed)):
            _assert_close_decimal(f"{name}[{index}]", a, b, tolerance)
        return
    difference = abs(mp.mpf(stored) - mp.mpf(recomputed))
    assert difference <= tolerance, f"{name}: stored {stored} vs recomputed {recomputed}"


# --------------------------------------------------------------------------------------
# (a) the data and its recipe


@pytest.mark.parametrize("case_id", SAMPLE_IDS)
def test_recipe_regenerates_stored_case(case_id):
    case = CASES_BY_ID[case_id]
    polygon_p = make_overlaps.polygon_from_hex(case["P_hex"])
    polygon_q = make_overlaps.polygon_from_hex(case["Q_hex"])
    assert [list(v) for v in polygon_p] == case["P"] and [list(v) for v in polygon_q] == case["Q"]
    regenerated = make_overlaps.case_record(case["id"], case["category"], case["description"],
                                            polygon_p, polygon_q, case["swapped_from"])
    for key in ("contact", "point_count", "coincident_edge_count", "gradient_is_zero",
                "scale", "max_abs_coordinate", "float64"):
        assert regenerated[key] == case[key], key
    scales = _field_scales(case)
    for name, stored in case["decimal"].items():
        _assert_close_decimal(name, stored, regenerated["decimal"][name],
                              RECIPE_RELATIVE_TOLERANCE * scales[name])


@pytest.mark.parametrize("case_id", CONTACT_SAMPLE_IDS)
def test_gradient_and_moment_match_exact_central_differences(case_id):
    case = CASES_BY_ID[case_id]
    derivatives = make_overlaps.finite_difference_derivatives(
        make_overlaps.polygon_from_hex(case["P_hex"]), make_overlaps.polygon_from_hex(case["Q_hex"]))
    scales = _field_scales(case)
    # Central differences in exact arithmetic with step 2⁻¹⁰⁰ s: the only error is the
    # O(step) kink term (coincident edges) and O(θ²) for the rotation, ~1e-30 relative.
    _assert_close_decimal("area_gradient", case["decimal"]["area_gradient"],
                          [mp.mpf(c.numerator) / c.denominator for c in derivatives.area_gradient],
                          RECIPE_RELATIVE_TOLERANCE * scales["area_gradient"])
    _assert_close_decimal("area_rate_moment", case["decimal"]["area_rate_moment"],
                          derivatives.area_rate_moment,
                          RECIPE_RELATIVE_TOLERANCE * scales["area_rate_moment"])


def _exact_area(vertices):
    polygon = [(Fraction(x), Fraction(y)) for x, y in vertices]
    count = len(polygon)
    return sum(polygon[k][0] * polygon[(k + 1) % count][1]
               - polygon[k][1] * polygon[(k + 1) % count][0] for k in range(count)) / 2


def test_reference_set_covers_the_catalogue():
    assert len(CASES) >= 200
    categories = {case["category"] for case in CASES}
    assert {"random", "dodecagon", "touching", "collinear", "vertex-on-edge", "identical",
            "containment", "multi-crossing", "tiny", "offset", "size", "grazing"} <= categories
    assert CASES_BY_ID["catalogue-hexagram"]["point_count"] == 6  # two triangles, star of David
    assert CASES_BY_ID["catalogue-octagram"]["point_count"] == 8
    assert all(not case["contact"] for case in CASES if case["category"] == "touching")


@pytest.mark.parametrize("case_id", [case["id"] for case in CASES if case["swapped_from"]])
def test_swapped_cases_are_antisymmetric(case_id):
    swapped = CASES_BY_ID[case_id]["decimal"]
    original = CASES_BY_ID[CASES_BY_ID[case_id]["swapped_from"]]["decimal"]
    # Exact theory: A, F, points and m are symmetric in P ↔ Q, G, K, n antisymmetric;
    # the recipe computes both orders independently, so equality is to the last digit.
    assert swapped["area"] == original["area"]
    assert swapped["centroid"] == original["centroid"]
    assert sorted(swapped["points"]) == sorted(original["points"])
    assert swapped["chord_midpoint"] == original["chord_midpoint"]
    assert _as_mpf(swapped["area_gradient"]) == [-g for g in _as_mpf(original["area_gradient"])]
    assert mp.mpf(swapped["area_rate_moment"]) == -mp.mpf(original["area_rate_moment"])
    assert _as_mpf(swapped["normal"]) == [-n for n in _as_mpf(original["normal"])]


@pytest.mark.parametrize("case_id", [case["id"] for case in CASES if case["contact"]])
def test_reference_satisfies_geometric_identities(case_id):
    case = CASES_BY_ID[case_id]
    decimal = case["decimal"]
    scale = mp.mpf(case["scale"])
    gradient = _as_mpf(decimal["area_gradient"])
    normal = _as_mpf(decimal["normal"])
    length = mp.mpf(decimal["chord_length"])
    # 40-digit strings: identities hold to ~1e-39 relative; 1e-35 leaves room for the
    # rounding of the stored operands.
    identity_tolerance = mp.mpf("1e-35")
    if not case["gradient_is_zero"]:
        assert abs(mp.norm(normal) - 1) <= identity_tolerance
        for axis in range(2):
            assert abs(gradient[axis] + length * normal[axis]) <= identity_tolerance * scale
    area = mp.mpf(decimal["area"])
    area_p, area_q = _exact_area(case["P"]), _exact_area(case["Q"])
    assert area <= min(area_p, area_q) * (1 + identity_tolerance)
    if case["category"] == "identical":
        assert abs(area - mp.mpf(area_p.numerator) / area_p.denominator) <= identity_tolerance * area
        assert gradient == [0, 0] and normal == [0, 0]
        assert case["point_count"] == len(case["P"])
    if case["category"] == "tiny":
        # built to overlap 1e-20 of one polygon's area, by bisection to within 5 %
        assert any(0.9e-20 <= area / polygon_area <= 1.1e-20 for polygon_area in (area_p, area_q))


@pytest.mark.parametrize("case_id", [case["id"] for case in CASES
                                     if case["category"] in ("random", "dodecagon")])
def test_reference_area_and_centroid_agree_with_shapely(case_id):
    case = CASES_BY_ID[case_id]
    overlap = shapely.Polygon(case["P"]).intersection(shapely.Polygon(case["Q"]))
    scale = case["scale"]
    # GEOS works in float64 on world coordinates: with offsets up to 2e4 m its rounding
    # is ~1e-16·(s + R)·s; the random and dodecagon cases keep every vertex–edge distance
    # above 1e-11 s (guard band), so GEOS' known failure on near-coincident edges cannot occur.
    position_tolerance = 1e-9 * scale + 64 * np.spacing(case["max_abs_coordinate"])
    assert abs(overlap.area - case["float64"]["area"]) <= 1e-10 * scale**2 + (
        position_tolerance * scale)
    if case["contact"]:
        centroid = overlap.centroid
        assert abs(centroid.x - case["float64"]["centroid"][0]) <= position_tolerance
        assert abs(centroid.y - case["float64"]["centroid"][1]) <= position_tolerance


@pytest.mark.parametrize("vertices, message", [
    ([(0.0, 0.0), (1.0, 0.0)], "fewer than 3 vertices"),
    ([(0.0, 0.0), (0.0, 1.0), (1.0, 0.0)], "clockwise"),
    ([(0.0, 0.0), (2.0, 0.0), (1.0, 0.2), (1.0, 1.0)], "not convex (reflex vertex 2)"),
    ([(0.0, 0.0), (1.0, float("nan")), (0.0, 1.0)], "NaN or infinite"),
])
def test_recipe_rejects_bad_polygons(vertices, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        make_overlaps.reference_overlap([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], vertices)


@pytest.mark.slow
def test_script_reproduces_the_file_byte_for_byte():
    text = make_overlaps.serialise(make_overlaps.build_reference_set())
    assert text == make_overlaps.OUTPUT_PATH.read_text(encoding="utf-8")


# --------------------------------------------------------------------------------------
# (b) the float64 kernels against the reference


def _polygon_centroid(vertices):
    polygon = np.asarray(vertices) - vertices[0]
    following = np.roll(polygon, -1, axis=0)
    cross = polygon[:, 0] * following[:, 1] - polygon[:, 1] * following[:, 0]
    return vertices[0] + ((polygon + following) * cross[:, None]).sum(axis=0) / (3 * cross.sum())


def _tolerances(case):
    """Absolute tolerances per field (README, "How to compare")."""
    scale = case["scale"]
    reach = case["max_abs_coordinate"]
    conditioning = max(1.0, case["crossing_condition"] / CROSSING_CONDITION_ALLOWANCE)
    vector = KERNEL_RELATIVE_TOLERANCE * scale * conditioning
    # A world position cannot be closer than half an ulp of the coordinates to the exact
    # value; a kernel that works relative to a reference point rounds once more on return.
    position = vector + np.spacing(reach)
    tolerances = {
        # moving one line by δ changes A by at most δ × (edge length), no κ amplification
        "area": KERNEL_RELATIVE_TOLERANCE * scale**2,
        "centroid": position,
        "area_gradient": vector,
        "chord_length": vector,
        # K = Σ m × R₋₉₀ d in world coordinates: |m| ≤ reach + s
        "area_rate_moment": vector * (scale + reach),
        "points": position,
    }
    length = case["float64"]["chord_length"]
    if length > 0:
        # |δ(G/|G|)| ≤ 2|δG|/|G|; 1e-9 where that is smaller (the absolute bound)
        tolerances["normal"] = max(1e-9, 2 * vector / length)
        single_chord = case["point_count"] == 2 and case["coincident_edge_count"] == 0
        # with one chord m = (s1 + s2)/2 exactly; otherwise m depends on K/|G| and input
        # rounding is amplified by s/|G|
        tolerances["chord_midpoint"] = position * (1.0 if single_chord else max(1.0, scale / length))
    else:
        offset = np.linalg.norm(_polygon_centroid(np.asarray(case["Q"]))
                                - _polygon_centroid(np.asarray(case["P"])))
        tolerances["normal"] = 1e-9 if offset == 0 else max(1e-9, 2 * position / offset)
        tolerances["chord_midpoint"] = position
    return tolerances


def _assert_points_match(case, points, tolerance):
    reference = np.asarray(case["float64"]["points"], dtype=float).reshape(-1, 2)
    assert points.shape == reference.shape, (
        f"{case['id']}: {len(points)} intersection points, reference has {len(reference)}")
    if len(reference) == 0:
        return
    centroid = np.asarray(case["float64"]["centroid"])
    errors = [np.abs(np.roll(points, -shift, axis=0) - reference).max()
              for shift in range(len(reference))]
    best_shift = int(np.argmin(errors))
    assert errors[best_shift] <= tolerance, (
        f"{case['id']}: points differ by {errors[best_shift]:.3g} > {tolerance:.3g}")
    if best_shift != 0:
        # allowed only when a point sits on the sort's branch cut (angle ±π about F)
        on_cut = (np.abs(reference[:, 1] - centroid[1]) <= tolerance) & (reference[:, 0] < centroid[0])
        assert on_cut.any(), f"{case['id']}: points not sorted by angle from −π"


def _assert_matches_reference(case, result):
    """Compare a kernel result (dict of arrays) with a reference case."""
    expected = case["float64"]
    if not case["contact"]:
        # conventions: touching or disjoint → exactly zero fields, no points
        assert result["area"] == 0.0
        for name in ("centroid", "area_gradient", "normal", "chord_midpoint"):
            assert np.all(np.asarray(result[name]) == 0.0), name
        assert result["area_rate_moment"] == 0.0 and result["chord_length"] == 0.0
        assert len(result["points"]) == 0
        return
    tolerances = _tolerances(case)
    for name in ("area", "centroid", "area_gradient", "area_rate_moment", "chord_length",
                 "normal", "chord_midpoint"):
        error = np.abs(np.asarray(result[name], dtype=float) - np.asarray(expected[name])).max()
        assert error <= tolerances[name], (
            f"{case['id']}: {name} = {result[name]!r}, reference {expected[name]!r} "
            f"(error {error:.3g} > {tolerances[name]:.3g})")
    _assert_points_match(case, np.asarray(result["points"], dtype=float).reshape(-1, 2),
                         tolerances["points"])


FIELDS = ("area", "centroid", "area_gradient", "area_rate_moment", "chord_length", "normal",
          "points", "chord_midpoint")


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_plain_overlap_matches_reference(case_id):
    case = CASES_BY_ID[case_id]
    result = overlap(np.asarray(case["P"]), np.asarray(case["Q"]))
    _assert_matches_reference(case, {name: getattr(result, name) for name in FIELDS})


@pytest.fixture(scope="module")
def vectorised_batch():
    return overlap_many([np.asarray(case["P"]) for case in CASES],
                        [np.asarray(case["Q"]) for case in CASES])


@pytest.mark.parametrize("case_index", range(len(CASES)), ids=CASE_IDS)
def test_vectorised_overlap_matches_reference(vectorised_batch, case_index):
    batch = vectorised_batch
    count = int(batch.point_count[case_index])
    result = {name: getattr(batch, name)[case_index] for name in FIELDS if name != "points"}
    result["points"] = batch.points[case_index, :count]
    assert np.all(np.isnan(batch.points[case_index, count:])), "padding past point_count is not NaN"
    _assert_matches_reference(CASES[case_index], result)
