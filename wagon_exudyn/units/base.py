"""The co-simulation interface of a wagon modelled in Exudyn (the detailed wagon and its rigid stand-in).

Lifecycle (as an FMI co-simulation unit): construct (set up), :meth:`WagonUnit.initialize`, then per
macro-step :meth:`set_coupler_loads`, :meth:`do_step` and :meth:`motion` (the carbody's motion, all the master
needs per macro-step, cheap); :meth:`outputs` reads all results (wheel forces, energies: at output instants) and
:meth:`get_state`/:meth:`set_state` save and restore; :meth:`close` ends the solve.

Inputs are either forces or kinematics. Force input: the coupler forces at the front and rear coupling
points, in the track frame
(longitudinal along the track, lateral to the left), as polynomials in the time ``tau`` since the start of the
macro-step: ``F(tau) = c0 + c1 tau + c2 tau^2 / 2`` (the master's extrapolation). A force of a front
connection in tension is positive longitudinally (it pulls the wagon forward), that of a rear connection in
tension negative. Outputs include the carbody's position ``s`` along the track, its speed ``v`` and
acceleration ``a``, and the work done on the wagon by the coupler forces (for the interface energy check).

Kinematic input: :meth:`WagonUnit.connect` couples an end to a neighbour through a connection law of the LTD
core (``ltd_core.connection_laws.ConnectionType``: draft gears, slack, drawbar), and per macro-step
:meth:`WagonUnit.set_neighbour_kinematics` gives the neighbour's coupling point (arc position along the track
[m] and speed [m/s]) now; it is extrapolated linearly over the step, and the wagon evaluates the connection law
itself once per solver step (at the step's end, predicted from its start; the hysteresis state committed
once per step, as in the LTD core),
from the along-track distance of the coupling points. The force acts along the track (no lateral component
from the coupler angle: a master that knows both vehicles' chords gives that through the force input).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ltd_core.connection_laws import ConnectionLaw, ConnectionType
from ltd_core.errors import ModelError
from wagon_exudyn.units.solver import CoroutineSolver

FRONT, REAR = 0, 1


class CarbodyMotion(NamedTuple):
    """The carbody's motion along the track now, as :meth:`WagonUnit.motion` returns it."""

    time: float     #: [s]
    s: float        #: arc position of the carbody centre [m]
    v: float        #: speed along the track [m/s]
    a: float        #: acceleration along the track [m/s^2]


