"""``results.md`` and the figures of the paper campaign (or the protocol study), from its finished runs.

Reads ``OUT/runs/<variant>-<protocol>-seed<k>/summary.json`` and the compression CSVs of the
runs that have finished; runs nothing. A run that has not finished is listed as left, never
estimated; a run whose preparation missed an end criterion (compressed only because it was
forced) is listed as excluded and enters no verdict. Writes into ``OUT``:

- ``results.md``: the prepared packing of every run (end criteria, packing fraction,
  coordination, rattlers, orientation order, fabric, height/width, wall stresses and rms
  speed at the compression's first sample); the verdicts of every claim under every
  preparation protocol side by side, in both strengths of :data:`STRENGTH_MEASURES`; per
  protocol and variant the mean ± sd over seeds of every measure (:mod:`refdem.metrics`);
  per protocol and claim the ratio of means in every measure with its 95 % interval
  (:mod:`refdem.verdicts`); the
  fluctuation claims; whether the peak coincides with the minimal volume; the runs left;
- ``fig7_elongation.png``, ``fig9_composite.png``, ``fig10_…``–``fig12_…``,
  ``fig_y_quarter.png`` (default protocol) and ``fig7_elongation_<protocol>.png``,
  ``fig10_constriction_e1_<protocol>.png`` (the others): mean σ1 (aligned on the linear
  regime) and volume / initial volume over the seeds, with the min–max band of the seeds.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

import numpy as np

from refdem.campaigns.scheduler import is_finished
from refdem.paper_figures.stress_strain import load_curve, write_png
from refdem.paper_figures.paper_campaign import (CLAIMS, FIGURES, FLUCTUATION_CLAIMS, VARIANTS,
                                                 campaign_runs, run_name)
from refdem.biaxial.cell import PAPER_CELL
from refdem.biaxial.evaluation import STRENGTHS
from refdem.io import atomic_write_text, read_csv
from refdem.metrics import MEASURE_NAMES
from refdem.verdicts import growth_verdict, mean_interval, ratio_interval, verdict
from refdem.biaxial.summary import in_verdicts, read_summary

STRENGTH_MEASURES = (*STRENGTHS, "peak_sigma1", "peak_friction_angle", "stiffness")
"""The measures every claim's ratio is given in; the first two are the strengths the verdicts
are decided on (:data:`refdem.biaxial.evaluation.STRENGTHS`)."""

UNITS = {"peak_sigma1": ("peak σ1 [N/m]", 1.0, ".4g"), "peak_deviator": ("peak q [N/m]", 1.0, ".4g"),
         "residual_deviator": ("residual q [N/m]", 1.0, ".4g"),
         "peak_friction_angle": ("peak φ [°]", 1.0, ".2f"), "stiffness": ("stiffness [N/m]", 1.0, ".3g"),
         "strain_at_peak": ("ε1 at peak q [%]", 100.0, ".2f"),
         "strain_at_min_volume": ("ε1 at min volume [%]", 100.0, ".2f"),
         "packing_fraction": ("packing fraction", 1.0, ".4f"), "coordination": ("coordination", 1.0, ".3f"),
         "sigma3_mean": ("σ3 mean [N/m]", 1.0, ".5g"), "sigma3_sd": ("σ3 sd [N/m]", 1.0, ".3g"),
         "sigma3_min": ("σ3 min [N/m]", 1.0, ".5g"), "sigma3_max": ("σ3 max [N/m]", 1.0, ".5g"),
         "fluctuation": ("fluctuation [N/m]", 1.0, ".3g"),
         "initial_fabric_a": ("fabric a at ε1 = 0", 1.0, ".3f"),
         "initial_fabric_tilt": ("fabric axis from vertical at ε1 = 0 [°]", 1.0, ".1f")}
"""Measure -> (column heading, scale, format)."""

FABRIC_MEASURES = ("initial_fabric_a", "initial_fabric_tilt")
"""The contact-normal fabric at the start of compression (first row of the compression CSV,
``docs/biaxial.md``): its anisotropy a and the angle of its major axis from the vertical
(the compression axis), 0–90°. NaN for runs whose CSV has no fabric columns."""


def seeds_of(runs: dict, protocol: str) -> dict[str, list[int]]:
    """Variant name -> the seeds of its runs in ``runs`` prepared by ``protocol``, for the
    variants that have one."""
    seeds = {variant_name: sorted(cell.seed for name, cell in runs.items()
                                  if name == run_name(variant_name, cell.seed, protocol))
             for variant_name in VARIANTS}
    return {variant_name: variant_seeds for variant_name, variant_seeds in seeds.items() if variant_seeds}


def collect(out_dir: str | Path, runs: dict, protocol: str) -> dict:
    """The finished runs of ``runs`` prepared by ``protocol``: ``{"measures": variant ->
    measure -> (S,) over the S seeds of the protocol's runs (NaN where the variant has no such
    run, or it has not finished or is excluded), "seeds": variant -> seeds of its runs
    (:func:`seeds_of`), "finished": variant -> seeds, "left": run names, "excluded": run names,
    "folders": variant -> seed -> Path, "summaries": run name -> summary, "base": the first
    run's cell, "stopped": run name -> (strain reached, reason)}``."""
    out_dir = Path(out_dir)
    measures, finished, folders, left, excluded, stopped, summaries = {}, {}, {}, [], [], {}, {}
    variant_seeds = seeds_of(runs, protocol)
    present = set(variant_seeds)
    seeds = sorted(set().union(*variant_seeds.values()))
    for variant_name in VARIANTS:
        values = {name: np.full(len(seeds), math.nan) for name in (*MEASURE_NAMES, *FABRIC_MEASURES)}
        finished[variant_name], folders[variant_name] = [], {}
        for position, seed in enumerate(seeds):
            name = run_name(variant_name, seed, protocol)
            if name not in runs:
                continue
            folder = out_dir / "runs" / name
            summary = read_summary(folder)
            if summary is None or not is_finished(runs[name], folder):
                left.append(name)
                continue
            summaries[name] = summary
            if not in_verdicts(summary):
                excluded.append(name)
                continue
            if summary["compression"]["stopped"]:
                stopped[name] = (summary["compression"]["final_strain"], summary["compression"]["stopped"])
            finished[variant_name].append(seed)
            folders[variant_name][seed] = folder
            for measure in MEASURE_NAMES:
                values[measure][position] = summary["measures"][measure]
            packing = summary["preparation"]["packing"]
            values["initial_fabric_a"][position] = packing["fabric_a"]
            values["initial_fabric_tilt"][position] = abs(packing["fabric_direction"] - 90.0)
        measures[variant_name] = values
    order = list(runs)
    left.sort(key=order.index)  # priority order
    base = next((cell for name, cell in runs.items() if cell.preparation == protocol), next(iter(runs.values())))
    return {"measures": measures, "seeds": variant_seeds, "finished": finished, "left": left, "excluded": excluded,
            "folders": folders, "summaries": summaries, "base": base, "stopped": stopped, "protocol": protocol,
            "present": present}


