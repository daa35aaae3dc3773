"""The detailed wagon on cant: wheel loads on a cant ramp, and the carbody's roll on its side bearers."""
import exudyn as exu
import numpy as np
import pytest

from scenarios.loader import load_scenario
from wagon_exudyn.wagon import forces as wf
from wagon_exudyn.wagon.model import DetailedWagon
from wagon_exudyn.wagon.run import DriveRig
from tests.wagon_exudyn.wagon.side_bearer_numpy import side_bearer_force_numpy
from wagon_exudyn.wagon.side_bearer import side_bearer_force
from wagon_exudyn.wheel_rail.contact_kernel import OUT

#: Entry of the R = 200 m curve of benchmark-curved: a 30 m clothoid with a 0-160 mm linear cant ramp.
RAMP_START = 24020.0


@pytest.fixture(scope="module")
def track():
    return load_scenario("benchmark-curved").track


def _axle_roll_residual(wagon, axle):
    """Roll-moment balance [N m] about the centre of wheelset ``axle`` (0..3): contact moments (the wheel
    loads and lateral forces reported by outputs) plus the primary adapters' reactions, through the axle
    boxes, at the journals. Zero for a wheelset in (quasi-static) equilibrium."""
    wheels = wagon.wheel_forces()
    m_contact = wheels[2 * axle, OUT.index("mx")] + wheels[2 * axle + 1, OUT.index("mx")]
    m_boxes = 0.0
    for k, y in ((2 * axle, -wagon.p.journal_half_spacing), (2 * axle + 1, wagon.p.journal_half_spacing)):
        obj, mbs = wagon.assembly.primary_springs[k], wagon.assembly.mbs
        fz = mbs.GetObjectOutput(obj, exu.OutputVariableType.ForceLocal)[2]
        tx = mbs.GetObjectOutput(obj, exu.OutputVariableType.TorqueLocal)[0]
        m_boxes += y * fz + tx
    return m_contact + m_boxes, m_contact


def test_wheel_loads_on_a_cant_ramp_balance_the_wheelset(track):
    """At 60 km/h on the R 200 m entry ramp the rail plane under a wheelset rolls at 0.06 rad/s. The wheel
    loads reported must be those the solver balanced: the roll moments on each leading wheelset close to
    2 % (outputs that read the state one solver step behind its time miss it by 110 kN m)."""
    w = DriveRig(DetailedWagon(track), 60.0).initialize(0.0, RAMP_START - 10.0)
    try:
        w.do_step(1.0)                    # axles 1-3 on the ramp
        for axle, loaded in ((0, 5e4), (1, 3e4), (2, 1e4)):
            residual, m_contact = _axle_roll_residual(w, axle)
            assert abs(m_contact) > loaded   # the ramp does load the wheels unequally
            assert abs(residual) < 0.02 * abs(m_contact), (axle, residual, m_contact)
        o = w.outputs()
        assert np.max(np.abs(o["dQ_Q"])) < 0.5
    finally:
        w.close()


def test_side_bearer_law_against_numpy():
    k, p0, travel, k_stop = 1.0e6, 2.0e4, 0.0159, 5.0e7
    d = np.linspace(-0.05, 0.05, 2001)
    ref = side_bearer_force_numpy(d, k, p0, travel, k_stop)
    got = np.array([side_bearer_force(x, k, p0, travel, k_stop) for x in d])
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-9)
    # hand values: preload at set-up height, zero when lifted, solid stop beyond the travel
    assert side_bearer_force(0.0, k, p0, travel, k_stop) == pytest.approx(p0)
    assert side_bearer_force(-0.03, k, p0, travel, k_stop) == 0.0
    assert side_bearer_force(travel + 1e-3, k, p0, travel, k_stop) == pytest.approx(k * (travel + 0.02) + k_stop * 1e-3)


@pytest.mark.slow
def test_carbody_roll_is_held_by_the_side_bearers_under_cant_excess(track):
    """At 10 km/h in the R 200 m curve (160 mm cant: 1.0 m/s^2 of cant excess) the carbody leans inwards
    onto its side bearers; they go solid, so its roll on the bolsters stays near travel / half spacing
    (25 mrad) instead of the 0.13-0.22 rad of a carbody resting on linear side-bearer springs alone."""
    w = DriveRig(DetailedWagon(track), 10.0).initialize(0.0, RAMP_START + 40.0)
    try:
        w.do_step(8.0)
        q, _ = w.body_coordinates()
        rel = [q[6 * wf.CARBODY + 3] - q[6 * b + 3] for b in wf.BOLSTERS]
        limit = w.p.side_bearer_travel / w.p.side_bearer_half_spacing
        for r in rel:
            assert 0.8 * limit < abs(r) < 1.5 * limit, rel
        o = w.outputs()
        assert np.max(np.abs(o["dQ_Q"])) < 0.6
    finally:
        w.close()
