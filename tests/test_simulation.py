"""The step loop: time keeping, conservation laws and the non-attracting normal force in a run."""

from __future__ import annotations

import numpy as np
import pytest

from refdem.kinematics import cross
from refdem.scene import Scene
from refdem.simulation import Simulation, SimulationError, simulate

YOUNGS_MODULUS = 1.0e7
SIDE = 0.01
SQUARE_MASS = 2640.0 * SIDE**2


def two_squares(gap=0.0005, speed=0.1, effects=("normal_elastic", "normal_damping"), **parameters) -> dict:
    return {
        "effects": list(effects),
        "parameters": {"youngs_modulus": YOUNGS_MODULUS, **parameters},
        "bodies": [
            {"name": "left", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0], "velocity": [speed, 0.0]},
            {"name": "right", "shape": {"rectangle": [SIDE, SIDE]}, "position": [SIDE + gap, 0.0],
             "velocity": [-speed, 0.0]},
        ],
    }


def test_time_step_and_clock():
    simulation = Simulation(Scene.from_dict(two_squares()))
    contact_time = np.pi * np.sqrt(SQUARE_MASS / YOUNGS_MODULUS)
    # same formula, different evaluation order: a few roundings
    assert simulation.model.contact_time == pytest.approx(contact_time, rel=1e-14)
    assert simulation.dt == pytest.approx(contact_time / 20.0, rel=1e-14)
    simulation.run(steps=7)
    assert simulation.state.step == 7 and simulation.time == 7 * simulation.dt
    simulation.run(until=20.2 * simulation.dt)
    assert simulation.state.step == 20
    with pytest.raises(ValueError):
        simulation.run()
    with pytest.raises(ValueError):
        Simulation(Scene.from_dict(two_squares()), engine="fast")


@pytest.mark.parametrize("engine", ["vectorized", "compiled"])
def test_a_run_until_a_time_takes_the_steps_of_one_step_at_a_time(engine):
    # without a callback the steps go to Simulation.advance; with one, one step at a time
    in_one_go, one_at_a_time = (Simulation(Scene.from_dict(two_squares()), engine=engine) for _ in range(2))
    seen = []
    in_one_go.run(until=0.004)
    one_at_a_time.run(until=0.004, callback=lambda simulation: seen.append(simulation.state.step))
    assert in_one_go.state.step == one_at_a_time.state.step == seen[-1] == len(seen) > 100
    assert in_one_go.time >= 0.004 - 0.5 * in_one_go.dt > in_one_go.time - in_one_go.dt
    np.testing.assert_array_equal(in_one_go.state.position, one_at_a_time.state.position)
    np.testing.assert_array_equal(in_one_go.state.velocity, one_at_a_time.state.velocity)
    assert in_one_go.energy() == one_at_a_time.energy()


def test_free_flight_is_exact_uniform_motion():
    simulation = simulate(Scene.from_dict(two_squares(gap=0.01)), steps=50)
    # no contact yet (gap 1 cm, closing at 0.2 m/s for 50 dt ~ 1e-3 s): x = x0 + v t up to rounding
    expected = np.array([[0.1 * simulation.time, 0.0], [SIDE + 0.01 - 0.1 * simulation.time, 0.0]])
    np.testing.assert_allclose(simulation.state.position, expected, rtol=0, atol=1e-16)
    assert simulation.state.contact_count == 0


def test_body_order_is_scene_order_with_grids_after_bodies():
    data = two_squares()
    data["particle_grids"] = [{"name": "g", "count": 3, "columns": 3, "origin": [0.0, 0.05], "spacing": 0.02}]
    simulation = Simulation(Scene.from_dict(data))
    assert simulation.model.names == ("left", "right", "g0", "g1", "g2")
    assert simulation.model.body_index("g1") == 3


def crowd_scene(count: int = 12) -> dict:
    """A cloud of grains with random velocities, rotating, colliding; no walls, no gravity."""
    generator = np.random.default_rng(11)
    return {
        "effects": ["normal_elastic", "normal_damping", "friction"],
        "parameters": {"damping": 0.3, "friction": 0.6},
        "particle_grids": [{
            "name": "grain", "count": count, "columns": 4, "origin": [-0.024, -0.016], "spacing": 0.0135,
            "elongation": 1.4, "seed": 5, "velocity": [0.0, 0.0],
        }],
    }, generator


def test_momentum_and_angular_momentum_are_conserved_with_damping_and_friction():
    data, generator = crowd_scene()
    scene = Scene.from_dict(data)
    # give every grain its own velocity and spin towards the centre so that they collide
    bodies = []
    for body in scene.bodies:
        inward = -body.position / max(np.hypot(*body.position), 1e-3)
        bodies.append(type(body)(**{
            **body.__dict__,
            "velocity": 1.5 * inward + generator.uniform(-0.3, 0.3, 2),
            "angular_velocity": float(generator.uniform(-40.0, 40.0)),
        }))
    scene = Scene(bodies=tuple(bodies), effects=scene.effects, contact=scene.contact)
    simulation = Simulation(scene)
    mass, inertia = simulation.model.mass, simulation.model.inertia

    def momenta(state):
        linear = (mass[:, None] * state.velocity).sum(axis=0)
        angular = float((mass * cross(state.position, state.velocity)).sum() + (inertia * state.angular_velocity).sum())
        return linear, angular

    start = simulation.state
    linear_scale = float((mass * np.hypot(*start.velocity.T)).sum())
    angular_scale = float((mass * np.hypot(*start.position.T) * np.hypot(*start.velocity.T)).sum()
                          + (inertia * np.abs(start.angular_velocity)).sum())
    linear_start, angular_start = momenta(start)
    contacts_seen = 0
    for _ in range(300):
        simulation.step()
        contacts_seen = max(contacts_seen, simulation.state.contact_count)
    linear_end, angular_end = momenta(simulation.state)
    assert contacts_seen >= 3, "the grains must collide for the test to mean anything"
    assert simulation.energy()["damping"] > 0.0 and simulation.energy()["friction"] != 0.0
    # Velocity Verlet (Gear-3) changes p by dt/2 (F_n + F_n+1) and L by dt/2 (tau_n + tau_n+1)
    # exactly; the contact sums cancel to rounding, so the drift is ~ steps × eps × scale:
    # 300 steps × 2.2e-16 ≈ 7e-14, bounded by 1e-12 (a 15× margin for the sums per step).
    assert np.abs(linear_end - linear_start).max() <= 1e-12 * linear_scale
    assert abs(angular_end - angular_start) <= 1e-12 * angular_scale
    # and the run really changed the individual momenta by much more than that
    assert np.abs(simulation.state.velocity - start.velocity).max() > 0.1


