"""Numpy twins of the compiled wedge kernels of :mod:`wagon_exudyn.wedges.equivalent`: the same laws written
independently, vectorised over arrays, as the tests' oracle."""
import numpy as np

from wagon_exudyn.wedges.equivalent import (I_CC, I_CCS, I_CE, I_CES, I_EPS, I_F0, I_KB, I_KS, I_KY, I_MU1,
                                            I_MU1S, I_N, I_TAN, I_VEPS, I_W)


def _push_numpy(z, p):
    n, ks = p[I_N], p[I_KS]
    fs = p[I_F0] - ks * z
    seated = fs > 0.0
    pushing = seated & (fs - p[I_W] > 0.0)
    spring = np.where(seated, n * fs, 0.0)
    dspring = np.where(seated, -n * ks, 0.0)
    push = np.where(pushing, n * (fs - p[I_W]), 0.0)
    dpush = np.where(pushing, -n * ks, 0.0)
    return spring, dspring, push, dpush


def _friction_ep_numpy(z, anchor, slip, p):
    z, anchor, slip = np.broadcast_arrays(np.asarray(z, float), np.asarray(anchor, float), np.asarray(slip, float))
    spring, dspring, push, dpush = _push_numpy(z, p)
    cc = np.where(slip > 0.5, p[I_CC], p[I_CCS])
    ce = np.where(slip < -0.5, p[I_CE], p[I_CES])
    hi, lo = cc * push, -ce * push
    dhi, dlo = cc * dpush, -ce * dpush
    capped = 4.0 * p[I_EPS] > hi - lo
    e = np.where(capped, 0.25 * (hi - lo), p[I_EPS])
    de = np.where(capped, 0.25 * (dhi - dlo), 0.0)
    kb = p[I_KB]
    f = -kb * (z - anchor)
    val, d_f, d_lo, d_hi, d_e = _smooth_clip_numpy(f, lo, hi, e)
    dval = -kb * d_f + d_lo * dlo + d_hi * dhi + d_e * de
    return val, dval, f, lo, hi, spring, dspring


