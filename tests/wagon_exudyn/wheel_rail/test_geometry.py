"""Contact geometry of S1002 on UIC60 1:40: symmetry, an independent brute-force oracle, the flange jump, yaw."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail import geometry
from wagon_exudyn.wheel_rail.contact import ContactTable, _setup, wheelset_contact
from wagon_exudyn.wheel_rail.profiles import Profile, read_profile, s1002, s1002_height, uic60

FLANGE_ANGLE = np.arctan(2.747477419)   # S1002's flange flank (section E), 70.0 deg


class BruteForce:
    """Rigid wheelset contact by brute force: profiles as polylines, gaps on a 10 um grid, roll by bisection.

    Shares no code with the library: no splines, no trace line (zero yaw), no Newton refinement.
    """

    def __init__(self, wheel, rail, gauge=1.435, flange_back=1.360, r0=0.46, inclination=1 / 40):
        a = np.arctan(inclination)
        yr = np.cos(a) * rail.y - np.sin(a) * rail.z
        zr = np.sin(a) * rail.y + np.cos(a) * rail.z
        zr = zr - zr.max()
        top = int(np.argmax(zr))
        j = np.nonzero(zr[:top] <= -0.014)[0][-1]
        y_gauge = yr[j] + (-0.014 - zr[j]) / (zr[j + 1] - zr[j]) * (yr[j + 1] - yr[j])
        keep = zr > -0.025                       # the part of the head where z(y) is single-valued
        self.yr, self.zr = yr[keep] + 0.5 * gauge - y_gauge, zr[keep]
        self.u = np.arange(wheel.y[0] + 1e-3, wheel.y[-1], 1e-5)
        zw = np.interp(self.u, wheel.y, wheel.z)
        self.eta = 0.5 * flange_back - wheel.flange_back_y + self.u
        self.rad = r0 - zw

    def gaps(self, y, phi):
        """Smallest vertical gap of the left wheel, and where, for poses (y, phi) with the axle at height 0."""
        y, phi = y[:, None], phi[:, None]
        py = y + self.eta * np.cos(phi) + self.rad * np.sin(phi)
        pz = self.eta * np.sin(phi) - self.rad * np.cos(phi)
        g = pz - np.interp(py, self.yr, self.zr, left=np.nan, right=np.nan)
        g = np.where(np.isnan(g), np.inf, g)     # no rail below that wheel point
        k = np.argmin(g, axis=1)
        return g[np.arange(len(k)), k], self.u[k], self.rad[k]

    def solve(self, ys):
        ys = np.asarray(ys, dtype=float)
        lo, hi = np.full(ys.shape, -0.03), np.full(ys.shape, 0.03)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            f = self.gaps(-ys, -mid)[0] - self.gaps(ys, mid)[0]     # right minus left: falls with roll
            lo, hi = np.where(f > 0, mid, lo), np.where(f > 0, hi, mid)
        phi = 0.5 * (lo + hi)
        _, u_left, r_left = self.gaps(ys, phi)
        _, u_right, r_right = self.gaps(-ys, -phi)
        return phi, u_left, u_right, r_left - r_right


@pytest.fixture(scope="module")
def oracle():
    # Polylines 10 um apart: their chord error (1e-11 m) is far below the flat gaps of a conformal tread.
    return BruteForce(s1002(spacing=1e-5), uic60(spacing=1e-5))


def library(wheel, rail, ys):
    s = _setup(wheel, rail, 1.435, 1.360, 0.46, 1 / 40)
    pose = geometry.solve_rigid(s.wheel, s.rail, ys, np.zeros_like(ys))
    left, right = (geometry.zone_points(s.wheel, s.rail, side, geometry.WHOLE_WHEEL, pose.y, pose.height, pose.roll,
                                        pose.yaw) for side in (1, -1))
    return pose, left, right


def test_rolling_radius_difference_is_odd_and_angles_mirror(table):
    y = table.y
    dr = table.rolling_radius_difference()
    np.testing.assert_allclose(dr, -dr[::-1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(table.roll, -table.roll[::-1], rtol=0, atol=1e-12)
    right, left = table.rigid["right"], table.rigid["left"]
    np.testing.assert_allclose(right.contact_angle, left.contact_angle[::-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(right.y_rail, left.y_rail[::-1], rtol=0, atol=1e-9)
    assert np.all(dr[y > 0] > 0)       # the wheel towards which the wheelset moves rolls on the larger radius


def test_symmetry_with_yaw(wheel, rail):
    """Mirroring the pose (y, yaw -> -y, -yaw) swaps the wheels; the contact leads on one wheel, trails on the other."""
    a = wheelset_contact(wheel, rail, y=0.003, yaw=0.004)
    b = wheelset_contact(wheel, rail, y=-0.003, yaw=-0.004)
    assert a.roll == pytest.approx(-b.roll, abs=1e-12)
    assert a.rolling_radius_difference == pytest.approx(-b.rolling_radius_difference, abs=1e-12)
    for p, q in ((a.left, b.right), (a.right, b.left)):
        assert p.contact_angle == pytest.approx(q.contact_angle, abs=1e-10)
        assert p.y_rail == pytest.approx(q.y_rail, abs=1e-10)
        assert p.point.x == pytest.approx(q.point.x, abs=1e-10)
        assert p.point.y == pytest.approx(-q.point.y, abs=1e-10)


def test_against_brute_force(wheel, rail, oracle):
    ys = np.array([-5.5, -4.0, -2.0, -1.0, 1.0, 2.0, 3.0, 4.0, 5.5]) * 1e-3   # away from the contact jumps
    pose, left, right = library(wheel, rail, ys)
    phi, u_left, u_right, dr = oracle.solve(ys)
    np.testing.assert_allclose(pose.roll, phi, rtol=0, atol=2e-6)
    np.testing.assert_allclose(left.u, u_left, rtol=0, atol=1e-5)
    np.testing.assert_allclose(right.u, u_right, rtol=0, atol=1e-5)
    np.testing.assert_allclose(left.rolling_radius - right.rolling_radius, dr, rtol=0, atol=2e-6)


def test_centred_wheelset(wheel, rail):
    """Centred, the wheels touch where the S1002 tread's slope equals the 1:40 inclined R300 crown's slope."""
    c = wheelset_contact(wheel, rail, y=0.0)
    assert c.roll == pytest.approx(0.0, abs=1e-12)
    assert c.rolling_radius_difference == pytest.approx(0.0, abs=1e-12)
    assert c.vertical_shift == pytest.approx(0.0, abs=1e-15)
    p = c.left.point
    s_mm = 1e3 * p.y_wheel
    tread_slope = -(s1002_height(s_mm + 1e-4) - s1002_height(s_mm - 1e-4)) / 2e-4
    assert p.contact_angle == pytest.approx(np.arctan(tread_slope), abs=1e-6)
    assert p.contact_angle == pytest.approx(np.arctan(1 / 40) - np.arcsin(p.y_rail / 0.3), abs=1e-6)
    assert abs(p.y_rail) < 10.228e-3               # on the R300 crown arc
    assert c.left.points[0] == c.right.points[0] or p.y_rail == pytest.approx(c.right.y_rail, abs=1e-12)
    # A second tread point within 10 um of contact, on the rail's gauge side: the tread's two contact zones,
    # which make the contact jump at a fraction of a millimetre of displacement.
    second = c.left.points[1]
    assert second.gap < 1e-5 and second.y_rail < -0.010


def test_flange_jump(wheel, rail, oracle, table):
    """The contact jumps onto the flange where the profiles put it, and its angle is then the flange's."""
    ys = np.arange(6.00, 6.50, 0.01) * 1e-3
    _, left, _ = library(wheel, rail, ys)
    _, u_oracle, _, _ = oracle.solve(ys)
    start = table.flange_start
    y_jump = ys[np.argmax(left.u < start)]
    y_jump_oracle = ys[np.argmax(u_oracle < start)]
    assert y_jump == pytest.approx(y_jump_oracle, abs=0.011e-3)
    assert 5e-3 < y_jump < 7e-3                      # Manchester benchmark: 5-7 mm (docs/design.md)
    i = np.argmax(left.u < start)
    assert left.contact_angle[i - 1] < np.radians(40.0)
    assert left.contact_angle[i] == pytest.approx(FLANGE_ANGLE, abs=np.radians(1.0))
    assert left.rolling_radius[i] - left.rolling_radius[i - 1] > 0.005     # the radius jumps to the flange


