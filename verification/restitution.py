"""Check 2 — restitution with the non-attraction cutoff (paper §2, docs/model.md#contact-law).

Theory: ``e = exp(-(β/ω)(π - 2 arctan(β/ω)))`` (cutoff) vs ``exp(-πζ/sqrt(1-ζ²))`` (no
cutoff), ζ = γ/2 for two free squares, γ/(2√2) for a square on an immobile one. The formula
is verified independently by a fine RK4 of the damped linear oscillator with the cutoff; the
engine is compared with the same RK4 applied to the model's own law (l = a - δ), at
``area_rate = "exact"`` and ``"backward"`` (whose O(dt) bias is fitted).

The damping force jumps from 0 to γ sqrt(m* Y) v0 at first touch, so the error depends on the
phase of first touch inside a step: O(dt) in general (bounded by 2πζ dt/T, checked over five
phases), cancelling to O(dt²) when the touch falls at mid-step (the convergence runs).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from refdem.verification import core
from refdem.verification.collisions import (APPROACH_SPEED, CONFIGURATIONS, ONSET_PHASES, measure, reference_restitution,
                                     setup)
from refdem.verification.oscillator import collide_rk4, restitution_formula, restitution_without_cutoff

DAMPINGS = {"quick": (0.3,), "full": (0.1, 0.3, 0.6)}
FRACTIONS = {"quick": (1 / 20, 1 / 50, 1 / 100, 1 / 200, 1 / 400),
             "full": (1 / 10, 1 / 20, 1 / 50, 1 / 100, 1 / 200, 1 / 400, 1 / 800)}
RK4_STEPS = 20000
"""RK4 steps per π (half an undamped period at ω0 = 1) of the linear-oscillator check."""
FIT_BELOW = 1 / 40
"""Orders are fitted over dt/T <= 1/40: at coarser steps the error changes sign (the phase of
first touch within a step matters), no longer in the asymptotic regime."""
MEASURED_RATE_ERROR = {
    "full": {("fixed", 0.1): 7.15e-7, ("fixed", 0.3): 2.43e-6, ("fixed", 0.6): 2.66e-6,
             ("free", 0.1): 1.06e-6, ("free", 0.3): 2.51e-6, ("free", 0.6): 3.17e-6},
    "quick": {("fixed", 0.3): 7.53e-6, ("free", 0.3): 1.11e-5},
}
"""|e − e_reference| measured at the finest step of each mode (T/800 full, T/400 quick; exact
area rate; vectorized engine, the others agree to ~1e-12), per (configuration, γ)."""
MEASURED_ORDER_DEVIATION = {
    "full": {("fixed", 0.1): (0.112, 0.0128), ("fixed", 0.3): (0.0608, 0.00821), ("fixed", 0.6): (0.0123, 0.00733),
             ("free", 0.1): (0.0979, 0.0213), ("free", 0.3): (0.0154, 0.0102), ("free", 0.6): (0.0170, 0.00777)},
    "quick": {("fixed", 0.3): (0.0396, 0.0110), ("free", 0.3): (0.00425, 0.0136)},
}
"""|fitted order − expected order| measured per (configuration, γ): (exact, backward) area
rate, fits over dt/T <= :data:`FIT_BELOW` of each mode's steps."""
TOLERANCE_FACTOR = 5
"""Tolerances are this multiple of the case's own measured error (deterministic: same code,
same steps)."""
ORDER_TOLERANCE_CAP = 0.2
"""No order tolerance above ±0.2 (what a fit over one to two decades can claim)."""


def rate_tolerance(mode, configuration, damping) -> float:
    """Allowed |e − e_reference| at the finest step: 5 × the measured error of this case."""
    return TOLERANCE_FACTOR * MEASURED_RATE_ERROR[mode][(configuration, damping)]


def measured_order_deviation(mode, configuration, damping, area_rate) -> float:
    """The entry of :data:`MEASURED_ORDER_DEVIATION` for ``area_rate`` ("exact" | "backward")."""
    return MEASURED_ORDER_DEVIATION[mode][(configuration, damping)][("exact", "backward").index(area_rate)]


def order_tolerance(mode, configuration, damping, area_rate) -> float:
    """Allowed |fitted − expected order|: 5 × the measured deviation of this case, at most 0.2."""
    return min(ORDER_TOLERANCE_CAP, TOLERANCE_FACTOR * measured_order_deviation(mode, configuration, damping, area_rate))


def rk4_exit_rate_bound(restitution: float, step: float, cutoff: bool) -> float:
    """Error bound of :func:`linear_oscillator_restitution` (ω0 = v0 = 1, RK4 step ``step``).

    Without the cutoff the exit is found by linear interpolation between the two steps
    bracketing δ = 0: the rate's interpolation errs by <= step²/8 |v''| and the exit time by
    <= step²/8 |a|/|v|, moving the rate by |a| times that; at the exit v = −e, a = 2ζe,
    v'' = e(1 − 4ζ²), so the sum is e step²/8. With the cutoff the force is zero from the cutoff
    on (the interpolation is exact); the step that contains the cutoff integrates an
    acceleration whose slope jumps by J = ω0² |v| = e, which Simpson's rule (RK4 on a
    time-dependent right-hand side) does to within J step²/24 (worst position of the kink in
    the step). RK4's smooth-part error (~step⁴) and rounding (~1e-12) are far below.
    """
    return restitution * step**2 / (24.0 if cutoff else 8.0)


