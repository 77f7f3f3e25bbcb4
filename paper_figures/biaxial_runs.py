"""The biaxial variants behind the paper's Figs. 5, 7, 9–12 and how to run them.

Every figure asks for a set of :class:`refdem.biaxial.BiaxialCell` variants of one base
cell (``QUICK_FIGURE_CELL`` for CI, :data:`refdem.biaxial.PAPER_CELL` with the paper's settings). Each variant runs in
its own folder ``OUT/runs/<cell.label>/``; variants shared between figures (e.g. c-0 %,
elongation 1.0, four monomers appears in Figs. 9 and 10) have the same label and therefore
run once. A finished run (``compression/final_state.npz`` present and the last row at
``max_strain``) is never redone; an unfinished one resumes (``run_cell`` resumes).

Runs go to local processes (``concurrent.futures.ProcessPoolExecutor``) or, with
``scheduler="tcp://HOST:PORT"``, to a Dask cluster (optional extra ``refdem[cluster]``).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from refdem.biaxial.cell import PAPER_CELL, QUICK_CELL, BiaxialCell
from refdem.biaxial.compression import compression_simulation
from refdem.biaxial.criteria import PreparationFailed
from refdem.biaxial.pipeline import run_cell
from refdem.biaxial.preparation import PREPARED, Prepared
from refdem.biaxial_pictures import CompressionRecorder, write_prepared_picture, write_run_pictures
from refdem.io import load_npz, read_csv, write_figure_png
from refdem.metrics import align_on_linear_regime
from refdem.biaxial.summary import read_summary
from refdem.runner import RunInterrupted, load_checkpoint, termination_as_interrupt
from refdem.simulation import Simulation, SimulationError, preferred_engine

QUICK_FIGURE_CELL = replace(
    QUICK_CELL, particles=100, lid_speed=0.025, max_strain=0.08, dt_fraction=0.1, output_every=100,
    max_settle_time=1.0, max_overlap_fraction=0.5, servo_mass_factor=0.01,
)
"""CI size, derived from the quick cell of ``refdem run biaxial`` (:data:`refdem.biaxial.QUICK_CELL`):
the quick figure set runs 19 variants in the test suite, so each is smaller and faster:
100 particles, lid 0.025 m/s to 8 % strain, dt = T/10, and the campaign's runaway-overlap
guard of 0.5 (at 0.25 the Y/4 clusters stop at 5 % strain on a physical lid overlap,
docs/biaxial.md §6), and five times the paper's servo mass: with the paper's, the servo of a
cell this light oscillates against the stiffer contacts of the monomer characteristic length
and never holds σ3 (docs/biaxial.md §3.1). The isotropic protocol prepares such a cell to
every end criterion in about 0.4 s of simulated time.
One run (c-30 %, elongation 1.8, four monomers, to 5 % at 0.025 m/s) took 44 s on the
shared 2-core machine.
"""

MODES = {"quick": QUICK_FIGURE_CELL, "full": PAPER_CELL}

FINISHED_STRAIN_TOLERANCE = 1.0e-6
"""Relative: the lid moves at exactly ``lid_speed`` and the step count is rounded up, so the
last strain reaches ``max_strain`` up to the rounding of ``(h0 - h) / h0``."""


def base_cell(mode: str) -> BiaxialCell:
    """The base cell of ``mode`` (``"quick"`` or ``"full"``)."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {sorted(MODES)}, got {mode!r}")
    return MODES[mode]


def variant(base: BiaxialCell, **changes) -> BiaxialCell:
    """``base`` with ``changes`` (BiaxialCell fields) applied."""
    return replace(base, **changes)


def run_dir(out_dir: str | Path, cell: BiaxialCell) -> Path:
    """Folder of one variant: ``out_dir/runs/<cell.label>``."""
    return Path(out_dir) / "runs" / cell.label


