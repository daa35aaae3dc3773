"""Tests of ltd_core.track_interp: Hermite centre line against the exact one, numba against numpy twins."""
import math

import numpy as np
import pytest
from numba import njit

from ltd_core.track import Section, Track
from ltd_core.track_interp import interp_linear, point_and_tangent, step_lookup
from tests.ltd_core.track_interp_numpy import interp_linear_np, point_and_tangent_np, step_lookup_np

V = 60.0 / 3.6


def curve_track(radius=200.0, grid_step=1.0, gradient_s=None, gradient=None):
    """Straight, 30 m clothoid, 350 m arc, 30 m clothoid, straight (the last curve of the paper's Table 1)."""
    sections = [Section.straight(50.0, 80 / 3.6), Section.clothoid(30.0, 0.0, radius, V, 0.0, 0.16),
                Section.arc(350.0, radius, V, 0.16), Section.clothoid(30.0, radius, 0.0, V, 0.16, 0.0),
                Section.straight(40.0, 80 / 3.6)]
    return Track(sections, gradient_s, gradient, grid_step=grid_step)


def numba_many(tables, s):
    out = np.empty((4, s.size))
    for j, sj in enumerate(s):
        out[:, j] = point_and_tangent(tables.ds, tables.x, tables.y, tables.tx, tables.ty, sj)
    return out


def test_hermite_reproduces_centre_line_on_arc_and_clothoids():
    track = curve_track()
    tables = track.tables()
    s = np.linspace(0.0, track.length, 200_001)
    x, y, _ = track.centre_line(s)
    px, py, dpx, dpy = point_and_tangent_np(tables, s)
    err = np.hypot(px - x, py - y)
    arc = (s >= 80.0) & (s <= 430.0)
    clothoids = ((s >= 50.0) & (s <= 80.0)) | ((s >= 430.0) & (s <= 460.0))
    assert err[arc].max() < 1e-7 and err[clothoids].max() < 1e-7
    # The analytic bound ds**4/384*|d4p/ds4| per coordinate, |d4p/ds4| = 1/R**3 on the arc: the error is of
    # that size, not far below (so the comparison really tests the interpolant).
    bound = 1.0 / (384 * 200.0 ** 3)
    assert 0.3 * bound < err[arc].max() < 1.1 * bound
    # The tangent of the interpolant stays close to the exact unit tangent.
    _, _, h = track.centre_line(s)
    assert np.max(np.hypot(dpx - np.cos(h), dpy - np.sin(h))) < 1e-6


def test_hermite_error_is_fourth_order():
    track_a = Track([Section.arc(600.0, 100.0, V, 0.1)], grid_step=4.0)
    track_b = Track([Section.arc(600.0, 100.0, V, 0.1)], grid_step=2.0)
    s = np.linspace(0.0, 600.0, 60_001)
    x, y, _ = track_a.centre_line(s)
    errs = []
    for track in (track_a, track_b):
        px, py, _, _ = point_and_tangent_np(track.tables(), s)
        errs.append(np.max(np.hypot(px - x, py - y)))
    assert 14.0 < errs[0] / errs[1] < 18.0


