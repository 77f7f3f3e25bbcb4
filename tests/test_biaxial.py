"""The biaxial cell: parameters, the two phase scenes, and the alignment of curves."""

import re

import numpy as np
import pytest

from refdem.biaxial import BiaxialCell, cell_scene
from refdem.metrics import align_on_linear_regime
from refdem.model import build_model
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


TINY_CELL = BiaxialCell(particles=9, dt_fraction=0.1, output_every=20, min_settle_time=0.02, max_settle_time=0.06,
                        max_strain=0.003, lid_speed=0.05)
"""Nine particles, a 0.06 s preparation (about 1400 steps) and a 0.3 % compression: seconds."""


def test_the_compression_starts_from_the_prepared_springs_and_nordsieck_vectors(tmp_path, monkeypatch):
    from refdem import biaxial
    from refdem.state import State

    prepared = biaxial.prepare(TINY_CELL, tmp_path)
    end_of_preparation = State.from_arrays({key[len("state_"):]: value for key, value in prepared.items()
                                            if key.startswith("state_")})
    assert np.count_nonzero(end_of_preparation.memory.spring) > 0  # live tangential springs to carry over
    started = {}

    def capture(simulation, *arguments, **options):
        started["state"] = simulation.state
        started["model"] = simulation.model

    monkeypatch.setattr(biaxial, "run_with_output", capture)
    biaxial.compress(TINY_CELL, tmp_path, prepared)
    first = started["state"]
    assert first.step == 0
    np.testing.assert_array_equal(first.memory.keys, end_of_preparation.memory.keys)
    np.testing.assert_array_equal(first.memory.spring, end_of_preparation.memory.spring)
    np.testing.assert_array_equal(first.nordsieck, end_of_preparation.nordsieck)
    np.testing.assert_array_equal(first.position, end_of_preparation.position)
    assert first.velocity[1].tolist() == [0.0, -TINY_CELL.lid_speed]  # only the lid's kind changed
    side_walls = started["model"].servo.body.tolist()
    assert side_walls == [2, 3]
    np.testing.assert_array_equal(first.servo_speed, end_of_preparation.servo_speed[1:])  # servo order: lid, left, right


def test_a_continued_compression_resumes_bit_for_bit(tmp_path, monkeypatch):
    from refdem import biaxial
    from refdem.io import read_csv
    from refdem.runner import RunInterrupted

    biaxial.run_cell(TINY_CELL, tmp_path / "whole")
    original_step = Simulation.step
    calls = {"count": 0}

    def interrupt_once(simulation):
        if simulation.scene.source["phase"] == "compression" and simulation.state.step == 25 and not calls["count"]:
            calls["count"] += 1
            raise KeyboardInterrupt
        original_step(simulation)

    monkeypatch.setattr(Simulation, "step", interrupt_once)
    with pytest.raises(RunInterrupted):
        biaxial.run_cell(TINY_CELL, tmp_path / "parts")
    biaxial.run_cell(TINY_CELL, tmp_path / "parts")
    assert calls["count"] == 1
    for phase in ("preparation", "compression"):
        whole = (tmp_path / "whole" / phase / "timeseries.csv").read_text()
        assert (tmp_path / "parts" / phase / "timeseries.csv").read_text() == whole, phase
    preparation = read_csv(tmp_path / "whole" / "preparation" / "timeseries.csv")
    compression = read_csv(tmp_path / "whole" / "compression" / "timeseries.csv")
    # the first compression row is the last prepared state: same lid force, same friction ledger
    assert compression["lid_fy"][0] == preparation["lid_fy"][-1]
    assert compression["friction"][0] == preparation["friction"][-1]


def test_the_run_summary_reports_the_side_stress_and_every_measure(tmp_path):
    from refdem import biaxial, metrics
    from refdem.io import read_csv
    from refdem.run_summary import read_summary

    biaxial.run_cell(TINY_CELL, tmp_path)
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
    areas = sum(body.template.area for body in cell_scene(TINY_CELL, "preparation").bodies[4:])
    preparation = read_csv(tmp_path / "preparation" / "timeseries.csv")
    assert summary["preparation"]["packing_fraction"] == pytest.approx(
        areas / (preparation["width"][-1] * preparation["height"][-1]), rel=1e-9)
    assert summary["preparation"]["coordination"] == pytest.approx(preparation["coordination"][-1], rel=1e-12)
    assert summary["compression"]["steps"] == compression["step"][-1]
    if summary["engine"] == "compiled":
        from refdem.compiled.machine_code import sources_digest

        assert summary["machine_code"] == sources_digest()
    else:
        assert summary["machine_code"] is None


def test_a_compression_that_stops_leaves_a_summary_of_what_it_reached(tmp_path, monkeypatch):
    from refdem import biaxial
    from refdem.run_summary import read_summary
    from refdem.simulation import SimulationError

    original_step = Simulation.step

    def stop_at_step_30(simulation):
        if simulation.scene.source["phase"] == "compression" and simulation.state.step == 30:
            raise SimulationError("step 31: runaway overlap between bodies 'p1' and 'p2'", 31)
        original_step(simulation)

    monkeypatch.setattr(Simulation, "step", stop_at_step_30)
    with pytest.raises(SimulationError):
        biaxial.run_cell(TINY_CELL, tmp_path)
    summary = read_summary(tmp_path)
    assert summary["compression"]["stopped"].startswith("step 31: runaway overlap")
    assert summary["compression"]["steps"] == 20  # the last sample written (every 20 steps)
    assert 0 < summary["compression"]["final_strain"] < TINY_CELL.max_strain
