"""Wheel-rail contact of a wheelset on a track: contact points, precomputed tables and the force law.

Frames and signs (see also :mod:`wagon_exudyn.wheel_rail.geometry` and :mod:`wagon_exudyn.wheel_rail.profiles`)
------------------------------------------------------------------------------------------
- Track frame: ``x`` forward, ``y`` to the left, ``z`` up, origin on the track centre line in the plane of
  the rail tops. The **right wheel runs on the right rail, at negative y**; the left wheel at positive ``y``.
- Wheelset lateral displacement ``y``: positive to the left. Yaw: positive about ``z`` (heading to the left).
  Roll: positive about ``x``, which lifts the left wheel.
- ``y_rail``/``y_wheel``: lateral coordinates of a contact point in the rail's/wheel's own profile frame,
  positive towards the field side (so flange contact has negative ``y_wheel`` and ``y_rail``), m.
- Contact angle: angle of the contact plane to the track plane, positive when the rail's normal leans towards
  the track centre (tread conicity and flange contact give positive angles), rad. The contact angles of the
  two wheels mirror each other: ``delta_right(y) = delta_left(-y)``.
- Rolling radius difference: ``r_left - r_right``, positive for ``y > 0``.

Typical use::

    from wagon_exudyn.wheel_rail.profiles import s1002, uic60
    from wagon_exudyn.wheel_rail.contact import wheelset_contact, ContactTable
    c = wheelset_contact(s1002(), uic60(), y=0.004, yaw=0.002)
    c.left.contact_angle, c.right.rolling_radius, c.roll
    table = ContactTable(s1002(), uic60())      # for the time loop: table.forces(...)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail import geometry
from wagon_exudyn.wheel_rail.contact_kernel import (COLUMNS, N_OUT, OUT, POINT_COLUMNS, column, contact_forces,
                                         contact_forces_reference)
from wagon_exudyn.wheel_rail.creep import kalker_coefficients
from wagon_exudyn.wheel_rail.hertz import (STEEL_POISSON, STEEL_SHEAR_MODULUS, contact_modulus, hertz_constants,
                                hertz_stiffness)
from wagon_exudyn.wheel_rail.profiles import Profile

#: Sides in the order the tables and the force law use: 0 right, 1 left (sign +1 is the left wheel).
SIDES = ("right", "left")
_SIGN = {"right": -1, "left": 1}
#: Zones of a wheel: 0 tread, 1 flange.
ZONES = ("tread", "flange")
#: Yaw angle used to measure how yaw changes a zone's gap and moves its contact point, rad.
_YAW_PROBE = 5e-3
#: Points of a wheel farther from contact than this are not reported by :func:`wheelset_contact`, m.
REPORT_GAP = 1e-3


@dataclass(frozen=True)
class ContactPoint:
    """One contact point (or a near-contact point with ``gap > 0``) of a wheel, SI units.

    Attributes
    ----------
    y_rail, z_rail : float
        Position in the rail profile's own frame, m.
    y_wheel, z_wheel : float
        Position in the wheel profile's own frame, m.
    x, y, z : float
        Position in the track frame, m (``x`` is non-zero with yaw: the contact leads or trails the axle).
    contact_angle : float
        rad, see the module docstring.
    rolling_radius : float
        Distance from the axle to the point, m.
    gap : float
        Normal distance between wheel and rail at the point, m; 0 where they touch.
    wheel_curvature, rail_curvature : float
        Lateral curvatures of the profiles at the point, 1/m, convex positive.
    wheel_rolling_curvature : float
        Curvature of the wheel in the rolling direction, ``cos(profile angle)/radius``, 1/m.
    """
    y_rail: float
    z_rail: float
    y_wheel: float
    z_wheel: float
    x: float
    y: float
    z: float
    contact_angle: float
    rolling_radius: float
    gap: float
    wheel_curvature: float
    rail_curvature: float
    wheel_rolling_curvature: float

    @property
    def relative_curvatures(self) -> tuple[float, float]:
        """Hertz's relative curvatures (A along the rolling direction, B lateral), 1/m."""
        return 0.5 * self.wheel_rolling_curvature, 0.5 * (self.wheel_curvature + self.rail_curvature)