def protocols_of(runs: dict) -> list[str]:
    """The preparation protocols of ``runs``, the default first."""
    present = {cell.preparation for cell in runs.values()}
    return sorted(present, key=lambda protocol: (protocol != PAPER_CELL.preparation, protocol))


def _seed_range(seeds) -> str:
    """``1–3`` for consecutive seeds, else ``1, 3``."""
    if len(seeds) > 1 and list(seeds) == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(map(str, seeds))


def seeds_text(datasets: list[dict]) -> str:
    """The seeds of the runs of :func:`collect`'s datasets: those most variants have, then the
    variants with others, e.g. ``seeds 1–3 (1–4 for isotropic c0-e1.0, c30-e1.0)``."""
    groups = {}
    for data in datasets:
        for variant_name, seeds in data["seeds"].items():
            groups.setdefault((data["protocol"], tuple(seeds)), []).append(variant_name)
    common = Counter(tuple(seeds) for data in datasets for seeds in data["seeds"].values()).most_common(1)[0][0]
    others = [f"{_seed_range(seeds)} for {protocol} {', '.join(variant_names)}"
              for (protocol, seeds), variant_names in groups.items() if seeds != common]
    return f"seeds {_seed_range(common)}" + (f" ({'; '.join(others)})" if others else "")


