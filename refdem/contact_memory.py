"""Per-contact memory: the Cundall–Strack spring and the previous overlap area.

A contact is keyed by its monomer pair, ``key = first * M + second`` (first < second). The
memory of a pair is created (at zero) when the pair starts touching and deleted when it stops
(docs/model.md#friction): :meth:`ContactMemory.recall` returns zeros for keys it has not seen, and
:meth:`ContactMemory.remember` replaces the whole table by the current contacts.

The memory exists only when a scene needs it: with the effect ``friction`` (the spring) or
with ``normal_damping`` and ``area_rate = "backward"`` (the previous area).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def pair_keys(first, second, monomer_count: int) -> np.ndarray:
    """Unique int64 keys of monomer pairs (C,), increasing with (first, second)."""
    return np.asarray(first, dtype=np.int64) * monomer_count + np.asarray(second, dtype=np.int64)


@dataclass(frozen=True)
class ContactMemory:
    """Sorted keys (K,) with the spring ``xi`` (K,) [N] and overlap area (K,) [m²] of each."""

    keys: np.ndarray
    spring: np.ndarray
    area: np.ndarray

    @classmethod
    def empty(cls) -> "ContactMemory":
        return cls(np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))

    def recall(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spring and previous area for ``keys`` (C,); zeros for contacts that are new."""
        if len(self.keys) == 0:
            return np.zeros(len(keys)), np.zeros(len(keys))
        position = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
        known = self.keys[position] == keys
        return np.where(known, self.spring[position], 0.0), np.where(known, self.area[position], 0.0)

    @staticmethod
    def remember(keys: np.ndarray, spring: np.ndarray, area: np.ndarray) -> "ContactMemory":
        """The memory of exactly the current contacts (keys must be sorted)."""
        return ContactMemory(np.array(keys, dtype=np.int64), np.array(spring, dtype=float), np.array(area, dtype=float))
