"""Profile generators against the Manchester benchmark files and the standards' dimensions; bad profiles."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail.profiles import Profile, read_profile, s1002, s1002_height, uic60

TOLERANCE = 0.05e-3   # m, the acceptance tolerance of the generators


def normal_distance(points_y, points_z, curve_y, curve_z):
    """Distance of each point to a polyline, by dense resampling of the polyline (m)."""
    s = np.r_[0.0, np.cumsum(np.hypot(np.diff(curve_y), np.diff(curve_z)))]
    fine = np.linspace(0.0, s[-1], int(s[-1] / 1e-7))
    tree = cKDTree(np.c_[np.interp(fine, s, curve_y), np.interp(fine, s, curve_z)])
    return tree.query(np.c_[points_y, points_z])[0]


def test_s1002_matches_benchmark_file(benchmark_dir):
    ref = read_profile(benchmark_dir / "MBench_S1002_v3.prw")
    gen = s1002()
    d = normal_distance(ref.y, ref.z, gen.y, gen.z)
    assert d.max() < TOLERANCE, f"S1002 departs by {1e3 * d.max():.4f} mm at y = {1e3 * ref.y[np.argmax(d)]:.2f} mm"
    # Vertically, point by point, the analytic sections agree to a few micrometres.
    assert np.max(np.abs(np.interp(ref.y, gen.y, gen.z) - ref.z)) < 5e-6


@pytest.mark.parametrize("name", ["MBench_UIC60_v3.prr", "MBench_UIC60_v3.ban"])
def test_uic60_matches_benchmark_file(benchmark_dir, name):
    """The benchmark rail is inclined 1:40 with its origin at its highest point.

    It stops its 1:20 head flanks at 37.5 mm depth without the R3 fillets of EN 13674-1, which the generator
    follows down to where they turn vertical: the comparison covers the head down to 34 mm below the top,
    which contains every contact (the gauge corner ends about 14 mm down).
    """
    ref = read_profile(benchmark_dir / name)
    gen = uic60(inclination=1 / 40)
    alpha = np.arctan(1 / 40)
    # Highest point of the inclined head: the top of the R300 arc, directly above its rotated centre.
    top_y, top_z = 0.3 * np.sin(alpha), 0.3 * (1.0 - np.cos(alpha))
    keep = ref.z > -0.034
    d = normal_distance(ref.y[keep], ref.z[keep], gen.y - top_y, gen.z - top_z)
    worst = np.argmax(d)
    assert d.max() < TOLERANCE, (f"UIC60 departs by {1e3 * d.max():.4f} mm at y = {1e3 * ref.y[keep][worst]:.2f}, "
                                 f"z = {1e3 * ref.z[keep][worst]:.2f} mm")


def test_s1002_standard_dimensions():
    gen = s1002()
    # Flange height 28 mm at the flange tip, 55 mm from the taping line.
    assert gen.z.min() == pytest.approx(-0.028, abs=1e-9)
    assert gen.y[np.argmin(gen.z)] == pytest.approx(-0.055, abs=1e-4)
    # Flange thickness 32.5 mm, measured 10 mm above the taping line from the flange back (y = -70 mm).
    assert s1002_height(-70.0 + 32.5) == pytest.approx(10.0, abs=1e-6)
    # The sections join without steps larger than the rounding of the published coefficients (0.1 um).
    from wagon_exudyn.wheel_rail.profiles import _S1002_BOUNDS
    for b in _S1002_BOUNDS[1:-1]:
        assert s1002_height(b - 1e-9) == pytest.approx(s1002_height(b + 1e-9), abs=1e-3)   # mm


def test_uic60_head_geometry():
    gen = uic60()
    # The crown is the highest point and the head is symmetric when upright.
    assert gen.z.max() == pytest.approx(0.0, abs=1e-12)
    assert np.interp(-0.02, gen.y, gen.z) == pytest.approx(np.interp(0.02, gen.y, gen.z), abs=1e-9)
    # Head width 72 mm where the R13 arcs meet the 1:20 flanks, 14.3 mm below the crown.
    half = 0.5 * (np.interp(-0.0143, gen.z[gen.y > 0][::-1], gen.y[gen.y > 0][::-1])
                  - np.interp(-0.0143, gen.z[gen.y < 0], gen.y[gen.y < 0]))
    assert 2 * half == pytest.approx(0.072, abs=2e-5)
    # Inclination rotates the head: the highest point moves 300 mm x 1/40 = 7.5 mm towards the field side.
    tilted = uic60(inclination=1 / 40)
    assert tilted.y[np.argmax(tilted.z)] == pytest.approx(0.3 * np.sin(np.arctan(1 / 40)), abs=2e-4)


def test_profile_rejects_non_monotone_points():
    y = np.linspace(-0.07, 0.06, 50)
    y[20] = y[18]
    with pytest.raises(ModelError, match="not monotone at point 20"):
        Profile(y=y, z=np.zeros(50), kind="wheel")


def test_profile_rejects_short_and_bad_profiles():
    y = np.linspace(-0.02, 0.0, 40)
    with pytest.raises(ModelError, match="too short to cover the contact zone"):
        Profile(y=y, z=np.zeros(40), kind="rail")
    with pytest.raises(ModelError, match="misses the flange"):
        Profile(y=np.linspace(-0.04, 0.06, 40), z=np.zeros(40), kind="wheel")
    with pytest.raises(ModelError, match="millimetres"):
        Profile(y=np.linspace(-70, 60, 40), z=np.zeros(40), kind="wheel")
    with pytest.raises(ModelError, match="kind"):
        Profile(y=np.linspace(-0.07, 0.06, 40), z=np.zeros(40), kind="tyre")
    with pytest.raises(ModelError, match="NaN"):
        Profile(y=np.linspace(-0.07, 0.06, 40), z=np.r_[np.nan, np.zeros(39)], kind="wheel")
    with pytest.raises(ModelError, match="at least 10"):
        Profile(y=np.linspace(-0.07, 0.06, 5), z=np.zeros(5), kind="wheel")


def test_profile_arrays_are_read_only(wheel):
    with pytest.raises(ValueError):
        wheel.y[0] = 1.0
