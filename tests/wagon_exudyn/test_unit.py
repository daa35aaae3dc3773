"""The WagonUnit interface shared by the detailed wagon and its rigid stand-in: coupler loads and motion."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from scenarios.loader import load_scenario
from wagon_exudyn.standin import RigidWagonStandIn
from wagon_exudyn.unit import CouplerLoads


def test_coupler_loads_polynomials_and_sums():
    c = CouplerLoads()
    c.set(2.0, [[1e5, 2e3], [1e4, -1e2], [50.0, 0.0]], [-9e4, 1e3])      # rear: a constant (one row)
    tau = 0.004
    expected_front = np.array([1e5 + 1e4 * tau + 25.0 * tau**2, 2e3 - 1e2 * tau])
    assert np.allclose(c.at(2.0 + tau), [expected_front, [-9e4, 1e3]], rtol=1e-15)
    assert c.longitudinal_sum(2.0 + tau) == pytest.approx(float(c.at(2.0 + tau)[:, 0].sum()), rel=1e-15)


@pytest.mark.parametrize("front,match", [([[np.nan, 0.0]], "non-finite"), ([[np.inf, 0.0], [0.0, 0.0]], "non-finite"),
                                         ([[1.0, 2.0, 3.0]], "shape"), (np.zeros((4, 2)), "shape")])
def test_coupler_loads_refuse_bad_coefficients(front, match):
    with pytest.raises(ModelError, match=match):
        CouplerLoads().set(0.0, front, [0.0, 0.0])


def test_coupler_loads_accept_huge_finite_coefficients():
    """Their sum overflows; each is finite, so they are accepted (the sum is only a quick first test)."""
    c = CouplerLoads()
    c.set(0.0, [[1e308, 0.0], [1e308, 0.0]], [[1e308, 0.0]])
    assert np.isfinite(c.coef).all()


def test_standin_motion_is_its_outputs():
    sc = load_scenario("benchmark-curved")
    u = RigidWagonStandIn(sc.consist.vehicles[3], sc.track, step_size=sc.dt)
    u.initialize(0.0, 3000.0, 10.0)
    try:
        u.set_coupler_loads([[2e5, 0.0]], [[-1e5, 0.0]])
        for _ in range(5):
            u.do_step(2e-3)
        m, o = u.motion(), u.outputs()
        assert (m.time, m.s, m.v, m.a) == (o["time"], o["s"], o["v"], o["a"])
        assert m.a > 0.0
    finally:
        u.close()


def test_detailed_wagon_motion_is_its_outputs():
    from wagon_exudyn.contact_cache import default_table
    from wagon_exudyn.wagon import DetailedWagon
    sc = load_scenario("benchmark-curved")
    w = DetailedWagon(sc.track, contact_table=default_table(), step_size=sc.dt)
    w.initialize(0.0, 3000.0, 5.0)
    try:
        w.set_coupler_loads([[1e5, 0.0], [1e6, 0.0]], [[-5e4, 0.0]])
        for _ in range(10):
            w.do_step(2e-3)
        m, o = w.motion(), w.outputs()
        assert (m.time, m.s, m.v, m.a) == (o["time"], o["s"], o["v"], o["a"])
        assert m.time == pytest.approx(0.02) and m.s > 3000.0
    finally:
        w.close()