@dataclass(frozen=True)
class WheelContact:
    """The contact of one wheel: its points sorted by gap; the first is in contact.

    ``y_rail``, ``y_wheel``, ``contact_angle`` and ``rolling_radius`` are those of the first point. A
    second point with a gap of (nearly) zero is two-point contact, e.g. tread and flange.
    """
    side: str
    points: tuple[ContactPoint, ...]

    @property
    def point(self) -> ContactPoint:
        return self.points[0]

    @property
    def y_rail(self) -> float:
        return self.points[0].y_rail

    @property
    def y_wheel(self) -> float:
        return self.points[0].y_wheel

    @property
    def contact_angle(self) -> float:
        return self.points[0].contact_angle

    @property
    def rolling_radius(self) -> float:
        return self.points[0].rolling_radius

    def two_point(self, tolerance: float = 1e-5) -> bool:
        """True if a second point lies within ``tolerance`` (m) of contact."""
        return len(self.points) > 1 and self.points[1].gap <= tolerance


@dataclass(frozen=True)
class WheelsetContact:
    """Rigid contact of a wheelset on its track at one lateral displacement and yaw.

    Attributes
    ----------
    y, yaw : float
        The pose asked for, m and rad.
    roll : float
        Roll angle of the wheelset, rad (positive lifts the left wheel).
    height : float
        Height of the axle centre above the plane of the rail tops, m.
    vertical_shift : float
        Rise of the axle centre relative to the centred wheelset (y = 0, yaw = 0), m.
    right, left : WheelContact
    """
    y: float
    yaw: float
    roll: float
    height: float
    vertical_shift: float
    right: WheelContact
    left: WheelContact

    @property
    def rolling_radius_difference(self) -> float:
        """``r_left - r_right`` of the points in contact, m."""
        return self.left.rolling_radius - self.right.rolling_radius


@dataclass(frozen=True)
class _Setup:
    wheel: geometry.PlacedWheel
    rail: geometry.PlacedRail
    flange_start: float      # wheel profile coordinate where the flange zone begins (u < flange_start), m


_SETUPS: dict = {}


def _setup(wheel: Profile, rail: Profile, gauge, flange_back, r0, rail_inclination) -> _Setup:
    """Placed profiles for one wheel/rail pair and track, cached (profiles are immutable)."""
    key = (id(wheel), id(rail), float(gauge), float(flange_back), float(r0), float(rail_inclination))
    hit = _SETUPS.get(key)
    if hit is not None and hit[0] is wheel and hit[1] is rail:
        return hit[2]
    if not isinstance(wheel, Profile) or not isinstance(rail, Profile):
        raise ModelError("wheel and rail must be Profile objects (see wagon_exudyn.wheel_rail.profiles)")
    pw = geometry.PlacedWheel(wheel, flange_back, r0)
    pr = geometry.PlacedRail(rail, gauge, rail_inclination)
    setup = _Setup(pw, pr, flange_zone_start(pw))
    if len(_SETUPS) > 16:
        _SETUPS.pop(next(iter(_SETUPS)))
    _SETUPS[key] = (wheel, rail, setup)   # keeping the profiles alive keeps their ids unique
    return setup


def flange_zone_start(wheel: geometry.PlacedWheel, angle: float = np.radians(45.0)) -> float:
    """Wheel profile coordinate where the flange begins: the first point, going from the taping line towards the
    flange, where the profile is steeper than ``angle`` (45 deg, between tread and flange contact angles)."""
    g = wheel.grid
    steep = (g < 0.0) & (wheel.profile_slope(g) >= np.tan(angle))
    if not np.any(steep):
        return float(wheel.u_min) - 1.0      # no flange: everything is tread
    return float(g[steep].max())


def _contact_point(p: geometry.ZonePoints, i: int) -> ContactPoint:
    return ContactPoint(
        y_rail=float(p.y_rail[i]), z_rail=float(p.z_rail[i]), y_wheel=float(p.u[i]), z_wheel=float(p.z_wheel[i]),
        x=float(p.x[i]), y=float(p.y[i]), z=float(p.z[i]), contact_angle=float(p.contact_angle[i]),
        rolling_radius=float(p.rolling_radius[i]), gap=max(float(p.gap[i]), 0.0),
        wheel_curvature=float(p.wheel_curvature[i]), rail_curvature=float(p.rail_curvature[i]),
        wheel_rolling_curvature=float(p.wheel_rolling_curvature[i]))


