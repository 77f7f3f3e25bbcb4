"""The columns a biaxial cell adds to every CSV row (docs/biaxial.md, CSV columns).

Besides the walls' positions and forces of every run (:func:`refdem.runner.standard_row`):
the cell's inner ``width``, ``height`` and ``volume``, the wall stresses ``sigma1`` (lid) and
``sigma3_left``/``sigma3_right``, the rms particle speed, the unbalanced-force ratio, the
orientation order of the particles' long axes, the strain once the compression runs, and the
observables of the contact network over the cell (:mod:`refdem.observables`).
"""

from __future__ import annotations

import numpy as np

from refdem.biaxial.cell import LAYOUT
from refdem.observables import ContactNetwork, contact_network, network_observables


def rms_speed(simulation) -> float:
    """Root-mean-square speed of the particles [m/s]."""
    free = simulation.model.free
    return float(np.sqrt(np.mean(np.sum(simulation.state.velocity[free] ** 2, axis=1))))


def unbalanced_force(network: ContactNetwork) -> float:
    """Mean |net force| on the particles over the mean |contact force| (YADE's
    ``unbalancedForce``); the net force includes gravity. NaN without contact forces."""
    contact_force = float(np.linalg.norm(network.force, axis=1).mean()) if network.count else 0.0
    if contact_force == 0.0:
        return float("nan")
    particles = network.is_particle
    net = network.mass[particles] * np.linalg.norm(network.acceleration[particles], axis=1)
    return float(net.mean()) / contact_force


def orientation_order(simulation) -> float:
    """⟨cos 2θ⟩ of the particles' long axes (their body x-axes, paper eqs. 6–7) against the
    horizontal: +1 all lying, −1 all upright, 0 isotropic."""
    return float(np.mean(np.cos(2.0 * simulation.state.angle[simulation.model.free])))


def cell_observer(initial_height: float | None = None):
    """Observer adding the cell's columns to every CSV row; ``strain = (h0 − h)/h0`` once an
    ``initial_height`` h0 [m] is given (the compression)."""

    def observe(simulation) -> dict:
        state = simulation.state
        width, height = LAYOUT.inner_size(state.position)
        force = state.body_force
        network = contact_network(simulation)
        row = {
            "width": width,
            "height": height,
            "volume": width * height,
            "sigma1": float(force[LAYOUT.lid, 1]) / width,
            "sigma3_left": float(-force[LAYOUT.left, 0]) / height,
            "sigma3_right": float(force[LAYOUT.right, 0]) / height,
            "rms_speed": rms_speed(simulation),
            "unbalanced_force": unbalanced_force(network),
            "orientation_order": orientation_order(simulation),
        }
        if initial_height is not None:
            row["strain"] = (initial_height - height) / initial_height
        row.update(network_observables(network, width * height).columns())
        return row

    return observe
