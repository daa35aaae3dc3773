"""The co-simulation master: the LTD core and detailed wagon units exchanging coupler kinematics and forces.

Each detailed wagon keeps its place in the LTD core as a vehicle whose motion is prescribed from the wagon's
carbody; the connection laws (slack, draft gear hysteresis) stay in the LTD core, which evaluates every
connection, those touching a detailed wagon included, from the coupling-point kinematics of both sides. The
connection forces, as vectors in the track plane, are applied at the wagon's coupling points.

Orders
------
``"gauss-seidel"``: the wagons step first under coupler forces extrapolated from the last macro-steps, then the
LTD core steps with the wagons' carbody motion interpolated (cubic Hermite) between their start and end states.
``"jacobi"``: all units step from the same instant with extrapolated inputs (wagon motion and forces); they may
then run in parallel.

Extrapolation of order 0, 1, 2 uses the last one, two or three values at macro-step boundaries. Motion is never
extrapolated as a held absolute position (order 0 holds the velocity): a held position under a 40 MN/m coupler
at 20 m/s gives a false force of about k v H / 2 (see DESIGN.md).

The work done by the connection forces on each detailed wagon is accounted on both sides (in the LTD core on
the prescribed vehicle, in the wagon on its coupling points); their difference is the energy the coupling
created or destroyed, reported as the coupling error of the run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosim.errors import CosimError
from ltd_core.track_interp import point_and_tangent

ORDERS = ("gauss-seidel", "jacobi")


@dataclass
class _Wagon:
    index: int
    unit: object
    # history at macro-step boundaries, newest last: (s, v, a) of the carbody, and the interface forces as
    # (front longitudinal, front lateral, rear longitudinal, rear lateral) [N] in the wagon's track frame
    motion: list
    forces: list
    s0: float = 0.0
    v0: float = 0.0
    start: object = None        # the unit's start_step (units in other processes) or do_step
    finish: object = None       # the unit's finish_step, or None


def _extrapolate_coefficients(history, h, order):
    """Coefficients ``(c0, c1, c2)`` in tau of the newest value extrapolated from the history, each a tuple over
    the components of the history's tuples (plain floats: a macro-step's hot path)."""
    y = history[-(order + 1):]
    k = len(y) - 1
    c0 = y[-1]
    if k == 0:
        zero = tuple(0.0 * c for c in c0)
        return c0, zero, zero
    if k == 1:
        return c0, tuple((c - b) / h for b, c in zip(y[0], c0)), tuple(0.0 * c for c in c0)
    h2, hh = 2 * h, h**2
    return (c0, tuple((3 * c - 4 * b + a) / h2 for a, b, c in zip(*y)),
            tuple((c - 2 * b + a) / hh for a, b, c in zip(*y)))


def _end_loads(coef):
    """Front and rear load polynomials, each three rows (c0, c1, c2) of (longitudinal, lateral), as tuples of
    floats, from the coefficients over the components (front long, front lat, rear long, rear lat)."""
    c0, c1, c2 = coef
    return (c0[:2], c1[:2], c2[:2]), (c0[2:], c1[2:], c2[2:])


class Master:
    """Couples an :class:`ltd_core.train.LTDTrain` with wagon units at given vehicle indices.

    Parameters
    ----------
    train : LTDTrain
        The whole train; it must not be initialised yet.
    units : dict[int, WagonUnit]
        Vehicle index -> wagon unit (not initialised).
    macro_step : float
        H [s], a whole multiple of the LTD step and of every unit's step.
    order : "gauss-seidel" or "jacobi"
    extrapolation : 0, 1 or 2
    iterations : int
        Extra Gauss-Seidel passes per macro-step (0: none): the wagons and the LTD core are stepped again from
        their saved states with forces interpolated between the macro-step's ends, until the interface forces
        change by less than ``tolerance`` [N].
    """

    def __init__(self, train, units: dict, *, macro_step: float, order: str = "gauss-seidel",
                 extrapolation: int = 1, iterations: int = 0, tolerance: float = 1.0):
        if order not in ORDERS:
            raise CosimError(f"order: {order!r} is not allowed; it must be one of {list(ORDERS)}")
        if extrapolation not in (0, 1, 2):
            raise CosimError(f"extrapolation: {extrapolation!r} is not allowed; it must be 0, 1 or 2")
        if not isinstance(iterations, int) or iterations < 0:
            raise CosimError(f"iterations: {iterations!r} is not allowed; it must be an integer >= 0")
        if iterations and order != "gauss-seidel":
            raise CosimError("iterations: iterating a macro-step is implemented for order='gauss-seidel' only")
        n = train.consist.n_vehicles
        for i in units:
            if not (isinstance(i, (int, np.integer)) and 0 <= i < n):
                raise CosimError(f"detailed: vehicle {i!r} is outside the train (vehicles 0..{n - 1})")
            if train.consist.vehicles[i].is_locomotive:
                raise CosimError(f"detailed: vehicle {i} is a locomotive; only wagons can be detailed "
                                 f"(locomotives are {train.consist.locomotive_indices.tolist()})")
        try:
            train.steps_for(macro_step)
        except ValueError as exc:
            raise CosimError(f"macro_step: {exc}") from None
        for i, u in units.items():
            try:
                u.check_steps(macro_step)
            except ValueError as exc:
                raise CosimError(f"macro_step for the wagon at vehicle {i}: {exc}") from None
        self.train, self.h = train, float(macro_step)
        self.order, self.extrapolation = order, int(extrapolation)
        self.iterations, self.tolerance = iterations, float(tolerance)
        self.wagons = [_Wagon(int(i), u, [], []) for i, u in sorted(units.items())]
        self.iterations_done = 0

    # ---- geometry of the interface -----------------------------------------------------------------------
    def _interface_forces(self):
        """Coupler forces on each wagon in its track frame, per wagon (in self.wagons' order) a tuple
        (front longitudinal, front lateral, rear longitudinal, rear lateral) [N]. Plain floats: a hot path."""
        tr = self.train
        force, ex, ey = tr.connection_force_arrays()
        tb = tr.trk
        s = tr.state.s
        last = s.shape[0] - 1
        out = []
        for w in self.wagons:
            i = w.index
            if tb.planar:       # track tangent at the wagon's centre (unit; the Hermite derivative is ~unit)
                _, _, tx, ty = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, s.item(i))
                norm = math.hypot(tx, ty)
                tx, ty = tx / norm, ty / norm
            else:
                tx, ty = 1.0, 0.0
            fl = ft = rl = rt = 0.0
            if i > 0:        # connection i-1: tension pulls vehicle i along +direction
                f = force.item(i - 1)
                fx, fy = f * ex.item(i - 1), f * ey.item(i - 1)
                fl, ft = fx * tx + fy * ty, -fx * ty + fy * tx
            if i < last:     # connection i: tension pulls vehicle i along -direction
                f = -force.item(i)
                fx, fy = f * ex.item(i), f * ey.item(i)
                rl, rt = fx * tx + fy * ty, -fx * ty + fy * tx
            out.append((fl, ft, rl, rt))
        return out

    # ---- lifecycle ---------------------------------------------------------------------------------------
    def initialize(self, front_position: float | None = None, speed: float = 0.0, start_time: float = 0.0):
        tr = self.train
        tr.initialize(front_position, speed, start_time)
        for w in self.wagons:            # units in other processes initialise concurrently
            s, v = float(tr.state.s[w.index]), float(tr.state.v[w.index])
            w.unit.initialize(start_time, s, v)
        for w in self.wagons:
            m = w.unit.motion()
            w.motion = [(m.s, m.v, m.a)]
            w.s0, w.v0 = m.s, m.v
            w.start = getattr(w.unit, "start_step", w.unit.do_step)
            w.finish = getattr(w.unit, "finish_step", None)
        for w, f in zip(self.wagons, self._interface_forces()):
            w.forces = [f]
        self._indices = [w.index for w in self.wagons]
        self._remote = [w for w in self.wagons if w.finish is not None]
        self._local = [w for w in self.wagons if w.finish is None]
        self._prescribe_extrapolated()
        return self

    def _prescribe_extrapolated(self):
        """LTD prescription from the wagons' motion history (Jacobi, and the first step of any order)."""
        s0, v0, a0, j0 = [], [], [], []
        for w in self.wagons:
            s, v, a = w.motion[-1]
            s0.append(s)
            v0.append(v)
            a0.append(a if self.extrapolation >= 1 else 0.0)
            if self.extrapolation >= 2 and len(w.motion) >= 2:
                j0.append((a - w.motion[-2][2]) / self.h)
            else:
                j0.append(0.0)
        self.train.set_prescribed_motion(self._indices, s0, v0, a0, j0)

    def _prescribe_interpolated(self):
        """LTD prescription: cubic Hermite between each wagon's start (s0, v0) and end (s1, v1) states."""
        h = self.h
        s0, v0, a0, j0 = [], [], [], []
        for w in self.wagons:
            s1, v1, _ = w.motion[-1]
            jerk = (6.0 * (w.v0 + v1) * h - 12.0 * (s1 - w.s0)) / h**3
            s0.append(w.s0)
            v0.append(w.v0)
            a0.append((v1 - w.v0) / h - 0.5 * jerk * h)
            j0.append(jerk)
        self.train.set_prescribed_motion(self._indices, s0, v0, a0, j0)

    def _start_wagons(self, loads):
        """Set the loads and start every wagon's step: first those in other processes (they run concurrently),
        then those in this process (they step here meanwhile)."""
        h = self.h
        for w, c in zip(self.wagons, loads):
            w.unit.set_coupler_loads(*_end_loads(c))
        for w in self._remote:
            w.start(h)
        for w in self._local:
            w.start(h)

    def _finish_wagons(self):
        for w in self._remote:
            w.finish()

    def _step_wagons(self, loads):
        self._start_wagons(loads)
        self._finish_wagons()

    def _record_wagons(self):
        for w in self.wagons:
            m = w.unit.motion()         # the carbody alone: full outputs are read at output instants only
            w.motion.append((m.s, m.v, m.a))
            del w.motion[:-3]

    def do_step(self) -> bool:
        """One macro-step. Returns False once the train reached the end of the track."""
        h, order = self.h, self.extrapolation
        loads = [_extrapolate_coefficients(w.forces, h, order) for w in self.wagons]
        if self.order == "jacobi":
            # every unit from the same instant: wagons in their processes while the LTD core steps here
            self._prescribe_extrapolated()
            self._start_wagons(loads)
            try:
                going = self.train.do_step(h)
            finally:
                self._finish_wagons()
            self._record_wagons()
        else:
            saved = (self.train.get_state(), [w.unit.get_state() for w in self.wagons]) if self.iterations else None
            self._step_wagons(loads)
            self._record_wagons()
            self._prescribe_interpolated()
            going = self.train.do_step(h)
            for _ in range(self.iterations):
                end = self._interface_forces()
                change = max(abs(e - (c0 + h * c1 + 0.5 * h * h * c2))
                             for fe, coef in zip(end, loads) for e, c0, c1, c2 in zip(fe, *coef))
                if change < self.tolerance:
                    break
                self.iterations_done += 1
                # redo with forces linear between the macro-step's ends
                loads = [(w.forces[-1], tuple((b - a) / h for a, b in zip(w.forces[-1], fe)),
                          tuple(0.0 * a for a in w.forces[-1])) for w, fe in zip(self.wagons, end)]
                self.train.set_state(saved[0])
                for w, st in zip(self.wagons, saved[1]):
                    w.unit.set_state(st)
                    del w.motion[-1:]
                self._step_wagons(loads)
                self._record_wagons()
                self._prescribe_interpolated()
                going = self.train.do_step(h)
        for w, f in zip(self.wagons, self._interface_forces()):
            w.forces.append(f)
            del w.forces[:-3]
            w.s0, w.v0 = w.motion[-1][0], w.motion[-1][1]
        return going

    # ---- results -----------------------------------------------------------------------------------------
    def interface_energy(self) -> dict:
        """Work [J] of the connection forces on each detailed wagon, seen by the LTD core and by the wagon."""
        ltd = {w.index: float(self.train.state.presc_work[w.index]) for w in self.wagons}
        wag = {w.index: float(w.unit.outputs()["coupler_work"]) for w in self.wagons}
        return {"ltd": ltd, "wagon": wag, "error": {i: wag[i] - ltd[i] for i in ltd}}

    def close(self):
        for w in self.wagons:
            w.unit.close()
