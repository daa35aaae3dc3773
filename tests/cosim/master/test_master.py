"""The co-simulation master with Exudyn stand-ins (rigid bodies on prismatic joints) for detailed wagons."""
import numpy as np
import pytest

import cosim
from cosim.errors import CosimError
from cosim.master.master import Master
from scenarios.loader import load_scenario
from tests.conftest import constant_pull, straight_track, uniform_chain
from wagon_exudyn.units.standin import RigidWagonStandIn


def _frictionless_standin(vehicle, track, dt):
    u = RigidWagonStandIn(vehicle, track, step_size=dt)
    u.resistance = lambda s, v: 0.0
    return u


def _coupling_error(order, ext, h, dt=2.5e-4, t_end=5.0):
    """Interface energy error of a smooth case: 10 masses, linear couplers, a constant pull, wagon 5 in Exudyn."""
    consist = uniform_chain(10, mass=1e5, stiffness=1e7, effort=1e5)
    track = straight_track()
    train = constant_pull(consist, track, dt=dt)
    m = Master(train, {5: _frictionless_standin(consist.vehicles[5], track, dt)}, macro_step=h, order=order,
               extrapolation=ext).initialize()
    try:
        for _ in range(round(t_end / h)):
            m.do_step()
        return abs(m.interface_energy()["error"][5])
    finally:
        m.close()


@pytest.mark.slow
@pytest.mark.parametrize("order", ["gauss-seidel", "jacobi"])
def test_coupling_error_converges_with_the_promised_order(order):
    """Halving H divides the coupling error by 2^(p+1) for extrapolation order p (p = 0, 1, 2)."""
    for ext in (0, 1, 2):
        e = [_coupling_error(order, ext, h) for h in (0.008, 0.004)]
        ratio = e[0] / e[1]
        assert 0.75 * 2 ** (ext + 1) < ratio < 1.4 * 2 ** (ext + 1), (order, ext, e)


@pytest.mark.slow
def test_standin_mixed_run_reproduces_the_simplified_run():
    """Vehicles 2 and 26 as Exudyn rigid bodies: coupler forces within 0.1 % of the peak force.

    At the LTD step of 1 ms the stand-in's generalized-alpha and the LTD core's semi-implicit Euler differ
    by about 0.1 % of the peak at the first slack take-up (an integration, not a coupling, difference that
    halves with the step), so this check runs both at 0.5 ms.
    """
    sc = load_scenario("benchmark-straight", {"simulation.dt_s": 5e-4})
    ref = cosim.run(sc, t_end=30.0)
    mix = cosim.run(sc, t_end=30.0, detailed=[2, 26], wagon="standin", extrapolation=0)
    f0, f1 = ref.connections["force"], mix.connections["force"]
    peak = np.abs(f0).max()
    assert peak > 5e5
    assert np.abs(f1 - f0).max() < 1e-3 * peak
    # the detailed vehicles' own positions come from Exudyn and match the simplified ones
    assert np.abs(mix.vehicles["position"][:, [2, 26]] - ref.vehicles["position"][:, [2, 26]]).max() < 1e-3
    assert set(mix.groups) == {"detailed/vehicle_2", "detailed/vehicle_26", "cosim"}


def test_mixed_energy_balance_closes():
    """Whole train (LTD vehicles + Exudyn wagons): within 1 % of the traction work, coupling error included."""
    res = cosim.run("benchmark-straight", t_end=20.0, detailed=[2, 3, 51], wagon="standin")
    e = res.energy
    lhs = (e["kinetic"] - e["kinetic"][0]) + (e["stored"] - e["stored"][0])
    rhs = e["traction_work"] - e["resistance_work"] - e["dissipated"]
    assert e["traction_work"][-1] > 1e6
    assert np.abs(lhs - rhs).max() < 0.01 * e["traction_work"][-1]
    err = res.groups["cosim"]["interface_energy_error"]
    assert err.shape[1] == 3 and np.all(np.isfinite(err))


