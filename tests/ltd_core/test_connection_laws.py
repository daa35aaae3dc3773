"""Connection laws: draft gear hysteresis (kernel form), series combination, slack, stored energy."""
import numpy as np
import pytest

from ltd_core.connection_laws import (ConnectionType, FrictionDraftGear, LinearSpring, PiecewiseLinearSpring,
                                      envelope_np, slack_deflection, stored_energy)
from ltd_core.errors import ModelError
from ltd_core.integrator import envelopes

GEAR = FrictionDraftGear(loading=((0, 0), (0.01, 250e3), (0.05, 600e3), (0.075, 1e6), (0.083, 2e6)),
                         unloading=((0, 0), (0.01, 50e3), (0.05, 150e3), (0.075, 350e3), (0.083, 1.2e6)),
                         locked_stiffness=2.5e8)


def drive(ctype, x_path):
    """The kernel's stop-type update along a deflection path (past the slack); returns the forces."""
    xt, lo, up, k = ctype.tables
    dlo, dup = (np.append(np.diff(t) / np.diff(xt), 0.0)[None, :] for t in (lo, up))
    cell = np.zeros(1, dtype=np.int64)
    f, xp, out = 0.0, 0.0, []
    for x in x_path:
        low, high = envelopes(len(xt), xt[None, :], lo[None, :], dlo, up[None, :], dup, 0, x, cell, 0)
        f = min(max(f + k * (x - xp), low), high)
        xp = x
        out.append(f)
    return np.array(out)


def test_loading_then_unloading_follow_the_characteristics():
    ct = ConnectionType("c", GEAR, gears_in_series=1)
    up = np.linspace(0, 0.06, 601)
    down = np.linspace(0.06, 0.0, 601)
    f = drive(ct, np.concatenate([up, down]))
    f_up, f_down = f[:601], f[601:]
    # loading: the loading curve once the locked branch has caught up (within the first 1.1 mm)
    sel = up > 0.0011
    assert np.allclose(f_up[sel], np.interp(up[sel], *np.array(GEAR.loading).T), rtol=1e-9)
    # unloading: the force drops on the locked branch (250 MN/m) to the unloading curve, then follows it
    drop = f_up[-1] - np.interp(0.06, *np.array(GEAR.unloading).T)
    n_locked = int(np.ceil(drop / 2.5e8 / 1e-4))
    assert np.allclose(f_down[n_locked + 1:], np.interp(down[n_locked + 1:], *np.array(GEAR.unloading).T), rtol=1e-9)
    assert np.allclose(np.diff(f_down[:n_locked]), -2.5e8 * 1e-4)


def test_buff_mirrors_draft():
    ct = ConnectionType("c", GEAR, gears_in_series=1)
    path = np.concatenate([np.linspace(0, 0.04, 200), np.linspace(0.04, 0.01, 200)])
    assert np.allclose(drive(ct, -path), -drive(ct, path))


def test_no_chatter_under_small_oscillation():
    """A small oscillation about a loaded point stays on the locked branch: no switching, a closed loop."""
    ct = ConnectionType("c", GEAR, gears_in_series=1)
    base = np.linspace(0, 0.03, 300)
    osc = 0.03 + 2e-4 * np.sin(np.linspace(0, 20 * np.pi, 2000))
    f = drive(ct, np.concatenate([base, osc]))[300:]
    x = osc
    # inside the envelopes the force is affine in x with the locked stiffness
    fit = np.polyfit(x[200:], f[200:], 1)
    assert fit[0] == pytest.approx(2.5e8, rel=1e-6)
    assert np.abs(np.polyval(fit, x[200:]) - f[200:]).max() < 1e-3


def test_two_gears_in_series_double_the_travel():
    one = ConnectionType("a", GEAR, gears_in_series=1)
    two = ConnectionType("b", GEAR, gears_in_series=2)
    x = np.linspace(0, 0.08, 81)
    f1 = drive(one, x)
    f2 = drive(two, 2 * x)
    assert np.allclose(f1, f2, rtol=1e-9, atol=1e-6)
    assert two.tables[3] == pytest.approx(GEAR.locked_stiffness / 2)


def test_slack_deflection():
    assert np.allclose(slack_deflection([-0.01, -0.004, 0.0, 0.004, 0.012], 0.005), [-0.005, 0, 0, 0, 0.007])


def test_linear_and_piecewise_linear_laws_have_no_hysteresis():
    lin = ConnectionType("l", LinearSpring(1e7), gears_in_series=1)
    x = np.concatenate([np.linspace(0, 0.02, 50), np.linspace(0.02, -0.02, 100)])
    assert np.allclose(drive(lin, x), 1e7 * x)
    pw = ConnectionType("p", PiecewiseLinearSpring(((-0.1, -3e6), (0.0, 0.0), (0.05, 1e6), (0.1, 4e6))), gears_in_series=1)
    assert np.allclose(drive(pw, x), envelope_np(*pw.tables[:2], x))


