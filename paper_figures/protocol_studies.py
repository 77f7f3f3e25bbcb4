"""The accuracy study behind the campaign's settings, as a ``results.md`` table.

``accuracy`` (``examples/sweep_accuracy.toml``): peak q and its strain against dt, the Gear
order and the tangential damping, with each run's wall and CPU time and the difference from
the most accurate run (smallest dt, most Gear values, same damping).

It reads the ``summary.json`` of the finished runs in ``OUT/runs/<name>`` and list the
others as left; they run nothing.
"""

from __future__ import annotations

import math
from pathlib import Path

from refdem.campaigns.scheduler import is_finished
from refdem.io import atomic_write_text
from refdem.biaxial.summary import read_summary

COMMANDS = {"accuracy": "refdem sweep examples/sweep_accuracy.toml --out docs/results/accuracy"}
TITLES = {"accuracy": "What accuracy costs: dt, Gear order and tangential damping"}


def finished_summaries(runs: dict, out_dir: Path) -> tuple[dict, list]:
    """(name -> summary of the finished runs, names of the runs left)."""
    done, left = {}, []
    for name, cell in runs.items():
        folder = out_dir / "runs" / name
        summary = read_summary(folder)
        if summary is not None and is_finished(cell, folder):
            done[name] = summary
        else:
            left.append(name)
    return done, left


def _number(value, digits: str, scale: float = 1.0) -> str:
    return "–" if value is None or not math.isfinite(value) else format(scale * value, digits)


def _peak_strain(measures: dict) -> str:
    if not measures["peak_within_run"]:
        return "no peak within the run"
    return _number(measures["strain_at_peak"], ".2f", 100.0)


def accuracy_table(done: dict) -> list[str]:
    lines = ["| run | dt / T | Gear values | η_t | peak q [N/m] | Δ peak q [%] | ε1 at peak q [%] | peak σ1 [N/m] | "
             "σ3 mean [N/m] | steps (preparation + compression) | wall / CPU [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, summary in done.items():
        cell, measures = summary["cell"], summary["measures"]
        reference = _reference(done)
        difference = (100.0 * (measures["peak_deviator"] / reference["measures"]["peak_deviator"] - 1.0)
                      if reference is not None else math.nan)
        steps = summary["preparation"]["steps"] + summary["compression"]["steps"]
        seconds = (summary["preparation"]["wall_seconds"] + summary["compression"]["wall_seconds"],
                   summary["preparation"]["cpu_seconds"] + summary["compression"]["cpu_seconds"])
        lines.append(
            f"| {name} | 1/{1 / cell['dt_fraction']:.0f} | {cell['gear_values']} | {cell['tangential_damping']:g} | "
            f"{_number(measures['peak_deviator'], '.4g')} | {_number(difference, '+.2f')} | {_peak_strain(measures)} | "
            f"{_number(measures['peak_sigma1'], '.4g')} | {_number(measures['sigma3_mean'], '.5g')} | {steps} | "
            f"{seconds[0]:.0f} / {seconds[1]:.0f} |")
    lines += ["", "Δ peak q: relative to the undamped run with the smallest dt and the most Gear values. Every "
              "run prepares its own packing with its own dt, so Δ includes the change of the packing; compare "
              "it with the seed-to-seed spread of the protocol study (`docs/results/protocols/results.md`)."]
    for name, summary in done.items():
        cell = summary["cell"]
        if cell["tangential_damping"] == 0:
            continue
        twin = next((other for other in done.values() if other["cell"]["tangential_damping"] == 0
                     and other["cell"]["dt_fraction"] == cell["dt_fraction"]
                     and other["cell"]["gear_values"] == cell["gear_values"]), None)
        if twin is not None:
            change = 100.0 * (summary["measures"]["peak_deviator"] / twin["measures"]["peak_deviator"] - 1.0)
            lines += ["", f"η_t = {cell['tangential_damping']:g} against 0 (same dt and Gear order, {name}): "
                          f"peak q {_number(change, '+.2f')} %."]
    return lines


def _reference(done: dict):
    """The undamped run with the smallest dt and the most Gear values (None if there is none)."""
    candidates = [summary for summary in done.values() if summary["cell"]["tangential_damping"] == 0]
    if not candidates:
        return None
    return min(candidates, key=lambda summary: (summary["cell"]["dt_fraction"], -summary["cell"]["gear_values"]))


def markdown(kind: str, runs: dict, out_dir: Path) -> str:
    done, left = finished_summaries(runs, out_dir)
    cell = next(iter(runs.values()))
    lines = [f"# {TITLES[kind]}", "",
             f"Cell: {cell.particles} particles, elongation {cell.elongation:g}, lid {cell.lid_speed} m/s to "
             f"{100 * cell.max_strain:g} % strain, σ3 = {cell.side_pressure:g} N/m. Made by", "",
             f"    {COMMANDS[kind]} --engine compiled", "",
             "(any engine; the summary of each run names the one it used). Measures: `docs/biaxial.md`, "
             "evaluation.", ""]
    lines += accuracy_table(done)
    engines = sorted({summary["engine"] for summary in done.values()})
    lines += ["", f"Engines: {', '.join(engines) if engines else '–'}.", "", "## Runs left", "",
              ", ".join(left) if left else "None."]
    return "\n".join(lines) + "\n"


def write(kind: str, runs: dict, out_dir: str | Path) -> list[Path]:
    """Write ``out_dir/results.md`` of the study ``kind`` (``"accuracy"``)."""
    if kind not in COMMANDS:
        raise ValueError(f"study must be one of {', '.join(COMMANDS)}, got {kind!r}")
    out_dir = Path(out_dir)
    return [atomic_write_text(out_dir / "results.md", markdown(kind, runs, out_dir))]
