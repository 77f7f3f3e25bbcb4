"""Runs with output: CSV time series, checkpoints, resume, progress, diagnostics.

A run in folder ``DIR`` writes

- ``scene.json``        the scene's source (when it has one) and resolved parameters;
- ``timeseries.csv``    one row at step 0 and every ``output.every`` steps;
- ``checkpoint.npz``    the full state, the rows so far and the seconds spent, every
                        ``checkpoint_every`` steps, at the end, and when the run is
                        interrupted (Ctrl-C, SIGTERM: the steps up to the next output
                        are taken first, in one call for the compiled engine);
- ``final_state.npz``   positions, angles, velocities at the end;
- ``diagnostic.npz``    the last good state when a run stops on NaN or a runaway overlap.

``resume=True`` continues from ``checkpoint.npz`` and reproduces the uninterrupted run bit for
bit: the state is restored exactly and the computation is deterministic.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from refdem.io import atomic_write_text, load_npz, save_npz, write_csv
from refdem.scene import scene_parameters_dict
from refdem.simulation import Simulation, SimulationError
from refdem.state import State

Observer = Callable[[Simulation], dict]
CHECKPOINT = "checkpoint.npz"
DIAGNOSTIC = "diagnostic.npz"
CHECKPOINT_OUTPUTS = 10
"""Output intervals between two checkpoints when the scene sets no ``checkpoint_every``."""


class RunInterrupted(RuntimeError):
    """Raised after a checkpoint was written because the run was interrupted."""


_STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
_stop = {"deferred": False, "pending": False}


def _on_stop_signal(signum, frame):
    """Raise KeyboardInterrupt, or, inside :func:`deferred_interrupt`, note it for the block's end."""
    if _stop["deferred"]:
        _stop["pending"] = True
        return
    raise KeyboardInterrupt


@contextmanager
def termination_as_interrupt():
    """Within the block, SIGTERM (``kill``, a job scheduler's stop) and Ctrl-C (SIGINT) raise
    KeyboardInterrupt in the main thread, so that both end the work the same way: at once,
    or, inside :func:`deferred_interrupt`, when that block ends. In other threads, where
    signals cannot be handled, nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous_handlers = {number: signal.signal(number, _on_stop_signal) for number in _STOP_SIGNALS}
    try:
        yield
    finally:
        for number, handler in previous_handlers.items():
            signal.signal(number, handler)


@contextmanager
def deferred_interrupt():
    """A stop signal that arrives inside the block raises KeyboardInterrupt when the block ends.

    A run's steps up to its next output, and that output, run inside one: the compiled engine
    calls back into Python while it steps, and an exception raised by a signal handler inside
    such a callback comes out as a SystemError, not as the interrupt, and would end the run
    without its checkpoint.
    """
    outer = _stop["deferred"]
    _stop["deferred"] = True
    try:
        yield
    finally:
        _stop["deferred"] = outer
        if not outer and _stop["pending"]:
            _stop["pending"] = False
            raise KeyboardInterrupt


@dataclass(frozen=True)
class RunResult:
    """What a run wrote and what it cost.

    ``steps`` are the steps this process made; ``seconds`` (wall) and ``cpu_seconds`` (CPU of
    all threads) are summed over every process that ran a part of the run, as its checkpoints
    recorded them: what the run's steps cost, a resumed run included.
    """

    out_dir: Path
    rows: list[dict]
    steps: int
    seconds: float
    cpu_seconds: float = 0.0


class RunClock:
    """Wall and CPU seconds of a run: those ``recorded`` (wall, cpu) by the processes before
    (its checkpoint) plus this process's since the clock was made."""

    def __init__(self, recorded: tuple[float, float] = (0.0, 0.0)):
        self.recorded = recorded
        self.wall_started = time.perf_counter()
        self.cpu_started = time.process_time()

    def seconds(self) -> tuple[float, float]:
        """(wall, cpu) seconds of the run so far."""
        return (self.recorded[0] + time.perf_counter() - self.wall_started,
                self.recorded[1] + time.process_time() - self.cpu_started)