def test_stored_energy_of_linear_spring_is_exact():
    lin = ConnectionType("l", LinearSpring(2e7), gears_in_series=2)
    x = np.array([-0.03, 0.0, 0.01, 0.05])
    assert np.allclose(stored_energy(lin, x, 1e7 * x), 0.5 * 1e7 * x**2)


def test_dissipation_of_a_full_cycle_is_the_loop_area():
    """Work around one closed load cycle, minus the (zero) change of stored energy, is the hysteresis area."""
    ct = ConnectionType("c", GEAR, gears_in_series=1)
    x = np.concatenate([np.linspace(0, 0.05, 5001), np.linspace(0.05, 0, 5001)])
    f = drive(ct, x)
    work = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x))
    xs = np.linspace(0, 0.05, 2001)
    area = np.trapezoid(np.interp(xs, *np.array(GEAR.loading).T) - np.interp(xs, *np.array(GEAR.unloading).T), xs)
    # At the turning point the force falls on the locked branch (250 MN/m) until it meets the unloading
    # curve (slope 2.5 MN/m there): the triangle between the two lines is cut off the loop.
    drop = 600e3 - 150e3
    dx = drop / (2.5e8 - 2.5e6)
    assert work == pytest.approx(area - 0.5 * dx * drop, rel=1e-4)
    assert stored_energy(ct, 0.0, f[-1]) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("kwargs,field", [
    (dict(loading=((0, 0), (0.01, 1e5)), unloading=((0, 0), (0.01, 2e5)), locked_stiffness=1e8), "unloading"),
    (dict(loading=((0, 0), (0.01, 1e5)), unloading=((0, 0), (0.01, 5e4)), locked_stiffness=-1.0), "locked_stiffness"),
    (dict(loading=((0, 0), (0.01, 1e5), (0.005, 2e5)), unloading=((0, 0), (0.01, 5e4)), locked_stiffness=1e8), "loading"),
    (dict(loading=((0.001, 0), (0.01, 1e5)), unloading=((0, 0), (0.01, 5e4)), locked_stiffness=1e8), "loading"),
])
def test_bad_draft_gear_is_refused_naming_the_field(kwargs, field):
    with pytest.raises(ModelError, match=field):
        FrictionDraftGear(**kwargs)


def test_bad_connection_type_is_refused():
    with pytest.raises(ModelError, match="slack"):
        ConnectionType("c", GEAR, slack=-0.01)
    with pytest.raises(ModelError, match="gears_in_series"):
        ConnectionType("c", GEAR, gears_in_series=0)


def test_connection_law_object_follows_the_kernel_law():
    """ConnectionLaw (one connection stepped from Python) against the kernel-form update above, with slack."""
    from ltd_core.connection_laws import ConnectionLaw
    ct = ConnectionType("c", GEAR, gears_in_series=2, slack=0.01)
    t = np.linspace(0.0, 4.0, 4001)
    delta = 0.09 * np.sin(2 * np.pi * 0.5 * t) * np.exp(-0.3 * t)
    law = ConnectionLaw(ct)
    got = np.array([law.update(d, 0.0) for d in delta])
    ref = drive(ct, slack_deflection(delta, 0.005))
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))
    assert np.max(np.abs(ref)) > 3e5                      # the path reaches the gears' stiff part


def test_connection_law_object_reproduces_the_ltd_trains_connections():
    """Every vehicle of the benchmark train prescribed (oscillating about a steady run): the forces of its
    couplers and drawbars from the compiled core equal those of ConnectionLaw objects fed the same deflections
    and rates, step by step (damping included)."""
    from ltd_core.connection_laws import ConnectionLaw
    from ltd_core.train import LTDTrain
    from scenarios.loader import load_scenario
    sc = load_scenario("benchmark-straight")
    train = LTDTrain(sc.consist, sc.track, sc.driver, dt=1e-3)
    train.initialize(sc.front_position, speed=10.0)
    n = sc.consist.n_vehicles
    s0 = train.outputs()["position"]
    phase = np.arange(n) * 1.3
    laws = [ConnectionLaw(ct) for ct in sc.consist.connections]
    amp, om = 0.03, 2 * np.pi * 0.7
    worst, peak = 0.0, 0.0
    for k in range(2000):
        t = k * 1e-3
        s = s0 + 10.0 * t + amp * np.sin(om * t + phase)
        v = 10.0 + amp * om * np.cos(om * t + phase)
        a = -amp * om * om * np.sin(om * t + phase)
        train.set_prescribed_motion(np.arange(n), s, v, a)
        f_ltd, _ = train.connection_forces_now()
        o = train.outputs()
        delta = o["connection_deflection"]
        rate = o["velocity"][:-1] - o["velocity"][1:]
        f_py = np.array([law.update(d, r) for law, d, r in zip(laws, delta, rate)])
        worst = max(worst, float(np.max(np.abs(f_py - f_ltd))))
        peak = max(peak, float(np.max(np.abs(f_ltd))))
        train.do_step(1e-3)
    assert peak > 2e5
    assert worst < 1e-6 * peak