def _smooth_clip_numpy(f, lo, hi, e):
    """Numpy twin of ``_smooth_clip``: (value, d/df, d/dlo, d/dhi, d/de)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        es = np.where(e > 0.0, e, 1.0)  # safe divisor; e == 0 rows take the sharp branches below
        a = f - lo + e
        b = hi + e - f
        sharp = e <= 0.0
        below = np.where(sharp, f <= lo, f <= lo - e)
        above = np.where(sharp, f >= hi, f >= hi + e)
        low_blend = ~sharp & ~below & (f < lo + e)
        high_blend = ~sharp & ~above & ~low_blend & (f > hi - e)
        val = np.select([below, above, low_blend, high_blend],
                        [lo, hi, lo + a * a / (4 * es), hi - b * b / (4 * es)], f)
        d_f = np.select([below, above, low_blend, high_blend], [0.0, 0.0, a / (2 * es), b / (2 * es)], 1.0)
        d_lo = np.select([below, low_blend], [1.0, 1.0 - a / (2 * es)], 0.0)
        d_hi = np.select([above, high_blend], [1.0, 1.0 - b / (2 * es)], 0.0)
        d_e = np.select([low_blend, high_blend],
                        [a / (2 * es) - (a / (2 * es)) ** 2, -b / (2 * es) + (b / (2 * es)) ** 2], 0.0)
    return val, d_f, d_lo, d_hi, d_e


def elastoplastic_force_numpy(z, v, anchor, slip, p):
    """Numpy twin of :func:`elastoplastic_force` (arrays broadcast)."""
    ff, dff, _, _, _, spring, dspring = _friction_ep_numpy(z, anchor, slip, p)
    return spring + ff, dspring + dff, np.zeros_like(ff)


def elastoplastic_friction_numpy(z, v, anchor, slip, p):
    """Numpy twin of :func:`elastoplastic_friction`."""
    ff, dff, _, _, _, _, _ = _friction_ep_numpy(z, anchor, slip, p)
    return ff, dff, np.zeros_like(ff)


def elastoplastic_update_numpy(z, anchor, slip, p):
    """Numpy twin of :func:`elastoplastic_update`."""
    _, _, f, lo, hi, _, _ = _friction_ep_numpy(z, anchor, slip, p)
    z = np.broadcast_to(np.asarray(z, float), f.shape)
    anchor = np.broadcast_to(np.asarray(anchor, float), f.shape)
    new_anchor = np.where(f >= hi, z + hi / p[I_KB], np.where(f <= lo, z + lo / p[I_KB], anchor))
    new_slip = np.where(f >= hi, 1.0, np.where(f <= lo, -1.0, 0.0))
    return new_anchor, new_slip


def _column_normal_numpy(push, dpush, ff, dff, p):
    n1 = (push + ff) / p[I_TAN]
    pos = n1 > 0.0
    return np.where(pos, n1, 0.0), np.where(pos, (dpush + dff) / p[I_TAN], 0.0)


def _lateral_ep_numpy(y, z, anchor_y, slip_y, anchor, slip, p):
    y, z, anchor_y, slip_y, anchor, slip = np.broadcast_arrays(*(np.asarray(a, float) for a in
                                                                (y, z, anchor_y, slip_y, anchor, slip)))
    ff, dff, _, _, _, _, _ = _friction_ep_numpy(z, anchor, slip, p)
    _, _, push, dpush = _push_numpy(z, p)
    n1, dn1 = _column_normal_numpy(push, dpush, ff, dff, p)
    c = np.where(np.abs(slip_y) > 0.5, p[I_MU1], p[I_MU1S])
    lim, dlim = c * n1, c * dn1
    capped = 2.0 * p[I_EPS] > lim
    e = np.where(capped, 0.5 * lim, p[I_EPS])
    de = np.where(capped, 0.5 * dlim, 0.0)
    trial = -p[I_KY] * (y - anchor_y)
    val, d_f, d_lo, d_hi, d_e = _smooth_clip_numpy(trial, -lim, lim, e)
    return val, -p[I_KY] * d_f, (d_hi - d_lo) * dlim + d_e * de, trial, lim


def lateral_friction_numpy(y, z, anchor_y, slip_y, anchor, slip, p):
    """Numpy twin of :func:`lateral_friction`."""
    return _lateral_ep_numpy(y, z, anchor_y, slip_y, anchor, slip, p)[:3]


def lateral_update_numpy(y, z, anchor_y, slip_y, anchor, slip, p):
    """Numpy twin of :func:`lateral_update`."""
    _, _, _, trial, lim = _lateral_ep_numpy(y, z, anchor_y, slip_y, anchor, slip, p)
    y = np.broadcast_to(np.asarray(y, float), trial.shape)
    anchor_y = np.broadcast_to(np.asarray(anchor_y, float), trial.shape)
    new_anchor = np.where(trial >= lim, y + lim / p[I_KY], np.where(trial <= -lim, y - lim / p[I_KY], anchor_y))
    return new_anchor, np.where(trial >= lim, 1.0, np.where(trial <= -lim, -1.0, 0.0))


def regularised_lateral_friction_numpy(z, v, vy, p):
    """Numpy twin of :func:`regularised_lateral_friction`."""
    z, v, vy = np.broadcast_arrays(np.asarray(z, float), np.asarray(v, float), np.asarray(vy, float))
    _, _, push, dpush = _push_numpy(z, p)
    ff, dff, _ = regularised_friction_numpy(z, v, p)
    n1, dn1 = _column_normal_numpy(push, dpush, ff, dff, p)
    g = np.tanh(vy / p[I_VEPS])
    mu = p[I_MU1]
    return -mu * n1 * g, -mu * dn1 * g, -mu * n1 * (1.0 - g * g) / p[I_VEPS]


def regularised_friction_numpy(z, v, p):
    """Numpy twin of :func:`regularised_friction`."""
    z, v = np.broadcast_arrays(np.asarray(z, float), np.asarray(v, float))
    spring, dspring, push, dpush = _push_numpy(z, p)
    cc, ce, ve = p[I_CC], p[I_CE], p[I_VEPS]
    g = np.tanh(v / ve)
    # F_f = -P (cc (g - g^2)/2 + ce (g + g^2)/2), written by direction: cc weights motion down (g < 0).
    shape = 0.5 * cc * (g - g * g) + 0.5 * ce * (g + g * g)
    dshape = (1.0 - g * g) / ve * (0.5 * cc * (1.0 - 2.0 * g) + 0.5 * ce * (1.0 + 2.0 * g))
    return -push * shape, -dpush * shape, -push * dshape


def regularised_force_numpy(z, v, p):
    """Numpy twin of :func:`regularised_force`."""
    z, v = np.broadcast_arrays(np.asarray(z, float), np.asarray(v, float))
    spring, dspring, _, _ = _push_numpy(z, p)
    ff, dff, dffv = regularised_friction_numpy(z, v, p)
    return spring + ff, dspring + dff, dffv


def elastoplastic_history_numpy(z, p, anchor, slip):
    """Numpy twin of :func:`elastoplastic_history`."""
    out = np.empty(len(z))
    for k, zk in enumerate(np.asarray(z, float)):
        f, _, _ = elastoplastic_force_numpy(zk, 0.0, anchor, slip, p)
        out[k] = f
        anchor, slip = elastoplastic_update_numpy(zk, anchor, slip, p)
    return out
