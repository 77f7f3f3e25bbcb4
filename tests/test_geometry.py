"""Polygon area, centroid, second moment, winding, convexity and input validation."""

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from refdem.geometry import (
    is_convex,
    is_counter_clockwise,
    polygon_centroid,
    polygon_second_moment,
    signed_area,
    validate_convex_polygon,
    validate_convex_polygons,
)
from conftest import convex_polygons

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _triangle_integrals():
    """Symbolic ∫ dA, ∫ x dA, ∫ y dA, ∫ (x² + y²) dA over the triangle (0, b, c).

    Integrated over the reference triangle through the affine map x = u b + v c (Jacobian
    b × c, signed), independently of any closed formula.
    """
    bx, by, cx, cy, u, v = sympy.symbols("b_x b_y c_x c_y u v", real=True)
    x = u * bx + v * cx
    y = u * by + v * cy
    jacobian = bx * cy - by * cx

    def integrate(function):
        return sympy.integrate(sympy.integrate(function * jacobian, (v, 0, 1 - u)), (u, 0, 1))

    integrals = [integrate(sympy.Integer(1)), integrate(x), integrate(y), integrate(x**2 + y**2)]
    return (bx, by, cx, cy), integrals


TRIANGLE_SYMBOLS, TRIANGLE_INTEGRALS = _triangle_integrals()


def test_sympy_second_moment_formula_matches_integral():
    bx, by, cx, cy = TRIANGLE_SYMBOLS
    cross = bx * cy - cx * by
    closed_form = cross * (bx**2 + bx * cx + cx**2 + by**2 + by * cy + cy**2) / 12
    assert sympy.simplify(TRIANGLE_INTEGRALS[3] - closed_form) == 0


def test_sympy_centroid_formula_matches_integral():
    bx, by, cx, cy = TRIANGLE_SYMBOLS
    cross = bx * cy - cx * by
    assert sympy.simplify(TRIANGLE_INTEGRALS[0] - cross / 2) == 0
    # the first moment of the fan triangle (0, b, c) is (b + c)(b × c)/6
    assert sympy.simplify(TRIANGLE_INTEGRALS[1] - (bx + cx) * cross / 6) == 0
    assert sympy.simplify(TRIANGLE_INTEGRALS[2] - (by + cy) * cross / 6) == 0


def _exact_fan_integrals(polygon, about):
    """Exact integrals of a polygon about ``about`` by summing the symbolic triangle results."""
    about = [Fraction(float(value)) for value in about]
    relative = [(Fraction(float(x)) - about[0], Fraction(float(y)) - about[1]) for x, y in polygon]
    totals = [Fraction(0)] * 4
    for (bx, by), (cx, cy) in zip(relative, relative[1:] + relative[:1]):
        substitution = dict(zip(TRIANGLE_SYMBOLS, (bx, by, cx, cy)))
        for index, integral in enumerate(TRIANGLE_INTEGRALS):
            totals[index] += Fraction(str(integral.subs(substitution)))
    return totals


@settings(max_examples=30, deadline=None)
@given(convex_polygons())
def test_area_centroid_second_moment_match_exact_integrals(polygon):
    origin = polygon[0]
    area, moment_x, moment_y, polar = _exact_fan_integrals(polygon, origin)
    exact_centroid = np.array([float(moment_x / area), float(moment_y / area)]) + origin
    size = np.ptp(polygon, axis=0).max()
    # rounding: a few ε per term of sums of ≤ 16 terms of magnitude size² (size⁴ for J)
    assert abs(signed_area(polygon) - float(area)) <= 1e-13 * size**2
    assert np.allclose(polygon_centroid(polygon), exact_centroid, rtol=0, atol=1e-13 * size)
    assert abs(polygon_second_moment(polygon, about=origin) - float(polar)) <= 1e-13 * size**4
    # parallel-axis theorem: J_about(origin) = J_centroid + A |origin − C|²
    offset_squared = float(((exact_centroid - origin) ** 2).sum())
    assert abs(
        polygon_second_moment(polygon) + float(area) * offset_squared - float(polar)
    ) <= 1e-12 * size**4  # J_centroid is a difference of terms ~size⁴: 1e-12 leaves margin


def test_rectangle_known_values():
    width, height = 3.0, 0.5
    rectangle = np.array([[0, 0], [width, 0], [width, height], [0, height]]) + [1e4, -2e4]
    # exact values are representable; the shift by the first vertex is exact (Sterbenz)
    assert signed_area(rectangle) == width * height
    assert np.allclose(polygon_centroid(rectangle), [1e4 + 1.5, -2e4 + 0.25], rtol=0, atol=1e-12)
    # J = A (w² + h²)/12 about the centroid; relative rounding of a few ε
    expected = width * height * (width**2 + height**2) / 12
    assert polygon_second_moment(rectangle) == pytest.approx(expected, rel=1e-14)


def test_orientation():
    assert signed_area(UNIT_SQUARE) == 1.0
    assert signed_area(UNIT_SQUARE[::-1]) == -1.0
    assert is_counter_clockwise(UNIT_SQUARE)
    assert not is_counter_clockwise(UNIT_SQUARE[::-1])
    assert polygon_second_moment(UNIT_SQUARE[::-1]) == pytest.approx(-1.0 / 6.0, rel=1e-15)


