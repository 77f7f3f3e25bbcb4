"""The compiled broad phase: the cell list and its neighbour list against the brute-force oracle.

The cell list must return exactly the pairs of :func:`refdem.broadphase.brute_force_pairs`,
filtered as the engines filter them (docs/model.md, contact detection): different bodies, at
least one of them free, ``first < second`` in lexicographic order. The neighbour list must
hold every one of them, in that order, and otherwise only pairs whose boxes do not overlap
(the overlap kernel's box test rejects those).
"""

import numpy as np
from hypothesis import given, settings

from refdem.broadphase import brute_force_pairs
from refdem.compiled.broad_phase import SKIN_FRACTION, candidate_pairs, current_neighbour_list
from test_broadphase import box_sets, random_granular_boxes


def expected_pairs(lower, upper, owner, is_free):
    pairs = brute_force_pairs(lower, upper, owner)
    keep = is_free[owner[pairs.first]] | is_free[owner[pairs.second]]
    return pairs.first[keep], pairs.second[keep]


def empty_list():
    return (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros((0, 2)),
            np.zeros((0, 4), dtype=np.int64))


def overlapping(lower, upper, first, second):
    """The pairs (first, second) whose closed boxes overlap, in their order."""
    keep = np.all((lower[first] <= upper[second]) & (lower[second] <= upper[first]), axis=1)
    return first[keep], second[keep]


@settings(max_examples=200, deadline=None)
@given(box_sets())
def test_cell_list_matches_brute_force_on_random_boxes(boxes):
    lower, upper, owner = boxes
    is_free = np.ones(owner.max() + 1 if len(owner) else 0, dtype=np.bool_)
    is_free[::3] = False  # some bodies are walls: two walls never pair
    first, second = candidate_pairs(lower, upper, owner, is_free)
    expected_first, expected_second = expected_pairs(lower, upper, owner, is_free)
    np.testing.assert_array_equal(first, expected_first)
    np.testing.assert_array_equal(second, expected_second)


def test_neighbour_list_is_exact_along_a_trajectory_and_is_kept_while_it_can_be():
    rng = np.random.default_rng(11)
    lower, upper, owner = random_granular_boxes(rng, 17)
    is_free = np.ones(owner.max() + 1, dtype=np.bool_)
    is_free[-4:] = False
    skin = SKIN_FRACTION * np.median(np.max(upper - lower, axis=1))
    neighbour_list = empty_list()
    kept = rebuilt = 0
    for step in range(120):
        # mostly small steps that keep the list; every 15th step moves some boxes past the skin
        size = 3.0 * skin if step % 15 == 14 else 0.02 * skin
        move = rng.normal(scale=size, size=(len(owner), 2))
        move[-4:] = 0.0
        lower = lower + move
        upper = upper + move
        new_list = current_neighbour_list(lower, upper, owner, is_free, *neighbour_list)
        first, second = overlapping(lower, upper, new_list[0], new_list[1])
        if new_list[0] is neighbour_list[0]:
            kept += 1
        else:
            rebuilt += 1
        neighbour_list = tuple(new_list)
        expected_first, expected_second = expected_pairs(lower, upper, owner, is_free)
        np.testing.assert_array_equal(first, expected_first)
        np.testing.assert_array_equal(second, expected_second)
    assert kept > 60 and rebuilt >= 8  # both paths ran


def test_neighbour_list_rebuilds_for_non_finite_boxes():
    rng = np.random.default_rng(3)
    lower, upper, owner = random_granular_boxes(rng, 6)
    is_free = np.ones(owner.max() + 1, dtype=np.bool_)
    neighbour_list = current_neighbour_list(lower, upper, owner, is_free, *empty_list())
    lower = lower.copy()
    lower[0] = np.nan
    rebuilt = current_neighbour_list(lower, upper, owner, is_free, *neighbour_list)
    assert rebuilt[0] is not neighbour_list[0]
    assert 0 not in rebuilt[0] and 0 not in rebuilt[1]  # a box with NaN corners pairs with nothing, as in the cell list
