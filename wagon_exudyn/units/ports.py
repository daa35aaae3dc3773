"""The ports of a wagon unit: the coupler loads it takes and the carbody motion it gives, without Exudyn.

Pure numpy and numba, so that whatever only exchanges loads and motion with a wagon (the co-simulation
master, a wagon process's proxy, the detailed wagon's compiled step start) imports no solver.

Coupler loads are the forces at the front and rear coupling points over one macro-step, in the track frame
(longitudinal along the track, lateral to the left), as polynomials in the time ``tau`` [s] since the start
of the macro-step: ``F(tau) = c0 + c1 tau + c2 tau^2 / 2`` (the master's extrapolation), coefficients in N,
N/s, N/s^2. A front connection in tension pulls the wagon forward (longitudinal force positive), a rear
connection in tension pulls it back (negative). The form in arrays: (2 ends :data:`FRONT`, :data:`REAR`;
3 coefficients c0, c1, c2; 2 components longitudinal, lateral).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ltd_core.errors import ModelError

#: Index of the front and of the rear end in the arrays of coupler loads and coupling-point velocities.
FRONT, REAR = 0, 1


class CarbodyMotion(NamedTuple):
    """The carbody's motion along the track now: what a wagon unit's ``motion()`` returns."""

    time: float     #: [s]
    s: float        #: arc position of the carbody centre [m]
    v: float        #: speed along the track [m/s]
    a: float        #: acceleration along the track [m/s^2]


def check_motion_buffer(buffer):
    """Refuse a motion output buffer (a unit's ``bind_motion``) that is not float64 of shape (3,)."""
    if not (isinstance(buffer, np.ndarray) and buffer.shape == (3,) and buffer.dtype == np.float64):
        raise ModelError(f"motion output: a buffer of shape {getattr(buffer, 'shape', None)} is not allowed; it "
                         "must be a float64 array of shape (3,) for (s, v, a)")


@njit(cache=True, fastmath=False)
def coupler_power(t, t0, coef, v_front, lat_front, v_rear, lat_rear):
    """Power [W] at time ``t`` [s] of the coupler load polynomials ``coef`` (2 ends, 3 coefficients in
    ``t - t0``, 2 components; the form of :class:`CouplerLoads`) on coupling points moving at (along, across)
    velocities [m/s]."""
    tau = t - t0
    vel = ((v_front, lat_front), (v_rear, lat_rear))
    p = 0.0
    for end in range(2):
        for comp in range(2):
            p += (coef[end, 0, comp] + tau * (coef[end, 1, comp] + 0.5 * tau * coef[end, 2, comp])) * vel[end][comp]
    return p


class CouplerLoads:
    """Coupler forces at the front and rear coupling points over one macro-step, as polynomials in tau."""

    def __init__(self):
        self.t0 = 0.0
        # the polynomials in force, end (front, rear), coefficient (c0, c1, c2), (long, lat); always updated in
        # place, so that a compiled force kernel may hold the array
        self.coef = np.zeros((2, 3, 2))
        self._sums = (0.0, 0.0, 0.0)
        self.input = None                     # the bound input buffer (see bind), or None

    def bind(self, buffer: np.ndarray):
        """Take the next steps' polynomials from ``buffer`` (2, 3, 2), written by the master before each step.

        The buffer is an input port: writing into it is :meth:`set` at the start of the next step, which
        latches it (:meth:`latch`). A master that computes the loads in compiled code writes them there
        without a Python call per wagon and step.
        """
        if not (isinstance(buffer, np.ndarray) and buffer.shape == (2, 3, 2) and buffer.dtype == np.float64):
            raise ModelError(f"coupler loads: an input buffer of shape {getattr(buffer, 'shape', None)} is not "
                             "allowed; it must be a float64 array of shape (2, 3, 2)")
        buffer[...] = self.coef
        self.input = buffer

    def latch(self, t0: float):
        """The bound buffer's polynomials in force from ``t0`` [s] (the start of a step)."""
        c = self.input.ravel().tolist()
        self.coef.flat[:] = c
        self.t0 = t0
        self._sums = (c[0] + c[6], c[2] + c[8], c[4] + c[10])

    def set(self, t0: float, front, rear):
        """The polynomials in force from ``t0`` [s]: up to 3 rows (c0, c1, c2) of (longitudinal, lateral)
        [N, N/s, N/s^2] per end; missing rows are zero."""
        if (type(front) is tuple and type(rear) is tuple and len(front) == 3 == len(rear)
                and all(type(r) is tuple and len(r) == 2 for r in front + rear)):
            # the master's form, every macro-step: three (longitudinal, lateral) rows of floats for each end
            flat = front[0] + front[1] + front[2] + rear[0] + rear[1] + rear[2]
            coef = np.array(flat, float).reshape(2, 3, 2)
            if math.isfinite(sum(flat)) or np.all(np.isfinite(coef)):
                self._take(t0, coef, flat)
                return
        coef = np.zeros((2, 3, 2))
        given = []
        for end, c in ((FRONT, front), (REAR, rear)):
            c = np.asarray(c, float)
            if c.ndim < 2:
                c = c.reshape(1, -1)
            if c.ndim != 2 or c.shape[1] != 2 or c.shape[0] > 3:
                raise ModelError(f"coupler loads: coefficients of shape {c.shape} are not allowed; give up to 3 "
                                 "rows (c0, c1, c2) of (longitudinal, lateral) [N, N/s, N/s^2]")
            coef[end, :c.shape[0]] = c
            given.append(c)
        # Set every macro-step (a hot path): one test of the sum, the test of each element only when it fails.
        flat = coef.ravel().tolist()
        if not math.isfinite(sum(flat)):
            for c in given:
                if not np.all(np.isfinite(c)):
                    raise ModelError(f"coupler loads: non-finite force coefficients {c.tolist()}")
        self._take(t0, coef, flat)

    def _take(self, t0, coef, flat):
        self.t0 = float(t0)
        self.coef[...] = coef
        if self.input is not None:        # the next latch keeps these, as an unbound unit would
            self.input[...] = coef
        # longitudinal sums of both ends per coefficient; flat index = 6 end + 2 coefficient + component
        self._sums = (flat[0] + flat[6], flat[2] + flat[8], flat[4] + flat[10])

    def at(self, t: float) -> np.ndarray:
        """Forces (2 ends, 2 components) [N] at time t [s]."""
        tau = t - self.t0
        c = self.coef
        return c[:, 0] + tau * (c[:, 1] + 0.5 * tau * c[:, 2])

    def power(self, t: float, velocities) -> float:
        """Power [W] of the forces at time t on coupling points moving at ``velocities`` ((front long, lat),
        (rear long, lat)) [m/s]."""
        (vf, lf), (vr, lr) = velocities
        return coupler_power(t, self.t0, self.coef, float(vf), float(lf), float(vr), float(lr))

    def longitudinal_sum(self, t: float) -> float:
        """Sum of the longitudinal forces of both ends [N] at time t [s] (plain floats: a hot path)."""
        tau = t - self.t0
        a, b, c = self._sums
        return a + tau * (b + 0.5 * tau * c)
