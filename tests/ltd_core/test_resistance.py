"""The paper's equations 2-4 (docs/design.md, "Running resistance"): the numpy forms against hand-computed
values, and the one compiled scalar form (which the LTD integrator, the detailed wagon and the rigid stand-in evaluate) against them, bit for bit."""
import math

import numpy as np
import pytest

from ltd_core.constants import G, KMH, TONNE
from ltd_core.resistance import (CURVING_N_PER_KG_M, V_REST, curving_resistance, davis_coefficients,
                                 gradient_resistance, propulsion_resistance, resistance_force, resistance_on_track,
                                 total_resistance)
from tests.ltd_core.track_interp_numpy import interp_linear_np
from scenarios.loader import load_scenario

#: (mass kg, axles, Q): a loaded wagon, a locomotive, the leading locomotive (the paper's Q = 3.2)
VEHICLES = [(128e3, 4, 1.0), (134e3, 6, 1.0), (134e3, 6, 3.2)]


def test_constants_are_the_papers():
    assert (G, KMH, TONNE) == (9.81, 3.6, 1000.0)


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


def _compiled(v, curvature, gradient, mass, axles, q):
    c0, c1, c2 = (float(c) for c in davis_coefficients(mass, axles, q))
    return resistance_force(v, curvature, gradient, c0, c1, c2, CURVING_N_PER_KG_M * mass, G * mass)


@pytest.mark.parametrize("mass, axles, q", VEHICLES)
def test_compiled_form_is_the_numpy_form(mass, axles, q):
    """Same coefficients, same order of operations: bit for bit wherever tanh(v / V_REST) is +-1 (numpy's tanh
    may round differently from libm's below), within rounding at and near standstill."""
    rng = np.random.default_rng(11)
    v = np.concatenate([rng.uniform(-40.0, 40.0, 2000), rng.uniform(-1.5, 1.5, 2000), [0.0, -0.0]])
    kappa = rng.uniform(-1 / 150.0, 1 / 150.0, v.size)
    grad = rng.uniform(-0.012, 0.012, v.size)
    numpy_form = total_resistance(v, kappa, grad, mass, axles, q)
    compiled = np.array([_compiled(*x, mass, axles, q) for x in zip(v, kappa, grad)])
    running = np.abs(v) >= 20.0 * V_REST
    assert np.array_equal(compiled[running], numpy_form[running])
    assert np.allclose(compiled, numpy_form, rtol=1e-14, atol=1e-9)


def test_compiled_form_takes_the_sign_only_where_tanh_is_one_to_the_last_bit():
    """Above 20 V_REST the compiled form skips tanh: the same bits as with it, so callers that used tanh
    throughout (the detailed wagon, the stand-in) get what they always got."""
    mass, axles, q = VEHICLES[0]
    c0, c1, c2 = (float(c) for c in davis_coefficients(mass, axles, q))
    cc, gc = CURVING_N_PER_KG_M * mass, G * mass
    edge = 20.0 * V_REST
    speeds = np.concatenate([np.linspace(0.5, 3.0, 5001), np.geomspace(3.0, 400.0, 2000),
                             [edge, np.nextafter(edge, 0.0), np.nextafter(edge, 2.0)]])
    for v in np.concatenate([speeds, -speeds]):
        v = float(v)
        with_tanh = -math.tanh(v / V_REST) * (c0 + c1 * abs(v) + c2 * abs(v) * abs(v) + cc * 0.003) - gc * 0.002
        assert resistance_force(v, 0.003, 0.002, c0, c1, c2, cc, gc) == with_tanh, v


def test_at_rest_only_the_grade_acts():
    for mass, axles, q in VEHICLES:
        assert _compiled(0.0, 1 / 300.0, 0.004, mass, axles, q) == -G * mass * 0.004
        assert _compiled(0.0, 1 / 300.0, 0.0, mass, axles, q) == 0.0


def test_on_track_interpolates_curvature_and_gradient_as_the_track_tables():
    """:func:`resistance_on_track` along the curved benchmark (clothoids, arcs and grades), ends included,
    against the plain-Python equations on ``interp_linear_np``, bit for bit."""
    tb = load_scenario("benchmark-curved").track.tables()
    mass, axles, q = VEHICLES[0]
    c0, c1, c2 = (float(c) for c in davis_coefficients(mass, axles, q))
    cc, gc = CURVING_N_PER_KG_M * mass, G * mass
    rng = np.random.default_rng(12)
    length = tb.ds * (tb.curvature.size - 1)
    curved = tb.ds * (rng.choice(np.flatnonzero(tb.curvature), 2000) + rng.uniform(-1.0, 1.0, 2000))
    s_all = np.concatenate([rng.uniform(-20.0, length + 20.0, 2000), curved, [0.0, length]])
    kappa = interp_linear_np(tb.ds, tb.curvature, s_all)
    grad = interp_linear_np(tb.ds, tb.gradient, s_all)
    assert np.count_nonzero(kappa) > 1000 and np.count_nonzero(grad) > 100
    for s, v, k, g in zip(s_all, rng.uniform(-30.0, 30.0, s_all.size), kappa, grad):
        av = abs(float(v))
        plain = -math.tanh(v / V_REST) * (c0 + c1 * av + c2 * av * av + cc * abs(float(k))) - gc * float(g)
        assert resistance_on_track(s, v, c0, c1, c2, cc, gc, tb.ds, tb.curvature, tb.gradient) == plain
