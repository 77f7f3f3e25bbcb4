"""Benchmark of the public list API ``refdem.overlap_batch.overlap_many(list, list)``.

The same 3000 dodecagon pairs as ``test_overlap_kernel.py`` (0.1–3 % overlap), given as two
Python lists of (12, 2) arrays: the cost includes validating and packing every polygon. The
batched kernel on pre-packed polygons is timed in the same run, next to it, so that the
ratio list API / kernel does not depend on the load of the machine.

Run with ``python -m pytest benchmarks/test_overlap_list_api.py --benchmark-enable -s`` or
``python benchmarks/test_overlap_list_api.py`` (prints µs per pair; run it from the
repository root with ``PYTHONPATH=.`` so that this checkout's refdem is the one imported).
"""

from __future__ import annotations

import numpy as np

import gates
from refdem.overlap_batch import overlap_many, overlap_packed
from refdem.packed_polygons import PackedPolygons
from test_overlap_kernel import PAIR_COUNT, dodecagon_pairs, make_dodecagon_pairs  # noqa: F401 (fixture)

#: Median ratio list API (without points) / vectorised kernel on packed polygons, measured on
#: the development machine (2 shared cores; 1.02, 1.05, 1.02 in CPU time, three runs at load
#: 5–6). Without points the list API validates and packs, then runs the compiled one-pair
#: overlap (numba), about 4 times faster per pair than the vectorised kernel: validation and
#: packing are now two thirds of its cost. The gate allows 1.5 times as much for the noise.
MEASURED_RATIO = 1.05
RATIO_MARGIN = 1.5


def test_overlap_many_list_api(benchmark, dodecagon_pairs):
    polygons_p, polygons_q, _, _ = dodecagon_pairs
    result = benchmark(overlap_many, polygons_p, polygons_q, with_points=False)
    benchmark.extra_info["pairs"] = PAIR_COUNT
    assert np.all(result.area > 0.0)


def test_overlap_many_list_api_with_points(benchmark, dodecagon_pairs):
    polygons_p, polygons_q, _, _ = dodecagon_pairs
    result = benchmark(overlap_many, polygons_p, polygons_q)
    benchmark.extra_info["pairs"] = PAIR_COUNT
    assert np.all(result.point_count == 2)


def measure(dodecagon_pairs, rounds: int = 15) -> dict:
    """µs per pair of the list API (without and with points) and of the kernel on packed
    polygons, alternated round by round in one run (:func:`gates.alternated_seconds`); the
    fastest round of each, and the median of the per-round ratios."""
    polygons_p, polygons_q, packed_p, packed_q = dodecagon_pairs
    samples = gates.alternated_seconds({
        "kernel": lambda: overlap_packed(packed_p, packed_q),
        "listed": lambda: overlap_many(polygons_p, polygons_q, with_points=False),
        "listed_points": lambda: overlap_many(polygons_p, polygons_q),
    }, rounds, warm_calls=0)
    return {
        "kernel_us_per_pair": 1e6 * min(samples["kernel"]) / PAIR_COUNT,
        "list_api_us_per_pair": 1e6 * min(samples["listed"]) / PAIR_COUNT,
        "list_api_with_points_us_per_pair": 1e6 * min(samples["listed_points"]) / PAIR_COUNT,
        "list_api_over_kernel": gates.paired_ratio(samples, "listed", "kernel"),
    }


def test_gate_list_api(dodecagon_pairs):
    """Validation and packing must stay a fraction of the kernel's own cost."""
    figures = measure(dodecagon_pairs)
    print(", ".join(f"{name} {value:.2f}" for name, value in figures.items() if name.endswith("pair")))
    gates.check("overlap_many list API/kernel on packed polygons", figures["list_api_over_kernel"],
                at_most=RATIO_MARGIN * MEASURED_RATIO)


if __name__ == "__main__":
    polygons_p, polygons_q = make_dodecagon_pairs()
    pairs = (polygons_p, polygons_q, PackedPolygons.from_polygons(polygons_p), PackedPolygons.from_polygons(polygons_q))
    for name, value in measure(pairs).items():
        print(f"{name}: {value:.2f}")
