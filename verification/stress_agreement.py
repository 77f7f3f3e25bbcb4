"""Check — the stress inside the packing agrees with the stress on the walls (biaxial cell).

Summing the moment of the contact forces over every particle, the particle–particle contact
points cancel (action = reaction), and what is left is exact (compression positive, V the
cell area width × height, F_w the force on a wall, x_c its contact points)::

    V σ_LW = Σ_wall contacts F_w ⊗ x_c + Σ_particles m_p (a_p - g) ⊗ x_p

Taking y from the floor's face and x from the cell's centre line, the lid's share of the
first sum is ``F_lid h = σ1 w h`` and the side walls' is ``(σ3_left + σ3_right) h w / 2``.
What separates the Love–Weber stress from the wall stresses is then:

- **gravity**: ``-Σ m g (y_p - y_floor) = W (y_cm - y_floor)``: the weight W rests on the
  floor, not on the lid, so the floor carries ``σ1 + W/w`` and the average over the height is
  σ1 plus about half the weight per width;
- **the walls' shear tractions**: the friction forces of the side walls act at heights up to
  h above the floor, those of the floor and lid at distances up to w/2 from the centre line
  (``Σ_side F_y (y_c - y_floor)`` and ``Σ_floor,lid F_x (x_c - x_centre)``). They are
  boundary forces, measured at the walls like σ1 and σ3, and large: the side walls' friction
  carries a third of σ3 in the quick cell (while the lid moves down the particles slide down
  along the side walls, which hold them up);
- **lever arms of the normal forces**: a wall's contact point lies inside the wall, up to an
  overlap depth beyond its face;
- **inertia**: ``Σ m a ⊗ (x - x_0)``, the accelerations of the particles (it contains the
  kinetic term ``Σ m v ⊗ v``: ``Σ m a ⊗ x = d/dt Σ m v ⊗ x - Σ m v ⊗ v``);
- **sampling**: the wall stresses σ1, σ3 of the time series are the forces of the step's
  evaluation, at the predicted state; the Love–Weber stress is evaluated at the corrected
  state of the same step (they differ by the predictor's error).

The expectation is ``σ_yy ≈ σ1 + gravity + side-wall shear`` and
``σ_xx ≈ (σ3_left + σ3_right)/2 + floor/lid shear``. The cell area is the same w × h in σ_LW
and in the wall stresses (σ1 = F/w, σ3 = F/h), so its definition cancels. The tolerance at
every sample is the sum of the absolute values of the last three terms, each contact and each
particle counted with its own magnitude (a bound, not a fit: the terms may partly cancel);
the check passes when the residual stays within it at every sample of the compression.
Inertia dominates the bound: a quasi-static compression keeps it small.
Quick: a 40-particle cell to 4 % strain; full: 400 particles at the paper's lid speed to 5 %.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.pipeline import run_cell
from refdem.observables import contact_network, love_weber_stress
from refdem.verification import core

CELLS = {
    "quick": BiaxialCell(particles=36, lid_speed=0.025, max_strain=0.04, dt_fraction=0.1, output_every=100,
                         max_settle_time=1.0, servo_mass_factor=0.02),
    "full": BiaxialCell(particles=400, lid_speed=0.01, max_strain=0.05, output_every=500),
}
"""The cells compressed, each prepared to every end criterion (docs/biaxial.md §3): quick like
the figures' quick cell but smaller (a 6 × 6 grid, so the isotropic protocol's homothetic
approach starts square), with a servo heavier than the paper's, which would let so light a
cell's walls oscillate; full at 400 particles, the paper's lid speed and time step, to 5 %."""

FLOOR, LID, LEFT, RIGHT = LAYOUT.walls


def separation_terms(simulation) -> dict:
    """The Love–Weber stress, the wall stresses and the terms separating them, now.

    Returns
    -------
    dict of float [N/m]
        ``syy``, ``sxx`` (Love–Weber); ``sigma1``, ``sigma3`` (walls, σ3 the mean of the two
        sides, as in the time series); the expectation's terms ``gravity``
        (W (y_cm - y_floor) / V), ``side_shear`` (Σ_side walls F_y (y_c - y_floor) / V) and
        ``floor_lid_shear`` (Σ_floor, lid F_x (x_c - x_centre) / V); and the bounded terms
        ``lever_y``, ``inertia_y``, ``sampling_y``, ``lever_x``, ``inertia_x``, ``sampling_x``.
    """
    thickness = LAYOUT.thickness
    network = contact_network(simulation)
    position = network.position
    floor_face = position[FLOOR, 1] + 0.5 * thickness
    lid_face = position[LID, 1] - 0.5 * thickness
    left_face = position[LEFT, 0] + 0.5 * thickness
    right_face = position[RIGHT, 0] - 0.5 * thickness
    width, height = right_face - left_face, lid_face - floor_face
    area = width * height
    centre_x = 0.5 * (left_face + right_face)
    stress = love_weber_stress(network, area)

    on_wall = ~network.between_particles
    particle_is_p = network.is_particle[network.body_p]
    wall = np.where(particle_is_p, network.body_q, network.body_p)[on_wall]
    force = np.where(particle_is_p[:, None], network.force, -network.force)[on_wall]  # on the wall
    point = network.point[on_wall]
    side = (wall == LEFT) | (wall == RIGHT)
    # normal-force lever arms: depth of the contact point beyond the wall's face
    depth_y = np.where(wall == LID, point[:, 1] - lid_face, point[:, 1] - floor_face)[~side]
    depth_x = np.where(wall == LEFT, point[:, 0] - left_face, point[:, 0] - right_face)[side]
    particles = network.is_particle
    mass = network.mass[particles]
    acceleration = network.acceleration[particles]
    offset = network.position[particles] - np.array([centre_x, floor_face])
    step_force = simulation.state.body_force
    side_force_step = np.array([-step_force[LEFT, 0], step_force[RIGHT, 0]])
    side_force_now = np.array([-force[wall == LEFT, 0].sum(), force[wall == RIGHT, 0].sum()])
    return {
        "syy": float(stress[1, 1]),
        "sxx": float(stress[0, 0]),
        "sigma1": float(step_force[LID, 1]) / width,
        "sigma3": float(side_force_step.mean()) / height,
        "gravity": -float(np.sum(mass * network.gravity[1] * offset[:, 1])) / area,
        "side_shear": float(np.sum(force[side, 1] * (point[side, 1] - floor_face))) / area,
        "floor_lid_shear": float(np.sum(force[~side, 0] * (point[~side, 0] - centre_x))) / area,
        "lever_y": float(np.sum(np.abs(force[~side, 1] * depth_y))) / area,
        "inertia_y": float(np.sum(mass * np.abs(acceleration[:, 1] * offset[:, 1]))) / area,
        "sampling_y": abs(float(force[wall == LID, 1].sum()) - float(step_force[LID, 1])) / width,
        "lever_x": float(np.sum(np.abs(force[side, 0] * depth_x))) / area,
        "inertia_x": float(np.sum(mass * np.abs(acceleration[:, 0] * offset[:, 0]))) / area,
        "sampling_x": float(np.abs(side_force_now - side_force_step).mean()) / height,
    }


def compress_and_record(cell: BiaxialCell, folder: Path) -> dict:
    """Run the cell in ``folder`` and collect :func:`separation_terms` at every output step.

    Returns a dict of arrays (K,) with the strain of each sample.
    """
    samples = []

    def record(simulation, rows):
        samples.append({"strain": rows[-1]["strain"], **separation_terms(simulation)})

    run_cell(cell, folder, on_output=record)
    return {key: np.array([sample[key] for sample in samples]) for key in samples[0]}


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    cell = CELLS[mode]
    with tempfile.TemporaryDirectory(prefix="refdem-stress-agreement-") as folder:  # a fresh run, no files kept
        terms = compress_and_record(cell, Path(folder))
    seconds = time.perf_counter() - start
    bound_y = terms["lever_y"] + terms["inertia_y"] + terms["sampling_y"]
    bound_x = terms["lever_x"] + terms["inertia_x"] + terms["sampling_x"]
    residual_y = terms["syy"] - terms["sigma1"] - terms["gravity"] - terms["side_shear"]
    residual_x = terms["sxx"] - terms["sigma3"] - terms["floor_lid_shear"]
    side = cell.side_pressure

    def worst(values):
        return float(np.max(np.abs(values))) / side

    details = {
        "cell": cell.label, "samples": len(terms["strain"]), "final_strain": float(terms["strain"][-1]),
        "max |syy - sigma1| / sigma3 (nothing removed)": worst(terms["syy"] - terms["sigma1"]),
        "max |sxx - sigma3| / sigma3 (nothing removed)": worst(terms["sxx"] - terms["sigma3"]),
        "max |gravity term| / sigma3": worst(terms["gravity"]),
        "max |side-wall shear term| / sigma3": worst(terms["side_shear"]),
        "max |floor/lid shear term| / sigma3": worst(terms["floor_lid_shear"]),
        "max |residual y| / sigma3": worst(residual_y),
        "max |residual x| / sigma3": worst(residual_x),
        "rms residual y / sigma3": float(np.sqrt(np.mean(residual_y ** 2))) / side,
        "rms residual x / sigma3": float(np.sqrt(np.mean(residual_x ** 2))) / side,
        "max bound y / sigma3 (lever, inertia, sampling)": [worst(terms[key]) for key in
                                                           ("lever_y", "inertia_y", "sampling_y")],
        "max bound x / sigma3 (lever, inertia, sampling)": [worst(terms[key]) for key in
                                                           ("lever_x", "inertia_x", "sampling_x")],
        "max |residual y| / syy": float(np.max(np.abs(residual_y) / terms["syy"])),
        "max |residual x| / sxx": float(np.max(np.abs(residual_x) / terms["sxx"])),
        # the compression starts with the friction springs at zero: the first sample is a transient
        "after the first sample: max |residual y| / sigma3": worst(residual_y[1:]),
        "after the first sample: max |residual x| / sigma3": worst(residual_x[1:]),
        "after the first sample: max bound y / sigma3": worst(bound_y[1:]),
        "after the first sample: max bound x / sigma3": worst(bound_x[1:]),
        "samples (strain, residual y, bound y, residual x, bound x) / sigma3": np.column_stack([
            terms["strain"], residual_y / side, bound_y / side, residual_x / side, bound_x / side]),
    }
    figure = _plot(terms, expected_y=terms["sigma1"] + terms["gravity"] + terms["side_shear"], bound_y=bound_y,
                   expected_x=terms["sigma3"] + terms["floor_lid_shear"], bound_x=bound_x, cell=cell, out_dir=out_dir)
    reason = ("sum of |lever arm|, |inertia| and |sampling| terms at each sample (derived bound; "
              "module doc); measured = worst residual / bound over the compression")
    return [
        core.make_result("stress_agreement.syy_vs_lid", float(np.max(np.abs(residual_y) / bound_y)), 1.0, 0.0,
                         reason, "at_most", details, (figure,), seconds),
        core.make_result("stress_agreement.sxx_vs_side_walls", float(np.max(np.abs(residual_x) / bound_x)),
                         1.0, 0.0, reason, "at_most", details, (figure,), 0.0),
    ]


def _plot(terms, expected_y, bound_y, expected_x, bound_x, cell, out_dir) -> Path:
    figure, (axis_y, axis_x) = core.new_figure(2, 1, figsize=(6.5, 6.5), sharex=True)
    strain = 100 * terms["strain"]
    axis_y.fill_between(strain, expected_y - bound_y, expected_y + bound_y, color="tab:red", alpha=0.25,
                        label="σ1 + weight + side-wall shear, ± bound")
    axis_y.plot(strain, terms["sigma1"], color="tab:red", linestyle=":", label="σ1 (lid)")
    axis_y.plot(strain, terms["syy"], color="black", linewidth=1, label="σ_yy (Love–Weber)")
    axis_y.set_ylabel("stress [N/m]")
    axis_y.legend(fontsize=7)
    axis_y.set_title(f"stress inside vs on the walls, {cell.label}", fontsize=9)
    axis_x.fill_between(strain, expected_x - bound_x, expected_x + bound_x, color="tab:blue", alpha=0.25,
                        label="σ3 + floor/lid shear, ± bound")
    axis_x.plot(strain, terms["sigma3"], color="tab:blue", linestyle=":", label="σ3 (side walls)")
    axis_x.plot(strain, terms["sxx"], color="black", linewidth=1, label="σ_xx (Love–Weber)")
    axis_x.set_ylabel("stress [N/m]")
    axis_x.set_xlabel("strain ε1 [%]")
    for axis, curves in ((axis_y, (terms["sigma1"], terms["syy"])), (axis_x, (terms["sigma3"], terms["sxx"]))):
        low, high = min(curve.min() for curve in curves), max(curve.max() for curve in curves)
        margin = 0.15 * (high - low) + 0.02 * high
        axis.set_ylim(low - margin, high + margin)  # the band of a transient may leave the frame
    axis_x.legend(fontsize=7)
    return core.save_figure(figure, out_dir, "stress_agreement.png")
