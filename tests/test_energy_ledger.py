"""The energy columns (docs/model.md#energy-ledger): the stored elastic energy (eq. M17), the
law's net work (eq. M18) and the balance total − law_net_work (eq. M19).

- the stored energy of face-on squares is Y a δ² / (2 l a) with l = a − δ (a free pair) or
  2 (a − δ) (a wall), and zero without a contact;
- against the work done along a straight push it is exact to leading order for face-on squares
  and 3/4 of it for a corner (the overlap's chord grows with the depth);
- after a frictionless, undamped oblique impact of two dodecagons (Gear 5, dt = T/100) nothing
  is stored and the law's net work is the measured kinetic energy change, to the error of the
  trapezoidal rule that integrates the elastic power;
- the CSV rows of a run carry these columns;
- the map of the law's net work (``refdem.verification.law_net_work``) converges and writes its files.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from refdem.io import read_csv
from refdem.runner import run_with_output
from refdem.scene import Scene
from refdem.simulation import Simulation
from refdem.verification import law_net_work

YOUNGS_MODULUS = 1.0e7
DENSITY = 2640.0
SIDE = 0.01
RADIUS = 0.0055
"""Circumradius of the regular dodecagons [m] (the paper's base radius)."""


def squares(angle: float = 0.0, wall: bool = False) -> Simulation:
    """A fixed square (a wall if ``wall``) at the origin and a free square to its right, turned by
    ``angle``, 1 mm away from touching; :func:`pushed` moves it."""
    reach = 0.5 * SIDE * (abs(math.cos(angle)) + abs(math.sin(angle)))
    target = {"name": "target", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0], "kind": "fixed"}
    if wall:
        target["wall"] = True
    return Simulation(Scene.from_dict({
        "effects": ["normal_elastic", "walls"] if wall else ["normal_elastic"],
        "parameters": {"youngs_modulus": YOUNGS_MODULUS},
        "bodies": [target, {"name": "pusher", "shape": {"rectangle": [SIDE, SIDE]},
                            "position": [0.5 * SIDE + reach + 1e-3, 0.0], "angle": angle}],
    }))


def pushed(simulation: Simulation, depth: float) -> Simulation:
    """The pusher of :func:`squares` moved along −x so that it reaches ``depth`` into the target."""
    angle = simulation.state.angle[1]
    reach = 0.5 * SIDE * (abs(math.cos(angle)) + abs(math.sin(angle)))
    position = simulation.state.position.copy()
    position[1, 0] = 0.5 * SIDE + reach - depth
    simulation.state = replace(simulation.state, position=position)
    return simulation


def elastic_force(simulation: Simulation) -> float:
    evaluation = simulation.contact_evaluation()
    return 0.0 if evaluation.contacts.count == 0 else float(evaluation.result.elastic[0])


def test_stored_energy_is_zero_without_contact_and_the_spring_energy_of_face_on_squares():
    simulation = squares()
    assert simulation.state.contact_count == 0 and simulation.stored_elastic_energy() == 0.0
    assert simulation.energy()["elastic"] == 0.0 and simulation.energy()["law_net_work"] == 0.0
    wall = squares(wall=True)
    for depth in (1e-6, 1e-5, 1e-4, 1e-3):
        # A = a δ, L = a; free pair: lever arms (a − δ)/2 from both centres, l = a − δ;
        # wall: l = 4 r_particle = 2 (a − δ) (eq. M7)
        area = SIDE * depth
        expected = YOUNGS_MODULUS * area**2 / (2.0 * (SIDE - depth) * SIDE)
        assert pushed(simulation, depth).stored_elastic_energy() == pytest.approx(expected, rel=1e-12)
        assert pushed(wall, depth).stored_elastic_energy() == pytest.approx(expected / 2.0, rel=1e-12)


def work_along_the_push(simulation: Simulation, depth: float, points: int = 401) -> float:
    """∫ F_el dδ from 0 to ``depth`` along the straight push of :func:`pushed` (Simpson's rule on
    ``points`` points; the force acts along x for these symmetric overlaps)."""
    depths = np.linspace(0.0, depth, points)
    force = np.array([elastic_force(pushed(simulation, value)) for value in depths])
    step = depths[1] - depths[0]
    return float(step / 3.0 * (force[0] + force[-1] + 4.0 * force[1:-1:2].sum() + 2.0 * force[2:-1:2].sum()))


