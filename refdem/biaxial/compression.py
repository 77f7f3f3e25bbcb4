"""The compression of a prepared packing (paper §3; docs/biaxial.md §4).

The lid moves down at ``lid_speed``; the side walls stay on the servo with σ3; gravity and
the cell's friction act. The compression continues the prepared state
(:func:`refdem.biaxial.stages.continued_state`): positions, velocities, Nordsieck vectors,
Cundall–Strack springs, the side walls' servo speeds and the energy ledger carry over; only
the lid's kind changes (servo → driven), and step and time restart at 0. The strain is
``ε1 = (h0 − h)/h0`` from that moment, sampled every ``output_every`` steps.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.observer import cell_observer
from refdem.biaxial.preparation import Prepared
from refdem.biaxial.scenes import StageSetting
from refdem.biaxial.stages import stage_simulation
from refdem.runner import RunResult, run_with_output
from refdem.simulation import Simulation


def compression_setting(cell: BiaxialCell) -> StageSetting:
    return StageSetting("compression", gravity=True, friction=True, lid="driven", sides="pressure",
                        output_every=cell.output_every)


def compression_simulation(cell: BiaxialCell, prepared: Prepared, engine: str | None = None,
                           preparation_dt: float | None = None) -> Simulation:
    """The compression of ``cell`` at its first step, continuing ``prepared``.

    Parameters
    ----------
    engine : str, optional
        Default :func:`refdem.simulation.preferred_engine`.
    preparation_dt : float, optional
        The preparation's time step [s] when the compression runs another time step or Gear
        order (the Nordsieck vectors are rescaled); by default the compression continues with
        the preparation's integrator.
    """
    lid_velocity = np.zeros((4, 2))
    lid_velocity[LAYOUT.lid] = (0.0, -cell.lid_speed)
    return stage_simulation(cell, compression_setting(cell), prepared.handover, engine, wall_velocity=lid_velocity,
                            restart_clock=True, previous_dt=preparation_dt)


def compress(cell: BiaxialCell, out_dir: str | Path, prepared: Prepared, engine: str | None = None,
             progress: bool = False, on_output=None, preparation_dt: float | None = None,
             step_limit: int | None = None) -> RunResult:
    """Run (or resume) the compression of ``prepared`` to ``max_strain`` (or to step
    ``step_limit``, if that comes first) in ``out_dir/compression/``; returns the RunResult.

    ``on_output(simulation, rows)`` is called at step 0 and after every CSV row (pictures,
    ParaView files; see :func:`refdem.runner.run_with_output`).
    """
    simulation = compression_simulation(cell, prepared, engine, preparation_dt)
    initial_height = LAYOUT.inner_size(prepared.handover.state.position)[1]
    steps = int(math.ceil(cell.max_strain * initial_height / cell.lid_speed / simulation.dt))
    if step_limit is not None:
        steps = min(steps, step_limit)

    def describe(simulation):
        return f"compression, strain {(initial_height - LAYOUT.inner_size(simulation.state.position)[1]) / initial_height:.4f}"

    return run_with_output(simulation, Path(out_dir) / "compression", steps, resume=True,
                           observers=(cell_observer(initial_height),), progress=progress, on_output=on_output,
                           describe=describe)
