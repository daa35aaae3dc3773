"""Equivalent force element of the friction wedges of one side frame, for the vehicle model.

Vertical force of the side frame on the bolster (up positive; the wedges' mass belongs to the bolster) as a
function of the relative vertical displacement ``z`` of bolster against side frame [m] (up positive, zero at
the reference position where each control spring carries ``spring_preload``) and its rate ``v`` [m/s]::

    F = n F_s(z) + F_f,        F_s = max(0, F0 - k_s z),        P = max(0, F_s - m g)

``n F_s`` is the control springs' force and ``F_f`` the friction of the wedges, whose magnitude follows from
the wedge's statics (``wedges.parameters``): ``c_c n P`` while the bolster moves down (compression, friction
upwards) and ``c_e n P`` while it moves up, proportional to the springs' push and different in the two
directions. Two laws are given:

Elasto-plastic (stick-slip) law, with state ``(anchor, slip)``::

    trial = -k_b (z - anchor),   F_f = clip(trial, -c_e' n P, c_c' n P)

``k_b`` is the sticking stiffness of the locked wedges (from the detailed model's compliance), so sticking
holds statically. The limits use the static coefficients while the wedge sticks (``slip = 0``) and the
dynamic coefficient on the side where it slides (``slip = +1`` compression, ``-1`` extension): break-away at
the static limit, then sliding at the dynamic one. The clip is rounded to C1 over ``smoothing_force`` at each
limit (a quadratic blend; exact inside the band) so that Newton sees a continuous tangent. The state is
frozen during a step's Newton iterations and advanced once per converged step by :func:`elastoplastic_update`
(``anchor := z + clip(trial) / k_b`` when a limit is reached), an implicit (backward Euler) return mapping: the
force at a step's end depends only on that step's ``z`` and the previous step's state.

Lateral friction of the column faces. The column faces also resist the bolster's lateral motion ``y`` relative
to the side frame (in their own plane; the wedge passes the force on to the bolster through the slope face), and
the lateral friction is the main lateral damping of a three-piece bogie's secondary suspension. Its normal
force is the statics' column force of all the wedges, ``N1 = (n P + F_f) / tan(theta)`` (relaxed slope face, any
vertical state), and its law is elasto-plastic like the vertical one, with its own state ``(anchor_y, slip_y)``::

    F_y = clip(-k_y (y - anchor_y), -mu1 N1, mu1 N1)

with ``mu1`` the column's static coefficient while stuck and its dynamic one while sliding, and ``k_y`` the
tangential stiffness of column and slope face in series, per wedge, times ``n``. The two directions are
independent (a box rather than Coulomb's circle: sliding both ways at once overestimates the friction by at
most a factor sqrt(2)). The regularised law's lateral twin is ``-mu1 N1 tanh(v_y / v_eps)``.

Regularised law, no state::

    g = tanh(v / v_eps),   F_f = -n P g (c_m - c_d g),   c_m = (c_c + c_e) / 2,   c_d = (c_c - c_e) / 2

smooth in ``v``; it cannot hold the bolster statically (below ``v_eps`` it is a viscous damper), so it is
meant for runs dominated by large motions.

Kernels (numba ``@njit``, scalar float math, for an Exudyn user function) take the packed parameter array
``EquivalentWedge.packed`` and return ``(F [N], dF/dz [N/m], dF/dv [N s/m])``; the ``*_numpy`` twins are
independent vectorised implementations for testing. ``dF/dz`` is the exact derivative of the returned force
(about ``-(k_b + n k_s)`` while sticking, ``-n k_s (1 + c)`` while sliding); it is continuous everywhere except
where the control springs lift off their seats (``F_s = 0``, far outside service). The ``*_friction`` kernels
return the friction part ``F_f`` alone, for a vehicle model whose spring nest already holds the control springs;
the ``lateral_*`` kernels the lateral friction ``(F_y, dF_y/dy, dF_y/dz)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit

from ltd_core.errors import ModelError
from wagon_exudyn.wedges.parameters import WedgeParameters, locked_stiffness

# Layout of the packed parameter array.
I_N, I_KS, I_F0, I_W, I_CC, I_CE, I_CCS, I_CES, I_KB, I_EPS, I_VEPS, I_MU1, I_MU1S, I_TAN, I_KY = range(15)
N_PACKED = 15


@dataclass(frozen=True)
class EquivalentWedge:
    """Parameters of the equivalent element of one side frame's wedges (SI).

    Parameters
    ----------
    n_wedges : int
        Wedges of the side frame.
    spring_stiffness, spring_preload : float
        Control spring of one wedge: stiffness [N/m] and force at ``z = 0`` [N].
    wedge_weight : float
        Weight of one wedge [N] (its spring's push on the faces is ``F_s - m g``).
    friction_compression, friction_extension : float
        Friction per unit push ``P`` while sliding, compression and extension [-].
    friction_compression_static, friction_extension_static : float
        The same at break-away [-] (>= the sliding values).
    sticking_stiffness : float
        ``k_b`` of all the side frame's wedges together [N/m].
    smoothing_force : float
        Width of the C1 rounding at each friction limit [N] (0: a sharp clip).
    velocity_scale : float
        ``v_eps`` of the regularised law [m/s].
    lateral_stiffness : float
        Lateral stiffness the control springs add between bolster and side frame [N/m] (for the wagon model,
        whose spring nest holds it; no kernel uses it).
    column_friction, column_friction_static : float
        Column face coefficients ``mu1`` for the lateral friction, sliding and at break-away [-] (0: no lateral
        friction).
    wedge_slope : float
        ``tan(theta)`` of the wedge angle [-], for the column's normal force.
    lateral_sticking_stiffness : float
        ``k_y`` of all the side frame's wedges together [N/m].
    """

    n_wedges: int
    spring_stiffness: float
    spring_preload: float
    wedge_weight: float
    friction_compression: float
    friction_extension: float
    friction_compression_static: float
    friction_extension_static: float
    sticking_stiffness: float
    smoothing_force: float
    velocity_scale: float
    lateral_stiffness: float = 0.0
    column_friction: float = 0.0
    column_friction_static: float = 0.0
    wedge_slope: float = 1.0
    lateral_sticking_stiffness: float = 1.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
                raise ModelError(f"EquivalentWedge.{f.name}: {v!r} is not allowed; it must be a finite number")
        rules = (
            ("n_wedges", isinstance(self.n_wedges, int) and self.n_wedges >= 1, "an integer >= 1"),
            ("spring_stiffness", self.spring_stiffness > 0, "> 0 N/m"),
            ("spring_preload", self.spring_preload > 0, "> 0 N"),
            ("wedge_weight", self.wedge_weight >= 0, ">= 0 N"),
            ("friction_compression", self.friction_compression >= 0, ">= 0"),
            ("friction_extension", self.friction_extension >= 0, ">= 0"),
            ("friction_compression_static", self.friction_compression_static >= self.friction_compression,
             f">= friction_compression ({self.friction_compression})"),
            ("friction_extension_static", self.friction_extension_static >= self.friction_extension,
             f">= friction_extension ({self.friction_extension})"),
            ("sticking_stiffness", self.sticking_stiffness > 0, "> 0 N/m"),
            ("smoothing_force", self.smoothing_force >= 0, ">= 0 N"),
            ("velocity_scale", self.velocity_scale > 0, "> 0 m/s"),
            ("lateral_stiffness", self.lateral_stiffness >= 0, ">= 0 N/m"),
            ("column_friction", self.column_friction >= 0, ">= 0"),
            ("column_friction_static", self.column_friction_static >= self.column_friction,
             f">= column_friction ({self.column_friction})"),
            ("wedge_slope", self.wedge_slope > 0, "> 0"),
            ("lateral_sticking_stiffness", self.lateral_sticking_stiffness > 0, "> 0 N/m"),
        )
        for name, ok, allowed in rules:
            if not ok:
                value = getattr(self, name)
                raise ModelError(f"EquivalentWedge.{name}: {value!r} is not allowed; it must be {allowed}")

    @classmethod
    def from_parameters(cls, params: WedgeParameters, smoothing: float = 0.005,
                        velocity_scale: float = 0.01) -> "EquivalentWedge":
        """The element of the wedges ``params`` describe, from the statics of the relaxed-slope wedge.

        Friction coefficients ``mu1 / (T -+ mu1)`` (dynamic and static column coefficients), sticking stiffness
        ``n (k_locked - k_s)`` with ``k_locked`` from :func:`wagon_exudyn.wedges.parameters.locked_stiffness`, rounding
        ``smoothing`` times the friction band at the preload; lateral friction with the column coefficients and
        ``k_y = n / (1 / k_t1 + 1 / k_t2)``, the faces' tangential stiffness in series (the wedge body rigid).
        """
        cc, ce = params.friction_coefficients(static=False)
        ccs, ces = params.friction_coefficients(static=True)
        n = params.n_wedges
        weight = params.wedge_mass * params.gravity
        band = (cc + ce) * n * (params.spring_preload - weight)
        return cls(n_wedges=n, spring_stiffness=params.spring_stiffness, spring_preload=params.spring_preload,
                   wedge_weight=weight, friction_compression=cc, friction_extension=ce,
                   friction_compression_static=ccs, friction_extension_static=ces,
                   sticking_stiffness=n * (locked_stiffness(params) - params.spring_stiffness),
                   smoothing_force=smoothing * band, velocity_scale=velocity_scale,
                   lateral_stiffness=n * params.spring_shear_stiffness,
                   column_friction=params.mu_column_dynamic, column_friction_static=params.mu_column_static,
                   wedge_slope=math.tan(params.wedge_angle),
                   lateral_sticking_stiffness=n / (1.0 / params.column_tangential_stiffness
                                                   + 1.0 / params.slope_tangential_stiffness))

    @property
    def packed(self) -> np.ndarray:
        """The float64 parameter array the kernels take (layout ``I_*`` of this module)."""
        p = np.empty(N_PACKED)
        p[I_N], p[I_KS], p[I_F0], p[I_W] = self.n_wedges, self.spring_stiffness, self.spring_preload, self.wedge_weight
        p[I_CC], p[I_CE] = self.friction_compression, self.friction_extension
        p[I_CCS], p[I_CES] = self.friction_compression_static, self.friction_extension_static
        p[I_KB], p[I_EPS], p[I_VEPS] = self.sticking_stiffness, self.smoothing_force, self.velocity_scale
        p[I_MU1], p[I_MU1S], p[I_TAN] = self.column_friction, self.column_friction_static, self.wedge_slope
        p[I_KY] = self.lateral_sticking_stiffness
        return p

    def initial_state(self, z: float) -> tuple[float, float]:
        """State ``(anchor, slip)`` of wedges at rest at ``z`` with no friction force (likewise ``(anchor_y,
        slip_y)`` at ``y``)."""
        return float(z), 0.0


# --- numba kernels -------------------------------------------------------------------------------------------
@njit(cache=True)
def _push(z, p):
    """(n F_s, d(n F_s)/dz, n P, d(n P)/dz): the springs' force and their push on the faces."""
    n = p[I_N]
    fs = p[I_F0] - p[I_KS] * z
    if fs <= 0.0:  # the control springs have lifted off their seats
        return 0.0, 0.0, 0.0, 0.0
    push = fs - p[I_W]
    if push <= 0.0:
        return n * fs, -n * p[I_KS], 0.0, 0.0
    return n * fs, -n * p[I_KS], n * push, -n * p[I_KS]


@njit(cache=True)
def _smooth_clip(f, lo, hi, e):
    """clip(f, lo, hi) rounded to C1 over ``e`` at each limit; returns (value, d/df, d/dlo, d/dhi, d/de)."""
    if e <= 0.0:
        if f <= lo:
            return lo, 0.0, 1.0, 0.0, 0.0
        if f >= hi:
            return hi, 0.0, 0.0, 1.0, 0.0
        return f, 1.0, 0.0, 0.0, 0.0
    if f <= lo - e:
        return lo, 0.0, 1.0, 0.0, 0.0
    if f < lo + e:
        a = f - lo + e
        return lo + a * a / (4.0 * e), a / (2.0 * e), 1.0 - a / (2.0 * e), 0.0, a / (2.0 * e) - a * a / (4.0 * e * e)
    if f <= hi - e:
        return f, 1.0, 0.0, 0.0, 0.0
    if f < hi + e:
        b = hi + e - f
        return hi - b * b / (4.0 * e), b / (2.0 * e), 0.0, 1.0 - b / (2.0 * e), -b / (2.0 * e) + b * b / (4.0 * e * e)
    return hi, 0.0, 0.0, 1.0, 0.0


@njit(cache=True)
def _friction_ep(z, anchor, slip, p):
    """Elasto-plastic friction: (F_f, dF_f/dz, trial, lo, hi)."""
    spring, dspring, push, dpush = _push(z, p)
    cc = p[I_CC] if slip > 0.5 else p[I_CCS]
    ce = p[I_CE] if slip < -0.5 else p[I_CES]
    hi = cc * push
    lo = -ce * push
    dhi = cc * dpush
    dlo = -ce * dpush
    # The rounding may take at most a quarter of the band, so the two blends never overlap.
    e = p[I_EPS]
    de = 0.0
    if 4.0 * e > hi - lo:
        e = 0.25 * (hi - lo)
        de = 0.25 * (dhi - dlo)
    trial = -p[I_KB] * (z - anchor)
    val, d_f, d_lo, d_hi, d_e = _smooth_clip(trial, lo, hi, e)
    dval = -p[I_KB] * d_f + d_lo * dlo + d_hi * dhi + d_e * de
    return val, dval, trial, lo, hi


@njit(cache=True)
def elastoplastic_friction(z, v, anchor, slip, p):
    """Friction part ``F_f`` of :func:`elastoplastic_force` alone, without the control springs' ``n F_s``:
    ``(F_f [N], dF_f/dz [N/m], dF_f/dv [N s/m])``, same arguments.

    For a vehicle model whose secondary spring nest already holds the control springs (the detailed wagon)."""
    ff, dff, trial, lo, hi = _friction_ep(z, anchor, slip, p)
    return ff, dff, 0.0


@njit(cache=True)
def elastoplastic_force(z, v, anchor, slip, p):
    """Force of the equivalent wedges, elasto-plastic law.

    Parameters
    ----------
    z : float
        Bolster displacement relative to the side frame [m], up positive.
    v : float
        Its rate [m/s] (unused by this law: the friction depends on the state, not on the velocity).
    anchor, slip : float
        State at the end of the previous step: anchor position [m] and slip flag (0 stick, +1 sliding in
        compression, -1 in extension).
    p : float64 array
        ``EquivalentWedge.packed``.

    Returns
    -------
    (F [N], dF/dz [N/m], dF/dv [N s/m]), F the vertical force of the side frame on the bolster, up positive.
    """
    spring, dspring, push, dpush = _push(z, p)
    ff, dff, dffv = elastoplastic_friction(z, v, anchor, slip, p)
    return spring + ff, dspring + dff, dffv


@njit(cache=True)
def elastoplastic_update(z, anchor, slip, p):
    """State after a converged step that ended at ``z`` [m]: returns ``(anchor, slip)``.

    The state follows the sharp clip (the rounding only shapes the force Newton sees within a step, by at most
    a quarter of ``smoothing_force``), so slow sliding stays sliding and the static limit is not re-armed.
    """
    ff, dff, trial, lo, hi = _friction_ep(z, anchor, slip, p)
    if trial >= hi:
        return z + hi / p[I_KB], 1.0
    if trial <= lo:
        return z + lo / p[I_KB], -1.0
    return anchor, 0.0


@njit(cache=True)
def _column_normal(push, dpush, ff, dff, p):
    """Column normal force of all the wedges ``N1 = (n P + F_f) / tan(theta)`` and dN1/dz (>= 0)."""
    n1 = (push + ff) / p[I_TAN]
    if n1 <= 0.0:
        return 0.0, 0.0
    return n1, (dpush + dff) / p[I_TAN]


@njit(cache=True)
def _lateral_ep(y, z, anchor_y, slip_y, anchor, slip, p):
    """Elasto-plastic lateral friction: (F_y, dF_y/dy, dF_y/dz, trial, limit)."""
    spring, dspring, push, dpush = _push(z, p)
    ff, dff, trial_z, lo_z, hi_z = _friction_ep(z, anchor, slip, p)
    n1, dn1 = _column_normal(push, dpush, ff, dff, p)
    c = p[I_MU1] if abs(slip_y) > 0.5 else p[I_MU1S]
    lim = c * n1
    dlim = c * dn1
    e = p[I_EPS]
    de = 0.0
    if 2.0 * e > lim:  # at most a quarter of the band 2 lim
        e = 0.5 * lim
        de = 0.5 * dlim
    trial = -p[I_KY] * (y - anchor_y)
    val, d_f, d_lo, d_hi, d_e = _smooth_clip(trial, -lim, lim, e)
    return val, -p[I_KY] * d_f, (d_hi - d_lo) * dlim + d_e * de, trial, lim


@njit(cache=True)
def lateral_friction(y, z, anchor_y, slip_y, anchor, slip, p):
    """Lateral friction of the column faces, elasto-plastic law: ``(F_y [N], dF_y/dy [N/m], dF_y/dz [N/m])``.

    ``y`` [m]: the bolster's lateral displacement relative to the side frame; ``anchor_y, slip_y``: its state
    (as the vertical one); ``z, anchor, slip``: the vertical stroke and state, which set the column's normal
    force; ``p``: ``EquivalentWedge.packed``. ``F_y`` is the force of the side frame on the bolster along ``y``.
    """
    val, dy, dz, trial, lim = _lateral_ep(y, z, anchor_y, slip_y, anchor, slip, p)
    return val, dy, dz


@njit(cache=True)
def lateral_update(y, z, anchor_y, slip_y, anchor, slip, p):
    """Lateral state after a converged step that ended at ``(y, z)`` [m], from the states that step ran with:
    returns ``(anchor_y, slip_y)`` (sharp clip, as :func:`elastoplastic_update`)."""
    val, dy, dz, trial, lim = _lateral_ep(y, z, anchor_y, slip_y, anchor, slip, p)
    if trial >= lim:
        return y + lim / p[I_KY], 1.0
    if trial <= -lim:
        return y - lim / p[I_KY], -1.0
    return anchor_y, 0.0


@njit(cache=True)
def regularised_lateral_friction(z, v, vy, p):
    """Lateral friction of the regularised law: ``(F_y [N], dF_y/dz [N/m], dF_y/dvy [N s/m])``, with the column's
    normal force from :func:`regularised_friction` at ``(z, v)`` and ``vy`` [m/s] the lateral rate."""
    spring, dspring, push, dpush = _push(z, p)
    ff, dff, dffv = regularised_friction(z, v, p)
    n1, dn1 = _column_normal(push, dpush, ff, dff, p)
    g = math.tanh(vy / p[I_VEPS])
    return -p[I_MU1] * n1 * g, -p[I_MU1] * dn1 * g, -p[I_MU1] * n1 * (1.0 - g * g) / p[I_VEPS]


@njit(cache=True)
def regularised_friction(z, v, p):
    """Friction part ``F_f`` of :func:`regularised_force` alone, without the control springs' ``n F_s``:
    ``(F_f [N], dF_f/dz [N/m], dF_f/dv [N s/m])``, same arguments."""
    spring, dspring, push, dpush = _push(z, p)
    cm = 0.5 * (p[I_CC] + p[I_CE])
    cd = 0.5 * (p[I_CC] - p[I_CE])
    g = math.tanh(v / p[I_VEPS])
    shape = g * (cm - cd * g)
    dshape = (1.0 - g * g) / p[I_VEPS] * (cm - 2.0 * cd * g)
    return -push * shape, -dpush * shape, -push * dshape


@njit(cache=True)
def regularised_force(z, v, p):
    """Force of the equivalent wedges, regularised law without state: ``(F [N], dF/dz [N/m], dF/dv [N s/m])``.

    ``z`` [m] and ``v`` [m/s] as in :func:`elastoplastic_force`; dynamic coefficients, ``v_eps`` from ``p``.
    """
    spring, dspring, push, dpush = _push(z, p)
    ff, dff, dffv = regularised_friction(z, v, p)
    return spring + ff, dspring + dff, dffv


@njit(cache=True)
def elastoplastic_history(z, p, anchor, slip):
    """Force along a displacement history ``z`` [m] (one step per sample), state updated after each sample."""
    out = np.empty(z.size)
    for k in range(z.size):
        f, dfdz, dfdv = elastoplastic_force(z[k], 0.0, anchor, slip, p)
        out[k] = f
        anchor, slip = elastoplastic_update(z[k], anchor, slip, p)
    return out
