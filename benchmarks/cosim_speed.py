"""Speed of the co-simulation on benchmark-curved over a fixed window.

Prints ``name: value unit`` lines: the wall time of the all-simplified run, of each detailed wagon alone, of
the mixed run with one and with two detailed wagons (sequential, and parallel), then
``master_overhead_fraction``, ``parallel_two_wagons_ratio`` and ``sweep_speedup_2_workers``.

- A short mixed run first loads what every run needs once per process (imports, compiled kernels, the contact
  table): the timed runs are what a second run costs; the warm-up's time is printed too.
- The parts of the master overhead are the LTD core alone and the wagon alone *replaying the coupler loads it
  saw in the mixed run*: the same inputs, so the same trajectory to the bit (checked), hence the same work for
  the solver. The wagon alone at rest (also printed) does less work (no creep, no suspension motion), which
  would be booked as master overhead. The replay feeds the loads through the wagon's bound input buffer (as
  the master does). The LTD core alone, the replay, the mixed run with one wagon, the parallel runs and the
  sweeps are each the best of ``--repeats`` runs: the spread between runs on the virtual machine is 5-10 %
  (up to 40 % for the parallel runs and the sweeps when the host is busy), about the whole budget. The runs a
  ratio compares are interleaved (mixed, LTD, replay, mixed, ...; one sequential, two parallel, ...; one
  worker, two workers, ...), so that a slow spell of the host falls on both sides alike. All three
  parts are timed from after their units are initialised (``Results.attrs["wall_time_s"]`` for the runs,
  after ``initialize`` for the replay), so that building the Exudyn wagon, which the replay does not time,
  is not booked as overhead.
- Parallel runs print the whole wall time (process start-up included) and the stepping alone (from after the
  units are initialised, ``Results.attrs["wall_time_s"]``); both ratios are printed.
- ``master_step_trivial_unit_us`` is a master macro-step with a unit that only counts time (no solver): the
  master's own cost (its Python and the LTD core's step) apart from what the wagon's presence costs (its
  ``motion()``, and its step slowed by the interleaved work). The load average is printed at start and end:
  on a 2-CPU machine any other busy process skews the parallel figures.
- The sweep runs 4 cases of the whole window on 1 and on 2 workers. A user's sweep (``--positions 2:52`` over
  a scenario) runs cases of minutes, so per-case start-up weighs less than here.

Run: ``python benchmarks/cosim_speed.py [--wagon detailed|standin] [--window 20] [--macro-step 0.001] [--repeats 3]``.
"""
import argparse
import itertools
import os
import pathlib
import tempfile
import time

import numpy as np


import cosim
from cosim.master.master import Master
from cosim.simulation import WAGON_MODELS
from cosim.sweep import sweep
from ltd_core.train import LTDTrain
from scenarios.loader import load_scenario
from wagon_exudyn.units.ports import CarbodyMotion

_recorded = []


def _recording(index, scenario):
    """The benchmark's wagon model, recording the coupler loads of each step (for the replay)."""
    unit = WAGON_MODELS[_recording.model](index, scenario)
    step = unit.do_step

    def record(h):
        loads = unit.loads.input if unit.loads.input is not None else unit.loads.coef
        _recorded.append(loads.copy())
        step(h)
    unit.do_step = record
    return unit


def _start(sc, index):
    """The wagon's start (s, v) exactly as the master gives it (the LTD core's initial state)."""
    tr = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt).initialize(sc.front_position)
    return float(tr.state.s[index]), float(tr.state.v[index])


def wagon_alone(model, index, sc, window, h, loads=None):
    """Wall time of one wagon unit stepped alone over the window: at rest (no coupler loads) or driven by
    recorded loads. Returns (wall time, final motion)."""
    unit = WAGON_MODELS[model](index, sc)
    unit.initialize(0.0, *_start(sc, index))
    t0 = time.perf_counter()
    if loads is None:
        for _ in range(round(window / h)):
            unit.do_step(h)
    else:                        # fed the cheapest way a unit can be fed: through its bound input buffer
        buffer = np.zeros((2, 3, 2))
        unit.bind_coupler_loads(buffer)
        t0 = time.perf_counter()
        for c in loads:
            buffer[...] = c
            unit.do_step(h)
    wall = time.perf_counter() - t0
    motion = unit.motion()
    unit.close()
    return wall, motion


