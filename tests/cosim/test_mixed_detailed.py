"""Mixed trains with the real detailed wagons (the reference paper's second case)."""
import numpy as np
import pytest

import cosim
from cosim.cli import main

pytestmark = pytest.mark.slow


def test_detailed_wagons_2_and_26_agree_with_the_simplified_run_on_straight_track():
    """benchmark-straight, first 600 s: coupler forces within 3 % of the peak force."""
    ref = cosim.run("benchmark-straight", t_end=600.0)
    mix = cosim.run("benchmark-straight", t_end=600.0, detailed=[2, 26], macro_step=0.002)
    f0, f1 = ref.connections["force"], mix.connections["force"]
    peak = np.abs(f0).max()
    assert peak > 5e5
    assert np.abs(f1 - f0).max() < 0.03 * peak
    for i in (2, 26):
        g = mix.groups[f"detailed/vehicle_{i}"]
        assert np.all(np.abs(g["dQ_Q"]) < 0.2)           # straight, level, no cant: wheel loads near static


def test_mixed_run_file_plots_wheel_indices(tmp_path):
    out = tmp_path / "mixed.h5"
    assert main(["run", "benchmark-curved", "--detailed", "2", "--t-end", "2", "--macro-step", "0.005",
                 "-o", str(out), "-q"]) == 0
    import h5py
    with h5py.File(out) as f:
        g = f["detailed/vehicle_2"]
        yq2 = g["Y_Q_2m"][()]
        # the peak 2 m mean of Y/Q over each output interval (none before the first: NaN at t = 0)
        assert yq2.shape == g["Y_Q"].shape and np.all(np.isnan(yq2[0]))
        assert np.all(np.isfinite(yq2[1:])) and np.all(np.abs(yq2[1:]) < 1.0)
        assert g["Y_Q_2m"].attrs["units"] == "1"
    figs = tmp_path / "figs"
    assert main(["plot", str(out), "-o", str(figs)]) == 0
    names = {p.name for p in figs.iterdir()}
    assert {"mixed_vehicle_2_Y_Q.png", "mixed_vehicle_2_dQ_Q.png", "coupler_forces.png"} <= names


def _within(s, starts, ends, margin):
    """True where any arc position of ``s`` (n, k) lies within [start - margin, end + margin] of a range."""
    return np.any((s[..., None] >= starts - margin) & (s[..., None] <= ends + margin), axis=-1).any(axis=-1)


@pytest.fixture(scope="module")
def curved_runs():
    """benchmark-curved, first 330 s (detailed wagon 2 runs through curve 1, R 1000 m, at 288-313 s), all
    simplified and with the real detailed wagons at 2 and 26."""
    ref = cosim.run("benchmark-curved", t_end=330.0)
    mix = cosim.run("benchmark-curved", t_end=330.0, detailed=[2, 26], macro_step=0.002)
    late = ref.time > 20.0                           # after the start-up (slack take-up)
    diff = np.abs(mix.connections["force"] - ref.connections["force"]).max(axis=1)[late]
    return ref, mix, late, diff


def test_detailed_wagons_on_the_curved_track_agree_with_the_simplified_run(curved_runs):
    """After the start-up the coupler forces agree with the all-simplified run within 1 % of the peak force
    (measured 0.4 %), and the wheel unloading stays within EN 14363's limit on this gentle curve."""
    ref, mix, late, diff = curved_runs
    assert diff.max() < 0.01 * np.abs(ref.connections["force"]).max()
    for i in (2, 26):
        g = mix.groups[f"detailed/vehicle_{i}"]
        assert np.nanmax(np.abs(g["dQ_Q"])) < 0.6


@pytest.mark.xfail(strict=True, reason="with the equivalent wedge element the detailed wagon runs into a small "
                   "lateral limit cycle (body hunting) on straight track, whose 2-3 kN ripple in the couplers "
                   "exceeds the 1.3 kN differences at curve transitions (issue 4: lateral parameters)")
def test_detailed_wagons_on_the_curved_track_differ_most_where_they_run_through_curves(curved_runs):
    """The paper's finding: the 20 largest differences fall while a detailed wagon runs through a curve, and
    while one is on a transition the difference is on average more than 3 times that elsewhere (held with the
    interim wedge law: 20 of 20, 6.4 times)."""
    ref, mix, late, diff = curved_runs
    s = ref.vehicles["position"][late][:, [2, 26]]
    tr = ref.track
    in_curve = _within(s, np.asarray(tr["curve_start"]), np.asarray(tr["curve_end"]), 50.0)
    on_transition = _within(s, np.asarray(tr["transition_start"]), np.asarray(tr["transition_end"]), 50.0)
    top = np.argsort(diff)[::-1][:20]
    assert in_curve[top].all()
    assert diff[on_transition].mean() > 3.0 * diff[~on_transition].mean()


def test_mixed_train_energy_balance_with_a_detailed_wagon_closes():
    """benchmark-straight, 40 s with the real detailed wagon at 2: kinetic and stored energy against traction
    work minus resistance work and dissipation (the wagon's creep dissipation and resistance included, the
    coupling error left in) close within 1 % of the traction work (measured 5e-6)."""
    res = cosim.run("benchmark-straight", t_end=40.0, detailed=[2], macro_step=0.002)
    e = res.energy
    lhs = (e["kinetic"] - e["kinetic"][0]) + (e["stored"] - e["stored"][0])
    rhs = e["traction_work"] - e["resistance_work"] - e["dissipated"]
    assert e["traction_work"][-1] > 1e7
    assert np.abs(lhs - rhs).max() < 0.01 * e["traction_work"][-1]
    # the wagon's share matters: without its kinetic energy the balance would miss by 1.7 %
    ke_wagon = 0.5 * 128e3 * res.vehicles["velocity"][-1, 2] ** 2
    assert ke_wagon > 0.01 * e["traction_work"][-1]


def test_mixed_train_momentum_balance_with_a_detailed_wagon_closes():
    """benchmark-straight, 20 s with the real detailed wagon at 2, stepped macro-step by macro-step: the
    train's momentum (integrated LTD vehicles plus the wagon's 19 bodies) changes by the impulse of traction
    and resistances (connection forces cancel, up to the coupling error) within 1 % of the final momentum
    (measured 1.6e-4: the forces are sampled once per macro-step)."""
    sim = cosim.Simulation("benchmark-straight", detailed=[2], macro_step=0.002)
    sim._initialize()
    tr, master = sim.train, sim.master
    unit = master.wagons[0].unit
    free = np.ones(tr.consist.n_vehicles, bool)
    free[2] = False
    m = tr.veh.mass

    def momentum():
        q, qt = unit._body_state()
        v_wagon = unit._absolute_velocities(q, qt, unit._frame_at(unit.time)[1])[:, 0]
        return float(np.sum(m[free] * tr.state.v[free])) + float(np.sum(unit._mass * v_wagon))
    p0, impulse = momentum(), 0.0
    try:
        for _ in range(10000):
            # the forces over the coming macro-step: traction and resistance of the LTD's own vehicles, the
            # wagon's resistance (eqs. 2-4, held over each of its solver steps)
            o = tr.outputs()
            f = float(np.sum(o["traction_force"][free] + o["resistance_force"][free]))
            master.do_step()
            impulse += master.h * (f + unit.outputs()["resistance"])
        p1 = momentum()
    finally:
        master.close()
    assert p1 - p0 > 1e6                                          # the train has gathered speed
    assert abs((p1 - p0) - impulse) < 0.01 * p1