def is_finished(cell: BiaxialCell, folder: str | Path) -> bool:
    """True when the compression of ``cell`` in ``folder`` has reached ``max_strain``.

    A run is finished when its ``summary.json`` belongs to ``cell`` (the summary is written
    last, and it is committed with the CSVs, so a checkout without the binary states still
    knows its finished runs; a field the summary lacks is a later field, and the run had its
    default), or, for runs without a summary, when ``compression/`` holds the final state and
    the CSV reaches ``max_strain``.
    """
    summary = read_summary(folder)
    if summary is not None:
        return {**asdict(BiaxialCell()), **summary["cell"]} == asdict(cell)
    compression = Path(folder) / "compression"
    if not (compression / "final_state.npz").exists() or not (compression / "timeseries.csv").exists():
        return False
    strain = read_csv(compression / "timeseries.csv").get("strain")
    return strain is not None and len(strain) > 0 and strain[-1] >= cell.max_strain * (1 - FINISHED_STRAIN_TOLERANCE)


def run_one(cell: BiaxialCell, folder: str | Path, engine: str | None = None, threads: int | None = None,
            animate: bool = False) -> str:
    """Run (or resume) one variant in ``folder`` unless it is finished; returns the folder.

    A run that was (re)started also writes its pictures into ``folder``
    (:func:`refdem.biaxial_pictures.write_run_pictures`, ``compression.gif`` with ``animate``, and
    ``prepared.png``).

    Raises
    ------
    RuntimeError
        When the simulation stops (``SimulationError``), naming the variant; a plain
        RuntimeError so that it crosses process boundaries.
    """
    folder = Path(folder)
    if threads is not None and engine == "compiled":
        from refdem.compiled.engine import set_threads

        set_threads(threads)
    if not is_finished(cell, folder):
        recorder = CompressionRecorder(folder / "compression", cell.max_strain, cell.output_every, animate=animate)
        try:
            run_cell(cell, folder, engine=engine, on_output=recorder)
        except (SimulationError, PreparationFailed) as error:
            raise RuntimeError(f"variant {cell.label} stopped: {error} (state in {folder})") from None
        write_run_pictures(folder / "compression", folder, cell.label, animate)
        write_prepared_picture(cell, folder, engine)
    return str(folder)


def _estimated_cost(cell: BiaxialCell) -> float:
    """Relative cost (monomers x steps), to start the longest runs first."""
    return cell.monomers * cell.particles * math.sqrt(cell.youngs_modulus) / cell.dt_fraction


class RunsStopped(RuntimeError):
    """Some runs of a set stopped (the others finished); the message names each."""


