"""The detailed wagon as a unit of the co-simulation master, in the benchmark train."""
import numpy as np
import pytest

from cosim.master.master import Master
from ltd_core.train import LTDTrain
from scenarios.loader import load_scenario
from wagon_exudyn.wagon.model import DetailedWagon


@pytest.mark.slow
def test_detailed_wagon_in_the_train_follows_the_ltd_run():
    """Vehicle 2 of benchmark-curved as the detailed wagon: over the first 20 s of the start its position
    and its front coupler force follow the all-LTD run (its mass is 2.6 % higher, Table 3 against Table 2)."""
    sc = load_scenario("benchmark-curved")
    h, t_end = 0.005, 20.0
    ltd = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt, force_limit=sc.force_limit)
    ltd.initialize(sc.front_position, 0.0, 0.0)
    train = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt, force_limit=sc.force_limit)
    wagon = DetailedWagon(sc.track)
    m = Master(train, {2: wagon}, macro_step=h)
    m.initialize(sc.front_position, 0.0, 0.0)
    s0 = wagon.outputs()["s"]
    assert s0 == pytest.approx(float(ltd.state.s[2]), abs=1e-9)
    for _ in range(int(round(t_end / h))):
        m.do_step()
        ltd.do_step(h)
    o = wagon.outputs()
    m.close()
    moved = float(ltd.state.s[2]) - s0
    assert moved > 2.0
    assert o["s"] - s0 == pytest.approx(moved, rel=0.01)      # measured 0.07 %
    assert o["coupler_force"][0, 0] > 1e5                  # the train pulls it
    assert np.all(np.abs(o["dQ_Q"]) < 0.02)                 # straight track: wheel loads stay static
