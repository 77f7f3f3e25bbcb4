"""Broad phase: candidate monomer pairs from axis-aligned bounding boxes.

The broad phase reduces the M² monomer pairs to those whose axis-aligned bounding boxes
overlap; only these go on to the narrow phase (the exact convex overlap of docs/model.md#overlap-geometry). Two
searches return identical results:

- :func:`sweep_and_prune`, the vectorised sort-and-sweep used by the engine, and
- :func:`brute_force_pairs`, the O(M²) oracle that tests compare it with.

Conventions shared by both
--------------------------
- Boxes are closed: two boxes that only touch (an upper bound equal to a lower bound) overlap.
- Monomers of one body never interact (docs/model.md#bodies-monomers-and-clusters), so a pair
  whose owners are equal is dropped.
- A pair is returned once, as ``first < second`` (monomer indices), and the pairs are sorted
  lexicographically, by ``first`` and then by ``second``.
"""

from typing import NamedTuple

import numpy as np

__all__ = [
    "BoundingBoxes",
    "CandidatePairs",
    "bounding_boxes",
    "brute_force_pairs",
    "sweep_and_prune",
]


class CandidatePairs(NamedTuple):
    """Monomer pairs whose bounding boxes overlap.

    Attributes
    ----------
    first : numpy.ndarray, shape (K,), int64
        Smaller monomer index of each pair.
    second : numpy.ndarray, shape (K,), int64
        Larger monomer index of each pair; ``first < second`` element-wise, and the pairs are
        sorted by ``first``, then by ``second``.
    """

    first: np.ndarray
    second: np.ndarray


class BoundingBoxes(NamedTuple):
    """Axis-aligned bounding boxes of M monomers.

    Attributes
    ----------
    lower : numpy.ndarray, shape (M, 2), float64
        (x, y) of each box's lower-left corner.
    upper : numpy.ndarray, shape (M, 2), float64
        (x, y) of each box's upper-right corner; ``upper >= lower`` element-wise.
    """

    lower: np.ndarray
    upper: np.ndarray