def run_variants(cells, out_dir: str | Path, workers: int = 2, scheduler: str | None = None,
                 engine: str | None = None, names=None, in_order: bool = False,
                 animate=frozenset()) -> dict[str, Path]:
    """Run every distinct cell of ``cells`` in ``out_dir/runs/<name>``.

    Parameters
    ----------
    cells : iterable of BiaxialCell
    workers : int
        Local processes (ignored with ``scheduler``).
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://HOST:PORT"``); needs ``dask[distributed]``.
    engine : str, optional
        Simulation engine (default :func:`refdem.simulation.preferred_engine`).
    names : iterable of str, optional
        Folder name of each cell (default: its ``label``).
    in_order : bool
        Start the runs in the given order (a priority order); by default the longest first.
    animate : set of str
        Labels of the cells whose runs also record ``compression.gif``.

    Returns
    -------
    dict of name -> Path
        The run folder of every cell.

    Raises
    ------
    ValueError
        When two different cells have the same folder name.
    RunsStopped
        After every run has ended, when some of them stopped or failed (a resume refused, a
        simulation error): naming each. Each is also said on stderr when it happens, and the
        other runs go on.
    refdem.runner.RunInterrupted
        On Ctrl-C or SIGTERM, once every local worker has written its run's checkpoint and
        ended (:func:`_stop_workers`).
    """
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    cells = list(cells)
    names = [cell.label for cell in cells] if names is None else list(names)
    distinct = {}
    for name, cell in zip(names, cells):
        if distinct.setdefault(name, cell) != cell:
            raise ValueError(f"two different cells share the folder name {name!r} (the label leaves out "
                             "lid_speed, max_strain, dt_fraction, ...); give them different seeds, names or out dirs")
    folders = {name: Path(out_dir) / "runs" / name for name in distinct}
    pending = [(name, cell) for name, cell in distinct.items() if not is_finished(cell, folders[name])]
    if not in_order:
        pending.sort(key=lambda item: _estimated_cost(item[1]), reverse=True)
    if not pending:
        return folders
    engine = engine or preferred_engine()
    if scheduler is not None:
        _run_on_dask(pending, folders, scheduler, engine, animate)
        return folders
    failures = []

    def failed(name: str, error: Exception) -> None:
        # said at once (a sweep runs for hours), and the other runs go on
        failures.append(f"{name}: {error}")
        print(f"[refdem] run {name} stopped: {error}", file=sys.stderr, flush=True)

    if workers == 1 or len(pending) == 1:
        for name, cell in pending:
            try:
                run_one(cell, folders[name], engine, animate=cell.label in animate)
            except Exception as error:  # noqa: BLE001 - one run's failure must not end the others
                failed(name, error)
    else:
        processes = min(workers, len(pending))
        threads = max(1, (os.cpu_count() or 1) // processes)
        queue = iter(pending)
        futures = {}

        def submit_next(pool) -> None:
            for name, cell in queue:
                futures[pool.submit(run_one, cell, folders[name], engine, threads, cell.label in animate)] = name
                return

        # forkserver: a parent that has run the compiled engine holds OpenMP threads, and forking it is unsafe
        with ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context("forkserver")) as pool:
            # one run per worker in flight, the next submitted when one ends: nothing waits in the
            # pool's queue, so a worker whose run a stop interrupted has no queued run to take
            for _ in range(processes):
                submit_next(pool)
            try:
                with termination_as_interrupt():
                    while futures:
                        done, _ = wait(futures, return_when=FIRST_COMPLETED)
                        for future in done:
                            name = futures.pop(future)
                            try:
                                future.result()
                            except Exception as error:  # noqa: BLE001 - one run's failure must not end the others
                                failed(name, error)
                            submit_next(pool)
            except KeyboardInterrupt:
                _stop_workers(pool)
                raise RunInterrupted("sweep interrupted: every running run wrote its checkpoint; run the same "
                                     "command again to resume") from None
    if failures:
        raise RunsStopped("; ".join(failures))
    return folders


