"""Plain-numpy implementation of the LTD equations: the test oracle of :mod:`ltd_core.integrator`.

Written independently of the compiled kernel (whole-array operations, numpy's own interpolation and search),
from the same equations: semi-implicit Euler, stop-type draft gear hysteresis, chord geometry of coupling points
on a planar track, resistances of eqs. 2-4, tabulated traction ``H(v, N)``. Slow; for short test runs only.
"""
from __future__ import annotations

import numpy as np

from ltd_core.resistance import V_REST
from tests.ltd_core.track_interp_numpy import point_and_tangent_np


def _coupling_points(veh, trk, s):
    b1 = point_and_tangent_np(trk, s + veh.half_bogie)
    b2 = point_and_tangent_np(trk, s - veh.half_bogie)
    p1, t1 = np.stack(b1[:2]), np.stack(b1[2:])
    p2, t2 = np.stack(b2[:2]), np.stack(b2[2:])
    mid, dmid = 0.5 * (p1 + p2), 0.5 * (t1 + t2)
    axis, daxis = p1 - p2, t1 - t2
    length = np.linalg.norm(axis, axis=0)
    u = axis / length
    du = (daxis - u * np.sum(u * daxis, axis=0)) / length
    front, dfront = mid + veh.offset * u, dmid + veh.offset * du
    rear, drear = mid - veh.offset * u, dmid - veh.offset * du
    return front, dfront, rear, drear


def connection_kinematics(veh, con, trk, s):
    """Deflection [m] of every connection and its derivatives with respect to the front and rear vehicle's s."""
    if trk.planar:
        front, dfront, rear, drear = _coupling_points(veh, trk, s)
        d = rear[:, :-1] - front[:, 1:]
        dist = np.linalg.norm(d, axis=0)
        e = d / dist
        return dist - con.nominal, np.sum(e * drear[:, :-1], axis=0), -np.sum(e * dfront[:, 1:], axis=0)
    delta = (s[:-1] - veh.offset[:-1]) - (s[1:] + veh.offset[1:]) - con.nominal
    return delta, np.ones_like(delta), -np.ones_like(delta)


def _table(con, which, x):
    out = np.empty_like(x)
    for c in range(x.size):
        lw = con.law[c]
        m = con.tab_n[lw]
        xt, ft = con.tab_x[lw, :m], which[lw, :m]
        i = min(max(np.searchsorted(xt, x[c], side="right") - 1, 0), m - 2)
        out[c] = ft[i] + (ft[i + 1] - ft[i]) / (xt[i + 1] - xt[i]) * (x[c] - xt[i])
    return out


def _traction(loc, v, t):
    out = np.zeros(v.size)
    for j, i in enumerate(loc.index):
        m = loc.traj_n[j]
        level = np.interp(t - loc.delay[j], loc.traj_t[j, :m], loc.traj_level[j, :m])
        table = loc.trac_force[loc.traction[j]]
        speeds = np.arange(table.shape[1]) * loc.trac_dv
        lo = int(np.clip(np.floor(level + 8.0), 0, 15))
        f_lo = np.interp(abs(v[i]), speeds, table[lo])
        f_hi = np.interp(abs(v[i]), speeds, table[lo + 1])
        f = f_lo + (level + 8.0 - lo) * (f_hi - f_lo)
        out[i] = -f if (f < 0 and v[i] < 0) else f
    return out


def _connections(veh, con, trk, st):
    """Deflections, their derivatives, deflection past the slack, elastic and total force at the state ``st``."""
    delta, jf, jr = connection_kinematics(veh, con, trk, st.s)
    x = np.where(delta > con.half_slack, delta - con.half_slack,
                 np.where(delta < -con.half_slack, delta + con.half_slack, 0.0))
    trial = st.f_el + con.k_locked * (x - st.x_prev)
    f_el = np.minimum(np.maximum(trial, _table(con, con.tab_lo, x)), _table(con, con.tab_up, x))
    v = st.v
    force = f_el + np.where(x != 0.0, con.damping * (jf * v[:-1] + jr * v[1:]), 0.0)
    return delta, jf, jr, x, f_el, force


def advance_numpy(dt, n_steps, veh, con, loc, trk, st, presc_t0, presc_s0, presc_v0, presc_a0, presc_j0, energy):
    """Same contract as :func:`ltd_core.integrator.advance` for runs without errors; returns the connection
    force and deflection at the end state and the last step's traction and resistance forces."""
    grid = np.arange(trk.curvature.size) * trk.ds
    s, v = st.s, st.v
    presc = veh.prescribed.astype(bool)
    out = None
    for _ in range(n_steps):
        step = st.step[0]
        t = step * dt
        delta, jf, jr, x, f_el, force = _connections(veh, con, trk, st)
        energy[2] += np.sum(st.f_prev * (delta - st.delta_prev))
        st.f_el[:], st.x_prev[:], st.delta_prev[:], st.f_prev[:] = f_el, x, delta, force
        fc = np.zeros(s.size)
        fc[:-1] -= force * jf
        fc[1:] -= force * jr
        ftrac = _traction(loc, v, t)
        kap = np.abs(np.interp(s, grid, trk.curvature))
        grad = np.interp(s, grid, trk.gradient)
        av = np.abs(v)
        fres = -np.tanh(v / V_REST) * (veh.c0 + veh.c1 * av + veh.c2 * av**2 + veh.curving_coef * kap) \
            - veh.gravity_coef * grad
        tau = (step + 1) * dt - presc_t0
        v_new = np.where(presc, presc_v0 + presc_a0 * tau + 0.5 * presc_j0 * tau * tau,
                         v + dt * (fc + ftrac + fres) / veh.mass)
        s_new = np.where(presc, presc_s0 + tau * (presc_v0 + tau * (0.5 * presc_a0 + tau * presc_j0 / 6.0)),
                         s + dt * v_new)
        vm = dt * 0.5 * (v + v_new)
        energy[0] += np.sum(np.where(presc, 0.0, ftrac * vm))
        energy[1] -= np.sum(np.where(presc, 0.0, fres * vm))
        energy[3] += np.sum(np.where(presc, fc * dt * v, 0.0))
        st.presc_work[:] += np.where(presc, fc * dt * v, 0.0)
        s[:], v[:] = s_new, v_new
        st.step[0] = step + 1
        out = (ftrac, fres)
    # connection forces at the end state, without committing it
    delta, _, _, _, _, force = _connections(veh, con, trk, st)
    return (force, delta) + out
