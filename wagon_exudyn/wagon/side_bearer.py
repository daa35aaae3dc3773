"""Constant-contact side bearer: a preloaded spring between bolster and carbody that goes solid.

Each bogie carries two bearers on its bolster, at ``+-side_bearer_half_spacing`` from the centre plate. A
bearer's force on the carbody (up along the bolster's normal, N) as a function of its compression ``d`` [m]
from the set-up height (positive compresses)::

    F = 0                                  d < -d0           (lifted off the wear plate)
    F = k (d + d0)                         -d0 <= d <= travel,   d0 = preload / k
    F = k (travel + d0) + k_stop (d - travel)    d > travel   (solid: the cage on the wear plate)

It limits the carbody's roll on the bolster (the centre bowl rocks freely): with the stop a loaded carbody
rolls at most about ``travel / half_spacing`` (25 mrad) on its bogies.
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def side_bearer_force(d, k, preload, travel, k_stop):
    """Force [N] of one bearer at compression ``d`` [m] (see the module docstring)."""
    d0 = preload / k
    if d < -d0:
        return 0.0
    if d <= travel:
        return k * (d + d0)
    return k * (travel + d0) + k_stop * (d - travel)
