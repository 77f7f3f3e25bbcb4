"""Benchmarks of the broad phase on dense packings of dodecagon-sized boxes inside four walls.

Run with ``python -m pytest benchmarks/test_broadphase.py --benchmark-enable``. The gate test
(:func:`test_sweep_and_prune_cost_grows_linearly`) also runs without ``--benchmark-enable``.
"""

import timeit

import numpy as np
import pytest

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


def fastest_call_seconds(function, arguments, calls_per_sample, samples):
    """Smallest mean time of one call over ``samples`` samples of ``calls_per_sample`` calls."""
    sample_seconds = timeit.repeat(lambda: function(*arguments), number=calls_per_sample, repeat=samples)
    return min(sample_seconds) / calls_per_sample


def test_sweep_and_prune_cost_grows_linearly():
    small = dense_packing_boxes(1400)
    large = dense_packing_boxes(5600)
    small_seconds = []
    large_seconds = []
    for _ in range(10):  # interleaved, so that both sizes see the same load on the shared machine
        small_seconds.append(fastest_call_seconds(sweep_and_prune, small, 20, 3))
        large_seconds.append(fastest_call_seconds(sweep_and_prune, large, 5, 3))
    cost_ratio = min(large_seconds) / min(small_seconds)
    exponent = np.log(cost_ratio) / np.log(4)
    print(
        f"sweep_and_prune: {1e6 * min(small_seconds):.0f} µs at M = 1404, "
        f"{1e6 * min(large_seconds):.0f} µs at M = 5604, ratio {cost_ratio:.2f}, exponent {exponent:.2f}"
    )
    # Linear work gives 4, the sort's log M factor ≈ 4.8 at these sizes in the worst case;
    # 6 leaves room for timer noise but fails for quadratic growth (16) or a quadratic wall term.
    assert cost_ratio < 6.0