def _mean_sd(values: np.ndarray, scale: float, digits: str) -> str:
    finite = values[np.isfinite(values)] * scale
    if len(finite) == 0:
        return "–"
    if len(finite) == 1:
        return format(float(finite[0]), digits)
    return f"{format(float(np.mean(finite)), digits)} ± {format(float(np.std(finite, ddof=1)), digits)}"


def interval_text(interval, digits=".3f", prefix="×", unit="seeds") -> str:
    """A ratio (or mean) with its 95 % interval and the number of seeds (or runs) behind it."""
    if interval.seeds == 0:
        return "–"
    if not np.isfinite(interval.low):
        return f"{prefix}{format(interval.estimate, digits)} (1 {unit[:-1]})"
    return (f"{prefix}{format(interval.estimate, digits)} [{format(interval.low, digits)}, "
            f"{format(interval.high, digits)}] ({interval.seeds} {unit})")


def claim_rows(data: dict) -> list[tuple]:
    """(claim, measure, interval, paper text, verdict) of every claim and strength measure."""
    rows = []
    measures = data["measures"]
    for claim in CLAIMS:
        if not {claim.numerator, claim.denominator} <= data["present"]:
            continue
        for measure in STRENGTH_MEASURES:
            interval = ratio_interval(measures[claim.numerator][measure], measures[claim.denominator][measure])
            if claim.growth:
                rows.append((claim, measure, interval, "> 1", growth_verdict(interval)))
                continue
            alternative = claim.alternative
            if claim.alternative_ratio is not None:
                top, bottom = claim.alternative_ratio
                alternative = ratio_interval(measures[top][measure], measures[bottom][measure]).estimate
            outcome = verdict(interval, claim.paper, alternative) if np.isfinite(alternative) else None
            rows.append((claim, measure, interval, f"×{claim.paper:g}", outcome))
    return rows


def fluctuation_rows(data: dict) -> list[tuple]:
    """(claim, interval, verdict) of every fluctuation claim (sd of σ1 after the peak)."""
    rows = []
    for claim in FLUCTUATION_CLAIMS:
        if not {claim.numerator, claim.denominator} <= data["present"]:
            continue
        interval = ratio_interval(data["measures"][claim.numerator]["fluctuation"],
                                  data["measures"][claim.denominator]["fluctuation"])
        rows.append((claim, interval, growth_verdict(interval)))
    return rows


def verdict_text(outcome) -> str:
    return str(outcome) if outcome is not None else "undecided (alternative not measured yet)"


PACKING_HEADINGS = (("held", "criteria held"), ("packing_fraction", "φ"), ("coordination", "Z"),
                    ("rattler_fraction", "rattlers"), ("orientation_order", "⟨cos 2θ⟩"), ("fabric_a", "fabric a"),
                    ("fabric_direction", "fabric direction [°]"), ("aspect", "h/w"), ("sigma1", "σ1 [N/m]"),
                    ("sigma3_left", "σ3 left [N/m]"), ("sigma3_right", "σ3 right [N/m]"),
                    ("rms_speed", "rms speed [m/s]"), ("unbalanced_force", "unbalanced force"),
                    ("time", "preparation [s]"), ("cpu_seconds", "CPU [s]"))
