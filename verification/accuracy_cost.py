"""What accuracy costs in time: error of checks 1, 2 and 4 against wall-clock seconds.

Knobs: dt/T ∈ {1/5 … 1/200}, Gear 3/4/5/6 values, area_rate exact vs backward, and the polygon
resolution of a disc (n-gon, n = 8…64, against the n → ∞ contact time of a disc on a wall,
``m δ'' = -Y A_segment(δ) / (4 d(δ))`` by mpmath quadrature). Errors:

- check 1: ``|T_measured/T_model - 1|``, square on an immobile square, γ = 0;
- check 2: ``|e - e_ref|``, two free squares, γ = 0.3 (ζ = 0.15), worst of three phases of
  first touch inside a step;
- check 4: ``|KE_after/KE_before - 1|``, square on an immobile square, γ = 0 (the check-1 runs),
  worst of the three onset phases.

The seconds are the wall-clock time of the stepping of that one run (the same run that gave
the error). Writes ``accuracy_cost.md`` and ``accuracy_cost.png`` (log-log Pareto plots).
"""

from __future__ import annotations

import math
from pathlib import Path


from refdem.simulation import Simulation, SimulationError
from refdem.verification import core
from refdem.verification.collisions import APPROACH_SPEED, measure, reference_contact_time, worst_restitution_error
from refdem.verification.oscillator import contact_time_quadrature, disc_wall_elastic

FRACTIONS = (1 / 5, 1 / 10, 1 / 20, 1 / 50, 1 / 100, 1 / 200)
GEAR_VALUES = (3, 4, 5, 6)
POLYGON_SIDES = (8, 12, 16, 24, 32, 48, 64)
DISC_RADIUS = 0.005
DAMPING = 0.3
METRICS = ("contact_time", "restitution", "energy")
RESTITUTION_PHASES = (0.05, 0.5, 0.95)
"""Onset phases of first touch inside a step: the restitution and energy errors are the worst
of them (in a packing the phases are random; touch at mid-step alone would hide the O(dt)
onset error). Each configuration therefore runs three times; the seconds reported are the
fastest of the three (same step count; the minimum filters the shared machine's noise)."""


def _label(fraction):
    return f"T/{round(1 / fraction)}"


def step_size_and_order_runs(engine):
    """Rows: knob settings, the three errors and the seconds of each run."""
    contact_reference = reference_contact_time("fixed")
    rows = []
    for gear in GEAR_VALUES:
        for area_rate in ("exact", "backward"):
            for fraction in FRACTIONS:
                row = {"gear": gear, "dt": _label(fraction), "fraction": fraction, "area_rate": area_rate}
                try:
                    row["restitution"] = worst_restitution_error("free", fraction, gear, DAMPING, area_rate, engine,
                                                                 RESTITUTION_PHASES)
                except (SimulationError, ValueError) as error:
                    row["restitution"] = (math.nan, math.nan)
                    row["failure"] = str(error)
                if area_rate == "exact":
                    try:
                        runs = [measure("fixed", fraction, gear, engine=engine, onset_phase=phase)
                                for phase in RESTITUTION_PHASES]
                        seconds = min(run.seconds for run in runs)
                        middle = runs[RESTITUTION_PHASES.index(0.5)]
                        row["contact_time"] = (abs(middle.duration / contact_reference - 1), seconds)
                        row["energy"] = (max(abs(run.energy_ratio - 1) for run in runs), seconds)
                    except (SimulationError, ValueError) as error:
                        row["contact_time"] = row["energy"] = (math.nan, math.nan)
                        row["failure"] = str(error)
                rows.append(row)
    return rows


def disc_reference() -> float:
    mass = core.DENSITY * math.pi * DISC_RADIUS**2
    return contact_time_quadrature(disc_wall_elastic(core.YOUNGS_MODULUS, DISC_RADIUS), mass, APPROACH_SPEED)