def test_two_point_contact_at_the_jump(wheel, rail):
    """Just before the jump the flange is within micrometres of touching: two-point contact."""
    lo, hi = 6.25e-3, 6.30e-3
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        c = wheelset_contact(wheel, rail, y=mid)
        if c.left.contact_angle > 1.0:
            hi = mid
        else:
            lo = mid
    c = wheelset_contact(wheel, rail, y=lo)
    assert c.left.two_point(tolerance=1e-6)
    angles = sorted(p.contact_angle for p in c.left.points[:2])
    assert angles[0] < 0.8 < angles[1]


def test_yaw_moves_the_contact_along_the_track(wheel, rail):
    """To first order in yaw the contact lies at x = -(eta + r dr/deta) yaw (the trace line's lead)."""
    yaw = 1e-3
    c0 = wheelset_contact(wheel, rail, y=0.002)
    c = wheelset_contact(wheel, rail, y=0.002, yaw=yaw)
    s = _setup(wheel, rail, 1.435, 1.360, 0.46, 1 / 40)
    for wc0, wc, sign in ((c0.left, c.left, 1), (c0.right, c.right, -1)):
        u = wc0.y_wheel
        eta = s.wheel.e + u
        lead = -(eta + float(s.wheel.radius(u)) * float(s.wheel.dradius(u))) * sign * yaw
        assert wc.point.x == pytest.approx(lead, rel=2e-3)
        assert wc.y_wheel == pytest.approx(u, abs=2e-5)


