"""The master's macro-step in compiled code (numba): prescription, LTD step, interface forces, extrapolation.

:func:`exchange_step` does all of the master's arithmetic of a macro-step in one call of compiled code, on
arrays the master keeps (the wagon units' inputs among them, see
:meth:`cosim.unit.WagonUnit.bind_coupler_loads`), so that the Python of a macro-step is the units'
steps alone (docs/design.md, "Master macro-step"):

1. the newest carbody motion of every detailed wagon joins its history;
2. the prescribed motion of the detailed vehicles in the LTD core: the cubic Hermite between the macro-step's
   start and end states (Gauss-Seidel: the wagons have stepped), or the motion extrapolated from the history
   (Jacobi: the wagons step meanwhile);
3. the LTD core's steps over the macro-step (:func:`ltd_core.integrator.advance`, unchanged, inlined);
4. the connection forces on every detailed wagon at the end state, in its track frame, join the force history;
5. the coupler-load polynomials of the next macro-step, extrapolated from the force history, written into the
   wagons' input buffers.

:mod:`tests.cosim.master.master_reference` computes the same in plain Python; the tests hold the two to the same
bits.

Arrays (``n_w`` detailed wagons, in the master's order)
-------------------------------------------------------
``index`` (n_w,) int64
    Vehicle indices in the train.
``motion`` (n_w, 3, 3)
    History of the carbody's (s, v, a) [m, m/s, m/s^2] at macro-step boundaries, oldest first; the newest
    ``counts[0]`` of the 3 slots hold values.
``motion_in`` (n_w, 3)
    The motion read from the wagons, joined to the history at the start of the call.
``forces`` (n_w, 3, 4)
    History of the interface forces (front longitudinal, front lateral, rear longitudinal, rear lateral) [N]
    in each wagon's track frame, oldest first; the newest ``counts[1]`` slots hold values.
``loads`` (n_w, 2, 3, 2)
    Out: per wagon, end (front, rear), coefficient (c0 [N], c1 [N/s], c2 [N/s^2]), component (long, lat).
``counts`` (2,) int64
    Filled slots of ``motion`` and ``forces``.
``powers`` (3,) float64
    ``h``, ``h**2`` and ``h**3`` as Python computes them (``**`` in numba multiplies, which may round
    differently in the last bit).
"""
from __future__ import annotations

import math

from numba import njit

from ltd_core.integrator import OK, STATE_VEH_ROWS, WORK_CON_ROWS, advance, model_tuples, state_tuples
from ltd_core.track_interp import point_and_tangent

GAUSS_SEIDEL, JACOBI = 0, 1
# rows of the LTD train's packed arrays read here
_S = STATE_VEH_ROWS.index("s")
_FORCE, _EX, _EY = (WORK_CON_ROWS.index(r) for r in ("force", "ex", "ey"))


@njit(cache=True, fastmath=False)
def push(history, values):
    """Shift every wagon's history one slot towards the oldest and put its ``values`` row in the newest."""
    depth = history.shape[1]
    for k in range(history.shape[0]):
        for j in range(depth - 1):
            for c in range(history.shape[2]):
                history[k, j, c] = history[k, j + 1, c]
        for c in range(history.shape[2]):
            history[k, depth - 1, c] = values[k, c]


@njit(cache=True, fastmath=False)
def prescribe(mode, extrapolation, index, motion, count, powers, presc):
    """Prescribed motion (rows s0, v0, a0, j0 of ``presc``) of the detailed vehicles over the macro-step."""
    h, h3 = powers[0], powers[2]
    last = motion.shape[1] - 1
    for k in range(index.shape[0]):
        i = index[k]
        s1, v1, a1 = motion[k, last, 0], motion[k, last, 1], motion[k, last, 2]
        if mode == GAUSS_SEIDEL:          # Hermite between the start (previous slot) and the end (newest)
            s0, v0 = motion[k, last - 1, 0], motion[k, last - 1, 1]
            jerk = (6.0 * (v0 + v1) * h - 12.0 * (s1 - s0)) / h3
            presc[0, i] = s0
            presc[1, i] = v0
            presc[2, i] = (v1 - v0) / h - 0.5 * jerk * h
            presc[3, i] = jerk
        else:                             # extrapolated from the newest state (never a held position)
            presc[0, i] = s1
            presc[1, i] = v1
            presc[2, i] = a1 if extrapolation >= 1 else 0.0
            presc[3, i] = (a1 - motion[k, last - 1, 2]) / h if extrapolation >= 2 and count >= 2 else 0.0


