"""Check 4 — energy balance, measured from the motion, not from the ledger.

The ledger integrates the work done against the elastic forces, −∫P_el dt, whatever the law
does; :meth:`Simulation.energy` reports beside it the energy stored in the current overlaps
(``elastic``, docs/model.md#energy-ledger eq. M17, zero without contacts) and their difference,
``law_net_work`` (eq. M18), which after a contact is the ledger's own account of the law's net
work. The ledger's columns are not used to judge conservation. Instead:

(a) γ = μ = 0, two free squares head-on: the measured net work of the law, KE_after − KE_before
    (kinetic energy from the velocities after separation and before contact), must vanish as
    dt → 0 at the integrator's order. The force's kink at first touch and at separation makes
    the error depend on where inside a step those fall; the worst of five onset phases is used.
    The ledger's ``law_net_work`` after separation is reported beside it. With damping
    (γ = 0.3), the ledger's damping loss is compared with the measured kinetic energy lost:
    the ledger is checked only where it is independent of the motion, its dissipation terms.
(b) a dilute gas of polygons in a box with gravity, damping, friction and a driven lid: at
    every contact-free moment the measured kinetic + gravitational energy must equal the
    initial energy minus the ledger's losses plus the lid's work; the remainder is the net
    work of the elastic law, which must stay within a bound (a hysteretic variant of the law
    that adds or removes 1 + 10 δ/a of the force on one side of the cycle gives ±6 %).
(c) oblique (off-centre) frictionless impacts, ``force_point = "centroid"`` vs
    ``"chord_midpoint"``: the measured net work of each converges in dt to the law's own
    non-conservation (the paper's law is not a potential force when the lever arm and the
    point of action move with the overlap), compared with its stored converged value.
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
DAMPED_FRACTION = 1 / 100
"""dt/T of the damped head-on run whose ledger damping is compared with the measured loss."""
GAS = {"quick": {"count": 9, "columns": 3, "duration": 0.05, "lid_speed": 0.3},
       "full": {"count": 100, "columns": 10, "duration": 0.05, "lid_speed": 0.3}}
"""The lid speed [m/s] is chosen so that the lid reaches the (falling) gas within the run."""
GAS_SPACING = 0.03
"""Grid spacing of the gas [m]: 2 cm gaps between the 9 mm polygons, so that most moments are
contact-free (the contacts last ~20 µs, the free flights ~20 ms)."""
GAS_SPEED = 1.0
"""Standard deviation of the gas's initial velocity components [m/s]."""
GAS_NET_WORK_BOUND = 1.5e-2
"""Largest |net work of the law| / initial KE allowed at the gas's contact-free moments."""
OBLIQUE_OFFSET = 0.25 * core.SIDE
"""Target shifted by a/4 across the line of motion: the contact sits off the centres."""
OBLIQUE_ANGLE = math.pi / 6
"""The moving square is turned by 30°: its corner hits the other's face, so the overlap is a
triangle whose centroid (1/3 of the depth from the chord) differs from the chord midpoint."""
OBLIQUE_NET_WORK = {"centroid": 6.68251e-4, "chord_midpoint": -4.35512e-3}
"""Converged net work of the law in the oblique impact, (KE_after − KE_before)/KE_before:
Richardson limit (order 1) of this check's own runs at dt = T/50 and T/100 (vectorized engine,
quick mode, 2026-12), where successive differences are 1e-8. Stored as the reference value of
the law's non-conservation, so that a change of the law shows as a failure."""
OBLIQUE_MEASURED = {"centroid": 1.12e-8, "chord_midpoint": 2.1e-9}
"""|converged − stored| measured in full mode, whose extrapolation uses T/100 and T/200, one
halving finer than the stored value's (quick mode's 1.2e-10 and 3.2e-9 are the stored value's
own runs, up to its six digits)."""
OBLIQUE_TOLERANCE = {"centroid": 1e-7, "chord_midpoint": 2e-8}
"""Allowed |converged − stored| per force point: 8.9 × and 9.5 × :data:`OBLIQUE_MEASURED`."""


