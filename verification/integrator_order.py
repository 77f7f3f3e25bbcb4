"""Check 7 — integrator order in contact problems (docs/model.md#time-integration: nominal orders 2, 3, 4, 5).

The Gear orders are measured on the contact-time problem (γ = 0: the force is continuous but
its time derivative jumps at first touch and at separation) and on the restitution problem
(γ = 0.3, exact area rate: the damping force itself jumps from 0 to γ sqrt(m* Y) v0 at first
touch). A fixed-step integrator cannot resolve a jump inside a step, so the global order is
bounded by the smoothness of the force, not by the number of Gear values:

- restitution: first order for every Gear variant (impulse misplaced by up to one step), for
  the worst phase of first touch inside a step (touch at mid-step cancels the first-order
  term; in a packing the phases are random);
- contact time: at least second order (measured, reported per variant).
"""

from __future__ import annotations

import time
from dataclasses import replace

from refdem.verification import core
from refdem.verification.collisions import worst_restitution_error
from refdem.verification.contact_time import GEAR_VALUES, convergence_table, fitted_orders
from refdem.verification.restitution import ORDER_TOLERANCE_CAP, TOLERANCE_FACTOR

RESTITUTION_FRACTIONS = {"quick": (1 / 50, 1 / 100, 1 / 200), "full": (1 / 50, 1 / 100, 1 / 200, 1 / 400)}
DAMPING = 0.3
MEASURED_ORDER_DEVIATION = {"quick": {3: 0.0265, 4: 0.0188, 5: 0.0203, 6: 0.0200},
                            "full": {3: 0.0218, 4: 0.0136, 5: 0.0145, 6: 0.0144}}
"""|fitted restitution order − 1| measured per Gear variant over each mode's steps (vectorized
engine; the others agree to ~1e-12)."""


def restitution_orders(mode, engine):
    table, fits = {}, {}
    for gear in GEAR_VALUES:
        rows = []
        for fraction in RESTITUTION_FRACTIONS[mode]:
            error, seconds = worst_restitution_error("free", fraction, gear, DAMPING, engine=engine)
            rows.append((fraction, error, seconds))
        table[gear] = rows
        fits[gear] = core.fit_power_law([row[0] for row in rows], [row[1] for row in rows])
    return table, fits


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    contact_table = convergence_table(mode, engine)
    contact_fits = fitted_orders(contact_table)
    restitution_table, restitution_fits = restitution_orders(mode, engine)
    results = []
    for gear in GEAR_VALUES:
        fit = contact_fits["free"][gear]
        results.append(core.make_result(
            f"integrator_order.contact_time.gear{gear}", fit.order, 1.8 if gear == 3 else 3.0, 0.0,
            "Gear 3 (velocity Verlet): order 2, at least 1.8; Gear 4-6: at least 3, the 4-value scheme's "
            "order (higher nominal orders are cut to ~3.3 by the force's kink at first touch)",
            "at_least", {"nominal_order": gear - 1, "rows (dt/T, error, s)": contact_table["free"][gear]}))
    for gear in GEAR_VALUES:
        fit = restitution_fits[gear]
        deviation = MEASURED_ORDER_DEVIATION[mode][gear]
        tolerance = min(ORDER_TOLERANCE_CAP, TOLERANCE_FACTOR * deviation)
        results.append(core.make_result(
            f"integrator_order.restitution.gear{gear}", fit.order, 1.0, tolerance,
            "theory: F_diss jumps at first touch, an O(dt) impulse error for any fixed-step scheme; "
            f"±{tolerance:.2g}: {TOLERANCE_FACTOR} × this fit's measured deviation ({deviation:.3g})",
            "abs", {"nominal_order": gear - 1, "fit_constant": fit.constant,
                    "rows (dt/T, worst-phase |e - e_ref|, s)": restitution_table[gear]}))
    figure, axes = core.new_figure(1, 2, figsize=(10, 4))
    for gear in GEAR_VALUES:
        rows = contact_table["free"][gear]
        axes[0].loglog([r[0] for r in rows], [max(abs(r[1]), 1e-16) for r in rows], "o-",
                       label=f"Gear {gear}: {contact_fits['free'][gear].order:.2f}")
        rows = restitution_table[gear]
        axes[1].loglog([r[0] for r in rows], [max(r[1], 1e-16) for r in rows], "o-",
                       label=f"Gear {gear}: {restitution_fits[gear].order:.2f}")
    axes[0].set_title("contact time error (γ = 0)")
    axes[1].set_title("restitution error, worst onset phase (γ = 0.3)")
    for axis in axes:
        axis.set_xlabel("dt / T")
        axis.legend(fontsize=8)
    figure_path = core.save_figure(figure, out_dir, "integrator_order.png")
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]