def check_motion_buffer(buffer):
    """Refuse a motion output buffer (:meth:`WagonUnit.bind_motion`) that is not float64 of shape (3,)."""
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
        self._links = None           # kinematic input: connection laws of (front, rear), see connect()
        self._neighbours = [None, None]
        self._solver = None
        self._motion_out, self._motion_n = None, 3     # the bound motion output (bind_motion)

    # the parts a subclass provides ------------------------------------------------------------------------
    def initialize(self, t0: float, s0: float, v0: float):
        raise NotImplementedError

    def outputs(self) -> dict:
        raise NotImplementedError

    def motion(self) -> CarbodyMotion:
        """The carbody's time, s, v, a now; subclasses read them without evaluating the full outputs."""
        o = self.outputs()
        return self.Motion(o["time"], o["s"], o["v"], o["a"])

    def _on_step(self, t_solver: float):
        """Per solver step, at its start (solver time; the model time is ``t_solver - self._shift``)."""
        raise NotImplementedError

    # the continuous solve ----------------------------------------------------------------------------------
    def _start_solve(self, mbs, settings, t0: float):
        """Start the one continuous Exudyn solve at ``t0``. Model time = solver time - ``_shift``: set_state
        rewinds the model while the solve runs on, so user functions subtract ``_shift`` from their time."""
        self._step = round(t0 / self.step_size)
        self._shift_steps, self._shift = 0, 0.0
        self.time = self._step * self.step_size
        self._solver = CoroutineSolver(mbs, settings, self.step_size, self._on_step)
        self._solver.start(t0)

    def do_step(self, h: float):
        n = self.check_steps(h)
        if self.loads.input is not None:
            self.loads.latch(self.time)
        self._step += n
        self._solver.advance_to((self._step + self._shift_steps) * self.step_size)
        self.time = self._step * self.step_size
        if self._motion_out is not None:
            self._motion_out[:self._motion_n] = self._carbody(self._motion_n)

    def _rewind(self, step: int):
        """After restoring a state of model step ``step``: map the running solve's time onto it."""
        self._step = step
        self.time = step * self.step_size
        self._shift_steps = round(self._solver.time / self.step_size) - step
        self._shift = self._shift_steps * self.step_size

    def close(self):
        if self._solver is not None:
            self._solver.stop()
            self._solver = None

    def coupling_point_velocities(self) -> np.ndarray:
        """Velocities (2 ends, 2 components: along and across the track) [m/s] of the coupling points."""
        raise NotImplementedError

    # shared ------------------------------------------------------------------------------------------------
    def set_coupler_loads(self, front, rear):
        """Coupler forces over the next macro-step (see the module docstring for the form and signs)."""
        self.loads.set(self.time, front, rear)

    def bind_coupler_loads(self, buffer: np.ndarray):
        """From now on read the coupler loads of each step from ``buffer`` (2 ends, 3 coefficients, 2
        components; the form of :meth:`set_coupler_loads`), latched at the start of every :meth:`do_step`."""
        self.loads.bind(buffer)

    def bind_motion(self, buffer: np.ndarray, acceleration: bool = True):
        """An output port: from now on every :meth:`do_step` ends by writing the carbody's ``(s, v, a)``
        (:meth:`motion` without the time) into ``buffer`` (3,), or only ``(s, v)`` if not ``acceleration``
        (``buffer[2]`` is then left as it is). Written now too."""
        check_motion_buffer(buffer)
        buffer[:] = tuple(self.motion())[1:]
        self._motion_out, self._motion_n = buffer, 3 if acceleration else 2

    def _carbody(self, n: int) -> tuple:
        """The first ``n`` of the carbody's (s, v, a) now (subclasses read less for n = 2)."""
        return tuple(self.motion())[1:1 + n]

    # kinematic input -----------------------------------------------------------------------------------------
    def connect(self, front: ConnectionType | None = None, rear: ConnectionType | None = None,
                nominal_length: float = 0.0):
        """Couple the front and/or rear end to a neighbour through connection law ``front``/``rear``.

        ``nominal_length`` [m]: distance of the coupling points at which the connection is unloaded (0 when the
        neighbour's coupling point is given where this wagon's own one sits at rest in the train).
        """
        self._links = [None, None]
        for end, ct in ((FRONT, front), (REAR, rear)):
            if ct is None:
                continue
            if not isinstance(ct, ConnectionType):
                raise ModelError(f"connect: {type(ct).__name__} is not allowed for the {('front', 'rear')[end]} "
                                 f"end; give an ltd_core.connection_laws.ConnectionType")
            self._links[end] = ConnectionLaw(ct)
        self._nominal = float(nominal_length)
        self._neighbours = [None, None]

    def set_neighbour_kinematics(self, front=None, rear=None):
        """Neighbours' coupling points now: ``(s [m] along the track, v [m/s])`` per connected end."""
        links = self._links or (None, None)
        for end, kin in ((FRONT, front), (REAR, rear)):
            name = ("front", "rear")[end]
            if kin is None:
                if links[end] is not None:
                    raise ModelError(f"set_neighbour_kinematics: the {name} end is connected; give its (s, v)")
                continue
            if links[end] is None:
                raise ModelError(f"set_neighbour_kinematics: the {name} end is not connected (call connect first)")
            s, v = (float(x) for x in kin)
            if not (np.isfinite(s) and np.isfinite(v)):
                raise ModelError(f"set_neighbour_kinematics: {name} (s, v) = ({s}, {v}) is not allowed; finite values")
            self._neighbours[end] = (self.time, s, v)

    def _apply_neighbour_kinematics(self, t: float, s_c: float, v_c: float):
        """Connection forces for the solver step starting at t from the carbody's arc position s_c [m] and
        speed v_c [m/s]; set as constant loads over the step (called by the subclasses at every step)."""
        links = self._links
        if links is None or (links[FRONT] is None and links[REAR] is None):
            return
        forces = [[0.0, 0.0], [0.0, 0.0]]
        for end, sign in ((FRONT, 1.0), (REAR, -1.0)):
            if links[end] is None:
                continue
            if self._neighbours[end] is None:
                raise ModelError(f"wagon unit: the {('front', 'rear')[end]} end is connected but no neighbour "
                                 f"kinematics were set (set_neighbour_kinematics)")
            # The force is held over the step. Generalized-alpha balances forces at the step's end, so it is
            # evaluated there, both coupling points predicted one step on: a spring then keeps its energy to
            # 2e-5 over three periods (from the step's start or midpoint it gains 4 % or 2 % per second).
            t0, s_n, v_n = self._neighbours[end]
            h = self.step_size
            s_n += v_n * (t + h - t0)
            own = s_c + v_c * h + sign * self.coupling_offset
            delta = sign * (s_n - own) - self._nominal            # extension positive at both ends
            rate = sign * (v_n - v_c)
            forces[end][0] = sign * links[end].update(delta, rate)  # tension pulls towards the neighbour
        self.loads.set(t, [forces[FRONT]], [forces[REAR]])

    def _links_state(self):
        if self._links is None:
            return None
        return ([None if k is None else k.get_state() for k in self._links], list(self._neighbours))

    def _set_links_state(self, saved):
        if saved is None:
            return
        states, self._neighbours = saved[0], list(saved[1])
        for k, st in zip(self._links, states):
            if k is not None:
                k.set_state(st)

    def _account_power(self, t: float, dt: float, velocities=None):
        """Work of the coupler forces over the step starting at t: the power at the step start times dt
        (``velocities`` of the coupling points now, as :meth:`coupling_point_velocities`, if known).

        A left Riemann sum, as the LTD core accounts the work on a prescribed vehicle: the two sides then
        differ by the coupling error alone, not by their quadrature.
        """
        if velocities is None:
            velocities = self.coupling_point_velocities().tolist()
        self.coupler_work += dt * self.loads.power(t, velocities)

    def check_steps(self, h: float) -> int:
        n = round(h / self.step_size)
        if n < 1 or abs(n * self.step_size - h) > 1e-9 * h:
            raise ModelError(f"macro-step: {h} s is not a whole multiple (>= 1) of the wagon's solver step "
                             f"{self.step_size} s")
        return n
