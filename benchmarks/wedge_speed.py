"""Cost of the friction wedge models: the equivalent element's kernels per call, the detailed model per step.

Prints ``name: value unit`` lines. Run: ``PYTHONPATH=. python benchmarks/wedge_speed.py``.
"""
import time


import numpy as np

from wagon_exudyn.wedges import equivalent as we
from wagon_exudyn.wedges.characterisation import EquivalentWedge, barber_32_5t, characterise, simulate_detailed


def per_call(fn, args_list, repeat=5):
    """Best wall time per call over ``repeat`` passes through ``args_list`` [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for a in args_list:
            fn(*a)
        best = min(best, (time.perf_counter() - t0) / len(args_list))
    return best


def main():
    params = barber_32_5t()
    p = EquivalentWedge.from_parameters(params).packed
    rng = np.random.default_rng(1)
    n = 20000
    z = rng.uniform(-0.02, 0.02, n).tolist()
    v = rng.uniform(-0.2, 0.2, n).tolist()
    anchor = (np.array(z) + rng.uniform(-2e-4, 2e-4, n)).tolist()
    slip = rng.choice([-1.0, 0.0, 1.0], n).tolist()
    we.elastoplastic_force(0.0, 0.0, 0.0, 0.0, p)  # compile
    we.elastoplastic_update(0.0, 0.0, 0.0, p)
    we.regularised_force(0.0, 0.0, p)
    t_ep = per_call(we.elastoplastic_force, [(a, b, c, d, p) for a, b, c, d in zip(z, v, anchor, slip)])
    t_up = per_call(we.elastoplastic_update, [(a, c, d, p) for a, c, d in zip(z, anchor, slip)])
    t_reg = per_call(we.regularised_force, [(a, b, p) for a, b in zip(z, v)])
    print(f"elastoplastic_force_python_call: {t_ep * 1e6:.3f} us")
    print(f"elastoplastic_update_python_call: {t_up * 1e6:.3f} us")
    print(f"regularised_force_python_call: {t_reg * 1e6:.3f} us")

    zh = 5e-3 * np.sin(np.linspace(0.0, 200 * np.pi, 1_000_001))
    we.elastoplastic_history(zh[:10], p, 0.0, 0.0)
    t0 = time.perf_counter()
    we.elastoplastic_history(zh, p, 0.0, 0.0)
    print(f"elastoplastic_force_and_update_compiled: {(time.perf_counter() - t0) / zh.size * 1e9:.1f} ns")

    steps = 20000
    t = np.arange(steps + 1) * 1e-4
    zd = 5e-3 * np.sin(2 * np.pi * 2.0 * t)
    for qs, tag in ((True, "quasi_static"), (False, "dynamic")):
        t0 = time.perf_counter()
        simulate_detailed(params, t, zd, quasi_static=qs)
        print(f"detailed_step_{tag}: {(time.perf_counter() - t0) / steps * 1e6:.1f} us")
    t0 = time.perf_counter()
    c = characterise(params, 5e-3, 2.0)
    print(f"characterise_3_cycles_2000_steps: {time.perf_counter() - t0:.3f} s")
    print(f"energy_per_cycle_detailed_5mm_2Hz: {c.energy_detailed:.2f} J")
    print(f"energy_per_cycle_equivalent_5mm_2Hz: {c.energy_equivalent:.2f} J")


if __name__ == "__main__":
    main()
