"""Cost of the wheel-rail force law of the time loop (geometry lookup + Hertz + Polach creep).

Prints ``name: value unit`` lines:
- ``contact_us_per_wheelset``: one call of the compiled force law for the two wheels of a wheelset;
- ``contact_us_per_wheel_call``: one call for a single wheel (one Exudyn contact element per wheel);
- ``contact_us_per_wagon_8_wheels``: one vectorised call for the 8 wheels of a wagon;
- ``contact_table_build_s``: building the S1002/UIC60 1:40 table.
"""


import time

import numpy as np

from wagon_exudyn.wheel_rail.contact import ContactTable
from wagon_exudyn.wheel_rail.contact_kernel import N_OUT, contact_forces
from wagon_exudyn.wheel_rail.profiles import s1002, uic60


def _state(table: ContactTable, n_wheelsets: int) -> tuple[np.ndarray, np.ndarray]:
    """Wheelsets running at 20 m/s near the centre line, loaded by about 100 kN per wheel."""
    ys = np.linspace(-0.004, 0.005, n_wheelsets)
    look = table.lookup(ys)
    state = np.zeros((2 * n_wheelsets, 10))
    state[:, 0] = ys.repeat(2)
    state[:, 1] = (look["height"] - 1.0e-4).repeat(2)
    state[:, 2] = look["roll"].repeat(2)
    state[:, 3] = 1e-3
    state[:, 4] = 20.0
    state[:, 5] = 0.01
    state[:, 8] = 20.0 / table.r0
    side = np.tile([0, 1], n_wheelsets).astype(np.int64)
    return side, state


def _time_per_call(args, repeats: int) -> float:
    values, slopes, y0, dy, side, state, params, out = args
    contact_forces(values, slopes, y0, dy, side, state, params, out)   # compile / warm up
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeats):
            contact_forces(values, slopes, y0, dy, side, state, params, out)
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


def main():
    t0 = time.perf_counter()
    table = ContactTable(s1002(), uic60())
    build = time.perf_counter() - t0
    values, slopes, y0, dy = table.kernel_arguments()
    params = np.array([0.3, table.shear_modulus, 0.1, 0.0])
    results = {}
    for name, n_ws, pick in (("contact_us_per_wheelset", 1, slice(None)),
                             ("contact_us_per_wheel_call", 1, slice(0, 1)),
                             ("contact_us_per_wagon_8_wheels", 4, slice(None))):
        side, state = _state(table, n_ws)
        side, state = np.ascontiguousarray(side[pick]), np.ascontiguousarray(state[pick])
        out = np.empty((side.size, N_OUT))
        results[name] = 1e6 * _time_per_call((values, slopes, y0, dy, side, state, params, out), 20000)
    for name, value in results.items():
        print(f"{name}: {value:.2f} us")
    print(f"contact_us_per_wheelset_in_8_wheel_call: {results['contact_us_per_wagon_8_wheels'] / 4:.2f} us")
    print(f"contact_table_build_s: {build:.2f} s")


if __name__ == "__main__":
    main()
