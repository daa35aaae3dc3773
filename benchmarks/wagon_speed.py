"""Speed of the detailed wagon alone on benchmark-curved at 60 km/h with the full contact model.

Runs 60 s of simulated time through curve 6 (R = 200 m, its clothoids and straights around it) and prints
``wall_s_per_sim_s`` and ``steps_per_s`` (solver steps of 1 ms per wall second). Not a timed test.
"""
from __future__ import annotations

import time

from scenarios.loader import load_scenario
from wagon_exudyn.wagon.model import DetailedWagon, default_contact_table
from wagon_exudyn.wagon.run import DriveRig


def main(sim_time: float = 60.0, s_start: float = 23700.0, macro_step: float = 0.01):
    sc = load_scenario("benchmark-curved")
    default_contact_table()                      # built once, not timed
    w = DriveRig(DetailedWagon(sc.track), 60.0).initialize(0.0, s_start)
    w.do_step(macro_step)                        # first step: compilation and Jacobian, not timed
    n = int(round(sim_time / macro_step))
    t0 = time.perf_counter()
    for _ in range(n):
        w.do_step(macro_step)
        w.outputs()
    wall = time.perf_counter() - t0
    o = w.outputs()
    w.close()
    steps = sim_time / w.step_size
    print(f"distance_m: {o['s'] - s_start:.1f} m")
    print(f"wall_s_per_sim_s: {wall / sim_time:.4f} s/s")
    print(f"steps_per_s: {steps / wall:.0f} 1/s")


if __name__ == "__main__":
    main()
