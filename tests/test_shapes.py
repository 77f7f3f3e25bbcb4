"""Tests of refdem.shapes: eqs. 6–7, dodecagons in ellipses, constricted clusters (docs/model.md#particle-shapes)."""

import math

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from refdem.shapes import (
    BASE_RADIUS,
    CONSTRICTIONS,
    ELONGATIONS,
    HALVES_CONVEX_LIMIT,
    constricted_monomers,
    constricted_outline,
    dodecagon,
    paper_half_axes,
    paper_random_draws,
    rectangle,
    regular_polygon,
)

half_axis = st.floats(min_value=1e-6, max_value=1.0)
constriction_below_one = st.floats(min_value=0.0, max_value=0.999)


def turn_cross_products(polygon):
    """(v_k − v_{k−1}) × (v_{k+1} − v_k) at every vertex k (z-component); > 0: left turn."""
    incoming = polygon - np.roll(polygon, 1, axis=0)
    outgoing = np.roll(polygon, -1, axis=0) - polygon
    return incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0]


def shoelace_area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# ----------------------------------------------------------------------------- eqs. 6–7


def test_random_draws_use_one_generator_in_fixed_order():
    draws = paper_random_draws(50, seed=7)
    reference = np.random.default_rng(7).uniform(size=150)
    np.testing.assert_array_equal(draws.rand_a, reference[:50])
    np.testing.assert_array_equal(draws.rand_b, reference[50:100])
    np.testing.assert_array_equal(draws.orientation, 2.0 * math.pi * reference[100:])


def test_random_draws_are_reproducible_and_in_range():
    first = paper_random_draws(1400, seed=1)
    second = paper_random_draws(1400, seed=1)
    for name in ("rand_a", "rand_b", "orientation"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))
    assert np.all((first.rand_a >= 0.0) & (first.rand_a < 1.0))
    assert np.all((first.orientation >= 0.0) & (first.orientation < 2.0 * math.pi))
    assert not np.array_equal(first.rand_a, paper_random_draws(1400, seed=2).rand_a)


@pytest.mark.parametrize("count", [0, -3, 2.5, True])
def test_random_draws_reject_bad_count(count):
    with pytest.raises(ValueError, match="particle count"):
        paper_random_draws(count, seed=1)


@pytest.mark.parametrize("elongation", ELONGATIONS)
def test_half_axes_follow_equations_6_and_7(elongation):
    draws = paper_random_draws(2000, seed=3)
    axes = paper_half_axes(draws, elongation)
    stretch = math.sqrt(elongation)
    # eq. 6: the factor 1 + 0.5 (rand − 0.5) lies in [0.75, 1.25).
    assert np.all(axes.a >= 0.75 * BASE_RADIUS * stretch)
    assert np.all(axes.a < 1.25 * BASE_RADIUS * stretch)
    assert np.all(axes.b >= 0.75 * BASE_RADIUS / stretch)
    assert np.all(axes.b < 1.25 * BASE_RADIUS / stretch)
    # One explicit particle, written out from eq. 6 / eq. 7; 4 ulp of rounding.
    expected_a = BASE_RADIUS * (1.0 + 0.5 * (draws.rand_a[5] - 0.5)) * stretch
    expected_b = BASE_RADIUS * (1.0 + 0.5 * (draws.rand_b[5] - 0.5)) / stretch
    assert axes.a[5] == pytest.approx(expected_a, rel=1e-15)
    assert axes.b[5] == pytest.approx(expected_b, rel=1e-15)


def test_same_seed_gives_same_areas_for_every_elongation():
    draws = paper_random_draws(1400, seed=1)
    areas = []
    for elongation in ELONGATIONS:
        axes = paper_half_axes(draws, elongation)
        areas.append([Polygon(dodecagon(a, b)).area for a, b in zip(axes.a, axes.b)])
    areas = np.array(areas)
    # a·b = r²(…)(…)·√ε/√ε: ε cancels up to a few roundings (√ε, ×, /, shoelace) ≈ 1e-15.
    np.testing.assert_allclose(areas[1], areas[0], rtol=1e-14)
    np.testing.assert_allclose(areas[2], areas[0], rtol=1e-14)


@pytest.mark.parametrize("elongation", [0.0, -1.0, math.nan, math.inf])
def test_half_axes_reject_bad_elongation(elongation):
    with pytest.raises(ValueError, match="elongation"):
        paper_half_axes(paper_random_draws(3, seed=1), elongation)


