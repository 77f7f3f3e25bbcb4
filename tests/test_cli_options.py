"""Every option of every ``refdem`` subcommand either reaches the code it configures or is refused.

The consumers (the runner, the biaxial cell, the suites, the figure pool) are replaced by
recorders, so each check runs in milliseconds and sees exactly what the command passed on.
``CHECKS`` has one entry per (subcommand, option); the parser is introspected, so an option
added without an entry fails :func:`test_every_option_of_every_subcommand_is_checked`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

import refdem.paper_figures.figure_sets
import refdem.paper_figures.shape_figures
import refdem.paper_figures.sweep_report
import refdem.verification.accuracy_cost
import refdem.verification.suite
from refdem import paper_figures, runner, verification
from refdem.biaxial.cell import QUICK_CELL, BiaxialCell, cell_from_table
from refdem.biaxial import rerun as rerun_module
from refdem.campaigns.sweep_file import Sweep
from refdem.cli import biaxial as biaxial_cli
from refdem.cli import figures as figures_cli
from refdem.cli import build_parser, main
from refdem.scene import read_toml

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCENE = str(EXAMPLES / "two_squares.toml")
"""A scene file: 2 bodies, ``output.duration = 0.01``."""
CELL_FILE = str(EXAMPLES / "biaxial_paper.toml")
"""A ``[biaxial_cell]`` file."""


class Recorder:
    """Stands in for a function; keeps the arguments of every call and returns ``result``."""

    def __init__(self, result=None):
        self.calls: list[tuple[tuple, dict]] = []
        self.result = result

    def __call__(self, *args, **kwargs):
        self.calls.append((args, kwargs))
        return self.result(*args, **kwargs) if callable(self.result) else self.result

    @property
    def last(self) -> tuple[tuple, dict]:
        assert self.calls, "the command did not reach its consumer"
        return self.calls[-1]


@pytest.fixture
def recorders(monkeypatch):
    """Replace every consumer of the command line by a Recorder; returns them by name."""

    def run_with_output(simulation, out_dir, steps, **kwargs):
        return runner.RunResult(Path(out_dir), [], steps, 0.0)

    # Import the figure modules before anything is replaced: a module importing a replaced
    # function by name would keep the recorder after this test (fig5_cell imports run_variants).
    figure_sets = paper_figures.figure_sets
    figure_modules = [figure_sets.figure_module(name) for name in figure_sets.FIGURE_MODULES]
    found = {
        "run_with_output": Recorder(run_with_output),
        "run_cell": Recorder(lambda cell, out_dir, progress=False, engine=None, on_output=None,
                             force_compression=False: runner.RunResult(Path(out_dir), [], 0, 0.0)),
        "plot_stress_strain": Recorder(lambda csv, png, title: png),
        "write_run_pictures": Recorder([]),
        "write_prepared_picture": Recorder(Path("prepared.png")),
        "rerun": Recorder(rerun_module.Comparison(12, ("compression",), None)),
        "write_shape_figures": Recorder([]),
        "run_suite": Recorder([]),
        "run_study": Recorder("summary"),
        "run_variants": Recorder({}),
        "figure_write": Recorder([]),
        "sweep_write": Recorder([]),
    }
    monkeypatch.setattr(runner, "run_with_output", found["run_with_output"])
    monkeypatch.setattr(biaxial_cli, "run_cell", found["run_cell"])
    monkeypatch.setattr(biaxial_cli, "plot_stress_strain", found["plot_stress_strain"])
    monkeypatch.setattr(biaxial_cli, "write_run_pictures", found["write_run_pictures"])
    monkeypatch.setattr(biaxial_cli, "write_prepared_picture", found["write_prepared_picture"])
    monkeypatch.setattr(rerun_module, "rerun", found["rerun"])
    monkeypatch.setattr(paper_figures.shape_figures, "write_shape_figures", found["write_shape_figures"])
    monkeypatch.setattr(verification.suite, "run_suite", found["run_suite"])
    monkeypatch.setattr(verification.accuracy_cost, "run_study", found["run_study"])
    monkeypatch.setattr(figure_sets, "run_variants", found["run_variants"])  # refdem figures
    monkeypatch.setattr(figures_cli, "run_variants", found["run_variants"])  # refdem sweep
    monkeypatch.setattr(paper_figures.sweep_report, "write", found["sweep_write"])
    for module in figure_modules:
        monkeypatch.setattr(module, "write", found["figure_write"])
    monkeypatch.setattr(figures_cli, "read_sweep",
                        lambda path: Sweep({"run": BiaxialCell(particles=16, seed=int(Path(path).stem[-1]))}))
    return found


def refused(argv, option, capsys) -> None:
    """``refdem argv`` exits 2 with a one-line message naming ``option``."""
    capsys.readouterr()  # drop the output of earlier commands
    assert main(argv) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("refdem: error: ") and option in error and "\n" not in error, error


# ---------------------------------------------------------------- shapes


def check_shapes_out(recorders, tmp_path, capsys):
    assert main(["shapes", "--out", str(tmp_path)]) == 0
    assert recorders["write_shape_figures"].last[0] == (tmp_path,)


# ---------------------------------------------------------------- run: scene files and biaxial cells


def scene_run(recorders, *options):
    """Run the scene file with ``options``; returns (simulation, out_dir, steps, keywords) passed on."""
    assert main(["run", SCENE, *options]) == 0
    (simulation, out_dir, steps), keywords = recorders["run_with_output"].last
    return simulation, Path(out_dir), steps, keywords


def biaxial_run(recorders, *options, scene="biaxial"):
    """Run a biaxial cell with ``options``; returns (cell, out_dir, keywords) passed to run_cell."""
    assert main(["run", scene, *options]) == 0
    (cell, out_dir), keywords = recorders["run_cell"].last
    return cell, Path(out_dir), keywords


def check_run_scene(recorders, tmp_path, capsys):
    simulation, *_ = scene_run(recorders, "--out", str(tmp_path))
    assert tuple(simulation.model.names) == ("left", "right")
    cell, *_ = biaxial_run(recorders, "--out", str(tmp_path), scene=CELL_FILE)
    assert cell == cell_from_table(read_toml(CELL_FILE)["biaxial_cell"])
    assert biaxial_run(recorders, "--out", str(tmp_path))[0] == QUICK_CELL
    refused(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path)], "missing.toml", capsys)


def check_run_out(recorders, tmp_path, capsys, monkeypatch):
    assert scene_run(recorders, "--out", str(tmp_path / "a"))[1] == tmp_path / "a"
    assert biaxial_run(recorders, "--out", str(tmp_path / "b"))[1] == tmp_path / "b"
    monkeypatch.chdir(tmp_path)
    assert scene_run(recorders)[1] == Path("run-two_squares")
    assert biaxial_run(recorders)[1] == Path("run-biaxial")


def check_run_engine(recorders, tmp_path, capsys):
    assert scene_run(recorders, "--out", str(tmp_path), "--engine", "plain")[0].engine == "plain"
    assert scene_run(recorders, "--out", str(tmp_path))[0].engine == "vectorized"
    assert biaxial_run(recorders, "--out", str(tmp_path), "--engine", "compiled")[2]["engine"] == "compiled"
    assert biaxial_run(recorders, "--out", str(tmp_path), "--engine", "plain", scene=CELL_FILE)[2]["engine"] == "plain"
    assert biaxial_run(recorders, "--out", str(tmp_path))[2]["engine"] is None  # run_cell's preferred engine


def check_run_resume(recorders, tmp_path, capsys):
    assert scene_run(recorders, "--out", str(tmp_path), "--resume")[3]["resume"] is True
    assert scene_run(recorders, "--out", str(tmp_path))[3]["resume"] is False
    # A biaxial cell always continues from what is in --out (both phases resume), so the flag holds.
    assert biaxial_run(recorders, "--out", str(tmp_path), "--resume")[1] == tmp_path


def check_run_steps(recorders, tmp_path, capsys):
    assert scene_run(recorders, "--out", str(tmp_path), "--steps", "7")[2] == 7
    refused(["run", "biaxial", "--steps", "100", "--out", str(tmp_path)], "--steps", capsys)
    refused(["run", CELL_FILE, "--steps", "100", "--out", str(tmp_path)], "--steps", capsys)
    assert not recorders["run_cell"].calls


def check_run_until(recorders, tmp_path, capsys):
    simulation, _, steps, _ = scene_run(recorders, "--out", str(tmp_path), "--until", "0.002")
    assert steps == round(0.002 / simulation.dt)
    assert scene_run(recorders, "--out", str(tmp_path))[2] == round(0.01 / simulation.dt)  # output.duration
    refused(["run", "biaxial", "--until", "1", "--out", str(tmp_path)], "--until", capsys)
    refused(["run", CELL_FILE, "--until", "1", "--out", str(tmp_path)], "--until", capsys)


def check_run_quiet(recorders, tmp_path, capsys):
    assert scene_run(recorders, "--out", str(tmp_path), "--quiet")[3]["progress"] is False
    assert scene_run(recorders, "--out", str(tmp_path))[3]["progress"] is True
    assert biaxial_run(recorders, "--out", str(tmp_path), "--quiet")[2]["progress"] is False
    assert biaxial_run(recorders, "--out", str(tmp_path))[2]["progress"] is True


def check_run_animate(recorders, tmp_path, capsys):
    assert biaxial_run(recorders, "--out", str(tmp_path), "--animate")[2]["on_output"].animate is True
    assert biaxial_run(recorders, "--out", str(tmp_path))[2]["on_output"].animate is False
    refused(["run", SCENE, "--out", str(tmp_path), "--animate"], "--animate", capsys)


def check_run_force_compression(recorders, tmp_path, capsys):
    assert biaxial_run(recorders, "--out", str(tmp_path), "--force-compression")[2]["force_compression"] is True
    assert biaxial_run(recorders, "--out", str(tmp_path))[2]["force_compression"] is False
    refused(["run", SCENE, "--out", str(tmp_path), "--force-compression"], "--force-compression", capsys)


def check_run_vtk_every(recorders, tmp_path, capsys):
    assert scene_run(recorders, "--out", str(tmp_path), "--vtk-every", "50")[3]["on_output"].every == 50
    assert scene_run(recorders, "--out", str(tmp_path))[3]["on_output"] is None
    assert biaxial_run(recorders, "--out", str(tmp_path), "--vtk-every", "1000")[2]["on_output"].paraview.every == 1000
    assert biaxial_run(recorders, "--out", str(tmp_path))[2]["on_output"].paraview is None


CELL_OPTION_VALUES = {
    "--particles": ("37", 37),
    "--elongation": ("1.4", 1.4),
    "--constriction": ("0.2", 0.2),
    "--monomers": ("2", 2),
    "--characteristic-length": ("monomer", "monomer"),
    "--youngs-modulus": ("2e7", 2e7),
    "--seed": ("0", 0),
    "--max-strain": ("0.03", 0.03),
    "--lid-speed": ("0.02", 0.02),
    "--preparation": ("deposited", "deposited"),
}
"""Each option of the biaxial cell: a value to give and the BiaxialCell field value it must set."""


def cell_option_check(option):
    text, value = CELL_OPTION_VALUES[option]
    field = option[2:].replace("-", "_")

    def check(recorders, tmp_path, capsys):
        # the cell file's particles are constricted by 20 %: two halves need at most 13.4 %
        extra = {"--constriction": ["--monomers", "4"], "--monomers": ["--constriction", "0.1"]}.get(option, [])
        for scene in ("biaxial", CELL_FILE):
            cell, _, _ = biaxial_run(recorders, "--out", str(tmp_path), option, text, *extra, scene=scene)
            assert getattr(cell, field) == value
        assert getattr(QUICK_CELL, field) != value  # the option changed something
        refused(["run", SCENE, "--out", str(tmp_path), option, text], option, capsys)

    return check


def check_run_paper(recorders, tmp_path, capsys):
    cell, _, _ = biaxial_run(recorders, "--out", str(tmp_path), "--paper")
    assert cell == BiaxialCell()
    assert biaxial_run(recorders, "--out", str(tmp_path))[0] == QUICK_CELL
    refused(["run", CELL_FILE, "--out", str(tmp_path), "--paper"], "--paper", capsys)
    refused(["run", SCENE, "--out", str(tmp_path), "--paper"], "--paper", capsys)


# ---------------------------------------------------------------- verify and accuracy


def verify_call(recorders, *options):
    assert main(["verify", *options]) == 0
    (mode, out_dir), keywords = recorders["run_suite"].last
    return mode, Path(out_dir), keywords["engine"]


def check_verify_quick(recorders, tmp_path, capsys):
    assert verify_call(recorders, "--out", str(tmp_path), "--quick")[0] == "quick"
    assert verify_call(recorders, "--out", str(tmp_path))[0] == "quick"


def check_verify_full(recorders, tmp_path, capsys):
    assert verify_call(recorders, "--out", str(tmp_path), "--full")[0] == "full"


def check_verify_out(recorders, tmp_path, capsys):
    assert verify_call(recorders, "--out", str(tmp_path))[1] == tmp_path


def check_verify_engine(recorders, tmp_path, capsys):
    assert verify_call(recorders, "--out", str(tmp_path), "--engine", "plain")[2] == "plain"
    assert verify_call(recorders, "--out", str(tmp_path))[2] == "vectorized"


def accuracy_call(recorders, *options):
    assert main(["accuracy", *options]) == 0
    (out_dir,), keywords = recorders["run_study"].last
    return Path(out_dir), keywords["engine"]


def check_accuracy_out(recorders, tmp_path, capsys):
    assert accuracy_call(recorders, "--out", str(tmp_path))[0] == tmp_path


def check_accuracy_engine(recorders, tmp_path, capsys):
    assert accuracy_call(recorders, "--out", str(tmp_path), "--engine", "plain")[1] == "plain"


# ---------------------------------------------------------------- figures and sweep


def figures_call(recorders, *options):
    """Run ``refdem figures``; returns (cells, out_dir, workers, scheduler) of the pool and the configs."""
    assert main(["figures", *options]) == 0
    (cells, out_dir, workers, scheduler, engine), _ = recorders["run_variants"].last
    cells = list(cells)
    configs = [args[0] for args, _ in recorders["figure_write"].calls]
    return cells, Path(out_dir), workers, scheduler, configs, engine


def check_figures_quick(recorders, tmp_path, capsys):
    configs = figures_call(recorders, "--out", str(tmp_path), "--quick", "--only", "fig5")[4]
    assert configs[-1]["mode"] == "quick"


def check_figures_full(recorders, tmp_path, capsys):
    cells, *_, configs, _ = figures_call(recorders, "--out", str(tmp_path), "--full", "--only", "fig5")
    assert configs[-1]["mode"] == "full"
    assert {cell.particles for cell in cells} == {1400}


def check_figures_paper(recorders, tmp_path, capsys):
    assert main(["figures", "--paper", "--out", str(tmp_path)]) == 0  # writes from finished runs, runs nothing
    assert "## Runs left" in (tmp_path / "results.md").read_text()
    refused(["figures", "--paper", "--out", str(tmp_path), "--workers", "2"], "--workers", capsys)


def check_figures_out(recorders, tmp_path, capsys, monkeypatch):
    _, out_dir, *_, configs, _ = figures_call(recorders, "--out", str(tmp_path), "--only", "fig5")
    assert out_dir == tmp_path and configs[-1]["out_dir"] == str(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert figures_call(recorders, "--only", "fig5")[1] == Path("figures-quick")


def check_figures_only(recorders, tmp_path, capsys):
    figures_call(recorders, "--out", str(tmp_path), "--only", "fig5", "fig7")
    assert len(recorders["figure_write"].calls) == 2
    with pytest.raises(SystemExit) as exit_info:
        main(["figures", "--only", "fig99"])
    assert exit_info.value.code == 2


def check_figures_seeds(recorders, tmp_path, capsys):
    cells, *_ = figures_call(recorders, "--out", str(tmp_path), "--only", "results", "--seeds", "3", "4")
    assert {cell.seed for cell in cells} == {3, 4}
    refused(["figures", "--out", str(tmp_path), "--only", "fig5", "--seeds", "3"], "--seeds", capsys)


def check_figures_workers(recorders, tmp_path, capsys):
    assert figures_call(recorders, "--out", str(tmp_path), "--only", "fig5", "--workers", "3")[2] == 3
    assert figures_call(recorders, "--out", str(tmp_path), "--only", "fig5")[2] == figures_cli.DEFAULT_WORKERS
    refused(["figures", "--out", str(tmp_path), "--workers", "3", "--scheduler", "tcp://host:8786"],
            "--workers", capsys)


def check_figures_scheduler(recorders, tmp_path, capsys):
    assert figures_call(recorders, "--out", str(tmp_path), "--only", "fig5", "--scheduler", "tcp://h:1")[3] == "tcp://h:1"


def sweep_call(recorders, *options, sweep="sweep-1.toml"):
    """Run ``refdem sweep``; returns (cells, out_dir, workers, scheduler) of the pool and (cells, out_dir) written."""
    assert main(["sweep", sweep, *options]) == 0
    (cells, out_dir, workers, scheduler, engine), _ = recorders["run_variants"].last
    cells = list(cells)
    (written_cells, written_dir, _), _ = recorders["sweep_write"].last
    return cells, Path(out_dir), workers, scheduler, written_cells, Path(written_dir), engine


def check_sweep_sweep(recorders, tmp_path, capsys):
    assert sweep_call(recorders, "--out", str(tmp_path), sweep="sweep-5.toml")[0][0].seed == 5


def check_sweep_out(recorders, tmp_path, capsys, monkeypatch):
    _, out_dir, *_, written_dir, _ = sweep_call(recorders, "--out", str(tmp_path))
    assert out_dir == written_dir == tmp_path
    monkeypatch.chdir(tmp_path)
    assert sweep_call(recorders)[1] == Path("sweep-sweep-1")


def check_sweep_report_only(recorders, tmp_path, capsys):
    before = len(recorders["run_variants"].calls)
    assert main(["sweep", "sweep-1.toml", "--out", str(tmp_path), "--report-only"]) == 0
    assert len(recorders["run_variants"].calls) == before  # runs nothing
    (_, written_dir, _), _ = recorders["sweep_write"].last
    assert Path(written_dir) == tmp_path
    refused(["sweep", "sweep-1.toml", "--report-only", "--workers", "2"], "--workers", capsys)


def check_sweep_workers(recorders, tmp_path, capsys):
    assert sweep_call(recorders, "--out", str(tmp_path), "--workers", "3")[2] == 3
    refused(["sweep", "sweep-1.toml", "--workers", "3", "--scheduler", "tcp://host:8786"], "--workers", capsys)


def check_figures_engine(recorders, tmp_path, capsys):
    assert figures_call(recorders, "--out", str(tmp_path), "--only", "fig5", "--engine", "plain")[5] == "plain"
    assert figures_call(recorders, "--out", str(tmp_path), "--only", "fig5")[5] is None  # the preferred engine


def check_sweep_engine(recorders, tmp_path, capsys):
    assert sweep_call(recorders, "--out", str(tmp_path), "--engine", "vectorized")[6] == "vectorized"
    assert sweep_call(recorders, "--out", str(tmp_path))[6] is None


def check_sweep_scheduler(recorders, tmp_path, capsys):
    assert sweep_call(recorders, "--out", str(tmp_path), "--scheduler", "tcp://h:1")[3] == "tcp://h:1"


# ---------------------------------------------------------------- rerun


def check_rerun_run(recorders, tmp_path, capsys):
    assert main(["rerun", str(tmp_path)]) == 0
    assert recorders["rerun"].last[0][0] == str(tmp_path)
    assert "repeat bit for bit (12 CSV rows of compression)" in capsys.readouterr().out


def check_rerun_steps(recorders, tmp_path, capsys):
    main(["rerun", str(tmp_path)])
    assert recorders["rerun"].last[0][1] == 3000
    main(["rerun", str(tmp_path), "--steps", "40"])
    assert recorders["rerun"].last[0][1] == 40
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        main(["rerun", str(tmp_path), "--steps", "0"])
    assert stopped.value.code == 2 and "argument --steps: must be a positive integer, got '0'" in capsys.readouterr().err


# ---------------------------------------------------------------- conformance


def conformance_call(tmp_path, *options, target="refdem.conformance_adapters:overlap_plain"):
    """Run ``refdem conformance``; returns the JSON report it wrote."""
    report = tmp_path / "report.json"
    status = main(["conformance", target, "--report", str(report), *options])
    return status, json.loads(report.read_text())


def check_conformance_target(recorders, tmp_path, capsys):
    status, report = conformance_call(tmp_path, "--case", "catalogue-shared-edge-squares")
    assert status == 0 and report["kind"] == "overlap"
    refused(["conformance", "refdem.no_such_module:f"], "refdem.no_such_module", capsys)


def check_conformance_kind(recorders, tmp_path, capsys):
    status, report = conformance_call(tmp_path, "--kind", "overlap", "--case", "catalogue-shared-edge-squares")
    assert status == 0 and report["kind"] == "overlap"


def check_conformance_case(recorders, tmp_path, capsys):
    _, report = conformance_call(tmp_path, "--case", "catalogue-shared-edge-squares")
    assert [outcome["id"] for outcome in report["outcomes"]] == ["catalogue-shared-edge-squares"]


def check_conformance_report(recorders, tmp_path, capsys):
    conformance_call(tmp_path, "--case", "catalogue-shared-edge-squares")
    assert (tmp_path / "report.json").is_file()


CHECKS = {
    ("shapes", "--out"): check_shapes_out,
    ("run", "scene"): check_run_scene,
    ("run", "--out"): check_run_out,
    ("run", "--engine"): check_run_engine,
    ("run", "--resume"): check_run_resume,
    ("run", "--steps"): check_run_steps,
    ("run", "--until"): check_run_until,
    ("run", "--quiet"): check_run_quiet,
    ("run", "--animate"): check_run_animate,
    ("run", "--force-compression"): check_run_force_compression,
    ("run", "--vtk-every"): check_run_vtk_every,
    **{("run", option): cell_option_check(option) for option in CELL_OPTION_VALUES},
    ("run", "--paper"): check_run_paper,
    ("verify", "--quick"): check_verify_quick,
    ("verify", "--full"): check_verify_full,
    ("rerun", "run"): check_rerun_run,
    ("rerun", "--steps"): check_rerun_steps,
    ("verify", "--out"): check_verify_out,
    ("verify", "--engine"): check_verify_engine,
    ("accuracy", "--out"): check_accuracy_out,
    ("accuracy", "--engine"): check_accuracy_engine,
    ("figures", "--quick"): check_figures_quick,
    ("figures", "--full"): check_figures_full,
    ("figures", "--paper"): check_figures_paper,
    ("figures", "--out"): check_figures_out,
    ("figures", "--only"): check_figures_only,
    ("figures", "--seeds"): check_figures_seeds,
    ("figures", "--workers"): check_figures_workers,
    ("figures", "--scheduler"): check_figures_scheduler,
    ("figures", "--engine"): check_figures_engine,
    ("sweep", "sweep"): check_sweep_sweep,
    ("sweep", "--out"): check_sweep_out,
    ("sweep", "--report-only"): check_sweep_report_only,
    ("sweep", "--workers"): check_sweep_workers,
    ("sweep", "--scheduler"): check_sweep_scheduler,
    ("sweep", "--engine"): check_sweep_engine,
    ("conformance", "target"): check_conformance_target,
    ("conformance", "--kind"): check_conformance_kind,
    ("conformance", "--case"): check_conformance_case,
    ("conformance", "--report"): check_conformance_report,
}
"""(subcommand, option or positional name) -> a check that it is honoured, or refused where it does not apply."""


def parser_options() -> set[tuple[str, str]]:
    """Every (subcommand, option) of the ``refdem`` parser: long option strings and positional names."""
    subcommands = next(action for action in build_parser()._actions if isinstance(action, argparse._SubParsersAction))
    found = set()
    for command, parser in subcommands.choices.items():
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            found.add((command, max(action.option_strings, key=len) if action.option_strings else action.dest))
    return found


def test_every_option_of_every_subcommand_is_checked():
    assert parser_options() == set(CHECKS)


@pytest.mark.parametrize("command, option", sorted(CHECKS))
def test_option_is_honoured_or_refused(command, option, recorders, tmp_path, capsys, monkeypatch):
    check = CHECKS[(command, option)]
    keywords = {"monkeypatch": monkeypatch} if "monkeypatch" in check.__code__.co_varnames else {}
    check(recorders, tmp_path, capsys, **keywords)
