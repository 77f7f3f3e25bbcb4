"""Sweeps of biaxial cells: TOML parsing, local processes, Dask, and no rerun of finished runs."""

from __future__ import annotations

import re

import pytest

from refdem.biaxial.cell import BiaxialCell
from refdem.campaigns.scheduler import RunsStopped, is_finished, run_dir, run_variants
from refdem.campaigns.sweep_file import load_sweep
from refdem.cli import main

TINY = dict(particles=16, max_strain=0.005, lid_speed=0.05, dt_fraction=0.1, output_every=100,
            max_settle_time=1.0, servo_mass_factor=0.02)
"""Tiny cells: a few seconds each, prepared to every end criterion (a servo heavier than the
paper's keeps so light a cell's walls stable), enough to exercise every stage and file."""


def tiny_cells():
    return [BiaxialCell(**TINY), BiaxialCell(**TINY, elongation=1.4)]


def sweep_text(cells_extra=("", "elongation = 1.4\n")) -> str:
    header = "".join(f"{key} = {value!r}\n" for key, value in TINY.items())
    return "".join(f"[[runs]]\n{header}{extra}\n" for extra in cells_extra)


def compression_mtimes(out_dir, cells):
    return {cell.label: (run_dir(out_dir, cell) / "compression" / "final_state.npz").stat().st_mtime_ns
            for cell in cells}


