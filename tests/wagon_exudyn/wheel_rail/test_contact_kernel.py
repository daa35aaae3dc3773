"""The force law of the time loop: compiled kernel against its numpy oracle, and physics checks."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail import geometry
from wagon_exudyn.wheel_rail.contact import ContactTable
from wagon_exudyn.wheel_rail.contact_kernel import OUT, column
from wagon_exudyn.wheel_rail.hertz import contact_modulus, hertz_constants, hertz_stiffness

V = 20.0
OUTPUT = {name: i for i, name in enumerate(OUT)}


def spin_vector(omega, roll, yaw):
    """Angular velocity (track frame) of a wheelset spinning at omega about its own, rolled and yawed, axle."""
    return omega[:, None] * np.column_stack([-np.sin(yaw) * np.cos(roll), np.cos(yaw) * np.cos(roll), np.sin(roll)])


def states(table, ys, lower=1e-4, spin=V / 0.46, **pose):
    """One row per wheel (right then left per wheelset) at displacements ys, the axle ``lower`` m below the
    rigid pose of the table, spinning at ``spin`` about its axle and running at V; ``pose`` sets other columns
    (the angular velocity is added to the spin)."""
    look = table.lookup(ys)
    st = np.zeros((2 * len(ys), 10))
    st[:, 0] = np.repeat(ys, 2)
    st[:, 1] = np.repeat(look["height"] - lower, 2)
    st[:, 2] = np.repeat(look["roll"], 2)
    st[:, 4] = V
    names = "y height roll yaw vx vy vz wx wy wz".split()
    for key, value in pose.items():
        st[:, names.index(key)] = value
    st[:, 7:10] += spin_vector(np.full(st.shape[0], spin), st[:, 2], st[:, 3])
    return np.tile([0, 1], len(ys)), st


def test_kernel_matches_numpy_reference(table):
    rng = np.random.default_rng(3)
    n = 400
    side = rng.integers(0, 2, n)
    ys = rng.uniform(-0.0125, 0.0125, n)                  # includes flange contact and clamping at the ends
    look = table.lookup(ys)
    st = np.column_stack([
        ys, look["height"] - rng.uniform(-2e-5, 3e-4, n), look["roll"] + rng.normal(0, 2e-4, n),
        rng.normal(0, 4e-3, n), rng.choice([-1.0, 1.0], n) * rng.uniform(0.0, 40.0, n), rng.normal(0, 0.05, n),
        rng.normal(0, 0.02, n), rng.normal(0, 0.02, n), rng.uniform(-90.0, 90.0, n), rng.normal(0, 0.05, n)])
    for damping in (0.0, 0.2):
        fast = table.forces(side, st, normal_damping=damping)
        ref = table.forces(side, st, normal_damping=damping, reference=True)
        np.testing.assert_allclose(fast, ref, rtol=1e-9, atol=1e-6)
    assert np.count_nonzero(fast[:, OUTPUT["N_flange"]] > 0) > 20   # the sample reaches the flanges
    assert np.count_nonzero(fast[:, OUTPUT["clamped"]]) > 0


def test_static_wheel_is_hertz(table, wheel, rail):
    """A wheelset at rest pressed 0.1 mm down at y = 0: Q follows Hertz with the curvatures at the contact."""
    side, st = states(table, np.array([-3e-3]), lower=1e-4, spin=0.0, vx=0.0)
    out = table.forces(side, st)
    rigid = table.rigid["left"]
    i = int(np.argmin(np.abs(table.y + 3e-3)))
    delta = rigid.contact_angle[i]
    a, b, d = hertz_constants(0.5 * rigid.wheel_rolling_curvature[i],
                              0.5 * (rigid.wheel_curvature[i] + rigid.rail_curvature[i]), contact_modulus())
    expected_n = hertz_stiffness(d) * (1e-4 * np.cos(delta)) ** 1.5
    assert out[1, OUTPUT["N_tread"]] == pytest.approx(float(expected_n), rel=0.02)
    assert out[1, OUTPUT["Q"]] == pytest.approx(out[1, OUTPUT["N_tread"]] * np.cos(delta), rel=1e-3)
    assert out[1, OUTPUT["N_flange"]] == 0.0
    assert out[1, OUTPUT["fx"]] == 0.0 and out[1, OUTPUT["dissipation"]] == 0.0   # no slip, no creep force


def test_free_rolling_has_no_longitudinal_force(table):
    ys = np.array([-2e-3, 3e-3])
    side, st = states(table, ys)
    rr = table.lookup(ys)["rolling_radius"][:, :, 0]          # (wheelset, side) tread radii
    st[:, 7:10] = spin_vector(V / rr.ravel(), st[:, 2], st[:, 3])   # each wheel rolling on its own radius
    out = table.forces(side, st)
    assert np.all(np.abs(out[:, OUTPUT["fx"]]) < 1e-3 * out[:, OUTPUT["Q"]])


def test_creep_forces_oppose_slip(table):
    side, st = states(table, np.array([1e-3]))
    spin = st[:, 7:10].copy()
    st[:, 7:10] = 0.99 * spin                # wheels turning too slowly: they slide forward over the rails
    out = table.forces(side, st)
    assert np.all(out[:, OUTPUT["fx"]] < 0)
    assert np.all(out[:, OUTPUT["my"]] > 0)  # ... and the rails spin them up
    st[:, 7:10] = spin
    st[:, 5] = 0.1                           # wheelset sliding to the left
    out = table.forces(side, st)
    assert np.all(out[:, OUTPUT["fy"]] < 0)
    assert np.all(out[:, OUTPUT["dissipation"]] > 0)


def test_left_and_right_mirror(table):
    rng = np.random.default_rng(5)
    ys = rng.uniform(-8e-3, 8e-3, 20)
    side, st = states(table, ys, yaw=2e-3, vy=0.03, wx=0.01, wz=0.02)
    st[:, 1] -= rng.uniform(0, 2e-4, st.shape[0])
    mirror = st.copy()
    mirror[:, [0, 2, 3, 5, 7, 9]] *= -1      # y, roll, yaw, vy, wx, wz change sign under y -> -y
    out = table.forces(side, st)
    out_m = table.forces(1 - side, mirror)
    sign = np.array([1, -1, 1, -1, 1, -1, 1, 1, 1, 1, 1, 1])
    np.testing.assert_allclose(out_m, out * sign, rtol=1e-8, atol=1e-5)


def test_force_is_continuous(table):
    """Across the tread and flange jumps of the rigid contact the force law has no jumps: a wheelset held at a
    fixed height is swept towards its flange in 0.5 um steps; every step changes the force about as much as its
    neighbours do (a discontinuity would stand out as one step much larger than the ones beside it)."""
    ys = np.linspace(-1e-3, 6.6e-3, 15201)
    st = np.zeros((ys.size, 10))
    st[:, 0] = ys
    st[:, 1] = table.lookup(np.zeros(1))["height"][0] - 1e-4
    st[:, 4] = V
    st[:, 7:10] = spin_vector(np.full(ys.size, V / table.r0), st[:, 2], st[:, 3])
    out = table.forces(np.ones(ys.size, dtype=int), st)
    for name in ("fy", "fz", "fx", "mz"):
        step = np.abs(np.diff(out[:, OUTPUT[name]]))
        neighbours = np.maximum(np.r_[step[1:], 0.0], np.r_[0.0, step[:-1]])
        scale = np.abs(out[:, OUTPUT[name]]).max()
        spikes = step > 4.0 * neighbours + 1e-6 * scale
        assert not np.any(spikes), f"{name} jumps at y = {1e3 * ys[np.argmax(spikes)]:.4f} mm"
    assert out[-1, OUTPUT["N_flange"]] > 1e4 and out[0, OUTPUT["N_flange"]] == 0.0
    assert out[-1, OUTPUT["Y"]] > 0             # the flange force pushes the wheel towards the track centre


def test_yaw_closes_the_flange_gap(table, wheel, rail):
    """The table's yaw correction (gap + yaw_gap yaw^2 / 2) against the exact trace line at 10 mrad.

    At 6.5 mm the flange touches; yawing the wheelset makes its flange lead and press into the rail, while on
    the tread the same yaw opens the gap.
    """
    from wagon_exudyn.wheel_rail.contact import _setup
    s = _setup(wheel, rail, 1.435, 1.360, 0.46, 1 / 40)
    yaw = 1e-2
    for y, zi, zone in ((6.5e-3, 1, geometry.Zone(hi=table.flange_start, taper=table.zone_taper)),
                        (2e-3, 0, geometry.Zone(lo=table.flange_start, taper=table.zone_taper))):
        i = int(np.argmin(np.abs(table.y - y)))
        pose = (table.y[i:i + 1], table.height[i:i + 1], table.roll[i:i + 1])
        g0 = geometry.zone_points(s.wheel, s.rail, 1, zone, *pose, np.zeros(1)).gap[0]
        g = geometry.zone_points(s.wheel, s.rail, 1, zone, *pose, np.full(1, yaw)).gap[0]
        predicted = table.values[i, column("gap", 1, zi)] + 0.5 * table.values[i, column("yaw_gap", 1, zi)] * yaw ** 2
        assert (g < g0) == (zi == 1)
        assert predicted == pytest.approx(g, abs=0.03 * abs(g0 - g))


def test_force_call_checks_its_inputs(table):
    with pytest.raises(ModelError, match="shape"):
        table.forces([0, 1], np.zeros((2, 9)))
    with pytest.raises(ModelError, match="only 0 \\(right\\) and 1 \\(left\\)"):
        table.forces([2], np.zeros((1, 10)))
    with pytest.raises(ModelError, match="mu"):
        table.forces([0], np.zeros((1, 10)), mu=0.0)


def test_rigid_table_option(wheel, rail):
    """patch_depth = 0 uses each zone's closest rigid point: its Hertz constants come from the curvatures."""
    rigid = ContactTable(wheel, rail, y_max=0.004, dy=2e-4, patch_depth=0.0)
    i = int(np.argmin(np.abs(rigid.y + 3e-3)))
    p = rigid.rigid["left"]
    _, _, d = hertz_constants(0.5 * p.wheel_rolling_curvature[i], 0.5 * (p.wheel_curvature[i] + p.rail_curvature[i]),
                              contact_modulus())
    assert rigid.values[i, column("hertz_stiffness", 1, 0)] == pytest.approx(float(hertz_stiffness(d)), rel=1e-9)


