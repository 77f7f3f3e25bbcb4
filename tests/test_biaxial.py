"""The biaxial cell: parameters, the stage scenes, the pipeline, and the alignment of curves."""

import re
from dataclasses import replace

import numpy as np
import pytest

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.compression import compression_setting, compression_simulation
from refdem.biaxial.generation import generate
from refdem.biaxial.observer import unbalanced_force
from refdem.biaxial.pipeline import run_cell
from refdem.biaxial.preparation import isotropic_stages, isotropic_start, prepare, relaxation
from refdem.biaxial.scenes import cell_scene
from refdem.metrics import align_on_linear_regime
from refdem.model import build_model
from refdem.observables import ContactNetwork
from refdem.simulation import Simulation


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


def test_the_compression_scene_differs_from_the_relaxation_only_in_how_the_lid_moves():
    cell = BiaxialCell(particles=9)
    box = isotropic_start(cell)
    relaxed = cell_scene(cell, relaxation(cell).setting, box.particle_state, box.wall_position, box.wall_length)
    compression = cell_scene(cell, compression_setting(cell), box.particle_state, box.wall_position, box.wall_length)
    kinds = {body.name: body.kind for body in relaxed.bodies[:4]}
    assert kinds == {"floor": "fixed", "lid": "pressure", "left": "pressure", "right": "pressure"}
    assert {body.name: body.kind for body in compression.bodies[:4]} == {**kinds, "lid": "driven"}
    assert relaxed.effects == compression.effects
    relaxation_model, compression_model = build_model(relaxed), build_model(compression)
    np.testing.assert_array_equal(relaxation_model.mass, compression_model.mass)
    assert compression_model.servo.mass == pytest.approx(0.002 * compression_model.mass[4:].sum(), rel=1e-15)


def test_a_stage_without_gravity_lists_no_gravity_and_a_frictionless_one_has_mu_zero():
    cell = BiaxialCell(particles=9)
    box = isotropic_start(cell)
    approach = isotropic_stages(cell)[0].setting
    scene = cell_scene(cell, approach, box.particle_state, box.wall_position, box.wall_length)
    assert "gravity" not in scene.effects and "pressure_servo" not in scene.effects
    assert scene.contact.friction == 0.0
    assert [body.kind for body in scene.bodies[:4]] == ["fixed", "driven", "driven", "driven"]


def test_same_seed_gives_the_same_particle_areas_for_every_shape_variant():
    def areas(cell):
        return np.array([template.area for template in generate(cell).templates])

    solid = areas(BiaxialCell(particles=12, elongation=1.0))
    elongated = areas(BiaxialCell(particles=12, elongation=1.8))
    constricted = areas(BiaxialCell(particles=12, constriction=0.3, monomers=4))
    np.testing.assert_allclose(elongated, solid, rtol=1e-13)  # area 3ab does not depend on ε
    np.testing.assert_allclose(constricted / solid, 0.8, rtol=1e-13)  # c-30 %: area × (1 − 2·0.3/3)


TINY_CELL = BiaxialCell(particles=16, dt_fraction=0.1, output_every=20, max_settle_time=0.6, max_strain=0.003,
                        lid_speed=0.05, servo_mass_factor=0.02)
"""Sixteen particles prepared to every end criterion in about 0.4 s (7000 steps), then a 0.3 %
compression: seconds. The servo mass is ten times the paper's factor: with the paper's, the
servo of so light a cell oscillates from step to step (docs/biaxial.md §3)."""


def test_the_compression_starts_from_the_prepared_springs_and_nordsieck_vectors(tmp_path):
    prepared = prepare(TINY_CELL, tmp_path)
    assert prepared.held, [str(criterion) for criterion in prepared.criteria]
    end_of_preparation = prepared.handover.state
    assert np.count_nonzero(end_of_preparation.memory.spring) > 0  # live tangential springs to carry over
    simulation = compression_simulation(TINY_CELL, prepared)
    first = simulation.state
    assert first.step == 0 and first.time == 0.0
    np.testing.assert_array_equal(first.memory.keys, end_of_preparation.memory.keys)
    np.testing.assert_array_equal(first.memory.spring, end_of_preparation.memory.spring)
    np.testing.assert_array_equal(first.nordsieck, end_of_preparation.nordsieck)
    np.testing.assert_array_equal(first.position, end_of_preparation.position)
    assert first.velocity[LAYOUT.lid].tolist() == [0.0, -TINY_CELL.lid_speed]  # only the lid's kind changed
    assert simulation.model.servo.body.tolist() == [LAYOUT.left, LAYOUT.right]
    np.testing.assert_array_equal(first.servo_speed, end_of_preparation.servo_speed[1:])  # servo order: lid, left, right