def polygon_runs(engine, fraction=1 / 100):
    """n-gons of the disc's area, a face down, dropped at v0 on a wall (no gravity), γ = 0."""
    reference = disc_reference()
    rows = []
    for sides in POLYGON_SIDES:
        circumradius = DISC_RADIUS * math.sqrt(math.pi / (0.5 * sides * math.sin(2 * math.pi / sides)))
        apothem = circumradius * math.cos(math.pi / sides)
        dt = fraction * reference
        gap = 3 * APPROACH_SPEED * dt
        bodies = [
            core.body("disc", {"regular_polygon": [sides, circumradius]}, (0.0, apothem + gap),
                      (0.0, -APPROACH_SPEED), angle=-math.pi / 2 - math.pi / sides),
            core.body("floor", {"rectangle": [0.1, 0.01]}, (0.0, -0.005), kind="fixed", wall=True),
        ]
        simulation = Simulation(core.scene(bodies, ["normal_elastic", "walls"], dt=dt), engine=engine)
        trajectory = core.record(simulation, int(math.ceil(1.6 / fraction)) + 5)
        depth = core.penetration(simulation, trajectory, 1, 0, (0.0, 1.0))
        window = core.contact_window(trajectory.time, depth)
        rows.append({"sides": sides, "contact_time": (abs(window.duration / reference - 1), trajectory.seconds)})
    return rows, reference


def pareto_front(points):
    """Indices of the points (seconds, error) not dominated by another (less time and error)."""
    front = []
    for index, (seconds, error) in enumerate(points):
        if not (math.isfinite(seconds) and math.isfinite(error)):
            continue
        dominated = any(
            other_seconds <= seconds and other_error <= error and (other_seconds, other_error) != (seconds, error)
            for other_seconds, other_error in points if math.isfinite(other_seconds) and math.isfinite(other_error)
        )
        if not dominated:
            front.append(index)
    return front


def cheapest_reaching(rows, metric, target):
    candidates = [row for row in rows if metric in row and row[metric][0] <= target]
    return min(candidates, key=lambda row: row[metric][1]) if candidates else None