def test_gravitational_restoring_force(table):
    """A wheelset loaded by W and displaced by y is pushed back by the lateral components of its normal forces:
    standing still (no creep), each wheel's lateral force is -Q tan(delta) towards the track centre's side."""
    weight = 2.0e5
    for y in (2e-3, -3.5e-3):
        look = table.lookup(np.array([y]))
        lo, hi = look["height"][0] - 1e-3, look["height"][0]
        for _ in range(60):                       # the axle height at which the two wheels carry W
            mid = 0.5 * (lo + hi)
            st = np.zeros((2, 10))
            st[:, 0], st[:, 1], st[:, 2] = y, mid, look["roll"][0]
            q = table.forces([0, 1], st)[:, OUTPUT["Q"]].sum()
            lo, hi = (mid, hi) if q > weight else (lo, mid)
        out = table.forces([0, 1], st)
        assert out[:, OUTPUT["Q"]].sum() == pytest.approx(weight, rel=1e-6)
        angle = look["contact_angle"][0, :, 0]       # tread zone, (right, left)
        np.testing.assert_allclose(out[:, OUTPUT["fy"]], out[:, OUTPUT["Q"]] * np.tan(angle) * [1, -1], rtol=1e-9)
        assert np.sign(out[:, OUTPUT["fy"]].sum()) == -np.sign(y)
        assert out[:, OUTPUT["fy"]].sum() == pytest.approx(-0.5 * weight * (np.tan(angle[1]) - np.tan(angle[0])),
                                                           rel=0.25)
