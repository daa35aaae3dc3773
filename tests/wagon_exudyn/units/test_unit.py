"""The ports shared by the detailed wagon and its rigid stand-in (wagon_exudyn.units.base.ExudynUnit): coupler
loads and motion."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from scenarios.loader import load_scenario
from wagon_exudyn.units.ports import CouplerLoads
from wagon_exudyn.units.standin import RigidWagonStandIn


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
    from wagon_exudyn.wagon.model import DetailedWagon
    from wagon_exudyn.wheel_rail.contact_cache import default_table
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


def _varying_loads(k):
    """A different polynomial each macro-step (every coefficient in use)."""
    return ((2e5 + 1e3 * k, 5e2), (1e6, -2e3), (3e7, 1e4)), ((-1e5 - 5e2 * k, -3e2), (-2e5, 1e3), (0.0, 0.0))


def test_bound_coupler_loads_drive_the_unit_as_set_coupler_loads():
    """Loads written into a bound buffer before each step move the unit exactly as set_coupler_loads does."""
    sc = load_scenario("benchmark-curved")
    units = [RigidWagonStandIn(sc.consist.vehicles[3], sc.track, step_size=sc.dt).initialize(0.0, 3000.0, 10.0)
             for _ in range(2)]
    buffer = np.zeros((2, 3, 2))
    units[1].bind_coupler_loads(buffer)
    try:
        for k in range(20):
            front, rear = _varying_loads(k)
            units[0].set_coupler_loads(front, rear)
            buffer[...] = (front, rear)
            for u in units:
                u.do_step(2e-3)
        a, b = (u.motion() for u in units)
        assert a == b and a.v > 10.0
        assert units[0].coupler_work == units[1].coupler_work != 0.0
        assert np.array_equal(units[0].loads.at(units[0].time), units[1].loads.at(units[1].time))
        # set_coupler_loads on a bound unit still works: it writes the buffer, which the next step latches
        units[1].set_coupler_loads([[7e4, 0.0]], [[0.0, 0.0]])
        assert buffer[0, 0, 0] == 7e4 and buffer[0, 1, 0] == 0.0
    finally:
        for u in units:
            u.close()


@pytest.mark.parametrize("buffer", [np.zeros((2, 3)), np.zeros((2, 3, 2), dtype=np.float32), [[0.0] * 2] * 3])
def test_bind_coupler_loads_refuses_other_buffers(buffer):
    with pytest.raises(ModelError, match="shape"):
        CouplerLoads().bind(buffer)


@pytest.mark.parametrize("acceleration", [True, False])
def test_bound_motion_is_written_after_every_step(acceleration):
    sc = load_scenario("benchmark-curved")
    u = RigidWagonStandIn(sc.consist.vehicles[3], sc.track, step_size=sc.dt).initialize(0.0, 3000.0, 10.0)
    out = np.full(3, -1.0)
    try:
        u.bind_motion(out, acceleration=acceleration)
        a0 = out[2]
        assert tuple(out) == tuple(u.motion())[1:]
        for k in range(5):
            u.set_coupler_loads(*_varying_loads(k))
            u.do_step(2e-3)
            m = u.motion()
            assert (out[0], out[1]) == (m.s, m.v)
            assert out[2] == (m.a if acceleration else a0)
        assert m.s > 3000.0 and m.a != a0
    finally:
        u.close()


@pytest.mark.parametrize("buffer", [np.zeros(2), np.zeros(3, dtype=np.float32), [0.0, 0.0, 0.0]])
def test_bind_motion_refuses_other_buffers(buffer):
    sc = load_scenario("benchmark-curved")
    u = RigidWagonStandIn(sc.consist.vehicles[3], sc.track, step_size=sc.dt).initialize(0.0, 3000.0, 10.0)
    try:
        with pytest.raises(ModelError, match="shape"):
            u.bind_motion(buffer)
    finally:
        u.close()


def test_detailed_wagon_motion_read_between_steps_changes_nothing():
    """motion() at every macro-step boundary (the state it reads is reused by the next step) leaves the run
    bit for bit as without; after set_state it reads the restored state; a bound output gets motion()'s."""
    from wagon_exudyn.wagon.model import DetailedWagon
    from wagon_exudyn.wheel_rail.contact_cache import default_table
    sc = load_scenario("benchmark-curved")
    wagons = [DetailedWagon(sc.track, contact_table=default_table(), step_size=sc.dt) for _ in range(2)]
    try:
        for w in wagons:
            w.initialize(0.0, 3000.0, 5.0)
        seen = []
        for k in range(40):
            for j, w in enumerate(wagons):
                w.set_coupler_loads(*_varying_loads(k))
                w.do_step(2e-3)
                if j == 0:
                    seen.append(w.motion())
        q = [w.get_state().q for w in wagons]
        assert np.array_equal(q[0], q[1])
        assert wagons[0].motion() == wagons[1].motion() == seen[-1]
        saved = wagons[0].get_state()
        wagons[0].do_step(2e-3)
        moved = wagons[0].motion()
        wagons[0].set_state(saved)
        back = wagons[0].motion()
        assert back.s == seen[-1].s and back.v == seen[-1].v and moved.s != back.s
        # the bound output: (s, v) of motion() after each step, the acceleration left alone when not asked for
        out = np.zeros(3)
        wagons[1].bind_motion(out, acceleration=False)
        wagons[1].do_step(2e-3)
        m = wagons[1].motion()
        assert (out[0], out[1]) == (m.s, m.v) and out[2] == seen[-1].a != m.a
    finally:
        for w in wagons:
            w.close()
