"""What the network observables cost: ms/step at N = 1400 with and without them at output steps.

Run with ``python -m pytest benchmarks/test_observables_cost.py --benchmark-enable -s``. The
scene is :func:`test_engine_step.packed_scene` (1400 dodecagons, all effects). The observables
(:func:`refdem.observables.observe`) are never computed inside a step; a run pays for them
once per output step (one contact evaluation, about the cost of one step, plus the sums). Two
copies of the scene advance in interleaved blocks of ``BLOCK`` steps, one of them computing the
observables after each block as if every ``BLOCK``-th step were an output step (far more often
than any run writes rows: the biaxial cells write one every 100–1000 steps). The benchmark
prints the ms/step of both, their ratio, and the cost of one observation in steps.
"""

from __future__ import annotations

import statistics
import time

from refdem.observables import observe
from refdem.simulation import Simulation
from test_engine_step import packed_scene

PARTICLE_COUNT = 1400
BLOCK = 50
"""Steps per output step in the comparison."""
ROUNDS = 3


def test_observables_at_output_steps(benchmark):
    simulations = {key: Simulation(packed_scene(PARTICLE_COUNT)) for key in ("without", "with")}
    per_step = {key: [] for key in simulations}
    observation_seconds = []
    for _ in range(ROUNDS):
        for key, simulation in simulations.items():
            simulation.step()  # untimed: recover from the other simulation's cache state
            start = time.perf_counter()
            simulation.run(steps=BLOCK)
            if key == "with":
                observed = time.perf_counter()
                observe(simulation, area=1.0)
                observation_seconds.append(time.perf_counter() - observed)
            per_step[key].append((time.perf_counter() - start) / BLOCK)
    without, with_observables = (statistics.median(per_step[key]) for key in ("without", "with"))
    observation = statistics.median(observation_seconds)
    ratio = with_observables / without
    benchmark.extra_info.update({
        "ms_per_step_without": 1e3 * without, "ms_per_step_with": 1e3 * with_observables,
        "ratio": ratio, "observation_in_steps": observation / without, "block": BLOCK,
    })
    print(f"N = {PARTICLE_COUNT}: {1e3 * without:.1f} ms/step without, {1e3 * with_observables:.1f} ms/step with "
          f"observables every {BLOCK} steps (ratio {ratio:.3f}); one observation costs {observation / without:.2f} "
          f"steps, i.e. {100 * observation / without / 1000:.2f} % at an output every 1000 steps")
    benchmark.pedantic(observe, args=(simulations["with"],), kwargs={"area": 1.0}, rounds=5)