def standard_row(simulation: Simulation) -> dict:
    """The columns every run writes: time, energies, contacts, non-free body positions/forces."""
    state, model = simulation.state, simulation.model
    row = {"step": state.step, "time": state.time}
    row.update(simulation.energy())
    row["contacts"] = state.contact_count
    row["coordination"] = 2.0 * state.body_contact_count / max(len(model.free), 1)
    for index in np.flatnonzero(~model.is_free):
        name = model.names[index]
        row[f"{name}_x"] = float(state.position[index, 0])
        row[f"{name}_y"] = float(state.position[index, 1])
        row[f"{name}_fx"] = float(state.body_force[index, 0])
        row[f"{name}_fy"] = float(state.body_force[index, 1])
    return row


class Progress:
    """A one-line progress report on stderr, at most once a second.

    The rate and the time left are measured from the first report on: the steps before it
    may include compiling or loading the machine code (37 s against 2 s of steps for the
    README's quick cell), so the first report gives the rate so far and no time left.
    """

    def __init__(self, total_steps: int, start_step: int = 0, label: str = "refdem", stream=None,
                 describe: Callable[[], str] | None = None):
        self.total = total_steps
        self.start_step = start_step
        self.label = label
        self.stream = stream or sys.stderr
        self.describe = describe
        self.start = time.perf_counter()
        self.last = 0.0
        self.first: tuple[float, int] | None = None

    def update(self, step: int, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last < 1.0:
            return
        self.last = now
        if self.first is None:
            self.first = (now, step)
            rate = (step - self.start_step) / max(now - self.start, 1e-9)
            remaining = float("inf")
        else:
            rate = (step - self.first[1]) / max(now - self.first[0], 1e-9)
            remaining = (self.total - step) / rate if rate > 0 else float("inf")
        extra = f"  {self.describe()}" if self.describe else ""
        self.stream.write(
            f"\r[{self.label}] step {step}/{self.total} ({100.0 * step / max(self.total, 1):5.1f} %)"
            f"  {rate:7.1f} steps/s  left {_duration(remaining)}{extra}   "
        )
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


def _duration(seconds: float) -> str:
    if not np.isfinite(seconds):
        return "?"
    minutes, seconds = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{seconds:02d}"


def machine_code_digest(engine: str) -> str | None:
    """For ``engine == "compiled"`` the digest of the sources its machine code is made from
    (:func:`refdem.compiled.machine_code.sources_digest`; runs with the same digest repeat
    each other bit for bit), else None."""
    if engine != "compiled":
        return None
    from refdem.compiled.machine_code import sources_digest

    return sources_digest()


def save_checkpoint(path: Path, simulation: Simulation, rows: list[dict],
                    seconds: tuple[float, float] = (0.0, 0.0)) -> Path:
    """The full state, the rows so far, the scene fingerprint, the engine and its machine-code
    digest (empty for the numpy engines), and the run's (wall, cpu) ``seconds`` so far,
    atomically."""
    arrays = simulation.state.to_arrays()
    arrays["fingerprint"] = np.array(simulation.scene.fingerprint())
    arrays["engine"] = np.array(simulation.engine)
    arrays["machine_code"] = np.array(machine_code_digest(simulation.engine) or "")
    arrays["rows"] = np.array(json.dumps(rows))
    arrays["seconds"] = np.array(seconds, dtype=float)
    return save_npz(path, arrays)


def recorded_seconds(path: Path) -> tuple[float, float]:
    """The (wall, cpu) seconds of a run up to the checkpoint (or diagnostic) ``path``; NaN
    when the file does not record them."""
    arrays = load_npz(path)
    if "seconds" not in arrays:
        return (float("nan"), float("nan"))
    wall, cpu = arrays["seconds"]
    return (float(wall), float(cpu))


def load_checkpoint(path: Path, simulation: Simulation) -> list[dict]:
    """Restore ``simulation.state`` from ``path``; returns the rows written so far.

    Refuses (ValueError) a checkpoint of another scene or engine. A compiled-engine checkpoint
    of machine code made from other (or unrecorded) sources is resumed with a warning on
    stderr: the rest of the run may then equal an uninterrupted run only to rounding.
    """
    arrays = load_npz(path)
    if str(arrays["fingerprint"]) != simulation.scene.fingerprint():
        raise ValueError(f"{path} belongs to a different scene; refusing to resume from it")
    if str(arrays["engine"]) != simulation.engine:
        raise ValueError(f"{path} was written by the {arrays['engine']} engine, not {simulation.engine}")
    current = machine_code_digest(simulation.engine)
    written_by = str(arrays["machine_code"]) if "machine_code" in arrays else None
    if current is not None and written_by != current:
        which = f"other sources (digest {written_by[:12]}" if written_by else "unrecorded sources (no digest"
        sys.stderr.write(f"[refdem] {path} was written by machine code of {which}, now {current[:12]}): resuming; "
                         "the rest of the run may equal an uninterrupted run only to rounding\n")
    simulation.state = State.from_arrays(arrays)
    return json.loads(str(arrays["rows"]))


def run_with_output(
    simulation: Simulation,
    out_dir: str | Path,
    steps: int,
    *,
    resume: bool = False,
    observers: tuple[Observer, ...] = (),
    progress: bool = False,
    checkpoint_every: int | None = None,
    on_output: Callable[[Simulation, list[dict]], None] | None = None,
    describe: Callable[[Simulation], str] | None = None,
    stop_when: Callable[[Simulation], bool] | None = None,
) -> RunResult:
    """Run ``simulation`` to step ``steps`` (total, counted from step 0) writing into ``out_dir``.

    Parameters
    ----------
    observers : tuple of callables
        Each returns extra columns for the CSV row (e.g. the biaxial cell's stress and strain).
    checkpoint_every : int, optional
        Steps between checkpoints; default the scene's ``output.checkpoint_every`` or, when
        that is 0, :data:`CHECKPOINT_OUTPUTS` output intervals.
    on_output : callable, optional
        Called after every CSV write, the first row at step 0 included (e.g. to refresh a
        plot or write a VTK snapshot).
    describe : callable, optional
        Extra text for the progress line (e.g. the strain reached).
    stop_when : callable, optional
        Checked after every CSV row: the run ends early when it returns True (e.g. a packing
        has settled). Checking only at output steps keeps the end step deterministic.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    every = simulation.scene.output.every
    checkpoint_every = checkpoint_every or simulation.scene.output.checkpoint_every or CHECKPOINT_OUTPUTS * every
    checkpoint_path = out_dir / CHECKPOINT

    def make_row() -> dict:
        row = standard_row(simulation)
        for observer in observers:
            row.update(observer(simulation))
        return row

    clock = RunClock()
    if resume and checkpoint_path.exists():
        rows = _resumed_rows(simulation, checkpoint_path, list(make_row()))
        clock = RunClock(recorded_seconds(checkpoint_path))
    else:
        if resume and (out_dir / "timeseries.csv").exists():
            sys.stderr.write(f"[refdem] {out_dir} has output but no checkpoint; starting again from step 0\n")
        rows = _first_rows(simulation, out_dir, make_row(), on_output)

    reporter = None
    if progress:
        reporter = Progress(steps, start_step=simulation.state.step,
                            describe=(lambda: describe(simulation)) if describe else None)
    first_step = simulation.state.step
    with termination_as_interrupt():
        try:
            while simulation.state.step < steps:
                with deferred_interrupt():
                    step = simulation.state.step
                    _checked_advance(simulation, _next_event(step, steps, every, checkpoint_every) - step, out_dir,
                                     rows, clock)
                    step = simulation.state.step
                    if step % every == 0 or step == steps:
                        rows.append(make_row())
                        write_csv(out_dir / "timeseries.csv", rows)
                        if on_output is not None:
                            on_output(simulation, rows)
                        if stop_when is not None and stop_when(simulation):
                            break
                    if step % checkpoint_every == 0:
                        save_checkpoint(checkpoint_path, simulation, rows, clock.seconds())
                    if reporter is not None:
                        reporter.update(step)
        except KeyboardInterrupt:
            save_checkpoint(checkpoint_path, simulation, rows, clock.seconds())
            if reporter is not None:
                reporter.close()
            raise RunInterrupted(
                f"interrupted at step {simulation.state.step}; checkpoint written to {checkpoint_path} "
                "(continue with --resume)"
            ) from None
    if reporter is not None:
        reporter.update(simulation.state.step, force=True)
        reporter.close()
    seconds = clock.seconds()
    save_checkpoint(checkpoint_path, simulation, rows, seconds)
    _save_final_state(out_dir / "final_state.npz", simulation)
    return RunResult(out_dir, rows, simulation.state.step - first_step, *seconds)


def _resumed_rows(simulation: Simulation, checkpoint_path: Path, columns: list[str]) -> list[dict]:
    """The rows of a checkpoint, its state restored into ``simulation``; refused (ValueError)
    when its rows have other ``columns`` than this run writes."""
    rows = load_checkpoint(checkpoint_path, simulation)
    recorded = list(rows[0]) if rows else []
    if recorded and recorded != columns:
        missing = sorted(set(columns) - set(recorded)) or "none"
        extra = sorted(set(recorded) - set(columns)) or "none"
        raise ValueError(
            f"{checkpoint_path} holds rows with other columns than this run writes (missing {missing}, "
            f"extra {extra}): it was written by another version of refdem or with other observers; "
            f"delete {checkpoint_path.parent} to start the run again")
    return rows


def _first_rows(simulation: Simulation, out_dir: Path, first_row: dict, on_output) -> list[dict]:
    """A run's start: ``scene.json`` and the CSV with the row of step 0 (``on_output`` called)."""
    atomic_write_text(
        out_dir / "scene.json",
        json.dumps({"source": simulation.scene.source, "resolved": scene_parameters_dict(simulation.scene),
                    "dt": simulation.dt, "contact_time": simulation.model.contact_time,
                    "engine": simulation.engine}, indent=2, default=float),
    )
    rows = [first_row]
    write_csv(out_dir / "timeseries.csv", rows)
    if on_output is not None:
        on_output(simulation, rows)
    return rows


def _next_event(step: int, steps: int, every: int, checkpoint_every: int) -> int:
    """The first step after ``step`` at which a run writes a row or a checkpoint or ends."""
    return min(steps, (step // every + 1) * every, (step // checkpoint_every + 1) * checkpoint_every)


def _checked_advance(simulation: Simulation, count: int, out_dir: Path, rows: list[dict], clock: RunClock) -> None:
    """``count`` steps (:meth:`Simulation.advance`); when one fails (``SimulationError``), the
    last good state goes to ``diagnostic.npz`` with the rows and the seconds so far, the CSV
    is written, and the error is raised."""
    try:
        simulation.advance(count)
    except SimulationError:
        save_checkpoint(out_dir / DIAGNOSTIC, simulation, rows, clock.seconds())
        write_csv(out_dir / "timeseries.csv", rows)
        raise


def _save_final_state(path: Path, simulation: Simulation) -> Path:
    """Names, positions, angles, velocities and the time at the end of a run, atomically."""
    state = simulation.state
    return save_npz(path, {
        "names": np.array(simulation.model.names), "position": state.position, "angle": state.angle,
        "velocity": state.velocity, "angular_velocity": state.angular_velocity, "time": np.array(state.time),
    })
