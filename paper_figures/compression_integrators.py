"""One prepared packing, compressed with each Gear order and time step.

The accuracy study (``docs/results/accuracy``) prepares its own packing in every run, so
part of each difference between integrators there is the packing's. Here the packing is
prepared once, with the campaign's protocol (frictionless settling, dt = T/20, 3-value Gear;
400 particles, seed 1), and that same state is compressed with 3- and 5-value Gear at T/10,
T/20 and T/40: the Nordsieck vectors are rescaled to each integrator
(:func:`refdem.integrate.rescaled_nordsieck`), the contact springs carry over. What is left
of a difference is the integrator's.

Run (resumable; finished compressions are kept)::

    python -m refdem.paper_figures.compression_integrators --out docs/results/integrators
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from refdem.biaxial.pipeline import compress_and_summarise
from refdem.biaxial.criteria import PreparationFailed
from refdem.biaxial.preparation import prepare
from refdem.io import atomic_write_text
from refdem.campaigns.scheduler import is_finished
from refdem.paper_figures.paper_campaign import PAPER_CELL
from refdem.biaxial.summary import read_summary
from refdem.simulation import ENGINES, SimulationError, preferred_engine

BASE = replace(PAPER_CELL, particles=400, output_every=500, seed=1)
"""The campaign's cell at 400 particles, seed 1, prepared by the default protocol."""

SETTINGS = tuple((values, fraction) for values in (3, 5) for fraction in (0.1, 0.05, 0.025))
"""(Gear values, dt / T) of the compressions; the last is the reference."""


def run_name(values: int, fraction: float) -> str:
    """Folder name of one compression, e.g. ``gear5-T40``."""
    return f"gear{values}-T{round(1 / fraction)}"


def run(out_dir: str | Path, engine: str | None = None, base=BASE, settings=SETTINGS) -> Path:
    """Prepare ``base`` once in ``out_dir/prepared``, compress it with every setting in
    ``out_dir/runs/<name>``, and write ``out_dir/results.md``; returns its path."""
    out_dir = Path(out_dir)
    engine = engine or preferred_engine()
    prepared = prepare(base, out_dir / "prepared", engine=engine)
    if not prepared.held:
        raise PreparationFailed(base.label, prepared.criteria)
    preparation_dt = json.loads((out_dir / "prepared" / "preparation" / "relaxation" / "scene.json").read_text())["dt"]
    for values, fraction in settings:
        cell = replace(base, gear_values=values, dt_fraction=fraction)
        folder = out_dir / "runs" / run_name(values, fraction)
        if is_finished(cell, folder):
            continue
        try:
            compress_and_summarise(cell, folder, prepared, engine, preparation_dt=preparation_dt)
        except SimulationError:
            pass  # its summary says where and why it stopped; the table shows it
    return write(out_dir, base, settings)


def write(out_dir: Path, base=BASE, settings=SETTINGS) -> Path:
    """``results.md`` from the finished compressions, each against the last setting's."""
    summaries = {setting: read_summary(out_dir / "runs" / run_name(*setting)) for setting in settings}
    reference = summaries[settings[-1]]
    lines = [
        "# One prepared packing, compressed with each Gear order and time step", "",
        f"{base.particles} particles, seed {base.seed}, prepared once with the campaign's protocol "
        f"(preparation \"{base.preparation}\", dt = T·{base.dt_fraction:g}, {base.gear_values}-value Gear); "
        f"every compression continues that state (lid {base.lid_speed} m/s to {100 * base.max_strain:g} % "
        "strain). Rebuilt by `python -m refdem.paper_figures.compression_integrators --out "
        f"{out_dir.as_posix()}`. Reference: {settings[-1][0]}-value Gear at T/{round(1 / settings[-1][1])}.", "",
        "| Gear values | dt | peak q [N/m] | against the reference | ε1 at peak q [%] | peak σ1 [N/m] | "
        "ε1 at min volume [%] | steps | CPU s | stopped |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (values, fraction), summary in summaries.items():
        if summary is None:
            lines.append(f"| {values} | T/{round(1 / fraction)} | not run yet | | | | | | | |")
            continue
        measures = summary["measures"]
        against = (f"{100 * (measures['peak_deviator'] / reference['measures']['peak_deviator'] - 1):+.1f} %"
                   if reference is not None else "–")
        compression = summary["compression"]
        lines.append(
            f"| {values} | T/{round(1 / fraction)} | {measures['peak_deviator']:.4g} | {against} | "
            f"{100 * measures['strain_at_peak']:.2f} | {measures['peak_sigma1']:.4g} | "
            f"{100 * measures['strain_at_min_volume']:.2f} | {compression['steps']} | "
            f"{compression['cpu_seconds']:.0f} | {compression['stopped'] or 'no'} |")
    path = out_dir / "results.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m refdem.paper_figures.compression_integrators",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output folder (resumable)")
    parser.add_argument("--engine", choices=ENGINES, default=None, help="default: compiled, else vectorized")
    arguments = parser.parse_args(argv)
    print(run(arguments.out, arguments.engine))
    return 0


if __name__ == "__main__":
    sys.exit(main())
