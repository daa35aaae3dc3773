"""Connection laws: draft gears, slack and their series combination per connection type.

Every law is reduced to one form that the compiled integrator evaluates: a signed deflection ``x`` (past the
slack, extension positive) and an elastic-friction force kept between a lower and an upper envelope,

    F_el = clip(F_el_previous + k_locked * (x - x_previous), lower(x), upper(x))

plus a viscous term ``c * dx/dt`` while the gear is engaged. This is a stop-type (Prandtl) hysteresis: between
the envelopes the gear is locked by friction and behaves as a stiff spring ``k_locked``; on an envelope it
slides. There is no switch on the sign of the velocity, so the transition between loading and unloading
neither chatters nor produces the spurious low-frequency oscillation that the international LTD benchmark
traced to draft-gear switching logic (docs/design.md, "International LTD benchmark"). A law without
hysteresis has ``lower == upper`` and the clip returns the curve itself, so linear springs and single
piecewise-linear curves use the same code.

Envelopes are piecewise-linear tables over signed x, extrapolated with the slope of their end segments (the
last segment of a draft gear table is its solid, travel-limit stiffness).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ltd_core.errors import ModelError


def check_curve(name: str, points, *, signed: bool, units=("m", "N")) -> np.ndarray:
    """Validate a force-deflection table ``[(x, F), ...]`` and return it as an (n, 2) array.

    The table is checked in the units it is given in (``units``: the names of the deflection and force units,
    for the messages), so that a scenario file's table in mm and kN is reported in mm and kN.
    """
    ux, uf = units
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"{name}: {points!r} is not allowed; it must be (deflection [{ux}], force [{uf}]) "
                         "pairs of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
        raise ModelError(f"{name}: needs at least two (deflection [{ux}], force [{uf}]) points, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{name}: all points must be finite numbers")
    x, f = arr[:, 0], arr[:, 1]
    if np.any(np.diff(x) <= 0):
        raise ModelError(f"{name}: deflections {x.tolist()} {ux} must be strictly increasing")
    if np.any(np.diff(f) < 0):
        raise ModelError(f"{name}: forces {f.tolist()} {uf} must not decrease with deflection (a stable spring)")
    if not signed:
        if x[0] != 0.0 or f[0] != 0.0:
            raise ModelError(f"{name}: the first point must be (0, 0), got ({x[0]:g} {ux}, {f[0]:g} {uf})")
    elif not (x[0] < 0.0 < x[-1]):
        raise ModelError(f"{name}: a signed curve must span negative (buff) and positive (draft) deflection")
    return arr


@dataclass(frozen=True)
class FrictionDraftGear:
    """One friction draft gear: loading and unloading characteristics over gear closure.

    Parameters
    ----------
    loading, unloading : sequence of (x [m], F [N])
        Force while the gear closes (loading) and while it opens (unloading), from (0, 0), with x the gear
        closure. The gear acts the same way in draft and in buff (the yoke closes it in both directions).
    locked_stiffness : float
        Stiffness [N/m] while friction locks the gear between the two characteristics.
    """

    loading: tuple
    unloading: tuple
    locked_stiffness: float
    name: str = "friction draft gear"

    def __post_init__(self):
        lo = check_curve(f"{self.name}.loading", self.loading, signed=False)
        un = check_curve(f"{self.name}.unloading", self.unloading, signed=False)
        if not self.locked_stiffness > 0:
            raise ModelError(f"{self.name}.locked_stiffness: {self.locked_stiffness} N/m is not allowed; it must be > 0")
        xs = np.union1d(lo[:, 0], un[:, 0])
        if np.any(np.interp(xs, un[:, 0], un[:, 1]) > np.interp(xs, lo[:, 0], lo[:, 1]) + 1e-9):
            raise ModelError(f"{self.name}.unloading: the unloading force must not exceed the loading force")

    def envelopes(self, n_series: int):
        """Signed (x, lower, upper) tables of ``n_series`` identical gears in series (x of the combination)."""
        lo = np.asarray(self.loading, float)
        un = np.asarray(self.unloading, float)
        xg = np.union1d(lo[:, 0], un[:, 0])
        f_load = np.interp(xg, lo[:, 0], lo[:, 1])
        f_unload = np.interp(xg, un[:, 0], un[:, 1])
        # Gears in series carry the same force and, sharing one load history, close by the same amount.
        x = np.concatenate([-xg[:0:-1], xg]) * n_series
        upper = np.concatenate([-f_unload[:0:-1], f_load])   # draft: loading above; buff: unloading above
        lower = np.concatenate([-f_load[:0:-1], f_unload])
        return x, lower, upper, self.locked_stiffness / n_series


@dataclass(frozen=True)
class PiecewiseLinearSpring:
    """A single piecewise-linear force-deflection curve (no hysteresis), signed: buff negative, draft positive."""

    points: tuple
    name: str = "piecewise-linear spring"

    def __post_init__(self):
        check_curve(f"{self.name}.points", self.points, signed=True)

    def envelopes(self, n_series: int):
        arr = np.asarray(self.points, float)
        x = arr[:, 0] * n_series
        # k_locked is unused when lower == upper; return the steepest slope for step-size checks.
        k = float(np.max(np.diff(arr[:, 1]) / np.diff(x)))
        return x, arr[:, 1].copy(), arr[:, 1].copy(), k


@dataclass(frozen=True)
class LinearSpring:
    """A linear spring [N/m] (damping is a property of the connection type)."""

    stiffness: float
    name: str = "linear spring"

    def __post_init__(self):
        if not self.stiffness > 0:
            raise ModelError(f"{self.name}.stiffness: {self.stiffness} N/m is not allowed; it must be > 0")

    def envelopes(self, n_series: int):
        k = self.stiffness / n_series
        x = np.array([-1.0, 1.0])
        return x, k * x, k * x, k


@dataclass(frozen=True)
class ConnectionType:
    """A coupler or drawbar: ``gears_in_series`` gears of one law in series with a coupler or rigid bar.

    Parameters
    ----------
    name : str
        "coupler", "drawbar", ...
    gear : FrictionDraftGear | PiecewiseLinearSpring | LinearSpring
        The law of one gear (or of the whole connection with ``gears_in_series = 1``).
    gears_in_series : int
        Number of identical gears in series (2: one at each car end).
    slack : float
        Total free play [m] of the coupler (0 for a drawbar), centred on the nominal length.
    damping : float
        Viscous damping [N s/m] acting while the gears are engaged (not inside the slack).
    """

    name: str
    gear: object
    gears_in_series: int = 2
    slack: float = 0.0
    damping: float = 0.0
    _tables: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.gears_in_series, int) or self.gears_in_series < 1:
            raise ModelError(f"{self.name}.gears_in_series: {self.gears_in_series!r} is not allowed; it must be an integer >= 1")
        if not self.slack >= 0:
            raise ModelError(f"{self.name}.slack: {self.slack} m is not allowed; it must be >= 0")
        if not self.damping >= 0:
            raise ModelError(f"{self.name}.damping: {self.damping} N s/m is not allowed; it must be >= 0")
        object.__setattr__(self, "_tables", self.gear.envelopes(self.gears_in_series))

    @property
    def tables(self):
        """(x, lower, upper, k_locked) of the whole connection, x past the slack [m], forces [N]."""
        return self._tables

    @property
    def max_stiffness(self) -> float:
        """The largest tangent stiffness [N/m] the connection can show: the steeper of its locked stiffness
        (between the envelopes) and the steepest segment of either envelope (sliding on it, the end segments
        continuing beyond the table: the travel-limit wall of a draft gear)."""
        x, lo, up, k = self._tables
        dx = np.diff(x)
        return float(max(k, np.max(np.diff(lo) / dx), np.max(np.diff(up) / dx)))


def slack_deflection(delta, half_slack):
    """Deflection past the slack [m]: 0 inside ``[-half_slack, half_slack]``, shifted outside (numpy)."""
    delta = np.asarray(delta, float)
    return np.where(delta > half_slack, delta - half_slack, np.where(delta < -half_slack, delta + half_slack, 0.0))


def envelope_np(xt, ft, x):
    """Piecewise-linear table (xt, ft) at x, extrapolated with the end slopes (numpy twin of the kernel)."""
    x = np.asarray(x, float)
    i = np.clip(np.searchsorted(xt, x, side="right") - 1, 0, len(xt) - 2)
    return ft[i] + (ft[i + 1] - ft[i]) / (xt[i + 1] - xt[i]) * (x - xt[i])


def stored_energy(ctype: ConnectionType, x, f_el):
    """Elastic energy [J] held by a connection at deflection ``x`` past the slack with elastic force ``f_el``.

    The gear is read as a spring on the mid-line of its envelopes, in parallel with a friction element that
    stores ``(F - F_mid)^2 / (2 k_locked)`` in its locked stiffness. For laws without hysteresis this is the
    exact spring energy; the rest of the work done on a connection is dissipated.
    """
    xt, lo, up, k = ctype.tables
    mid = 0.5 * (lo + up)
    x = np.asarray(x, float)
    # Integral of the piecewise-linear mid-line from 0 to x (0 is a breakpoint of every table built here
    # except the linear ones, whose mid-line is linear through 0 anyway).
    grid = np.union1d(xt, [0.0])
    fm = envelope_np(xt, mid, grid)
    seg = 0.5 * (fm[1:] + fm[:-1]) * np.diff(grid)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    cum -= cum[np.searchsorted(grid, 0.0)]
    i = np.clip(np.searchsorted(grid, x, side="right") - 1, 0, len(grid) - 2)
    f_i = fm[i]
    f_x = envelope_np(xt, mid, x)
    spring = cum[i] + 0.5 * (f_i + f_x) * (x - grid[i])
    friction = 0.0 if np.allclose(lo, up) else (np.asarray(f_el) - f_x) ** 2 / (2.0 * k)
    return spring + friction


class ConnectionLaw:
    """One connection's force law with its hysteresis state, for a time loop outside the compiled core.

    The same stop-type law the LTD kernel evaluates for every connection (see the module docstring), for a
    single connection stepped from Python: a detailed wagon coupled to a neighbour whose coupling-point motion
    is given (kinematic input). :meth:`update` takes the deflection ``delta`` [m] (distance between the
    coupling points minus the nominal length, extension positive) and its rate [m/s] at the start of a step,
    returns the force [N] (tension positive) and commits the state, as the kernel does once per step.

    Parameters
    ----------
    ctype : ConnectionType
    """

    def __init__(self, ctype: ConnectionType):
        self.ctype = ctype
        self._xt, self._lo, self._up, self._k = ctype.tables
        self.f_el, self.x_prev = 0.0, 0.0         # as the LTD core starts: unloaded at the nominal length

    def update(self, delta: float, rate: float) -> float:
        x = float(slack_deflection(delta, 0.5 * self.ctype.slack))
        f = self.f_el + self._k * (x - self.x_prev)
        f = min(max(f, float(envelope_np(self._xt, self._lo, x))), float(envelope_np(self._xt, self._up, x)))
        self.f_el, self.x_prev = f, x
        return f + (self.ctype.damping * rate if x != 0.0 else 0.0)

    def get_state(self):
        return self.f_el, self.x_prev

    def set_state(self, state):
        self.f_el, self.x_prev = state