"""Columns of the prepared-packing table: summary field -> heading."""
PACKING_FORMATS = {"packing_fraction": ".4f", "sigma1": ".5g", "sigma3_left": ".5g", "sigma3_right": ".5g",
                   "aspect": ".3f", "fabric_direction": ".0f", "time": ".3f", "cpu_seconds": ".0f"}


def packing_rows(summaries: dict) -> list[str]:
    """The prepared-packing table: one row per run (its compression's first sample)."""
    lines = ["| run | " + " | ".join(heading for _, heading in PACKING_HEADINGS) + " | picture |",
             "|---|" + "---|" * (len(PACKING_HEADINGS) + 1)]
    for name, summary in summaries.items():
        preparation = summary["preparation"]
        values = {**preparation["packing"], "held": "yes" if preparation["held"] else
                  "no: " + ", ".join(key for key, value in preparation["criteria"].items() if not value["held"]),
                  "time": preparation["time"], "cpu_seconds": preparation["cpu_seconds"]}
        cells = [values[key] if isinstance(values[key], str) else
                 "–" if values[key] is None else format(values[key], PACKING_FORMATS.get(key, ".3g"))
                 for key, _ in PACKING_HEADINGS]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | [png](runs/{name}/prepared.png) |")
    return lines


def side_by_side(datasets: list[dict]) -> list[str]:
    """The verdict of every claim in both strengths, one column per protocol."""
    lines = ["| claim | strength | paper | " + " | ".join(data["protocol"] for data in datasets) + " |",
             "|---|---|---|" + "---|" * len(datasets)]
    found = [{(claim.text, measure): (paper, interval, outcome)
              for claim, measure, interval, paper, outcome in claim_rows(data) if measure in STRENGTHS}
             for data in datasets]
    keys = list(dict.fromkeys(key for rows in found for key in rows))
    for text, measure in keys:
        paper = next(rows[(text, measure)][0] for rows in found if (text, measure) in rows)
        cells = [f"{interval_text(rows[(text, measure)][1])}: {verdict_text(rows[(text, measure)][2])}"
                 if (text, measure) in rows else "–" for rows in found]
        lines.append(f"| {text} | {STRENGTHS[measure]} | {paper} | " + " | ".join(cells) + " |")
    return lines


def protocol_section(data: dict) -> list[str]:
    """Every measure and claim of the runs of one protocol."""
    lines = [f"## Preparation \"{data['protocol']}\"", "", "### Per variant: mean ± sd over the finished seeds", ""]
    columns = [*MEASURE_NAMES, *FABRIC_MEASURES]
    lines.append("| variant | seeds | " + " | ".join(UNITS[name][0] for name in columns) + " |")
    lines.append("|---|---|" + "---|" * len(columns))
    for variant_name, values in data["measures"].items():
        seeds = data["finished"][variant_name]
        if not seeds:
            continue
        cells = [_mean_sd(values[name], UNITS[name][1], UNITS[name][2]) for name in columns]
        lines.append(f"| {variant_name} | {','.join(map(str, seeds))} | " + " | ".join(cells) + " |")
    lines += ["", "A strain at peak of “–” or a missing seed in it: q was largest at the run's last sample "
              "(no peak within the run; the peaks are then lower bounds). Residual q of “–”: the run stopped "
              "before 10 % strain.", "",
              "### Claims: ratio of means with its 95 % interval (delta method, paired seeds)", "",
              "| claim | measure | measured | paper | verdict |", "|---|---|---|---|---|"]
    for claim, measure, interval, paper, outcome in claim_rows(data):
        label = UNITS[measure][0].split(" [")[0] + (" (strength)" if measure in STRENGTHS else "")
        lines.append(f"| {claim.text} | {label} | {interval_text(interval)} | {paper} | {verdict_text(outcome)} |")
    lines += ["", "### Fluctuations (sd of σ1 about its running mean after the peak)", "",
              "| claim | measured | verdict |", "|---|---|---|"]
    for claim, interval, outcome in fluctuation_rows(data):
        lines.append(f"| {claim.text} | {interval_text(interval)} | {outcome} |")
    interval, peak_outcome = peak_at_minimal_volume(data)
    lines += ["", "### Peak strength at minimal volume", "",
              f"ε1 at peak q − ε1 at minimal volume over every finished run with both inside the run: "
              f"{interval_text(interval, '.2f', prefix='', unit='runs')} % strain — {peak_outcome}.", "",
              "### Runs that stopped before 10 % strain", ""]
    if data["stopped"]:
        lines += [f"- {name}: at ε1 = {100 * strain:.2f} % ({reason}); its measures cover what it reached, and it "
                  "has no residual strength." for name, (strain, reason) in data["stopped"].items()]
    else:
        lines.append("None.")
    return lines + [""]


