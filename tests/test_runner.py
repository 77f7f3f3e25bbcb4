"""Runs with output: bit-for-bit resume, refused foreign checkpoints, atomic files,
diagnostics on failure, and the ``refdem run`` command line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from refdem import cli
from refdem.io import load_npz, read_csv
from refdem.runner import CHECKPOINT, recorded_seconds, run_with_output
from refdem.scene import Scene
from refdem.simulation import Simulation, SimulationError

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SIDE = 0.01


def grains_on_floor(seed_velocity: float = -0.2) -> dict:
    """Six grains dropping onto a wall floor with friction: contacts, springs and a ledger."""
    return {
        "effects": ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
        "parameters": {"gravity": [0.0, -9.81]},
        "output": {"every": 50, "checkpoint_every": 200},
        "bodies": [{"name": "floor", "shape": {"rectangle": [0.12, 0.01]}, "position": [0.04, -0.005],
                    "kind": "fixed", "wall": True}],
        "particle_grids": [{"name": "grain", "count": 6, "columns": 3, "origin": [0.01, 0.0062],
                            "spacing": 0.016, "seed": 2, "velocity": [0.05, seed_velocity]}],
    }


@pytest.mark.parametrize("engine", ["vectorized", "compiled"])
def test_resume_reproduces_the_uninterrupted_run_bit_for_bit(tmp_path, engine):
    scene = Scene.from_dict(grains_on_floor())
    run_with_output(Simulation(scene, engine=engine), tmp_path / "whole", 600)
    interrupted = Simulation(scene, engine=engine)
    run_with_output(interrupted, tmp_path / "parts", 400)
    assert interrupted.state.contact_count > 0  # the checkpoint holds live friction springs
    assert len(interrupted.state.memory.keys) > 0
    resumed = Simulation(scene, engine=engine)
    result = run_with_output(resumed, tmp_path / "parts", 600, resume=True)
    assert result.steps == 200
    whole_csv = (tmp_path / "whole" / "timeseries.csv").read_text()
    assert (tmp_path / "parts" / "timeseries.csv").read_text() == whole_csv
    first, second = load_npz(tmp_path / "whole" / "final_state.npz"), load_npz(tmp_path / "parts" / "final_state.npz")
    assert first.keys() == second.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], second[key], err_msg=key)
    assert len(read_csv(tmp_path / "whole" / "timeseries.csv")["step"]) == 600 // 50 + 1


@pytest.mark.parametrize("engine", ["vectorized", "compiled"])
def test_resume_from_a_mid_run_checkpoint_matches(tmp_path, engine):
    # checkpoint_every = 200: a run to 500 leaves checkpoint.npz from the end (step 500);
    # a run to 600 resumed from it must equal the uninterrupted one exactly
    scene = Scene.from_dict(grains_on_floor())
    reference = Simulation(scene, engine=engine)
    reference.run(steps=600)
    run_with_output(Simulation(scene, engine=engine), tmp_path, 500)
    resumed = Simulation(scene, engine=engine)
    run_with_output(resumed, tmp_path, 600, resume=True)
    np.testing.assert_array_equal(resumed.state.position, reference.state.position)
    np.testing.assert_array_equal(resumed.state.nordsieck, reference.state.nordsieck)
    assert resumed.energy() == reference.energy()


def test_a_resumed_run_counts_the_seconds_of_every_part(tmp_path):
    scene = Scene.from_dict(grains_on_floor())
    first = run_with_output(Simulation(scene), tmp_path, 400)
    assert recorded_seconds(tmp_path / CHECKPOINT) == (first.seconds, first.cpu_seconds)
    assert first.seconds > 0.0 and first.cpu_seconds > 0.0
    second = run_with_output(Simulation(scene), tmp_path, 600, resume=True)
    assert second.steps == 200
    assert second.seconds > first.seconds and second.cpu_seconds > first.cpu_seconds


@pytest.mark.parametrize("signal_name", ["SIGTERM", "SIGINT"])
def test_a_stop_signal_during_the_steps_lets_them_finish_to_the_next_output_and_writes_the_checkpoint(
        tmp_path, signal_name):
    # the compiled engine calls back into Python inside its steps: an interrupt raised there
    # would come out as a SystemError, so a stop waits until the steps up to the next output
    # (every 50 steps here) and that output are done
    import os
    import signal

    from refdem.runner import RunInterrupted

    simulation = Simulation(Scene.from_dict(grains_on_floor()))
    step = simulation.step

    def step_that_is_stopped_at_step_37():
        if simulation.state.step == 36:
            os.kill(os.getpid(), getattr(signal, signal_name))
        step()

    simulation.step = step_that_is_stopped_at_step_37
    # compared with the handlers before the run: a background job starts with SIGINT ignored
    handlers = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
    with pytest.raises(RunInterrupted, match="interrupted at step 50"):
        run_with_output(simulation, tmp_path, 600)
    assert int(load_npz(tmp_path / CHECKPOINT)["step"]) == 50
    assert len(read_csv(tmp_path / "timeseries.csv")["step"]) == 2  # the rows of steps 0 and 50
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == handlers  # restored
    resumed = Simulation(Scene.from_dict(grains_on_floor()))
    assert run_with_output(resumed, tmp_path, 600, resume=True).steps == 600 - 50


def test_a_checkpoint_of_another_scene_is_refused(tmp_path):
    run_with_output(Simulation(Scene.from_dict(grains_on_floor())), tmp_path, 100)
    other = Simulation(Scene.from_dict(grains_on_floor(seed_velocity=-0.21)))
    with pytest.raises(ValueError, match="different scene"):
        run_with_output(other, tmp_path, 200, resume=True)


def test_a_checkpoint_of_the_other_engine_is_refused(tmp_path):
    scene = Scene.from_dict(grains_on_floor())
    run_with_output(Simulation(scene), tmp_path, 100)
    with pytest.raises(ValueError, match="engine"):
        run_with_output(Simulation(scene, engine="plain"), tmp_path, 200, resume=True)


def test_a_checkpoint_of_other_machine_code_resumes_with_a_warning(tmp_path, capsys):
    from refdem.io import save_npz
    from refdem.runner import machine_code_digest

    scene = Scene.from_dict(grains_on_floor())
    run_with_output(Simulation(scene, engine="compiled"), tmp_path, 100)
    checkpoint = load_npz(tmp_path / CHECKPOINT)
    assert str(checkpoint["machine_code"]) == machine_code_digest("compiled")
    capsys.readouterr()
    run_with_output(Simulation(scene, engine="compiled"), tmp_path, 150, resume=True)
    assert "other sources" not in capsys.readouterr().err  # the same machine code: no warning
    checkpoint = load_npz(tmp_path / CHECKPOINT)
    checkpoint["machine_code"] = np.array("0123456789abcdef of other sources")
    save_npz(tmp_path / CHECKPOINT, checkpoint)
    result = run_with_output(Simulation(scene, engine="compiled"), tmp_path, 200, resume=True)
    warning = capsys.readouterr().err
    assert "machine code of other sources (digest 0123456789ab" in warning and "only to rounding" in warning
    assert result.steps == 50
    checkpoint = load_npz(tmp_path / CHECKPOINT)
    del checkpoint["machine_code"]  # as written before checkpoints recorded it
    save_npz(tmp_path / CHECKPOINT, checkpoint)
    run_with_output(Simulation(scene, engine="compiled"), tmp_path, 250, resume=True)
    assert "machine code of unrecorded sources (no digest" in capsys.readouterr().err


def test_a_checkpoint_with_other_columns_is_refused_with_the_columns_named(tmp_path):
    # e.g. a run started by a version that wrote fewer columns: appending rows with new
    # columns would corrupt the CSV
    scene = Scene.from_dict(grains_on_floor())
    run_with_output(Simulation(scene), tmp_path, 100, observers=(lambda simulation: {"extra_column": 1.0},))
    written = (tmp_path / "timeseries.csv").read_text()
    with pytest.raises(ValueError, match=r"other columns .*extra \['extra_column'\].*delete"):
        run_with_output(Simulation(scene), tmp_path, 200, resume=True)
    assert (tmp_path / "timeseries.csv").read_text() == written  # nothing written was lost


def test_files_are_complete_and_no_temporary_file_is_left(tmp_path):
    run_with_output(Simulation(Scene.from_dict(grains_on_floor())), tmp_path, 250)
    names = sorted(path.name for path in tmp_path.iterdir())
    assert names == sorted(["scene.json", "timeseries.csv", CHECKPOINT, "final_state.npz"])
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob(".*"))
    columns = read_csv(tmp_path / "timeseries.csv")
    np.testing.assert_array_equal(columns["step"], [0, 50, 100, 150, 200, 250])
    assert "floor_fy" in columns and "total" in columns


def overlapping_squares(depth_fraction: float, speed: float = 1.0) -> dict:
    return {
        "effects": ["normal_elastic"],
        "bodies": [
            {"name": "left", "shape": {"rectangle": [SIDE, SIDE]}, "position": [0.0, 0.0], "velocity": [speed, 0.0]},
            {"name": "right", "shape": {"rectangle": [SIDE, SIDE]}, "position": [SIDE * (1 - depth_fraction), 0.0],
             "velocity": [-speed, 0.0]},
        ],
    }


def test_a_runaway_overlap_writes_a_diagnostic_and_names_step_and_bodies(tmp_path):
    # 24 % overlap closing at 20 m/s = 4 % of the side per step: the 25 % limit is crossed
    # in the first step (the repulsion Y d / m ~ 1e5 m/s^2 changes the speed by only 2 m/s)
    simulation = Simulation(Scene.from_dict(overlapping_squares(0.24, speed=10.0)))
    with pytest.raises(SimulationError) as caught:
        run_with_output(simulation, tmp_path, 100)
    message = str(caught.value)
    assert "left" in message and "right" in message and f"step {caught.value.step}" in message
    diagnostic = load_npz(tmp_path / "diagnostic.npz")
    assert int(diagnostic["step"]) == caught.value.step - 1  # the last good state
    assert not list(tmp_path.glob("*.tmp"))


def test_bodies_set_up_too_deep_are_refused_at_construction():
    with pytest.raises(SimulationError, match="step 0.*'left' and 'right'"):
        Simulation(Scene.from_dict(overlapping_squares(0.3)))


def test_a_nan_writes_a_diagnostic(tmp_path, monkeypatch):
    simulation = Simulation(Scene.from_dict(overlapping_squares(0.01)))
    from refdem import contact

    monkeypatch.setattr(contact, "elastic_force", lambda youngs_modulus, area, length: area * np.nan)
    with pytest.raises(SimulationError, match="step 1.*non-finite"):
        run_with_output(simulation, tmp_path, 10)
    assert int(load_npz(tmp_path / "diagnostic.npz")["step"]) == 0


def test_cli_runs_the_two_squares_example(tmp_path, capsys):
    out_dir = tmp_path / "run"
    code = cli.main(["run", str(EXAMPLES / "two_squares.toml"), "--out", str(out_dir), "--steps", "120", "--quiet"])
    assert code == 0
    columns = read_csv(out_dir / "timeseries.csv")
    assert columns["step"][-1] == 120
    # the squares met (0.5 mm gap at 0.2 m/s closes in ~2.5e-3 s, i.e. ~110 steps of T/20)
    final = load_npz(out_dir / "final_state.npz")
    assert list(final["names"]) == ["left", "right"]


def test_cli_reports_a_bad_scene_in_one_line_with_exit_code_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('effects = ["normal_elastic"]\n[[bodies]]\nname = "a"\nshape = { rectangle = [0.01, 0.01] }\ncolour = 1\n')
    assert cli.main(["run", str(bad), "--out", str(tmp_path / "out"), "--steps", "5", "--quiet"]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and "colour" in error
    assert cli.main(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "missing.toml" in capsys.readouterr().err


def test_the_progress_line_measures_its_rate_from_the_first_report_not_from_a_slow_first_call(monkeypatch):
    """A first call that compiles for 40 s must not make the time left read minutes when the
    steps then run at 1000 a second."""
    import io

    from refdem import runner

    clock = iter([0.0, 40.0, 42.0])  # construction, first report after compiling, two seconds later
    monkeypatch.setattr(runner.time, "perf_counter", lambda: next(clock))
    stream = io.StringIO()
    progress = runner.Progress(10000, stream=stream)
    progress.update(250)
    assert "left ?" in stream.getvalue()  # the rate so far includes the compilation
    progress.update(2250)
    last = stream.getvalue().split("\r")[-1]
    assert "1000.0 steps/s" in last and "left 0:00:07" in last  # 7750 steps at 1000 a second
