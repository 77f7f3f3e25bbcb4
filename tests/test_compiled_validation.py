"""The compiled "plainly valid" test of the list API (refdem/compiled/validation.py) accepts
only polygons that the vectorised validation accepts, and accepts ordinary ones, so that
``overlap_many`` skips the vectorised validation for them and still names every invalid one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from refdem.compiled.validation import all_plainly_valid
from refdem.geometry import validate_convex_polygons
from refdem.overlap_batch import overlap_many
from refdem.packed_polygons import PackedPolygons


def regular(sides: int, radius: float, centre=(0.0, 0.0), turn: float = 0.0) -> np.ndarray:
    angles = turn + 2.0 * np.pi * np.arange(sides) / sides
    return np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles)])


def accepted_by_the_vectorised_validation(x, y) -> bool:
    try:
        validate_convex_polygons(x, y, lambda index: f"polygon {index}")
    except ValueError:
        return False
    return True


@pytest.mark.parametrize("sides", [3, 4, 12, 64])
@pytest.mark.parametrize("radius, offset", [(5.5e-3, 0.0), (1e-6, 1e3), (1e3, -1e4), (2e-9, 0.0)])
def test_ordinary_polygons_are_plainly_valid(sides, radius, offset):
    packed = PackedPolygons.from_polygons([regular(sides, radius, (offset, -offset), turn) for turn in (0.0, 0.3, 1.1)])
    assert all_plainly_valid(packed.x, packed.y)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(0.0, 2.0 * np.pi), min_size=3, max_size=10, unique=True),
       st.lists(st.floats(0.5, 1.0), min_size=10, max_size=10),
       st.sampled_from([1.0, 1e-7, 1e5]), st.floats(-1e4, 1e4))
def test_a_plainly_valid_polygon_is_one_the_vectorised_validation_accepts(angles, radii, scale, offset):
    angles = np.sort(angles)
    polygon = offset + scale * np.column_stack([radii[:len(angles)] * np.cos(angles), radii[:len(angles)] * np.sin(angles)])
    packed = PackedPolygons.from_polygons([polygon])
    if all_plainly_valid(packed.x, packed.y):
        assert accepted_by_the_vectorised_validation(packed.x, packed.y)


@pytest.mark.parametrize("relative", [0.0, 1e-16, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-8])
def test_near_the_tolerances_the_compiled_test_never_accepts_what_the_vectorised_one_refuses(relative):
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    near = {
        "a vertex nearly on the line of its neighbours": np.vstack([square[:1], [[0.5, relative]], square[1:]]),
        "a vertex just inside that line": np.vstack([square[:1], [[0.5, -relative]], square[1:]]),
        "two vertices nearly equal": np.vstack([square[:2], square[1:2] + [[0.0, relative]], square[2:]]),
    }
    for name, polygon in near.items():
        for offset in (0.0, 1e3):
            packed = PackedPolygons.from_polygons([polygon + offset])
            if all_plainly_valid(packed.x, packed.y):
                assert accepted_by_the_vectorised_validation(packed.x, packed.y), (name, relative, offset)


@pytest.mark.parametrize("broken, message", [
    (lambda polygon: polygon[::-1], "polygons_q\\[1\\] is clockwise"),
    (lambda polygon: np.vstack([polygon[:3], polygon[2:3], polygon[3:]]), "polygons_q\\[1\\] has a repeated vertex"),
    (lambda polygon: np.where(np.arange(len(polygon))[:, None] == 2, np.nan, polygon), "polygons_q\\[1\\] contains NaN"),
    (lambda polygon: np.vstack([polygon[:2], 0.2 * polygon[2:3], polygon[3:]]), "polygons_q\\[1\\] is not convex"),
])
def test_the_list_api_still_names_an_invalid_polygon(broken, message):
    good = [regular(12, 1.0), regular(12, 1.0, (0.5, 0.0))]
    bad = [regular(12, 1.0, (0.5, 0.0)), broken(regular(12, 1.0, (0.5, 0.0)))]
    with pytest.raises(ValueError, match=message):
        overlap_many(good, bad, with_points=False)
