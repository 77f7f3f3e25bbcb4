"""Candidate monomer pairs from bounding boxes on a uniform grid, compiled.

The compiled engine finds the pairs whose axis-aligned bounding boxes overlap with a cell
list instead of the vectorised engine's sort-and-sweep; both return exactly the pairs of
the brute-force oracle :func:`refdem.broadphase.brute_force_pairs`, filtered as the engines
filter them (``docs/model.md#contact-detection``):

* boxes are closed (boxes that only touch overlap);
* monomers of one body never pair, nor two bodies that are both non-free (walls);
* pairs come out as ``first < second``, sorted by ``first`` and then by ``second``, so that
  forces are reduced in the same order by every engine.

Method: the cell size h is the largest box side among the "small" monomers (those within
four times the median box side); a small monomer is filed in the cell of its box's lower
corner, so that a box can only overlap boxes filed in the 3 × 3 cells around its own.
Monomers larger than that (walls) are tested against every other monomer: there are few.

Between steps the engine keeps a neighbour list (:func:`current_neighbour_list`): the pairs
of boxes widened by a skin, built anew only when a box leaves its widened box. It holds every
pair of the cell list's answer for the current boxes, in the same order, and pairs whose
current boxes do not overlap, which the overlap kernel's box test rejects. With each pair it
keeps the overlap kernel's hint (the crossing edges of a two-crossing overlap,
:data:`refdem.compiled.overlap.HINT_FIELDS`), carried over to a rebuilt list for the pairs
that stay on it.
"""

from __future__ import annotations

import math

import numpy as np

from refdem.compiled.jit import compiled

#: Monomers whose box side exceeds this multiple of the median side are not put on the grid.
LARGE_MONOMER_FACTOR = 4.0
#: Upper bound of grid cells per small monomer; a sparse scene gets coarser cells instead.
MAX_CELLS_PER_MONOMER = 4.0


@compiled(inline="always")
def box_of(x, y, count, monomer, lower, upper):
    """Write the box of polygon ``monomer`` (row of x, y) into ``lower``, ``upper`` (M, 2)."""
    low_x = high_x = x[monomer, 0]
    low_y = high_y = y[monomer, 0]
    for index in range(1, count[monomer]):
        low_x = min(low_x, x[monomer, index])
        high_x = max(high_x, x[monomer, index])
        low_y = min(low_y, y[monomer, index])
        high_y = max(high_y, y[monomer, index])
    lower[monomer, 0] = low_x
    lower[monomer, 1] = low_y
    upper[monomer, 0] = high_x
    upper[monomer, 1] = high_y


@compiled
def bounding_boxes(x, y, count):
    """Boxes of polygons given as rows of x, y (M, n_max): ``(lower (M, 2), upper (M, 2))`` [m]."""
    monomers = len(count)
    lower = np.empty((monomers, 2))
    upper = np.empty((monomers, 2))
    for monomer in range(monomers):
        box_of(x, y, count, monomer, lower, upper)
    return lower, upper


@compiled
def _boxes_overlap(lower, upper, first, second):
    return (lower[first, 0] <= upper[second, 0] and lower[second, 0] <= upper[first, 0]
            and lower[first, 1] <= upper[second, 1] and lower[second, 1] <= upper[first, 1])


@compiled
def _box_sides(lower, upper):
    """Largest side of every box (M,) [m], and whether all its corners are finite (M,)."""
    monomers = len(lower)
    side = np.empty(monomers)
    finite = np.empty(monomers, dtype=np.bool_)
    for monomer in range(monomers):
        side[monomer] = max(upper[monomer, 0] - lower[monomer, 0], upper[monomer, 1] - lower[monomer, 1])
        finite[monomer] = (np.isfinite(lower[monomer, 0]) and np.isfinite(lower[monomer, 1])
                           and np.isfinite(upper[monomer, 0]) and np.isfinite(upper[monomer, 1]))
    return side, finite


@compiled
def _median_side(side, finite):
    """Median side of the finite boxes (0 when there are none) [m]."""
    return np.median(side[finite]) if finite.any() else 0.0


