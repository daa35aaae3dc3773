"""Hertz normal contact: the contact ellipse and the penetration-force law of two elastic bodies.

The gap between two bodies near their first point of contact is ``A x**2 + B y**2`` (``x`` rolling
direction, ``y`` lateral in the contact plane); ``A`` and ``B`` are the relative curvatures, half the sums of
the principal curvatures of the two surfaces (1/m, convex positive). For a normal force ``N`` Hertz's theory
gives an elliptical contact with semi-axes ``a`` (along ``x``) and ``b`` (along ``y``) and an approach
(penetration) ``delta``:

    a = a* N^(1/3),   b = b* N^(1/3),   delta = delta* N^(2/3),   so   N = (delta / delta*)^(3/2).

The starred constants depend only on ``A``, ``B`` and the materials, so a contact table stores them and the
time loop evaluates the force law with one power (Johnson, Contact Mechanics, 1985, section 4.2):

    A = (K - E) / e^2 * 3 N / (2 pi E* a_M^3),   B / A = (E / (1 - e^2) - K) / (K - E),
    delta = 3 N K / (2 pi E* a_M),

with ``a_M`` the major semi-axis (along the direction of the smaller relative curvature), ``e`` the
eccentricity, ``K(e)`` and ``E(e)`` the complete elliptic integrals, and ``1/E* = 2 (1 - nu^2) / E`` for
two bodies of the same material.
"""
from __future__ import annotations

import numpy as np
from scipy.special import ellipe, ellipk

from ltd_core.errors import ModelError

#: Steel, as in the Manchester contact benchmark and CONTACT's examples: shear modulus, Pa, and Poisson ratio.
STEEL_SHEAR_MODULUS = 82.0e9
STEEL_POISSON = 0.28


def contact_modulus(shear_modulus: float = STEEL_SHEAR_MODULUS, poisson: float = STEEL_POISSON) -> float:
    """E* of two bodies of the same material, Pa: 1/E* = 2 (1 - nu^2)/E with E = 2 G (1 + nu)."""
    if not shear_modulus > 0:
        raise ModelError(f"shear_modulus: {shear_modulus} Pa is not allowed; it must be > 0")
    if not 0.0 <= poisson < 0.5:
        raise ModelError(f"poisson: {poisson} is not allowed; it must be in [0, 0.5)")
    young = 2.0 * shear_modulus * (1.0 + poisson)
    return young / (2.0 * (1.0 - poisson * poisson))


def _k_minus_e_over_m(m):
    """(K(m) - E(m)) / m, with its series near m = 0 where the difference cancels."""
    m = np.asarray(m, dtype=float)
    small = m < 1e-4
    safe = np.where(small, 0.5, m)
    exact = (ellipk(safe) - ellipe(safe)) / safe
    return np.where(small, 0.25 * np.pi * (1.0 + 0.375 * m), exact)


def curvature_ratio(m):
    """B/A (>= 1) of a Hertz ellipse with eccentricity squared ``m`` (A along its major axis)."""
    m = np.asarray(m, dtype=float)
    small = m < 1e-4
    safe = np.where(small, 0.5, m)
    k, e = ellipk(safe), ellipe(safe)
    exact = (e / (1.0 - safe) - k) / (k - e)
    return np.where(small, (1.0 + 1.125 * m) / (1.0 + 0.375 * m), exact)


def eccentricity_squared(ratio, iterations: int = 80):
    """Invert :func:`curvature_ratio` by bisection (vectorised); ``ratio`` >= 1."""
    ratio = np.asarray(ratio, dtype=float)
    lo = np.zeros(ratio.shape)
    hi = np.full(ratio.shape, 1.0 - 1e-15)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        above = curvature_ratio(mid) > ratio
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return 0.5 * (lo + hi)


def hertz_constants(A, B, e_star: float):
    """Hertz constants of contacts with relative curvatures A (rolling direction) and B (lateral).

    Parameters
    ----------
    A, B : array_like
        Relative curvatures, 1/m, > 0.
    e_star : float
        Contact modulus E*, Pa (:func:`contact_modulus`).

    Returns
    -------
    a_star, b_star, delta_star : numpy.ndarray
        Semi-axes per cube root of the normal force, m/N^(1/3) (``a`` along the rolling direction), and
        approach per normal force to the power 2/3, m/N^(2/3).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if np.any(~(A > 0)) or np.any(~(B > 0)):
        raise ModelError("hertz_constants: the relative curvatures A and B must be > 0 (a convex contact); "
                         f"got A from {np.min(A):.4g} and B from {np.min(B):.4g} 1/m")
    small, large = np.minimum(A, B), np.maximum(A, B)
    m = eccentricity_squared(large / small)
    # Major semi-axis for N = 1 from A_small = 3 (K - E) / (2 pi E* a^3 e^2).
    major = (3.0 * _k_minus_e_over_m(m) / (2.0 * np.pi * e_star * small)) ** (1.0 / 3.0)
    minor = major * np.sqrt(1.0 - m)
    k = ellipk(np.minimum(m, 1.0 - 1e-15))
    delta = 3.0 * k / (2.0 * np.pi * e_star * major)
    a_star = np.where(A <= B, major, minor)
    b_star = np.where(A <= B, minor, major)
    return a_star, b_star, delta


def hertz_stiffness(delta_star):
    """C in N = C delta^(3/2), N/m^(3/2), from the approach constant delta*."""
    return np.asarray(delta_star, dtype=float) ** -1.5


def hertz_force(penetration, stiffness):
    """Normal force of a Hertz contact, N: C max(penetration, 0)^(3/2)."""
    p = np.maximum(np.asarray(penetration, dtype=float), 0.0)
    return stiffness * p * np.sqrt(p)
