"""The compiled engine: what a step costs, in wall-clock time, beside the vectorised engine.

Run with ``python -m pytest benchmarks/test_compiled_engine.py -s`` (``-s`` shows the
figures; add ``--benchmark-enable`` for pytest-benchmark's own statistics). The CI gate of the
compiled engine is ``test_gate_engine_speedup[vectorized-compiled]`` in
``test_engine_step.py`` (CPU time, so that the threads count as work); here the figures are
wall-clock times, the time a user waits, with the threads the machine has. Every comparison
alternates the workloads round by round (:func:`gates.alternated_seconds`) so that both see
the same load.
"""

from __future__ import annotations

import statistics
import time

from dataclasses import replace

import numba
import numpy as np
import pytest

import gates
from test_engine_step import SCALING_COUNTS, check_packing, packed_scene, step_seconds
from refdem.biaxial.cell import PAPER_CELL
from refdem.biaxial.preparation import start_scene
from refdem.compiled.engine import set_threads
from refdem.scene import Scene
from refdem.simulation import Simulation

EXAMPLES_TWO_SQUARES = {
    "effects": ["normal_elastic", "normal_damping"],
    "bodies": [
        {"name": "left", "shape": {"rectangle": [0.01, 0.01]}, "position": [0.0, 0.0], "velocity": [0.1, 0.0]},
        {"name": "right", "shape": {"rectangle": [0.01, 0.01]}, "position": [0.00999, 0.0]},
    ],
}


def wall_seconds(simulations: dict, rounds: int, warm_steps: int = 2, timed_steps: int = 3) -> dict:
    """Per-round wall-clock seconds of one step of each simulation, alternated."""
    workloads = {key: simulation.step for key, simulation in simulations.items()}
    return gates.alternated_seconds(workloads, rounds, warm_steps, timed_steps, clock=time.perf_counter)


def test_compiled_and_vectorized_step_at_1400(benchmark):
    scene = packed_scene(1400)
    simulations = {engine: Simulation(scene, engine=engine) for engine in ("compiled", "vectorized")}
    simulations["compiled"].step()  # loads or compiles the machine code
    samples = wall_seconds(simulations, rounds=7)
    milliseconds = {engine: 1e3 * statistics.median(samples[engine]) for engine in simulations}
    ratio = gates.paired_ratio(samples, "vectorized", "compiled")
    contacts = check_packing(simulations["compiled"])
    print(f"\nN = 1400, {contacts} contacts, {numba.get_num_threads()} thread(s): compiled "
          f"{milliseconds['compiled']:.2f} ms/step, vectorized {milliseconds['vectorized']:.2f} ms/step, "
          f"vectorized/compiled {ratio:.1f} (wall clock)")
    # a run steps without pauses: blocks of consecutive steps, alternated in the same way
    steps = {"compiled": 20, "vectorized": 3}
    blocks = gates.alternated_seconds(
        {engine: (lambda simulation=simulation, count=steps[engine]: simulation.run(steps=count))
         for engine, simulation in simulations.items()}, rounds=7, clock=time.perf_counter)
    sustained = {engine: 1e3 * statistics.median(blocks[engine]) / steps[engine] for engine in simulations}
    print(f"in blocks of consecutive steps: compiled {sustained['compiled']:.2f} ms/step, vectorized "
          f"{sustained['vectorized']:.2f} ms/step, vectorized/compiled "
          f"{gates.paired_ratio(blocks, 'vectorized', 'compiled') * steps['compiled'] / steps['vectorized']:.1f}")
    benchmark.extra_info.update({f"{engine}_ms_per_step": value for engine, value in milliseconds.items()})
    benchmark.extra_info["vectorized_to_compiled"] = ratio
    benchmark.extra_info.update({f"{engine}_ms_per_step_in_blocks": value for engine, value in sustained.items()})
    benchmark.pedantic(simulations["compiled"].step, rounds=20)