def test_files_and_generators_give_the_same_geometry(benchmark_dir, table):
    """The benchmark's already inclined rail (used with inclination 0) and its wheel give the generators' Delta r.

    The generators depart from the files by up to 0.04 mm on the rail's gauge side, where the contact runs at
    3-5 mm displacement; on that nearly conformal tread this moves Delta r by up to 0.06 mm (of 1.3 mm) and
    the contact jumps by one table node (0.1 mm).
    """
    files = ContactTable(read_profile(benchmark_dir / "MBench_S1002_v3.prw"),
                         read_profile(benchmark_dir / "MBench_UIC60_v3.prr"), rail_inclination=0.0)
    dr_files, dr = files.rolling_radius_difference(), table.rolling_radius_difference()
    steep = (np.abs(np.gradient(dr, table.y)) > 1.0) | (np.abs(np.gradient(dr_files, table.y)) > 1.0)
    near_jump = np.convolve(steep, np.ones(7), "same") > 0
    assert np.max(np.abs(dr_files - dr)[~near_jump]) < 1e-4
    for level in (2.5e-3, 10e-3):      # onto the flange root, onto the flange flank
        jump = lambda d: table.y[np.argmax(d > level)]
        assert jump(dr_files) == pytest.approx(jump(dr), abs=1.01e-4)


def test_profiles_too_short(wheel, rail):
    short_rail = Profile(y=rail.y[rail.z > -0.010], z=rail.z[rail.z > -0.010], kind="rail", name="cut")
    with pytest.raises(ModelError, match="too short to cover the contact zone"):
        wheelset_contact(wheel, short_rail, y=0.0)
    keep = wheel.y < 0.022
    short_wheel = Profile(y=wheel.y[keep], z=wheel.z[keep], kind="wheel", name="cut")
    with pytest.raises(ModelError, match="wheel profile 'cut' is too short"):
        ContactTable(short_wheel, rail)


def test_bad_track_parameters(wheel, rail):
    with pytest.raises(ModelError, match="gauge: 2.0 m is not allowed"):
        wheelset_contact(wheel, rail, y=0.0, gauge=2.0)
    with pytest.raises(ModelError, match="a rail profile is needed"):
        wheelset_contact(wheel, wheel, y=0.0)
    with pytest.raises(ModelError, match="right wheel is derailed"):
        wheelset_contact(wheel, rail, y=-0.045)