def test_half_axes_reject_bad_base_radius():
    with pytest.raises(ValueError, match="base radius"):
        paper_half_axes(paper_random_draws(3, seed=1), 1.0, base_radius=-0.0055)


# ----------------------------------------------------------------------------- dodecagon


def test_dodecagon_is_inscribed_in_the_ellipse_and_ccw():
    a, b = 0.007, 0.004
    vertices = dodecagon(a, b)
    assert vertices.shape == (12, 2)
    # Vertices on the ellipse; cos/sin tables are exact to 1 ulp.
    ellipse = (vertices[:, 0] / a) ** 2 + (vertices[:, 1] / b) ** 2
    np.testing.assert_allclose(ellipse, 1.0, rtol=1e-15)
    angles = np.arctan2(vertices[:, 1] / b, vertices[:, 0] / a) % (2.0 * math.pi)
    # Parametric angles θk = 2πk/12, to rounding of arctan2 (a few ulp of 2π).
    np.testing.assert_allclose(angles, 2.0 * math.pi * np.arange(12) / 12, atol=1e-14)
    assert np.all(turn_cross_products(vertices) > 0.0)


def test_dodecagon_area_is_3ab():
    a, b = 0.0071, 0.0043
    # Closed form 3ab (12 triangles of area ½ab sin 30°); shapely rounding ~1e-16 relative.
    assert Polygon(dodecagon(a, b)).area == pytest.approx(3.0 * a * b, rel=1e-14)
    assert shoelace_area(dodecagon(a, b)) == pytest.approx(3.0 * a * b, rel=1e-14)


def test_dodecagon_polar_moment_against_sympy_integration():
    """∫(x² + y²) dA over the ellipse-inscribed dodecagon, integrated symbolically.

    The dodecagon is the image of the unit regular dodecagon under x = a u, y = b v, so the
    integral is a b ∫(a² u² + b² v²) du dv. Each of the 12 sectors (0, U_k, U_{k+1}) is
    parametrised as s (U_k + t (U_{k+1} − U_k)), s, t ∈ [0, 1], Jacobian s |U_k × U_{k+1}|.
    """
    a, b, s, t = sympy.symbols("a b s t", positive=True)
    unit = [(sympy.cos(sympy.pi * k / 6), sympy.sin(sympy.pi * k / 6)) for k in range(13)]
    integral = 0
    for (u0, v0), (u1, v1) in zip(unit[:-1], unit[1:]):
        u = s * (u0 + t * (u1 - u0))
        v = s * (v0 + t * (v1 - v0))
        jacobian = s * (u0 * v1 - v0 * u1)
        integral += sympy.integrate(
            (a**2 * u**2 + b**2 * v**2) * a * b * jacobian, (s, 0, 1), (t, 0, 1)
        )
    integral = sympy.nsimplify(sympy.simplify(integral))
    # Closed form of a regular n-gon, J = n R⁴ sin(2π/n)(2 + cos(2π/n))/12, split into ∫u²
    # = ∫v² = J/2 and mapped by the affine map: ab(a² + b²)(1/2 + √3/8).
    closed_form = a * b * (a**2 + b**2) * (sympy.Rational(1, 2) + sympy.sqrt(3) / 8)
    assert sympy.simplify(integral - closed_form) == 0

    a_value, b_value = 0.0062, 0.0047
    numeric = float(integral.subs({a: a_value, b: b_value}))
    vertices = dodecagon(a_value, b_value)
    x, y = vertices[:, 0], vertices[:, 1]
    x_next, y_next = np.roll(x, -1), np.roll(y, -1)
    cross = x * y_next - x_next * y
    shoelace_moment = np.sum(
        cross * (x * x + x * x_next + x_next * x_next + y * y + y * y_next + y_next * y_next)
    ) / 12.0
    # Polygon shoelace second moment vs the exact integral: a dozen roundings, ~1e-15.
    assert shoelace_moment == pytest.approx(numeric, rel=1e-13)


@pytest.mark.parametrize("a, b", [(0.0, 1.0), (1.0, -2.0), (math.nan, 1.0), (1.0, math.inf)])
def test_dodecagon_rejects_bad_axes(a, b):
    with pytest.raises(ValueError, match="half-axis"):
        dodecagon(a, b)


# ----------------------------------------------------------------------------- clusters


