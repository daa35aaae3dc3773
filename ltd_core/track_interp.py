"""Compiled interpolation of :class:`ltd_core.track.TrackTables` for the LTD integrator.

The integrator evaluates the coupling points of every vehicle at every time step, so these are scalar numba
functions that read the table arrays directly: no allocation, no Python objects, the cell found by one
multiplication on the uniform grid (a binary search only for the few speed-limit steps). Each has a vectorised
numpy twin with the same operations in the same order, the tests' oracle (tests/ltd_core/track_interp_numpy.py).

Centre line: cubic Hermite interpolation on the cell [s_i, s_i + ds] from the point values and the unit tangents
(the exact derivative of the centre line with respect to arc length). In a cell without a section joint the
error is at most ds**4/384 times |d4p/ds4|, which is 1/R**3 on an arc (3.3e-10 m for R = 200 m, ds = 1 m) and
about 3*kappa*dkappa/ds on a clothoid (6.4e-9 m on the 30 m clothoid to R = 200 m). A joint inside a cell (off
the grid) costs more, measured at ds = 1 m: 7e-7 m at the ends of that clothoid, 6e-5 m where a straight meets
an R = 200 m arc without transition. Table 1's joints lie on whole metres, hence on a 1 m grid.
"""
from __future__ import annotations

# Every kernel here states fastmath=False: numba compiles a callee first reached from a caller with the
# caller's fastmath flags (measured on numba 0.68: a*b - c fused under a 'contract' caller), so without it the
# rounding would depend on which caller compiled it first.

from numba import njit

__all__ = ["point_and_tangent", "interp_linear", "step_lookup"]


@njit(cache=True, nogil=True, fastmath=False)
def _cell(inv_ds, n_points, s):
    """Cell index i (clamped to 0..n_points-2) and local coordinate t = s/ds - i (outside [0, 1] beyond the ends)."""
    q = s * inv_ds
    # int() truncates towards zero: for s < 0 it gives cell 0, as the clamp would. No array is touched under a
    # branch here, so numba adds no reference counting at the inlined call.
    i = int(q)
    if i > n_points - 2:
        i = n_points - 2
    if i < 0:
        i = 0
    return i, q - i


@njit(cache=True, nogil=True, fastmath=False)
def point_and_tangent(ds, x, y, tx, ty, s):
    """Centre-line point and its derivative d/ds at arc length ``s`` [m].

    Parameters
    ----------
    ds : float
        Grid step [m] of the tables.
    x, y, tx, ty : 1-d float64 arrays (at least 2 points)
        Centre line [m] and unit tangent [-] at s_i = i*ds.
    s : float
        Position [m]; outside the table the end cell is extrapolated (the caller checks the range).

    Returns
    -------
    px, py : float
        Interpolated point [m].
    dpx, dpy : float
        Exact derivative [-] of the same interpolant with respect to s.
    """
    # Multiply by the reciprocal: inside the integrator's loop 1/ds is hoisted, a division per call is not.
    inv_ds = 1.0 / ds
    i, t = _cell(inv_ds, x.shape[0], s)
    u = 1.0 - t
    # Hermite basis written around the left point: p = p0 + h01*(p1 - p0) + ds*(h10*m0 + h11*m1).
    h01 = t * t * (3.0 - 2.0 * t)
    g0 = ds * t * u * u          # ds*h10
    g1 = -ds * t * t * u         # ds*h11
    d01 = 6.0 * t * u * inv_ds   # dh01/ds
    e0 = (3.0 * t - 1.0) * (t - 1.0)   # d(ds*h10)/ds
    e1 = t * (3.0 * t - 2.0)           # d(ds*h11)/ds
    x0 = x[i]
    y0 = y[i]
    dx = x[i + 1] - x0
    dy = y[i + 1] - y0
    tx0 = tx[i]
    tx1 = tx[i + 1]
    ty0 = ty[i]
    ty1 = ty[i + 1]
    px = x0 + h01 * dx + (g0 * tx0 + g1 * tx1)
    py = y0 + h01 * dy + (g0 * ty0 + g1 * ty1)
    dpx = d01 * dx + (e0 * tx0 + e1 * tx1)
    dpy = d01 * dy + (e0 * ty0 + e1 * ty1)
    return px, py, dpx, dpy


@njit(cache=True, nogil=True, fastmath=False)
def interp_linear(ds, values, s):
    """Linear interpolation of ``values`` on the grid s_i = i*ds at ``s`` [m]; end values held outside."""
    i, t = _cell(1.0 / ds, values.shape[0], s)
    if t < 0.0:
        t = 0.0
    if t > 1.0:
        t = 1.0
    v0 = values[i]
    return v0 + t * (values[i + 1] - v0)


@njit(cache=True, nogil=True, fastmath=False)
def step_lookup(sl_s, sl_v, s):
    """Piecewise-constant lookup: sl_v[k] on [sl_s[k], sl_s[k+1]); at a step the lower of the two values.

    Before sl_s[0] the first value and beyond the last step the last value hold.
    """
    # Branch-free binary search for the last k with sl_s[k] <= s (k = 0 before the first step). Written with
    # arithmetic instead of if/else on array reads: with branches numba keeps reference counting of the
    # arrays at every inlined call, which costs ten times the search itself.
    k = 0
    size = sl_s.shape[0]
    while size > 1:
        half = size >> 1
        k += half * (sl_s[k + half] <= s)
        size -= half
    v = sl_v[k]
    w = sl_v[max(k - 1, 0)]
    at_step = (k > 0) & (s == sl_s[k])
    return min(v, w) if at_step else v