ENERGY_TERMS = ("damping", "friction", "wall_work", "elastic", "law_net_work")
"""The energy columns (docs/model.md, energy ledger) the compression's budget shows."""


def energy_budget(folder: Path) -> dict:
    """The change of each of :data:`ENERGY_TERMS` over the compression of the run in ``folder``
    [J], and ``ratio`` = Δ law_net_work / Δ(damping + friction)."""
    columns = read_csv(folder / "compression" / "timeseries.csv")
    change = {term: float(columns[term][-1] - columns[term][0]) for term in ENERGY_TERMS}
    return {**change, "ratio": change["law_net_work"] / (change["damping"] + change["friction"])}


def energy_rows(datasets: list[dict]) -> list[str]:
    """The energy budget of every finished run's compression."""
    lines = ["| run | Δ damping [J] | Δ friction [J] | Δ wall work [J] | Δ stored elastic [J] | Δ law_net_work [J] | "
             "Δ law_net_work / Δ(damping + friction) |", "|---|---|---|---|---|---|---|"]
    for data in datasets:
        for variant_name, seeds in data["finished"].items():
            for seed in seeds:
                budget = energy_budget(data["folders"][variant_name][seed])
                lines.append(f"| {run_name(variant_name, seed, data['protocol'])} | "
                             + " | ".join(format(budget[term], ".3g") for term in ENERGY_TERMS)
                             + f" | {budget['ratio']:+.2%} |")
    return lines


def write_energy_figure(datasets: list[dict], out_dir: Path) -> list[Path]:
    """``energy_budget.png``: the energy terms against strain in the first finished run."""
    folder = next((folders[seed] for data in datasets for folders in data["folders"].values()
                   for seed in sorted(folders)), None)
    if folder is None:
        return []
    columns = read_csv(folder / "compression" / "timeseries.csv")

    def draw(axes):
        for term in ENERGY_TERMS:
            axes.plot(100 * columns["strain"], columns[term] - columns[term][0], linewidth=1.2, label=term)
        axes.set_xlabel("strain ε1 [%]")
        axes.set_ylabel("change since ε1 = 0 [J]")
        axes.legend(fontsize=8)

    return [write_png(out_dir / "energy_budget.png", draw, 1, f"{folder.name}: energy terms of the compression")]


def path_energy_lines(out_dir: Path) -> list[str]:
    """What ``out_dir/energy_paths.csv`` (``python -m refdem.verification.path_energy``) says of
    the law's own net work, or nothing when it is not there."""
    path = out_dir / "energy_paths.csv"
    if not path.exists():
        return []
    columns = read_csv(path)
    share = 100.0 * np.asarray(columns["own_net_work_over_losses"], dtype=float)
    return [f"Corrected by the path energy of every contact at the start and the end of the compression "
            f"(docs/model.md, eq. M20; `energy_paths.csv`, from the runs' states by "
            f"`python -m refdem.verification.path_energy`), the law's own net work is "
            f"{share.min():+.2f} to {share.max():+.2f} % of the losses in the {len(share)} runs measured.", ""]


