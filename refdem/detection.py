"""Contact detection: which monomer pairs overlap, and their overlap geometry.

Two independent implementations give the same :class:`Contacts`:

- :func:`detect_vectorized`: sort-and-sweep broad phase and the batched overlap kernel
  (:mod:`refdem.overlap_batch`), all pairs at once.
- :func:`detect_plain`: the brute-force oracle of the broad phase and the readable one-pair
  overlap (:func:`refdem.geometry.overlap_unchecked`) in a Python loop.

Only monomers of different bodies are paired, and never two bodies that are both non-free
(walls do not push on each other). Pairs come out sorted (first < second), so that both
engines reduce forces in the same order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from refdem.broadphase import bounding_boxes, brute_force_pairs, sweep_and_prune
from refdem.overlap_batch import overlap_packed
from refdem.packed_polygons import PackedPolygons
from refdem.geometry import overlap_unchecked

KERNEL_BLOCK = 1024
"""Pairs per call of the overlap kernel: its working arrays then stay in the CPU cache
(measured: 2–3x faster per step at N = 1400–5600 than one call on all pairs)."""


@dataclass(frozen=True)
class Contacts:
    """C overlapping monomer pairs (area > 0); P = ``first``, Q = ``second``.

    Attributes
    ----------
    first, second : ndarray of int, shape (C,)
        Monomer indices, ``first < second``, sorted.
    area : ndarray, shape (C,)
        Overlap area A [m²].
    centroid : ndarray, shape (C, 2)
        Overlap centroid (the paper's force point) [m].
    normal : ndarray, shape (C, 2)
        Unit normal from P towards Q.
    area_gradient : ndarray, shape (C, 2)
        ``grad_{x_Q} A`` [m]; ``-chord_length * normal``.
    area_rate_moment : ndarray, shape (C,)
        [m²]; with the gradient gives the exact ``dA/dt``.
    chord_midpoint : ndarray, shape (C, 2), or None
        Only computed when the scene uses ``force_point = "chord_midpoint"``.
    """

    first: np.ndarray
    second: np.ndarray
    area: np.ndarray
    centroid: np.ndarray
    normal: np.ndarray
    area_gradient: np.ndarray
    area_rate_moment: np.ndarray
    chord_midpoint: np.ndarray | None

    @property
    def count(self) -> int:
        return len(self.first)


def _no_contacts(need_midpoint) -> Contacts:
    empty = np.zeros(0)
    return Contacts(
        first=np.zeros(0, dtype=np.int64), second=np.zeros(0, dtype=np.int64), area=empty,
        centroid=np.zeros((0, 2)), normal=np.zeros((0, 2)), area_gradient=np.zeros((0, 2)),
        area_rate_moment=empty, chord_midpoint=np.zeros((0, 2)) if need_midpoint else None,
    )


def _candidate_filter(pairs, monomer_body, body_is_free):
    first, second = pairs
    keep = body_is_free[monomer_body[first]] | body_is_free[monomer_body[second]]
    return first[keep], second[keep]


def detect_vectorized(world: PackedPolygons, world_centroid, monomer_body, body_is_free, need_midpoint):
    """All contacts at once (the fast engine).

    Parameters
    ----------
    world : PackedPolygons
        World vertices of all M monomers.
    world_centroid : ndarray, shape (M, 2)
        World monomer centroids (the containment normal follows their line).
    monomer_body : ndarray of int, shape (M,)
    body_is_free : ndarray of bool, shape (B,)
    need_midpoint : bool
        Compute ``chord_midpoint`` (only for ``force_point = "chord_midpoint"``).
    """
    boxes = bounding_boxes(world.x, world.y, world.count)
    first, second = _candidate_filter(
        sweep_and_prune(boxes.lower, boxes.upper, monomer_body), monomer_body, body_is_free
    )
    if len(first) == 0:
        return _no_contacts(need_midpoint)
    blocks = [
        overlap_packed(
            world.take(first[start:start + KERNEL_BLOCK]),
            world.take(second[start:start + KERNEL_BLOCK]),
            p_centroid=world_centroid[first[start:start + KERNEL_BLOCK]],
            q_centroid=world_centroid[second[start:start + KERNEL_BLOCK]],
            with_points=need_midpoint,
        )
        for start in range(0, len(first), KERNEL_BLOCK)
    ]
    batch = {
        name: np.concatenate([getattr(block, name) for block in blocks])
        for name in ("area", "centroid", "normal", "area_gradient", "area_rate_moment")
        + (("chord_midpoint",) if need_midpoint else ())
    }
    touching = np.flatnonzero(batch["area"] > 0.0)
    return Contacts(
        first=first[touching],
        second=second[touching],
        chord_midpoint=batch.pop("chord_midpoint")[touching] if need_midpoint else None,
        **{name: values[touching] for name, values in batch.items()},
    )


def detect_plain(world: PackedPolygons, world_centroid, monomer_body, body_is_free, need_midpoint):
    """The same contacts as :func:`detect_vectorized`, one pair at a time (the oracle engine).

    ``world_centroid`` is unused: the one-pair overlap computes the polygon centroids itself.
    """
    del world_centroid
    boxes = bounding_boxes(world.x, world.y, world.count)
    first, second = _candidate_filter(
        brute_force_pairs(boxes.lower, boxes.upper, monomer_body), monomer_body, body_is_free
    )
    rows = []
    for index_p, index_q in zip(first.tolist(), second.tolist()):
        polygon_p = np.column_stack([world.x[: world.count[index_p], index_p], world.y[: world.count[index_p], index_p]])
        polygon_q = np.column_stack([world.x[: world.count[index_q], index_q], world.y[: world.count[index_q], index_q]])
        result = overlap_unchecked(polygon_p, polygon_q)
        if result.area > 0.0:
            rows.append((index_p, index_q, result))
    def column(getter, shape):
        if not rows:
            return np.zeros((0, *shape))
        return np.array([getter(result) for _, _, result in rows], dtype=float).reshape(-1, *shape)
    return Contacts(
        first=np.array([row[0] for row in rows], dtype=np.int64),
        second=np.array([row[1] for row in rows], dtype=np.int64),
        area=column(lambda r: r.area, ()),
        centroid=column(lambda r: r.centroid, (2,)),
        normal=column(lambda r: r.normal, (2,)),
        area_gradient=column(lambda r: r.area_gradient, (2,)),
        area_rate_moment=column(lambda r: r.area_rate_moment, ()),
        chord_midpoint=column(lambda r: r.chord_midpoint, (2,)) if need_midpoint else None,
    )