def head_on(mode, engine):
    rows = []
    for fraction in FRACTIONS[mode]:
        results = [measure("free", fraction, 3, engine=engine, onset_phase=phase) for phase in ONSET_PHASES]
        worst = max(results, key=lambda result: abs(result.energy_ratio - 1.0))
        booked = worst.ledger["law_net_work"] / (worst.ledger["kinetic"] / worst.energy_ratio)
        rows.append((fraction, worst.energy_ratio - 1.0, booked, min(result.seconds for result in results)))
    fit = core.fit_power_law(*zip(*[(f, abs(e)) for f, e, _, _ in rows if f <= FIT_BELOW]))
    finest, finest_error = rows[-1][0], abs(rows[-1][1])
    shadow_bound = (math.pi * finest) ** 2 / 4
    details = {"rows (dt/T, worst-phase measured net work (KE_after - KE_before)/KE_before, "
               "ledger law_net_work after separation / KE_before, seconds)": rows,
               "fit_constant": fit.constant}
    damped = measure("free", DAMPED_FRACTION, 3, damping=0.3, engine=engine)
    kinetic_before = damped.ledger["kinetic"] / damped.energy_ratio
    measured_loss = 1.0 - damped.energy_ratio
    booked_loss = damped.ledger["damping"] / kinetic_before
    damped_details = {"measured_kinetic_loss / KE_before": measured_loss, "ledger_damping / KE_before": booked_loss,
                      "ledger_law_net_work_after_separation / KE_before": damped.ledger["law_net_work"] / kinetic_before,
                      "dt/T": DAMPED_FRACTION}
    return [
        core.make_result("energy_balance.head_on.net_work_order", fit.order, 0.8, 0.0,
                         "the net work of a conservative law must vanish as dt → 0: at least first order "
                         "(the law's kink at first touch limits it; a law that creates energy gives ~0)",
                         "at_least", details),
        core.make_result("energy_balance.head_on.net_work_at_finest_dt", finest_error, 0.0, shadow_bound,
                         "(ω dt)²/4, ω = π/T: the velocity-Verlet energy excursion during the contact bounds "
                         "what is left after it", "at_most", details),
        core.make_result("energy_balance.head_on_damped.ledger_damping_vs_measured_loss",
                         booked_loss - measured_loss, 0.0, (math.pi * DAMPED_FRACTION) ** 2 / 4,
                         "the ledger's damping loss must equal the measured kinetic energy lost; they differ "
                         "by the elastic net work, bounded by (ω dt)²/4 as in the undamped case", "abs",
                         damped_details),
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
            ledger = simulation.energy()["law_net_work"] / kinetic[0]
            rows.append((fraction, kinetic[-1] / kinetic[0] - 1.0, trajectory.seconds, ledger))
        table[force_point] = rows
    results = []
    for force_point, rows in table.items():
        (_, coarsest, _, _), (_, coarse, _, _), (_, fine, _, _) = rows[-3:]
        converged = 2 * fine - coarse
        details = {"rows (dt/T, measured net work (KE_after - KE_before)/KE_before, seconds, "
                   "ledger law_net_work after separation / KE_before)": rows,
                   "converged_net_work (Richardson, order 1)": converged}
        results.append(core.make_result(
            f"energy_balance.oblique.{force_point}.net_work_converges", abs(fine - coarse),
            abs(coarse - coarsest), 0.0,
            "precondition of the extrapolation: the net work per impact converges in dt (successive "
            "differences shrink)", "at_most", details, precondition=True))
        tolerance = OBLIQUE_TOLERANCE[force_point]
        results.append(core.make_result(
            f"energy_balance.oblique.{force_point}.converged_net_work", converged, OBLIQUE_NET_WORK[force_point],
            tolerance, f"{tolerance / OBLIQUE_MEASURED[force_point]:.1f} × the difference measured in full mode "
            f"({OBLIQUE_MEASURED[force_point]:.2g}), whose extrapolation starts one halving finer than the "
            "stored value's", "abs", details))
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
    spacing, radius = GAS_SPACING, 0.0045
    columns = settings["columns"]
    rows = int(math.ceil(settings["count"] / columns))
    width, height = columns * spacing, rows * spacing + 0.0005
    bodies = []
    for index in range(settings["count"]):
        row, column = divmod(index, columns)
        sides = int(rng.integers(5, 9))
        speed = rng.normal(0.0, GAS_SPEED, size=2)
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
    """Net work of the law in the gas, measured at contact-free moments, at dt = T/20 and T/40.

    At a moment without contacts no energy is stored in an overlap, so the measured
    KE + gravitational energy must equal the initial one minus the ledger's dissipation
    (damping + friction) plus the driven lid's work; what is left is the elastic law's net work.
    The ledger's ``law_net_work`` (the integrated elastic power) is recorded beside it.
    """
    duration = GAS[mode]["duration"]
    table = {}
    for fraction in (1 / 20, 1 / 40):
        simulation = Simulation(gas_scene(mode, fraction), engine=engine)
        start = simulation.energy()
        scale = start["kinetic"]
        times, remainders, booked = [], [], []
        clock = time.perf_counter()
        contact_steps = 0
        while simulation.time < duration:
            simulation.step()
            if simulation.state.contact_count:
                contact_steps += 1
                continue
            energy = simulation.energy()
            measured = energy["kinetic"] + energy["gravitational"] - start["kinetic"] - start["gravitational"]
            losses = energy["damping"] + energy["friction"] - energy["wall_work"]
            times.append(simulation.time)
            remainders.append((measured + losses) / scale)
            booked.append(energy["law_net_work"] / scale)
        final = simulation.energy()
        table[fraction] = {"net_work": remainders[-1], "net_work_time": times[-1], "initial_kinetic": scale,
                           "seconds": time.perf_counter() - clock, "steps": simulation.state.step,
                           "contact_free_steps": len(times), "contact_steps": contact_steps,
                           "times": times, "remainders": remainders,
                           "ledger_law_net_work_at_last_contact_free_moment": booked[-1],
                           "largest |measured - ledger law_net_work| / KE0 at contact-free moments":
                               max(abs(remainder - ledger) for remainder, ledger in zip(remainders, booked)),
                           "final": {key: value / scale for key, value in final.items()}}
    details = {f"dt=T/{round(1 / f)}": {k: v for k, v in row.items() if k not in ("times", "remainders")}
               for f, row in table.items()}
    fine = table[1 / 40]
    worst = max(max(abs(value) for value in row["remainders"]) for row in table.values())
    results = [
        core.make_result("energy_balance.gas.law_net_work_bounded", worst, 0.0, GAS_NET_WORK_BOUND,
                         "at every contact-free moment the measured KE + gravitational energy, corrected by "
                         "the ledger's losses and the lid's work, is the initial energy up to the law's own "
                         "net work (its oblique-impact values: +6.7e-4 / −4.4e-3 per impact); 1.5e-2 of the "
                         "initial KE, 2 × the largest measured (7.7e-3 quick, 1.7e-3 full); the gas is "
                         "chaotic, so the value changes with dt and is not extrapolated", "at_most", details),
        core.make_result("energy_balance.gas.driven_lid_work_fraction", abs(fine["final"]["wall_work"]), 1e-3,
                         0.0, "precondition: the driven lid must do work on the gas (>= 1e-3 of the initial "
                         "kinetic energy), else its ledger term is untested", "at_least",
                         details, precondition=True),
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
    axes[0].set_ylabel("|net work| / KE_before")
    for force_point, rows in oblique_table.items():
        axes[1].loglog([r[0] for r in rows], [max(abs(r[1]), 1e-16) for r in rows], "o-", label=force_point)
    axes[1].set_title("(c) oblique, frictionless")
    axes[1].set_xlabel("dt / T")
    axes[1].legend()
    for fraction, row in gas_table.items():
        axes[2].plot(row["times"], row["remainders"], ".", markersize=2, label=f"dt = T/{round(1 / fraction)}")
    axes[2].set_title("(b) gas: net work of the law / KE0 (contact-free moments)")
    axes[2].set_xlabel("time [s]")
    axes[2].legend()
    return core.save_figure(figure, out_dir, "energy_balance.png")