def test_convexity():
    hexagon = np.array([[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 7)[:-1]])
    with_collinear_vertex = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    l_shape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    pentagram = np.array(
        [[np.cos(a), np.sin(a)] for a in np.pi / 2 + 2 * np.pi / 5 * np.array([0, 2, 4, 1, 3])]
    )
    doubling_back = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert is_convex(hexagon)
    assert is_convex(hexagon[::-1])
    assert is_convex(with_collinear_vertex)
    assert not is_convex(l_shape)
    assert not is_convex(pentagram)
    assert not is_convex(doubling_back)
    assert not is_convex(UNIT_SQUARE[:2])


def test_validate_returns_float_copy():
    integer_square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    validated = validate_convex_polygon(integer_square, "polygon P")
    assert validated.dtype == np.float64
    assert validated.shape == (4, 2)
    source = UNIT_SQUARE.copy()
    validate_convex_polygon(source)[0, 0] = 7.0
    assert source[0, 0] == 0.0


@pytest.mark.parametrize(
    "vertices, message",
    [
        ([[0.0, 0.0], [1.0, 0.0]], "polygon Q has fewer than 3 vertices"),
        ([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]], "polygon Q contains NaN or infinite"),
        ([[0.0, 0.0], [np.inf, 0.0], [0.0, 1.0]], "polygon Q contains NaN or infinite"),
        (UNIT_SQUARE[::-1], "polygon Q is clockwise"),
        ([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], r"polygon Q is not convex \(reflex vertex 3\)"),
        ([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "polygon Q has a repeated vertex 2"),
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]], "polygon Q has a repeated vertex 0"),
        ([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], "polygon Q has zero area"),
        ([0.0, 1.0, 2.0], r"polygon Q must be an \(n, 2\) array"),
        ([[0.0, 0.0], [1.0], [0.0, 1.0]], r"polygon Q must be an \(n, 2\) array of numbers"),
        ([["a", "b"], [1.0, 0.0], [0.0, 1.0]], r"polygon Q must be an \(n, 2\) array of numbers"),
        ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], r"polygon Q must be an \(n, 2\) array"),
    ],
)
def test_validate_rejects_bad_input(vertices, message):
    with pytest.raises(ValueError, match=message):
        validate_convex_polygon(vertices, "polygon Q")


def test_validate_names_star_polygon_as_not_convex():
    pentagram = np.array(
        [[np.cos(a), np.sin(a)] for a in np.pi / 2 + 2 * np.pi / 5 * np.array([0, 2, 4, 1, 3])]
    )
    with pytest.raises(ValueError, match=r"polygon P is not convex \(reflex vertex \d\)"):
        validate_convex_polygon(pentagram, "polygon P")


def test_centroid_of_degenerate_polygon_raises():
    with pytest.raises(ValueError, match="zero area"):
        polygon_centroid([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])


def _defective(polygon, defect, generator):
    """``polygon`` (n, 2) with one defect of the kinds validate_convex_polygon names."""
    polygon = polygon.copy()
    index = int(generator.integers(len(polygon)))
    if defect == "clockwise":
        return polygon[::-1].copy()
    if defect == "repeated":
        polygon[index] = polygon[index - 1]
    elif defect == "non_finite":
        polygon[index, int(generator.integers(2))] = [np.nan, np.inf, -np.inf][int(generator.integers(3))]
    elif defect == "reflex":
        centre = polygon.mean(axis=0)
        polygon[index] = centre + 0.2 * (polygon[index] - centre)
    elif defect == "collinear":
        polygon[:, 1] = 0.0
    elif defect == "star" and len(polygon) % 2 == 1 and len(polygon) >= 5:
        polygon = polygon[np.r_[0:len(polygon):2, 1:len(polygon):2]]
    return polygon


DEFECTS = ("none", "clockwise", "repeated", "non_finite", "reflex", "collinear", "star")


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 13), st.integers(1, 12))
def test_batch_validation_names_the_first_invalid_polygon_as_one_by_one(seed, vertex_count, count):
    # validate_convex_polygons on (n, B) arrays gives the message validate_convex_polygon
    # gives for the first polygon it rejects, and passes exactly when every polygon passes.
    generator = np.random.default_rng(seed)
    polygons = []
    for _ in range(count):
        angles = np.sort(generator.uniform(0.0, 2.0 * np.pi, vertex_count))
        regular = np.stack([np.cos(angles), np.sin(angles)], axis=1) * generator.uniform(1e-3, 10.0)
        defect = DEFECTS[int(generator.integers(len(DEFECTS)))] if generator.random() < 0.3 else "none"
        polygons.append(_defective(regular + generator.uniform(-1e3, 1e3, 2), defect, generator))
    expected = None
    for index, polygon in enumerate(polygons):
        try:
            validate_convex_polygon(polygon, f"polygons[{index}]")
        except ValueError as error:
            expected = str(error)
            break
    stacked = np.array(polygons)
    try:
        validate_convex_polygons(np.ascontiguousarray(stacked[:, :, 0].T), np.ascontiguousarray(stacked[:, :, 1].T),
                                 lambda index: f"polygons[{index}]")
        message = None
    except ValueError as error:
        message = str(error)
    assert message == expected