@pytest.mark.parametrize("monomers", [4, 2, 1])
def test_unconstricted_monomers_tile_the_dodecagon(monomers):
    a, b = 0.0068, 0.0041
    pieces = [Polygon(piece) for piece in constricted_monomers(a, b, 0.0, monomers)]
    solid = Polygon(dodecagon(a, b))
    union = pieces[0]
    for piece in pieces[1:]:
        union = union.union(piece)
    # Areas of shapely's union and symmetric difference: rounding of coordinates ~1e-16 a b.
    assert sum(piece.area for piece in pieces) == pytest.approx(solid.area, rel=1e-13)
    assert union.symmetric_difference(solid).area <= 1e-13 * solid.area
    assert len(pieces) == monomers


@given(a=half_axis, b=half_axis, constriction=constriction_below_one)
@settings(max_examples=200, deadline=None)
def test_quadrants_are_convex_and_ccw_for_every_constriction_below_one(a, b, constriction):
    for quadrant in constricted_monomers(a, b, constriction, monomers=4):
        assert quadrant.shape == (5, 2)
        assert np.all(turn_cross_products(quadrant) > 0.0)


def test_quadrants_are_centre_axis_rim_rim_axis():
    a, b, constriction = 2.0, 1.0, 0.2
    outline = dodecagon(a, b)
    quadrants = constricted_monomers(a, b, constriction, monomers=4)
    for q, quadrant in enumerate(quadrants):
        np.testing.assert_array_equal(quadrant[0], [0.0, 0.0])
        np.testing.assert_allclose(quadrant[1], 0.8 * outline[3 * q], rtol=1e-15, atol=0)
        np.testing.assert_array_equal(quadrant[2:4], outline[3 * q + 1 : 3 * q + 3])
        np.testing.assert_allclose(quadrant[4], 0.8 * outline[(3 * q + 3) % 12], rtol=1e-15)


def axis_vertex_turns(a, b, constriction):
    outline = constricted_outline(a, b, constriction)
    return turn_cross_products(outline)[[0, 3, 6, 9]]


@pytest.mark.parametrize("a, b", [(1.0, 1.0), (0.0074, 0.0041), (0.003, 0.009)])
def test_union_is_non_convex_exactly_above_one_minus_cos_30(a, b):
    # At the axis vertex, (v0 − v11) × (v1 − v0) = a b ((1 − X) − cos 30°): a reflex angle
    # appears exactly when X > 1 − cos 30°. Probe 1e-9 on either side (far above rounding).
    below = axis_vertex_turns(a, b, HALVES_CONVEX_LIMIT - 1e-9)
    above = axis_vertex_turns(a, b, HALVES_CONVEX_LIMIT + 1e-9)
    assert np.all(below > 0.0)
    assert np.all(above < 0.0)
    for constriction in CONSTRICTIONS:
        turns = axis_vertex_turns(a, b, constriction)
        expected = a * b * ((1.0 - constriction) - math.cos(math.pi / 6.0))
        # Four products of O(a b) terms: rounding ~1e-15 a b.
        np.testing.assert_allclose(turns, expected, rtol=0, atol=1e-14 * a * b)
        assert np.all(turns < 0.0) == (constriction > HALVES_CONVEX_LIMIT)


def test_halves_limit_is_one_minus_cos_30():
    assert HALVES_CONVEX_LIMIT == pytest.approx(1.0 - math.sqrt(3.0) / 2.0, rel=1e-15)
    assert 0.13 < HALVES_CONVEX_LIMIT < 0.14


@given(a=half_axis, b=half_axis, constriction=st.floats(0.0, HALVES_CONVEX_LIMIT))
@settings(max_examples=100, deadline=None)
def test_halves_split_along_minor_axis_are_convex_up_to_the_limit(a, b, constriction):
    halves = constricted_monomers(a, b, constriction, monomers=2)
    major_axis = 0 if a >= b else 1
    for half in halves:
        assert half.shape == (7, 2)
        # Exactly collinear at the limit: the turn vanishes up to rounding ~1e-16 a b.
        assert np.all(turn_cross_products(half) > -1e-14 * a * b)
        # The cut lies on the minor axis, so the major-axis coordinate of both cut ends is 0.
        assert half[0, major_axis] == 0.0 and half[-1, major_axis] == 0.0
    assert np.sign(halves[0][3, major_axis]) == -np.sign(halves[1][3, major_axis])