def test_stored_energy_is_the_work_done_to_leading_order_for_a_face_and_three_quarters_of_it_for_a_corner():
    depth = 1e-3 * SIDE
    face = squares()
    # face-on: exact work Y a [−δ − a ln(1 − δ/a)]; the stored energy exceeds it by δ/(3a) + O(δ²)
    exact_work = YOUNGS_MODULUS * SIDE * (-depth - SIDE * math.log1p(-depth / SIDE))
    assert work_along_the_push(face, depth) == pytest.approx(exact_work, rel=1e-9)  # Simpson's error
    stored = pushed(face, depth).stored_elastic_energy()
    assert stored / exact_work - 1.0 == pytest.approx(depth / (3.0 * SIDE), rel=1e-2)
    # a 90° corner (the pusher turned by 45°): A = δ², L = 2δ, so Y A²/(2 l L) = F δ / 4 while
    # the work done is ≈ F δ / 3 (A ∝ δ², l nearly constant): the ratio is 3/4 + O(δ/a)
    # (measured 0.75014 at δ/a = 1e-3)
    corner = squares(angle=math.pi / 4)
    ratio = pushed(corner, depth).stored_elastic_energy() / work_along_the_push(corner, depth)
    assert ratio == pytest.approx(0.75, abs=depth / SIDE)


def dodecagon_impact(fraction: float) -> Simulation:
    """Two regular dodecagons, Gear 5, dt = ``fraction`` T, frictionless and undamped.

    The target (at rest) is turned by 75° so that a face looks up (+y); the projectile is turned
    by 65° (the same face down, turned 10° clockwise), so that one vertex leads, and moves at
    1 m/s at 30° from the face's inward normal; the vertex touches the middle of the face 2.5
    steps after the start.
    """
    period = math.pi * math.sqrt(DENSITY * 3.0 * RADIUS**2 / YOUNGS_MODULUS)
    dt = fraction * period
    speed, approach = 1.0, math.radians(30.0)
    heading = np.array([math.sin(approach), -math.cos(approach)])
    touch = np.array([0.0, RADIUS * math.cos(math.radians(15.0))])
    leading_vertex = RADIUS * np.array([math.cos(math.radians(275.0)), math.sin(math.radians(275.0))])
    centre = touch - 2.5 * speed * dt * heading - leading_vertex
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic"],
        "parameters": {"youngs_modulus": YOUNGS_MODULUS, "density": DENSITY, "dt_fraction": fraction,
                       "gear_values": 5},
        "bodies": [
            {"name": "target", "shape": {"dodecagon": [RADIUS, RADIUS]}, "position": [0.0, 0.0],
             "angle": math.radians(75.0)},
            {"name": "projectile", "shape": {"dodecagon": [RADIUS, RADIUS]}, "position": centre.tolist(),
             "angle": math.radians(65.0), "velocity": (speed * heading).tolist()},
        ],
    }))
    assert simulation.dt == pytest.approx(dt, rel=1e-12)
    return simulation


def run_impact(fraction: float) -> dict:
    """Step :func:`dodecagon_impact` until the first step without contact after the contact,
    recording the energy terms and the elastic power of every step."""
    simulation = dodecagon_impact(fraction)
    start = simulation.energy()
    power = [simulation.state.ledger.previous_power[0]]
    balance, stored, contact_steps = [], [], 0
    while True:
        simulation.step()
        energy = simulation.energy()
        power.append(simulation.state.ledger.previous_power[0])
        balance.append(energy["total"] - energy["law_net_work"] - (start["total"] - start["law_net_work"]))
        stored.append(energy["elastic"])
        if simulation.state.contact_count:
            contact_steps += 1
        elif contact_steps:
            break
        assert len(balance) < 100_000, "the impact must end"
    dt = simulation.dt
    # the trapezoidal rule's leading error term, −dt²/12 (P'(t) − P'(0)), P' from the samples
    # (P'(0) = 0: no contact at the start)
    leading_term = -dt**2 / 12.0 * np.gradient(np.array(power), dt)[1:]
    return {"start": start, "end": simulation.energy(), "balance": np.array(balance), "stored": np.array(stored),
            "leading_term": leading_term, "contact_steps": contact_steps}


FRACTIONS = (1 / 100, 1 / 200, 1 / 400)
"""dt / T of the impact: the acceptance step T/100 and two halvings."""


@pytest.fixture(scope="module")
def impacts():
    return {fraction: run_impact(fraction) for fraction in FRACTIONS}


def ledger_error(run: dict) -> float:
    """|law_net_work − measured kinetic energy change| after the contact [J]."""
    return abs(run["end"]["law_net_work"] - (run["end"]["kinetic"] - run["start"]["kinetic"]))