@njit(cache=True, fastmath=False)
def interface_forces(index, force, ex, ey, s, planar, ds, x, y, tx, ty, out):
    """Connection forces on each detailed wagon in its track frame: ``out[k]`` = (front longitudinal, front
    lateral, rear longitudinal, rear lateral) [N], from the connection forces and directions at the state."""
    last = s.shape[0] - 1
    for k in range(index.shape[0]):
        i = index[k]
        if planar:      # track tangent at the wagon's centre (unit; the Hermite derivative is ~unit)
            _, _, ux, uy = point_and_tangent(ds, x, y, tx, ty, s[i])
            norm = math.sqrt(ux * ux + uy * uy)
            ux, uy = ux / norm, uy / norm
        else:
            ux, uy = 1.0, 0.0
        fl = ft = rl = rt = 0.0
        if i > 0:        # connection i-1: tension pulls vehicle i along +direction
            f = force[i - 1]
            fx, fy = f * ex[i - 1], f * ey[i - 1]
            fl, ft = fx * ux + fy * uy, -fx * uy + fy * ux
        if i < last:     # connection i: tension pulls vehicle i along -direction
            f = -force[i]
            fx, fy = f * ex[i], f * ey[i]
            rl, rt = fx * ux + fy * uy, -fx * uy + fy * ux
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = fl, ft, rl, rt


@njit(cache=True, fastmath=False)
def extrapolate_loads(forces, count, extrapolation, powers, loads):
    """Load polynomials (c0, c1, c2) of the next macro-step from the newest ``extrapolation + 1`` values of the
    force history (as many as it holds): constant, linear (backward difference) or quadratic (the parabola
    through the last three)."""
    h, hh = powers[0], powers[1]
    last = forces.shape[1] - 1
    k_order = min(extrapolation, count - 1)
    h2 = 2 * h
    for k in range(forces.shape[0]):
        for comp in range(4):
            end, lat = comp // 2, comp % 2
            c = forces[k, last, comp]
            if k_order == 0:
                c1, c2 = 0.0 * c, 0.0 * c
            elif k_order == 1:
                b = forces[k, last - 1, comp]
                c1, c2 = (c - b) / h, 0.0 * c
            else:
                b, a = forces[k, last - 1, comp], forces[k, last - 2, comp]
                c1, c2 = (3 * c - 4 * b + a) / h2, (c - 2 * b + a) / hh
            loads[k, end, 0, lat] = c
            loads[k, end, 1, lat] = c1
            loads[k, end, 2, lat] = c2


@njit(cache=True, fastmath=False)
def start_time(step, dt):
    """The LTD core's time [s] at its current step (as :attr:`ltd_core.train.LTDTrain.time`), compiled
    without contraction: inside the kernel a fused multiply-add would round the prescription's time otherwise."""
    return step[0] * dt


# The LTD kernel (ltd_core.integrator.advance) is inlined here, which saves the call of advance_packed and the
# unpacking of its arrays every macro-step. Inlined code is compiled with this function's flags, so these are
# advance's ('contract'); the master's own arithmetic is in the functions above, which state fastmath=False
# (see ltd_core.track_interp).
@njit(cache=True, fastmath={"contract"})
def exchange_step(mode, extrapolation, n_steps, index, motion, motion_in, forces, loads, counts, powers, face,
                  dt, force_limit, vf, prescribed, cf, law, tab_n, tabs, l_index, l_delay, l_type, traj_n, traj_t,
                  traj_level, trac_dv, trac_force, planar, ds, x, y, tx, ty, curvature, gradient, s_min, s_max,
                  step, sv, sc, wv, wc, cell, end_ok, presc, energy, info):
    """One macro-step of the master's arithmetic (see the module docstring); the arguments after
    ``force_limit`` are the LTD train's packed arrays (:meth:`ltd_core.train.LTDTrain.packed_arrays`).

    ``face`` (n_w, 4) is scratch for the interface forces. Returns the LTD kernel's status; on a status other
    than OK the histories and loads are left as they were after the prescription.
    """
    push(motion, motion_in)
    counts[0] = min(counts[0] + 1, motion.shape[1])
    prescribe(mode, extrapolation, index, motion, counts[0], powers, presc)
    veh, con, loc, trk = model_tuples(vf, prescribed, cf, law, tab_n, tabs, l_index, l_delay, l_type, traj_n,
                                      traj_t, traj_level, trac_dv, trac_force, planar, ds, x, y, tx, ty, curvature,
                                      gradient, s_min, s_max)
    st, w = state_tuples(step, sv, sc, wv, wc, cell, end_ok)
    status = advance(dt, n_steps, veh, con, loc, trk, st, w, start_time(step, dt), presc[0], presc[1], presc[2],
                     presc[3], energy, force_limit, info)
    if status != OK:
        return status
    # the end state's connection forces and directions (the kernel's final pass)
    interface_forces(index, wc[_FORCE], wc[_EX], wc[_EY], sv[_S], planar, ds, x, y, tx, ty, face)
    push(forces, face)
    counts[1] = min(counts[1] + 1, forces.shape[1])
    extrapolate_loads(forces, counts[1], extrapolation, powers, loads)
    return status
