"""The detailed freight wagon as an Exudyn model: 19 rigid bodies, three-piece bogies, wheel-rail contact.

:class:`DetailedWagon` builds the model from a :class:`~wagon_exudyn.wagon.parameters.WagonParameters` set and a
:class:`ltd_core.track.Track`, and is a :class:`~wagon_exudyn.units.base.WagonUnit` (the co-simulation interface):
``initialize(t0, s0, v0)``, ``set_coupler_loads(front, rear)``, ``do_step(h)``, ``outputs()``,
``coupling_point_velocities()``, ``get_state()/set_state()``, ``close()``.

Bodies (node order, :mod:`wagon_exudyn.wagon.forces`): carbody, 2 bolsters, 4 side frames, 4 wheelsets,
8 axle boxes. Built-in Exudyn elements carry the linear suspension: ``RigidBodySpringDamper`` for primary
adapters (axle box - side frame), secondary spring nests (side frame - bolster) and centre plate with side
bearers (bolster - carbody); revolute joints hold the axle boxes on the wheelsets. One generic element
(``ObjectGenericODE2`` over all nodes) carries everything nonlinear or track-dependent: wheel-rail contact
of the 8 wheels (one compiled call), friction wedges, yaw friction, the d'Alembert forces of the
track-following frame, couplers and the optional speed drive. Static spring preloads are offsets of the
springs (in their own frames, so they turn with the bodies on cant), so the reference configuration is the
static equilibrium on straight level track.

Friction wedges: the equivalent element of :mod:`wagon_exudyn.wedges.equivalent` (stick-slip, or regularised by
``WagonParameters.wedge_law``) for the named wedge set of the parameters (:meth:`WagonParameters.wedge_parameters`),
one per side frame. The secondary nest
(``secondary_stiffness``) is the whole nest, load springs and the wedges' control springs together, so the
element contributes its friction alone: the control springs' force ``n F_s`` stays in the nest's Exudyn
spring-damper, which turns with the side frame on cant and carries their shear stiffness as well, and the
friction's limits still follow the control springs' push at the element's own stroke. At the reference
configuration the wedges are stuck without friction force, so the static equilibrium is the nest's alone. The
column faces' lateral friction (same normal force, same stick-slip law) damps the bolsters' lateral swing on
the nests. The stick-slip state (anchor and slip, vertical and lateral, per side frame) is frozen during a
step's Newton iterations and advanced once per converged step, at the start of the next one (``_on_step``);
``get_state``/``set_state`` carry it.
"""
from __future__ import annotations

import math

import exudyn as exu
import numpy as np
from exudyn.itemInterface import MarkerBodyRigid, ObjectGenericODE2, RigidBodySpringDamper
from exudyn.utilities import RigidBodyInertia

from ltd_core.errors import ModelError
from ltd_core.resistance import CURVING_N_PER_KG_M, CURVING_RESISTANCE_SOURCES, davis_coefficients
from ltd_core.track_interp import interp_linear, point_and_tangent
from wagon_exudyn.wagon import forces as wf
from wagon_exudyn.wheel_rail.contact_kernel import N_OUT, OUT
from wagon_exudyn.wagon.indices import SlidingMean
from wagon_exudyn.wagon.parameters import G, WEDGE_LAWS, WagonParameters, freight_wagon
from wagon_exudyn.wagon.step_start import running_resistance, start_of_step
from wagon_exudyn.units.solver import quiet_settings, set_coordinates
from wagon_exudyn.units.base import ExudynUnit
from wagon_exudyn.units.ports import CarbodyMotion
from wagon_exudyn.wedges.equivalent import EquivalentWedge

#: Wheel labels in output order: axle 1 right, axle 1 left, ... (DESIGN.md).
WHEELS = tuple(f"{a}{s}" for a in range(1, 5) for s in "RL")
_Q, _Y = OUT.index("Q"), OUT.index("Y")
_NFL, _CLAMP, _DISS = OUT.index("N_flange"), OUT.index("clamped"), OUT.index("dissipation")
_RESISTANCE = wf.MISC.index("resistance")     # the slot of _misc holding the step's running resistance [N]
#: Distance between the rail centres for cant [m] (1435 mm gauge, UIC 60 head).
RAIL_SPACING = 1.5


def default_contact_table():
    """S1002 on UIC60 1:40, gauge 1435 mm: from the disk cache of :mod:`wagon_exudyn.wheel_rail.contact_cache` (built once
    per machine, about 1.6 s; then milliseconds per process)."""
    from wagon_exudyn.wheel_rail.contact_cache import default_table
    return default_table()


def _diag6(t, r, beta=0.0):
    k = np.diag([*t, *r]).astype(float)
    return k, beta * k