def test_load_sweep_reads_cells(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(sweep_text())
    assert load_sweep(path) == tiny_cells()


@pytest.mark.parametrize("text, message", [
    ("[[runs]]\nparticels = 16\n", "particels"),
    ("title = 'x'\n[[runs]]\nparticles = 16\n", "title"),
    ("[[runs]]\nparticles = 2\n", "particles"),
    ("name = 1\n", "name"),
    ("", "[[runs]]"),
    ("[[runs]\n", "TOML"),
])
def test_bad_sweep_names_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_sweep(path)


def test_bad_sweep_exits_with_code_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[[runs]]\nparticels = 16\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "particels" in capsys.readouterr().err


def test_unknown_figure_name_exits_with_code_2(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["figures", "--only", "fig99"])
    assert exit_info.value.code == 2
    assert "fig99" in capsys.readouterr().err


def test_cells_sharing_a_folder_are_refused(tmp_path):
    with pytest.raises(ValueError, match="share the folder"):
        run_variants([BiaxialCell(**TINY), BiaxialCell(**{**TINY, "lid_speed": 0.02})], tmp_path)


def test_local_processes_run_and_finished_runs_are_not_redone(tmp_path):
    cells = tiny_cells()
    folders = run_variants(cells, tmp_path, workers=2)
    assert all(is_finished(cell, folders[cell.label]) for cell in cells)
    before = compression_mtimes(tmp_path, cells)
    path = tmp_path / "sweep.toml"
    path.write_text(sweep_text())
    assert main(["sweep", str(path), "--out", str(tmp_path), "--workers", "2"]) == 0
    assert compression_mtimes(tmp_path, cells) == before
    report = (tmp_path / "results.md").read_text()
    assert all(f"| {cell.label} |" in report for cell in cells)
    assert (tmp_path / "curves.png").stat().st_size > 10_000


def test_dask_cluster_runs_the_sweep(tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask[distributed] (refdem[cluster]) not installed")
    cells = tiny_cells()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        folders = run_variants(cells, tmp_path, scheduler=cluster.scheduler_address)
        assert all(is_finished(cell, folders[cell.label]) for cell in cells)
        before = compression_mtimes(tmp_path, cells)
        run_variants(cells, tmp_path, scheduler=cluster.scheduler_address)
    assert compression_mtimes(tmp_path, cells) == before


def test_named_runs_and_the_report_are_read_in_file_order(tmp_path):
    from refdem.campaigns.sweep_file import read_sweep, sweep_text

    runs = {"b-first": BiaxialCell(**TINY, elongation=1.4), "a-second": BiaxialCell(**TINY)}
    path = tmp_path / "named.toml"
    path.write_text(sweep_text(runs, "accuracy", comments=("two runs",)))
    sweep = read_sweep(path)
    assert sweep.report == "accuracy" and list(sweep.runs) == ["b-first", "a-second"] and sweep.runs == runs


@pytest.mark.parametrize("text, message", [
    ("report = 'nice'\n[[runs]]\nparticles = 16\n", "report: expected one of"),
    ("[[runs]]\nname = 'x'\nparticles = 16\n[[runs]]\nname = 'x'\nparticles = 20\n", "second run named 'x'"),
    ("[[runs]]\nname = 'a/b'\nparticles = 16\n", "folder name"),
])
def test_bad_names_and_reports_are_refused(tmp_path, text, message):
    from refdem.campaigns.sweep_file import read_sweep

    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_sweep(path)


def test_a_committed_run_without_its_binary_states_is_not_rerun(tmp_path):
    cell = BiaxialCell(**TINY)
    folder = run_variants([cell], tmp_path, workers=1)[cell.label]
    for binary in folder.rglob("*.npz"):  # what a checkout holds: CSVs, scenes, summary
        binary.unlink()
    csv = folder / "compression" / "timeseries.csv"
    before = csv.stat().st_mtime_ns
    assert is_finished(cell, folder)
    run_variants([cell], tmp_path, workers=1)
    assert csv.stat().st_mtime_ns == before
    assert not is_finished(BiaxialCell(**{**TINY, "max_strain": 0.006}), folder)  # another cell's summary


def test_a_summary_without_a_later_field_belongs_to_the_cell_with_its_default(tmp_path):
    import json

    cell = BiaxialCell(**TINY)
    folder = run_variants([cell], tmp_path, workers=1)[cell.label]
    summary_path = folder / "summary.json"
    summary = json.loads(summary_path.read_text())
    del summary["cell"]["max_overlap_fraction"]  # a summary written before the field existed
    summary_path.write_text(json.dumps(summary))
    assert is_finished(cell, folder)
    assert not is_finished(BiaxialCell(**{**TINY, "max_overlap_fraction": 0.5}), folder)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_terminated_sweep_stops_its_workers_and_resumes(tmp_path, workers):
    import os
    import signal
    import threading
    import time

    from refdem.runner import RunInterrupted

    cells = [BiaxialCell(**{**TINY, "max_strain": 0.05, "seed": seed}) for seed in (1, 2, 3)]

    def terminate_once_a_run_writes():
        # the sweep handles SIGTERM from the moment its runs start; its first CSV shows that
        while not list(tmp_path.glob("runs/*/preparation/*/timeseries.csv")):
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=terminate_once_a_run_writes, daemon=True).start()
    with pytest.raises(RunInterrupted, match="run the same command again"):
        run_variants(cells, tmp_path, workers=workers)
    files = {path: path.stat().st_mtime_ns for path in tmp_path.rglob("*") if path.is_file()}
    time.sleep(2.0)
    assert {path: path.stat().st_mtime_ns for path in tmp_path.rglob("*") if path.is_file()} == files  # no worker left
    assert list(tmp_path.glob("runs/*/**/checkpoint.npz"))
    assert not all(is_finished(cell, run_dir(tmp_path, cell)) for cell in cells)
    assert not run_dir(tmp_path, cells[2]).exists()  # no worker took the queued third run
    run_variants(cells, tmp_path, workers=workers)
    assert all(is_finished(cell, run_dir(tmp_path, cell)) for cell in cells)


def test_a_run_that_fails_is_said_at_once_and_the_others_still_run(tmp_path, capsys):
    bad, good = tiny_cells()
    approach = run_dir(tmp_path, bad) / "preparation" / "approach"
    approach.mkdir(parents=True)
    (approach / "checkpoint.npz").write_bytes(b"not a checkpoint")  # its resume fails
    with pytest.raises(RunsStopped, match=re.escape(bad.label) + ".*not a readable state file"):
        run_variants([bad, good], tmp_path, workers=1)
    assert is_finished(good, run_dir(tmp_path, good))
    assert f"[refdem] run {bad.label} stopped:" in capsys.readouterr().err
