"""Named parameter sets of the detailed freight wagon (three-piece bogies), with the source of every value.

Inertias: the reference paper, Table 3; geometry: its Table 4 (gauge, bogie wheelbase, wheel radius, carbody
length, bogie centres). The paper gives no suspension data; those values come from open literature on
three-piece (Barber-type) bogies of 25-32 t axle load, or from first principles, as noted beside each.

Mass note: Table 3's carbody 122.5 t plus 2 bolsters, 4 side frames, 4 wheelsets (and 8 axle boxes) makes
about 131.3 t, 2.6 % more than the 128 t of the paper's Table 2 (the wagon of the LTD model). The detailed wagon
keeps Table 3 as published; the static wheel load Q0 follows from its own total mass.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

from ltd_core.constants import G
from ltd_core.errors import ModelError

#: Laws of the wedges' equivalent element (``WagonParameters.wedge_law``), by their code in the force element.
WEDGE_LAWS = {"elastoplastic": 0, "regularised": 1}


@dataclass(frozen=True)
class WagonParameters:
    """All parameters of the detailed wagon, SI units. Build one with :func:`freight_wagon` or
    :meth:`from_dict`; every field is checked on construction."""

    # --- inertia (paper, Table 3) -------------------------------------------------------------------------
    carbody_mass: float = 122500.0                       # kg, Table 3 "coach mass"
    carbody_inertia: tuple = (57200.0, 4033777.0, 4072636.0)   # kg m^2, Table 3 (Ixx, Iyy, Izz)
    bolster_mass: float = 365.0                          # kg, Table 3
    bolster_inertia: tuple = (175.0, 10.0, 176.0)        # kg m^2, Table 3
    side_frame_mass: float = 448.0                       # kg, Table 3
    side_frame_inertia: tuple = (100.4, 116.0, 116.0)    # kg m^2, Table 3
    wheelset_mass: float = 1500.0                        # kg, Table 3
    wheelset_inertia: tuple = (563.0, 134.0, 563.0)      # kg m^2, Table 3 (Iyy about the axle)
    # Not in Table 3: a tapered-roller bearing unit with its adapter, about 40 kg for a 6.5x12 in journal
    # (AAR class F catalogue masses 30-45 kg); inertia of a 0.25 m cube of that mass.
    axle_box_mass: float = 40.0                          # kg
    axle_box_inertia: tuple = (0.42, 0.42, 0.42)         # kg m^2, m a^2 / 6 with a = 0.25 m

    # --- geometry (paper, Table 4, and assumptions) -------------------------------------------------------
    gauge: float = 1.435                                 # m, Table 4
    bogie_wheelbase: float = 1.7                         # m, Table 4
    wheel_radius: float = 0.46                           # m, Table 4
    carbody_length: float = 15.0                         # m, Table 4
    bogie_centres: float = 9.15                          # m, Table 4 (distance between the bogie pivots)
    coupling_offset: float = 6.6                         # m, centre to coupling point (scenario wagon type)
    # Heights above the rail top. Carbody CoM of a loaded freight wagon: 1.8-2.2 m (UIC 530-2 assumes 2.0 m
    # for loaded wagons); coupler height 0.88 m (AAR coupler centre line 34.5 in over rail).
    carbody_cg_height: float = 2.0                       # m
    coupler_height: float = 0.88                         # m
    bolster_height: float = 0.65                         # m, CoM, from typical bolster drawings
    side_frame_height: float = 0.50                      # m, CoM, between journal (0.46) and spring seat
    centre_plate_height: float = 0.85                    # m, top of the bolster (centre bowl)
    spring_seat_height: float = 0.45                     # m, secondary spring nest mid-height (and wedges)
    # the side frames, their spring nests and wedges sit above the journals, under the bolster ends
    journal_half_spacing: float = 1.0                    # m, half distance of the journal centres (2.0 m)
    side_bearer_half_spacing: float = 0.635              # m, AAR side bearer spacing 50 in

    # --- primary suspension: adapters between axle box and side frame ------------------------------------
    # Longitudinal and vertical: the adapter in the pedestal jaw, 5-20 MN/m longitudinal and 100-500 MN/m
    # vertical for rubber-pad adapters of three-piece bogies (e.g. Wu & Wang; Iwnicki, Handbook of Railway
    # Vehicle Dynamics, ch. 3): middle values.
    # Lateral: the side frame hangs from the crowned roofs of its two adapters and swings laterally as a
    # pendulum, the classic lateral suspension of a three-piece bogie; its gravity stiffness W / L per adapter,
    # W = 153 kN (the sprung load on one adapter) and L = 0.3 m (adapter crown to spring seat), is 0.51 MN/m.
    # (A stiff 5 MN/m pad instead locks the bogie laterally once the wedges stick, and the wagon then hunts in
    # a limit cycle of +-3.5 mm at 45-90 km/h on straight track.)
    primary_stiffness: tuple = (1.0e7, 5.0e5, 2.0e8)     # N/m (x, y, z) per axle box
    primary_rot_stiffness: tuple = (1.0e6, 1.0e6, 1.0e6) # N m/rad per axle box (pad tilt, roll, yaw)
    primary_damping_ratio: float = 0.002                 # s, stiffness-proportional damping beta (rubber loss)
    # The swing's damping (rubbing of the adapter crowns and pedestal wear liners), as a viscous equivalent:
    # 4.5 % of critical for the carbody's yaw on the swings (0.7 Hz, 4 x 2 adapters of 0.5 MN/m at 4.575 m);
    # without it that mode is undamped with the wedges stuck and grows at 30 km/h.
    primary_lateral_damping: float = 1.0e4               # N s/m per axle box, lateral, beyond beta k_y

    # --- secondary suspension: spring nests between side frame and bolster ---------------------------------
    # Vertical: a 32 t axle-load bogie carries about 64 t; per side nest 0.32 MN static at 50 mm deflection of
    # a loaded nest gives 6.3 MN/m (nests of 5-10 MN/m per side are quoted for 25-32 t bogies). Lateral
    # (shear) stiffness of helical springs: about 0.4 of vertical for nests of this height-to-diameter ratio.
    secondary_stiffness: tuple = (2.5e6, 2.5e6, 6.3e6)   # N/m (x, y, z) per side
    # Warp (lozenging) and tilt restraint of the bolster-side frame joint (gibs, wedges): open values for
    # Barber bogies 1-5 MN m/rad warp; tilt dominated by the nest's spread.
    secondary_rot_stiffness: tuple = (2.0e6, 2.0e6, 2.0e6)   # N m/rad per side (roll, pitch, yaw)
    secondary_damping_ratio: float = 0.001               # s, beta of the springs themselves (small)

    # --- friction wedges (equivalent element of wagon_exudyn.wedges.equivalent, see wedge_parameters()) ------
    # The named wedge set (wagon_exudyn.wedges.parameters.WEDGE_SETS) gives angle, friction, control springs and
    # face stiffness: barber_32_5t, a Barber/ASF ride-control bogie of 32.5 t axle load (this wagon: 32.8 t).
    wedge_set: str = "barber_32_5t"
    # "elastoplastic" (stick-slip, as the paper's wedges): sticking stiffness from the detailed model (holds the
    # wagon at rest); "regularised": tanh(v / v_eps) Coulomb law without state (a viscous damper below v_eps,
    # see wagon_exudyn.wedges.equivalent); both with the friction coefficients of the detailed wedge's statics.
    wedge_law: str = "elastoplastic"
    # Rounding of the stick-slip law's friction limits, as a fraction of the friction band at the preload (C1
    # for Newton): 0.005 rounds over 230 N of barber_32_5t's 46 kN band, the force differing from the sharp
    # clip by at most a quarter of that.
    wedge_smoothing: float = 0.005                       # 1
    wedge_slip_velocity: float = 0.01                    # m/s, v_eps of the regularised law

    # --- centre pin/plate and side bearers ------------------------------------------------------------------
    # Centre plate: a stiff joint (rubber-free cast bowl): 1e8 N/m translational. Roll: the bowl rocks freely
    # (0 here); the carbody's roll on the bolster is carried by the side bearers below. Pitch of the bolster on
    # the bowl: stiff (bowl contact over 0.35 m): 1e8 N m/rad. Yaw: free elastically, friction torque below.
    centre_pin_stiffness: tuple = (1.0e8, 1.0e8, 2.0e8)  # N/m
    centre_pin_rot_stiffness: tuple = (0.0, 1.0e8, 0.0)  # N m/rad (roll, pitch, yaw)
    # Long-travel constant-contact side bearers (AAR M-948; e.g. Miner TCC-III-LT: 5/8 in travel from the
    # 5-1/16 in set-up height to solid, preload 4500 lbf = 20 kN; long-travel bearers use rates below
    # 6000 lbf/in = 1.05 MN/m). Each bearer pushes the carbody up with k (d0 + compression), d0 = preload/k,
    # until it goes solid after `side_bearer_travel`, then a steel stop (a cast cage and wear plate: taken
    # 50 MN/m, stiff against the bearer and still resolved by the 1 ms step); it lifts off at -d0. Without the
    # stop a loaded carbody (CoM 1.15 m above the bowl) would roll 0.1-0.2 rad at 1 m/s^2 of cant excess.
    side_bearer_stiffness: float = 1.0e6                 # N/m each
    side_bearer_travel: float = 0.0159                   # m, set-up height to solid (5/8 in)
    side_bearer_stop_stiffness: float = 5.0e7            # N/m each, beyond solid
    centre_pin_damping_ratio: float = 0.001              # s, beta
    # Roll damping of the constant-contact side bearers' elastomer (loss factor 0.1-0.2): about 5 % of the
    # critical damping of the carbody's roll on the side bearers (2 sqrt(k I), k = 2 x 1.2 MN m/rad,
    # I = Ixx + m (h_cg - h_plate)^2 = 2.2e5 kg m^2), shared by the two bogies.
    side_bearer_roll_damping: float = 4.0e4              # N m s/rad per bogie
    # Yaw friction: side bearers (preload 20 kN each, AAR constant-contact bearers 4500 lbf, mu 0.3) plus the
    # centre bowl ((2/3) mu N r with N the bogie's share of the carbody weight, r = 0.178 m, mu 0.2).
    side_bearer_preload: float = 2.0e4                   # N each
    side_bearer_friction: float = 0.3                    # 1
    centre_bowl_friction: float = 0.2                    # 1
    centre_bowl_radius: float = 0.178                    # m (14 in plate)
    yaw_slip_rate: float = 0.005                         # rad/s, regularisation of the yaw friction

    # --- wheel-rail contact --------------------------------------------------------------------------------
    friction: float = 0.3                                # 1, dry rail
    normal_damping: float = 4.0                          # s/m, Hunt-Crossley c: about 10 % of critical on
    #                                                       the unsprung mass on its Hertz spring
    creep_v_min: float = 0.1                             # m/s, creepage reference speed floor

    def __post_init__(self):
        from wagon_exudyn.wedges.parameters import WEDGE_SETS
        for name, allowed in (("wedge_set", sorted(WEDGE_SETS)), ("wedge_law", list(WEDGE_LAWS))):
            if getattr(self, name) not in allowed:
                raise ModelError(f"WagonParameters.{name}: {getattr(self, name)!r} is not allowed; it must be one "
                                 f"of {allowed}")
        for f in fields(self):
            if f.name in ("wedge_set", "wedge_law"):
                continue
            v = getattr(self, f.name)
            vals = v if isinstance(v, tuple) else (v,)
            for x in vals:
                if not isinstance(x, (int, float)) or not math.isfinite(x):
                    raise ModelError(f"WagonParameters.{f.name}: {v!r} is not allowed; it must be finite numbers")
            if isinstance(v, tuple) and len(v) != 3:
                raise ModelError(f"WagonParameters.{f.name}: {v!r} is not allowed; it must have 3 components")
            positive = f.name.endswith(("mass", "inertia", "gauge", "wheelbase", "radius", "length", "centres",
                                        "height", "spacing", "slip_velocity", "slip_rate", "offset"))
            if positive and not all(x > 0 for x in vals):
                raise ModelError(f"WagonParameters.{f.name}: {v!r} is not allowed; it must be > 0")
            if not positive and not all(x >= 0 for x in vals):
                raise ModelError(f"WagonParameters.{f.name}: {v!r} is not allowed; it must be >= 0")
        if self.coupling_offset * 2 > self.carbody_length + 2.0:
            raise ModelError(f"WagonParameters.coupling_offset: {self.coupling_offset} m is not allowed; it must be "
                             f"<= half the carbody length + 1 m")

    # ------------------------------------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, values: dict, complete: bool = True) -> "WagonParameters":
        """A parameter set from a mapping of field names; with ``complete`` every field must be given."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ModelError(f"WagonParameters: unknown parameter(s) {unknown}; allowed are {sorted(names)}")
        missing = sorted(names - set(values))
        if complete and missing:
            raise ModelError(f"WagonParameters: missing parameter(s) {missing}")
        conv = {k: tuple(float(x) for x in v) if isinstance(v, (list, tuple)) else v for k, v in values.items()}
        return cls(**conv)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def replace(self, **changes) -> "WagonParameters":
        return dataclasses.replace(self, **changes)

    @property
    def total_mass(self) -> float:
        """kg: carbody, 2 bolsters, 4 side frames, 4 wheelsets, 8 axle boxes."""
        return (self.carbody_mass + 2 * self.bolster_mass + 4 * self.side_frame_mass + 4 * self.wheelset_mass
                + 8 * self.axle_box_mass)

    @property
    def secondary_static_load(self) -> float:
        """N: static force of one side's secondary spring nest (carbody and bolsters on 4 nests)."""
        return (self.carbody_mass + 2 * self.bolster_mass) * G / 4.0

    def wedge_parameters(self) -> "WedgeParameters":
        """The wedges of one side frame: the named set :attr:`wedge_set`, its control springs preloaded to this
        wagon's static position.

        The control springs stand in the secondary nest beside the load springs and compress with the bolster
        (constant-damping wedges), so at the static position (``z = 0`` of the element) they carry their
        stiffness times the nest's static deflection, ``k_s F_nest / k_nest``; the set's own preload is the same
        rule at its own nest (60 mm). The nest's vertical stiffness holds the control springs, so it must exceed
        their ``n k_s``.
        """
        import dataclasses as dc

        from wagon_exudyn.wedges.parameters import wedge_set
        w = wedge_set(self.wedge_set)
        k_nest = self.secondary_stiffness[2]
        if not k_nest > w.n_wedges * w.spring_stiffness:
            raise ModelError(f"WagonParameters.secondary_stiffness: {k_nest} N/m vertical is not allowed with wedge "
                             f"set {self.wedge_set!r}; the nest holds its control springs, it must be > "
                             f"{w.n_wedges * w.spring_stiffness} N/m")
        return dc.replace(w, spring_preload=w.spring_stiffness * self.secondary_static_load / k_nest)

    @property
    def static_wheel_load(self) -> float:
        """Q0 [N]: the weight shared by 8 wheels (the CoM lies midway between the bogies)."""
        return self.total_mass * G / 8.0


#: The named parameter sets.
PARAMETER_SETS = {"freight-wagon-32t": WagonParameters()}


def freight_wagon(name: str = "freight-wagon-32t") -> WagonParameters:
    """The named parameter set ``name`` (see :data:`PARAMETER_SETS`)."""
    try:
        return PARAMETER_SETS[name]
    except KeyError:
        raise ModelError(f"wagon parameter set: {name!r} is not known; known are {sorted(PARAMETER_SETS)}") from None