def bounding_boxes(x, y, count, margin=0.0):
    """Axis-aligned bounding boxes of padded polygons.

    Parameters
    ----------
    x, y : array_like, shape (n_max, M)
        World vertex coordinates, vertex index first and polygon index last. Slots at and past
        ``count[m]`` in column m are padding; they are ignored whatever they hold (the
        geometry module fills them with copies of vertex 0, which would also give the right
        box).
    count : array_like, shape (M,), int
        Number of real vertices of each polygon, ``1 <= count <= n_max``.
    margin : float, optional
        Non-negative distance added on every side of every box (a skin, so that the pair list
        stays valid while boxes move by less than ``margin``). Default 0.

    Returns
    -------
    BoundingBoxes
        ``lower`` and ``upper``, each (M, 2) float64.

    Raises
    ------
    ValueError
        If ``x`` and ``y`` are not 2-D arrays of one shape, ``count`` is not (M,) integers in
        [1, n_max], a real vertex is not finite, or ``margin`` is negative or not finite.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    count = np.asarray(count)
    if x.ndim != 2 or x.shape != y.shape:
        raise ValueError(
            f"vertex arrays x and y must be 2-D of one shape (n_max, M); got {x.shape} and {y.shape}"
        )
    vertex_slots, polygon_count = x.shape
    if count.shape != (polygon_count,) or not np.issubdtype(count.dtype, np.integer):
        raise ValueError(
            f"count must be an integer array of shape ({polygon_count},); "
            f"got shape {count.shape}, dtype {count.dtype}"
        )
    if polygon_count and (count.min() < 1 or count.max() > vertex_slots):
        raise ValueError(f"count must lie in [1, n_max={vertex_slots}]; got [{count.min()}, {count.max()}]")
    if not (np.isfinite(margin) and margin >= 0.0):
        raise ValueError(f"margin must be a finite non-negative number; got {margin}")
    is_real_vertex = np.arange(vertex_slots)[:, np.newaxis] < count[np.newaxis, :]
    real_x = np.where(is_real_vertex, x, x[:1])
    real_y = np.where(is_real_vertex, y, y[:1])
    if not (np.isfinite(real_x).all() and np.isfinite(real_y).all()):
        raise ValueError("vertex coordinates must be finite (found NaN or infinity in a real vertex)")
    lower = np.stack((real_x.min(axis=0), real_y.min(axis=0)), axis=1) - margin
    upper = np.stack((real_x.max(axis=0), real_y.max(axis=0)), axis=1) + margin
    return BoundingBoxes(lower=lower, upper=upper)


def _validated_boxes(lower, upper, owner):
    """Return ``lower``, ``upper`` as float64 (M, 2) and ``owner`` as int64 (M,), or raise."""
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    owner = np.asarray(owner)
    if lower.ndim != 2 or lower.shape[1] != 2 or lower.shape != upper.shape:
        raise ValueError(
            f"box corners lower and upper must both have shape (M, 2); got {lower.shape} and {upper.shape}"
        )
    if owner.shape != (lower.shape[0],) or not np.issubdtype(owner.dtype, np.integer):
        raise ValueError(
            f"owner must be an integer array of shape ({lower.shape[0]},); "
            f"got shape {owner.shape}, dtype {owner.dtype}"
        )
    if not (np.isfinite(lower).all() and np.isfinite(upper).all()):
        raise ValueError("box corners must be finite (found NaN or infinity)")
    inverted = np.flatnonzero((upper < lower).any(axis=1))
    if inverted.size:
        raise ValueError(f"box upper corner below lower corner for monomer(s) {inverted[:10].tolist()}")
    return lower, upper, owner.astype(np.int64, copy=False)


def _canonical_pairs(first, second, box_count):
    """Order each pair as (smaller, larger) and sort the pairs lexicographically.

    Indices lie in ``0 … box_count − 1``, so the exact int64 key ``smaller · box_count +
    larger`` orders the pairs as (smaller, larger) does: one sort of one key array, then the
    indices back by division. On the pairs of the benchmark packings, in the order the sweep
    gives them, this took 18 and 71 µs for 3 432 and 13 993 pairs against 27 and 186 µs for a
    two-key ``np.lexsort`` and its gathers (measured on 2026-12-24).
    """
    smaller = np.minimum(first, second).astype(np.int64, copy=False)
    larger = np.maximum(first, second).astype(np.int64, copy=False)
    first_sorted, second_sorted = np.divmod(np.sort(smaller * box_count + larger), box_count)
    return CandidatePairs(first=first_sorted, second=second_sorted)


def _sweep_axis(lower, upper):
    """Axis (0 = x, 1 = y) along which the box centres have the larger variance; x on a tie."""
    with np.errstate(over="ignore", invalid="ignore"):  # either axis is right if this overflows
        centre_variance = (0.5 * lower + 0.5 * upper).var(axis=0)
    return 0 if centre_variance[0] >= centre_variance[1] else 1


def _band_indices(lower, upper):
    """Band of each box's lower and upper bound along one axis, bands of equal width.

    The band width is the median box extent (so a typical box spans one or two bands), but
    never less than the full range divided by the box count (so there are at most M + 1
    bands). A zero width (all intervals are one point) or an overflowing range gives one
    band. ``band = floor((coordinate − minimum) / width)`` is a non-decreasing function of the
    coordinate even after rounding, so ``band(max(a, b)) = max(band(a), band(b))``.

    Parameters
    ----------
    lower, upper : numpy.ndarray, shape (M,)
        Interval bounds along the banded axis, ``upper >= lower``, M ≥ 1.

    Returns
    -------
    lower_band, upper_band : numpy.ndarray, shape (M,), int64
        Bands containing ``lower`` and ``upper``; ``lower_band <= upper_band``.
    """
    minimum = lower.min()
    with np.errstate(over="ignore"):  # an infinite width is handled below
        full_range = upper.max() - minimum
        band_width = max(float(np.median(upper - lower)), full_range / lower.shape[0])
    if band_width == 0.0 or not np.isfinite(band_width):
        zero_band = np.zeros(lower.shape[0], dtype=np.int64)
        return zero_band, zero_band
    lower_band = np.floor((lower - minimum) / band_width).astype(np.int64)
    upper_band = np.floor((upper - minimum) / band_width).astype(np.int64)
    return lower_band, upper_band


def _expand_ranges(range_start, range_length):
    """Every element of a set of integer ranges, without a Python loop.

    Parameters
    ----------
    range_start, range_length : numpy.ndarray, shape (K,), int
        Range k holds ``range_start[k] … range_start[k] + range_length[k] − 1``;
        ``range_length >= 0``.

    Returns
    -------
    range_index, member : numpy.ndarray, shape (sum(range_length),), int64
        For each element: the range it belongs to and its value.
    """
    range_index = np.repeat(np.arange(range_start.shape[0]), range_length)
    offset_in_range = np.arange(range_index.shape[0]) - np.repeat(
        np.cumsum(range_length) - range_length, range_length
    )
    return range_index, range_start[range_index] + offset_in_range


def sweep_and_prune(lower, upper, owner):
    """Monomer pairs with overlapping bounding boxes and different owners, by banded sort-and-sweep.

    A single sweep along one axis of a dense 2-D packing of M boxes tests every box against a
    whole strip of about √M boxes (O(M^1.5) work). So the cross axis is first cut into bands
    about one box wide, each box is copied into every band it spans, and the sweep runs in all
    bands at once:

    1. The copies are sorted by (band, lower bound on the sweep axis). Both enter one exact
       int64 key: the band times (M + 1) plus the rank of the lower bound among all lower
       bounds; an upper bound gets the rank "number of lower bounds ≤ it", so that comparing
       ranks is comparing coordinates, ties included.
    2. For the copy at sorted position p, the later copies in the same band that overlap it on
       the sweep axis are exactly positions p+1 … end_p − 1 (one ``np.searchsorted`` for all
       copies); these ranges are expanded into pairs without a Python loop.
    3. A pair is kept if the boxes overlap on the cross axis, their owners differ, and the band
       is the one holding the larger of their two lower bounds on the cross axis, so that a
       pair met in several bands is returned once.

    The work is O(R log R + P), with R the number of copies (about 2M for boxes of similar
    size) and P the pairs that overlap on the sweep axis within a band. A wall box that spans
    the whole cell adds at most one copy per band and, per band, at most the boxes of that
    band, so walls keep the cost linear in M. Boxes much larger than the median box are
    copied into many bands: a packing of mostly such boxes costs more, not wrong answers.

    The sweep axis is the one along which the box centres have the larger variance (x on a
    tie); the bands cut the other axis.

    Parameters
    ----------
    lower, upper : array_like, shape (M, 2)
        Lower-left and upper-right corners of the monomers' axis-aligned bounding boxes,
        ``upper >= lower``; boxes are closed, so touching boxes overlap.
    owner : array_like, shape (M,), int
        Body index of each monomer; pairs of monomers of one body are not returned
        (docs/model.md#bodies-monomers-and-clusters).

    Returns
    -------
    CandidatePairs
        ``first``, ``second`` (K,) int64 monomer indices, ``first < second``, sorted by
        ``first`` then ``second``; identical to :func:`brute_force_pairs`.

    Raises
    ------
    ValueError
        If the shapes do not match, ``owner`` is not integer, a corner is not finite or a box
        has ``upper < lower``.
    """
    lower, upper, owner = _validated_boxes(lower, upper, owner)
    box_count = lower.shape[0]
    if box_count < 2:
        empty = np.zeros(0, dtype=np.int64)
        return CandidatePairs(first=empty, second=empty.copy())
    sweep_axis = _sweep_axis(lower, upper)
    cross_axis = 1 - sweep_axis

    sorted_sweep_lower = np.sort(lower[:, sweep_axis])
    lower_rank = np.searchsorted(sorted_sweep_lower, lower[:, sweep_axis], side="right")
    upper_rank = np.searchsorted(sorted_sweep_lower, upper[:, sweep_axis], side="right")
    lower_band, upper_band = _band_indices(lower[:, cross_axis], upper[:, cross_axis])

    copy_box, copy_band = _expand_ranges(lower_band, upper_band - lower_band + 1)
    key_stride = box_count + 1
    copy_key = copy_band * key_stride + lower_rank[copy_box]
    order = np.argsort(copy_key)
    copy_box = copy_box[order]
    copy_band = copy_band[order]
    range_end = np.searchsorted(
        copy_key[order], copy_band * key_stride + upper_rank[copy_box], side="right"
    )
    range_start = np.arange(1, copy_box.shape[0] + 1)
    first_position, second_position = _expand_ranges(range_start, range_end - range_start)

    first = copy_box[first_position]
    second = copy_box[second_position]
    keep = (
        (lower[first, cross_axis] <= upper[second, cross_axis])
        & (lower[second, cross_axis] <= upper[first, cross_axis])
        & (owner[first] != owner[second])
        & (copy_band[first_position] == np.maximum(lower_band[first], lower_band[second]))
    )
    return _canonical_pairs(first[keep], second[keep], box_count)


def brute_force_pairs(lower, upper, owner):
    """Monomer pairs with overlapping bounding boxes and different owners, by testing all pairs.

    The O(M²) oracle for :func:`sweep_and_prune`: it forms the full M × M overlap matrix
    (closed intervals on both axes) and keeps the strict upper triangle. Memory is M² bytes
    several times over, so use it for tests, not for large M.

    Parameters
    ----------
    lower, upper : array_like, shape (M, 2)
        Lower-left and upper-right corners of the boxes, ``upper >= lower``.
    owner : array_like, shape (M,), int
        Body index of each monomer.

    Returns
    -------
    CandidatePairs
        ``first``, ``second`` (K,) int64, ``first < second``, sorted by ``first`` then
        ``second``.

    Raises
    ------
    ValueError
        As :func:`sweep_and_prune`.
    """
    lower, upper, owner = _validated_boxes(lower, upper, owner)
    overlaps = np.ones((lower.shape[0], lower.shape[0]), dtype=bool)
    for axis in (0, 1):
        overlaps &= lower[:, np.newaxis, axis] <= upper[np.newaxis, :, axis]
        overlaps &= lower[np.newaxis, :, axis] <= upper[:, np.newaxis, axis]
    overlaps &= owner[:, np.newaxis] != owner[np.newaxis, :]
    first, second = np.nonzero(np.triu(overlaps, k=1))
    return CandidatePairs(first=first.astype(np.int64), second=second.astype(np.int64))