@compiled
def candidate_pairs(lower, upper, monomer_body, body_is_free):
    """Monomer pairs with overlapping boxes, of different bodies, at least one body free.

    Parameters
    ----------
    lower, upper : ndarray, shape (M, 2)
        Box corners [m].
    monomer_body : ndarray of int64, shape (M,)
    body_is_free : ndarray of bool, shape (B,)

    Returns
    -------
    first, second : ndarray of int64, shape (K,)
        ``first < second``, sorted by ``first`` then ``second``. A box with a non-finite
        corner pairs with nothing (the engine stops at a non-finite state before this).
    """
    monomers = len(monomer_body)
    side, finite = _box_sides(lower, upper)
    limit = LARGE_MONOMER_FACTOR * _median_side(side, finite)
    is_large = finite & (side > limit)
    is_small = finite & ~is_large
    cell = 0.0
    origin_x = np.inf
    origin_y = np.inf
    top_x = -np.inf
    top_y = -np.inf
    small = 0
    for monomer in range(monomers):
        if is_small[monomer]:
            small += 1
            cell = max(cell, side[monomer])
            origin_x = min(origin_x, lower[monomer, 0])
            origin_y = min(origin_y, lower[monomer, 1])
            top_x = max(top_x, lower[monomer, 0])
            top_y = max(top_y, lower[monomer, 1])
    large = np.flatnonzero(is_large)

    first = np.empty(8 * monomers + 16, dtype=np.int64)
    second = np.empty(8 * monomers + 16, dtype=np.int64)
    size = 0
    cells_x = cells_y = 1
    cell_start = np.zeros(2, dtype=np.int64)
    cell_items = np.empty(0, dtype=np.int64)
    cell_of = np.zeros(monomers, dtype=np.int64)
    if small > 0:
        cell = max(cell, 1e-300)
        span = max(top_x - origin_x, top_y - origin_y)
        # counted in floating point first: zero-size boxes far apart would overflow an integer
        if ((top_x - origin_x) / cell + 1.0) * ((top_y - origin_y) / cell + 1.0) > MAX_CELLS_PER_MONOMER * small + 64:
            cell = max(cell, span / math.sqrt(MAX_CELLS_PER_MONOMER * small))
        cells_x = int((top_x - origin_x) / cell) + 1
        cells_y = int((top_y - origin_y) / cell) + 1
        cell_start = np.zeros(cells_x * cells_y + 1, dtype=np.int64)
        for monomer in range(monomers):
            if is_small[monomer]:
                column = min(int((lower[monomer, 0] - origin_x) / cell), cells_x - 1)
                row = min(int((lower[monomer, 1] - origin_y) / cell), cells_y - 1)
                cell_of[monomer] = row * cells_x + column
                cell_start[cell_of[monomer] + 1] += 1
        for index in range(cells_x * cells_y):
            cell_start[index + 1] += cell_start[index]
        fill = cell_start[:-1].copy()
        cell_items = np.empty(small, dtype=np.int64)
        for monomer in range(monomers):
            if is_small[monomer]:
                cell_items[fill[cell_of[monomer]]] = monomer
                fill[cell_of[monomer]] += 1

    partners = np.empty(monomers, dtype=np.int64)
    for monomer in range(monomers):
        found = 0
        body = monomer_body[monomer]
        free = body_is_free[body]
        if not finite[monomer]:
            continue
        if is_large[monomer]:
            for other in range(monomer + 1, monomers):
                if (finite[other] and monomer_body[other] != body and (free or body_is_free[monomer_body[other]])
                        and _boxes_overlap(lower, upper, monomer, other)):
                    partners[found] = other
                    found += 1
        else:
            column = cell_of[monomer] % cells_x
            row = cell_of[monomer] // cells_x
            for neighbour_row in range(max(row - 1, 0), min(row + 2, cells_y)):
                for neighbour_column in range(max(column - 1, 0), min(column + 2, cells_x)):
                    neighbour = neighbour_row * cells_x + neighbour_column
                    for slot in range(cell_start[neighbour], cell_start[neighbour + 1]):
                        other = cell_items[slot]
                        if (other > monomer and monomer_body[other] != body
                                and (free or body_is_free[monomer_body[other]])
                                and _boxes_overlap(lower, upper, monomer, other)):
                            partners[found] = other
                            found += 1
            for other in large:
                if (other > monomer and monomer_body[other] != body
                        and (free or body_is_free[monomer_body[other]])
                        and _boxes_overlap(lower, upper, monomer, other)):
                    partners[found] = other
                    found += 1
        # insertion sort: a monomer has few partners
        for index in range(1, found):
            value = partners[index]
            position = index - 1
            while position >= 0 and partners[position] > value:
                partners[position + 1] = partners[position]
                position -= 1
            partners[position + 1] = value
        if size + found > len(first):
            capacity = 2 * (size + found)
            grown_first = np.empty(capacity, dtype=np.int64)
            grown_second = np.empty(capacity, dtype=np.int64)
            grown_first[:size] = first[:size]
            grown_second[:size] = second[:size]
            first, second = grown_first, grown_second
        for index in range(found):
            first[size] = monomer
            second[size] = partners[index]
            size += 1
    return first[:size].copy(), second[:size].copy()


