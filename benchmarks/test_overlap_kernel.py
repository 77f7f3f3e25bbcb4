"""Benchmark of the convex–convex overlap kernels on 3000 slightly overlapping dodecagon pairs.

Run with ``python -m pytest benchmarks/test_overlap_kernel.py --benchmark-enable`` (the
default test run neither collects ``benchmarks/`` nor enables benchmarks), or for a quick
figure ``python benchmarks/test_overlap_kernel.py``, which prints µs per pair of both paths.

Pairs follow the paper's size distribution (eqs. 6–7, docs/model.md#particle-shapes): dodecagons inscribed in
ellipses with half axes a = r(1 + 0.5(u − 0.5))√ε, b = r(1 + 0.5(u' − 0.5))/√ε, r = 0.0055 m,
ε ∈ {1.0, 1.4, 1.8}, random orientations; Q is placed along a random direction from P at the
distance (found by bisection, shapely as the area oracle) where the overlap is a random
fraction in [0.001, 0.03] of the smaller polygon's area.
"""

from __future__ import annotations

import statistics

import numpy as np
import pytest
import shapely

import gates
from refdem.overlap_batch import overlap_packed
from refdem.packed_polygons import PackedPolygons
from refdem.geometry import overlap_unchecked

PAIR_COUNT = 3000
PLAIN_PAIR_COUNT = 300
BASE_RADIUS = 0.0055
ELONGATIONS = (1.0, 1.4, 1.8)
BISECTION_STEPS = 60
#: Threshold of the plain/vectorised cost per pair: measured 85–111 (CPU time, five runs on a
#: two-core machine at load 10–14; benchmarks/README.md, "Gates"); 60 is 0.7 of the lowest and
#: fails when the kernel loses a third of its speed against the plain path.
MINIMUM_SPEEDUP = 60.0


def dodecagon(rng: np.random.Generator, elongation: float) -> np.ndarray:
    """A (12, 2) dodecagon inscribed in a randomly sized, randomly turned ellipse (eqs. 6–7)."""
    half_axis_a = BASE_RADIUS * (1.0 + 0.5 * (rng.random() - 0.5)) * np.sqrt(elongation)
    half_axis_b = BASE_RADIUS * (1.0 + 0.5 * (rng.random() - 0.5)) / np.sqrt(elongation)
    theta = 2.0 * np.pi * np.arange(12) / 12.0
    vertices = np.stack([half_axis_a * np.cos(theta), half_axis_b * np.sin(theta)], axis=1)
    angle = rng.uniform(0.0, 2.0 * np.pi)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return vertices @ rotation.T


def make_dodecagon_pairs(count: int = PAIR_COUNT, seed: int = 20240601) -> tuple[list, list]:
    """``count`` pairs (P, Q) of dodecagons overlapping by 0.1–3 % of the smaller area.

    Returns
    -------
    tuple of two lists of (12, 2) arrays
        P centred at the origin, Q shifted along a random unit direction.
    """
    rng = np.random.default_rng(seed)
    polygons_p = [dodecagon(rng, ELONGATIONS[rng.integers(3)]) for _ in range(count)]
    shapes_q = [dodecagon(rng, ELONGATIONS[rng.integers(3)]) for _ in range(count)]
    target = rng.uniform(0.001, 0.03, size=count)
    direction_angle = rng.uniform(0.0, 2.0 * np.pi, size=count)
    direction = np.stack([np.cos(direction_angle), np.sin(direction_angle)], axis=1)
    geometry_p = shapely.polygons(np.array(polygons_p))
    smaller_area = np.minimum(shapely.area(geometry_p), shapely.area(shapely.polygons(np.array(shapes_q))))
    near = np.zeros(count)
    far = np.full(count, 4.0 * BASE_RADIUS * np.sqrt(max(ELONGATIONS)))
    for _ in range(BISECTION_STEPS):
        middle = 0.5 * (near + far)
        shifted = np.array(shapes_q) + (middle[:, None] * direction)[:, None, :]
        fraction = shapely.area(shapely.intersection(geometry_p, shapely.polygons(shifted))) / smaller_area
        too_deep = fraction > target
        near = np.where(too_deep, middle, near)
        far = np.where(too_deep, far, middle)
    distance = 0.5 * (near + far)
    polygons_q = [shape + distance[b] * direction[b] for b, shape in enumerate(shapes_q)]
    return polygons_p, polygons_q


@pytest.fixture(scope="module")
def dodecagon_pairs():
    """The benchmark pairs as lists and packed."""
    polygons_p, polygons_q = make_dodecagon_pairs()
    return (
        polygons_p,
        polygons_q,
        PackedPolygons.from_polygons(polygons_p),
        PackedPolygons.from_polygons(polygons_q),
    )


