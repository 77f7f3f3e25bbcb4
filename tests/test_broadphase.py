"""Tests of refdem.broadphase: sort-and-sweep against the brute-force oracle, boxes of polygons."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from refdem.broadphase import (
    BoundingBoxes,
    CandidatePairs,
    bounding_boxes,
    brute_force_pairs,
    sweep_and_prune,
)


def assert_same_pairs(actual, expected):
    assert isinstance(actual, CandidatePairs)
    np.testing.assert_array_equal(actual.first, expected.first)
    np.testing.assert_array_equal(actual.second, expected.second)


def assert_canonical(pairs, owner):
    """first < second, lexicographic order, int64, no pair within one body, no duplicates."""
    assert pairs.first.dtype == np.int64 and pairs.second.dtype == np.int64
    assert pairs.first.shape == pairs.second.shape and pairs.first.ndim == 1
    assert np.all(pairs.first < pairs.second)
    if pairs.first.size > 1:
        first_step = np.diff(pairs.first)
        second_step = np.diff(pairs.second)
        assert np.all((first_step > 0) | ((first_step == 0) & (second_step > 0)))
    assert np.all(owner[pairs.first] != owner[pairs.second])


def pairs_by_definition(lower, upper, owner):
    """Plain double loop over the definition: closed boxes overlap on both axes, owners differ."""
    found = []
    for i in range(len(owner)):
        for j in range(i + 1, len(owner)):
            overlap_x = lower[i, 0] <= upper[j, 0] and lower[j, 0] <= upper[i, 0]
            overlap_y = lower[i, 1] <= upper[j, 1] and lower[j, 1] <= upper[i, 1]
            if overlap_x and overlap_y and owner[i] != owner[j]:
                found.append((i, j))
    return found


@st.composite
def box_sets(draw, max_boxes=60):
    """Random boxes whose corners come from a coarse grid, so that exact touching, zero-width
    and identical boxes are common; up to four of them are long, wall-like boxes spanning the
    whole range along one axis; owners from a small range, so that bodies have many
    monomers."""
    box_count = draw(st.integers(0, max_boxes))
    corner_value = st.integers(0, 12).map(float)
    first_corner = draw(hnp.arrays(np.float64, (box_count, 2), elements=corner_value))
    extent = draw(hnp.arrays(np.float64, (box_count, 2), elements=st.integers(0, 4).map(float)))
    long_box_count = draw(st.integers(0, min(box_count, 4)))
    long_axis = draw(hnp.arrays(np.int64, (long_box_count,), elements=st.integers(0, 1)))
    first_corner[np.arange(long_box_count), long_axis] = 0.0
    extent[np.arange(long_box_count), long_axis] = 16.0
    owner_range = draw(st.integers(1, max(box_count, 1)))
    owner = draw(hnp.arrays(np.int64, (box_count,), elements=st.integers(0, owner_range - 1)))
    scale = draw(st.sampled_from([1.0, 0.0055, 1e-3 / 3.0]))
    return first_corner * scale, (first_corner + extent) * scale, owner


@settings(max_examples=200, deadline=None)
@given(box_sets())
def test_sweep_matches_brute_force_on_random_boxes(boxes):
    lower, upper, owner = boxes
    swept = sweep_and_prune(lower, upper, owner)
    assert_same_pairs(swept, brute_force_pairs(lower, upper, owner))
    assert_canonical(swept, owner)


@settings(max_examples=100, deadline=None)
@given(box_sets(max_boxes=25))
def test_brute_force_matches_definition(boxes):
    lower, upper, owner = boxes
    pairs = brute_force_pairs(lower, upper, owner)
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == pairs_by_definition(lower, upper, owner)


@settings(max_examples=100, deadline=None)
@given(box_sets())
def test_swapping_axes_gives_same_pairs(boxes):
    # The sweep axis depends on the spread of the centres; the pairs must not.
    lower, upper, owner = boxes
    assert_same_pairs(sweep_and_prune(lower[:, ::-1], upper[:, ::-1], owner), sweep_and_prune(lower, upper, owner))


@pytest.mark.parametrize("box_count", [0, 1, 2])
def test_tiny_inputs(box_count):
    lower = np.zeros((box_count, 2))
    upper = np.ones((box_count, 2))
    owner = np.arange(box_count)
    pairs = sweep_and_prune(lower, upper, owner)
    assert_canonical(pairs, owner)
    expected = [(0, 1)] if box_count == 2 else []
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == expected
    assert_same_pairs(brute_force_pairs(lower, upper, owner), pairs)


def test_all_boxes_identical_give_every_pair_of_different_owners():
    box_count = 30
    lower = np.full((box_count, 2), 0.25)
    upper = np.full((box_count, 2), 0.75)
    owner = np.arange(box_count) // 3
    pairs = sweep_and_prune(lower, upper, owner)
    expected = [(i, j) for i in range(box_count) for j in range(i + 1, box_count) if i // 3 != j // 3]
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == expected


def test_touching_boxes_overlap_and_separated_boxes_do_not():
    lower = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0 + 1e-12, 0.0]])
    upper = np.array([[1.0, 1.0], [2.0, 1.0], [1.0, 2.0], [2.0, 2.0], [3.0, 1.0]])
    pairs = sweep_and_prune(lower, upper, np.arange(5))
    # 0-1 share an edge, 0-2 an edge, 0-3 a corner, 1-2 a corner, 1-3 an edge, 2-3 an edge;
    # box 4 starts 1e-12 past box 1's right edge, so it touches nothing.
    expected = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == expected


def test_zero_width_boxes_inside_another_box_overlap():
    lower = np.array([[0.0, 0.0], [0.5, 0.5], [0.5, 0.2], [1.0, 1.0]])
    upper = np.array([[1.0, 1.0], [0.5, 0.5], [0.5, 0.8], [1.0, 1.0]])
    pairs = sweep_and_prune(lower, upper, np.arange(4))
    # Point 1 lies on segment 2; point 3 is the big box's corner and nothing else.
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == [(0, 1), (0, 2), (0, 3), (1, 2)]


def test_monomers_of_one_body_never_pair():
    lower = np.zeros((4, 2))
    upper = np.ones((4, 2))
    pairs = sweep_and_prune(lower, upper, np.array([7, 7, 3, 7]))
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == [(0, 2), (1, 2), (2, 3)]


def random_granular_boxes(rng, columns):
    """A columns × columns jittered grid of dodecagon-sized boxes (r = 0.0055 m, docs/model.md#particle-shapes), two
    monomers per body, inside four wall boxes (floor, lid, left, right; indices after the
    particles) whose inner faces lie 0.5 r outside the outermost grid lines."""
    radius = 0.0055
    spacing = 1.9 * radius
    cell = np.arange(columns * columns)
    centre = spacing * np.stack((cell % columns, cell // columns), axis=1)
    centre += rng.uniform(-0.1, 0.1, centre.shape) * radius
    half_size = radius * rng.uniform(0.75, 1.25, centre.shape)
    inner = np.array([-0.5 * radius, spacing * (columns - 1) + 0.5 * radius])
    outer = np.array([inner[0] - 5 * radius, inner[1] + 5 * radius])
    wall_lower = np.array([[outer[0], outer[0]], [outer[0], inner[1]], [outer[0], outer[0]], [inner[1], outer[0]]])
    wall_upper = np.array([[outer[1], inner[0]], [outer[1], outer[1]], [inner[0], outer[1]], [outer[1], outer[1]]])
    particle_owner = cell // 2
    wall_owner = particle_owner[-1] + 1 + np.arange(4)
    return (
        np.concatenate((centre - half_size, wall_lower)),
        np.concatenate((centre + half_size, wall_upper)),
        np.concatenate((particle_owner, wall_owner)),
    )


def test_walls_spanning_the_cell_pair_with_the_particles_they_reach():
    rng = np.random.default_rng(20240611)
    columns = 20
    lower, upper, owner = random_granular_boxes(rng, columns)
    pairs = sweep_and_prune(lower, upper, owner)
    assert_same_pairs(pairs, brute_force_pairs(lower, upper, owner))
    particle_count = columns * columns
    wall_particle_pairs = (pairs.first < particle_count) & (pairs.second >= particle_count)
    # Every box reaches at least 0.65 r past its grid line and at most 1.35 r, the second row
    # lies 1.9 r further in, so each wall touches exactly the boxes of its outermost row.
    assert wall_particle_pairs.sum() == 4 * columns
    # The four walls overlap at the four corners of the cell.
    assert (pairs.first >= particle_count).sum() == 4


def test_sweep_matches_brute_force_along_a_trajectory():
    rng = np.random.default_rng(7)
    lower, upper, owner = random_granular_boxes(rng, 17)
    step_size = 0.05 * 0.0055
    for _ in range(50):
        step = rng.normal(scale=step_size, size=(len(owner), 2))
        step[-4:] = 0.0
        lower = lower + step
        upper = upper + step
        pairs = sweep_and_prune(lower, upper, owner)
        assert_same_pairs(pairs, brute_force_pairs(lower, upper, owner))
        assert_canonical(pairs, owner)


def test_coordinates_whose_range_overflows():
    lower = np.array([[-1e308, -1e308], [1e308, 1e308], [-1e308, 0.0]])
    upper = np.array([[0.0, 0.0], [1e308, 1e308], [1e308, 1e308]])
    pairs = sweep_and_prune(lower, upper, np.arange(3))
    assert_same_pairs(pairs, brute_force_pairs(lower, upper, np.arange(3)))
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == [(0, 2), (1, 2)]


def test_accepts_lists_and_other_integer_owner_types():
    pairs = sweep_and_prune([[0.0, 0.0], [0.5, 0.5]], [[1.0, 1.0], [2.0, 2.0]], np.array([0, 1], dtype=np.int32))
    assert pairs.first.dtype == np.int64
    assert list(zip(pairs.first.tolist(), pairs.second.tolist())) == [(0, 1)]


@pytest.mark.parametrize("search", [sweep_and_prune, brute_force_pairs])
@pytest.mark.parametrize(
    ("lower", "upper", "owner", "message"),
    [
        (np.zeros((3, 3)), np.ones((3, 3)), np.arange(3), "shape"),
        (np.zeros((3, 2)), np.ones((2, 2)), np.arange(3), "shape"),
        (np.zeros((3, 2)), np.ones((3, 2)), np.arange(2), "owner"),
        (np.zeros((3, 2)), np.ones((3, 2)), np.zeros(3), "owner"),
        (np.array([[0.0, np.nan]] * 3), np.ones((3, 2)), np.arange(3), "finite"),
        (np.array([[0.0, 0.0], [0.0, 2.0], [0.0, 0.0]]), np.ones((3, 2)), np.arange(3), r"monomer\(s\) \[1\]"),
    ],
)
def test_bad_input_raises(search, lower, upper, owner, message):
    with pytest.raises(ValueError, match=message):
        search(lower, upper, owner)


@settings(max_examples=100, deadline=None)
@given(
    st.integers(1, 8).flatmap(
        lambda polygon_count: st.tuples(
            hnp.arrays(np.float64, (12, polygon_count), elements=st.floats(-1e3, 1e3)),
            hnp.arrays(np.float64, (12, polygon_count), elements=st.floats(-1e3, 1e3)),
            hnp.arrays(np.int64, (polygon_count,), elements=st.integers(1, 12)),
            st.floats(0.0, 1.0),
        )
    )
)
def test_bounding_boxes_cover_exactly_the_real_vertices(arrays):
    x, y, count, margin = arrays
    boxes = bounding_boxes(x, y, count, margin=margin)
    assert isinstance(boxes, BoundingBoxes)
    for polygon in range(x.shape[1]):
        real = slice(0, count[polygon])
        # min/max are exact; only the margin addition rounds (half an ulp of the result).
        np.testing.assert_array_equal(boxes.lower[polygon], [x[real, polygon].min() - margin, y[real, polygon].min() - margin])
        np.testing.assert_array_equal(boxes.upper[polygon], [x[real, polygon].max() + margin, y[real, polygon].max() + margin])


def test_bounding_boxes_with_vertex_zero_padding_equal_plain_min_max():
    dodecagon_angle = 2 * np.pi * np.arange(12) / 12
    hexagon_angle = 2 * np.pi * np.arange(6) / 6
    padded_hexagon_angle = np.concatenate((hexagon_angle, np.zeros(6)))
    x = np.column_stack((np.cos(dodecagon_angle), np.cos(padded_hexagon_angle)))
    y = np.column_stack((np.sin(dodecagon_angle), np.sin(padded_hexagon_angle)))
    boxes = bounding_boxes(x, y, np.array([12, 6]))
    np.testing.assert_array_equal(boxes.lower, np.stack((x.min(axis=0), y.min(axis=0)), axis=1))
    np.testing.assert_array_equal(boxes.upper, np.stack((x.max(axis=0), y.max(axis=0)), axis=1))


def test_bounding_boxes_of_no_polygons():
    boxes = bounding_boxes(np.zeros((12, 0)), np.zeros((12, 0)), np.zeros(0, dtype=np.int64))
    assert boxes.lower.shape == (0, 2) and boxes.upper.shape == (0, 2)


@pytest.mark.parametrize(
    ("x", "y", "count", "margin", "message"),
    [
        (np.zeros((4, 2)), np.zeros((4, 3)), np.array([4, 4]), 0.0, "same shape|one shape"),
        (np.zeros(4), np.zeros(4), np.array([4]), 0.0, "2-D"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([4]), 0.0, "count"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([4.0, 4.0]), 0.0, "count"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([0, 4]), 0.0, "count"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([5, 4]), 0.0, "count"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([4, 4]), -1.0, "margin"),
        (np.zeros((4, 2)), np.zeros((4, 2)), np.array([4, 4]), np.nan, "margin"),
        (np.full((4, 2), np.inf), np.zeros((4, 2)), np.array([4, 4]), 0.0, "finite"),
    ],
)
def test_bounding_boxes_bad_input_raises(x, y, count, margin, message):
    with pytest.raises(ValueError, match=message):
        bounding_boxes(x, y, count, margin=margin)


def test_bounding_boxes_ignore_non_finite_padding():
    x = np.array([[0.0], [1.0], [np.nan]])
    y = np.array([[0.0], [2.0], [np.inf]])
    boxes = bounding_boxes(x, y, np.array([2]))
    np.testing.assert_array_equal(boxes.lower, [[0.0, 0.0]])
    np.testing.assert_array_equal(boxes.upper, [[1.0, 2.0]])