#: Skin of the neighbour list: each stored box is the monomer's box widened by this fraction
#: of the median box side on every side.
SKIN_FRACTION = 0.05


@compiled
def current_neighbour_list(lower, upper, monomer_body, body_is_free, list_first, list_second, list_lower,
                           list_upper, list_hints):
    """The neighbour list for the current boxes: kept while it stays exact, else built anew.

    The list holds the :func:`candidate_pairs` of the boxes widened by the skin
    (``list_lower``, ``list_upper``). While every current box lies inside its widened box,
    two current boxes that overlap have overlapping widened boxes, so every candidate pair of
    the current boxes is on the list, in the order of :func:`candidate_pairs`; the list's
    other pairs are pairs whose current boxes do not overlap. Otherwise (or on the first call,
    with empty arrays) the list is built anew. The engine hands the whole list to the overlap
    kernel, whose box test finds those other pairs no contact
    (:func:`refdem.compiled.overlap.pair_overlap`): so the contacts are those of the
    candidate pairs, in the same order, and filtering the list first cost more (8–9 % of a
    compression step of the paper cells) than the kernel spends on the extra pairs.

    Parameters
    ----------
    lower, upper : ndarray, shape (M, 2)
        Current box corners [m].
    monomer_body : ndarray of int64, shape (M,); body_is_free : ndarray of bool, shape (B,)
    list_first, list_second : ndarray of int64, shape (L,)
    list_lower, list_upper : ndarray, shape (M, 2) or (0, 2)
        The neighbour list and its widened boxes [m].
    list_hints : ndarray of int64, shape (L, HINT_FIELDS)
        The overlap kernel's hint of every pair of the list.

    Returns
    -------
    list_first, list_second, list_lower, list_upper, list_hints
        The neighbour list of the current boxes (the arrays given, when they were kept); a
        rebuilt list takes the hints of its pairs that were on the old one (-1 for the others).
    """
    monomers = len(monomer_body)
    valid = len(list_lower) == monomers
    if valid:
        for monomer in range(monomers):
            # written so that NaN boxes rebuild the list
            if not (lower[monomer, 0] >= list_lower[monomer, 0] and lower[monomer, 1] >= list_lower[monomer, 1]
                    and upper[monomer, 0] <= list_upper[monomer, 0] and upper[monomer, 1] <= list_upper[monomer, 1]):
                valid = False
                break
    if not valid:
        skin = SKIN_FRACTION * _median_side(*_box_sides(lower, upper))
        list_lower = lower - skin
        list_upper = upper + skin
        first, second = candidate_pairs(list_lower, list_upper, monomer_body, body_is_free)
        list_hints = carried_hints(list_first, list_second, list_hints, first, second)
        list_first, list_second = first, second
    return list_first, list_second, list_lower, list_upper, list_hints


@compiled
def carried_hints(old_first, old_second, old_hints, first, second):
    """The hints of the pairs (first, second) taken from an older list of pairs and hints.

    Both lists are sorted by first and then by second (:func:`candidate_pairs`), so one merge
    finds the pairs they share. Returns an int64 array of the shape (len(first), H) of
    ``old_hints`` (len(old_first), H): the old hint of a shared pair, -1 for a new one.
    """
    hints = np.full((len(first), old_hints.shape[1]), -1, dtype=np.int64)
    cursor = 0
    for index in range(len(first)):
        while cursor < len(old_first) and (old_first[cursor] < first[index] or (
                old_first[cursor] == first[index] and old_second[cursor] < second[index])):
            cursor += 1
        if cursor < len(old_first) and old_first[cursor] == first[index] and old_second[cursor] == second[index]:
            for field in range(hints.shape[1]):
                hints[index, field] = old_hints[cursor, field]
    return hints
