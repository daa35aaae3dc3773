"""The base of the wagon units modelled in Exudyn (the detailed wagon and its rigid stand-in): the solve driver.

:class:`ExudynUnit` gives a model built in Exudyn the co-simulation unit contract (``cosim.unit.WagonUnit``):
one continuous Exudyn solve (:class:`~wagon_exudyn.units.solver.CoroutineSolver`) advanced by macro-steps,
the coupler-load input and the carbody-motion output (:mod:`wagon_exudyn.units.ports`), rewinding after a
restored state, and the coupler work booked on the unit's side. A subclass builds the model
(:meth:`~ExudynUnit.initialize` ends with :meth:`~ExudynUnit._start_solve`), reads its outputs and states,
and acts at the start of every solver step (:meth:`~ExudynUnit._on_step`: the loads then in force are
those the master set for the macro-step, or those of the kinematic input, :mod:`wagon_exudyn.units.links`).

A unit here steps in this process: :meth:`~ExudynUnit.start_step` takes the whole step and
:meth:`~ExudynUnit.finish_step` returns at once.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ltd_core.connection_laws import ConnectionType
from ltd_core.errors import ModelError
from wagon_exudyn.units.links import NeighbourLinks
from wagon_exudyn.units.ports import CarbodyMotion, CouplerLoads, check_motion_buffer
from wagon_exudyn.units.solver import CoroutineSolver


class ExudynUnit(ABC):
    """Base of the Exudyn wagon units; subclasses build the model and provide the abstract parts."""

    #: solver step [s]
    step_size: float = 1e-3
    #: the unit steps in this process (see ``cosim.unit.WagonUnit.concurrent``)
    concurrent: bool = False

    def __init__(self):
        self.loads = CouplerLoads()
        self.coupler_work = 0.0      # work [J] done on the wagon by the coupler forces since initialize
        self.time = 0.0
        self._links = None           # kinematic input (NeighbourLinks), see connect()
        self._solver = None
        self._motion_out, self._motion_n = None, 3     # the bound motion output (bind_motion)

    # the parts a subclass provides ------------------------------------------------------------------------
    @abstractmethod
    def initialize(self, t0: float, s0: float, v0: float):
        """Build the model with the carbody at arc position ``s0`` [m] moving at ``v0`` [m/s], start the solve
        at ``t0`` [s] (:meth:`_start_solve`) and return the unit."""

    @abstractmethod
    def outputs(self) -> dict:
        """All results now; at least ``time``, ``s``, ``v``, ``a`` (as :meth:`motion`), ``coupler_work`` and
        ``kinetic`` [J]."""

    @abstractmethod
    def get_state(self):
        """A dataclass of everything that evolves (see ``cosim.unit.CosimUnit.get_state``)."""

    @abstractmethod
    def set_state(self, saved):
        """Restore a :meth:`get_state`; ends with :meth:`_rewind`."""

    @abstractmethod
    def _on_step(self, t_solver: float):
        """Per solver step, at its start (solver time; the model time is ``t_solver - self._shift``)."""

    @abstractmethod
    def coupling_point_velocities(self) -> np.ndarray:
        """Velocities (2 ends, 2 components: along and across the track) [m/s] of the coupling points."""

    @property
    @abstractmethod
    def coupling_offset(self) -> float:
        """Distance [m] from the carbody centre to each coupling point."""

    def motion(self) -> CarbodyMotion:
        """The carbody's time, s, v, a now; subclasses read them without evaluating the full outputs."""
        o = self.outputs()
        return CarbodyMotion(o["time"], o["s"], o["v"], o["a"])

    def _carbody(self, n: int) -> tuple:
        """The first ``n`` of the carbody's (s, v, a) now (subclasses read less for n = 2)."""
        return tuple(self.motion())[1:1 + n]

    # the continuous solve ----------------------------------------------------------------------------------
    def _start_solve(self, mbs, settings, t0: float):
        """Start the one continuous Exudyn solve at ``t0``. Model time = solver time - ``_shift``: set_state
        rewinds the model while the solve runs on, so user functions subtract ``_shift`` from their time."""
        self._step = round(t0 / self.step_size)
        self._shift_steps, self._shift = 0, 0.0
        self.time = self._step * self.step_size
        self._solver = CoroutineSolver(mbs, settings, self.step_size, self._on_step)
        self._solver.start(t0)

    def check_steps(self, h: float) -> int:
        n = round(h / self.step_size)
        if n < 1 or abs(n * self.step_size - h) > 1e-9 * h:
            raise ModelError(f"macro-step: {h} s is not a whole multiple (>= 1) of the wagon's solver step "
                             f"{self.step_size} s")
        return n

    def do_step(self, h: float):
        n = self.check_steps(h)
        if self.loads.input is not None:
            self.loads.latch(self.time)
        self._step += n
        self._solver.advance_to((self._step + self._shift_steps) * self.step_size)
        self.time = self._step * self.step_size
        if self._motion_out is not None:
            self._motion_out[:self._motion_n] = self._carbody(self._motion_n)

    def start_step(self, h: float):
        """The whole step (:meth:`do_step`), taken here."""
        self.do_step(h)

    def finish_step(self):
        """Nothing left to wait for: :meth:`start_step` took the step."""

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

    # the ports -------------------------------------------------------------------------------------------
    def set_coupler_loads(self, front, rear):
        """Coupler forces over the next macro-step (the form and signs of :mod:`wagon_exudyn.units.ports`)."""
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

    def _account_power(self, t: float, dt: float, velocities=None):
        """Work of the coupler forces over the step starting at t: the power at the step start times dt
        (``velocities`` of the coupling points now, as :meth:`coupling_point_velocities`, if known).

        A left Riemann sum, as the LTD core accounts the work on a prescribed vehicle: the two sides then
        differ by the coupling error alone, not by their quadrature.
        """
        if velocities is None:
            velocities = self.coupling_point_velocities().tolist()
        self.coupler_work += dt * self.loads.power(t, velocities)

    # kinematic input (wagon_exudyn.units.links) -------------------------------------------------------------
    def connect(self, front: ConnectionType | None = None, rear: ConnectionType | None = None,
                nominal_length: float = 0.0):
        """Couple the front and/or rear end to a neighbour through connection law ``front``/``rear``.

        ``nominal_length`` [m]: distance of the coupling points at which the connection is unloaded (0 when the
        neighbour's coupling point is given where this wagon's own one sits at rest in the train).
        """
        self._links = NeighbourLinks(front, rear, nominal_length, self.coupling_offset, self.step_size)

    def set_neighbour_kinematics(self, front=None, rear=None):
        """Neighbours' coupling points now: ``(s [m] along the track, v [m/s])`` per connected end."""
        links = self._links if self._links is not None else NeighbourLinks()
        links.set_kinematics(self.time, front, rear)

    def _apply_neighbour_kinematics(self, t: float, s_c: float, v_c: float):
        """Connection forces for the solver step starting at t from the carbody's arc position s_c [m] and
        speed v_c [m/s]; set as constant loads over the step (called by the subclasses at every step)."""
        links = self._links
        if links is None or not links.connected:
            return
        front, rear = links.forces(t, s_c, v_c)
        self.loads.set(t, [front], [rear])

    def _links_state(self):
        """The kinematic input's :class:`~wagon_exudyn.units.links.LinksState`, or None if not connected."""
        return None if self._links is None else self._links.get_state()

    def _set_links_state(self, saved):
        if saved is not None:
            self._links.set_state(saved)
