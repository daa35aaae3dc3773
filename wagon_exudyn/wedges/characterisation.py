"""Friction wedges of a three-piece freight bogie: the detailed model, its equivalent force element, and the
characterisation that compares them.

The reference paper (section 2.4) models the wedges as stick-slip force elements whose characteristic comes
from a detailed model of the secondary suspension. This package does the same:

- :mod:`wagon_exudyn.wedges.parameters`: :class:`WedgeParameters` (with the default :func:`barber_32_5t`) and
  the wedge's statics in closed form (friction proportional to the control spring's push, larger in
  compression than in extension).
- :mod:`wagon_exudyn.wedges.detailed`: each wedge a body between column and bolster pocket, compliant faces
  with Coulomb friction, stick/slip found per step (:func:`simulate_detailed`). Slow; the physics reference.
- :mod:`wagon_exudyn.wedges.equivalent`: :class:`EquivalentWedge` and the numba kernels an Exudyn force user
  function calls (:func:`elastoplastic_force`, :func:`elastoplastic_update`, :func:`regularised_force`).
- here: :func:`characterise`, both models driven through the same sinusoidal relative displacement.

Using the element in the wagon (per side frame, ``p = EquivalentWedge.from_parameters(params).packed``)::

    F, dFdz, dFdv = elastoplastic_force(z, v, anchor, slip, p)   # every Newton iteration; state frozen
    anchor, slip = elastoplastic_update(z, anchor, slip, p)        # once per converged step

with ``z`` the bolster's vertical displacement relative to the side frame from the reference position (where
each control spring carries ``spring_preload``), up positive, ``F`` the force of the side frame on the bolster
(apply ``-F`` to the side frame), and the wedges' mass lumped into the bolster. The detailed wagon
(:mod:`wagon_exudyn.wagon.forces`) does this with :func:`~wagon_exudyn.wedges.equivalent.elastoplastic_friction`,
the friction alone, because its secondary spring nest already holds the control springs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ltd_core.errors import ModelError
from wagon_exudyn.wedges.detailed import DetailedResult, simulate_detailed
from wagon_exudyn.wedges.equivalent import (EquivalentWedge, elastoplastic_force, elastoplastic_history,
                                           elastoplastic_update, regularised_force)
from wagon_exudyn.wedges.parameters import WedgeParameters, barber_32_5t, locked_stiffness

__all__ = ["WedgeParameters", "barber_32_5t", "locked_stiffness", "EquivalentWedge", "elastoplastic_force",
           "elastoplastic_update", "regularised_force", "simulate_detailed", "characterise", "Characterisation",
           "dissipated_energy"]


def dissipated_energy(z, force) -> float:
    """Energy dissipated over a closed loop [J]: ``-closed integral F dz`` (trapezoids), F on the bolster.

    Moving down (dz < 0) against an upward friction force is positive work done on the wedges.
    """
    z = np.asarray(z, float)
    f = np.asarray(force, float)
    return float(-np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(z)))


@dataclass(frozen=True)
class Characterisation:
    """Force-displacement loops of the detailed and the equivalent model over the last driven cycle.

    Arrays cover the last cycle, both ends included (a closed loop). Forces are the vertical force of the side
    frame on the bolster-with-wedges, up positive [N]; ``z`` the bolster's displacement [m], up positive.
    """

    amplitude: float  # m
    frequency: float  # Hz
    preload_displacement: float  # m, static compression about which the bolster oscillates
    time: np.ndarray  # s
    z: np.ndarray  # m
    force_detailed: np.ndarray  # N
    force_equivalent: np.ndarray  # N
    spring_force_detailed: np.ndarray  # N, control springs alone
    spring_force_equivalent: np.ndarray  # N
    energy_detailed: float  # J dissipated per cycle
    energy_equivalent: float  # J
    spring_energy_detailed: float  # J, net work of the control springs over the cycle (0 for a spring)
    spring_energy_equivalent: float  # J
    detailed: DetailedResult  # the whole detailed run

    @property
    def force_range(self) -> float:
        """Peak-to-peak force of the detailed loop [N]."""
        return float(np.ptp(self.force_detailed))

    @property
    def max_force_error(self) -> float:
        """Largest difference between the two loops at equal time [N] (large where a loop is steep: at a
        break-away one step of delay moves the force by the sticking stiffness times the step)."""
        return float(np.max(np.abs(self.force_equivalent - self.force_detailed)))

    @property
    def loop_deviation(self) -> float:
        """Largest distance between the two loops as curves, in the force-displacement plane scaled by the
        detailed loop's displacement and force ranges [-] (symmetric: each loop's points to the other's
        polyline). Unlike :attr:`max_force_error` it does not penalise a small shift along a steep branch."""
        zs = max(float(np.ptp(self.z)), 1e-300)
        fs = max(self.force_range, 1e-300)
        a = np.column_stack([self.z / zs, self.force_detailed / fs])
        b = np.column_stack([self.z / zs, self.force_equivalent / fs])
        return max(_polyline_distance(a, b), _polyline_distance(b, a))


def _polyline_distance(points: np.ndarray, line: np.ndarray, chunk: int = 256) -> float:
    """Largest distance from ``points`` (n, 2) to the polyline through ``line`` (m, 2)."""
    p0, d = line[:-1], np.diff(line, axis=0)
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    worst = 0.0
    for i in range(0, len(points), chunk):
        q = points[i:i + chunk, None, :]  # (c, 1, 2)
        s = np.clip(np.einsum("cmk,mk->cm", q - p0[None], d) / dd, 0.0, 1.0)
        gap = q - (p0[None] + s[..., None] * d[None])
        worst = max(worst, float(np.sqrt(np.min(np.einsum("cmk,cmk->cm", gap, gap), axis=1)).max()))
    return worst


def characterise(params: WedgeParameters, amplitude: float, frequency: float, preload_displacement: float = 0.0,
                 n_cycles: int = 3, steps_per_cycle: int = 2000, equivalent: EquivalentWedge | None = None,
                 quasi_static: bool = False) -> Characterisation:
    """Drive the detailed and the equivalent wedges through ``z(t) = -preload_displacement + A sin(2 pi f t)``.

    Parameters
    ----------
    params : WedgeParameters
        The side frame's wedges.
    amplitude : float
        ``A`` [m], > 0.
    frequency : float
        ``f`` [Hz], > 0.
    preload_displacement : float
        Static compression of the suspension about which the bolster oscillates [m] (the control springs then
        carry ``spring_preload + k_s * preload_displacement``).
    n_cycles : int
        Cycles driven (>= 2); the loops are those of the last one, after the start transient.
    steps_per_cycle : int
        Samples (time steps of both models) per cycle (>= 200).
    equivalent : EquivalentWedge, optional
        The element to compare; default ``EquivalentWedge.from_parameters(params)``.
    quasi_static : bool
        Drop the wedges' inertia in the detailed model.
    """
    def need(name, ok, allowed):
        if not ok:
            raise ModelError(f"characterise.{name}: {locals_[name]!r} is not allowed; it must be {allowed}")

    locals_ = dict(amplitude=amplitude, frequency=frequency, preload_displacement=preload_displacement,
                   n_cycles=n_cycles, steps_per_cycle=steps_per_cycle)
    need("amplitude", isinstance(amplitude, (int, float)) and math.isfinite(amplitude) and amplitude > 0, "> 0 m")
    need("frequency", isinstance(frequency, (int, float)) and math.isfinite(frequency) and frequency > 0, "> 0 Hz")
    need("preload_displacement", isinstance(preload_displacement, (int, float)) and math.isfinite(preload_displacement),
         "a finite number of metres")
    need("n_cycles", isinstance(n_cycles, int) and n_cycles >= 2, "an integer >= 2")
    need("steps_per_cycle", isinstance(steps_per_cycle, int) and steps_per_cycle >= 200, "an integer >= 200")
    eq = equivalent if equivalent is not None else EquivalentWedge.from_parameters(params)

    n = n_cycles * steps_per_cycle
    t = np.arange(n + 1) / (steps_per_cycle * frequency)
    z = -preload_displacement + amplitude * np.sin(2.0 * np.pi * frequency * t)
    det = simulate_detailed(params, t, z, quasi_static=quasi_static)
    p = eq.packed
    anchor, slip = eq.initial_state(z[0])
    f_eq = elastoplastic_history(z, p, anchor, slip)
    spring_eq = eq.n_wedges * np.maximum(0.0, eq.spring_preload - eq.spring_stiffness * z)

    last = slice(n - steps_per_cycle, n + 1)
    zl = z[last]
    return Characterisation(
        amplitude=float(amplitude), frequency=float(frequency), preload_displacement=float(preload_displacement),
        time=t[last], z=zl, force_detailed=det.force[last], force_equivalent=f_eq[last],
        spring_force_detailed=det.spring_force[last], spring_force_equivalent=spring_eq[last],
        energy_detailed=dissipated_energy(zl, det.force[last]), energy_equivalent=dissipated_energy(zl, f_eq[last]),
        spring_energy_detailed=sum(dissipated_energy(det.wedge_z[last, j], det.spring_wedge[last, j])
                                   for j in range(params.n_wedges)),
        spring_energy_equivalent=dissipated_energy(zl, spring_eq[last]), detailed=det)
