"""Benchmark of the public list API ``refdem.overlap_batch.overlap_many(list, list)``.

The same 3000 dodecagon pairs as ``test_overlap_kernel.py`` (0.1–3 % overlap), given as two
Python lists of (12, 2) arrays: the cost includes validating and packing every polygon. The
batched kernel on pre-packed polygons and the compiled one-pair overlap on the engine's
arrays are timed in the same run, next to it, so that the ratios list API / kernel do not
depend on the load of the machine.

Run with ``python -m pytest benchmarks/test_overlap_list_api.py --benchmark-enable -s`` or
``python benchmarks/test_overlap_list_api.py`` (prints µs per pair; run it from the
repository root with ``PYTHONPATH=.`` so that this checkout's refdem is the one imported).
"""

from __future__ import annotations

import numpy as np
import pytest

import gates
from refdem.compiled.overlap import overlap_pairs
from refdem.overlap_batch import overlap_many, overlap_packed
from refdem.packed_polygons import PackedPolygons
from test_overlap_kernel import PAIR_COUNT, dodecagon_pairs, make_dodecagon_pairs  # noqa: F401 (fixture)

#: Median ratio list API (without points) / vectorised kernel on packed polygons, measured on
#: the development machine (2 shared cores; 0.71 at load 4, 2026-12-23). Without points the
#: list API validates and packs, then runs the compiled one-pair overlap (numba), about 4 to
#: 7 times faster per pair than the vectorised kernel; the vectorised validation runs only for
#: polygons that the compiled test does not find plainly valid. The gate allows 1.5 times as
#: much for the noise.
MEASURED_RATIO = 0.71
RATIO_MARGIN = 1.5

#: The list API (without points) may cost at most this many times the compiled one-pair
#: overlap on the engine's own arrays: its validation and packing around the same kernel.
#: Measured 5.4 and 5.9 (two runs at load 4, 2026-12-23); it was 17.5 while every polygon went
#: through the vectorised validation, which the compiled test that the polygons are plainly
#: valid now skips.
COMPILED_KERNEL_RATIO = 10.0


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
    engine_arrays = _engine_arrays(packed_p, packed_q)
    samples = gates.alternated_seconds({
        "kernel": lambda: overlap_packed(packed_p, packed_q),
        "compiled": lambda: overlap_pairs(*engine_arrays, False),
        "listed": lambda: overlap_many(polygons_p, polygons_q, with_points=False),
        "listed_points": lambda: overlap_many(polygons_p, polygons_q),
    }, rounds, warm_calls=0)
    return {
        "kernel_us_per_pair": 1e6 * min(samples["kernel"]) / PAIR_COUNT,
        "list_api_us_per_pair": 1e6 * min(samples["listed"]) / PAIR_COUNT,
        "list_api_with_points_us_per_pair": 1e6 * min(samples["listed_points"]) / PAIR_COUNT,
        "compiled_kernel_us_per_pair": 1e6 * min(samples["compiled"]) / PAIR_COUNT,
        "list_api_over_kernel": gates.paired_ratio(samples, "listed", "kernel"),
        "list_api_over_compiled_kernel": gates.paired_ratio(samples, "listed", "compiled"),
    }


def _engine_arrays(packed_p: PackedPolygons, packed_q: PackedPolygons) -> tuple:
    """The compiled overlap's inputs as the engine holds them: one row per polygon (P then Q),
    the vertex counts, and the pairs (b, B + b)."""
    pairs = len(packed_p.count)
    return (np.ascontiguousarray(np.concatenate([packed_p.x.T, packed_q.x.T])),
            np.ascontiguousarray(np.concatenate([packed_p.y.T, packed_q.y.T])),
            np.concatenate([packed_p.count, packed_q.count]).astype(np.int64),
            np.arange(pairs, dtype=np.int64), np.arange(pairs, 2 * pairs, dtype=np.int64))


@pytest.fixture(scope="module")
def figures(dodecagon_pairs) -> dict:
    """:func:`measure`, once for both gates."""
    return measure(dodecagon_pairs)


def test_gate_list_api(figures):
    """Validation and packing must stay a fraction of the kernel's own cost."""
    print(", ".join(f"{name} {value:.2f}" for name, value in figures.items() if name.endswith("pair")))
    gates.check("overlap_many list API/kernel on packed polygons", figures["list_api_over_kernel"],
                at_most=RATIO_MARGIN * MEASURED_RATIO)


def test_gate_list_api_against_the_compiled_kernel(figures):
    """The list API stays within ten times the compiled one-pair overlap it runs."""
    gates.check("overlap_many list API/compiled one-pair overlap", figures["list_api_over_compiled_kernel"],
                at_most=COMPILED_KERNEL_RATIO)


if __name__ == "__main__":
    polygons_p, polygons_q = make_dodecagon_pairs()
    pairs = (polygons_p, polygons_q, PackedPolygons.from_polygons(polygons_p), PackedPolygons.from_polygons(polygons_q))
    for name, value in measure(pairs).items():
        print(f"{name}: {value:.2f}")
