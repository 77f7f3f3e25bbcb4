"""Hard cases (docs/model.md#degenerate-cases) inside running simulations: a deep penetration after a fast impact,
a body resting on a wall for 1e4 (1e5, slow) steps, interlocking c-30 % clusters under load."""

from __future__ import annotations

import numpy as np
import pytest

from refdem.scene import Scene
from refdem.simulation import Simulation

YOUNGS_MODULUS = 1.0e7
SIDE = 0.01
MASS = 2640.0 * SIDE**2
GRAVITY = 9.81


def test_fast_head_on_impact_penetrates_deeply_without_creating_energy():
    # Face-to-face free squares: k = Y, m* = m/2:
    # 1/2 m* v_rel^2 = 1/2 Y d^2  ->  d = v_rel sqrt(m*/Y) = 15 m/s × 1.15e-4 s = 17 % of the side,
    # deep but below max_overlap_fraction = 25 %.
    speed = 7.5
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic"],
        "bodies": [
            {"name": "left", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0], "velocity": [speed, 0.0]},
            {"name": "right", "shape": {"rectangle": [SIDE, SIDE]}, "position": [SIDE + 1e-4, 0.0],
             "velocity": [-speed, 0.0]},
        ],
    }))
    initial_kinetic = simulation.energy()["kinetic"]
    deepest = 0.0
    for _ in range(60):
        simulation.step()
        state = simulation.state
        assert np.isfinite(state.position).all() and np.isfinite(state.velocity).all()
        deepest = max(deepest, SIDE - (state.position[1, 0] - state.position[0, 0]))
    expected_depth = 2 * speed * np.sqrt(MASS / 2 / YOUNGS_MODULUS)
    # the discrete peak lies within one step's travel (2 v dt) of the continuous one; the law
    # stiffens slightly (l = a - d), so the depth is a bit below the linear estimate
    assert expected_depth - 2 * speed * simulation.dt * 2 <= deepest <= expected_depth
    assert deepest > 0.15 * SIDE
    assert simulation.state.contact_count == 0  # they separated
    # no energy created, measured from the velocities (total - law_net_work is constant whatever
    # the law does): the net work of the law after separation is bounded by the velocity-Verlet
    # energy excursion (omega dt)^2/4 = 1.2e-2, omega = sqrt(Y/m*); measured +1.67e-3 at dt = T/20
    # (-8.1e-4 at T/40, +6.3e-4 at T/80: the kinks at touch and separation set its sign)
    omega_dt = np.pi * np.sqrt(2.0) / 20.0
    assert abs(simulation.energy()["kinetic"] / initial_kinetic - 1.0) <= omega_dt**2 / 4
    # and the rebound speed is the impact speed within the Verlet error (omega dt)^2/4
    assert simulation.state.velocity[1, 0] == pytest.approx(speed, rel=omega_dt**2 / 4)


def resting_square(**parameters) -> Simulation:
    """A square at rest on a fixed wall floor at its static equilibrium depth.

    Wall law: A = a d, lever r = (a - d)/2 from the centre to the overlap centroid, l = 4 r,
    F = Y a d / (2 (a - d)) = m g  ->  d = 2 m g a / (Y a + 2 m g).
    """
    depth = 2 * MASS * GRAVITY * SIDE / (YOUNGS_MODULUS * SIDE + 2 * MASS * GRAVITY)
    return Simulation(Scene.from_dict({
        "effects": ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
        "parameters": {"gravity": [0.0, -GRAVITY], **parameters},
        "bodies": [
            {"name": "floor", "shape": {"rectangle": [0.1, 0.01]}, "position": [0.0, -0.005],
             "kind": "fixed", "wall": True},
            {"name": "block", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, SIDE / 2 - depth]},
        ],
    })), depth