def markdown(datasets: list[dict], title: str, sweep_file: str, out_dir: str) -> str:
    """The text of ``results.md`` from the datasets of :func:`collect`, one per protocol."""
    cell = datasets[0]["base"]
    summaries = {name: summary for data in datasets for name, summary in data["summaries"].items()}
    excluded = [name for data in datasets for name in data["excluded"]]
    left = [name for data in datasets for name in data["left"]]
    lines = [
        f"# {title}", "",
        f"Cells: {cell.particles} particles, lid {cell.lid_speed} m/s to {100 * cell.max_strain:g} % strain, "
        f"σ3 = {cell.side_pressure:g} N/m, dt = T·{cell.dt_fraction:g}, {cell.gear_values}-value Gear, "
        f"{seeds_text(datasets)}, preparation protocols {', '.join(data['protocol'] for data in datasets)} "
        f"(`{sweep_file}`; protocols and end criteria: `docs/biaxial.md` §3). Strengths: "
        + " and ".join(STRENGTHS.values()) + "; every other measure is reported too (`docs/biaxial.md` §5).", "",
        f"Rebuilt from the finished runs by `refdem sweep {sweep_file} --out {out_dir} --report-only`; the runs "
        f"are made (resumably, in priority order) by `refdem sweep {sweep_file} --out {out_dir} --engine compiled`.",
        "",
        f"{len(summaries)} runs finished; {len(excluded)} excluded from every verdict because their preparation "
        "missed an end criterion" + (f" ({', '.join(excluded)})" if excluded else "") + f"; {len(left)} left.", "",
        "## Verdicts per preparation", "", *side_by_side(datasets), "",
        "Verdicts: *reproduced* — the paper's value is inside the 95 % interval and the competing value "
        "(1, no effect; for Y/4 the effect ×1.5 at Y; for the monomer length the measured solid Y / solid 2Y "
        "ratio) outside; *not reproduced* — the paper's value is outside (in brackets: on which side of it "
        "the interval lies, and of the competing value when the interval lies between the two: "
        "“below ×1.7, above ×1” is an effect smaller than the paper's); *undecided* — both inside. For “> 1” "
        "claims the interval must lie above 1.", "",
        "## The prepared packings (first sample of each compression)", "", *packing_rows(summaries), "",
        "⟨cos 2θ⟩: orientation order of the particles' long axes (+1 lying, −1 upright); fabric a and its "
        "direction: the contact-normal anisotropy and its major axis from the horizontal."
        + (" CPU of “–”: not known, as a part of the preparation ran on a commit whose checkpoints did not "
           "record seconds." if any(summary["preparation"]["cpu_seconds"] is None for summary in summaries.values())
           else ""), "",
    ]
    for data in datasets:
        lines += protocol_section(data)
    lines += ["## Energy budget of the compressions", "",
              "Changes over each compression (`energy_budget.png`: the terms against strain in one run). The paper's "
              "normal law is not the gradient of a potential, and `law_net_work` books its work beyond the stored "
              "energy Σ Y A²/(2 l L) (docs/model.md, eqs. M17–M18). In a loaded packing that column also holds the "
              "stored energy's shortfall at corner contacts (M17 gives ¾ of the work done there), so its size "
              "overstates the law's own net work.", "", *energy_rows(datasets), "", *path_energy_lines(Path(out_dir)),
              "## Runs left", "", ", ".join(left) if left else "None: every run has finished."]
    return "\n".join(lines) + "\n"


def peak_at_minimal_volume(data: dict):
    """The paper's "peak strength at minimal volume": the mean of ε1 at peak q − ε1 at minimal
    volume [% strain] over every finished run with both inside the run, and its verdict."""
    differences = np.concatenate([values["strain_at_peak"] - values["strain_at_min_volume"]
                                  for values in data["measures"].values()])
    interval = mean_interval(100 * differences)
    outcome = ("undecided (fewer than 2 runs with both)" if not np.isfinite(interval.low) else
               "reproduced (0 inside the interval)" if interval.contains(0.0) else "not reproduced (0 outside)")
    return interval, outcome


