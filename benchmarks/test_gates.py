"""The gates fail when their ratio breaks the threshold: a slowed-down engine must not pass."""

from __future__ import annotations

import pytest

import gates
from refdem.simulation import Simulation
from test_engine_step import ENGINE_PAIRS, engine_speedup_gate, packed_scene


class SlowedDown:
    """A simulation whose every step also runs one step of ``burden`` (another simulation)."""

    def __init__(self, simulation: Simulation, burden: Simulation):
        self.simulation = simulation
        self.burden = burden

    def step(self) -> None:
        self.simulation.step()
        self.burden.step()


@pytest.mark.parametrize("pair", ENGINE_PAIRS, ids=lambda pair: f"{pair.slower}-{pair.faster}")
def test_gate_fails_for_a_faster_engine_slowed_below_the_slower(pair):
    scene = packed_scene(pair.particles)
    faster = Simulation(scene, engine=pair.faster)
    slower = Simulation(scene, engine=pair.slower)
    # The faster engine now pays a step of the slower one on top of its own: ratio about 1.
    slowed = SlowedDown(faster, Simulation(scene, engine=pair.slower))
    print(f"[gate] the next gate runs a slowed-down {pair.faster} engine and must FAIL:")
    with pytest.raises(gates.GateFailure, match="FAIL"):
        engine_speedup_gate(pair, {pair.faster: slowed, pair.slower: slower}, rounds=3)


def test_gate_check_fails_on_the_wrong_side_of_its_threshold():
    print("[gate] the next four lines check the threshold logic (two must FAIL):")
    assert gates.check("speed-up", 2.0, at_least=2.0).passed
    assert gates.check("growth", 2.0, at_most=2.0).passed
    with pytest.raises(gates.GateFailure, match=r"ratio 1\.99, threshold >= 2: FAIL"):
        gates.check("speed-up", 1.99, at_least=2.0)
    with pytest.raises(gates.GateFailure, match=r"ratio 2\.01, threshold <= 2: FAIL"):
        gates.check("growth", 2.01, at_most=2.0)
