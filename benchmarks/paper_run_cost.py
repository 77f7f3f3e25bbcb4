"""What one step of a paper run's compression costs, and what its output adds.

    python benchmarks/paper_run_cost.py docs/results/paper/runs/solid-e1.0-isotropic-seed1 [--steps 1500]

The run folder must hold its ``prepared.npz`` (made by the run, not committed). The
compression is stepped from the prepared packing on the compiled engine, with one and with
two threads, ``--steps`` steps in one call as a run takes them between two outputs (CPU and
wall time per step, after as many steps untimed); then the output's parts are timed on the same
state: a CSV row with the cell observer, the rewrite of a 330-row CSV and a checkpoint, and
their share of a step at the campaign's output interval. Start two of these at once to
measure two runs side by side (docs/engines.md, "What a paper run costs").
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

# this checkout's refdem (an installed copy may be another checkout's)
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from refdem.biaxial.cell import BiaxialCell  # noqa: E402
from refdem.biaxial.compression import compression_simulation  # noqa: E402
from refdem.biaxial.observer import cell_observer  # noqa: E402
from refdem.biaxial.preparation import PREPARED, Prepared  # noqa: E402
from refdem.biaxial.summary import read_summary  # noqa: E402
from refdem.compiled.engine import set_threads  # noqa: E402
from refdem.io import write_csv  # noqa: E402
from refdem.runner import CHECKPOINT_OUTPUTS, save_checkpoint, standard_row  # noqa: E402


def cpu_and_wall(function, repeats: int) -> tuple[float, float]:
    """Mean CPU and wall seconds of ``function()`` over ``repeats`` calls, after one call."""
    function()
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(repeats):
        function()
    return (time.process_time() - cpu) / repeats, (time.perf_counter() - wall) / repeats


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=Path, help="a finished paper run with its prepared.npz")
    parser.add_argument("--steps", type=int, default=1500, help="steps timed per thread count")
    arguments = parser.parse_args(argv)
    cell = BiaxialCell(**read_summary(arguments.folder)["cell"])
    simulation = compression_simulation(cell, Prepared.load(arguments.folder / PREPARED), engine="compiled")
    for _ in range(20):
        simulation.step()
    step_cpu = {}
    for threads in (1, 2):
        set_threads(threads)
        cpu, wall = cpu_and_wall(lambda: simulation.run(steps=arguments.steps), 1)
        cpu, wall = cpu / arguments.steps, wall / arguments.steps
        step_cpu[threads] = cpu
        print(f"{threads} thread(s): {1e3 * cpu:.2f} ms CPU, {1e3 * wall:.2f} ms wall per step "
              f"({simulation.state.contact_count} contacts)")
    observer = cell_observer()

    def output_row() -> dict:
        return {**standard_row(simulation), **observer(simulation)}

    rows = [output_row()] * 330
    with tempfile.TemporaryDirectory() as scratch:
        row_cpu, _ = cpu_and_wall(output_row, 10)
        csv_cpu, _ = cpu_and_wall(lambda: write_csv(Path(scratch) / "timeseries.csv", rows), 10)
        checkpoint_cpu, _ = cpu_and_wall(lambda: save_checkpoint(Path(scratch) / "checkpoint.npz", simulation, rows), 5)
    every = cell.output_every
    per_step = (row_cpu + csv_cpu) / every + checkpoint_cpu / (CHECKPOINT_OUTPUTS * every)
    print(f"output: a row {1e3 * row_cpu:.1f} ms, the CSV of 330 rows {1e3 * csv_cpu:.1f} ms, a checkpoint "
          f"{1e3 * checkpoint_cpu:.1f} ms; every {every} steps that is {1e6 * per_step:.1f} µs per step, "
          f"{100 * per_step / step_cpu[1]:.2f} % of a one-thread step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