WORKER_STOP_SECONDS = 10.0
"""How long a stopped worker has to write its checkpoint before it is told again."""


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End a sweep's local runs: every worker gets SIGTERM, on which its run writes a checkpoint
    and ends (:func:`refdem.runner.run_with_output`), and again every
    :data:`WORKER_STOP_SECONDS` until all have ended. Only the runs in flight were submitted, so
    a worker whose run ends has no queued run to take.

    The workers are children of the forkserver, not of this process, so without this they
    would outlive it.
    """
    workers = list(pool._processes.values())  # the executor's own handles on its workers
    while any(worker.is_alive() for worker in workers):
        for worker in workers:
            if worker.is_alive():
                worker.terminate()
        for worker in workers:
            worker.join(timeout=WORKER_STOP_SECONDS)


def _run_on_dask(pending, folders, scheduler: str, engine: str, animate) -> None:
    try:
        from distributed import Client
    except ImportError as error:
        raise ValueError("--scheduler needs dask[distributed] (pip install 'refdem[cluster]')") from error
    with Client(scheduler) as client:
        futures = [client.submit(run_one, cell, str(folders[name]), engine, None, cell.label in animate, pure=False,
                                 key=f"refdem-{name}")
                   for name, cell in pending]
        client.gather(futures)


@dataclass(frozen=True)
class Curve:
    """The compression record of one run; arrays of shape (K,) over the K samples.

    ``aligned_strain`` is ``strain`` shifted so that the linear regime passes through the
    origin (docs/model.md#biaxial-compression), ``stiffness`` [N/m] the slope of that regime.
    """

    strain: np.ndarray
    aligned_strain: np.ndarray
    sigma1: np.ndarray
    volume: np.ndarray
    stiffness: float


def load_curve(folder: str | Path) -> Curve:
    """Read ``folder/compression/timeseries.csv`` of a finished run."""
    columns = read_csv(Path(folder) / "compression" / "timeseries.csv")
    if not columns or "strain" not in columns:
        raise ValueError(f"{folder} has no compression time series")
    side_stress = float(np.mean(0.5 * (columns["sigma3_left"] + columns["sigma3_right"])))
    aligned, stiffness = align_on_linear_regime(columns["strain"], columns["sigma1"], baseline=side_stress)
    return Curve(columns["strain"], aligned, columns["sigma1"], columns["volume"], stiffness)


def final_simulation(cell: BiaxialCell, folder: str | Path) -> Simulation:
    """The compression simulation of a finished run, restored to its last checkpoint."""
    folder = Path(folder)
    checkpoint = folder / "compression" / "checkpoint.npz"
    simulation = compression_simulation(cell, Prepared.load(folder / PREPARED), engine=str(load_npz(checkpoint)["engine"]))
    load_checkpoint(checkpoint, simulation)
    return simulation


def config_settings(config: dict | None) -> dict:
    """``config`` with defaults: mode "quick", out_dir ".", workers 2, scheduler None, seeds (1,)."""
    settings = {"mode": "quick", "out_dir": ".", "workers": 2, "scheduler": None, "seeds": None, **(config or {})}
    unknown = set(settings) - {"mode", "out_dir", "workers", "scheduler", "seeds"}
    if unknown:
        raise ValueError(f"unknown figure config keys: {sorted(unknown)}")
    base_cell(settings["mode"])
    if settings["seeds"] is None:
        settings["seeds"] = (base_cell(settings["mode"]).seed,)
    return settings


def run_curves(config: dict | None, cells: dict) -> dict:
    """Run the named variants ``cells`` (legend -> BiaxialCell) and load their curves."""
    settings = config_settings(config)
    folders = run_variants(cells.values(), settings["out_dir"], settings["workers"], settings["scheduler"])
    return {name: load_curve(folders[cell.label]) for name, cell in cells.items()}


def plot_curves(curves: dict, stress_ax, volume_ax=None) -> None:
    """sigma1 vs aligned eps1 [%] (and the cell volume relative to its start vs eps1) of named curves.

    The volume is divided by its value at the start of the compression: the particle areas
    differ between shape variants (by about 20 % between c-0 % and c-30 %), so absolute
    volumes would set the curves apart by the particles' area, not by how the cells dilate.
    """
    for name, curve in curves.items():
        line, = stress_ax.plot(100 * curve.aligned_strain, curve.sigma1, label=name, linewidth=1.2)
        if volume_ax is not None:
            volume_ax.plot(100 * curve.aligned_strain, curve.volume / curve.volume[0], color=line.get_color(),
                           linewidth=1.2)
    stress_ax.set_ylabel("σ1 at the lid [N/m]")
    stress_ax.legend(fontsize=8)
    if volume_ax is not None:
        volume_ax.set_ylabel("cell volume / start volume")
        volume_ax.set_xlabel("strain ε1 [%] (aligned on the linear regime)")
    else:
        stress_ax.set_xlabel("strain ε1 [%] (aligned on the linear regime)")


def write_png(path: str | Path, draw, panels: int = 2, title: str = "") -> Path:
    """A PNG (Agg, no pyplot state) of ``draw(axes)``; ``axes`` is one axes or a pair."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6, 3 + 2.5 * (panels - 1)), layout="constrained")
    axes = figure.subplots(panels, 1, sharex=True) if panels > 1 else figure.subplots()
    draw(axes)
    if title:
        (axes[0] if panels > 1 else axes).set_title(title, fontsize=9)
    return write_figure_png(path, figure)
