"""Tangential wheel-rail contact: Kalker's creep coefficients, Polach's saturation method and FASTSIM.

Conventions (all functions here)
--------------------------------
The contact frame has ``t1`` along the rolling direction, ``t2`` lateral in the contact plane and ``n`` the
contact normal pointing from the rail into the wheel, right-handed (``n = t1 x t2``). Creepages are the
rigid slip of the wheel relative to the rail divided by the rolling speed ``V``:

    xi = v_slip . t1 / V,   eta = v_slip . t2 / V,   phi = omega_rel . n / V   (spin, 1/m),

so that the slip at a point ``(x, y)`` of the contact area is ``(xi - phi y, eta + phi x)``. Forces are those
the rail exerts on the wheel; in the linear (Kalker) range

    F1 = -G a b c11 xi,   F2 = -G a b c22 eta - G (a b)^(3/2) c23 phi,

so they oppose the creepage. ``a`` is the semi-axis along ``t1``, ``b`` along ``t2``.
"""
from __future__ import annotations

import numpy as np

from ltd_core.errors import ModelError

# Kalker's creep coefficients (Kalker 1967; the table reprinted in Kalker, Three-dimensional elastic bodies in
# rolling contact, 1990), for Poisson ratios 0, 0.25 and 0.5. Columns: a/b = 0.1 ... 1.0, then b/a = 0.9 ... 0.1.
_KALKER_NU = (0.0, 0.25, 0.5)
_KALKER_C11 = (
    (2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40, 3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7),
    (3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12, 4.22, 4.36, 4.54, 4.78, 5.10, 5.57, 6.34, 7.78, 11.7),
    (4.85, 4.81, 4.80, 4.82, 4.83, 4.91, 4.97, 5.05, 5.12, 5.20, 5.30, 5.42, 5.58, 5.80, 6.11, 6.57, 7.34, 8.82, 12.9),
)
_KALKER_C22 = (
    (2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40, 3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7),
    (2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67, 3.81, 3.99, 4.21, 4.50, 4.90, 5.48, 6.40, 8.14, 12.8),
    (2.53, 2.66, 2.81, 2.98, 3.14, 3.31, 3.48, 3.65, 3.82, 3.98, 4.16, 4.39, 4.67, 5.04, 5.56, 6.31, 7.51, 9.79, 16.0),
)
_KALKER_C23 = (
    (0.334, 0.483, 0.607, 0.720, 0.827, 0.930, 1.03, 1.13, 1.23, 1.33, 1.44, 1.58, 1.76, 2.01, 2.35, 2.88, 3.79,
     5.72, 12.2),
    (0.473, 0.603, 0.715, 0.823, 0.929, 1.03, 1.14, 1.25, 1.36, 1.47, 1.59, 1.75, 1.95, 2.23, 2.62, 3.24, 4.32,
     6.63, 14.6),
    (0.731, 0.809, 0.889, 0.977, 1.07, 1.18, 1.29, 1.40, 1.51, 1.63, 1.77, 1.94, 2.18, 2.50, 2.96, 3.70, 5.01,
     7.89, 18.0),
)
# Abscissa of the columns: x = a/b for a <= b and x = 2 - b/a for a >= b, which runs from 0.1 to 1.9.
_KALKER_X = np.concatenate([np.arange(1, 11) / 10.0, 2.0 - np.arange(9, 0, -1) / 10.0])


def _poisson_weights(nu: float) -> np.ndarray:
    """Weights of the quadratic through the three tabulated Poisson ratios (exact at the nodes)."""
    nodes = _KALKER_NU
    w = np.ones(3)
    for i in range(3):
        for j in range(3):
            if j != i:
                w[i] *= (nu - nodes[j]) / (nodes[i] - nodes[j])
    return w


def kalker_coefficients(a_over_b, poisson: float = 0.28):
    """Kalker's linear creep coefficients c11, c22, c23 for an ellipse with semi-axis ratio a/b.

    Parameters
    ----------
    a_over_b : array_like
        Ratio of the semi-axis along the rolling direction to the lateral one. Values outside Kalker's table
        (0.1 ... 10) are clamped to its ends.
    poisson : float
        Poisson ratio, 0 ... 0.5 (quadratic interpolation between Kalker's 0, 0.25 and 0.5).

    Returns
    -------
    c11, c22, c23 : numpy.ndarray
    """
    if not 0.0 <= poisson <= 0.5:
        raise ModelError(f"poisson: {poisson} is not allowed; Kalker's table covers 0 to 0.5")
    g = np.asarray(a_over_b, dtype=float)
    if np.any(~(g > 0)):
        raise ModelError("kalker_coefficients: a/b must be > 0")
    x = np.where(g <= 1.0, g, 2.0 - 1.0 / g)
    x = np.clip(x, _KALKER_X[0], _KALKER_X[-1])
    w = _poisson_weights(poisson)
    out = []
    for table in (_KALKER_C11, _KALKER_C22, _KALKER_C23):
        row = w @ np.asarray(table)
        out.append(np.interp(x, _KALKER_X, row))
    return tuple(out)


