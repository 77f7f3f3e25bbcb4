"""Benchmarks and gates of one full :meth:`Simulation.step` on a dense packing of dodecagons.

Run with ``python -m pytest benchmarks/test_engine_step.py --benchmark-enable -s`` (``-s``
shows the printed figures). The gate tests (``test_gate_*``) time with :mod:`gates`
themselves, so they also run, and fail on a regression, without ``--benchmark-enable``.

The scene (:func:`packed_scene`): N of the paper's dodecagons (eqs. 6–7, ε = 1, one monomer
each, random orientations) on a triangular lattice whose spacing is 5 % below the mean
area-equivalent diameter, so that neighbours overlap slightly (about 2.2 N contacts, ~3100
at N = 1400), inside four fixed wall rectangles. Effects: gravity, normal_elastic,
normal_damping, friction, walls. Figures and a profile: ``benchmarks/README.md``.
"""

from __future__ import annotations

import functools
import math
import statistics
from dataclasses import dataclass

import numpy as np
import pytest

import gates
from refdem import shapes
from refdem.scene import Scene
from refdem.simulation import Simulation

ALL_EFFECTS = ("gravity", "normal_elastic", "normal_damping", "friction", "walls")
SPACING_FRACTION = 0.95
"""Lattice spacing / mean area-equivalent diameter: ~4–5 overlapping neighbours per particle."""
WALL_GAP_FRACTION = 1.0
"""Distance from the outermost lattice sites to the walls, in mean diameters. The largest
dodecagon's circumradius is 1.25 r ≈ 0.64 mean diameters, so the walls start out of contact,
and the lattice, which starts compressed and expands, reaches them only after ~100 steps."""
DT_FRACTION = 0.02
"""Time step T/50 instead of the default T/20 (the cost of a step does not depend on it): the
lattice starts compressed and springs apart, and the smaller step keeps the packing nearly
the same over the ≤ 40 steps any one simulation here is advanced (at T/20 the undamped
elastic-only scene of test_effect_cost.py drove an edge particle into a wall beyond
``max_overlap_fraction`` within 30 steps; at T/50 it lasts ~115 steps)."""
SCALING_COUNTS = (350, 700, 1400, 2800, 5600)


@dataclass(frozen=True)
class EnginePair:
    """A speed-up gate between two engines: ``slower``'s step time / ``faster``'s ≥ ``minimum``.

    Attributes
    ----------
    slower, faster : str
        Engine names of :class:`refdem.simulation.Simulation`.
    particles : int
        N of :func:`packed_scene` (small enough that ``slower`` takes well under a second).
    minimum : float
        Threshold of the ratio, chosen from its spread measured on a shared two-core machine
        (benchmarks/README.md, "Gates").
    """

    slower: str
    faster: str
    particles: int
    minimum: float


ENGINE_PAIRS = (
    # measured 59–68 (CPU time, nine runs at load 10–14): 40 is 0.68 of the lowest
    EnginePair(slower="plain", faster="vectorized", particles=350, minimum=40.0),
    # measured 8.22–9.21 (CPU time, six quiet runs, 2026-12-24, the two-crossing closed form
    # and no reference counts in the overlap loop; 5.7–6.4 before them): 5.5 is 0.67 of the
    # lowest
    EnginePair(slower="vectorized", faster="compiled", particles=1400, minimum=5.5),
)
"""The engine speed-up gates, one per pair (:func:`test_gate_engine_speedup`); a new engine
adds one entry. A compiling engine compiles in the first, untimed step of the first round."""
#: Linear cost doubles with N; 1.35 leaves room for the sort's log N and timer noise but fails
#: for anything growing like N^1.44 or faster. Measured 1.94–2.25 (CPU time, nine runs at load 10–14).
DOUBLING_LIMIT = 2.0 * 1.35


