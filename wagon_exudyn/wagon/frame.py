"""The track-following frame of the detailed wagon, and the track geometry the wagon runs on.

Every body's coordinates are relative to a horizontal frame whose origin moves along the track centre line at
arc position ``s_f(t)``, x along the tangent, y to the left, z up. Its motion over a solver step is
``s_f = s0 + v0 tau + a tau^2 / 2``, ``tau = t - t0``, from the four numbers ``(t0, s0, v0, a)`` of
:attr:`TrackFrame.state`, which the wagon's step start moves on and steers towards the carbody
(:func:`wagon_exudyn.wagon.step_start.start_of_step`): the body coordinates so stay within metres of the origin
over any run, and the compiled force law (:mod:`wagon_exudyn.wagon.forces`) adds the frame's d'Alembert forces.
The frame turns at ``kappa(s_f) v_f``.

The geometry the wagon runs on: on a planar track its curvature and cant; on a non-planar one (a straight
geometry carrying a curvature profile for the curving resistance only, as benchmark-straight) straight and
level, without cant, as the LTD core treats it (the curvature profile still enters the running resistance).
"""
from __future__ import annotations

import math

import numpy as np

from ltd_core.track_interp import interp_linear
from wagon_exudyn.wagon.forces import rotational_energy

#: Distance between the rail centres for cant [m] (1435 mm gauge, UIC 60 head).
RAIL_SPACING = 1.5


class TrackFrame:
    """The track-following frame on ``track`` (a :class:`ltd_core.track.Track`).

    Attributes
    ----------
    tables : ltd_core.track.TrackTables
        The track's tables (centre line, curvature, cant, gradient: what the running resistance reads).
    curvature, cant : numpy.ndarray
        The geometry the wagon runs on, on the tables' grid [1/m], [m] (see the module docstring).
    state : numpy.ndarray
        ``(t0, s0, v0, a)``: the frame's motion since ``t0`` [s], [m], [m/s], [m/s^2]; updated in place (the
        force law holds the array).
    """

    def __init__(self, track):
        tb = track.tables()
        self.tables = tb
        if track.planar:
            self.curvature, self.cant = tb.curvature, tb.cant
        else:
            self.curvature, self.cant = np.zeros_like(tb.curvature), np.zeros_like(tb.cant)
        self.state = np.zeros(4)

    def reset(self, t0: float, s0: float, v0: float):
        """At ``s0`` [m] moving at ``v0`` [m/s] at time ``t0`` [s], not accelerating."""
        self.state[:] = (t0, s0, v0, 0.0)

    def at(self, t: float) -> tuple:
        """The frame's position [m] and speed [m/s] at ``t`` [s] (start_of_step moves it by the same formula)."""
        t0, s0, v0, a_f = self.state.tolist()
        tau = t - t0
        return s0 + v0 * tau + 0.5 * a_f * tau * tau, v0 + a_f * tau

    @property
    def acceleration(self) -> float:
        """The frame's acceleration along the track [m/s^2] over the current step."""
        return self.state.item(3)

    def rate_of_turn(self, t: float) -> float:
        """The frame's rate of turn [rad/s] at ``t`` [s]: the curvature under it times its speed."""
        s_f, v_f = self.at(t)
        return float(interp_linear(self.tables.ds, self.curvature, s_f)) * v_f

    def absolute_velocities(self, reference, q, qt, t: float) -> np.ndarray:
        """Absolute velocities (n, 3) [m/s], in the frame's axes at ``t`` [s], of the centres of n bodies with
        reference positions ``reference`` (n, 3) [m] and coordinates ``q``, rates ``qt`` (6 n: displacements in
        the frame and Rxyz angles)."""
        v_f = self.at(t)[1]
        om = self.rate_of_turn(t)
        pos = reference + q.reshape(-1, 6)[:, :3]
        vel = qt.reshape(-1, 6)[:, :3].copy()
        vel[:, 0] += v_f - om * pos[:, 1]
        vel[:, 1] += om * pos[:, 0]
        return vel

    def kinetic_energy(self, layout, q, qt, t: float) -> float:
        """Kinetic energy [J] at ``t`` [s] of the bodies of ``layout`` (:class:`~wagon_exudyn.wagon.assembly.
        BodyLayout`) at coordinates ``q``, rates ``qt``: translation and rotation, absolute (the frame's motion
        included)."""
        v_abs = self.absolute_velocities(layout.positions, q, qt, t)
        e = 0.5 * float(np.sum(layout.masses * np.sum(v_abs ** 2, axis=1)))
        return e + rotational_energy(q, qt, layout.inertias, self.rate_of_turn(t))

    def cant_roll(self, s: float) -> float:
        """Roll [rad] of the rail-top plane about the centre line at ``s`` [m]: the outer rail is raised (the
        side from the curvature around ``s``, as the force law takes it)."""
        tb = self.tables
        c = interp_linear(tb.ds, self.cant, s)
        k = sum(interp_linear(tb.ds, self.curvature, s + d) for d in (0.0, 0.5, -0.5))
        return -(1.0 if k >= 0.0 else -1.0) * math.asin(c / RAIL_SPACING)