def run_plain(polygons_p: list, polygons_q: list) -> list:
    """The plain path: one ``overlap_unchecked`` per pair in a Python loop."""
    return [overlap_unchecked(p, q) for p, q in zip(polygons_p, polygons_q)]


def test_overlap_packed_vectorised(benchmark, dodecagon_pairs):
    _, _, packed_p, packed_q = dodecagon_pairs
    result = benchmark(overlap_packed, packed_p, packed_q)
    benchmark.extra_info["pairs"] = PAIR_COUNT
    assert np.all(result.area > 0.0)


def test_overlap_packed_with_points(benchmark, dodecagon_pairs):
    _, _, packed_p, packed_q = dodecagon_pairs
    result = benchmark(overlap_packed, packed_p, packed_q, with_points=True)
    benchmark.extra_info["pairs"] = PAIR_COUNT
    assert np.all(result.point_count == 2)


def test_overlap_plain_loop(benchmark, dodecagon_pairs):
    polygons_p, polygons_q, _, _ = dodecagon_pairs
    result = benchmark(run_plain, polygons_p[:PLAIN_PAIR_COUNT], polygons_q[:PLAIN_PAIR_COUNT])
    benchmark.extra_info["pairs"] = PLAIN_PAIR_COUNT
    assert all(overlap.area > 0.0 for overlap in result)


def measure(dodecagon_pairs, vectorised_kernel=overlap_packed, rounds: int = 7) -> dict:
    """µs per pair of both paths and their ratio, measured in the same run.

    The vectorised kernel (on all pairs) and the plain loop (on the first
    ``PLAIN_PAIR_COUNT`` pairs), each the fastest of 3 calls, alternate round by round
    (:func:`gates.alternated_seconds`), so that both see the same load of the shared machine;
    the times are medians over the rounds, the speed-up the median of the per-round ratios.
    ``vectorised_kernel`` replaces :func:`refdem.overlap_batch.overlap_packed` (same signature).
    """
    polygons_p, polygons_q, packed_p, packed_q = dodecagon_pairs
    plain_p, plain_q = polygons_p[:PLAIN_PAIR_COUNT], polygons_q[:PLAIN_PAIR_COUNT]
    samples = gates.alternated_seconds(
        {"vectorised": lambda: vectorised_kernel(packed_p, packed_q), "plain": lambda: run_plain(plain_p, plain_q)},
        rounds, warm_calls=0, timed_calls=3,
    )
    return {
        "vectorised_us_per_pair": 1e6 * statistics.median(samples["vectorised"]) / PAIR_COUNT,
        "plain_us_per_pair": 1e6 * statistics.median(samples["plain"]) / PLAIN_PAIR_COUNT,
        "speedup": gates.paired_ratio(samples, "plain", "vectorised") * PAIR_COUNT / PLAIN_PAIR_COUNT,
    }


def speedup_gate(dodecagon_pairs, vectorised_kernel=overlap_packed, rounds: int = 7) -> gates.GateResult:
    """Check the per-pair speed-up of ``vectorised_kernel`` over the plain loop."""
    figures = measure(dodecagon_pairs, vectorised_kernel, rounds)
    print(f"overlap kernel: vectorised {figures['vectorised_us_per_pair']:.2f} µs/pair, "
          f"plain {figures['plain_us_per_pair']:.1f} µs/pair")
    return gates.check("plain/vectorised overlap per pair", figures["speedup"], at_least=MINIMUM_SPEEDUP)


def test_gate_overlap_speedup(benchmark, dodecagon_pairs):
    result = benchmark.pedantic(speedup_gate, args=(dodecagon_pairs,), rounds=1, iterations=1)
    benchmark.extra_info["speedup"] = result.ratio


def test_gate_fails_for_a_slowed_down_kernel(dodecagon_pairs):
    polygons_p, polygons_q, _, _ = dodecagon_pairs

    def slowed_kernel(packed_p, packed_q):
        """The batched kernel, then the plain loop on a tenth of the pairs: ratio about 9."""
        run_plain(polygons_p[:PLAIN_PAIR_COUNT], polygons_q[:PLAIN_PAIR_COUNT])
        return overlap_packed(packed_p, packed_q)

    print("[gate] the next gate runs a slowed-down overlap kernel and must FAIL:")
    with pytest.raises(gates.GateFailure, match="FAIL"):
        speedup_gate(dodecagon_pairs, slowed_kernel, rounds=3)


if __name__ == "__main__":
    pairs_p, pairs_q = make_dodecagon_pairs()
    speedup_gate((pairs_p, pairs_q, PackedPolygons.from_polygons(pairs_p), PackedPolygons.from_polygons(pairs_q)))