def wheelset_contact(wheel: Profile, rail: Profile, y: float, yaw: float = 0.0, gauge: float = 1.435,
                     flange_back: float = 1.360, r0: float = 0.46, rail_inclination: float = 1 / 40
                     ) -> WheelsetContact:
    """Rigid contact points of both wheels of a wheelset displaced by ``y`` and yawed by ``yaw``.

    The wheelset rolls and rises until both wheels touch their rails without penetration; the contact search
    follows the trace line of each wheel, so it is exact for any yaw.

    Parameters
    ----------
    wheel, rail : Profile
        The same profiles serve both sides (the code mirrors them).
    y : float
        Lateral displacement of the wheelset relative to the track centre line, m, positive to the left.
    yaw : float
        Yaw angle, rad.
    gauge : float
        Track gauge measured 14 mm below the top of the rails, m.
    flange_back : float
        Distance between the wheels' flange backs, m.
    r0 : float
        Wheel radius at the wheel profile's origin, m.
    rail_inclination : float
        Rail inclination as a slope (1/40); 0 for a rail profile that is already inclined.

    Returns
    -------
    WheelsetContact
        Both wheels' contact points (with ``y_rail``, ``contact_angle``, ``rolling_radius``, ...), the roll
        angle and the vertical shift. Points within 1 mm of contact are listed too (two-point contact).
    """
    if not (np.isfinite(y) and abs(y) < 0.05):
        raise ModelError(f"wheelset_contact.y: {y} m is not allowed; it must be a lateral displacement "
                         f"below 0.05 m in magnitude")
    if not (np.isfinite(yaw) and abs(yaw) < 0.1):
        raise ModelError(f"wheelset_contact.yaw: {yaw} rad is not allowed; it must be below 0.1 rad in magnitude")
    s = _setup(wheel, rail, gauge, flange_back, r0, rail_inclination)
    pose = geometry.solve_rigid(s.wheel, s.rail, np.array([y, 0.0]), np.array([yaw, 0.0]))
    wheels = {}
    for name in SIDES:
        side = _SIGN[name]
        pts = geometry.local_minima(s.wheel, s.rail, side, float(y), float(pose.height[0]), float(pose.roll[0]),
                                    float(yaw), max_gap=REPORT_GAP)
        if pts.u.size == 0:
            raise ModelError(f"wheelset_contact: no contact found on the {name} wheel at y = {y} m")
        geometry.check_coverage(s.wheel, s.rail, pts, np.full(pts.u.size, y), np.full(pts.u.size, yaw), name)
        wheels[name] = WheelContact(name, tuple(_contact_point(pts, i) for i in range(pts.u.size)))
    return WheelsetContact(y=float(y), yaw=float(yaw), roll=float(pose.roll[0]), height=float(pose.height[0]),
                           vertical_shift=float(pose.height[0] - pose.height[1]),
                           right=wheels["right"], left=wheels["left"])


