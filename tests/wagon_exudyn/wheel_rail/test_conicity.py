"""Equivalent conicity (EN 15302) of S1002 on UIC60 1:40 at gauge 1435 mm, and of a cone."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail import geometry
from wagon_exudyn.wheel_rail.conicity import equivalent_conicity
from wagon_exudyn.wheel_rail.contact import _setup


@pytest.mark.parametrize("method", ["regression", "integration"])
def test_cone_gives_its_own_conicity(method):
    y = np.linspace(-0.01, 0.01, 201)
    gamma = 0.05
    got = equivalent_conicity(y, 2.0 * gamma * y, [0.002, 0.005], method=method)
    np.testing.assert_allclose(got, gamma, rtol=1e-6)


def en15302_regression_from_geometry(wheel, rail, amplitude, samples=100):
    """EN 15302's regression computed directly: Delta r at the sampled positions of the sinusoid, least squares."""
    phase = 2 * np.pi * (np.arange(samples) + 0.5) / samples
    ys = amplitude * np.sin(phase)
    s = _setup(wheel, rail, 1.435, 1.360, 0.46, 1 / 40)
    pose = geometry.solve_rigid(s.wheel, s.rail, ys, np.zeros_like(ys))
    left, right = (geometry.zone_points(s.wheel, s.rail, side, geometry.WHOLE_WHEEL, pose.y, pose.height, pose.roll,
                                        pose.yaw) for side in (1, -1))
    dr = left.rolling_radius - right.rolling_radius
    slope = np.sum((ys - ys.mean()) * (dr - dr.mean())) / np.sum((ys - ys.mean()) ** 2)
    return 0.5 * slope


def test_s1002_uic60_conicity(wheel, rail, table):
    amplitudes = np.array([2e-3, 3e-3, 4e-3])
    from_table = table.equivalent_conicity(amplitudes)
    direct = np.array([en15302_regression_from_geometry(wheel, rail, a) for a in amplitudes])
    # The table's linear interpolation between 0.1 mm nodes changes the result by less than 2 %.
    np.testing.assert_allclose(from_table, direct, rtol=0.02)
    # Klingel's kinematic wavelength gives nearly the same values on this nearly linear part of Delta r.
    np.testing.assert_allclose(table.equivalent_conicity(amplitudes, method="integration"), from_table, rtol=0.03)
    # The known shape of this pair: high at small amplitude (the tread's two contact zones), falling to about
    # 0.16 at 4 mm, then rising as the flange root comes in.
    assert np.all(np.diff(from_table) < 0)
    assert 0.12 < from_table[-1] < 0.25
    assert table.equivalent_conicity(6e-3) > from_table[-1]


def test_bad_amplitudes(table):
    with pytest.raises(ModelError, match="amplitude"):
        table.equivalent_conicity(0.02)
    with pytest.raises(ModelError, match="method"):
        table.equivalent_conicity(0.003, method="guess")
