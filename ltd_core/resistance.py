"""Running resistances of the reference paper: propulsion (eq. 2), curving (eq. 3) and gradient (eq. 4).

Equation 2 is the modified Davis (AREA) formula in SI units, written with the mass in tonnes and the speed in
km/h as the paper gives it; everything here converts at the boundary so that callers pass SI values.

Per vehicle the three equations reduce to five coefficients, ``c0 + c1 |v| + c2 v^2`` (eq. 2, from
:func:`davis_coefficients`), ``curving_coef |kappa|`` (eq. 3, ``CURVING_N_PER_KG_M`` x mass) and
``gravity_coef G(s)`` (eq. 4, g x mass). :func:`resistance_force` is the one compiled scalar form of the
force they give: the LTD integrator inlines it, the detailed wagon's start of step and the rigid stand-in call
it through :func:`resistance_on_track`. The numpy forms below (:func:`total_resistance` and its parts) compute
the same equations vectorised, from the same coefficients, in the same order of operations.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ltd_core.constants import KMH, TONNE, G
from ltd_core.track_interp import interp_linear

#: Curving resistance per unit mass and curvature: the paper's 6116/R N per tonne = 6.116/R N per kg
#: (0.8 lbf per long ton per degree of curve).
CURVING_N_PER_KG_M = 6.116
#: Where a detailed (multibody) vehicle's curving resistance comes from: "eq3", the formula above as on every
#: other vehicle, on top of its creep forces' drag; "contact", the creep forces alone (see
#: wagon_exudyn.wagon.model.DetailedWagon, the scenario key detailed_wagon.curving_resistance).
CURVING_RESISTANCE_SOURCES = ("eq3", "contact")
#: Speed [m/s] over which the motion-opposing resistances fade in around standstill: ``tanh(v / V_REST)``
#: replaces the sign of v, so a train at rest is not pushed backwards by its own rolling resistance and the
#: integrator sees no discontinuity. At 0.05 m/s (0.18 km/h) it changes forces at running speeds by nothing.
V_REST = 0.05
#: Beyond this speed [m/s] tanh(v / V_REST) is +-1 to the last bit (tanh(20) = 1 - 8e-18 rounds to 1), so
#: the compiled form takes the sign and skips the transcendental.
_V_SIGN = 20.0 * V_REST


def davis_coefficients(mass, axles, resistance_factor):
    """Coefficients ``(c0 [N], c1 [N/(m/s)], c2 [N/(m/s)^2])`` of eq. 2 so that ``F = c0 + c1 v + c2 v^2``.

    Parameters
    ----------
    mass : array_like
        Vehicle mass m_w [kg].
    axles : array_like
        Number of axles; the axle load is m_a = m_w / axles.
    resistance_factor : array_like
        The paper's frontal factor Q (3.2 for the leading locomotive, 1 otherwise).

    Notes
    -----
    ``F_RP = Q m_w (2.943 + 89.2 / m_a + 0.0306 v + 0.122 v^2 / m_w)`` with m in t and v in km/h: the last term
    is an aerodynamic force of the whole vehicle (0.122 Q v^2 N), not a force per tonne.
    """
    m_t = np.asarray(mass, float) / TONNE
    ma_t = m_t / np.asarray(axles, float)
    q = np.asarray(resistance_factor, float)
    c0 = q * m_t * (2.943 + 89.2 / ma_t)
    c1 = q * m_t * 0.0306 * KMH
    c2 = q * 0.122 * KMH**2
    return c0, c1, c2


@njit(cache=True, fastmath=False, inline="always")
def resistance_force(v, curvature, gradient, c0, c1, c2, curving_coef, gravity_coef):
    """Signed running resistance [N] along the track (eqs. 2-4) of one vehicle, compiled.

    Parameters
    ----------
    v : float
        Speed [m/s].
    curvature, gradient : float
        Track curvature [1/m] (signed; eq. 3 takes its magnitude) and gradient [-] (uphill positive) under
        the vehicle.
    c0, c1, c2 : float
        Eq. 2's coefficients [N], [N s/m], [N s^2/m^2] (:func:`davis_coefficients`).
    curving_coef : float
        Eq. 3's ``CURVING_N_PER_KG_M`` x mass [N m] (0 where something else gives the curving resistance).
    gravity_coef : float
        Eq. 4's ``G`` x mass [N].

    Notes
    -----
    Inlined into its compiled callers, whose fast-math flags it takes: under the LTD integrator's
    'contract' the products and sums may fuse, called from Python or from a plain caller they do not.
    """
    av = abs(v)
    opposing = c0 + c1 * av + c2 * av * av + curving_coef * abs(curvature)
    sgn = math.tanh(v / V_REST) if av < _V_SIGN else (1.0 if v > 0.0 else -1.0)
    return -sgn * opposing - gravity_coef * gradient


@njit(cache=True, fastmath=False)
def resistance_on_track(s, v, c0, c1, c2, curving_coef, gravity_coef, ds, curvature, gradient):
    """:func:`resistance_force` at track position ``s`` [m]: curvature and gradient interpolated linearly from
    their tables on the grid s_i = i ``ds`` (``ltd_core.track.TrackTables``; end values held outside)."""
    return resistance_force(v, interp_linear(ds, curvature, s), interp_linear(ds, gradient, s),
                            c0, c1, c2, curving_coef, gravity_coef)


def propulsion_resistance(v, mass, axles, resistance_factor):
    """Propulsion resistance [N] (eq. 2) at speed ``v`` [m/s]: a positive magnitude, opposing the motion."""
    c0, c1, c2 = davis_coefficients(mass, axles, resistance_factor)
    v = np.abs(np.asarray(v, float))
    return c0 + c1 * v + c2 * v * v


def curving_resistance(curvature, mass):
    """Curving resistance [N] (eq. 3, ``m_w 6116 / R`` with m in t) for signed curvature [1/m]: a magnitude."""
    return CURVING_N_PER_KG_M * np.asarray(mass, float) * np.abs(np.asarray(curvature, float))


def gradient_resistance(gradient, mass):
    """Gradient resistance [N] (eq. 4, ``m_w g G(s)``), positive on an up gradient (pushes the vehicle back)."""
    return np.asarray(mass, float) * G * np.asarray(gradient, float)


def total_resistance(v, curvature, gradient, mass, axles, resistance_factor):
    """Signed resistance force along the track [N] (negative when it retards forward motion)."""
    v = np.asarray(v, float)
    opposing = propulsion_resistance(v, mass, axles, resistance_factor) + curving_resistance(curvature, mass)
    return -np.tanh(v / V_REST) * opposing - gradient_resistance(gradient, mass)
