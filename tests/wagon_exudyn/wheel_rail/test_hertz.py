"""Hertz normal contact: the sphere in closed form, and ellipses against Boussinesq's half-space solution."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail.hertz import contact_modulus, hertz_constants, hertz_force, hertz_stiffness

E_STAR = contact_modulus()


def test_contact_modulus_of_steel():
    # G = 82 GPa, nu = 0.28: E = 209.9 GPa, E* = E / (2 (1 - nu^2)).
    assert E_STAR == pytest.approx(2 * 82e9 * 1.28 / (2 * (1 - 0.28 ** 2)))


def test_sphere_on_plane():
    radius, force = 0.3, 1e5
    a, b, d = hertz_constants(0.5 / radius, 0.5 / radius, E_STAR)
    a_exact = (3 * force * radius / (4 * E_STAR)) ** (1 / 3)
    assert a * force ** (1 / 3) == pytest.approx(a_exact, rel=1e-9)
    assert b == pytest.approx(a, rel=1e-9)
    assert d * force ** (2 / 3) == pytest.approx(a_exact ** 2 / radius, rel=1e-9)
    assert hertz_force(d * force ** (2 / 3), hertz_stiffness(d)) == pytest.approx(force, rel=1e-9)


def boussinesq_displacement(x0, y0, a, b, p0, n_theta=256, n_rho=48):
    """Normal surface displacement (m) of the half-space under the Hertz pressure p0 sqrt(1 - x^2/a^2 - y^2/b^2)."""
    theta = 2 * np.pi * np.arange(n_theta) / n_theta          # periodic: the trapezoid rule converges fast
    c, s = np.cos(theta), np.sin(theta)
    qa = (c / a) ** 2 + (s / b) ** 2
    qb = 2 * (x0 * c / a ** 2 + y0 * s / b ** 2)
    qc = (x0 / a) ** 2 + (y0 / b) ** 2 - 1
    rho_max = (-qb + np.sqrt(qb ** 2 - 4 * qa * qc)) / (2 * qa)
    # rho = rho_max (1 - t^2) removes the square-root edge of the pressure.
    t, w = np.polynomial.legendre.leggauss(n_rho)
    t, w = 0.5 * (t + 1), 0.5 * w
    rho = rho_max[:, None] * (1 - t[None, :] ** 2)
    x, y = x0 + rho * c[:, None], y0 + rho * s[:, None]
    p = p0 * np.sqrt(np.maximum(1 - (x / a) ** 2 - (y / b) ** 2, 0.0))
    inner = np.sum(p * 2 * rho_max[:, None] * t[None, :] * w[None, :], axis=1)
    return np.sum(inner) * (2 * np.pi / n_theta) / (np.pi * E_STAR)


@pytest.mark.parametrize("A, B", [(1.087, 3.6), (1.087, 0.27), (1.05, 62.0)])
def test_ellipse_against_half_space(A, B):
    """The Hertz pressure on the ellipse must deform the half-space into the gap A x^2 + B y^2 (plus approach)."""
    force = 1e5
    a_s, b_s, d_s = hertz_constants(A, B, E_STAR)
    a, b, delta = a_s * force ** (1 / 3), b_s * force ** (1 / 3), d_s * force ** (2 / 3)
    p0 = 3 * force / (2 * np.pi * a * b)
    assert boussinesq_displacement(0, 0, a, b, p0) == pytest.approx(delta, rel=1e-5)
    assert delta - boussinesq_displacement(0.5 * a, 0, a, b, p0) == pytest.approx(A * (0.5 * a) ** 2, rel=1e-4)
    assert delta - boussinesq_displacement(0, 0.5 * b, a, b, p0) == pytest.approx(B * (0.5 * b) ** 2, rel=1e-4)


def test_swapping_curvatures_swaps_axes():
    a1, b1, d1 = (float(v) for v in hertz_constants(1.0, 5.0, E_STAR))
    a2, b2, d2 = (float(v) for v in hertz_constants(5.0, 1.0, E_STAR))
    assert (a1, b1, d1) == pytest.approx((b2, a2, d2), rel=1e-12)
    assert a1 > b1        # the long axis lies along the smaller relative curvature


def test_rejects_concave_contact():
    with pytest.raises(ModelError, match="must be > 0"):
        hertz_constants(1.0, -0.5, E_STAR)
