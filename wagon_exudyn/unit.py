"""The co-simulation interface of a wagon modelled in Exudyn (the detailed wagon and its rigid stand-in).

Lifecycle (as an FMI co-simulation unit): construct (set up), :meth:`WagonUnit.initialize`, then per
macro-step :meth:`set_coupler_loads`, :meth:`do_step` and :meth:`motion` (the carbody's motion, all the master
needs per macro-step, cheap); :meth:`outputs` reads all results (wheel forces, energies: at output instants) and
:meth:`get_state`/:meth:`set_state` save and restore; :meth:`close` ends the solve.

Inputs are the coupler forces at the wagon's front and rear coupling points, in the track frame
(longitudinal along the track, lateral to the left), as polynomials in the time ``tau`` since the start of the
macro-step: ``F(tau) = c0 + c1 tau + c2 tau^2 / 2`` (the master's extrapolation). A force of a front
connection in tension is positive longitudinally (it pulls the wagon forward), that of a rear connection in
tension negative. Outputs include the carbody's position ``s`` along the track, its speed ``v`` and
acceleration ``a``, and the work done on the wagon by the coupler forces (for the interface energy check).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ltd_core.errors import ModelError

FRONT, REAR = 0, 1


class CarbodyMotion(NamedTuple):
    """The carbody's motion along the track now, as :meth:`WagonUnit.motion` returns it."""

    time: float     #: [s]
    s: float        #: arc position of the carbody centre [m]
    v: float        #: speed along the track [m/s]
    a: float        #: acceleration along the track [m/s^2]


class CouplerLoads:
    """Coupler forces at the front and rear coupling points over one macro-step, as polynomials in tau."""

    def __init__(self):
        self.t0 = 0.0
        self.coef = np.zeros((2, 3, 2))       # end (front, rear), coefficient (c0, c1, c2), (long, lat)
        self._sums = (0.0, 0.0, 0.0)

    def set(self, t0: float, front, rear):
        if (type(front) is tuple and type(rear) is tuple and len(front) == 3 == len(rear)
                and all(type(r) is tuple and len(r) == 2 for r in front + rear)):
            # the master's form, every macro-step: three (longitudinal, lateral) rows of floats for each end
            flat = front[0] + front[1] + front[2] + rear[0] + rear[1] + rear[2]
            coef = np.array(flat, float).reshape(2, 3, 2)
            if math.isfinite(sum(flat)) or np.all(np.isfinite(coef)):
                self.t0, self.coef = float(t0), coef
                self._sums = (flat[0] + flat[6], flat[2] + flat[8], flat[4] + flat[10])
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
        self.t0, self.coef = float(t0), coef
        # longitudinal sums of both ends per coefficient; flat index = 6 end + 2 coefficient + component
        self._sums = (flat[0] + flat[6], flat[2] + flat[8], flat[4] + flat[10])

    def at(self, t: float) -> np.ndarray:
        """Forces (2 ends, 2 components) [N] at time t [s]."""
        tau = t - self.t0
        c = self.coef
        return c[:, 0] + tau * (c[:, 1] + 0.5 * tau * c[:, 2])

    def longitudinal_sum(self, t: float) -> float:
        """Sum of the longitudinal forces of both ends [N] at time t [s] (plain floats: a hot path)."""
        tau = t - self.t0
        a, b, c = self._sums
        return a + tau * (b + 0.5 * tau * c)


class WagonUnit:
    """Base of the Exudyn wagon units; subclasses build the model and implement the abstract parts."""

    #: solver step [s]
    step_size: float = 1e-3
    #: what :meth:`motion` returns (a class attribute: the subclasses build it every macro-step)
    Motion = CarbodyMotion

    def __init__(self):
        self.loads = CouplerLoads()
        self.coupler_work = 0.0      # work [J] done on the wagon by the coupler forces since initialize
        self.time = 0.0

    # the parts a subclass provides ------------------------------------------------------------------------
    def initialize(self, t0: float, s0: float, v0: float):
        raise NotImplementedError

    def do_step(self, h: float):
        raise NotImplementedError

    def outputs(self) -> dict:
        raise NotImplementedError

    def motion(self) -> CarbodyMotion:
        """The carbody's time, s, v, a now; subclasses read them without evaluating the full outputs."""
        o = self.outputs()
        return self.Motion(o["time"], o["s"], o["v"], o["a"])

    def coupling_point_velocities(self) -> np.ndarray:
        """Velocities (2 ends, 2 components: along and across the track) [m/s] of the coupling points."""
        raise NotImplementedError

    # shared ------------------------------------------------------------------------------------------------
    def set_coupler_loads(self, front, rear):
        """Coupler forces over the next macro-step (see the module docstring for the form and signs)."""
        self.loads.set(self.time, front, rear)

    def _account_power(self, t: float, dt: float):
        """Work of the coupler forces over the step starting at t: the power at the step start times dt.

        A left Riemann sum, as the LTD core accounts the work on a prescribed vehicle: the two sides then
        differ by the coupling error alone, not by their quadrature.
        """
        self.coupler_work += dt * float(np.sum(self.loads.at(t) * self.coupling_point_velocities()))

    def check_steps(self, h: float) -> int:
        n = round(h / self.step_size)
        if n < 1 or abs(n * self.step_size - h) > 1e-9 * h:
            raise ModelError(f"macro-step: {h} s is not a whole multiple (>= 1) of the wagon's solver step "
                             f"{self.step_size} s")
        return n
