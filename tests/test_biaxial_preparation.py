"""The preparation's end criteria and protocols: each criterion can fail, a failed
preparation does not compress, and both protocols bring a small cell to rest."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.criteria import PreparationFailed, measured_criteria
from refdem.biaxial.pipeline import run_cell
from refdem.biaxial.generation import generate
from refdem.biaxial.preparation import PROTOCOLS, deposited_stages, deposited_start, lid_above_deposit, prepare
from refdem.biaxial.stages import Handover, stage_simulation
from refdem.biaxial.summary import in_verdicts, read_summary

SIGMA3, LID_SPEED = 1.0e4, 0.01


def settled_columns(samples: int = 12, spacing: float = 0.005) -> dict:
    """A window of samples that meets every criterion (0.055 s)."""
    time = np.arange(samples) * spacing
    flat = np.ones(samples)
    return {"time": time, "sigma1": SIGMA3 * flat, "sigma3_left": 1.01 * SIGMA3 * flat,
            "sigma3_right": 0.99 * SIGMA3 * flat, "rms_speed": 5e-4 * flat, "unbalanced_force": 2e-3 * flat,
            "width": 0.4 * flat, "height": 0.41 * flat}


def held(columns, friction_time=0.1) -> dict:
    return {criterion.name: criterion.held
            for criterion in measured_criteria(columns, SIGMA3, LID_SPEED, friction_time)}


def test_a_settled_window_meets_every_criterion():
    assert all(held(settled_columns()).values())


@pytest.mark.parametrize("column, value, name", [
    ("sigma1", 1.04 * SIGMA3, "sigma1"),
    ("sigma3_left", 0.96 * SIGMA3, "sigma3_left"),
    ("sigma3_right", 1.031 * SIGMA3, "sigma3_right"),
    ("rms_speed", 1.1e-3, "rms_speed"),
    ("unbalanced_force", 0.011, "unbalanced_force"),
])
def test_one_sample_out_of_bounds_in_the_window_fails_its_criterion_alone(column, value, name):
    columns = settled_columns()
    columns[column][5] = value
    result = held(columns)
    assert result.pop(name) is False
    assert all(result.values())


def test_a_sample_before_the_window_does_not_count():
    columns = settled_columns(samples=20)
    columns["rms_speed"][3] = 1.0  # 0.095 s before the last sample: outside the 0.05 s window
    assert all(held(columns).values())


@pytest.mark.parametrize("height, expected", [(0.359, False), (0.361, True), (0.439, True), (0.441, False)])
def test_the_cell_must_be_about_square(height, expected):
    columns = settled_columns()
    columns["height"] = np.full(12, height)
    assert held(columns)["aspect"] is expected


def test_friction_must_have_acted_for_a_window_and_a_window_must_be_covered():
    assert held(settled_columns(), friction_time=0.04)["friction_time"] is False
    short = {key: values[:6] for key, values in settled_columns().items()}  # 0.025 s of samples
    assert not any(held(short)[name] for name in ("sigma1", "rms_speed", "unbalanced_force"))


def test_the_failure_names_every_missed_criterion_with_its_value():
    columns = settled_columns()
    columns["rms_speed"][:] = 0.02
    measured = measured_criteria(columns, SIGMA3, LID_SPEED, 0.1)
    message = str(PreparationFailed("e1-c0", measured))
    assert "rms_speed 0.02 (needs <= 0.001 m/s)" in message
    assert "sigma1" not in message


SMALL_CELL = BiaxialCell(particles=16, dt_fraction=0.1, output_every=20, max_settle_time=1.5, max_strain=0.002,
                         lid_speed=0.05, servo_mass_factor=0.02)
"""Sixteen particles; a heavier servo than the paper's keeps so light a cell's walls stable."""


@pytest.mark.parametrize("protocol", sorted(PROTOCOLS))
def test_every_protocol_brings_a_small_cell_to_rest_under_the_lid(tmp_path, protocol):
    prepared = prepare(BiaxialCell(**{**SMALL_CELL.__dict__, "preparation": protocol}), tmp_path)
    assert prepared.held, [str(criterion) for criterion in prepared.criteria]
    assert list(prepared.stages)[-1] == "preparation/relaxation"


def test_the_deposited_lid_starts_just_above_the_highest_grain_and_is_never_raised():
    cell = BiaxialCell(**{**SMALL_CELL.__dict__, "preparation": "deposited"})
    box = deposited_start(cell)
    handover = Handover(stage_simulation(cell, deposited_stages(cell)[0].setting, box, "vectorized").state,
                        np.zeros(0, dtype=int), box.wall_length)
    fallen = handover.state.position.copy()
    fallen[LAYOUT.first_particle:, 1] *= 0.5  # a deposit half as tall as the grid
    handover = replace(handover, state=replace(handover.state, position=fallen))
    lowered = lid_above_deposit(cell)(handover).state.position
    lid_face = lowered[LAYOUT.lid, 1] - 0.5 * LAYOUT.thickness
    assert lid_face == pytest.approx(fallen[LAYOUT.first_particle:, 1].max() + 0.5 * generate(cell).spacing)
    moved = np.any(lowered != fallen, axis=1)
    assert moved.tolist() == [index == LAYOUT.lid for index in range(len(fallen))]
    again = lid_above_deposit(cell)(replace(handover, state=replace(handover.state, position=lowered)))
    assert np.array_equal(again.state.position, lowered)


UNFINISHED_CELL = BiaxialCell(**{**SMALL_CELL.__dict__, "max_settle_time": 0.1})
"""Its time budget ends before the packing comes to rest."""


def test_a_failed_preparation_does_not_compress_unless_forced(tmp_path):
    with pytest.raises(PreparationFailed, match="failed its end criteria: .*needs"):
        run_cell(UNFINISHED_CELL, tmp_path)
    assert not (tmp_path / "compression").exists()
    assert (tmp_path / "prepared.npz").exists()  # nothing written is lost
    run_cell(UNFINISHED_CELL, tmp_path, force_compression=True)
    summary = read_summary(tmp_path)
    assert summary["preparation"]["held"] is False and summary["preparation"]["forced"] is True
    assert not in_verdicts(summary)


def test_the_command_line_refuses_a_failed_preparation_with_one_line_and_exit_2(tmp_path):
    cell_file = tmp_path / "cell.toml"
    fields = {key: value for key, value in UNFINISHED_CELL.__dict__.items()}
    cell_file.write_text("[biaxial_cell]\n" + "".join(f"{key} = {json.dumps(value)}\n" for key, value in fields.items()))
    completed = subprocess.run([sys.executable, "-c", "import sys; from refdem.cli import main; "
                                f"sys.exit(main(['run', {str(cell_file)!r}, '--out', {str(tmp_path / 'out')!r}, '--quiet']))"],
                               capture_output=True, text=True, timeout=600)
    assert completed.returncode == 2, completed.stderr
    lines = [line for line in completed.stderr.splitlines() if "failed its end criteria" in line]
    assert len(lines) == 1 and "needs" in lines[0]
    assert not (tmp_path / "out" / "compression").exists()