def check_resting(steps: int):
    simulation, depth = resting_square()
    start = simulation.state.position[1].copy()
    energy = simulation.energy()
    initial, initial_net_work = energy["total"] - energy["law_net_work"], energy["law_net_work"]
    worst_balance = worst_net_work = 0.0
    blocks = 10
    for _ in range(blocks):
        simulation.run(steps=steps // blocks)
        energy = simulation.energy()
        # total changes by the law's net work; total - law_net_work is the balance
        worst_balance = max(worst_balance, energy["total"] - energy["law_net_work"] - initial)
        worst_net_work = max(worst_net_work, abs(energy["law_net_work"] - initial_net_work))
        assert np.isfinite(simulation.state.position).all()
    drift = np.abs(simulation.state.position[1] - start)
    # Started in exact equilibrium: only rounding (relative 1e-16 of the ~26 mN force balance)
    # can move it; the damped contact absorbs it. 1e-6 of the static depth (d ~ 5e-7 m)
    # is far above the rounding response yet far below any physical drift.
    assert drift.max() <= 1e-6 * depth
    assert abs(simulation.state.angle[1]) <= 1e-9
    # no energy created: the balance may not grow beyond rounding of m g y (~1e-16 × m g a)
    assert worst_balance <= 1e-12 * MASS * GRAVITY * SIDE
    # the law does no work on a body that does not move: its net work may change by at most the
    # work of the body's weight over the drift allowed above. The ledger integrates F·v over the
    # corrector's rounding-level velocity (about 1e-14 m/s here) while the overlap stays put:
    # measured 7.8e-14 J over 1e5 steps, 6 % of this bound, growing linearly with the steps
    assert worst_net_work <= MASS * GRAVITY * 1e-6 * depth
    assert simulation.state.contact_count == 1


def test_body_at_rest_on_a_wall_stays_put_for_1e4_steps():
    check_resting(10_000)


@pytest.mark.slow
def test_body_at_rest_on_a_wall_stays_put_for_1e5_steps():
    check_resting(100_000)


def test_interlocking_c30_clusters_under_a_heavy_load_stay_finite_and_lose_energy():
    """Eight c-30 % clusters (non-convex, four monomers each) in a narrow box with a heavy
    block (ten grain masses) dropped on them: many monomer pairs, deep local contacts."""
    simulation = Simulation(Scene.from_dict({
        "effects": ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
        "parameters": {"gravity": [0.0, -GRAVITY]},
        "bodies": [
            {"name": "floor", "shape": {"rectangle": [0.1, 0.01]}, "position": [0.035, -0.005],
             "kind": "fixed", "wall": True},
            {"name": "left", "shape": {"rectangle": [0.01, 0.1]}, "position": [-0.005, 0.05],
             "kind": "fixed", "wall": True},
            {"name": "right", "shape": {"rectangle": [0.01, 0.1]}, "position": [0.075, 0.05],
             "kind": "fixed", "wall": True},
            {"name": "load", "shape": {"rectangle": [0.066, 0.01]}, "position": [0.035, 0.0445], "density": 6000.0,
             "velocity": [0.0, -0.3]},
        ],
        # spacing 17 mm > twice the largest half axis (8.1 mm): nothing overlaps at the start
        "particle_grids": [{"name": "c", "count": 8, "columns": 4, "origin": [0.0095, 0.0091], "spacing": 0.017,
                            "constriction": 0.3, "elongation": 1.4, "seed": 7, "velocity": [0.0, -0.3]}],
    }))
    model = simulation.model
    assert model.monomer_count == 4 + 8 * 4
    initial = simulation.energy()["total"]  # no contact yet: the law's net work is 0
    load = model.body_index("load")
    most_pairs = 0
    for _ in range(30):
        simulation.run(steps=100)
        state = simulation.state
        assert np.isfinite(state.position).all()
        most_pairs = max(most_pairs, state.body_contact_count)
        # damping and friction only take energy; the balance total - law_net_work may only
        # move by the Verlet error (omega dt)^2/4 ~ 1.2e-2 of the contact energy, itself < 10 %
        # of the total here (measured excursions: 5e-14 of the total). The total itself also
        # moves by the law's net work, mostly the -1/3 of the stored energy of corner contacts
        # (docs/model.md#energy-ledger), measured down to -1.2e-2 of the total.
        energy = simulation.energy()
        assert energy["total"] - energy["law_net_work"] <= initial + 1e-3 * abs(initial)
    # measured 5: the load on the upper row and the rows on each other (free-free pairs)
    assert most_pairs >= 4
    # the load is carried on two rows of grains (each ~9 mm high): measured 0.0228 m
    assert simulation.state.position[load, 1] > 0.015
    assert simulation.energy()["damping"] > 0.0
