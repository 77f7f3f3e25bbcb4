"""The compiled kernel's closed form for pairs whose outlines cross exactly twice.

:func:`refdem.compiled.overlap.pair_overlap` computes such a pair from its two crossing
points and the vertices between them, told which edges cross by a hint. These tests check
that the hint changes nothing but the time (any hint, none, or the one found gives every
result bit for bit the same), that the closed form agrees with the plain overlap, that the
pairs it declines (more crossings, containment, shared edges) keep no hint, and that a run
does not depend on the hints its engine carried from step to step.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import random_convex_polygon
from test_compiled_engine import assert_row_agrees_with_plain
from test_engines_agree import pile
from refdem.compiled.broad_phase import bounding_boxes, carried_hints
from refdem.compiled.overlap import HINT_FIELDS, RESULT_FIELDS, bounding_discs, overlap_range, work_buffer
from refdem.packed_polygons import PackedPolygons
from refdem.scene import Scene
from refdem.simulation import Simulation


def kernel_rows(polygons_p, polygons_q, hints):
    """:func:`overlap_range` on the pairs (P_b, Q_b) with the hints given (updated in place)."""
    packed = PackedPolygons.from_polygons(list(polygons_p) + list(polygons_q))
    x, y = np.ascontiguousarray(packed.x.T), np.ascontiguousarray(packed.y.T)
    pairs = len(polygons_p)
    lower, upper = bounding_boxes(x, y, packed.count)
    centre, radius = bounding_discs(x, y, packed.count)
    rows = np.empty((pairs, RESULT_FIELDS))
    touching = np.empty(pairs, dtype=np.bool_)
    overlap_range(x, y, lower, upper, packed.count, np.arange(pairs), np.arange(pairs, 2 * pairs), True, centre,
                  radius, rows, touching, hints, work_buffer(x.shape[1]), 0, pairs)
    return rows, touching


def packing_pairs(seed: int, count: int = 400):
    """Random convex polygons (3–12 vertices, size about 1 cm) with a partner 0.3–0.6 of that
    size away in a random direction: most of them overlap, most of those crossing twice."""
    generator = np.random.default_rng(seed)
    polygons_p, polygons_q = [], []
    for _ in range(count):
        vertices = int(generator.integers(3, 13))
        polygon = random_convex_polygon(generator, vertices, 0.01, generator.uniform(-1.0, 1.0, 2))
        turn = generator.uniform(0.0, 2.0 * np.pi)
        shift = generator.uniform(0.3, 0.6) * 0.01 * np.array([np.cos(turn), np.sin(turn)])
        polygons_p.append(polygon)
        polygons_q.append(random_convex_polygon(generator, int(generator.integers(3, 13)), 0.01,
                                                polygon.mean(axis=0) + shift))
    return polygons_p, polygons_q


def no_hints(pairs: int) -> np.ndarray:
    return np.full((pairs, HINT_FIELDS), -1, dtype=np.int64)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_any_hint_gives_the_same_bits_as_the_hints_found(seed):
    polygons_p, polygons_q = packing_pairs(seed)
    found = no_hints(len(polygons_p))
    expected, touching = kernel_rows(polygons_p, polygons_q, found)
    assert touching.sum() > 200 and (found[:, 0] >= 0).sum() > 200  # the closed form ran
    told = found.copy()
    rows, again = kernel_rows(polygons_p, polygons_q, told)
    np.testing.assert_array_equal(rows, expected)
    np.testing.assert_array_equal(again, touching)
    np.testing.assert_array_equal(told, found)  # a right hint is kept
    generator = np.random.default_rng(seed)
    wrong = generator.integers(-1, 16, size=found.shape)  # out of range, stale or wrong edges
    rows, again = kernel_rows(polygons_p, polygons_q, wrong)
    np.testing.assert_array_equal(rows, expected)
    np.testing.assert_array_equal(again, touching)


@pytest.mark.parametrize("seed", [4, 5])
def test_the_closed_form_agrees_with_the_plain_overlap(seed):
    polygons_p, polygons_q = packing_pairs(seed, 200)
    hints = no_hints(len(polygons_p))
    rows, touching = kernel_rows(polygons_p, polygons_q, hints)
    closed_form = np.flatnonzero(hints[:, 0] >= 0)
    assert len(closed_form) > 100
    for index in closed_form:
        assert_row_agrees_with_plain(rows[index], polygons_p[index], polygons_q[index], f"pair {index}")


def square(x0, y0, side):
    return np.array([[x0, y0], [x0 + side, y0], [x0 + side, y0 + side], [x0, y0 + side]])


def turned_square(centre, half_diagonal):
    cx, cy = centre
    return np.array([[cx + half_diagonal, cy], [cx, cy + half_diagonal], [cx - half_diagonal, cy],
                     [cx, cy - half_diagonal]])


DECLINED = {
    "eight crossings (a square and the square turned by 45°)": (square(0, 0, 1), turned_square((0.5, 0.5), 0.65)),
    "four crossings (a long thin rectangle across a square)": (
        square(0, 0, 1), np.array([[-0.5, 0.4], [1.5, 0.4], [1.5, 0.6], [-0.5, 0.6]])),
    "containment": (square(0, 0, 1), square(0.25, 0.25, 0.5)),
    "shared edge line": (square(0, 0, 1), np.array([[-0.5, 0.0], [1.5, 0.0], [1.5, 0.5], [-0.5, 0.5]])),
    "a vertex on an edge": (square(0, 0, 1), np.array([[0.5, 1.0], [1.5, 0.25], [1.5, 1.75]])),
}


@pytest.mark.parametrize("name", list(DECLINED))
def test_pairs_that_do_not_cross_exactly_twice_keep_no_hint_and_agree_with_the_plain_overlap(name):
    polygon_p, polygon_q = DECLINED[name]
    hints = no_hints(1)
    rows, touching = kernel_rows([polygon_p], [polygon_q], hints)
    assert touching[0]
    assert hints[0, 0] == -1
    assert_row_agrees_with_plain(rows[0], polygon_p, polygon_q, name)


def test_two_crossings_of_one_edge_and_of_neighbouring_edges_take_the_closed_form():
    square_p = square(0, 0, 1)
    cases = {
        "one edge of P cut by a corner of Q": np.array([[0.4, -0.2], [0.8, -0.2], [0.6, 0.1]]),
        "a corner of P in Q": square(0.8, 0.7, 1),
        "a corner of each in the other": turned_square((1.4, 0.5), 0.5),
    }
    for name, polygon_q in cases.items():
        hints = no_hints(1)
        rows, touching = kernel_rows([square_p], [polygon_q], hints)
        assert touching[0] and hints[0, 0] >= 0, name
        assert_row_agrees_with_plain(rows[0], square_p, polygon_q, name)


def test_a_rebuilt_neighbour_list_keeps_the_hints_of_the_pairs_it_keeps():
    old_first, old_second = np.array([0, 0, 1, 3]), np.array([1, 4, 2, 5])
    old_hints = np.arange(16, dtype=np.int64).reshape(4, 4)
    first, second = np.array([0, 1, 1, 3, 4]), np.array([4, 2, 3, 5, 6])
    hints = carried_hints(old_first, old_second, old_hints, first, second)
    np.testing.assert_array_equal(hints, [[4, 5, 6, 7], [8, 9, 10, 11], [-1, -1, -1, -1], [12, 13, 14, 15],
                                          [-1, -1, -1, -1]])


def test_a_run_does_not_depend_on_the_hints_carried_from_step_to_step():
    """The same 600 steps of a falling pile, once as a run takes them and once with the
    engine's neighbour list and hints dropped before every step: every state array the same."""
    scene = Scene.from_dict(pile(30))
    carried, dropped = Simulation(scene, engine="compiled"), Simulation(scene, engine="compiled")
    carried.run(steps=600)
    empty = dropped._compiled._neighbour_list
    contacts = 0
    for _ in range(600):
        dropped._compiled._neighbour_list = empty
        dropped.run(steps=1)
        contacts += dropped.state.contact_count
    assert contacts > 500
    for name, value in carried.state.to_arrays().items():
        if isinstance(value, np.ndarray) and value.dtype != object:
            np.testing.assert_array_equal(dropped.state.to_arrays()[name], value, err_msg=name)
