"""Benchmarks of the broad phase on dense packings of dodecagon-sized boxes inside four walls.

Run with ``python -m pytest benchmarks/test_broadphase.py --benchmark-enable``. The gate test
(:func:`test_gate_sweep_and_prune_cost_grows_linearly`) also runs without ``--benchmark-enable``.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import gates
from refdem.broadphase import bounding_boxes, sweep_and_prune

BASE_RADIUS = 0.0055  # m, docs/model.md#particle-shapes
PACKING_FRACTION = 0.85  # area fraction of a dense assembly of slightly overlapping soft polygons
WALL_THICKNESS = 10 * BASE_RADIUS


def dense_packing_boxes(particle_count, seed=0):
    """Boxes of random dodecagons (docs/model.md#particle-shapes, ε = 1) on a jittered square grid, plus four walls.

    Returns ``lower`` (M + 4, 2), ``upper`` (M + 4, 2) and ``owner`` (M + 4,), one body per
    dodecagon and one per wall (floor, lid, left, right, spanning the cell and overlapping at
    its corners).
    """
    rng = np.random.default_rng(seed)
    half_axis_a = BASE_RADIUS * (1 + 0.5 * (rng.uniform(size=particle_count) - 0.5))
    half_axis_b = BASE_RADIUS * (1 + 0.5 * (rng.uniform(size=particle_count) - 0.5))
    orientation = rng.uniform(0, 2 * np.pi, particle_count)
    columns = int(np.ceil(np.sqrt(particle_count)))
    spacing = np.sqrt(3 * BASE_RADIUS**2 / PACKING_FRACTION)  # dodecagon area 3ab, docs/model.md#particle-shapes
    cell = np.arange(particle_count)
    centre = spacing * (np.stack((cell % columns, cell // columns), axis=1) + 0.5)
    centre += rng.uniform(-0.05, 0.05, centre.shape) * BASE_RADIUS

    vertex_angle = 2 * np.pi * np.arange(12)[:, np.newaxis] / 12
    body_x = half_axis_a * np.cos(vertex_angle)
    body_y = half_axis_b * np.sin(vertex_angle)
    cosine, sine = np.cos(orientation), np.sin(orientation)
    world_x = centre[:, 0] + cosine * body_x - sine * body_y
    world_y = centre[:, 1] + sine * body_x + cosine * body_y
    lower, upper = bounding_boxes(world_x, world_y, np.full(particle_count, 12))

    side = spacing * columns
    near, far = -WALL_THICKNESS, side + WALL_THICKNESS
    wall_lower = np.array([[near, near], [near, side], [near, near], [side, near]])
    wall_upper = np.array([[far, 0.0], [far, far], [0.0, far], [far, far]])
    return (
        np.concatenate((lower, wall_lower)),
        np.concatenate((upper, wall_upper)),
        np.arange(particle_count + 4),
    )


@pytest.mark.parametrize("particle_count", [1400, 5600])
def test_sweep_and_prune(benchmark, particle_count):
    lower, upper, owner = dense_packing_boxes(particle_count)
    pairs = benchmark(sweep_and_prune, lower, upper, owner)
    benchmark.extra_info["pairs"] = int(pairs.first.size)
    # Each dodecagon's box overlaps its 8 grid neighbours' at most, so fewer than 4 pairs per box.
    assert pairs.first.size < 4 * len(owner)


@pytest.mark.parametrize("particle_count", [1400, 5600])
def test_bounding_boxes(benchmark, particle_count):
    rng = np.random.default_rng(1)
    x = rng.uniform(size=(12, particle_count))
    y = rng.uniform(size=(12, particle_count))
    count = np.full(particle_count, 12)
    boxes = benchmark(bounding_boxes, x, y, count, 0.0)
    assert boxes.lower.shape == (particle_count, 2)


#: cost(5604 boxes)/cost(1404 boxes): linear work gives 4, the sort's log M factor ≈ 4.8 at
#: these sizes in the worst case; 6 leaves room for timer noise but fails for quadratic growth
#: (16) or a quadratic wall term. Measured 4.4–5.0 (CPU time, twelve runs at load 10–14), and
#: 4.36–4.38 on 2026-12-24 in the process of :data:`KEPT_MEMORY`.
QUADRUPLING_LIMIT = 6.0
SMALL_CALLS = 4

#: The gate times in a child process whose C library (glibc) keeps freed memory instead of
#: giving it back to the kernel: there the temporaries of 5604 boxes, above glibc's 128 KiB
#: mmap threshold, are faulted in afresh on every call (291 page faults, 0.5 ms of 2.2 ms on
#: 2026-12-24) while those of 1404 boxes, below it, never are. That step at the threshold is
#: the host kernel's cost, not growth of the algorithm, and it made the ratio 6.0–6.7 there.
KEPT_MEMORY = {"MALLOC_TRIM_THRESHOLD_": str(32 << 20), "MALLOC_MMAP_THRESHOLD_": str(32 << 20)}


def sweep_and_prune_samples() -> dict:
    """Seconds per call of sort-and-sweep at M = 1404 and 5604 boxes, alternated round by round."""
    small = dense_packing_boxes(1400)
    large = dense_packing_boxes(5600)
    # One timed sample of the small packing is SMALL_CALLS calls, so that both samples last
    # about as long and are as likely to be interrupted by another job (which evicts caches).
    samples = gates.alternated_seconds(
        {1400: lambda: [sweep_and_prune(*small) for _ in range(SMALL_CALLS)], 5600: lambda: sweep_and_prune(*large)},
        rounds=15, warm_calls=1, timed_calls=5,
    )
    samples[1400] = [seconds / SMALL_CALLS for seconds in samples[1400]]
    return samples


def test_gate_sweep_and_prune_cost_grows_linearly():
    root = Path(__file__).resolve().parent.parent
    environment = {**os.environ, **KEPT_MEMORY,
                   "PYTHONPATH": os.pathsep.join(filter(None, (str(root), os.environ.get("PYTHONPATH"))))}
    child = subprocess.run([sys.executable, __file__], env=environment, capture_output=True, text=True, check=True)
    samples = {int(size): seconds for size, seconds in json.loads(child.stdout).items()}
    ratio = gates.paired_ratio(samples, 5600, 1400)
    print(f"sweep_and_prune: {1e6 * min(samples[1400]):.0f} µs at M = 1404, {1e6 * min(samples[5600]):.0f} µs "
          f"at M = 5604 (fastest), exponent {np.log(ratio) / np.log(4):.2f}")
    gates.check("sweep_and_prune cost(M = 5604)/cost(M = 1404)", ratio, at_most=QUADRUPLING_LIMIT)


if __name__ == "__main__":
    print(json.dumps(sweep_and_prune_samples()))
