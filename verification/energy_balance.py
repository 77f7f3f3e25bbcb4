"""Check 4 — energy balance.

(a) γ = μ = 0, two free squares head-on: kinetic energy after = before to integrator accuracy,
    converging in dt (order fitted). The force's kink at first touch and at separation makes the
    error depend on where inside a step those fall; the worst of five onset phases is used (a
    single phase gives an erratic, non-monotonic error: e.g. 2.8e-6 at T/100 and 2.4e-6 at
    T/400 for touch at mid-step).
(b) a gas of polygons in a box with gravity, damping, friction and a driven lid: the ledger
    ``Simulation.energy()["total"]`` stays constant; its drift is measured at dt = T/20 and
    T/40 and must shrink at the fitted rate.
(c) oblique (off-centre) frictionless impacts, ``force_point = "centroid"`` vs
    ``"chord_midpoint"``: the energy error of each, at two dt (the paper's law is not a
    potential force when the lever arm and the point of action move with the overlap).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from refdem import paper_defaults
from refdem.simulation import Simulation
from refdem.verification import core
from refdem.verification.collisions import ONSET_PHASES, collision_scene, kinetic_energy, measure, setup

FRACTIONS = {"quick": (1 / 20, 1 / 50, 1 / 100, 1 / 200), "full": (1 / 10, 1 / 20, 1 / 50, 1 / 100, 1 / 200, 1 / 400)}
FIT_BELOW = 1 / 40
"""Fit the asymptotic regime only (coarser steps mix the O(dt²) and O(dt) terms)."""
GAS = {"quick": {"count": 9, "columns": 3, "duration": 0.03, "lid_speed": 0.3},
       "full": {"count": 100, "columns": 10, "duration": 0.03, "lid_speed": 0.1}}
"""The lid speed [m/s] is chosen so that the lid reaches the (falling) gas within the run."""
OBLIQUE_OFFSET = 0.25 * core.SIDE
"""Target shifted by a/4 across the line of motion: the contact sits off the centres."""
OBLIQUE_ANGLE = math.pi / 6
"""The moving square is turned by 30°: its corner hits the other's face, so the overlap is a
triangle whose centroid (1/3 of the depth from the chord) differs from the chord midpoint."""


def head_on(mode, engine):
    rows = []
    for fraction in FRACTIONS[mode]:
        results = [measure("free", fraction, 3, engine=engine, onset_phase=phase) for phase in ONSET_PHASES]
        worst = max(results, key=lambda result: abs(result.energy_ratio - 1.0))
        rows.append((fraction, worst.energy_ratio - 1.0, min(result.seconds for result in results)))
    fit = core.fit_power_law(*zip(*[(f, abs(e)) for f, e, _ in rows if f <= FIT_BELOW]))
    at_hundred = [abs(e) for f, e, _ in rows if math.isclose(f, 0.01)][0]
    details = {"rows (dt/T, worst-phase KE_after/KE_before - 1, seconds)": rows, "fit_constant": fit.constant}
    return [
        core.make_result("energy_balance.head_on.order", fit.order, 0.8, 0.0,
                         "must converge; measured ~1, limited by the law's kink at first touch and the "
                         "O(δ/a) non-linearity (a standalone velocity Verlet gives the same numbers)",
                         "at_least", details),
        core.make_result("energy_balance.head_on.error_at_T_over_100", at_hundred, float(fit(0.01)),
                         float(fit(0.01)), "at most twice the fitted C (dt/T)^p (least-squares scatter)",
                         "at_most", details),
    ], rows


def oblique(mode, engine):
    fractions = (1 / 25, 1 / 50, 1 / 100) if mode == "quick" else (1 / 25, 1 / 50, 1 / 100, 1 / 200)
    info = setup("free")
    table = {}
    for force_point in ("centroid", "chord_midpoint"):
        rows = []
        for fraction in fractions:
            dt = fraction * info.paper_contact_time
            simulation = Simulation(collision_scene("free", dt, offset=OBLIQUE_OFFSET, force_point=force_point,
                                                    angle=OBLIQUE_ANGLE),
                                    engine=engine)
            trajectory = core.record(simulation, int(math.ceil(20.0 * info.paper_contact_time / dt)),
                                     stop=_separated())
            if trajectory.contact_count[-1] != 0:
                raise RuntimeError("oblique impact: the squares are still in contact after 20 T")
            kinetic = kinetic_energy(simulation, trajectory)
            rows.append((fraction, kinetic[-1] / kinetic[0] - 1.0, trajectory.seconds))
        table[force_point] = rows
    results = []
    for force_point, rows in table.items():
        (_, coarsest, _), (_, coarse, _), (_, fine, _) = rows[-3:]
        results.append(core.make_result(
            f"energy_balance.oblique.{force_point}.energy_change_converges", abs(fine - coarse),
            abs(coarse - coarsest), 0.0,
            "the energy change per impact must converge in dt (successive differences shrink); its "
            "limit is the law's own non-conservation, reported, not asserted to vanish", "at_most",
            {"rows (dt/T, KE_after/KE_before - 1, seconds)": rows,
             "converged_energy_change (Richardson, order 1)": 2 * fine - coarse}))
    return results, table


def _separated():
    """A stop condition: true at the first step without contact after a contact."""
    touched = []

    def stop(simulation):
        if simulation.state.contact_count:
            touched.append(True)
            return False
        return bool(touched)

    return stop


def gas_scene(mode, fraction, seed=7):
    """Polygons (5..8 sides) on a grid in a box: fixed floor and side walls, and a lid 0.5 mm
    above the top grid row, driven down (it reaches the particles and does work on them)."""
    settings = GAS[mode]
    rng = np.random.default_rng(seed)
    spacing, radius = 0.012, 0.0045
    columns = settings["columns"]
    rows = int(math.ceil(settings["count"] / columns))
    width, height = columns * spacing, rows * spacing + 0.0005
    bodies = []
    for index in range(settings["count"]):
        row, column = divmod(index, columns)
        sides = int(rng.integers(5, 9))
        speed = rng.normal(0.0, 0.3, size=2)
        bodies.append(core.body(f"p{index}", {"regular_polygon": [sides, radius]},
                                (spacing * (column + 0.5), spacing * (row + 0.5)), speed,
                                angle=float(rng.uniform(0, 2 * math.pi)),
                                angular_velocity=float(rng.normal(0.0, 20.0))))
    thickness = 0.01
    bodies += [
        core.body("floor", {"rectangle": [width + 2 * thickness, thickness]}, (width / 2, -thickness / 2),
                  kind="fixed", wall=True),
        core.body("left", {"rectangle": [thickness, height]}, (-thickness / 2, height / 2), kind="fixed", wall=True),
        core.body("right", {"rectangle": [thickness, height]}, (width + thickness / 2, height / 2), kind="fixed",
                  wall=True),
        core.body("lid", {"rectangle": [width, thickness]}, (width / 2, height + thickness / 2),
                  (0.0, -settings["lid_speed"]),
                  kind="driven", wall=True),
    ]
    mass = core.DENSITY * 0.5 * 5 * radius**2 * math.sin(2 * math.pi / 5)
    period = math.pi * math.sqrt(mass / core.YOUNGS_MODULUS)
    return core.scene(bodies, ["gravity", "normal_elastic", "normal_damping", "friction", "walls"],
                      gravity=[0.0, -paper_defaults.GRAVITY], dt=fraction * period,
                      damping=paper_defaults.DAMPING, friction=paper_defaults.FRICTION)


def gas(mode, engine):
    duration = GAS[mode]["duration"]
    table = {}
    for fraction in (1 / 20, 1 / 40):
        simulation = Simulation(gas_scene(mode, fraction), engine=engine)
        start_energy = simulation.energy()
        totals, times = [start_energy["total"]], [0.0]
        clock = time.perf_counter()
        while simulation.time < duration:
            simulation.step()
            totals.append(simulation.energy()["total"])
            times.append(simulation.time)
        scale = start_energy["kinetic"]
        final = simulation.energy()
        table[fraction] = {"drift": max(abs(np.array(totals) - totals[0])) / scale, "initial_kinetic": scale, "seconds": time.perf_counter() - clock,
                           "steps": simulation.state.step, "times": times, "totals": totals, "final": final}
    coarse, fine = table[1 / 20]["drift"], table[1 / 40]["drift"]
    order = math.log2(coarse / fine)
    details = {f"dt=T/{round(1 / f)}": {k: v for k, v in row.items() if k not in ("times", "totals")}
               for f, row in table.items()}
    results = [
        core.make_result("energy_balance.gas.drift_order", order, 0.8, 0.0,
                         "the ledger's drift must shrink when dt halves (measured rate; >= 0.8 means "
                         "at least first-order convergence, the order of the onset jump of F_diss)",
                         "at_least", details),
        core.make_result("energy_balance.gas.drift_at_T_over_40", fine, coarse / 2 ** 0.8, 0.0,
                         "drift at T/40 bounded by the T/20 drift reduced at the minimal rate 0.8",
                         "at_most", details),
        core.make_result("energy_balance.gas.driven_lid_work_fraction",
                         abs(table[1 / 40]["final"]["wall_work"]) / table[1 / 40]["initial_kinetic"], 1e-3, 0.0,
                         "precondition: the driven lid must do work on the gas (>= 1e-3 of the initial kinetic "
                         "energy), else its ledger term is untested", "at_least", details),
    ]
    return results, table


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    head_results, head_rows = head_on(mode, engine)
    oblique_results, oblique_table = oblique(mode, engine)
    gas_results, gas_table = gas(mode, engine)
    figure_path = _plot(head_rows, oblique_table, gas_table, out_dir)
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds)
            for result in head_results + oblique_results + gas_results]


def _plot(head_rows, oblique_table, gas_table, out_dir):
    figure, axes = core.new_figure(1, 3, figsize=(14, 4))
    axes[0].loglog([r[0] for r in head_rows], [max(abs(r[1]), 1e-16) for r in head_rows], "o-")
    axes[0].set_title("(a) head-on, γ = μ = 0")
    axes[0].set_xlabel("dt / T")
    axes[0].set_ylabel("|KE_after / KE_before - 1|")
    for force_point, rows in oblique_table.items():
        axes[1].loglog([r[0] for r in rows], [max(abs(r[1]), 1e-16) for r in rows], "o-", label=force_point)
    axes[1].set_title("(c) oblique, frictionless")
    axes[1].set_xlabel("dt / T")
    axes[1].legend()
    for fraction, row in gas_table.items():
        totals = np.array(row["totals"])
        axes[2].plot(row["times"], totals - totals[0],
                     label=f"dt = T/{round(1 / fraction)}")
    axes[2].set_title("(b) gas: ledger total - initial [J]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend()
    return core.save_figure(figure, out_dir, "energy_balance.png")