def test_hermite_interpolates_nodes_and_tangents():
    tables = curve_track(grid_step=0.5).tables()
    s = np.arange(tables.x.size) * tables.ds
    px, py, dpx, dpy = point_and_tangent_np(tables, s)
    np.testing.assert_allclose(px, tables.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(py, tables.y, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dpx, tables.tx, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dpy, tables.ty, rtol=0, atol=1e-12)


@pytest.mark.parametrize("implementation", ["numpy", "numba"])
def test_derivative_is_that_of_the_interpolant(implementation):
    tables = curve_track(grid_step=2.5).tables()
    rng = np.random.default_rng(7)
    s = rng.uniform(-3.0, tables.x.size * tables.ds + 3.0, 400)  # includes both extrapolated end cells
    h = 1e-5
    f = point_and_tangent_np if implementation == "numpy" else (lambda t, q: numba_many(t, np.asarray(q)))
    # Keep both finite-difference points in one cell (the interpolant is only C1 across cells).
    t = (s / tables.ds) % 1.0
    s = s[(t > 0.01) & (t < 0.99)]
    px_p, py_p, _, _ = f(tables, s + h)
    px_m, py_m, _, _ = f(tables, s - h)
    _, _, dpx, dpy = f(tables, s)
    # Central difference error ~ h**2 * p'''/6 plus round-off ~ 1e-12 m / h.
    np.testing.assert_allclose((px_p - px_m) / (2 * h), dpx, rtol=0, atol=2e-7)
    np.testing.assert_allclose((py_p - py_m) / (2 * h), dpy, rtol=0, atol=2e-7)


def test_extrapolation_continues_the_end_cells():
    tables = curve_track().tables()  # ends on a straight: the end cell is a straight line
    end = (tables.x.size - 1) * tables.ds
    px, py, dpx, dpy = point_and_tangent(tables.ds, tables.x, tables.y, tables.tx, tables.ty, end + 7.0)
    assert px == pytest.approx(tables.x[-1] + 7.0 * tables.tx[-1], abs=1e-9)
    assert py == pytest.approx(tables.y[-1] + 7.0 * tables.ty[-1], abs=1e-9)
    # Round-off of the end tangents grows like t**2 along the extrapolated cubic.
    assert (dpx, dpy) == pytest.approx((tables.tx[-1], tables.ty[-1]), abs=1e-10)
    px, py, dpx, dpy = point_and_tangent(tables.ds, tables.x, tables.y, tables.tx, tables.ty, -2.0)
    assert (px, py, dpx, dpy) == pytest.approx((-2.0, 0.0, 1.0, 0.0), abs=1e-12)


def test_numba_equals_numpy_twins():
    track = curve_track(grid_step=0.8, gradient_s=[0.0, 100.0, 400.0], gradient=[0.0, 0.01, -0.004])
    tables = track.tables()
    rng = np.random.default_rng(2024)
    top = tables.x.size * tables.ds
    s = np.concatenate((rng.uniform(-5.0, top + 5.0, 3000), np.arange(tables.x.size) * tables.ds,
                        track.section_starts, [0.0, track.length, top]))
    got = numba_many(tables, s)
    want = np.array(point_and_tangent_np(tables, s))
    scale = np.maximum(1.0, np.abs(want))
    assert np.max(np.abs(got - want) / scale) <= 1e-12
    for values in (tables.curvature, tables.cant, tables.gradient):
        got = np.array([interp_linear(tables.ds, values, sj) for sj in s])
        np.testing.assert_allclose(got, interp_linear_np(tables.ds, values, s), rtol=1e-12, atol=1e-15)
    got = np.array([step_lookup(tables.sl_s, tables.sl_v, sj) for sj in s])
    np.testing.assert_array_equal(got, step_lookup_np(tables.sl_s, tables.sl_v, s))


def test_interp_linear_against_the_track():
    track = curve_track(gradient_s=[0.0, 100.0, 400.0], gradient=[0.0, 0.01, -0.004])
    tables = track.tables()
    s = np.linspace(0.0, track.length, 10_007)
    # Curvature and cant are linear within sections and all joints lie on the 1 m grid: exact interpolation.
    np.testing.assert_allclose(interp_linear_np(tables.ds, tables.curvature, s), track.curvature(s),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(interp_linear_np(tables.ds, tables.cant, s), track.cant(s), rtol=0, atol=1e-14)
    np.testing.assert_allclose(interp_linear_np(tables.ds, tables.gradient, s), track.gradient(s),
                               rtol=0, atol=1e-15)
    # Outside the grid the end values hold.
    assert interp_linear(tables.ds, tables.gradient, -10.0) == 0.0
    assert interp_linear(tables.ds, tables.gradient, 1e4) == -0.004
    assert interp_linear_np(tables.ds, tables.gradient, np.array([-10.0, 1e4])).tolist() == [0.0, -0.004]


def test_step_lookup_against_the_track():
    track = curve_track()
    tables = track.tables()
    assert tables.sl_s.tolist() == [0.0, 50.0, 460.0]
    s = np.concatenate((np.linspace(0.0, track.length, 5001), track.section_starts, [49.999999, 460.000001]))
    np.testing.assert_array_equal(step_lookup_np(tables.sl_s, tables.sl_v, s), track.speed_limit(s))
    np.testing.assert_array_equal([step_lookup(tables.sl_s, tables.sl_v, sj) for sj in s], track.speed_limit(s))
    # At a step the lower limit; before the first and after the last step the end values.
    assert step_lookup(tables.sl_s, tables.sl_v, 460.0) == pytest.approx(V)
    assert step_lookup(tables.sl_s, tables.sl_v, 50.0) == pytest.approx(V)
    assert step_lookup(tables.sl_s, tables.sl_v, -1.0) == pytest.approx(80 / 3.6)
    assert step_lookup(tables.sl_s, tables.sl_v, 1e6) == pytest.approx(80 / 3.6)
    single = np.array([0.0]), np.array([12.5])
    assert step_lookup(*single, 3.0) == 12.5 and step_lookup(*single, 0.0) == 12.5


@njit(cache=True)
def _chord_lengths(ds, x, y, tx, ty, s_front, s_rear):
    # How the integrator uses the kernel: two coupling points per vehicle inside compiled code.
    out = np.empty(s_front.size)
    for k in range(s_front.size):
        ax, ay, _, _ = point_and_tangent(ds, x, y, tx, ty, s_front[k])
        bx, by, _, _ = point_and_tangent(ds, x, y, tx, ty, s_rear[k])
        out[k] = math.hypot(ax - bx, ay - by)
    return out


def test_usable_inside_compiled_code_chord_on_arc():
    radius = 200.0
    track = Track([Section.arc(1000.0, radius, V, 0.16)])
    t = track.tables()
    s_rear = np.linspace(0.0, 980.0, 50)
    chord = _chord_lengths(t.ds, t.x, t.y, t.tx, t.ty, s_rear + 15.0, s_rear)
    # A 15 m arc on R 200 m has the chord 2 R sin(15/(2R)).
    np.testing.assert_allclose(chord, 2 * radius * math.sin(15.0 / (2 * radius)), rtol=0, atol=1e-9)


def test_step_lookup_on_random_step_tables():
    # The compiled search is branch-free; check it on tables of every small size against searchsorted.
    rng = np.random.default_rng(11)
    for n in range(1, 14):
        sl_s = np.sort(rng.choice(np.arange(1.0, 1000.0), n, replace=False))
        sl_s[0] = 0.0
        sl_v = rng.uniform(5.0, 40.0, n)
        s = np.concatenate((sl_s, rng.uniform(-10.0, 1010.0, 200)))
        k = np.maximum(np.searchsorted(sl_s, s, side="right") - 1, 0)
        want = np.where((k > 0) & (s == sl_s[k]), np.minimum(sl_v[k], sl_v[k - 1]), sl_v[k])
        np.testing.assert_array_equal([step_lookup(sl_s, sl_v, sj) for sj in s], want)
        np.testing.assert_array_equal(step_lookup_np(sl_s, sl_v, s), want)


def test_non_finite_position_gives_non_finite_point():
    # The cell index is clamped, so nan and inf cannot read outside the tables; the result shows the bad input.
    tables = curve_track().tables()
    for s in (math.nan, math.inf, -math.inf):
        out = point_and_tangent(tables.ds, tables.x, tables.y, tables.tx, tables.ty, s)
        assert not all(math.isfinite(v) for v in out)