def run_study(out_dir, engine: str = core.DEFAULT_ENGINE) -> str:
    """Run the study, write ``accuracy_cost.md`` and ``accuracy_cost.png``; return a summary line."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = step_size_and_order_runs(engine)
    polygon_rows, disc_time = polygon_runs(engine)
    fronts = {}
    for metric in METRICS:
        candidates = [row for row in rows if metric in row]
        points = [row[metric] for row in candidates]
        fronts[metric] = [candidates[index] for index in pareto_front(points)]
    figure_path = _plot(rows, polygon_rows, fronts, out_dir)
    lines = _markdown(rows, polygon_rows, disc_time, fronts, figure_path)
    (out_dir / "accuracy_cost.md").write_text("\n".join(lines))
    on_front = {metric: [row["dt"] for row in fronts[metric] if row["gear"] == 3 and row["area_rate"] == "exact"
                         and row["fraction"] in (0.1, 0.05)] for metric in METRICS}
    return (f"{len(rows) + len(polygon_rows)} runs; paper's choice (Gear 3 at T/10 or T/20) on the Pareto front "
            "of " + ", ".join(f"{metric}: {'/'.join(found) if found else 'no'}" for metric, found in on_front.items()))


def _markdown(rows, polygon_rows, disc_time, fronts, figure_path):
    lines = [
        "# What accuracy costs in time",
        "",
        "Each row is one run; `error (seconds)` with seconds the wall-clock time of that run's stepping "
        "(2-core machine shared with other jobs: seconds are indicative to ±30 %). Regenerate with "
        "`refdem accuracy --out DIR`.",
        "",
        "- check 1 error: |T/T_model − 1|, square on immobile square, γ = 0 (T_model: mpmath quadrature of "
        "F = Y a δ/(a − δ));",
        "- check 2 error: |e − e_ref|, two free squares, γ = 0.3 (e_ref: fine RK4 of the same law with the cutoff), "
        "worst of first touch at 5 %, 50 %, 95 % of a step (seconds: fastest of the three runs);",
        "- check 4 error: |KE_after/KE_before − 1| of the check-1 runs, worst of the three onset phases "
        "(check 1 uses the mid-step one).",
        "",
        "| Gear | dt | area_rate | check 1 | check 2 | check 4 |",
        "|---|---|---|---|---|---|",
    ]

    def cell(row, metric):
        if metric not in row:
            return "–"
        error, seconds = row[metric]
        star = " ★" if any(row is other for other in fronts.get(metric, [])) else ""
        return f"{error:.2e} ({seconds:.2f} s){star}" if math.isfinite(error) else "failed"

    for row in rows:
        lines.append(f"| {row['gear']} | {row['dt']} | {row['area_rate']} | {cell(row, 'contact_time')} | "
                     f"{cell(row, 'restitution')} | {cell(row, 'energy')} |")
    lines += ["", "★ = on the Pareto front of that error (no other run is both faster and more accurate).", "",
              f"## Polygon resolution (disc of radius {DISC_RADIUS} m on a wall, γ = 0, dt = T_disc/100)", "",
              f"n → ∞ reference contact time (mpmath): {disc_time:.6e} s. n-gons of the disc's area, a face down.",
              "", "| n | contact-time error | seconds |", "|---|---|---|"]
    for row in polygon_rows:
        error, seconds = row["contact_time"]
        lines.append(f"| {row['sides']} | {error:.2e} | {seconds:.2f} |")
    lines += ["", "## Recommendations", ""]
    for metric, name in (("contact_time", "check 1"), ("restitution", "check 2"), ("energy", "check 4")):
        for target in (1e-2, 1e-3, 1e-4):
            best = cheapest_reaching(rows, metric, target)
            text = (f"Gear {best['gear']}, dt = {best['dt']}, area_rate {best['area_rate']} "
                    f"({best[metric][1]:.2f} s)") if best else "not reached in this grid"
            lines.append(f"- {name} error ≤ {target:g}: cheapest run {text}")
    lines += ["", "Paper's choice (3-value Gear, dt ≤ T/10, default T/20), exact area rate, on the Pareto fronts:", ""]
    for metric, name in (("contact_time", "check 1"), ("restitution", "check 2"), ("energy", "check 4")):
        paper = [row["dt"] for row in fronts[metric]
                 if row["gear"] == 3 and row["area_rate"] == "exact" and row["fraction"] in (0.1, 0.05)]
        gear3 = [row["dt"] for row in fronts[metric] if row["gear"] == 3]
        lines.append(f"- {name}: T/10 or T/20 on the front: {', '.join(paper) if paper else 'no'}; "
                     f"3-value Gear points on the front: {', '.join(gear3) if gear3 else 'none'}")
    lines += ["", f"![Pareto plots]({Path(figure_path).name})", ""]
    return lines


def _plot(rows, polygon_rows, fronts, out_dir):
    figure, axes = core.new_figure(1, 4, figsize=(18, 4.2))
    markers = {3: "o", 4: "s", 5: "^", 6: "D"}
    for axis, metric, title in zip(axes, METRICS, ("check 1: contact time", "check 2: restitution",
                                                    "check 4: energy")):
        for gear in GEAR_VALUES:
            for area_rate, fill in (("exact", "full"), ("backward", "none")):
                chosen = [row for row in rows if row["gear"] == gear and row["area_rate"] == area_rate and metric in row
                          and math.isfinite(row[metric][0])]
                if not chosen:
                    continue
                axis.loglog([row[metric][1] for row in chosen], [max(row[metric][0], 1e-16) for row in chosen],
                            markers[gear], fillstyle=fill, label=f"Gear {gear} {area_rate}")
        front = sorted(fronts[metric], key=lambda row: row[metric][1])
        axis.loglog([row[metric][1] for row in front], [max(row[metric][0], 1e-16) for row in front], "k-",
                    lw=0.8, label="Pareto front")
        axis.set_title(title)
        axis.set_xlabel("wall-clock [s]")
        axis.set_ylabel("error")
    axes[0].legend(fontsize=6)
    axes[3].loglog([row["sides"] for row in polygon_rows], [row["contact_time"][0] for row in polygon_rows], "o-")
    axes[3].set_xlabel("polygon sides n")
    axes[3].set_ylabel("|T_n / T_disc - 1|")
    axes[3].set_title("disc resolution (dt = T/100)")
    return core.save_figure(figure, out_dir, "accuracy_cost.png")