def polach(normal_force, a, b, xi, eta, phi, mu, shear_modulus, c11, c22, c23):
    """Creep forces by Polach's method (Polach, Vehicle System Dynamics 33 suppl., 1999), vectorised.

    Parameters
    ----------
    normal_force : array_like
        N, >= 0.
    a, b : array_like
        Semi-axes of the contact ellipse along ``t1`` and ``t2``, m.
    xi, eta, phi : array_like
        Longitudinal, lateral and spin creepages, 1, 1, 1/m.
    mu : float or array_like
        Friction coefficient.
    shear_modulus : float
        Pa.
    c11, c22, c23 : array_like
        Kalker's coefficients for the ellipse.

    Returns
    -------
    F1, F2 : numpy.ndarray
        Forces on the wheel along ``t1`` and ``t2``, N.
    """
    N = np.asarray(normal_force, dtype=float)
    xi, eta, phi = (np.asarray(v, dtype=float) for v in (xi, eta, phi))
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    g = shear_modulus
    s = np.hypot(xi, eta)
    # Spin adds to the lateral creepage at the leading edge when it increases its magnitude.
    eta_c = np.where(np.abs(eta + phi * a) > np.abs(eta), eta + phi * a, eta)
    s_c = np.hypot(xi, eta_c)
    active = (N > 0) & (s_c > 0)
    s_safe = np.where(s > 0, s, 1.0)
    c_jj = np.where(s > 0, np.hypot(c11 * xi / s_safe, c22 * eta / s_safe), c22)
    n_safe = np.where(active, N, 1.0)
    sc_safe = np.where(active, s_c, 1.0)
    eps = np.pi * g * a * b * c_jj * s_c / (4.0 * n_safe * mu)
    f = 2.0 * n_safe * mu / np.pi * (eps / (1.0 + eps * eps) + np.arctan(eps))
    k_s = 1.0 + 6.3 * (1.0 - np.exp(-a / np.where(b > 0, b, 1.0)))
    eps_m = 8.0 / 3.0 * g * b * np.sqrt(a * b) / (n_safe * mu) * c23 * np.abs(eta_c) / k_s
    d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
    k_m = np.abs(eps_m) * (d ** 3 / 3.0 - d * d / 2.0 + 1.0 / 6.0) - np.sqrt((1.0 - d * d) ** 3) / 3.0
    f1 = -f * xi / sc_safe
    f2 = -f * eta / sc_safe + 9.0 / 16.0 * a * n_safe * mu * k_m * k_s * phi / sc_safe
    return np.where(active, f1, 0.0), np.where(active, f2, 0.0)


def fastsim(normal_force, a, b, xi, eta, phi, mu, shear_modulus, c11, c22, c23, nx: int = 100, ny: int = 100):
    """Creep forces by Kalker's simplified theory, algorithm FASTSIM (Kalker 1982), for one contact.

    The flexibilities follow from Kalker's coefficients so that the linear range is Kalker's theory:
    ``L1 = 8a/(3 G c11)``, ``L2 = 8a/(3 G c22)``, ``L3 = pi a sqrt(a/b)/(4 G c23)``; the pressure is FASTSIM's
    parabolic distribution. Arguments as for :func:`polach` (scalars); ``nx``, ``ny`` are the numbers of
    elements along and across the rolling direction.

    Returns
    -------
    F1, F2 : float
        Forces on the wheel along ``t1`` and ``t2``, N.
    """
    if normal_force <= 0:
        return 0.0, 0.0
    g = shear_modulus
    l1 = 8.0 * a / (3.0 * g * c11)
    l2 = 8.0 * a / (3.0 * g * c22)
    l3 = np.pi * a * np.sqrt(a / b) / (4.0 * g * c23)
    y = b * (np.arange(ny) + 0.5) / ny * 2.0 - b        # strip centres
    dy = 2.0 * b / ny
    half = a * np.sqrt(1.0 - (y / b) ** 2)                # half-length of each strip
    dx = 2.0 * half / nx
    px = np.zeros(ny)
    py = np.zeros(ny)
    fx = fy = 0.0
    p0 = 2.0 * normal_force / (np.pi * a * b)
    for i in range(nx):
        # Material enters at the leading edge x = +half and moves backwards by dx per step.
        x_mid = half - (i + 0.5) * dx
        x_end = half - (i + 1) * dx
        px = px - (xi / l1 - phi * y / l3) * dx
        py = py - (eta / l2 + phi * x_mid / l3) * dx
        bound = mu * p0 * np.maximum(1.0 - (x_end / a) ** 2 - (y / b) ** 2, 0.0)
        mag = np.hypot(px, py)
        scale = np.where(mag > bound, bound / np.where(mag > 0, mag, 1.0), 1.0)
        px, py = px * scale, py * scale
        fx += np.sum(px * dx) * dy
        fy += np.sum(py * dx) * dy
    return float(fx), float(fy)
