"""The pressure servo of paper eqs. (4–5): dx = dt²/M (p l_y + ΣF) along the inward direction."""

from __future__ import annotations

import numpy as np
import pytest

from refdem.scene import Scene
from refdem.simulation import Simulation

WIDTH, HEIGHT, PRESSURE = 0.09, 0.075, 1.0e4


def wall(name, width, height, x, y, **keys) -> dict:
    return {"name": name, "shape": {"rectangle": [width, height]}, "position": [x, y], "wall": True, **keys}


def box(count: int = 30) -> dict:
    """A fixed floor (top at y = 0), a fixed lid (bottom at y = HEIGHT) and two servo side walls
    with p = 1e4 N/m (the paper's sigma_3), around ``count`` paper grains under gravity."""
    servo = dict(kind="pressure", pressure=PRESSURE, length_between=["floor", "lid"])
    return {
        "effects": ["gravity", "normal_elastic", "normal_damping", "friction", "walls", "pressure_servo"],
        "parameters": {"gravity": [0.0, -9.81]},
        "bodies": [
            wall("floor", WIDTH + 0.06, 0.01, WIDTH / 2, -0.005, kind="fixed"),
            wall("lid", WIDTH + 0.06, 0.01, WIDTH / 2, HEIGHT + 0.005, kind="fixed"),
            wall("left", 0.01, HEIGHT, -0.005, HEIGHT / 2, direction=[1.0, 0.0], **servo),
            wall("right", 0.01, HEIGHT, WIDTH + 0.005, HEIGHT / 2, direction=[-1.0, 0.0], **servo),
        ],
        "particle_grids": [{"name": "g", "count": count, "columns": 6, "origin": [0.0085, 0.0085],
                            "spacing": 0.0145, "seed": 4}],
    }


def test_servo_mass_and_first_free_step_follow_equation_4():
    simulation = Simulation(Scene.from_dict(box()))
    model = simulation.model
    particle_mass = model.mass[model.free].sum()
    assert model.servo.mass == pytest.approx(0.002 * particle_mass, rel=1e-15)
    left, right = model.body_index("left"), model.body_index("right")
    start = simulation.state.position.copy()
    simulation.step()
    assert simulation.state.body_force[left, 0] == 0.0  # no grain touches the wall yet
    step = simulation.dt**2 / model.servo.mass * PRESSURE * HEIGHT
    # l_y = lid bottom - floor top = HEIGHT; the walls move inwards by dt²/M p l_y, rounding only
    assert simulation.state.position[left, 0] - start[left, 0] == pytest.approx(step, rel=1e-12)
    assert start[right, 0] - simulation.state.position[right, 0] == pytest.approx(step, rel=1e-12)
    np.testing.assert_array_equal(simulation.state.position[left, 1], start[left, 1])


def test_side_walls_settle_at_the_prescribed_pressure():
    """Measured: the packing is quiet after ~3300 steps (~165 contact times T/20); then the
    wall force averaged over 1500 steps equals p l_y to ~0.3 %. The servo is overdamped, so
    the mean imbalance is M Δx / (dt² N) — bounded by the wall's residual creep."""
    simulation = Simulation(Scene.from_dict(box()))
    model = simulation.model
    walls = [model.body_index("left"), model.body_index("right")]
    simulation.run(steps=3500)
    forces = []
    simulation.run(steps=1500, callback=lambda run: forces.append(run.state.body_force[walls, 0].copy()))
    forces = np.array(forces)
    assert simulation.state.contact_count > 30
    # the grains push the left wall towards -x and the right wall towards +x
    stress = np.array([-forces[:, 0].mean(), forces[:, 1].mean()]) / HEIGHT
    np.testing.assert_allclose(stress, PRESSURE, rtol=0.01)  # within 1 % of the target
