"""Only the effects a scene lists are computed (docs/model.md#forces-on-bodies).

A term that is not listed is replaced by a function that raises: a run that does not list it
must never call it.
"""

from __future__ import annotations

import numpy as np
import pytest

from refdem import contact, simulation as simulation_module
from refdem.scene import Scene
from refdem.simulation import Simulation

SIDE = 0.01


def never_called(name):
    def refuse(*arguments, **keywords):
        raise AssertionError(f"{name} was called although the scene does not list it")
    return refuse


def colliding_squares(effects, **parameters) -> dict:
    """Two squares that overlap from the first step on (so every listed term is exercised)."""
    return {
        "effects": list(effects),
        "parameters": parameters,
        "bodies": [
            {"name": "left", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0],
             "velocity": [0.1, 0.02], "angular_velocity": 3.0},
            {"name": "right", "shape": {"rectangle": [SIDE, SIDE]}, "position": [SIDE - 1e-4, 0.001],
             "velocity": [-0.1, 0.0]},
        ],
    }


def test_without_friction_the_friction_law_is_never_called_and_there_is_no_memory(monkeypatch):
    monkeypatch.setattr(contact, "friction_force", never_called("friction_force"))
    simulation = Simulation(Scene.from_dict(colliding_squares(["normal_elastic", "normal_damping"])))
    seen = []
    simulation.run(steps=20, callback=lambda run: seen.append(run.state.contact_count))
    assert max(seen) == 1
    assert simulation.state.memory is None
    assert simulation.energy()["friction"] == 0.0


def test_without_damping_the_damping_law_is_never_called(monkeypatch):
    monkeypatch.setattr(contact, "damping_force", never_called("damping_force"))
    monkeypatch.setattr(contact, "exact_area_rate", never_called("exact_area_rate"))
    simulation = Simulation(Scene.from_dict(colliding_squares(["normal_elastic", "friction"])))
    simulation.run(steps=5)
    assert simulation.state.contact_count == 1
    assert simulation.energy()["damping"] == 0.0
    # friction is listed, so its memory exists and holds the one contact's spring
    assert simulation.state.memory is not None and len(simulation.state.memory.keys) == 1


def test_listed_terms_are_called(monkeypatch):
    calls = {"friction_force": 0, "damping_force": 0}
    for name in calls:
        original = getattr(contact, name)

        def counting(*arguments, _original=original, _name=name, **keywords):
            calls[_name] += 1
            return _original(*arguments, **keywords)

        monkeypatch.setattr(contact, name, counting)
    simulation = Simulation(Scene.from_dict(colliding_squares(["normal_elastic", "normal_damping", "friction"])))
    simulation.run(steps=5)
    # one evaluation at construction and one per step
    assert calls == {"friction_force": 6, "damping_force": 6}


def test_backward_area_rate_keeps_a_memory_even_without_friction():
    simulation = Simulation(Scene.from_dict(
        colliding_squares(["normal_elastic", "normal_damping"], area_rate="backward")
    ))
    simulation.run(steps=3)
    assert simulation.state.memory is not None


def test_without_gravity_the_model_has_no_gravity_and_free_flight_is_straight():
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic"],
        "bodies": [{"name": "alone", "shape": {"rectangle": [SIDE, SIDE]}, "velocity": [0.0, 0.0],
                    "position": [0.0, 0.0]}],
    }))
    assert simulation.model.gravity is None
    simulation.run(steps=50)
    np.testing.assert_array_equal(simulation.state.position, [[0.0, 0.0]])
    assert simulation.energy()["gravitational"] == 0.0


def test_with_gravity_a_free_body_falls_as_g_t_squared_over_two():
    simulation = Simulation(Scene.from_dict({
        "effects": ["gravity"],
        "parameters": {"gravity": [0.0, -9.81]},
        "bodies": [{"name": "alone", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0]}],
    }))
    np.testing.assert_array_equal(simulation.model.gravity, [0.0, -9.81])
    simulation.run(steps=100)
    time = simulation.time
    # Verlet is exact for constant acceleration; only rounding of the 100 additions remains
    assert simulation.state.position[0, 1] == pytest.approx(-0.5 * 9.81 * time**2, rel=1e-12)
    # potential + kinetic energy constant to rounding
    assert abs(simulation.energy()["total"]) <= 1e-12 * simulation.energy()["kinetic"]


def test_a_scene_without_contact_effects_never_calls_the_detector(monkeypatch):
    monkeypatch.setattr(simulation_module, "detect_vectorized", never_called("detect_vectorized"))
    monkeypatch.setattr(simulation_module, "detect_plain", never_called("detect_plain"))
    scene = Scene.from_dict({
        "effects": ["gravity"],
        "bodies": [
            {"name": "a", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0]},
            {"name": "b", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.005, 0.0]},  # overlapping
        ],
    })
    for engine in ("vectorized", "plain"):
        simulation = Simulation(scene, engine=engine)
        simulation.run(steps=10)
        assert simulation.state.contact_count == 0
        np.testing.assert_array_equal(simulation.state.body_force, np.zeros((2, 2)))


def test_the_detector_is_called_when_contacts_are_listed(monkeypatch):
    calls = []
    original = simulation_module.detect_vectorized

    def counting(*arguments):
        calls.append(1)
        return original(*arguments)

    monkeypatch.setattr(simulation_module, "detect_vectorized", counting)
    simulation = Simulation(Scene.from_dict(colliding_squares(["normal_elastic"])))
    simulation.run(steps=4)
    assert len(calls) == 5


def test_fixed_bodies_never_interact_with_each_other():
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic", "walls"],
        "bodies": [
            {"name": "floor", "shape": {"rectangle": [0.1, 0.01]}, "position": [0.0, 0.0], "kind": "fixed", "wall": True},
            {"name": "post", "shape": {"rectangle": [0.01, 0.05]}, "position": [0.0, 0.02], "kind": "fixed"},
            {"name": "grain", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.03, 0.1]},
        ],
    }))
    assert simulation.state.contact_count == 0
    np.testing.assert_array_equal(simulation.state.body_force, np.zeros((3, 2)))
