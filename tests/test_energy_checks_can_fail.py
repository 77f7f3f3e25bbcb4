"""The energy checks judge the law by the measured motion: a non-conservative law fails them.

The injected variants multiply the elastic force by 1 + 10 δ/a either while the overlap grows
(approach: a hysteresis loop that absorbs energy in every collision) or while it shrinks
(recession: the loop run backwards, which creates energy). The ledger reports that work as
the law's net work (``law_net_work``), computed from the same integrated power, so only checks
that measure the kinetic (and gravitational) energy from the motion can judge the law.
"""

from __future__ import annotations

import numpy as np
import pytest

from refdem import contact
from refdem.verification import core, energy_balance


class HystereticElastic:
    """``elastic_force`` × (1 + 10 δ/a) on approach or on recession only, δ = A/a.

    The engines evaluate the law once per step, so the previous call's areas give the sign of
    dA/dt; when the contact list changes length no amplification is applied in that step.
    """

    def __init__(self, law, phase):
        self.law = law
        self.phase = phase
        self.previous_area = None

    def __call__(self, youngs_modulus, area, length):
        force = self.law(youngs_modulus, area, length)
        area = np.asarray(area, dtype=float)
        previous, self.previous_area = self.previous_area, area.copy()
        if previous is None or previous.shape != area.shape:
            return force
        depth_over_side = area / core.SIDE**2
        amplified = area > previous if self.phase == "approach" else area < previous
        return np.where(amplified, force * (1.0 + 10.0 * depth_over_side), force)


@pytest.fixture(params=["approach", "recession"])
def hysteretic_law(request, monkeypatch):
    monkeypatch.setattr(contact, "elastic_force", HystereticElastic(contact.elastic_force, request.param))
    return request.param


def _by_name(results):
    return {result.name: result for result in results}


def test_head_on_checks_fail_for_a_hysteretic_law(hysteretic_law):
    results, rows = energy_balance.head_on("quick", core.DEFAULT_ENGINE)
    by_name = _by_name(results)
    assert not by_name["energy_balance.head_on.net_work_order"].passed
    assert not by_name["energy_balance.head_on.net_work_at_finest_dt"].passed
    assert not by_name["energy_balance.head_on_damped.ledger_damping_vs_measured_loss"].passed
    # after separation the ledger's law_net_work is the measured kinetic energy change: velocity
    # Verlet's trapezoidal power telescopes once the force is zero again (rounding only)
    assert all(abs(booked - measured) < 1e-12 for _, measured, booked, _ in rows)
    assert all(abs(booked) > 1e-3 for _, _, booked, _ in rows)


def test_oblique_checks_fail_for_a_hysteretic_law(hysteretic_law):
    results, _ = energy_balance.oblique("quick", core.DEFAULT_ENGINE)
    by_name = _by_name(results)
    for force_point in ("centroid", "chord_midpoint"):
        assert not by_name[f"energy_balance.oblique.{force_point}.converged_net_work"].passed


def test_gas_check_fails_for_a_hysteretic_law(hysteretic_law):
    results, table = energy_balance.gas("quick", core.DEFAULT_ENGINE)
    assert not _by_name(results)["energy_balance.gas.law_net_work_bounded"].passed
