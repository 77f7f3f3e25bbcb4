"""The path energy (docs/model.md#energy-ledger, eq. M20) of an overlap: the work done against
the paper's elastic force along the straight push from touching.

- face-on squares: the exact work Y a [−δ − a ln(1 − δ/a)], and the stored energy (M17) is
  within δ/(3a) of it;
- a corner on a face: the push work measured independently (Simpson's rule over the engine's
  own force), of which (M17) gives 3/4;
- a packing: every contact's path energy is positive, and (M17) lies between 3/4 of it and a
  little above it;
- a run folder without its states is refused with the file named.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.preparation import start_scene
from refdem.simulation import Simulation
from refdem.verification.path_energy import compression_budget, contact_energies
from test_energy_ledger import SIDE, YOUNGS_MODULUS, pushed, squares, work_along_the_push


def test_the_path_energy_of_face_on_squares_is_the_exact_work():
    depth = 1e-3 * SIDE
    energies = contact_energies(pushed(squares(), depth))
    exact_work = YOUNGS_MODULUS * SIDE * (-depth - SIDE * math.log1p(-depth / SIDE))
    assert energies.path_energy[0] == pytest.approx(exact_work, rel=1e-12)
    assert energies.model_energy[0] / energies.path_energy[0] - 1.0 == pytest.approx(depth / (3 * SIDE), rel=1e-2)


def test_the_path_energy_of_a_corner_is_the_push_work_and_four_thirds_of_the_stored_energy():
    depth = 1e-3 * SIDE
    corner = squares(angle=math.pi / 4)
    energies = contact_energies(pushed(corner, depth))
    assert energies.path_energy[0] == pytest.approx(work_along_the_push(corner, depth), rel=1e-6)
    assert energies.model_energy[0] / energies.path_energy[0] == pytest.approx(0.75, abs=depth / SIDE)


def test_in_a_packing_every_path_energy_is_positive_and_the_stored_energy_lies_near_it():
    cell = BiaxialCell(particles=100)
    simulation = Simulation(start_scene(cell), engine="compiled")
    simulation.run(3000)  # the loose grid falls and is compacted by the servo
    energies = contact_energies(simulation)
    assert len(energies.path_energy) > 50
    assert np.all(energies.path_energy > 0.0)
    ratio = energies.model_energy / energies.path_energy
    assert np.all((ratio > 0.74) & (ratio < 1.05)), (ratio.min(), ratio.max())


def test_a_run_without_its_states_is_refused_with_the_file_named(tmp_path):
    (tmp_path / "summary.json").write_text('{"cell": {}, "measures": {}}')
    with pytest.raises(ValueError, match="prepared.npz is missing"):
        compression_budget(tmp_path)