@functools.lru_cache(maxsize=None)
def packed_scene(particle_count: int, effects: tuple[str, ...] = ALL_EFFECTS, seed: int = 1,
                 constriction: float = 0.0) -> Scene:
    """The benchmark packing of ``particle_count`` dodecagons in a box of four fixed walls.

    Parameters
    ----------
    particle_count : int
        N ≥ 1.
    effects : tuple of str
        Effects of the scene; must contain ``walls`` (the box is always built).
    seed : int
        Seed of :func:`refdem.shapes.paper_random_draws`.
    constriction : float
        Above 0: the particles are four-monomer clusters c-X % at this constriction, on the
        same lattice. Its largest neighbours overlap by up to 10 % of a particle, which is
        40 % of a quadrant monomer, so the runaway-overlap guard of these scenes is 0.5.

    Returns
    -------
    Scene
        Bodies ``p0`` … ``p{N-1}`` (free, row by row from the bottom), then ``floor``, ``lid``,
        ``left``, ``right`` (fixed, ``wall = true``).
    """
    draws = shapes.paper_random_draws(particle_count, seed)
    axes = shapes.paper_half_axes(draws, 1.0)
    diameter = float(np.mean(2.0 * np.sqrt(3.0 * axes.a * axes.b / math.pi)))  # dodecagon area 3ab
    spacing = SPACING_FRACTION * diameter
    columns = max(1, round(math.sqrt(particle_count * 2.0 / math.sqrt(3.0))))  # a square-ish block
    row, column = np.divmod(np.arange(particle_count), columns)
    x = spacing * (column + 0.5 * (row % 2))
    y = spacing * 0.5 * math.sqrt(3.0) * row
    bodies = [
        {
            "name": f"p{index}",
            "shape": {"dodecagon": [float(axes.a[index]), float(axes.b[index])],
                      **({"constriction": constriction, "monomers": 4} if constriction > 0 else {})},
            "position": [float(x[index]), float(y[index])],
            "angle": float(draws.orientation[index]),
        }
        for index in range(particle_count)
    ]
    gap = WALL_GAP_FRACTION * diameter
    thickness = diameter
    left, right = -gap, float(x.max()) + gap
    bottom, top = -gap, float(y.max()) + gap
    width, height = right - left, top - bottom
    centre_x, centre_y = 0.5 * (left + right), 0.5 * (bottom + top)
    walls = {
        "floor": ([width + 2.0 * thickness, thickness], [centre_x, bottom - 0.5 * thickness]),
        "lid": ([width + 2.0 * thickness, thickness], [centre_x, top + 0.5 * thickness]),
        "left": ([thickness, height], [left - 0.5 * thickness, centre_y]),
        "right": ([thickness, height], [right + 0.5 * thickness, centre_y]),
    }
    for name, (size, position) in walls.items():
        bodies.append(
            {"name": name, "shape": {"rectangle": size}, "position": position, "kind": "fixed", "wall": True}
        )
    return Scene.from_dict({
        "effects": list(effects),
        "parameters": {"youngs_modulus": 1.0e7, "damping": 0.3, "friction": 0.6, "dt_fraction": DT_FRACTION,
                       **({"max_overlap_fraction": 0.5} if constriction > 0 else {})},
        "bodies": bodies,
    })


def check_packing(simulation: Simulation) -> int:
    """Contact count of the benchmark packing, after checking it is the dense packing claimed."""
    particle_count = len(simulation.model.free)
    contacts = simulation.state.contact_count
    # A triangular lattice has 3N neighbour pairs; the spacing is chosen for 4–5 of 6 touching.
    assert 1.5 * particle_count < contacts < 3.0 * particle_count
    return contacts


def test_vectorized_step(benchmark):
    simulation = Simulation(packed_scene(1400))
    benchmark.pedantic(simulation.step, rounds=30, warmup_rounds=2)
    benchmark.extra_info["particles"] = 1400
    benchmark.extra_info["contacts"] = check_packing(simulation)


def test_plain_step(benchmark):
    simulation = Simulation(packed_scene(1400), engine="plain")
    benchmark.pedantic(simulation.step, rounds=3)
    benchmark.extra_info["particles"] = 1400
    benchmark.extra_info["contacts"] = check_packing(simulation)


