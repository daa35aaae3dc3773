"""Equivalent conicity of a wheelset from its rolling radius difference (EN 15302 / UIC 519).

Two of the standard's ways of turning ``Delta r(y)`` into an equivalent conicity for an amplitude ``y_hat``:

- ``"regression"``: the wheelset moves sinusoidally, ``y = y_hat sin(wt)``; ``Delta r`` sampled at equal time
  steps over a period is fitted by least squares with a straight line (slope and offset); the equivalent
  conicity is half the slope (a cone of half-angle ``gamma`` has ``Delta r = 2 gamma y``).
- ``"integration"``: Klingel's kinematic equation ``y'' = -Delta r(y) / (2 e0 r0)`` (``'`` = d/dx along the
  track) is integrated from ``y = y_hat``; the wavelength ``lambda`` of the resulting oscillation gives
  ``gamma_e = e0 r0 (2 pi / lambda)^2``, which equals ``gamma`` for a cone.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ltd_core.errors import ModelError

_SAMPLES = 4000   # equal-time samples per period for the regression


def equivalent_conicity(y, delta_r, amplitude, r0: float = 0.46, half_contact_distance: float = 0.75,
                        method: str = "regression"):
    """Equivalent conicity of ``Delta r(y)`` for one or more amplitudes.

    Parameters
    ----------
    y, delta_r : array_like
        Lateral displacements (m, increasing) and rolling radius differences ``r_left - r_right`` (m);
        interpolated linearly.
    amplitude : float or array_like
        Amplitudes ``y_hat`` of the lateral motion, m, within the range of ``y``.
    r0 : float
        Nominal rolling radius, m (integration method).
    half_contact_distance : float
        ``e0``, half the distance between the contact points, m (integration method).
    method : {"regression", "integration"}

    Returns
    -------
    float or numpy.ndarray
        Equivalent conicity, 1.
    """
    y = np.asarray(y, dtype=float)
    delta_r = np.asarray(delta_r, dtype=float)
    amps = np.atleast_1d(np.asarray(amplitude, dtype=float))
    if np.any(~(amps > 0)) or np.any(amps > min(-y[0], y[-1])):
        raise ModelError(f"equivalent_conicity.amplitude: {amps} m is not allowed; amplitudes must be > 0 and "
                         f"within the tabulated range +-{min(-y[0], y[-1]):.4g} m")
    if method == "regression":
        phase = 2.0 * np.pi * (np.arange(_SAMPLES) + 0.5) / _SAMPLES
        out = []
        for a in amps:
            ys = a * np.sin(phase)
            slope = np.polyfit(ys, np.interp(ys, y, delta_r), 1)[0]
            out.append(0.5 * slope)
    elif method == "integration":
        out = [_integrated(y, delta_r, a, r0, half_contact_distance) for a in amps]
    else:
        raise ModelError(f"equivalent_conicity.method: '{method}' is not allowed; use 'regression' or "
                         f"'integration'")
    out = np.asarray(out)
    return float(out[0]) if np.ndim(amplitude) == 0 else out


def _integrated(y, delta_r, amplitude, r0, e0) -> float:
    """gamma_e from the wavelength of Klingel's kinematic oscillation started at y = amplitude, y' = 0."""
    def rhs(_, s):
        return [s[1], -np.interp(s[0], y, delta_r) / (2.0 * e0 * r0)]

    def crossing_down(_, s):        # y' = 0 with y < 0: half a period
        return s[1]
    crossing_down.terminal = True
    crossing_down.direction = 1.0
    # A guess of the wavelength from the local slope bounds the integration length.
    slope = max(np.interp(amplitude, y, delta_r) / amplitude, 1e-4)
    x_end = 20.0 * 2.0 * np.pi * np.sqrt(e0 * r0 / (0.5 * slope))
    sol = solve_ivp(rhs, (0.0, x_end), [amplitude, 0.0], events=crossing_down, rtol=1e-10, atol=1e-13,
                    max_step=x_end / 2000.0)
    if sol.t_events[0].size == 0:
        raise ModelError(f"equivalent_conicity: no kinematic oscillation at amplitude {amplitude} m "
                         f"(Delta r does not restore the wheelset)")
    wavelength = 2.0 * sol.t_events[0][0]
    return float(e0 * r0 * (2.0 * np.pi / wavelength) ** 2)
