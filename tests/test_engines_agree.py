"""The vectorised engine and the plain oracle (same law, independent broad phase and overlap
geometry) give the same trajectory (the two engines share the contact law and keep independent overlap kernels)."""

from __future__ import annotations

import numpy as np
import pytest

from refdem.scene import Scene
from refdem.simulation import Simulation

BOX_WIDTH = 0.18


def pile(count: int = 50) -> dict:
    """``count`` paper grains (elongation 1.4) in a box, the lowest row just above the floor and
    everything falling at 0.3 m/s, so that grain–floor and grain–grain contacts start early."""
    return {
        "effects": ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
        "parameters": {"gravity": [0.0, -9.81], "damping": 0.3, "friction": 0.6},
        "bodies": [
            {"name": "floor", "shape": {"rectangle": [BOX_WIDTH + 0.04, 0.01]}, "position": [0.09, -0.005],
             "kind": "fixed", "wall": True},
            {"name": "left_wall", "shape": {"rectangle": [0.01, 0.2]}, "position": [-0.005, 0.1],
             "kind": "fixed", "wall": True},
            {"name": "right_wall", "shape": {"rectangle": [0.01, 0.2]}, "position": [BOX_WIDTH + 0.005, 0.1],
             "kind": "fixed", "wall": True},
        ],
        "particle_grids": [{
            "name": "grain", "count": count, "columns": 10, "origin": [0.01, 0.0082], "spacing": 0.0165,
            "elongation": 1.4, "seed": 3, "velocity": [0.0, -0.3],
        }],
    }


def test_both_engines_see_the_same_contacts_at_the_start():
    data = pile(10)
    data["particle_grids"][0]["origin"] = [0.01, 0.004]  # the grains start sunk into the floor
    scene = Scene.from_dict(data)
    vectorized, plain = Simulation(scene), Simulation(scene, engine="plain")
    assert vectorized.state.contact_count == plain.state.contact_count > 0
    # the two overlap kernels agree to rounding: a shallow overlap (depth d on a grain of
    # size s) has an area error ~ eps s/d relative; d/s >~ 1e-3 here, so 1e-11 is ample
    np.testing.assert_allclose(vectorized.state.body_force, plain.state.body_force, rtol=0,
                               atol=1e-11 * np.abs(plain.state.body_force).max())


def test_fifty_grain_pile_trajectories_agree_to_1e_12_after_1000_steps():
    scene = Scene.from_dict(pile())
    vectorized, plain = Simulation(scene), Simulation(scene, engine="plain")
    contacts_seen = 0
    worst_position = worst_angle = 0.0
    for _ in range(20):
        vectorized.run(steps=50)
        plain.run(steps=50)
        assert vectorized.state.contact_count == plain.state.contact_count
        contacts_seen += vectorized.state.contact_count
        worst_position = max(worst_position, np.abs(vectorized.state.position - plain.state.position).max())
        worst_angle = max(worst_angle, np.abs(vectorized.state.angle - plain.state.angle).max())
    assert contacts_seen > 20, "contacts must happen for the comparison to mean anything"
    # Measured: 5e-17 m (3e-16 of the box) and 3e-15 rad after 1000 steps: the kernels differ
    # only by rounding and the run is short enough that it is not amplified. The requirement
    # is 1e-12 relative to the box size (positions) and to one radian (angles).
    assert worst_position <= 1e-12 * BOX_WIDTH
    assert worst_angle <= 1e-12
    # velocity differences are position differences over ~dt = 2e-5 s: 5e-17/2e-5 ~ 3e-12 m/s
    np.testing.assert_allclose(vectorized.state.velocity, plain.state.velocity, rtol=0, atol=1e-10)
    assert vectorized.energy()["total"] == pytest.approx(plain.energy()["total"], rel=1e-12)