def test_steps_in_one_call_against_one_call_per_step(benchmark):
    """The Python around one compiled call per step (arguments in, a State out), measured as
    the ratio of 20 single steps to 20 steps in one call (:meth:`Simulation.advance`), same
    packing, alternated round by round, one thread (CPU time)."""
    simulation = Simulation(packed_scene(1400), engine="compiled")
    threads = numba.get_num_threads()
    set_threads(1)
    try:
        simulation.advance(2)

        def one_call_per_step():
            for _ in range(20):
                simulation.step()

        samples = gates.alternated_seconds({"one call per step": one_call_per_step,
                                            "one call": lambda: simulation.advance(20)}, rounds=9)
        benchmark.pedantic(simulation.advance, args=(20,), rounds=3)
    finally:
        set_threads(threads)
    ratio = gates.paired_ratio(samples, "one call per step", "one call")
    milliseconds = {key: 1e3 * statistics.median(values) / 20 for key, values in samples.items()}
    print(f"\nN = 1400, one thread: one call per step {milliseconds['one call per step']:.3f} ms/step, 20 steps in "
          f"one call {milliseconds['one call']:.3f} ms/step, ratio {ratio:.3f} (CPU time)")
    benchmark.extra_info["one_call_per_step_to_one_call"] = ratio


def test_compiled_cost_exponent(benchmark):
    simulations = {count: Simulation(packed_scene(count), engine="compiled") for count in SCALING_COUNTS}
    for simulation in simulations.values():
        simulation.step()
    samples = step_seconds(simulations, rounds=4, warm_steps=2, timed_steps=3)
    seconds = {count: statistics.median(samples[count]) for count in SCALING_COUNTS}
    exponent, _ = np.polyfit(np.log(SCALING_COUNTS), np.log([seconds[count] for count in SCALING_COUNTS]), 1)
    print("\n" + ", ".join(f"N = {count}: {1e3 * seconds[count]:.2f} ms" for count in SCALING_COUNTS)
          + f" (CPU time); compiled step cost ~ N^{exponent:.2f}")
    benchmark.extra_info["exponent"] = float(exponent)
    benchmark.pedantic(simulations[1400].step, rounds=10)
    # a cell list and one kernel call per candidate pair: linear; a quadratic term would give ~2
    assert exponent < 1.2


def test_compiled_two_square_step(benchmark):
    simulation = Simulation(Scene.from_dict(EXAMPLES_TWO_SQUARES), engine="compiled")
    simulation.run(steps=20)
    samples = wall_seconds({"two squares": simulation}, rounds=50, timed_steps=20)
    print(f"\ntwo squares, compiled: {1e6 * min(samples['two squares']):.1f} µs/step (fastest round), "
          f"{1e6 * statistics.median(samples['two squares']):.1f} µs/step (median)")
    benchmark.pedantic(simulation.step, rounds=200)


def test_compiled_cluster_packing_at_1400(benchmark):
    simulation = Simulation(packed_scene(1400, constriction=0.3), engine="compiled")
    simulation.step()
    samples = wall_seconds({"c-30": simulation}, rounds=7)
    print(f"\nN = 1400 four-monomer c-30 % clusters ({simulation.model.monomer_count} monomers, "
          f"{simulation.state.contact_count} contacts): {1e3 * statistics.median(samples['c-30']):.2f} ms/step (wall clock)")
    benchmark.pedantic(simulation.step, rounds=10)


@pytest.mark.parametrize("variant", ["solid", "c30"])
def test_paper_cell_20000_steps(benchmark, variant):
    """20 000 steps of the paper's 1400-particle cell (its preparation: every effect, the
    servo), one thread: the per-step cost behind the projected paper-run times."""
    cell = PAPER_CELL if variant == "solid" else replace(PAPER_CELL, constriction=0.3, monomers=4)
    simulation = Simulation(start_scene(cell), engine="compiled")
    threads = numba.get_num_threads()
    set_threads(1)
    try:
        simulation.run(steps=200)
        wall, cpu = time.perf_counter(), time.process_time()
        benchmark.pedantic(simulation.run, kwargs={"steps": 20000}, rounds=1, iterations=1)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        set_threads(threads)
    print(f"\npaper cell {variant} ({simulation.model.monomer_count} monomers, {simulation.state.contact_count} "
          f"contacts at the end), 1 thread: {1e3 * wall / 20000:.2f} ms/step wall, {1e3 * cpu / 20000:.2f} ms/step CPU")