@dataclass(eq=False)
class ContactTable:
    """Contact geometry of a wheelset precomputed over lateral displacement, and its force law.

    The table holds, at lateral displacements ``y`` from ``-y_max`` to ``y_max`` spaced ``dy``:

    - the rigid contact (both wheels touching): roll, axle height, and per wheel the contact point's
      ``y_wheel``, ``y_rail``, contact angle and rolling radius (for plots and conicity);
    - per wheel and zone (tread, flange) the data of the force law: the zone's gap, its equivalent contact
      point under a reference approach ``patch_depth`` (:class:`wagon_exudyn.wheel_rail.geometry.PatchPoints`), how yaw
      changes the gap and moves the point, Hertz's constants and Kalker's coefficients.

    Between the nodes, values are interpolated by monotone piecewise cubic Hermite polynomials (PCHIP): the
    interpolant and its first derivative are continuous (an implicit integrator sees no jumps) and it does not
    overshoot where the contact jumps between parts of the profiles.

    Parameters
    ----------
    wheel, rail : Profile
    gauge, flange_back, r0, rail_inclination : float
        As for :func:`wheelset_contact`.
    y_max : float
        Half-range of lateral displacement, m. Outside it the force law clamps ``y`` and flags it.
    dy : float
        Spacing of the nodes, m.
    patch_depth : float
        Reference approach of the loaded patch, m. Default 5e-5 m: about 0.55 times the Hertz approach of a
        100 kN wheel on an S1002/UIC60 tread (0.1 mm), the reduction of Kik and Piotrowski's virtual
        penetration (Proc. IMechE F 210, 1996). 0 uses the closest rigid point of each zone instead.
    flange_start : float, optional
        Wheel profile coordinate where the flange zone begins (``y_wheel`` below it is flange), m; default: in
        the middle of the contact-free band around the point where the flange reaches 45 deg.
    shear_modulus, poisson : float
        Material of wheel and rail, Pa and 1.
    """

    wheel: Profile
    rail: Profile
    gauge: float = 1.435
    flange_back: float = 1.360
    r0: float = 0.46
    rail_inclination: float = 1 / 40
    y_max: float = 0.012
    dy: float = 1e-4
    patch_depth: float = 5e-5
    flange_start: float | None = None
    shear_modulus: float = STEEL_SHEAR_MODULUS
    poisson: float = STEEL_POISSON
    y: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        if not 1e-3 <= self.y_max <= 0.03:
            raise ModelError(f"ContactTable.y_max: {self.y_max} m is not allowed; it must be between 0.001 and "
                             f"0.03 m")
        if not 1e-5 <= self.dy <= 1e-3:
            raise ModelError(f"ContactTable.dy: {self.dy} m is not allowed; it must be between 1e-5 and 1e-3 m")
        if not 0.0 <= self.patch_depth <= 1e-3:
            raise ModelError(f"ContactTable.patch_depth: {self.patch_depth} m is not allowed; it must be between "
                             f"0 and 1e-3 m")
        s = _setup(self.wheel, self.rail, self.gauge, self.flange_back, self.r0, self.rail_inclination)
        self._placed_wheel, self._placed_rail = s.wheel, s.rail
        n = int(round(self.y_max / self.dy))
        self.y = self.dy * np.arange(-n, n + 1)
        self.y0 = float(self.y[0])
        pose = geometry.solve_rigid(s.wheel, s.rail, self.y, np.zeros_like(self.y))
        self.roll, self.height = pose.roll, pose.height
        self.rigid = {}
        for name in SIDES:
            pts = geometry.zone_points(s.wheel, s.rail, _SIGN[name], geometry.WHOLE_WHEEL, pose.y, pose.height,
                                       pose.roll, pose.yaw)
            geometry.check_coverage(s.wheel, s.rail, pts, pose.y, pose.yaw, name)
            self.rigid[name] = pts
        if self.flange_start is None:
            self.flange_start = self._automatic_flange_start(s)
        self._build_force_columns(s, pose)

    # ----------------------------------------------------------------------------------------------------------
    def _contact_free_band(self, s: _Setup) -> tuple[float, float]:
        """The band of the wheel profile around the flange's 45 deg point that no rigid contact touches, m."""
        u45 = s.flange_start
        used = np.concatenate([self.rigid[n].u for n in SIDES])
        below, above = used[used < u45], used[used >= u45]
        if below.size == 0 or above.size == 0:
            return u45, u45
        return float(below.max()), float(above.min())

    def _automatic_flange_start(self, s: _Setup) -> float:
        """Middle of the contact-free band around the flange's 45 deg point (the point itself if there is none)."""
        lo, hi = self._contact_free_band(s)
        return 0.5 * (lo + hi) if hi - lo > 1e-3 else s.flange_start

    def _build_force_columns(self, s: _Setup, pose: geometry.RigidPose):
        # The border penalty tapers over up to 2 mm, within the contact-free band so that no rigid contact
        # is penalised.
        lo, hi = self._contact_free_band(s)
        free = min(self.flange_start - lo, hi - self.flange_start)
        self.zone_taper = float(np.clip(0.8 * free, 0.0, 2e-3)) if free > 0 else 5e-4
        zones = (geometry.Zone(lo=self.flange_start, taper=self.zone_taper),
                 geometry.Zone(hi=self.flange_start, taper=self.zone_taper))
        values = np.zeros((self.y.size, len(COLUMNS)))
        values[:, column("height")] = pose.height
        values[:, column("roll")] = pose.roll
        self.zone_points = {}
        for si, name in enumerate(SIDES):
            for zi, zone in enumerate(ZONES):
                data = self._zone_data(s, pose, _SIGN[name], zones[zi], (name, zone))
                for key in POINT_COLUMNS:
                    values[:, column(key, si, zi)] = data[key] if data else (1.0 if key == "gap" else 0.0)
        self.values = values
        self.slopes = np.column_stack([PchipInterpolator(self.y, values[:, j]).derivative()(self.y)
                                       for j in range(values.shape[1])])

    def _zone_data(self, s: _Setup, pose: geometry.RigidPose, side: int, window: geometry.Zone, key) -> dict | None:
        """Force-law columns of one wheel zone at every node, or None if the zone never sees the rail."""
        if not np.any(window.mask(s.wheel.grid)):
            return None
        yaw_probe = np.full(self.y.size, _YAW_PROBE)
        with np.errstate(invalid="ignore"):
            if self.patch_depth > 0:
                p = geometry.patch_points(s.wheel, s.rail, side, window, pose.y, pose.height, pose.roll,
                                          self.patch_depth)
            else:
                z = geometry.zone_points(s.wheel, s.rail, side, window, pose.y, pose.height, pose.roll, pose.yaw)
                p = geometry.PatchPoints(
                    gap=z.gap, u=z.u, lever_y=z.y - pose.y, lever_z=z.z - pose.height,
                    contact_angle=z.contact_angle, rolling_radius=z.rolling_radius,
                    rolling_curvature=z.wheel_rolling_curvature,
                    lateral_relative_curvature=0.5 * (z.wheel_curvature + z.rail_curvature))
            # Yaw: the zone's gap is even in yaw (mirror image in x), so one probe gives its second derivative;
            # the point leads or trails the axle in proportion to yaw.
            probe = geometry.zone_points(s.wheel, s.rail, side, window, pose.y, pose.height, pose.roll, yaw_probe)
            ym, pm, sm = geometry.mirrored(side, pose.y, pose.roll, yaw_probe)
            px, _, _ = geometry.trace_points(s.wheel, p.u, s.wheel.radius(p.u), s.wheel.dradius(p.u), ym,
                                             pose.height, pm, sm)
            yaw2 = 2.0 * (probe.gap - p.gap) / _YAW_PROBE ** 2
        self.zone_points[key] = p
        valid = np.isfinite(p.gap) & np.isfinite(p.contact_angle) & np.isfinite(p.lateral_relative_curvature)
        if not np.any(valid):
            return None
        a_rel = np.where(valid, 0.5 * p.rolling_curvature, 1.0)
        # Keep the ellipse within Kalker's table and away from a degenerate (conformal) B <= 0.
        b_rel = np.clip(np.where(valid, p.lateral_relative_curvature, 1.0), 0.01 * a_rel, 100.0 * a_rel)
        a_s, b_s, d_s = hertz_constants(a_rel, b_rel, contact_modulus(self.shear_modulus, self.poisson))
        c11, c22, c23 = kalker_coefficients(a_s / b_s, self.poisson)
        data = {"gap": p.gap, "lever_y": p.lever_y, "lever_z": p.lever_z, "contact_angle": p.contact_angle,
                "rolling_radius": p.rolling_radius, "yaw_lead": -px / _YAW_PROBE,
                "yaw_gap": np.where(np.isfinite(yaw2), yaw2, 0.0), "hertz_stiffness": hertz_stiffness(d_s),
                "a_star": a_s, "b_star": b_s, "c11": c11, "c22": c22, "c23": c23}
        # Where the zone sees no rail it is far from contact (gap 1 m); its other data are taken from the next
        # node where it does, so that the interpolation stays tame.
        idx = np.nonzero(valid)[0]
        fill = idx[np.clip(np.searchsorted(idx, np.arange(self.y.size)), 0, idx.size - 1)]
        out = {k: np.where(valid, np.asarray(v, dtype=float), np.asarray(v, dtype=float)[fill])
               for k, v in data.items()}
        out["gap"] = np.where(valid, np.minimum(p.gap, 1.0), 1.0)
        return out

    # ----------------------------------------------------------------------------------------------------------
    def lookup(self, y) -> dict:
        """Interpolated force-law data at lateral displacements ``y`` (m): ``{name: array (..., side, zone)}``
        for the per-point columns and ``{name: array}`` for ``height`` and ``roll``."""
        y = np.clip(np.asarray(y, dtype=float), self.y[0], self.y[-1])
        out = {}
        for name in ("height", "roll"):
            out[name] = PchipInterpolator(self.y, self.values[:, column(name)])(y)
        for name in POINT_COLUMNS:
            out[name] = np.stack([np.stack([PchipInterpolator(self.y, self.values[:, column(name, si, zi)])(y)
                                            for zi in range(len(ZONES))], axis=-1)
                                  for si in range(len(SIDES))], axis=-2)
        return out

    def rolling_radius_difference(self, y=None) -> np.ndarray:
        """``r_left - r_right`` of the rigid contact, m, at ``y`` (default: the nodes), linear between nodes."""
        dr = self.rigid["left"].rolling_radius - self.rigid["right"].rolling_radius
        return dr if y is None else np.interp(y, self.y, dr)

    def equivalent_conicity(self, amplitude, method: str = "regression"):
        """Equivalent conicity for wheelset amplitudes ``amplitude`` (m), EN 15302 (see :mod:`.conicity`)."""
        from wagon_exudyn.wheel_rail.conicity import equivalent_conicity
        return equivalent_conicity(self.y, self.rolling_radius_difference(), amplitude, r0=self.r0,
                                   half_contact_distance=self.half_contact_distance, method=method)

    @property
    def half_contact_distance(self) -> float:
        """Half the lateral distance between the two contact points of the centred wheelset, m."""
        i = int(np.argmin(np.abs(self.y)))
        return 0.5 * float(self.rigid["left"].y[i] - self.rigid["right"].y[i])

    # ----------------------------------------------------------------------------------------------------------
    def kernel_arguments(self):
        """``(values, slopes, y0, dy)``: the arrays the compiled force law :func:`contact_forces` reads."""
        return self.values, self.slopes, self.y0, self.dy

    def forces(self, side, state, mu: float = 0.3, v_min: float = 0.1, normal_damping: float = 0.0,
               reference: bool = False) -> np.ndarray:
        """Contact forces of wheels in one vectorised call (see :mod:`wagon_exudyn.wheel_rail.contact_kernel`).

        Parameters
        ----------
        side : array_like of int
            0 for a right wheel, 1 for a left wheel, one per row of ``state``.
        state : array_like, shape (n, 10)
            Wheelset pose and velocity relative to the track for each wheel: ``y, height, roll, yaw`` (m, m,
            rad, rad), ``vx, vy, vz`` (m/s) of the axle centre and ``wx, wy, wz`` (rad/s), the wheelset's
            angular velocity, all in the track frame.
        mu : float
            Friction coefficient.
        v_min : float
            Creepages are divided by ``max(|vx|, v_min)``, m/s.
        normal_damping : float
            Hunt-Crossley coefficient c in ``N = C delta^1.5 (1 + c d(delta)/dt)``, s/m.
        reference : bool
            Use the plain numpy implementation (the test oracle) instead of the compiled one.

        Returns
        -------
        numpy.ndarray, shape (n, N_OUT)
            Columns named in :data:`wagon_exudyn.wheel_rail.contact_kernel.OUT`.
        """
        side = np.ascontiguousarray(side, dtype=np.int64).ravel()
        state = np.ascontiguousarray(state, dtype=float)
        if state.ndim != 2 or state.shape[1] != 10 or state.shape[0] != side.size:
            raise ModelError(f"ContactTable.forces: state has shape {state.shape}; it must be (n, 10) with n = "
                             f"{side.size}, the number of sides given")
        if np.any((side != 0) & (side != 1)):
            raise ModelError("ContactTable.forces.side: only 0 (right) and 1 (left) are allowed")
        if not mu > 0:
            raise ModelError(f"ContactTable.forces.mu: {mu} is not allowed; it must be > 0")
        params = np.array([mu, self.shear_modulus, v_min, normal_damping])
        if reference:
            return contact_forces_reference(self, side, state, params)
        out = np.empty((side.size, N_OUT))
        contact_forces(self.values, self.slopes, self.y0, self.dy, side, state, params, out)
        return out


__all__ = ["ContactPoint", "WheelContact", "WheelsetContact", "wheelset_contact", "ContactTable", "SIDES",
           "ZONES", "OUT"]