@pytest.mark.parametrize("detailed,match", [
    ([0], "locomotive"), ([1], "locomotive"), ([52], "outside the train"), ([-1], "outside the train"),
    ("2,2", "twice"), ("x", "vehicle indices"),
])
def test_bad_detailed_indices_are_refused(detailed, match):
    with pytest.raises(CosimError, match=match):
        cosim.Simulation("benchmark-straight", detailed=detailed, wagon="standin")


def test_bad_master_options_are_refused():
    for kwargs, match in ((dict(order="newton"), "order"), (dict(extrapolation=3), "extrapolation"),
                          (dict(macro_step=0.0015), "macro_step")):
        with pytest.raises(CosimError, match=match):
            cosim.Simulation("benchmark-straight", detailed=[2], wagon="standin", **kwargs)


class _WithoutFinish:
    """A wagon unit lacking one part of the contract (finish_step)."""

    def __init__(self, unit):
        self._unit = unit

    def __getattr__(self, name):
        if name == "finish_step":
            raise AttributeError(name)
        return getattr(self._unit, name)


def _standin_without_finish(index, scenario):
    from cosim.simulation import WAGON_MODELS
    return _WithoutFinish(WAGON_MODELS["standin"](index, scenario))


def test_a_unit_outside_the_contract_is_refused():
    """The master names the vehicle, the unit's type and the contract it misses; a conforming unit passes."""
    with pytest.raises(CosimError, match=r"the unit at vehicle 2, a _WithoutFinish, is not allowed; it must have "
                                         r"the methods and attributes of cosim\.unit\.WagonUnit"):
        cosim.Simulation("benchmark-straight", detailed=[2], wagon=_standin_without_finish)
    assert cosim.Simulation("benchmark-straight", detailed=[2], wagon="standin").master is not None


def test_detailed_wagons_next_to_each_other_and_last():
    """Two detailed wagons coupled to each other (2, 3) and the last vehicle: the run goes and they move."""
    res = cosim.run("benchmark-curved", t_end=20.0, detailed="2:4,51", wagon="standin", macro_step=0.002)
    pos = res.groups["detailed/vehicle_51"]["carbody_position"]
    assert pos[-1] > pos[0]
    assert np.allclose(res.vehicles["position"][:, 3], res.groups["detailed/vehicle_3"]["carbody_position"])


@pytest.mark.slow
def test_wagons_in_processes_give_the_same_run():
    """Jacobi with each stand-in in its own process: bit for bit the in-process run."""
    kw = dict(t_end=3.0, detailed=[2, 26], wagon="standin", order="jacobi", macro_step=0.002)
    a = cosim.run("benchmark-straight", **kw)
    b = cosim.run("benchmark-straight", parallel=True, **kw)
    assert np.array_equal(a.connections["force"], b.connections["force"])
    assert np.array_equal(a.groups["detailed/vehicle_26"]["carbody_position"],
                          b.groups["detailed/vehicle_26"]["carbody_position"])


def test_iterated_macro_steps_restore_the_wagons_and_agree():
    """Iterating each macro-step (states saved and restored) with a stand-in next to the locomotives: the run
    stays stable and its coupler forces agree with the non-iterated run within 1 % of the peak (it went
    unstable, 20 MN at 1.6 s, while set_state did not really restore the Exudyn state)."""
    kw = dict(t_end=4.0, detailed=[3], wagon="standin", macro_step=0.002)
    once = cosim.run("benchmark-curved", **kw)
    iterated = cosim.run("benchmark-curved", iterations=2, **kw)
    f0, f1 = once.connections["force"], iterated.connections["force"]
    peak = np.abs(f0).max()
    assert peak > 1e4
    assert np.abs(f1 - f0).max() < 0.01 * peak
    assert iterated.groups["cosim"]["iterations"][-1] >= 1