def _mean_curve(curves, attribute: str):
    """Common aligned-strain grid (G,), mean (G,) and min/max (G,) of ``attribute`` over curves."""
    start = max(float(curve.aligned_strain[0]) for curve in curves)
    stop = min(float(curve.aligned_strain[-1]) for curve in curves)
    grid = np.linspace(start, stop, 300)
    stacked = np.array([np.interp(grid, curve.aligned_strain, attribute_of(curve, attribute)) for curve in curves])
    return grid, stacked.mean(axis=0), stacked.min(axis=0), stacked.max(axis=0)


def attribute_of(curve, attribute: str) -> np.ndarray:
    """σ1 or the volume relative to its start (variants differ in particle area)."""
    return curve.sigma1 if attribute == "sigma1" else curve.volume / curve.volume[0]


def write_figures(data: dict, out_dir: Path, suffix: str = "", figures: dict = FIGURES) -> list[Path]:
    """The figures of ``figures`` that have at least one finished run, named ``<stem><suffix>.png``."""
    written = []
    for stem, (title, variant_names) in figures.items():
        shown = {name: [load_curve(folder) for folder in data["folders"][name].values()]
                 for name in variant_names if data["folders"][name]}
        if not shown:
            continue

        def draw(axes, shown=shown):
            for name, curves in shown.items():
                grid, mean, low, high = _mean_curve(curves, "sigma1")
                seeds = f"{len(curves)} seed" + ("" if len(curves) == 1 else "s")
                line, = axes[0].plot(100 * grid, mean, linewidth=1.2, label=f"{name} ({seeds})")
                axes[0].fill_between(100 * grid, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
                grid, mean, low, high = _mean_curve(curves, "volume")
                axes[1].plot(100 * grid, mean, color=line.get_color(), linewidth=1.2)
                axes[1].fill_between(100 * grid, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
            axes[0].set_ylabel("σ1 at the lid [N/m]")
            axes[0].legend(fontsize=8)
            axes[1].set_ylabel("cell volume / initial volume")
            axes[1].set_xlabel("strain ε1 [%] (aligned on the linear regime); band: min–max over seeds")

        written.append(write_png(out_dir / f"{stem}{suffix}.png", draw, 2, f"{title} ({data['protocol']} preparation)"))
    return written


FIRST_FIGURES = {stem: FIGURES[stem] for stem in ("fig7_elongation", "fig10_constriction_e1")}
"""The figures of the first claims, drawn for every protocol."""


TITLES = {"sweep_paper": "The paper campaign: measured results",
          "sweep_protocols": "The protocol study: the first claims under both preparations, 400 particles"}
"""Title of ``results.md`` by the stem of the sweep file."""


def write(out_dir: str | Path, runs: dict | None = None, sweep_file: str = "examples/sweep_paper.toml") -> list[Path]:
    """Write ``results.md`` and the figures from the finished runs in ``out_dir/runs``.

    Parameters
    ----------
    runs : dict, optional
        Run name -> cell; default :func:`campaign_runs` (the paper campaign).
    sweep_file : str
        The sweep file that makes the runs (named in ``results.md``).
    """
    out_dir = Path(out_dir)
    title = TITLES.get(Path(sweep_file).stem, f"Results of {sweep_file}")
    runs = campaign_runs() if runs is None else runs
    datasets = [collect(out_dir, runs, protocol) for protocol in protocols_of(runs)]
    relative = out_dir.resolve().relative_to(ROOT) if out_dir.resolve().is_relative_to(ROOT) else out_dir
    table = atomic_write_text(out_dir / "results.md", markdown(datasets, title, sweep_file, str(relative)))
    written = [table, *write_figures(datasets[0], out_dir), *write_energy_figure(datasets, out_dir)]
    for data in datasets[1:]:
        written += write_figures(data, out_dir, f"_{data['protocol']}", FIRST_FIGURES)
    return written
