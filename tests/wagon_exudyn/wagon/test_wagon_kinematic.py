"""Kinematic input of the wagon units: neighbours' coupling points given, connection laws evaluated inside."""
import math

import numpy as np
import pytest

from ltd_core.connection_laws import ConnectionType, LinearSpring
from ltd_core.errors import ModelError
from ltd_core.track import Section, Track
from scenarios.loader import load_scenario
from wagon_exudyn.units.standin import RigidWagonStandIn


@pytest.fixture(scope="module")
def level():
    return Track([Section.straight(2000.0, 30.0)], planar=True, name="level")


@pytest.fixture(scope="module")
def wagon_type():
    sc = load_scenario("benchmark-straight")
    return sc.consist.vehicles[2]


def test_standin_on_a_spring_to_a_fixed_neighbour_oscillates_at_sqrt_k_over_m(level, wagon_type):
    """A rigid wagon (no resistance) tied by a linear spring to a fixed point, released 5 mm stretched:
    deflection d0 cos(sqrt(k/m) t), within 1 % of d0 over three periods, energy kept within 1e-3."""
    k, d0, s0 = 1.0e7, 0.005, 500.0
    m = wagon_type.mass
    w = RigidWagonStandIn(wagon_type, level, resistance_factor=0.0)
    w.connect(front=ConnectionType("spring", LinearSpring(k), gears_in_series=1))
    w.initialize(0.0, s0, 0.0)
    s_n = s0 + wagon_type.coupling_offset + d0
    om = math.sqrt(k / m)
    worst, e0 = 0.0, 0.5 * k * d0 * d0
    try:
        for i in range(1, int(3 * 2 * math.pi / om / 0.01)):
            w.set_neighbour_kinematics(front=(s_n, 0.0))
            w.do_step(0.01)
            o = w.outputs()
            delta = s_n - (o["s"] + wagon_type.coupling_offset)
            worst = max(worst, abs(delta - d0 * math.cos(om * o["time"])))
            energy = 0.5 * m * o["v"] ** 2 + 0.5 * k * delta ** 2
            assert abs(energy - e0) < 1e-3 * e0
    finally:
        w.close()
    assert worst < 0.01 * d0


def test_kinematic_input_is_checked(level, wagon_type):
    w = RigidWagonStandIn(wagon_type, level)
    with pytest.raises(ModelError, match="ConnectionType"):
        w.connect(front="coupler")
    w.connect(rear=ConnectionType("spring", LinearSpring(1e7), gears_in_series=1))
    with pytest.raises(ModelError, match="front end is not connected"):
        w.set_neighbour_kinematics(front=(1.0, 0.0), rear=(0.0, 0.0))
    with pytest.raises(ModelError, match="rear end is connected"):
        w.set_neighbour_kinematics()
    with pytest.raises(ModelError, match="finite"):
        w.set_neighbour_kinematics(rear=(float("nan"), 0.0))


def test_standin_kinematic_state_restores(level, wagon_type):
    """Save, run on, restore, run the same steps again: the same motion and connection state."""
    sc = load_scenario("benchmark-straight")
    coupler = sc.consist.connections[1]
    w = RigidWagonStandIn(wagon_type, level)
    w.connect(front=coupler, rear=coupler)
    w.initialize(0.0, 500.0, 10.0)
    off = wagon_type.coupling_offset

    def run(n, t0):
        out = []
        for i in range(n):
            t = t0 + 0.01 * i
            w.set_neighbour_kinematics(front=(500.0 + off + 10.0 * t + 0.02 * math.sin(3 * t), 10.0 + 0.06 * math.cos(3 * t)),
                                       rear=(500.0 - off + 10.0 * t, 10.0))
            w.do_step(0.01)
            out.append((w.outputs()["s"], *w.loads.at(w.time)[:, 0]))
        return np.array(out)
    try:
        run(50, 0.0)
        saved = w.get_state()
        a = run(50, 0.5)
        w.set_state(saved)
        b = run(50, 0.5)
    finally:
        w.close()
    assert np.max(np.abs(a[:, 1:])) > 1e4                   # the couplers do carry load
    # generalized-alpha's algorithmic accelerations are not restorable: positions agree to ~1e-6 m, and the
    # stiff gears (locked 125 MN/m) turn that into some 100 N of 50 kN
    assert np.max(np.abs(a[:, 0] - b[:, 0])) < 1e-5
    assert np.max(np.abs(a[:, 1:] - b[:, 1:])) < 0.01 * np.max(np.abs(a[:, 1:]))


@pytest.mark.slow
def test_detailed_wagon_between_given_neighbours_follows_them():
    """The detailed wagon coupled by the benchmark's couplers to neighbours whose coupling points move at
    10 m/s and then accelerate at 0.3 m/s^2: it runs with them (speed within 0.05 m/s at the end), and the
    net coupler force it receives equals m a plus its running resistance within 5 % (Newton's law through
    the connection laws evaluated inside the unit). Save/restore continues the same motion."""
    from wagon_exudyn.wagon.model import DetailedWagon
    sc = load_scenario("benchmark-straight")
    coupler = sc.consist.connections[1]
    w = DetailedWagon(sc.track)
    w.connect(front=coupler, rear=coupler)
    s0, off = 2000.0, w.coupling_offset
    w.initialize(0.0, s0, 10.0)

    def neighbours(t):
        acc = max(0.0, t - 1.0)
        return (10.0 * t + 0.15 * acc * acc, 10.0 + 0.3 * acc)

    net = []
    try:
        for i in range(400):                       # 4 s: 1 s steady, 3 s accelerating
            t = 0.01 * i
            d, v = neighbours(t)
            w.set_neighbour_kinematics(front=(s0 + off + d, v), rear=(s0 - off + d, v))
            w.do_step(0.01)
            o = w.outputs()
            if o["time"] > 2.5:
                net.append((o["coupler_force"][0, 0] + o["coupler_force"][1, 0], o["a"], o["resistance"]))
            if i == 300:
                saved, q_saved = w.get_state(), w.body_coordinates()[0]
        v_end = neighbours(4.0)[1]
        assert abs(o["v"] - v_end) < 0.05
        f, a, r = np.array(net).T
        m = w.p.total_mass
        assert np.mean(f) == pytest.approx(m * np.mean(a) - np.mean(r), rel=0.05)
        assert np.mean(a) == pytest.approx(0.3, rel=0.1)
        q_end = w.body_coordinates()[0]
        w.set_state(saved)
        assert np.array_equal(w.body_coordinates()[0], q_saved)        # the body coordinates are restored
        for i in range(301, 400):
            t = 0.01 * i
            d, v = neighbours(t)
            w.set_neighbour_kinematics(front=(s0 + off + d, v), rear=(s0 - off + d, v))
            w.do_step(0.01)
        assert np.max(np.abs(w.body_coordinates()[0] - q_end)) < 1e-5
    finally:
        w.close()
