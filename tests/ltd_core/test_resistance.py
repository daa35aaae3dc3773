"""The paper's equations 2-4 against hand-computed values (docs/design.md, "Running resistance")."""
import numpy as np
import pytest

from ltd_core.resistance import (curving_resistance, gradient_resistance, propulsion_resistance, total_resistance)


def test_propulsion_wagon_at_80_kmh():
    # 128 t, 4 axles (32 t): 128 * (2.943 + 89.2/32 + 0.0306*80) + 0.122*80^2 = 1827.6 N
    hand = 128 * (2.943 + 89.2 / 32 + 0.0306 * 80) + 0.122 * 80**2
    assert hand == pytest.approx(1827.6, abs=0.1)
    assert propulsion_resistance(80 / 3.6, 128e3, 4, 1.0) == pytest.approx(hand, rel=1e-12)


def test_propulsion_locomotive_q1_and_leading():
    hand = 134 * (2.943 + 89.2 / (134 / 6) + 0.0306 * 80) + 0.122 * 80**2
    assert hand == pytest.approx(2038, abs=1)
    assert propulsion_resistance(80 / 3.6, 134e3, 6, 1.0) == pytest.approx(hand, rel=1e-12)
    assert propulsion_resistance(80 / 3.6, 134e3, 6, 3.2) == pytest.approx(3.2 * hand, rel=1e-12)


def test_curving_and_gradient():
    assert curving_resistance(1 / 400.0, 128e3) == pytest.approx(128 * 6116 / 400, rel=1e-12)
    assert curving_resistance(-1 / 400.0, 128e3) == pytest.approx(128 * 6116 / 400, rel=1e-12)
    # 9.81 N per tonne per 0.1 %
    assert gradient_resistance(0.001, 1e3) == pytest.approx(9.81, rel=1e-12)


def test_total_resistance_opposes_motion_and_gradient_pushes_back():
    f = total_resistance(np.array([20.0, -20.0]), 1 / 300.0, 0.0, 128e3, 4, 1.0)
    assert f[0] < 0 < f[1] and f[0] == pytest.approx(-f[1])
    at_rest = total_resistance(0.0, 0.0, 0.002, 128e3, 4, 1.0)
    assert at_rest == pytest.approx(-128e3 * 9.81 * 0.002)
