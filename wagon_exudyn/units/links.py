"""Kinematic input of a wagon unit: its ends coupled to neighbours whose coupling points are given.

Instead of coupler forces, a wagon may be given where its neighbours' coupling points are (arc position
along the track [m] and speed [m/s], once per macro-step) and evaluate the connection laws of the LTD core
(``ltd_core.connection_laws.ConnectionType``: draft gears, slack, drawbar) itself, once per solver step. The
neighbour's coupling point is extrapolated linearly over the step from when it was given; the law is
evaluated at the step's end, both coupling points predicted from its start, and its hysteresis state
committed once per step, as in the LTD core. The force acts along the track (no lateral component from the
coupler angle: a master that knows both vehicles' chords gives that through the force input).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltd_core.connection_laws import ConnectionLaw, ConnectionType
from ltd_core.errors import ModelError
from wagon_exudyn.units.ports import FRONT, REAR

_ENDS = ("front", "rear")


@dataclass
class LinksState:
    """What :class:`NeighbourLinks` carries from step to step."""

    laws: tuple          #: per end (front, rear): the connection law's (elastic force [N], deflection [m]), or None
    neighbours: tuple    #: per end: the neighbour's coupling point (time [s], s [m], v [m/s]) last given, or None


class NeighbourLinks:
    """The connection laws coupling a unit's front and/or rear end to given neighbours.

    Parameters
    ----------
    front, rear : ConnectionType or None
        The law of each end's connection; None leaves that end free.
    nominal_length : float
        Distance [m] of the coupling points at which a connection is unloaded (0 when the neighbour's coupling
        point is given where this unit's own one sits at rest in the train).
    coupling_offset : float
        Distance [m] from the carbody centre to each of its coupling points.
    step_size : float
        The unit's solver step [s]: the law is evaluated at each step's end.
    """

    def __init__(self, front: ConnectionType | None = None, rear: ConnectionType | None = None,
                 nominal_length: float = 0.0, coupling_offset: float = 0.0, step_size: float = 1e-3):
        self.laws = [None, None]
        for end, ct in ((FRONT, front), (REAR, rear)):
            if ct is None:
                continue
            if not isinstance(ct, ConnectionType):
                raise ModelError(f"connect: {type(ct).__name__} is not allowed for the {_ENDS[end]} end; give an "
                                 "ltd_core.connection_laws.ConnectionType")
            self.laws[end] = ConnectionLaw(ct)
        self.nominal = float(nominal_length)
        self.offset, self.h = float(coupling_offset), float(step_size)
        self.neighbours = [None, None]

    @property
    def connected(self) -> bool:
        """Whether either end is coupled."""
        return self.laws[FRONT] is not None or self.laws[REAR] is not None

    def set_kinematics(self, t: float, front=None, rear=None):
        """Neighbours' coupling points at time ``t`` [s]: ``(s [m] along the track, v [m/s])`` per connected end
        (None for a free one)."""
        for end, kin in ((FRONT, front), (REAR, rear)):
            name = _ENDS[end]
            if kin is None:
                if self.laws[end] is not None:
                    raise ModelError(f"set_neighbour_kinematics: the {name} end is connected; give its (s, v)")
                continue
            if self.laws[end] is None:
                raise ModelError(f"set_neighbour_kinematics: the {name} end is not connected (call connect first)")
            s, v = (float(x) for x in kin)
            if not (np.isfinite(s) and np.isfinite(v)):
                raise ModelError(f"set_neighbour_kinematics: {name} (s, v) = ({s}, {v}) is not allowed; finite values")
            self.neighbours[end] = (t, s, v)

    def forces(self, t: float, s_c: float, v_c: float) -> list:
        """Longitudinal connection forces [N] per end, as ``[[front, 0.0], [rear, 0.0]]``, over the solver step
        starting at ``t`` [s] from the carbody's arc position ``s_c`` [m] and speed ``v_c`` [m/s]; commits
        the laws' hysteresis state (call once per step)."""
        forces = [[0.0, 0.0], [0.0, 0.0]]
        for end, sign in ((FRONT, 1.0), (REAR, -1.0)):
            law = self.laws[end]
            if law is None:
                continue
            if self.neighbours[end] is None:
                raise ModelError(f"wagon unit: the {_ENDS[end]} end is connected but no neighbour kinematics were "
                                 f"set (set_neighbour_kinematics)")
            # The force is held over the step. Generalized-alpha balances forces at the step's end, so it is
            # evaluated there, both coupling points predicted one step on: a spring then keeps its energy to
            # 2e-5 over three periods (from the step's start or midpoint it gains 4 % or 2 % per second).
            t0, s_n, v_n = self.neighbours[end]
            h = self.h
            s_n += v_n * (t + h - t0)
            own = s_c + v_c * h + sign * self.offset
            delta = sign * (s_n - own) - self.nominal            # extension positive at both ends
            rate = sign * (v_n - v_c)
            forces[end][0] = sign * law.update(delta, rate)      # tension pulls towards the neighbour
        return forces

    def get_state(self) -> LinksState:
        return LinksState(tuple(None if k is None else k.get_state() for k in self.laws), tuple(self.neighbours))

    def set_state(self, saved: LinksState):
        self.neighbours = list(saved.neighbours)
        for k, st in zip(self.laws, saved.laws):
            if k is not None:
                k.set_state(st)