def test_energy_balance_of_an_undamped_collision_is_constant_and_the_law_net_work_is_reported():
    simulation = Simulation(Scene.from_dict(two_squares(effects=("normal_elastic",))))
    start = simulation.energy()
    initial = start["total"]
    assert start["elastic"] == 0.0 and start["law_net_work"] == 0.0  # no contact yet
    balances, elastic_peak = [], 0.0
    for _ in range(200):
        simulation.step()
        energy = simulation.energy()
        assert energy["elastic"] >= 0.0
        balances.append(energy["total"] - energy["law_net_work"])
        elastic_peak = max(elastic_peak, energy["elastic"])
    assert elastic_peak > 0.5 * initial, "the collision must store most of the energy elastically"
    # total changes by the law's net work; total - law_net_work = kinetic - ∫P_el dt is the
    # balance that holds whatever the law does.
    drift = np.abs(np.array(balances) - initial).max()
    # Velocity Verlet (Gear-3) on an oscillator conserves a shadow energy; the true energy
    # dips by the relative amount (omega dt)^2 / 4 at full compression, omega = pi / T_pair,
    # T_pair = pi sqrt(m*/Y) and dt = T_single/20, so omega dt = pi sqrt(2) / 20. Measured:
    # 1.25e-2 E; the law stiffens slightly (l = a - depth), hence a 25 % margin on the theory.
    omega_dt = np.pi * np.sqrt(2.0) / 20.0
    assert drift <= 1.25 * omega_dt**2 / 4.0 * initial
    # The trapezoidal ledger differs from the Verlet kinetic energy change per step by
    # -dt^2/(8 m) (F_n+1^2 - F_n^2), which telescopes to zero once the force is zero again:
    # after the contact the balance is the initial one up to rounding (measured 3e-16 relative).
    assert simulation.state.contact_count == 0
    final = simulation.energy()
    assert final["elastic"] == 0.0  # nothing stored without a contact
    assert balances[-1] == pytest.approx(initial, rel=1e-13)
    # The law's net work after separation is then the measured kinetic energy change, to rounding;
    # conservation is judged from it: bounded by the same excursion (omega dt)^2/4.
    kinetic_change = final["kinetic"] - start["kinetic"]
    assert final["law_net_work"] == pytest.approx(kinetic_change, rel=0, abs=1e-13 * initial)
    assert final["total"] == pytest.approx(initial + final["law_net_work"], rel=1e-13)
    assert abs(kinetic_change / initial) <= omega_dt**2 / 4.0
    # restitution 1 without damping: the squares recede with the initial speed, up to the
    # O((omega dt)^2) error of the discrete collision (measured 1.3e-4 relative)
    assert simulation.state.velocity[1, 0] == pytest.approx(0.1, rel=omega_dt**2 / 4.0)


def test_a_receding_contact_with_strong_damping_never_pulls():
    # Start overlapping 5 % and separating fast: F_el + F_diss < 0 for gamma = 5, so the cutoff
    # must hold N at 0 while the overlap still exists.
    depth = 0.05 * SIDE
    data = two_squares(gap=-depth, speed=-0.5, damping=5.0)
    simulation = Simulation(Scene.from_dict(data))
    model = simulation.model
    cut_off_steps = 0
    while True:
        simulation.step()
        state = simulation.state
        if state.contact_count == 0:
            break
        # the right square lies on the +x side: a non-attractive force on it points along +x
        assert state.body_force[1, 0] >= 0.0
        assert state.body_force[0, 0] <= 0.0
        cut_off_steps += state.body_force[1, 0] == 0.0
    assert cut_off_steps > 0, "the test must reach the regime where damping would attract"
    # the cutoff never adds energy: the squares leave slower than they started... or as fast
    assert np.abs(state.velocity[:, 0]).max() <= 0.5 + 1e-12 + depth * np.sqrt(YOUNGS_MODULUS / model.mass[0])


def test_nan_from_a_force_stops_the_run_naming_step_and_body(monkeypatch):
    simulation = Simulation(Scene.from_dict(two_squares(gap=-1e-4)))
    simulation.run(steps=3)
    from refdem import contact

    monkeypatch.setattr(contact, "elastic_force", lambda youngs_modulus, area, length: area * np.nan)
    with pytest.raises(SimulationError) as caught:
        simulation.step()
    message = str(caught.value)
    assert "step 4" in message and "left" in message and "right" in message
    assert caught.value.step == 4