class DetailedWagon(ExudynUnit):
    """The detailed wagon on a track.

    Parameters
    ----------
    track : ltd_core.track.Track
    parameters : WagonParameters, optional
        Default: ``freight_wagon()``.
    contact_table : wagon_exudyn.wheel_rail.contact.ContactTable, optional
        Default: S1002/UIC60 1:40 (:func:`default_contact_table`); any profile pair via ContactTable.
    step_size : float
        Solver step [s] (generalized-alpha).
    speed_kmh : float, optional
        Drive the wagon alone: a soft longitudinal spring-damper pulls the carbody towards a point moving
        at this speed (km/h). Checked against the track's speed limit (+10 % allowed for tests of margin).
    coupler_force : float
        Constant coupler force [N] at both couplers (tension positive, buff negative) in the drive mode,
        directed along the chords to identical neighbours on the track.
    resistance : bool
        Apply the running resistance (the paper's eqs. 2-4 as the LTD core, resistance factor 1) to the
        carbody, as the rigid stand-in does, so that the wagon can replace a 1-d.o.f. vehicle of the train.
    curving_resistance : {"eq3", "contact"}
        Where the curving resistance comes from. ``"eq3"`` (default): the paper's eq. 3 on the carbody, as on
        every other vehicle of the train, on top of the drag the wheel-rail creep forces give; ``"contact"``:
        from the creep forces alone (eq. 3 left out). Measured on benchmark-curved's arcs (creep dissipation
        per metre run, the wagon alone): 0.07 kN at R = 1000 m, 0.57 kN at 400 m, 1.8 kN at 200 m, against
        eq. 3's 0.80, 2.0 and 4.0 kN: with ``"eq3"`` a detailed wagon meets 1.1-1.45 times the curving drag of
        the 1-d.o.f. wagon it replaces, with ``"contact"`` 0.09-0.45 times.
    vehicle_spacing : float
        Distance [m] between the centres of neighbouring vehicles, for the coupler directions of the drive mode.
    """

    def __init__(self, track, parameters: WagonParameters | None = None, contact_table=None,
                 step_size: float = 1e-3, speed_kmh: float | None = None, coupler_force: float = 0.0,
                 resistance: bool = True, vehicle_spacing: float = 15.0 + 0.9, curving_resistance: str = "eq3"):
        super().__init__()
        self.p = parameters if parameters is not None else freight_wagon()
        if not isinstance(self.p, WagonParameters):
            raise ModelError(f"DetailedWagon.parameters: {type(self.p).__name__} is not allowed; give a "
                             f"WagonParameters")
        if not step_size > 0:
            raise ModelError(f"DetailedWagon.step_size: {step_size} s is not allowed; it must be > 0")
        self.track = track
        self.table = contact_table if contact_table is not None else default_contact_table()
        self.step_size = float(step_size)
        self.speed = None if speed_kmh is None else float(speed_kmh) / 3.6
        self.coupler_force = float(coupler_force)
        self.use_resistance = bool(resistance)
        if curving_resistance not in CURVING_RESISTANCE_SOURCES:
            raise ModelError(f"DetailedWagon.curving_resistance: {curving_resistance!r} is not allowed; it must be "
                             f"one of {list(CURVING_RESISTANCE_SOURCES)}")
        self.curving_resistance = curving_resistance
        self.vehicle_spacing = float(vehicle_spacing)
        tb = track.tables()
        self._tb = tb
        self._solver = None
        self._mbs = None
        self._step = 0
        mass = self.p.total_mass
        self._davis_arr = np.array([float(c) for c in davis_coefficients(mass, 4, 1.0)])   # c0, c1, c2
        self._curving_coef = CURVING_N_PER_KG_M * mass if self.curving_resistance == "eq3" else 0.0    # N m

    # ---- model ----------------------------------------------------------------------------------------------
    def _layout(self):
        """Reference positions (19, 3) [m], masses (19,) and principal inertias (19, 3) in node order."""
        p = self.p
        xb = 0.5 * p.bogie_centres
        a = 0.5 * p.bogie_wheelbase
        yj = p.journal_half_spacing
        z_ws = float(self.table.values[self.table.values.shape[0] // 2, 0]) - self._hertz_static()
        ref, mass, inert = [], [], []

        def add(pos, m, i):
            ref.append(pos)
            mass.append(m)
            inert.append(i)
        add((0.0, 0.0, p.carbody_cg_height), p.carbody_mass, p.carbody_inertia)
        for x in (xb, -xb):
            add((x, 0.0, p.bolster_height), p.bolster_mass, p.bolster_inertia)
        for x in (xb, -xb):
            for y in (-yj, yj):
                add((x, y, p.side_frame_height), p.side_frame_mass, p.side_frame_inertia)
        self._axle_x = (xb + a, xb - a, -xb + a, -xb - a)
        for x in self._axle_x:
            add((x, 0.0, z_ws), p.wheelset_mass, p.wheelset_inertia)
        for x in self._axle_x:
            for y in (-yj, yj):
                add((x, y, z_ws), p.axle_box_mass, p.axle_box_inertia)
        return np.array(ref, float), np.array(mass, float), np.array(inert, float)

    def _hertz_static(self) -> float:
        """Static Hertz approach [m] of a centred wheel under Q0 (tread zone of the right wheel)."""
        from wagon_exudyn.wheel_rail.contact_kernel import column
        c = float(self.table.values[self.table.values.shape[0] // 2, column("hertz_stiffness", 0, 0)])
        return (self.p.static_wheel_load / c) ** (2.0 / 3.0)

    def _preloads(self) -> dict:
        """Static forces [N] of each primary adapter, secondary nest and centre plate (straight level track)."""
        p = self.p
        return {"primary": (p.carbody_mass + 2 * p.bolster_mass + 4 * p.side_frame_mass) * G / 8.0,
                "secondary": p.secondary_static_load,
                # the side bearers (in the generic element) carry their preloads, the centre plate the rest
                "centre": p.carbody_mass * G / 2.0 - 2.0 * p.side_bearer_preload}

    def _build(self, s0: float, v0: float):
        p = self.p
        self._paused_state = None        # see _body_state
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        ref, mass, inert = self._layout()
        self._ref, self._mass, self._inert = ref, mass, inert
        bodies, nodes = [], []
        for b in range(wf.N_BODIES):
            body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=mass[b], inertiaTensor=np.diag(inert[b])),
                                       referencePosition=list(ref[b]), gravity=[0.0, 0.0, -G],
                                       nodeType=exu.NodeType.RotationRxyz)
            bodies.append(body)
            nodes.append(mbs.GetObject(body)["nodeNumber"])
        self._bodies, self._nodes = bodies, nodes

        pre = self._preloads()

        def spring(b0, b1, point, kt, kr, beta, preload, roll_damping=0.0, lateral_damping=0.0):
            """b1 above b0; the preload is an offset of the spring in b0's frame (it turns with the bodies)."""
            m0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=bodies[b0], localPosition=list(point - ref[b0])))
            m1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=bodies[b1], localPosition=list(point - ref[b1])))
            k, d = _diag6(kt, kr, beta)
            d[3, 3] += roll_damping
            d[1, 1] += lateral_damping
            offset = [0.0, 0.0, preload / kt[2], 0.0, 0.0, 0.0]
            return mbs.AddObject(RigidBodySpringDamper(markerNumbers=[m0, m1], stiffness=k.tolist(),
                                                       damping=d.tolist(), offset=offset,
                                                       useIntrinsicFormulation=False))
        #: Exudyn object numbers of the primary adapters, in axle-box order (for reaction outputs)
        self.primary_springs = []
        for k, box in enumerate(wf.AXLE_BOXES):
            sf = wf.SIDE_FRAMES[2 * (k // 4) + (k % 2)]
            self.primary_springs.append(spring(box, sf, ref[box], p.primary_stiffness, p.primary_rot_stiffness,
                                               p.primary_damping_ratio, pre["primary"],
                                               lateral_damping=p.primary_lateral_damping))
            ws = wf.WHEELSETS[k // 2]
            mbs.CreateRevoluteJoint(itemNumbers=[bodies[ws], bodies[box]], position=list(ref[box]),
                                    axis=[0.0, 1.0, 0.0], useGlobalFrame=True, show=False)
        for k, sf in enumerate(wf.SIDE_FRAMES):
            bol = wf.BOLSTERS[k // 2]
            point = np.array([ref[sf, 0], ref[sf, 1], p.spring_seat_height])
            spring(sf, bol, point, p.secondary_stiffness, p.secondary_rot_stiffness, p.secondary_damping_ratio,
                   pre["secondary"])
        for bol in wf.BOLSTERS:
            point = np.array([ref[bol, 0], 0.0, p.centre_plate_height])
            spring(bol, wf.CARBODY, point, p.centre_pin_stiffness, p.centre_pin_rot_stiffness,
                   p.centre_pin_damping_ratio, pre["centre"], p.side_bearer_roll_damping)

        # the generic element
        values, slopes, y0, dy = self.table.kernel_arguments()
        self._kargs = (np.ascontiguousarray(values), np.ascontiguousarray(slopes), float(y0), float(dy))
        self._side = np.array([0, 1] * 4, dtype=np.int64)
        self._cparams = np.array([p.friction, self.table.shear_modulus, p.creep_v_min, p.normal_damping])
        n_cp = p.carbody_mass * G / 2.0 - 2.0 * p.side_bearer_preload
        tmax = (p.side_bearer_friction * 2.0 * p.side_bearer_preload * p.side_bearer_half_spacing
                + 2.0 / 3.0 * p.centre_bowl_friction * n_cp * p.centre_bowl_radius)
        self._fric = np.array([WEDGE_LAWS[p.wedge_law], p.spring_seat_height, tmax, p.yaw_slip_rate])
        #: The equivalent element of one side frame's wedges (its friction part acts; see the module doc)
        self.wedge = EquivalentWedge.from_parameters(p.wedge_parameters(), smoothing=p.wedge_smoothing,
                                                     velocity_scale=p.wedge_slip_velocity)
        self._wedge_p = self.wedge.packed
        self._wedge_state = np.zeros((4, 4))
        self._wedge_out = np.zeros((4, 6))
        self._bearers = np.array([p.side_bearer_stiffness, p.side_bearer_preload, p.side_bearer_travel,
                                  p.side_bearer_stop_stiffness, p.side_bearer_half_spacing, p.centre_plate_height])
        self._misc = np.zeros(len(wf.MISC))
        self._misc[:4] = (self.rolling_radius(), RAIL_SPACING, p.coupling_offset,
                          p.coupler_height - p.carbody_cg_height)
        self._misc[wf.MISC.index("spin_solve")] = 1.0
        self._frame = np.array([0.0, float(s0), float(v0), 0.0])
        self._wheels = np.zeros((8, N_OUT))
        self._work = np.zeros((8, wf.N_WORK))
        self._f = np.zeros(wf.N_COORD)
        self._f1 = np.zeros(wf.N_COORD)
        self._jac = np.zeros((wf.N_COORD, wf.N_COORD))
        self._wheels_j = np.zeros((8, N_OUT))
        self._work_j = np.zeros((8, wf.N_WORK))
        self._wheels_o, self._work_o = np.zeros((8, N_OUT)), np.zeros((8, wf.N_WORK))
        cols = []
        for b in wf.WHEELSETS:
            cols += list(range(6 * b, 6 * b + 6))
        for b in wf.BOLSTERS:
            cols += [6 * b + 1, 6 * b + 2, 6 * b + 3, 6 * b + 5]
        for b in wf.SIDE_FRAMES:            # the wedges' strokes, vertical and lateral
            cols += [6 * b + 1, 6 * b + 2]
        cols += [6 * wf.CARBODY + j for j in (2, 3, 4, 5)]
        self._cols = np.array(sorted(cols), dtype=np.int64)
        # Rates: the stick-slip wedges depend on the strokes alone, so the bolsters' and side frames' rates
        # matter only for the bolsters' yaw friction (the Coriolis terms are negligible); the regularised law
        # depends on the strokes' rates. 14 of 88 force evaluations fewer per Jacobian.
        if p.wedge_law == "elastoplastic":
            rate_free = {6 * b + j for b in wf.BOLSTERS for j in (1, 2, 3)} | {6 * b + j for b in wf.SIDE_FRAMES
                                                                           for j in (1, 2)}
            self._vcols = np.array([c for c in self._cols if c not in rate_free], dtype=np.int64)
        else:
            self._vcols = self._cols.copy()
        tb = self._tb
        # The geometry the wagon runs on: on a non-planar track (benchmark-straight: straight geometry carrying
        # a curvature profile for curving resistance only) it is straight and level, without cant, exactly as
        # the LTD core treats it; the curvature profile still enters the running resistance.
        if self.track.planar:
            self._geo_curvature, self._geo_cant = tb.curvature, tb.cant
        else:
            self._geo_curvature, self._geo_cant = np.zeros_like(tb.curvature), np.zeros_like(tb.cant)
        self._targs = (tb.ds, tb.tx, tb.x, tb.y, tb.ty, self._geo_curvature, self._geo_cant)
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, forceUserFunction=self._force_uf,
                                        jacobianUserFunction=self._jac_uf))
        mbs.Assemble()
        self._sc, self._mbs = sc, mbs
        self._ode2_index = np.concatenate([np.arange(mbs.GetNodeODE2Index(n), mbs.GetNodeODE2Index(n) + 6)
                                           for n in nodes])
        self._place(s0, v0)
        sd = mbs.systemData
        wf.wedge_rest(np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial))[self._ode2_index],
                      np.array(sd.GetODE2Coordinates_t(exu.ConfigurationType.Initial))[self._ode2_index],
                      self._ref, self._fric, self._wedge_state)

    def _args(self):
        return (self._ref, self._mass, self._inert, self._frame) + self._targs + self._kargs + (
            self._side, self._cparams, self._fric, self._wedge_p, self._wedge_state, self._wedge_out, self._bearers,
            self._misc, self.loads.t0, self.loads.coef)

    # Exudyn hands the user functions the coordinates as lists of floats: np.fromiter makes the arrays in 1 us
    # where np.asarray takes 3 (two a call, about two calls a step: 4 us of a 105 us step at rest).
    def _force_uf(self, mbs, t, item, q, qt):
        t -= self._shift
        wf.generalized_forces(np.fromiter(q, float), np.fromiter(qt, float), t, *self._args(), self._f, self._wheels,
                              self._work)
        return self._f

    def _jac_uf(self, mbs, t, item, q, qt, fq, fqt):
        t -= self._shift
        wf.jacobian(np.fromiter(q, float), np.fromiter(qt, float), t, *self._args(), self._cols, self._vcols, fq, fqt,
                    self._jac, self._f, self._f1, self._wheels_j, self._work_j)
        return self._jac

    # ---- initial placement on the track ----------------------------------------------------------------------
    def _track_pose(self, s0, x, y):
        """Lateral offset and heading [rad] (frame axes) of the track at frame point (x, y) for frame at s0."""
        tb = self._tb
        _, lat, psi = wf.track_under(x, y, s0, tb.ds, tb.x, tb.y, tb.tx, tb.ty)
        return lat, psi

    def _place(self, s0, v0):
        """Initial coordinates: every body on the track under its reference point, moving at v0."""
        q = np.zeros(wf.N_COORD)
        qt = np.zeros(wf.N_COORD)
        tb = self._tb
        ox, oy, tox, toy = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, s0)
        h0 = math.atan2(toy, tox)
        for b in range(wf.N_BODIES):
            x, yr, zr = self._ref[b]
            sb = s0 + x
            px, py, tx, ty = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, sb)
            dx, dy = px - ox, py - oy
            fx = math.cos(h0) * dx + math.sin(h0) * dy
            fy = -math.sin(h0) * dx + math.cos(h0) * dy
            psi = math.atan2(ty, tx) - h0
            phi = self._cant_roll(sb)
            # the body's reference point in the canted track frame at sb, expressed in the frame
            yc = yr * math.cos(phi) - zr * math.sin(phi)
            zc = yr * math.sin(phi) + zr * math.cos(phi)
            q[6 * b + 0] = fx - math.sin(psi) * yc - x
            q[6 * b + 1] = fy + math.cos(psi) * yc - yr
            q[6 * b + 2] = zc - zr
            q[6 * b + 3] = phi
            q[6 * b + 5] = psi
        # the carbody is the chord between the bogie pivots
        b1, b2 = wf.BOLSTERS
        for j in (0, 1, 2, 3):
            q[j] = 0.5 * (q[6 * b1 + j] + q[6 * b2 + j])
        q[5] = math.atan2(q[6 * b1 + 1] - q[6 * b2 + 1], self._ref[b1, 0] - self._ref[b2, 0] + q[6 * b1] - q[6 * b2])
        # carbody: its CoM is higher than the bolsters', shift it along the cant
        phi = q[3]
        q[1] += -(self._ref[0, 2] - self._ref[b1, 2]) * math.sin(phi)
        q[2] += (self._ref[0, 2] - self._ref[b1, 2]) * (math.cos(phi) - 1.0)
        # Velocities relative to the frame moving at v0: zero for bodies on the track (to first order).
        sd = self._mbs.systemData
        full = np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial))
        fullt = np.array(sd.GetODE2Coordinates_t(exu.ConfigurationType.Initial))
        full[self._ode2_index] = q
        fullt[self._ode2_index] = qt
        sd.SetODE2Coordinates(full, exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates_t(fullt, exu.ConfigurationType.Initial)

    def _cant_roll(self, s) -> float:
        """Roll [rad] of the rail-top plane about the centre line at s: the outer rail is raised."""
        tb = self._tb
        c = interp_linear(tb.ds, self._geo_cant, s)
        k = sum(interp_linear(tb.ds, self._geo_curvature, s + d) for d in (0.0, 0.5, -0.5))    # as wagon_forces
        return -(1.0 if k >= 0.0 else -1.0) * math.asin(c / RAIL_SPACING)

    # ---- per solver step --------------------------------------------------------------------------------------
    def rolling_radius(self) -> float:
        """Rolling radius [m] of the centred wheelset's tread contacts (mean of both wheels): ``r0`` of the force
        law, where its spin solve starts (``V / r0``) and about which the cant ramp's roll rate is compensated.
        The nominal 0.46 m differs by 2e-4, as a start that costs the solve a step for every wheelset."""
        from wagon_exudyn.wheel_rail.contact_kernel import column
        t = self.table
        i0 = int(round(-t.y0 / t.dy)) if hasattr(t, "y0") else t.values.shape[0] // 2
        return 0.5 * float(t.values[i0, column("rolling_radius", 0, 0)] + t.values[i0, column("rolling_radius", 1, 0)])

    def _body_state(self):
        """The bodies' coordinates and rates (read-only arrays: callers share them while the solve is paused).

        Read once per pause: the master reads the carbody's motion there, and the next step's
        :meth:`_on_step` starts from the same state (the solver has not moved), so it takes these and clears
        them. :meth:`set_state` clears them too.
        """
        c = self._paused_state
        if c is None:
            sd = self._mbs.systemData
            c = self._paused_state = (sd.GetODE2Coordinates()[self._ode2_index],
                                      sd.GetODE2Coordinates_t()[self._ode2_index])
        return c

    def _frame_at(self, t):
        """The frame's position [m] and speed [m/s] at ``t`` [s] (start_of_step moves it by the same formula)."""
        t0, s0, v0, a_f = self._frame.tolist()
        tau = t - t0
        return s0 + v0 * tau + 0.5 * a_f * tau * tau, v0 + a_f * tau

    def _on_step(self, t):
        t -= self._shift
        q, qt = self._body_state()
        self._paused_state = None        # the solver moves on from here
        # The previous step has converged at q: the wedges' stick-slip state, the frame, the energy accounts
        # and this step's running resistance, in one compiled call (wagon_exudyn.wagon.step_start). The coupler work
        # is booked there too unless a drive or a kinematic input set this step's loads first (below).
        plain = (self.speed is None or self.coupler_force == 0.0) and self._links is None
        s, v, self.dissipated, self.resistance_work, work = start_of_step(
            t, q, qt, self._ref, self._fric, self._wedge_p, self._wedge_state, self._frame, self._wheels, _DISS,
            self.step_size, self.use_resistance, self._davis_arr, self.p.total_mass, self._curving_coef, self._tb.ds,
            self._tb.curvature, self._tb.gradient, self._misc, _RESISTANCE, plain, self.p.coupling_offset,
            self.loads.t0, self.loads.coef, self.dissipated, self.resistance_work, self.coupler_work)
        # EN 14363's 2 m sliding mean of Y/Q, online: the wheel forces of the step just finished (the solver's
        # last evaluation) against the distance run (a lifted wheel counts as Y/Q = 0), every 5th step (5 mm
        # apart at 1 m/s, 0.1 m at 80 km/h: fine for a 2 m window)
        self._n_steps += 1
        if self._n_steps % 5 == 0:
            self._yq_2m.push_y_q(s, self._wheels, _Y, _Q)
        if plain:
            self.coupler_work = work
            return
        if self.speed is not None and self.coupler_force != 0.0:
            self._set_drive_coupler_loads(t, q)
        if self._links is not None:
            self._apply_neighbour_kinematics(t, s, v)
        self._account_power(t, self.step_size, self._coupling_velocities(v, qt))

    def resistance(self, s: float, v: float) -> float:
        """Running resistance [N] along the track (eqs. 2-4 as the LTD core, resistance factor 1)."""
        tb = self._tb
        return running_resistance(s, v, self._davis_arr, self.p.total_mass, self._curving_coef, tb.ds, tb.curvature,
                                  tb.gradient)

    def _set_drive_coupler_loads(self, t, q):
        """Constant coupler force along the chords to identical neighbours one vehicle spacing away."""
        tb = self._tb
        s_c = self._frame_at(t)[0] + q[0]
        ends = []
        for sign in (1.0, -1.0):
            own = self._coupling_point_global(s_c, sign)
            other = self._coupling_point_global(s_c + sign * self.vehicle_spacing, -sign)
            d = np.subtract(other, own)
            d /= np.linalg.norm(d)
            _, _, tx, ty = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, s_c + sign * self.p.coupling_offset)
            n = math.hypot(tx, ty)
            tx, ty = tx / n, ty / n
            # force on this wagon: tension pulls towards the neighbour
            fvec = self.coupler_force * d
            ends.append([fvec[0] * tx + fvec[1] * ty, -fvec[0] * ty + fvec[1] * tx])
        self.loads.set(t, [ends[0]], [ends[1]])

    def _coupling_point_global(self, s_centre, sign):
        """Global coupling point of a vehicle centred at s_centre whose body is the chord of its pivots."""
        tb = self._tb
        a = 0.5 * self.p.bogie_centres
        f = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, s_centre + a)
        r = point_and_tangent(tb.ds, tb.x, tb.y, tb.tx, tb.ty, s_centre - a)
        mid = np.array([0.5 * (f[0] + r[0]), 0.5 * (f[1] + r[1])])
        ax = np.array([f[0] - r[0], f[1] - r[1]])
        ax /= np.linalg.norm(ax)
        return mid + sign * self.p.coupling_offset * ax

    # ---- WagonUnit ------------------------------------------------------------------------------------------
    def initialize(self, t0: float, s0: float, v0: float):
        limit = float(self.track.speed_limit(s0))
        if self.speed is not None:
            if not 0.0 <= self.speed <= 1.1 * limit:
                raise ModelError(f"DetailedWagon.speed_kmh: {self.speed * 3.6:.1f} km/h is not allowed at s = "
                                 f"{s0} m; the track allows {limit * 3.6:.1f} km/h (+10 %)")
            v0 = self.speed
        if not -0.5 * self.p.carbody_length <= s0 <= self.track.length:
            raise ModelError(f"DetailedWagon.initialize: s0 = {s0} m is not allowed; it must lie on the track "
                             f"(0..{self.track.length} m)")
        self._build(s0, v0)
        self._frame[:] = (t0, s0, v0, 0.0)
        if self.speed is not None:
            self._misc[4:10] = (1.0, s0, t0, self.speed, 2.0e5, 2.0e5)    # 200 kN/m, 200 kN s/m
        self.coupler_work = 0.0
        self.resistance_work, self.dissipated = 0.0, 0.0
        self._yq_2m, self._n_steps = SlidingMean(8, 2.0), 0
        ss = quiet_settings(self.step_size)
        # Measured on benchmark-curved's R = 200 m curve (benchmarks/wagon.py): the sparse solver and an earlier
        # Jacobian update when modified Newton contracts slowly (flange contact) cut the cost by 30 %.
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.timeIntegration.newton.modifiedNewtonContractivity = 0.1
        self._settings = ss
        self._start_solve(self._mbs, ss, t0)
        return self

    def wheel_forces(self) -> np.ndarray:
        """Kernel outputs (8, N_OUT) of the 8 wheels at the current state (columns: contact_kernel.OUT)."""
        q, qt = self._body_state()
        # own scratch: the solver's (and its spin-solve starts) stay untouched by output evaluations
        wf.generalized_forces(q, qt, self.time, *self._args(), self._f1, self._wheels_o, self._work_o)
        return self._wheels_o.copy()

    def wedge_forces(self) -> dict:
        """The wedges of the 4 side frames (arrays (4,), order :data:`wagon_forces.SIDE_FRAMES`) now.

        ``stroke`` m (bolster against side frame along its columns, up positive, 0 at the static position),
        ``rate`` m/s, ``friction`` N (on the bolster, up positive: the force the last step converged with),
        ``anchor`` m and ``slip`` (0 stuck, +1 sliding in compression, -1 in extension) of the stick-slip state
        that step ran with (the next step advances it before it runs); the same laterally (along the side frame's
        y axis, to the left): ``lateral_stroke`` m, ``lateral_rate`` m/s, ``lateral_friction`` N,
        ``lateral_anchor`` m, ``lateral_slip``."""
        self.wheel_forces()           # evaluates the wedges now (output scratch: the solver's stays untouched)
        out, st = self._wedge_out, self._wedge_state
        return {"stroke": out[:, 0].copy(), "rate": out[:, 1].copy(), "friction": out[:, 2].copy(),
                "anchor": st[:, 0].copy(), "slip": st[:, 1].copy(), "lateral_stroke": out[:, 3].copy(),
                "lateral_rate": out[:, 4].copy(), "lateral_friction": out[:, 5].copy(),
                "lateral_anchor": st[:, 2].copy(), "lateral_slip": st[:, 3].copy()}

    def outputs(self) -> dict:
        """The wagon now: ``time`` s; carbody ``s`` m (arc position), ``v`` m/s, ``a`` m/s^2 (along the track);
        ``coupler_work`` J; ``kinetic`` J (:meth:`kinetic_energy`); ``resistance_work`` J taken by the running
        resistance and ``dissipated`` J by wheel-rail creep since initialize (the suspension's dampers and
        friction, a small part on these runs, are not counted); per wheel (order
        :data:`WHEELS`) ``wheel_Q`` N (up), ``wheel_Y`` N (towards the track centre), ``Y_Q`` (NaN for a lifted
        wheel), ``dQ_Q`` (against Q0), ``flange_force`` N, ``clamped`` (1: outside the contact table); per
        axle ``track_shift_force`` N (lateral force of the axle on the track, to the left positive) and
        ``lateral`` m (wheelset centre in the frame); ``coupler_force`` (2 ends, long/lat) N now applied;
        ``resistance`` N."""
        q, qt = self._body_state()
        s_f, v_f = self._frame_at(self.time)
        wheels = self.wheel_forces()
        qw, yw = wheels[:, _Q], wheels[:, _Y]
        q0 = self.p.static_wheel_load
        with np.errstate(divide="ignore", invalid="ignore"):
            yq = np.where(qw > 0, yw / qw, np.nan)          # undefined for a lifted wheel
        fy_track = -(wheels[0::2, 1] + wheels[1::2, 1])
        acc = np.array(self._mbs.systemData.GetODE2Coordinates_tt())[self._ode2_index]
        kinetic = self.kinetic_energy(q, qt, v_f)
        return {"time": self.time, "s": float(s_f + q[0]), "v": float(v_f + qt[0]),
                "a": float(self._frame[3] + acc[0]), "coupler_work": self.coupler_work, "kinetic": kinetic,
                "resistance_work": self.resistance_work, "dissipated": self.dissipated,
                "wheel_Q": qw, "wheel_Y": yw, "Y_Q": yq, "dQ_Q": (qw - q0) / q0, "track_shift_force": fy_track,
                "coupler_force": self.loads.at(self.time), "resistance": float(self._misc[_RESISTANCE]),
                "flange_force": wheels[:, _NFL], "clamped": wheels[:, _CLAMP],
                "lateral": q[1::6][list(wf.WHEELSETS)].copy()}

    def take_y_q_2m_peak(self) -> np.ndarray:
        """Largest 2 m sliding mean of Y/Q per wheel (EN 14363; order :data:`WHEELS`) since the previous call,
        from every solver step (the output samples of a train run are too far apart for a 2 m window)."""
        return self._yq_2m.take_peak()

    def kinetic_energy(self, q, qt, v_f) -> float:
        """Kinetic energy [J] of the 19 bodies: translation and rotation, absolute (the frame's motion
        included). The wheelsets' spin is quasi-static, without inertia in the model (as in the LTD core, whose
        vehicles carry no rotating mass), so it holds no energy."""
        v_abs = self._absolute_velocities(q, qt, v_f)
        e = 0.5 * float(np.sum(self._mass * np.sum(v_abs ** 2, axis=1)))
        return e + wf.rotational_energy(q, qt, self._inert, self._frame_rate(v_f))

    def motion(self):
        """The carbody's ``time`` s, ``s`` m, ``v`` m/s, ``a`` m/s^2 as in :meth:`outputs`, without the wheel
        forces and energies (what the master reads every macro-step)."""
        return CarbodyMotion(self.time, *self._carbody(3))

    def _carbody(self, n: int) -> tuple:
        q, qt = self._body_state()       # the carbody's longitudinal coordinate is the first
        s_f, v_f = self._frame_at(self.time)
        s, v = s_f + q.item(0), v_f + qt.item(0)
        if n == 2:
            return s, v
        return s, v, self._frame.item(3) + self._mbs.systemData.GetODE2Coordinates_tt()[self._ode2_index[0]].item()

    def _frame_rate(self, v_f) -> float:
        """The frame's rate of turn [rad/s] now, at its speed ``v_f`` [m/s]."""
        return float(interp_linear(self._tb.ds, self._geo_curvature, self._frame_at(self.time)[0])) * v_f

    def _absolute_velocities(self, q, qt, v_f):
        """Absolute velocities (19, 3) [m/s] of the bodies' centres in the frame axes."""
        om = self._frame_rate(v_f)
        pos = self._ref + q.reshape(-1, 6)[:, :3]
        vel = qt.reshape(-1, 6)[:, :3].copy()
        vel[:, 0] += v_f - om * pos[:, 1]
        vel[:, 1] += om * pos[:, 0]
        return vel

    @property
    def coupling_offset(self) -> float:
        """Distance [m] from the carbody centre to each coupling point."""
        return self.p.coupling_offset

    def coupling_point_velocities(self) -> np.ndarray:
        q, qt = self._body_state()
        return np.array(self._coupling_velocities(self.v_carbody(q, qt), qt))

    def _coupling_velocities(self, v, qt):
        """((front along, across), (rear along, across)) [m/s] of the coupling points for the carbody's speed
        ``v`` along the track and its rates ``qt`` in the frame."""
        off = self.p.coupling_offset
        return (v, qt[1] + qt[5] * off), (v, qt[1] - qt[5] * off)

    def v_carbody(self, q, qt) -> float:
        return float(self._frame_at(self.time)[1] + qt[0])

    def get_state(self):
        """Coordinates, velocities, Lagrange multipliers, frame, coupler work, step, coupler loads, the wedges'
        stick-slip state, the accelerations, and what the next step's start books from the last one: the
        wheels' forces of the last evaluation, the Y/Q sliding mean and the step count that paces its samples
        (a macro-step redone from here books as the first attempt did, not on top of it).

        Generalized-alpha's internal (algorithmic) accelerations are not restorable: a restored run continues to
        about 1e-7 (FACTS.md). Restoring the accelerations (the next step's Newton start) cuts that difference
        about 20 times; it matters with the stuck wedges, whose 335 MN/m turn 0.1 um into 30 N of friction."""
        sd = self._mbs.systemData
        return (np.array(sd.GetODE2Coordinates()), np.array(sd.GetODE2Coordinates_t()),
                np.array(sd.GetAECoordinates()), self._frame.copy(), self.coupler_work,
                self._step, self.loads.t0, self.loads.coef.copy(), self._links_state(),
                (self.resistance_work, self.dissipated), self._wedge_state.copy(),
                np.array(sd.GetODE2Coordinates_tt()), (self._wheels.copy(), self._yq_2m.get_state(), self._n_steps))

    def set_state(self, saved):
        q, qt, ae, frame, w, step, lt0, lcoef, links, (self.resistance_work, self.dissipated), wedges, qtt, books = \
            saved
        wheels, y_q, self._n_steps = books
        self._wheels[:] = wheels
        self._yq_2m.set_state(y_q)
        self._set_links_state(links)
        self._wedge_state[:] = wedges
        set_coordinates(self._mbs, q, qt, ae, qtt)
        self._paused_state = None
        self._frame[:] = frame
        self.coupler_work = w
        self.loads.set(lt0, lcoef[0], lcoef[1])
        self._rewind(step)
