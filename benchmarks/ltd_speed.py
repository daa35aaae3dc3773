"""Speed of the LTD core: ns per vehicle-step at 52 and 500 vehicles, and the whole benchmark-straight run.

Prints ``name: value unit`` lines. Run: ``python benchmarks/ltd_speed.py``.
"""
import time


from cosim.simulation import run
from ltd_core.train import LTDTrain
from scenarios.loader import load_scenario


def distributed_500(name):
    """500 vehicles: 2 head locomotives, 248 wagon pairs and 2 mid-train remote locomotives (distributed power)."""
    return load_scenario(name, {
        "consist.units": [{"vehicles": ["locomotive"], "count": 2}, {"vehicles": ["wagon", "wagon"], "count": 124},
                          {"vehicles": ["locomotive"], "count": 2}, {"vehicles": ["wagon", "wagon"], "count": 124}],
        "consist.front_position_m": 8000.0})


def ns_per_vehicle_step(sc, seconds=20.0, warm_up=300.0):
    """Time ``seconds`` of simulation after ``warm_up`` s, when the train runs at line speed (the state of
    most of a run; below 1 m/s the resistances' tanh fade-in costs more)."""
    train = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt)
    train.initialize(sc.front_position)
    train.do_step(warm_up)
    t0 = time.perf_counter()
    train.do_step(seconds)
    wall = time.perf_counter() - t0
    return wall / (train.steps_for(seconds) * sc.consist.n_vehicles) * 1e9


def main():
    for name, tag in (("benchmark-straight", ""), ("benchmark-curved", "_curved")):
        sc = load_scenario(name)
        print(f"ns_per_vehicle_step_52{tag}: {ns_per_vehicle_step(sc):.1f} ns")
        print(f"ns_per_vehicle_step_500{tag}: {ns_per_vehicle_step(distributed_500(name), 5.0):.1f} ns")
    for name, key in (("benchmark-straight", "benchmark_straight_wall_s"), ("benchmark-curved", "benchmark_curved_wall_s")):
        t0 = time.perf_counter()
        res = run(name, output=f"/tmp/longtrain_bench_{name}.h5")
        print(f"{key}: {time.perf_counter() - t0:.2f} s  # {res.time[-1]:.0f} s simulated, output included")
    train = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt)
    train.initialize(sc.front_position)
    train.do_step(sc.dt)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        train.do_step(sc.dt)
    print(f"do_step_overhead_us: {(time.perf_counter() - t0) / n * 1e6:.1f} us  # one 1-step macro-step, 52 vehicles")


if __name__ == "__main__":
    main()
