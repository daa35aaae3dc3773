"""Plain-Python twin of :func:`cosim.master.macro_step.exchange_step`: the test oracle of the compiled master.

The same arithmetic in the same order, element by element in Python floats, through the LTD train's own
Python interface (:meth:`~ltd_core.train.LTDTrain.set_prescribed_motion`, the integrator's packed call); the
tests hold a mixed run stepped by it and by the compiled kernel to the same bits. It takes the arguments of
:func:`~cosim.master.macro_step.exchange_step`, so a test can put it in the kernel's place.
"""
from __future__ import annotations

import math

from cosim.master.macro_step import GAUSS_SEIDEL
from ltd_core.integrator import OK, STATE_VEH_ROWS, WORK_CON_ROWS, advance_packed
from tests.ltd_core.track_interp_numpy import point_and_tangent_np


def push(history, values):
    """Newest last: drop the oldest slot of each wagon's history and append its ``values`` row."""
    for k in range(history.shape[0]):
        rows = history[k].tolist()[1:] + [values[k].tolist()]
        history[k] = rows


def prescribe(mode, extrapolation, index, motion, count, powers, presc):
    h, h3 = float(powers[0]), float(powers[2])
    for k, i in enumerate(index.tolist()):
        (s0, v0, a0), (s1, v1, a1) = motion[k, -2].tolist(), motion[k, -1].tolist()
        if mode == GAUSS_SEIDEL:
            jerk = (6.0 * (v0 + v1) * h - 12.0 * (s1 - s0)) / h3
            presc[:, i] = (s0, v0, (v1 - v0) / h - 0.5 * jerk * h, jerk)
        else:
            presc[:, i] = (s1, v1, a1 if extrapolation >= 1 else 0.0,
                           (a1 - a0) / h if extrapolation >= 2 and count >= 2 else 0.0)


def interface_forces(index, force, ex, ey, s, tables, out):
    """The interface forces from numpy's twin of the track interpolation (``tables`` None: straight)."""
    last = s.shape[0] - 1
    for k, i in enumerate(index.tolist()):
        if tables is not None:
            _, _, tx, ty = (float(a) for a in point_and_tangent_np(tables, float(s[i])))
            norm = math.sqrt(tx * tx + ty * ty)
            tx, ty = tx / norm, ty / norm
        else:
            tx, ty = 1.0, 0.0
        fl = ft = rl = rt = 0.0
        if i > 0:
            f = float(force[i - 1])
            fx, fy = f * float(ex[i - 1]), f * float(ey[i - 1])
            fl, ft = fx * tx + fy * ty, -fx * ty + fy * tx
        if i < last:
            f = -float(force[i])
            fx, fy = f * float(ex[i]), f * float(ey[i])
            rl, rt = fx * tx + fy * ty, -fx * ty + fy * tx
        out[k] = (fl, ft, rl, rt)


def extrapolate_loads(forces, count, extrapolation, powers, loads):
    h, hh = float(powers[0]), float(powers[1])
    order = min(extrapolation, count - 1)
    for k in range(forces.shape[0]):
        y = forces[k].tolist()[-(order + 1):]
        c0 = y[-1]
        if order == 0:
            c1 = c2 = [0.0 * c for c in c0]
        elif order == 1:
            c1, c2 = [(c - b) / h for b, c in zip(y[0], c0)], [0.0 * c for c in c0]
        else:
            c1 = [(3 * c - 4 * b + a) / (2 * h) for a, b, c in zip(*y)]
            c2 = [(c - 2 * b + a) / hh for a, b, c in zip(*y)]
        for comp in range(4):
            loads[k, comp // 2, :, comp % 2] = (c0[comp], c1[comp], c2[comp])


def exchange_step(mode, extrapolation, n_steps, index, motion, motion_in, forces, loads, counts, powers, face,
                  dt, force_limit, *packed):
    """:func:`cosim.master.macro_step.exchange_step` in Python (the LTD core's steps by its own compiled kernel,
    which :mod:`tests.ltd_core.integrator_numpy` checks)."""
    push(motion, motion_in)
    counts[0] = min(counts[0] + 1, motion.shape[1])
    presc, step, sv, wc = packed[-3], packed[24], packed[25], packed[28]
    prescribe(mode, extrapolation, index, motion, int(counts[0]), powers, presc)
    status = advance_packed(dt, n_steps, int(step[0]) * dt, force_limit, *packed)
    if status != OK:
        return status
    planar, ds, x, y, tx, ty = packed[14:20]
    tables = _Tables(ds, x, y, tx, ty) if planar else None
    row = WORK_CON_ROWS.index
    interface_forces(index, wc[row("force")], wc[row("ex")], wc[row("ey")], sv[STATE_VEH_ROWS.index("s")],
                     tables, face)
    push(forces, face)
    counts[1] = min(counts[1] + 1, forces.shape[1])
    extrapolate_loads(forces, int(counts[1]), extrapolation, powers, loads)
    return status


class _Tables:
    """The fields of :class:`ltd_core.track.TrackTables` that :func:`point_and_tangent_np` reads."""

    def __init__(self, ds, x, y, tx, ty):
        self.ds, self.x, self.y, self.tx, self.ty = ds, x, y, tx, ty
