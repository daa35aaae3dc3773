"""Run the detailed wagon alone along a track at a set speed (the ``longtrain wagon`` command's engine).

The wagon is driven by a soft longitudinal spring-damper towards a point moving at the set speed, with an
optional constant coupler force at both couplers (buff negative) along the chords to identical neighbours.
Outputs are sampled every ``output_interval``; the derailment monitor (:mod:`wagon_exudyn.wagon.indices`) stops
the run with :class:`ltd_core.errors.InstabilityError`, and the samples up to then are kept. So does an
interrupt (Ctrl-C) with ``on_interrupt="keep"`` (the command line's choice: it writes what was run).
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from ltd_core.errors import InstabilityError, ModelError
from wagon_exudyn.wagon.indices import DerailmentMonitor, nadal_limit, sliding_mean
from wagon_exudyn.wagon.model import WHEELS, DetailedWagon

#: Per-sample series of a run and their units.
SERIES = {"s": "m", "v": "m/s", "wheel_Q": "N", "wheel_Y": "N", "Y_Q": "1", "dQ_Q": "1",
          "track_shift_force": "N", "kinetic": "J", "coupler_work": "J"}


@dataclass
class WagonRun:
    """The samples of a run: ``time`` (n,) s and :data:`SERIES` arrays; ``Y_Q_2m`` the 2 m sliding mean."""

    time: np.ndarray
    series: dict
    Y_Q_2m: np.ndarray
    nadal: float
    wheels: tuple = WHEELS
    error: str = ""
    wall_time: float = 0.0
    static_wheel_load: float = 0.0
    interrupted: bool = False
    parameters: dict = field(default_factory=dict)


def default_s_end(track) -> float:
    """Where a run ends unless told [m]: the track's end minus a wagon length."""
    return track.length - 20.0


def run_wagon(track, speed_kmh: float, coupler_force: float = 0.0, s_start: float = 0.0,
              s_end: float | None = None, t_end: float | None = None, output_interval: float = 0.02,
              parameters=None, contact_table=None, step_size: float = 1e-3, progress=None,
              on_interrupt: str = "raise", curving_resistance: str = "eq3") -> WagonRun:
    """Run the wagon alone from ``s_start`` until its carbody passes ``s_end`` (default: the track's end minus
    a wagon length) or ``t_end`` [s]. ``progress(t, s)`` is called after each sample if given. On an interrupt
    (KeyboardInterrupt) ``on_interrupt="raise"`` re-raises it; ``"keep"`` returns the samples up to then, with
    ``interrupted`` set and the time in ``error``. ``curving_resistance``: see
    :class:`~wagon_exudyn.wagon.model.DetailedWagon`."""
    if on_interrupt not in ("raise", "keep"):
        raise ModelError(f"run_wagon.on_interrupt: {on_interrupt!r} is not allowed; it must be 'raise' or 'keep'")
    if s_end is None:
        s_end = default_s_end(track)
    if not s_end > s_start:
        raise ModelError(f"run_wagon.s_end: {s_end} m is not allowed; it must be > s_start = {s_start} m")
    if not output_interval > 0:
        raise ModelError(f"run_wagon.output_interval: {output_interval} s is not allowed; it must be > 0")
    wagon = DetailedWagon(track, parameters, contact_table, step_size=step_size, speed_kmh=speed_kmh,
                          coupler_force=coupler_force, curving_resistance=curving_resistance)
    mon = DerailmentMonitor(WHEELS, limit=nadal_limit(mu=wagon.p.friction))
    rows, times, error, interrupted = {k: [] for k in SERIES}, [], "", False
    t0 = _time.perf_counter()
    wagon.initialize(0.0, s_start, 0.0)
    try:
        while True:
            wagon.do_step(output_interval)
            o = wagon.outputs()
            times.append(o["time"])
            for k in SERIES:
                rows[k].append(np.copy(o[k]))
            if progress is not None:
                progress(o["time"], o["s"])
            mon.check(o["time"], o["s"], o["wheel_Q"], o["wheel_Y"], o["flange_force"], o["clamped"])
            if o["s"] >= s_end or (t_end is not None and o["time"] >= t_end - 1e-9):
                break
    except InstabilityError as exc:
        error = str(exc)
    except KeyboardInterrupt:
        if on_interrupt == "raise":
            raise
        interrupted = True
        error = f"interrupted at t = {times[-1] if times else 0.0:.2f} s"
    finally:
        wagon.close()
    series = {k: np.array(v) for k, v in rows.items()}
    yq2 = sliding_mean(series["s"], series["Y_Q"], 2.0) if times else np.zeros((0, 8))
    return WagonRun(np.array(times), series, yq2, mon.limit, error=error, wall_time=_time.perf_counter() - t0,
                    static_wheel_load=wagon.p.static_wheel_load, parameters=wagon.p.as_dict(),
                    interrupted=interrupted)