class _Clock:
    """A unit without a solver: its carbody runs at constant speed (the master's cost alone)."""

    step_size = 1e-3
    concurrent = False

    def check_steps(self, h):
        return round(h / self.step_size)

    def initialize(self, t0, s0, v0):
        self.t, self.s, self.v = t0, s0, v0
        self.out = np.zeros(3)
        return self

    def set_coupler_loads(self, front, rear):
        pass

    def bind_coupler_loads(self, buffer):
        pass

    def bind_motion(self, buffer, acceleration=True):
        buffer[:] = self.s, self.v, 0.0
        self.out = buffer

    def do_step(self, h):
        self.t += h
        self.s += self.v * h
        self.out[:2] = self.s, self.v

    start_step = do_step

    def finish_step(self):
        pass

    def motion(self):
        return CarbodyMotion(self.t, self.s, self.v, 0.0)

    def outputs(self):
        return {**self.motion()._asdict(), "coupler_work": 0.0, "kinetic": 0.0}

    def get_state(self):
        return (self.t, self.s)

    def set_state(self, saved):
        self.t, self.s = saved

    def close(self):
        pass


def master_step_trivial_unit(sc, index, h, n=4000, repeats=5):
    """Best wall time [s] of one master macro-step (Gauss-Seidel) with a :class:`_Clock` at ``index``."""
    tr = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt)
    m = Master(tr, {index: _Clock()}, macro_step=h).initialize(sc.front_position)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            m.do_step()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def timed(**kw):
    """Wall time of a run, the part of it from after initialisation, and its results."""
    t0 = time.perf_counter()
    res = cosim.run("benchmark-curved", **kw)
    return time.perf_counter() - t0, res.attrs["wall_time_s"], res


