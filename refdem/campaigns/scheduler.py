"""Running many biaxial runs: a local process pool, or a Dask cluster.

:func:`run_variants` runs every distinct :class:`refdem.biaxial.BiaxialCell` of a list in its
own folder ``OUT/runs/<name>`` (the name is the cell's label unless given, so a variant that
several figures share runs once). Local runs go to a process pool
(``concurrent.futures.ProcessPoolExecutor``) with one run per worker in flight: the next run
is submitted when one ends, so none waits in the pool's queue. With
``scheduler="tcp://HOST:PORT"`` they go to a Dask cluster instead (optional extra
``refdem[cluster]``).

A finished run (:func:`is_finished`) is never redone; an unfinished one resumes
(:func:`refdem.biaxial.pipeline.run_cell` resumes). A sweep interrupted by Ctrl-C or SIGTERM
leaves the checkpoint of every run that was in flight (:func:`_stop_workers`), and the same
call again resumes them.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict
from pathlib import Path

from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.criteria import PreparationFailed
from refdem.biaxial.pipeline import run_cell
from refdem.biaxial.summary import read_summary
from refdem.biaxial_pictures import CompressionRecorder, write_prepared_picture, write_run_pictures
from refdem.io import read_csv
from refdem.runner import RunInterrupted, termination_as_interrupt
from refdem.simulation import SimulationError, preferred_engine

FINISHED_STRAIN_TOLERANCE = 1.0e-6
"""Relative: the lid moves at exactly ``lid_speed`` and the step count is rounded up, so the
last strain reaches ``max_strain`` up to the rounding of ``(h0 - h) / h0``."""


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
        # Ctrl-C or SIGTERM, inside a run or between two of its stages, ends the sweep: it does
        # not go on to the next run
        with termination_as_interrupt():
            for name, cell in pending:
                try:
                    run_one(cell, folders[name], engine, animate=cell.label in animate)
                except (RunInterrupted, KeyboardInterrupt):
                    raise RunInterrupted("sweep interrupted: the running run wrote its checkpoint (or ended its "
                                         "stage); run the same command again to resume") from None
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