def step_seconds(simulations: dict, rounds: int, warm_steps: int = 1, timed_steps: int = 1) -> dict:
    """Per-round seconds of one step of each simulation (:func:`gates.alternated_seconds`).

    All simulations advance by the same number of steps, because the packing evolves
    (overlaps deepen, and the batched kernel pads every pair to the longest clipped chain), so
    a simulation that has run longer would cost more; the warm steps let a small simulation
    recover from a large one stepped just before it (measured: the first steps of N = 350
    after a step of N = 5600 are up to 3x slower).
    """
    workloads = {key: simulation.step for key, simulation in simulations.items()}
    return gates.alternated_seconds(workloads, rounds, warm_steps, timed_steps)


def test_vectorized_step_scaling(benchmark):
    simulations = {count: Simulation(packed_scene(count)) for count in SCALING_COUNTS}
    samples = step_seconds(simulations, rounds=4, warm_steps=2, timed_steps=3)
    seconds = {count: statistics.median(samples[count]) for count in SCALING_COUNTS}
    exponent, _ = np.polyfit(np.log(SCALING_COUNTS), np.log([seconds[count] for count in SCALING_COUNTS]), 1)
    for count in SCALING_COUNTS:
        contacts = check_packing(simulations[count])
        benchmark.extra_info[f"ms_per_step_{count}"] = 1e3 * seconds[count]
        benchmark.extra_info[f"contacts_{count}"] = contacts
        print(f"vectorized N = {count}: {1e3 * seconds[count]:.1f} ms/step, {contacts} contacts")
    doublings = [seconds[large] / seconds[small] for small, large in zip(SCALING_COUNTS, SCALING_COUNTS[1:])]
    benchmark.extra_info["exponent"] = float(exponent)
    benchmark.extra_info["doubling_ratios"] = doublings
    print(f"vectorized step cost ~ N^{exponent:.2f}; cost(2N)/cost(N) from N = {SCALING_COUNTS[0]}: "
          + ", ".join(f"{ratio:.2f}" for ratio in doublings))
    benchmark.pedantic(simulations[5600].step, rounds=5)
    # Sort-and-sweep plus a kernel per candidate pair is linear up to the sort's log N; a
    # quadratic term anywhere in the step would give an exponent near 2.
    assert exponent < 1.35


def engine_speedup_gate(pair: EnginePair, simulations: dict, rounds: int = 7) -> gates.GateResult:
    """Check ``pair`` on ``simulations`` (engine name -> Simulation of the same scene)."""
    samples = step_seconds(simulations, rounds)
    ratio = gates.paired_ratio(samples, pair.slower, pair.faster)
    for engine in (pair.faster, pair.slower):
        print(f"N = {pair.particles}, {engine}: {1e3 * statistics.median(samples[engine]):.2f} ms/step (median)")
    return gates.check(f"{pair.slower}/{pair.faster} step, N = {pair.particles}", ratio, at_least=pair.minimum)


@pytest.mark.parametrize("pair", ENGINE_PAIRS, ids=lambda pair: f"{pair.slower}-{pair.faster}")
def test_gate_engine_speedup(benchmark, pair):
    scene = packed_scene(pair.particles)
    simulations = {engine: Simulation(scene, engine=engine) for engine in (pair.faster, pair.slower)}
    result = engine_speedup_gate(pair, simulations)
    benchmark.extra_info[f"{pair.slower}_to_{pair.faster}_ratio_{pair.particles}"] = result.ratio
    benchmark.pedantic(simulations[pair.faster].step, rounds=20)


def test_gate_doubling_cost(benchmark):
    simulations = {count: Simulation(packed_scene(count)) for count in (1400, 2800)}
    samples = step_seconds(simulations, rounds=7, warm_steps=2, timed_steps=3)
    for count in simulations:
        print(f"vectorized N = {count}: {1e3 * statistics.median(samples[count]):.1f} ms/step (median)")
    result = gates.check("vectorized cost(N = 2800)/cost(N = 1400)", gates.paired_ratio(samples, 2800, 1400),
                         at_most=DOUBLING_LIMIT)
    benchmark.extra_info["doubling_ratio_1400"] = result.ratio
    benchmark.pedantic(simulations[2800].step, rounds=5)
