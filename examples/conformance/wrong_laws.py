"""Deliberately wrong contact laws: each must fail the conformance kit on the cases it breaks.

Each one is refdem's own contact-law adapter with exactly one model error put in:

- ``line_of_centres_normal``: the normal along the line joining the centres of mass instead
  of the area-gradient normal n = −G/|G| (docs/model.md, contact geometry);
- ``sum_of_lever_arms_length``: l = r_P + r_Q instead of l = 4 r_P r_Q/(r_P + r_Q) (paper eq. 1);
- ``no_damping_cutoff``: N = F_el + F_diss even when that is negative (attraction);
- ``reduced_mass_ignoring_fixed_partner``: m* = m_free against a fixed or driven body, as if
  that body were infinitely heavy (the model gives every body its own mass).

Run from the repository root, e.g.::

    refdem conformance examples.conformance.wrong_laws:no_damping_cutoff
"""

from __future__ import annotations

import math
from unittest import mock

import numpy as np

from refdem import contact
from refdem.conformance import conformance_kind
from refdem.conformance_adapters import contact_law


@conformance_kind("contact_law")
def line_of_centres_normal(case_input):
    body_p, body_q = case_input["bodies"]
    dx = body_q["centre_of_mass"][0] - body_p["centre_of_mass"][0]
    dy = body_q["centre_of_mass"][1] - body_p["centre_of_mass"][1]
    length = math.hypot(dx, dy)
    case_input["overlap"]["normal"] = [dx / length, dy / length]
    return contact_law(case_input)


def _sum_of_lever_arms(lever_p, lever_q, p_is_wall, q_is_wall):
    lever_p, lever_q = np.asarray(lever_p, dtype=float), np.asarray(lever_q, dtype=float)
    return np.where(p_is_wall, 4.0 * lever_q, np.where(q_is_wall, 4.0 * lever_p, lever_p + lever_q))


@conformance_kind("contact_law")
def sum_of_lever_arms_length(case_input):
    with mock.patch.object(contact, "characteristic_length", _sum_of_lever_arms):
        return contact_law(case_input)


@conformance_kind("contact_law")
def no_damping_cutoff(case_input):
    with mock.patch.object(contact, "normal_force", lambda elastic, dissipative: elastic + dissipative):
        return contact_law(case_input)


@conformance_kind("contact_law")
def reduced_mass_ignoring_fixed_partner(case_input):
    for body in case_input["bodies"]:
        if body["fixed"]:
            body["mass"] = 1e300  # m* = m_p m_q/(m_p + m_q) -> the free body's mass
    return contact_law(case_input)
