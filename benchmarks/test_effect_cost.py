"""What each contact effect costs: one step of the N = 1400 packing with fewer effects listed.

Run with ``python -m pytest benchmarks/test_effect_cost.py --benchmark-enable -s``. The scene
is :func:`test_engine_step.packed_scene` with three effect lists:

- ``frictional``: gravity, normal_elastic, normal_damping, friction, walls (the full law);
- ``frictionless``: without ``friction`` (no tangential springs, no contact memory);
- ``elastic_only``: normal_elastic and walls (no gravity, no damping, no friction).

The gate (:func:`test_gate_dropping_friction_costs_nothing_extra`) checks the promise of the
Scene that an effect not listed costs nothing: the frictionless step must not be slower than
the frictional one.
"""

from __future__ import annotations

import statistics

import pytest

import gates
from refdem.simulation import Simulation
from test_engine_step import ALL_EFFECTS, packed_scene, step_seconds

PARTICLE_COUNT = 1400
EFFECT_LISTS = {
    "frictional": ALL_EFFECTS,
    "frictionless": tuple(effect for effect in ALL_EFFECTS if effect != "friction"),
    "elastic_only": ("normal_elastic", "walls"),
}
#: Contact detection is 75–90 % of a step (cProfile, benchmarks/README.md) and identical in
#: all three scenes, so the true differences are a few per cent; 1.1 covers the noise of the
#: paired medians on a shared machine (frictionless/frictional measured 0.93–1.01, CPU time,
#: five runs at load 10–14).
NOISE_MARGIN = 1.1


@pytest.mark.parametrize("effects", list(EFFECT_LISTS))
def test_step_cost(benchmark, effects):
    simulation = Simulation(packed_scene(PARTICLE_COUNT, EFFECT_LISTS[effects]))
    benchmark.pedantic(simulation.step, rounds=30, warmup_rounds=2)
    benchmark.extra_info["effects"] = list(EFFECT_LISTS[effects])
    benchmark.extra_info["contacts"] = simulation.state.contact_count


def test_gate_dropping_friction_costs_nothing_extra(benchmark):
    simulations = {
        name: Simulation(packed_scene(PARTICLE_COUNT, effects)) for name, effects in EFFECT_LISTS.items()
    }
    samples = step_seconds(simulations, rounds=7, warm_steps=1, timed_steps=3)
    for name, values in samples.items():
        benchmark.extra_info[f"{name}_ms_per_step"] = 1e3 * statistics.median(values)
        print(f"N = {PARTICLE_COUNT}, {name}: {1e3 * statistics.median(values):.1f} ms/step (median), "
              f"{simulations[name].state.contact_count} contacts")
    result = gates.check(f"frictionless/frictional step, N = {PARTICLE_COUNT}",
                         gates.paired_ratio(samples, "frictionless", "frictional"), at_most=NOISE_MARGIN)
    benchmark.extra_info["frictionless_to_frictional_ratio"] = result.ratio
    benchmark.pedantic(simulations["frictionless"].step, rounds=5)
