"""The biaxial cell: parameters, the two phase scenes, and the alignment of curves."""

import re

import numpy as np
import pytest

from refdem.biaxial import BiaxialCell, align_on_linear_regime, cell_scene
from refdem.model import build_model


def test_alignment_puts_the_linear_regime_through_the_baseline_at_zero_strain():
    strain = np.linspace(0.0, 0.05, 51)
    stress = 1e4 + 1e6 * strain
    stress[30:] = stress[29] - 2e5 * (strain[30:] - strain[29])  # softening after the peak
    shifted, stiffness = align_on_linear_regime(strain + 0.01, stress, baseline=1e4)
    assert stiffness == pytest.approx(1e6, rel=1e-12)  # exact line: only rounding
    np.testing.assert_allclose(shifted, strain, atol=1e-15)


def test_alignment_fits_the_first_rise_not_a_later_dip_through_the_same_band():
    strain = np.linspace(0.0, 0.1, 101)
    stress = np.minimum(1e6 * strain, 2e4) + 1e4
    stress[60:70] = 1.5e4  # a collapse back into the 20-60 % band, later recovered
    shifted, stiffness = align_on_linear_regime(strain, stress, baseline=1e4)
    assert stiffness == pytest.approx(1e6, rel=1e-9)
    assert shifted[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"elongation": -1.0}, "elongation: must be positive, got -1.0"),
        ({"constriction": 1.2}, "constriction: must be below 1, got 1.2"),
        ({"constriction": 0.2, "monomers": 1}, "monomers: a constricted particle (constriction 0.2) needs 4 monomers"),
        ({"constriction": 0.2, "monomers": 2}, "monomers: two halves are convex only up to constriction 0.1340"),
        ({"particles": 2}, "particles: must be at least 4, got 2"),
        ({"lid_speed": 0.0}, "lid_speed: must be positive, got 0.0"),
        ({"seed": "abc"}, "seed: expected an integer, got 'abc'"),
        ({"max_strain": float("nan")}, "max_strain: must be finite, got nan"),
    ],
)
def test_bad_cells_are_refused_with_the_field_named(changes, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        BiaxialCell(**changes)


def test_the_phases_differ_only_in_how_the_lid_moves():
    cell = BiaxialCell(particles=9)
    preparation = build_model(cell_scene(cell, "preparation"))
    compression = build_model(cell_scene(cell, "compression"))
    kinds = {body.name: body.kind for body in cell_scene(cell, "preparation").bodies[:4]}
    assert kinds == {"floor": "fixed", "lid": "pressure", "left": "pressure", "right": "pressure"}
    lid = cell_scene(cell, "compression").bodies[1]
    assert lid.kind == "driven" and lid.velocity[1] == -cell.lid_speed
    np.testing.assert_array_equal(preparation.mass, compression.mass)
    assert preparation.servo.mass == pytest.approx(0.002 * preparation.mass[4:].sum(), rel=1e-15)


def test_same_seed_gives_the_same_particle_areas_for_every_shape_variant():
    def areas(cell):
        return np.array([body.template.area for body in cell_scene(cell, "preparation").bodies[4:]])

    solid = areas(BiaxialCell(particles=12, elongation=1.0))
    elongated = areas(BiaxialCell(particles=12, elongation=1.8))
    constricted = areas(BiaxialCell(particles=12, constriction=0.3, monomers=4))
    np.testing.assert_allclose(elongated, solid, rtol=1e-13)  # area 3ab does not depend on ε
    np.testing.assert_allclose(constricted / solid, 0.8, rtol=1e-13)  # c-30 %: area × (1 − 2·0.3/3)


class _StubState:
    def __init__(self, speed, lid_force):
        self.position = np.array([[0.0, 0.0], [0.0, 1.0], [-0.5, 0.5], [0.5, 0.5], [0.0, 0.5]])
        self.velocity = np.array([[0.0, 0.0]] * 4 + [[speed, 0.0]])
        self.body_force = np.array([[0.0, 0.0], [0.0, lid_force], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])


class _StubSimulation:
    def __init__(self, speed, lid_force):
        self.state = _StubState(speed, lid_force)
        self.model = type("Model", (), {"free": np.array([4])})()


@pytest.mark.parametrize(
    "speed, lid_force, expected",
    [(1e-4, 9e3, True), (1e-4, 1e3, False), (1e-1, 9e3, False)],  # inner width 1 - 0 = 1 m: sigma1 = force
)
def test_a_packing_is_prepared_only_at_rest_and_under_the_lid(speed, lid_force, expected):
    from refdem.biaxial import is_settled

    cell = BiaxialCell(particles=4, settle_speed=2e-3, side_pressure=1e4)
    assert is_settled(_StubSimulation(speed, lid_force), cell, thickness=0.0) is expected
