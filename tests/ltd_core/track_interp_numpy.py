"""Numpy twins of the compiled track lookups of :mod:`ltd_core.track_interp` (the same operations, vectorised
over s), the tests' oracle."""
import numpy as np


def _cell_np(inv_ds, n_points, s):
    q = s * inv_ds
    i = np.trunc(q).astype(np.int64)
    i = np.maximum(np.minimum(i, n_points - 2), 0)
    return i, q - i


def point_and_tangent_np(tables, s):
    """Vectorised twin of :func:`point_and_tangent`: (px, py, dpx, dpy) arrays for positions ``s`` [m]."""
    ds = tables.ds
    s = np.asarray(s, dtype=float)
    i, t = _cell_np(1.0 / ds, tables.x.shape[0], s)
    u = 1.0 - t
    h01 = t * t * (3.0 - 2.0 * t)
    g0 = ds * t * u * u
    g1 = -ds * t * t * u
    d01 = 6.0 * t * u * (1.0 / ds)
    e0 = (3.0 * t - 1.0) * (t - 1.0)
    e1 = t * (3.0 * t - 2.0)
    out = []
    for p, m in ((tables.x, tables.tx), (tables.y, tables.ty)):
        p0 = p[i]
        d = p[i + 1] - p0
        m0 = m[i]
        m1 = m[i + 1]
        out.append((p0 + h01 * d + (g0 * m0 + g1 * m1), d01 * d + (e0 * m0 + e1 * m1)))
    (px, dpx), (py, dpy) = out
    return px, py, dpx, dpy


def interp_linear_np(ds, values, s):
    """Vectorised twin of :func:`interp_linear`."""
    s = np.asarray(s, dtype=float)
    i, t = _cell_np(1.0 / ds, values.shape[0], s)
    t = np.clip(t, 0.0, 1.0)
    v0 = values[i]
    return v0 + t * (values[i + 1] - v0)


def step_lookup_np(sl_s, sl_v, s):
    """Vectorised twin of :func:`step_lookup`."""
    s = np.asarray(s, dtype=float)
    k = np.maximum(np.searchsorted(sl_s, s, side="right") - 1, 0)
    at_step = (k > 0) & (s == sl_s[k])
    return np.where(at_step, np.minimum(sl_v[k], sl_v[np.maximum(k - 1, 0)]), sl_v[k])