def interleaved(fs, repeats, key=0):
    """For each of ``fs``, the result of its ``repeats`` calls whose wall time (item ``key`` of the result) is
    least, the figure least disturbed by the rest of the (virtual) machine. The calls are taken in turn (f0,
    f1, ..., f0, f1, ...): the runs whose times a ratio compares meet the same spells of a busy host."""
    results = [[] for _ in fs]
    for _ in range(repeats):
        for f, r in zip(fs, results):
            r.append(f())
    return [min(r, key=lambda x: x[key]) for r in results]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wagon", default="detailed")
    ap.add_argument("--window", type=float, default=20.0)
    ap.add_argument("--macro-step", type=float, default=0.001)
    ap.add_argument("--repeats", type=int, default=3, help="runs of each timed run (best kept)")
    a = ap.parse_args()
    sc = load_scenario("benchmark-curved")
    w, h = a.window, a.macro_step
    print(f"# wagon model: {a.wagon}, window {w} s, macro-step {h} s")
    print(f"load_average_start: {os.getloadavg()[0]:.2f}  # 1-minute load average before the runs")
    warm, _, _ = timed(t_end=sc.output_interval, detailed=[2], wagon=a.wagon, macro_step=h)
    print(f"warm_up_wall_s: {warm:.2f} s  # first mixed run of the process: imports, kernels, contact table")
    alone = {i: wagon_alone(a.wagon, i, sc, w, h)[0] for i in (2, 26)}
    _recorded.clear()
    _recording.model = a.wagon
    _, _, one_res = timed(t_end=w, detailed=[2], wagon=_recording, macro_step=h)    # records the loads
    recorded = list(_recorded)
    one_run, ltd_run, (replay, motion) = interleaved([
        lambda: timed(t_end=w, detailed=[2], wagon=a.wagon, macro_step=h),
        lambda: timed(t_end=w),
        lambda: wagon_alone(a.wagon, 2, sc, w, h, loads=recorded)], a.repeats, key=1)
    ltd = ltd_run[1]
    print(f"all_simplified_wall_s: {ltd_run[0]:.3f} s  # stepping alone {ltd:.3f} s")
    for i, t in alone.items():
        print(f"wagon_{i}_alone_wall_s: {t:.2f} s  # at rest, no coupler loads")
    one, one_stepping = one_run[0], one_run[1]
    print(f"mixed_one_sequential_wall_s: {one:.2f} s  # best of {a.repeats}; stepping alone {one_stepping:.3f} s")
    same = motion.s == one_res.groups["detailed/vehicle_2"]["carbody_position"][-1]
    print(f"wagon_2_replay_wall_s: {replay:.2f} s  # alone, driven by the coupler loads it saw in the mixed run "
          f"({'the same' if same else 'NOT the same'} end position, bit for bit; best of {a.repeats})")
    two, _, _ = timed(t_end=w, detailed=[2, 26], wagon=a.wagon, macro_step=h)
    print(f"mixed_two_sequential_wall_s: {two:.2f} s")
    par = {}
    seq, par[1], par[2] = interleaved(
        [lambda: timed(t_end=w, detailed=[2], wagon=a.wagon, macro_step=h)] +
        [lambda det=det: timed(t_end=w, detailed=det, wagon=a.wagon, macro_step=h, order="jacobi", parallel=True)
         for det in ([2], [2, 26])], a.repeats)
    print(f"mixed_one_parallel_wall_s: {par[1][0]:.2f} s  # jacobi, the wagon stepped beside the LTD core")
    print(f"mixed_two_parallel_wall_s: {par[2][0]:.2f} s  # jacobi, wagon 26 in its own process (start-up included)")
    print(f"mixed_two_parallel_stepping_wall_s: {par[2][1]:.2f} s  # the same run from after initialisation")
    parts = ltd + replay
    extra = one_stepping - parts
    print(f"master_overhead_fraction: {extra / parts:.3f}  # (mixed one - LTD alone - wagon replay) / (LTD + "
          "replay), each stepping alone")
    print(f"master_overhead_per_macro_step_us: {extra / round(w / h) * 1e6:.1f} us")
    trivial = master_step_trivial_unit(sc, 2, h)
    print(f"master_step_trivial_unit_us: {trivial * 1e6:.1f} us  # a macro-step with a solver-free unit (the "
          f"all-simplified run: {ltd / round(w / h) * 1e6:.1f} us a step)")
    print(f"parallel_two_wagons_per_macro_step_us: {par[2][1] / round(w / h) * 1e6:.1f} us  # stepping alone")
    print(f"parallel_two_wagons_ratio: {par[2][0] / seq[0]:.3f}  # two wagons in parallel / one wagon sequential "
          f"({seq[0]:.2f} s in these turns)")
    print(f"parallel_two_wagons_stepping_ratio: {par[2][1] / seq[1]:.3f}  # the same from after initialisation")
    with tempfile.TemporaryDirectory() as d:
        kw = dict(t_end=w, wagon=a.wagon, macro_step=h)
        runs = itertools.count()

        def swept(workers):
            t0 = time.perf_counter()      # a directory of its own: a sweep resumes, it would redo nothing
            sweep(sc, "2:6", output_dir=pathlib.Path(d) / f"run{next(runs)}", workers=workers, **kw)
            return (time.perf_counter() - t0,)
        (s1,), (s2,) = interleaved([lambda: swept(1), lambda: swept(2)], a.repeats)
    print(f"sweep_1_worker_wall_s: {s1:.2f} s  # 4 cases of {w} s, best of {a.repeats}")
    print(f"sweep_2_workers_wall_s: {s2:.2f} s")
    print(f"sweep_speedup_2_workers: {s1 / s2:.2f}")
    print(f"load_average_end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