def test_after_an_oblique_dodecagon_impact_nothing_is_stored_and_the_net_work_is_the_kinetic_change(impacts):
    run = impacts[1 / 100]
    start, end = run["start"], run["end"]
    kinetic = start["kinetic"]
    assert run["contact_steps"] > 100, "the dodecagons must collide"
    assert np.all(run["stored"] >= 0.0) and run["stored"].max() > 0.2 * kinetic
    # no contact left: nothing is stored
    assert end["elastic"] == 0.0
    # the law removed energy in this impact (2.35e-3 of KE0)
    assert end["law_net_work"] < -1e-3 * kinetic
    # law_net_work is the measured kinetic energy change to the integrator's error. The bound:
    # the balance total − law_net_work = kinetic − ∫P_el dt
    # would be constant if the ledger's trapezoidal rule were exact; during the contact it
    # differs from constant by the rule's leading error term −dt²/12 (P'(t) − P'(0)) (to
    # 0.9 %), whose largest size B over the contact (2.4e-5 KE0 at T/100) is the error scale
    # of the ledger. After the contact P' is zero again at both ends, the leading term cancels
    # and the remainder is far below B (measured 1.97e-8 KE0, 8e-4 B; 2.8e-3 B and 1.4e-3 B at
    # T/200 and T/400): the bound used is 1 % of B.
    for fraction in FRACTIONS:
        run = impacts[fraction]
        bound = float(np.abs(run["leading_term"]).max())
        assert np.abs(run["balance"] - run["leading_term"]).max() <= 0.05 * bound, fraction
        assert run["end"]["elastic"] == 0.0
        assert ledger_error(run) <= 0.01 * bound, fraction
    # and that net work is the law's, not the integrator's: converged in dt (two halvings change
    # it by 1.4e-4 of itself)
    finest = impacts[FRACTIONS[-1]]["end"]["law_net_work"]
    assert abs(finest - end["law_net_work"]) <= 1e-3 * abs(end["law_net_work"])


def test_the_ledger_error_of_the_net_work_shrinks_with_the_step(impacts):
    runs = [impacts[fraction] for fraction in FRACTIONS]
    # during the contact the error is the trapezoidal rule's O(dt²): halving dt divides it by 4
    for coarse, fine in zip(runs, runs[1:]):
        ratio = np.abs(coarse["balance"]).max() / np.abs(fine["balance"]).max()
        assert ratio == pytest.approx(4.0, rel=0.05)
    # after the contact the remainder depends on where inside a step the contact ends, so it
    # does not fall at every halving (measured 1.97e-8, 1.72e-8, 2.2e-9 of KE0); over the two
    # halvings it falls by 9.1 (the bound B by 16), asserted: by at least 4
    assert ledger_error(runs[-1]) <= ledger_error(runs[0]) / 4.0


def test_every_csv_row_carries_the_energy_columns(tmp_path):
    gap = 0.0005
    simulation = Simulation(Scene.from_dict({
        "effects": ["normal_elastic"],
        "parameters": {"youngs_modulus": YOUNGS_MODULUS},
        "output": {"every": 10},
        "bodies": [
            {"name": "left", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0], "velocity": [0.1, 0.0]},
            {"name": "right", "shape": {"rectangle": [SIDE, SIDE]}, "position": [SIDE + gap, 0.1 * SIDE],
             "velocity": [-0.1, 0.0], "angle": 0.3},
        ],
    }))
    run_with_output(simulation, tmp_path, 200)
    columns = read_csv(tmp_path / "timeseries.csv")
    for name in ("kinetic", "gravitational", "elastic", "damping", "friction", "wall_work", "law_net_work", "total"):
        assert name in columns
    total = (columns["kinetic"] + columns["gravitational"] + columns["elastic"] + columns["damping"]
             + columns["friction"] - columns["wall_work"])
    np.testing.assert_allclose(columns["total"], total, rtol=1e-12, atol=0.0)
    assert np.all(columns["elastic"] >= 0.0) and columns["elastic"].max() > 0.0
    assert np.all(columns["elastic"][columns["contacts"] == 0] == 0.0)


def test_the_net_work_map_converges_and_writes_its_files(tmp_path):
    rows = law_net_work.law_net_work_map("vectorized", shape_names=("square",), force_points=("chord_midpoint",),
                                         angles=(30.0,), speeds=(0.1,))
    (row,) = rows
    assert row["converged"] and row["dt_over_T"] <= law_net_work.FIRST_FRACTION / 2
    assert abs(row["relative_law_net_work"] - row["coarser_relative_law_net_work"]) <= (
        law_net_work.RELATIVE_TOLERANCE * abs(row["relative_law_net_work"]) + law_net_work.ABSOLUTE_TOLERANCE)
    # the law removes energy in this impact (-1.3e-3 of KE0); the kinetic energy says the same
    # (Gear 5: ledger and velocities differ by the trapezoidal rule's remainder)
    assert row["relative_law_net_work"] < -1e-4
    assert row["relative_kinetic_change"] == pytest.approx(row["relative_law_net_work"], rel=1e-3)
    csv_path, png_path = law_net_work.write_map(rows, tmp_path)
    assert png_path.stat().st_size > 0
    assert law_net_work.read_map(csv_path) == rows
    assert "square | `chord_midpoint`" in law_net_work.largest_values_table(rows)