def test_a_continued_compression_resumes_bit_for_bit(tmp_path, monkeypatch):
    from refdem.io import read_csv
    from refdem.runner import RunInterrupted

    run_cell(TINY_CELL, tmp_path / "whole")
    original_advance = Simulation.advance
    calls = {"count": 0}

    def interrupt_once(simulation, steps):
        # a run advances from output to output (every 20 steps): Ctrl-C before the steps from 20
        if simulation.scene.source["stage"]["name"] == "compression" and simulation.state.step == 20 \
                and not calls["count"]:
            calls["count"] += 1
            raise KeyboardInterrupt
        original_advance(simulation, steps)

    monkeypatch.setattr(Simulation, "advance", interrupt_once)
    with pytest.raises(RunInterrupted):
        run_cell(TINY_CELL, tmp_path / "parts")
    run_cell(TINY_CELL, tmp_path / "parts")
    assert calls["count"] == 1
    for stage in ("preparation/approach", "preparation/compaction", "preparation/relaxation", "compression"):
        whole = (tmp_path / "whole" / stage / "timeseries.csv").read_text()
        assert (tmp_path / "parts" / stage / "timeseries.csv").read_text() == whole, stage
    preparation = read_csv(tmp_path / "whole" / "preparation" / "relaxation" / "timeseries.csv")
    compression = read_csv(tmp_path / "whole" / "compression" / "timeseries.csv")
    # the first compression row is the last prepared state: same lid force, same friction ledger
    assert compression["lid_fy"][0] == preparation["lid_fy"][-1]
    assert compression["friction"][0] == preparation["friction"][-1]


def test_the_run_summary_reports_the_side_stress_and_every_measure(tmp_path):
    from refdem import metrics
    from refdem.io import read_csv
    from refdem.biaxial.summary import read_summary

    run_cell(TINY_CELL, tmp_path)
    summary = read_summary(tmp_path)
    compression = read_csv(tmp_path / "compression" / "timeseries.csv")
    both_walls = np.concatenate([compression["sigma3_left"], compression["sigma3_right"]])
    measures = summary["measures"]
    assert measures["sigma3_mean"] == pytest.approx(np.mean(both_walls), rel=1e-12)
    assert measures["sigma3_sd"] == pytest.approx(np.std(both_walls), rel=1e-12)
    assert (measures["sigma3_min"], measures["sigma3_max"]) == (both_walls.min(), both_walls.max())
    assert set(metrics.MEASURE_NAMES) <= set(measures)
    assert measures["peak_deviator"] == pytest.approx(
        np.max(compression["sigma1"] - 0.5 * (compression["sigma3_left"] + compression["sigma3_right"])), rel=1e-12)
    areas = sum(template.area for template in generate(TINY_CELL).templates)
    preparation = read_csv(tmp_path / "preparation" / "relaxation" / "timeseries.csv")
    packing = summary["preparation"]["packing"]
    assert packing["packing_fraction"] == pytest.approx(
        areas / (preparation["width"][-1] * preparation["height"][-1]), rel=1e-9)
    assert packing["coordination"] == preparation["Z"][-1]
    assert packing["orientation_order"] == preparation["orientation_order"][-1]
    assert summary["preparation"]["held"] is True and summary["preparation"]["forced"] is False
    assert set(summary["preparation"]["criteria"]) == {"sigma1", "sigma3_left", "sigma3_right", "rms_speed",
                                                       "unbalanced_force", "aspect", "friction_time"}
    assert summary["compression"]["steps"] == compression["step"][-1]
    if summary["engine"] == "compiled":
        from refdem.compiled.machine_code import sources_digest

        assert summary["machine_code"] == sources_digest()
    else:
        assert summary["machine_code"] is None


def test_a_compression_that_stops_leaves_a_summary_of_what_it_reached(tmp_path, monkeypatch):
    from refdem.biaxial.summary import read_summary
    from refdem.simulation import SimulationError

    original_advance = Simulation.advance

    def stop_at_step_31(simulation, steps):
        if simulation.scene.source["stage"]["name"] == "compression" and simulation.state.step == 20:
            raise SimulationError("step 31: runaway overlap between bodies 'p1' and 'p2'", 31)
        original_advance(simulation, steps)

    monkeypatch.setattr(Simulation, "advance", stop_at_step_31)
    with pytest.raises(SimulationError):
        run_cell(TINY_CELL, tmp_path)
    summary = read_summary(tmp_path)
    assert summary["compression"]["stopped"].startswith("step 31: runaway overlap")
    assert summary["compression"]["steps"] == 20  # the last sample written (every 20 steps)
    assert 0 < summary["compression"]["final_strain"] < TINY_CELL.max_strain


def test_the_unbalanced_force_is_nan_without_contact_forces_and_a_ratio_with_them():
    one = np.ones((1, 2))
    network = ContactNetwork(
        body_p=np.array([0]), body_q=np.array([1]), point=np.zeros((1, 2)), normal=np.array([[1.0, 0.0]]),
        force=np.zeros((1, 2)), normal_force=np.zeros(1), tangential_force=np.zeros(1), position=np.zeros((2, 2)),
        is_particle=np.array([True, True]), mass=np.array([2.0, 2.0]), acceleration=np.vstack([one, 3 * one]),
        gravity=np.zeros(2), time=0.0)
    assert np.isnan(unbalanced_force(network))
    loaded = replace(network, force=np.array([[4.0, 0.0]]))
    assert unbalanced_force(loaded) == pytest.approx(0.5 * (2 * np.sqrt(2) + 6 * np.sqrt(2)) / 4.0)
