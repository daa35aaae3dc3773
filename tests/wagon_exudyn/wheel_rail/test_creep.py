"""Tangential contact: Kalker's coefficients, Polach's method and FASTSIM (linear range, saturation, direction)."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail.creep import fastsim, kalker_coefficients, polach

G = 82e9
N = 1e5
MU = 0.3
A, B = 6e-3, 5e-3


def coefficients(a=A, b=B):
    return tuple(float(c) for c in kalker_coefficients(a / b, 0.28))


def linear(xi, eta, phi, a=A, b=B):
    c11, c22, c23 = coefficients(a, b)
    return -G * a * b * c11 * xi, -G * a * b * c22 * eta - G * (a * b) ** 1.5 * c23 * phi


def test_kalker_table():
    c = kalker_coefficients(np.array([1.0, 0.1, 10.0]), 0.25)
    np.testing.assert_allclose([x[0] for x in c], [4.12, 3.67, 1.47])
    np.testing.assert_allclose([x[1] for x in c], [3.31, 2.52, 0.473])
    np.testing.assert_allclose([x[2] for x in c], [11.7, 12.8, 14.6])
    # At nu = 0 the longitudinal and lateral coefficients are the same function (a property of the solution).
    g = np.linspace(0.1, 10, 50)
    np.testing.assert_allclose(kalker_coefficients(g, 0.0)[0], kalker_coefficients(g, 0.0)[1])
    # Outside the table the ends are used.
    assert kalker_coefficients(0.01, 0.28)[0] == kalker_coefficients(0.1, 0.28)[0]
    with pytest.raises(ModelError, match="poisson"):
        kalker_coefficients(1.0, 0.6)


@pytest.mark.parametrize("xi, eta, phi", [(1e-7, 0, 0), (0, 1e-7, 0), (0, 0, 1e-5), (0, -1e-7, 3e-6)])
def test_polach_linear_range_is_kalker(xi, eta, phi):
    f1, f2 = polach(N, A, B, xi, eta, phi, MU, G, *coefficients())
    l1, l2 = linear(xi, eta, phi)
    assert float(f1) == pytest.approx(l1, rel=1e-4, abs=1e-9)
    assert float(f2) == pytest.approx(l2, rel=1e-4, abs=1e-9)


def test_polach_combined_linear_range():
    """With both creepages Polach uses the combined coefficient sqrt((c11 xi/s)^2 + (c22 eta/s)^2): the force
    has Kalker's magnitude and points against the creepage."""
    xi, eta = -2e-7, 1e-7
    f1, f2 = polach(N, A, B, xi, eta, 0.0, MU, G, *coefficients())
    assert float(np.hypot(f1, f2)) == pytest.approx(float(np.hypot(*linear(xi, eta, 0.0))), rel=1e-4)
    assert float(f1 * eta - f2 * xi) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("xi, eta, phi", [(1e-6, 0, 0), (0, 1e-6, 0), (0, 0, 1e-4)])
def test_fastsim_linear_range_is_kalker(xi, eta, phi):
    f1, f2 = fastsim(N, A, B, xi, eta, phi, MU, G, *coefficients(), nx=200, ny=200)
    l1, l2 = linear(xi, eta, phi)
    assert f1 == pytest.approx(l1, rel=0.02, abs=1e-9)
    assert f2 == pytest.approx(l2, rel=0.02, abs=1e-9)


@pytest.mark.parametrize("law", ["polach", "fastsim"])
def test_saturation_tends_to_mu_q(law):
    for xi, eta in ((1.0, 0.0), (0.0, -1.0), (0.6, 0.8)):
        if law == "polach":
            f1, f2 = polach(N, A, B, xi, eta, 0.0, MU, G, *coefficients())
        else:
            f1, f2 = fastsim(N, A, B, xi, eta, 0.0, MU, G, *coefficients())
        assert np.hypot(f1, f2) == pytest.approx(MU * N, rel=0.01)


def test_force_opposes_creepage():
    rng = np.random.default_rng(7)
    xi, eta = rng.normal(0, 3e-3, (2, 200))
    f1, f2 = polach(N, A, B, xi, eta, 0.0, MU, G, *coefficients())
    s = np.hypot(xi, eta)
    # Polach: exactly against the creepage, never above mu Q.
    np.testing.assert_allclose((f1 * xi + f2 * eta) / (np.hypot(f1, f2) * s), -1.0, atol=1e-12)
    assert np.all(np.hypot(f1, f2) <= MU * N * (1 + 1e-12))
    for x, e in zip(xi[:5], eta[:5]):
        g1, g2 = fastsim(N, A, B, x, e, 0.0, MU, G, *coefficients(), nx=50, ny=50)
        assert g1 * x + g2 * e < 0


def test_polach_follows_fastsim():
    """Two independent saturation methods agree within 10 % along the longitudinal creep curve (Polach assumes
    Hertz's pressure, FASTSIM a parabolic one; both share Kalker's linear range and the limit mu Q)."""
    c = coefficients()
    for xi in np.geomspace(1e-4, 3e-2, 12):
        p = float(polach(N, A, B, xi, 0.0, 0.0, MU, G, *c)[0])
        f = fastsim(N, A, B, xi, 0.0, 0.0, MU, G, *c, nx=100, ny=100)[0]
        assert p == pytest.approx(f, rel=0.10)


def test_no_load_no_force():
    assert polach(0.0, A, B, 1e-3, 0, 0, MU, G, *coefficients()) == (0.0, 0.0)
    assert fastsim(0.0, A, B, 1e-3, 0, 0, MU, G, *coefficients()) == (0.0, 0.0)
