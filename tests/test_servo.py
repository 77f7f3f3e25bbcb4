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


def test_during_a_compression_the_side_walls_lag_by_the_servo_mobility(tmp_path):
    """Paper eq. (4): a wall moving at v needs p l + F = M v / dt, so sigma3 = -F / l exceeds p
    by M v / (dt l) while the cell widens. The lag is bounded by M / dt and the lid speed u:
    at constant volume each side wall moves out at u w / (2 h); twice that bounds it."""
    from refdem.biaxial.cell import LAYOUT, BiaxialCell
    from refdem.biaxial.compression import compression_simulation
    from refdem.biaxial.preparation import prepare
    from refdem.biaxial.summary import expected_sigma3_offset

    cell = BiaxialCell(particles=36, dt_fraction=0.1, output_every=50, max_settle_time=1.0, max_strain=0.02,
                       lid_speed=0.05, servo_mass_factor=0.01)
    prepared = prepare(cell, tmp_path)
    assert prepared.held, [str(criterion) for criterion in prepared.criteria]
    simulation = compression_simulation(cell, prepared)
    width, height = LAYOUT.inner_size(prepared.handover.state.position)
    side_stress, heights = [], []

    def record(simulation):
        inner_height = LAYOUT.inner_size(simulation.state.position)[1]
        force = simulation.state.body_force
        side_stress.extend([-force[2, 0] / inner_height, force[3, 0] / inner_height])
        heights.append(inner_height)

    start = simulation.state.position[[2, 3], 0].copy()
    steps = int(np.ceil(cell.max_strain * height / cell.lid_speed / simulation.dt))
    simulation.run(steps=steps, callback=record)
    end = simulation.state.position[[2, 3], 0]
    outward_speed = 0.5 * ((end[1] - start[1]) - (end[0] - start[0])) / (steps * simulation.dt)
    mass, dt = simulation.model.servo.mass, simulation.dt
    tolerance = mass * cell.lid_speed * (width / height) / (dt * height)
    offset = float(np.mean(side_stress)) - cell.side_pressure
    assert outward_speed > 0  # the sheared packing widens
    assert abs(offset) <= tolerance  # measured: 69 N/m against 296 N/m
    # the offset is the servo's lag (measured 69.4 against 69.2 N/m)
    assert offset == pytest.approx(expected_sigma3_offset(mass, dt, outward_speed, float(np.mean(heights))), rel=0.05)