def test_two_halves_refused_at_30_percent():
    with pytest.raises(ValueError, match="1 - cos 30"):
        constricted_monomers(0.006, 0.005, 0.30, monomers=2)


@given(a=half_axis, b=half_axis, constriction=constriction_below_one)
@settings(max_examples=200, deadline=None)
def test_constriction_scales_the_area_by_one_minus_two_thirds_x(a, b, constriction):
    # Shoelace of one quadrant: ½[(1−X)ab/2 + ab/2 + (1−X)ab/2] = ab(3/2 − X)/2, so the four
    # quadrants have area ab(3 − 2X): factor 1 − 2X/3 of the dodecagon, independent of a, b.
    area = sum(shoelace_area(q) for q in constricted_monomers(a, b, constriction))
    # A dozen roundings of O(ab) terms.
    assert area == pytest.approx(3.0 * a * b * (1.0 - 2.0 * constriction / 3.0), rel=1e-13)


def test_same_seed_gives_same_relative_areas_for_every_constriction():
    draws = paper_random_draws(300, seed=1)
    axes = paper_half_axes(draws, 1.4)
    areas = np.array(
        [
            [
                sum(Polygon(quadrant).area for quadrant in constricted_monomers(a, b, constriction))
                for a, b in zip(axes.a, axes.b)
            ]
            for constriction in CONSTRICTIONS
        ]
    )
    factors = areas / areas[0]
    # Same factor for every particle: spread only by rounding of shapely's area (~1e-16).
    np.testing.assert_allclose(factors, factors[:, :1] * np.ones_like(factors), rtol=1e-13)
    # The factor 1 − 2X/3: 0.9, 13/15 and 0.8 for c-15 %, c-20 %, c-30 %.
    np.testing.assert_allclose(factors[:, 0], [1.0, 0.9, 13.0 / 15.0, 0.8], rtol=1e-13)


def test_single_monomer_is_the_dodecagon_and_refuses_constriction():
    (single,) = constricted_monomers(0.005, 0.004, 0.0, monomers=1)
    np.testing.assert_array_equal(single, dodecagon(0.005, 0.004))
    with pytest.raises(ValueError, match="constriction must be 0"):
        constricted_monomers(0.005, 0.004, 0.15, monomers=1)


@pytest.mark.parametrize("constriction", [-0.01, 1.0, 1.5, math.nan])
def test_constriction_outside_unit_interval_is_refused(constriction):
    with pytest.raises(ValueError, match=r"constriction must lie in \[0, 1\)"):
        constricted_monomers(0.005, 0.004, constriction)


@pytest.mark.parametrize("monomers", [0, 3, 8])
def test_unknown_monomer_count_is_refused(monomers):
    with pytest.raises(ValueError, match="monomer count"):
        constricted_monomers(0.005, 0.004, 0.2, monomers=monomers)


def test_constricted_monomers_reject_bad_axes():
    with pytest.raises(ValueError, match="half-axis b"):
        constricted_monomers(0.005, 0.0, 0.2)


# ----------------------------------------------------------------------------- plain shapes


def test_rectangle():
    vertices = rectangle(3.0, 0.5)
    assert vertices.shape == (4, 2)
    assert shoelace_area(vertices) == 1.5
    np.testing.assert_array_equal(vertices.mean(axis=0), [0.0, 0.0])
    assert np.all(turn_cross_products(vertices) > 0.0)
    with pytest.raises(ValueError, match="rectangle height"):
        rectangle(1.0, 0.0)


@pytest.mark.parametrize("vertex_count", [3, 4, 7, 12, 64])
def test_regular_polygon(vertex_count):
    radius = 0.003
    vertices = regular_polygon(vertex_count, radius)
    assert vertices.shape == (vertex_count, 2)
    np.testing.assert_allclose(np.hypot(vertices[:, 0], vertices[:, 1]), radius, rtol=1e-15)
    assert np.all(turn_cross_products(vertices) > 0.0)
    # Closed form ½ n R² sin(2π/n); rounding of a sum of n terms ~n·1e-16.
    expected = 0.5 * vertex_count * radius**2 * math.sin(2.0 * math.pi / vertex_count)
    assert shoelace_area(vertices) == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("vertex_count, radius", [(2, 1.0), (3.5, 1.0), (5, 0.0), (5, -1.0)])
def test_regular_polygon_rejects_bad_input(vertex_count, radius):
    with pytest.raises(ValueError, match="vertex count|circumradius"):
        regular_polygon(vertex_count, radius)
