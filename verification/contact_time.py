"""Check 1 — contact time (paper §2): ``T = π sqrt(m_rel / Y)`` for face-on squares, γ = 0.

The engine's duration (first to last step in contact, both ends refined to the zero of the
penetration) is compared with the exact contact time of the model's own law
``F = Y a δ/(a - δ)`` (mpmath quadrature, :mod:`refdem.verification.oscillator`), for Gear 3..6
and several dt/T; the order of convergence is fitted. The model's exact time differs from the
paper's ``π sqrt(m/Y)`` by the law's O(δ/a) hardening (l = a - δ), checked against the
perturbation series to second order (:data:`PERTURBATION_COEFFICIENTS`).
"""

from __future__ import annotations

import math
import time

from refdem.verification import core
from refdem.verification.collisions import APPROACH_SPEED, CONFIGURATIONS, measure, reference_contact_time, setup

GEAR_VALUES = (3, 4, 5, 6)
FRACTIONS = {"quick": (1 / 10, 1 / 20, 1 / 50, 1 / 100), "full": (1 / 5, 1 / 10, 1 / 20, 1 / 50, 1 / 100, 1 / 200)}
VERLET_DEVIATION = {"fixed": 2.04e-5, "free": 1.88e-7}
"""Measured relative deviation of the Gear-3 contact time error at dt = T/100 from the linear
oscillator's (ω dt)²/24 (vectorized engine; quick and full mode share this step)."""
VERLET_TOLERANCE = {"fixed": 2e-4, "free": 1.5e-6}
"""Relative deviation allowed from the linear oscillator's Verlet contact-time error at
dt = T/100, per configuration: ~10 × :data:`VERLET_DEVIATION` (9.8 × fixed, 8.0 × free)."""
PERTURBATION_COEFFICIENTS = (1.0, -4.0 / (3.0 * math.pi), 1.0 / 24.0, 8.0 / (405.0 * math.pi))
"""``c_k`` of ``T_model / T_paper = Σ c_k ε^k``, ε = δmax/a (δmax = v0 sqrt(m_rel/Y), the linear
law's depth), for ``F = Y a δ/(a − δ)``: with y = δ/δmax the half period is
``2 ∫ dy / sqrt(1 − 2V(y))``, ``V = Σ ε^k y^(k+2)/(k+2)``; writing ``V(y) = u²/2`` and inverting
``y(u) = u + Σ b_k ε^k u^(k+1)`` term by term turns it into ``2 ∫_0^1 y'(u) du / sqrt(1 − u²)``,
a sum of Wallis integrals. The next coefficient is 1/2304 (c_4 ε / c_3 < 1e-4 here)."""
ERROR_FLOOR = 1e-11
"""Relative errors below this are at the rounding level of the window refinement (times
~1e-4 s resolved in float64 with ~1e2 steps of summation) and are left out of fits."""


def convergence_table(mode: str, engine: str = core.DEFAULT_ENGINE) -> dict:
    """{configuration: {gear: [(dt/T, relative error, seconds), ...]}} of the contact time."""
    table = {}
    for configuration in CONFIGURATIONS:
        reference = reference_contact_time(configuration)
        table[configuration] = {}
        for gear in GEAR_VALUES:
            rows = []
            for fraction in FRACTIONS[mode]:
                result = measure(configuration, fraction, gear, engine=engine)
                rows.append((fraction, result.duration / reference - 1.0, result.seconds))
            table[configuration][gear] = rows
    return table


def fitted_orders(table: dict) -> dict:
    """{configuration: {gear: PowerFit}} over the points above the rounding floor."""
    fits = {}
    for configuration, by_gear in table.items():
        fits[configuration] = {}
        for gear, rows in by_gear.items():
            points = [(fraction, abs(error)) for fraction, error, _ in rows if abs(error) > ERROR_FLOOR]
            if len(points) >= 2:
                fits[configuration][gear] = core.fit_power_law(*zip(*points))
    return fits


def run(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    core.check_mode(mode)
    start = time.perf_counter()
    table = convergence_table(mode, engine)
    fits = fitted_orders(table)
    figure_path = _plot(table, fits, out_dir)
    seconds = time.perf_counter() - start
    results = []
    details = {"table (dt/T, relative error, seconds)": table,
               "orders": {c: {g: fit.order for g, fit in by.items()} for c, by in fits.items()}}
    for configuration in CONFIGURATIONS:
        fit = fits[configuration][3]
        results.append(core.make_result(
            f"contact_time.{configuration}.gear3_order", fit.order, 2.0, 0.2,
            "3-value Gear is velocity Verlet: global order 2; at least 1.8 (a fit over two decades)", "at_least",
            details, (figure_path,), seconds))
        at_hundred = [abs(error) for fraction, error, _ in table[configuration][3] if math.isclose(fraction, 0.01)][0]
        verlet = (math.pi * 0.01) ** 2 / 24
        allowed = VERLET_TOLERANCE[configuration]
        results.append(core.make_result(
            f"contact_time.{configuration}.gear3_error_at_T_over_100", at_hundred, verlet, allowed * verlet,
            "velocity Verlet's discrete frequency sin(ω̃ dt/2) = ω dt/2 shortens a half period by (ω dt)²/24, "
            f"ω dt = π dt/T; {allowed:.2g} of it: ~10 × this configuration's measured deviation "
            f"({VERLET_DEVIATION[configuration]:.2g}, from the law's O(δ/a) hardening)", "abs",
            {"fit_constant": fit.constant, "fit_order": fit.order}, (figure_path,), 0.0))
        info = setup(configuration)
        depth_ratio = APPROACH_SPEED * math.sqrt(info.relative_mass / core.YOUNGS_MODULUS) / core.SIDE
        deviation = reference_contact_time(configuration) / info.paper_contact_time - 1.0
        _, c1, c2, c3 = PERTURBATION_COEFFICIENTS
        third_order = c3 * depth_ratio**3
        results.append(core.make_result(
            f"contact_time.{configuration}.model_vs_paper_T", deviation, c1 * depth_ratio + c2 * depth_ratio**2,
            2 * third_order,
            f"perturbation series of F = Y a δ/(a − δ) to second order: −4/(3π) ε + ε²/24, ε = δmax/a = "
            f"{depth_ratio:.4g}; remainder: the third-order term 8/(405π) ε³ = {third_order:.2g}, ×2 for what "
            "follows (higher terms < 1e-4 of it; the reference quadrature's precision, ~5e-13)", "abs",
            {"paper_T": info.paper_contact_time, "model_T": reference_contact_time(configuration),
             "delta_max_over_a": depth_ratio, "first_order": c1 * depth_ratio,
             "third_order_term": third_order}, (), 0.0))
    return results


def _plot(table, fits, out_dir):
    figure, axes = core.new_figure(1, 2, figsize=(10, 4), sharey=True)
    for axis, configuration in zip(axes, CONFIGURATIONS):
        for gear, rows in table[configuration].items():
            fractions = [row[0] for row in rows]
            errors = [max(abs(row[1]), 1e-16) for row in rows]
            label = f"Gear {gear}"
            if gear in fits[configuration]:
                label += f" (order {fits[configuration][gear].order:.2f})"
            axis.loglog(fractions, errors, "o-", label=label)
        axis.set_xlabel("dt / T")
        axis.set_title(f"contact time, {configuration} target")
        axis.legend(fontsize=8)
    axes[0].set_ylabel("|T_measured / T_model - 1|")
    return core.save_figure(figure, out_dir, "contact_time.png")
