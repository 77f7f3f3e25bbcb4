"""The 2-D sound checks are sensitive to the characteristic length's deformation (l = a − δ).

With l evaluated as if the rectangles were undeformed at the pre-compressed state (its value
there multiplied by l(0)/l(δ0): l = a for face-on contacts), every packing check at
δ0/a = 4e-3 must fail; the real law passes them in the quick suite.
"""

from __future__ import annotations

import numpy as np
import pytest

from refdem import contact
from refdem.verification import core, sound_packing

PRECOMPRESSION = 4e-3


def undeformed_length(monkeypatch, factor):
    law = contact.characteristic_length

    def length(lever_p, lever_q, p_is_wall, q_is_wall):
        return np.asarray(law(lever_p, lever_q, p_is_wall, q_is_wall)) * factor

    monkeypatch.setattr(contact, "characteristic_length", length)


@pytest.mark.parametrize("aspect", sound_packing.ASPECT_RATIOS)
@pytest.mark.parametrize("axis", (0, 1))
def test_stacked_check_fails_with_l_equal_to_a(monkeypatch, aspect, axis):
    undeformed_length(monkeypatch, 1.0 / (1.0 - PRECOMPRESSION))
    result = sound_packing.stacked_result(aspect, axis, PRECOMPRESSION, "quick", core.DEFAULT_ENGINE)
    assert not result.passed, result.measured


def test_running_bond_check_fails_with_undeformed_length(monkeypatch):
    height = sound_packing.BOND_BRICK[1]
    factor = sound_packing.running_bond_length(0.0) / sound_packing.running_bond_length(PRECOMPRESSION * height)
    undeformed_length(monkeypatch, factor)
    result = sound_packing.bond_result(PRECOMPRESSION, "quick", core.DEFAULT_ENGINE)
    assert not result.passed, result.measured


def test_running_bond_speed_reduces_to_the_small_strain_limit():
    # δ → 0: c = sqrt(Y/ρ) (h/l0)^(1/2), l0 = sqrt(w²/4 + h²) = √2 h for w = 2h: c / sqrt(Y/ρ) = 2^(-1/4)
    c = sound_packing.sound_speed()
    assert sound_packing.running_bond_speed(0.0) / c == pytest.approx(2 ** -0.25, rel=1e-15)