def onset_error_bound(zeta: float, fraction: float) -> float:
    """Bound on |e - e_ref| from the damping force's jump at first touch.

    ``F_diss`` jumps from 0 to ``γ sqrt(m* Y) v0`` when the overlap appears (A = 0 but
    dA/dt = a v0); a fixed-step integrator misplaces that jump by at most one step, an impulse
    error ``<= γ sqrt(m* Y) v0 dt``, i.e. ``|Δe| <= 2 ζ ω0 dt = 2 π ζ dt/T``: O(dt) for every
    Gear order.
    """
    return 2.0 * math.pi * zeta * fraction


def linear_oscillator_restitution(zeta: float, cutoff: bool) -> float:
    """e of ``x'' + 2ζω0 x' + ω0² x = 0`` by RK4 (ω0 = 1), an independent check of the formula."""
    result = collide_rk4(lambda x, rate: x + 2.0 * zeta * rate, 1.0, 1.0, math.pi, RK4_STEPS,
                         attractive_allowed=not cutoff)
    return -result.exit_rate


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    results = []
    step = math.pi / RK4_STEPS
    for cutoff, formula in ((True, restitution_formula(0.15)), (False, restitution_without_cutoff(0.15))):
        label = "with_cutoff" if cutoff else "without_cutoff"
        bound = rk4_exit_rate_bound(formula, step, cutoff)
        why = ("the kink of the force at the cutoff: e step²/24" if cutoff
               else "linear interpolation of the exit: e step²/8")
        results.append(core.make_result(
            f"restitution.formula_{label}.zeta_0.15", linear_oscillator_restitution(0.15, cutoff), formula, bound,
            f"RK4 with {RK4_STEPS} steps per π (step {step:.3g}): {why} = {bound:.2g} (rk4_exit_rate_bound)", "abs",
            {"formula": formula}))
    table = {}
    for configuration in CONFIGURATIONS:
        info = setup(configuration)
        for damping in DAMPINGS[mode]:
            reference = reference_restitution(configuration, damping)
            rows = {"exact": [], "backward": []}
            for area_rate in rows:
                for fraction in FRACTIONS[mode]:
                    result = measure(configuration, fraction, 3, damping, area_rate, engine)
                    rows[area_rate].append((fraction, result.restitution, result.seconds))
            table[f"{configuration}, γ={damping}"] = rows
            finest = rows["exact"][-1][1]
            phase_errors = {phase: abs(measure(configuration, 0.01, 3, damping, "exact", engine, phase).restitution
                                       - reference) for phase in ONSET_PHASES}
            zeta = info.zeta(damping)
            details = {"zeta": zeta, "formula_linear_law": restitution_formula(zeta),
                       "without_cutoff": restitution_without_cutoff(zeta), "model_law_reference": reference,
                       "rows (dt/T, e, seconds)": rows,
                       "delta_max_over_a": APPROACH_SPEED * math.sqrt(info.relative_mass / core.YOUNGS_MODULUS) / core.SIDE}
            measured_error = MEASURED_RATE_ERROR[mode][(configuration, damping)]
            results.append(core.make_result(
                f"restitution.{configuration}.gamma_{damping}.exact_rate", finest, reference,
                rate_tolerance(mode, configuration, damping),
                f"{TOLERANCE_FACTOR} × this case's error measured at dt = T/{round(1 / rows['exact'][-1][0])} "
                f"({measured_error:.3g}; Gear 3's O(dt²))", "abs", details))
            bound = onset_error_bound(zeta, 0.01)
            results.append(core.make_result(
                f"restitution.{configuration}.gamma_{damping}.worst_onset_phase_error_at_T_over_100",
                max(phase_errors.values()), bound, 0.0,
                "theory: damping force jumps at first touch, |Δe| <= 2πζ dt/T (onset_error_bound)", "at_most",
                {"error by onset phase": phase_errors}))
            for area_rate, expected_order, why in (
                ("exact", 2.0, "touch at mid-step: the onset jump's O(dt) error cancels, Gear 3 order 2"),
                ("backward", 1.0, "the backward difference lags half a step: bias O(dt)"),
            ):
                bias = [(f, abs(e - reference)) for f, e, _ in rows[area_rate] if f <= FIT_BELOW]
                fit = core.fit_power_law(*zip(*bias))
                tolerance = order_tolerance(mode, configuration, damping, area_rate)
                deviation = measured_order_deviation(mode, configuration, damping, area_rate)
                results.append(core.make_result(
                    f"restitution.{configuration}.gamma_{damping}.{area_rate}_error_order", fit.order, expected_order,
                    tolerance, why + f"; ±{tolerance:.2g}: {TOLERANCE_FACTOR} × this fit's measured deviation "
                    f"({deviation:.3g}), at most ±{ORDER_TOLERANCE_CAP} (a fit over one to two decades)", "abs",
                    {"error (dt/T, |e - e_ref|)": bias, "fit_constant": fit.constant}))
    figure_path = _plot(table, out_dir)
    seconds = time.perf_counter() - start
    return [replace(result, figures=(str(figure_path),), seconds=seconds) for result in results]


def _plot(table, out_dir):
    figure, axis = core.new_figure(figsize=(6, 4.5))
    for label, rows in table.items():
        reference = reference_restitution(label.split(",")[0], float(label.split("=")[1]))
        for area_rate, style in (("exact", "o-"), ("backward", "s--")):
            fractions = [row[0] for row in rows[area_rate]]
            errors = [max(abs(row[1] - reference), 1e-16) for row in rows[area_rate]]
            axis.loglog(fractions, errors, style, label=f"{label}, {area_rate}")
    axis.set_xlabel("dt / T")
    axis.set_ylabel("|e - e_reference|")
    axis.set_title("restitution error (Gear 3)")
    axis.legend(fontsize=7)
    return core.save_figure(figure, out_dir, "restitution.png")
