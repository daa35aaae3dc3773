"""Friction wedge: statics of the detailed model against closed forms derived here from the wedge's free-body
diagram, the equivalent element against the detailed model's loops, the numba kernels against their numpy
twins and finite differences, energy balances, and parameter validation."""
import dataclasses
import math

import numpy as np
import pytest

from ltd_core.errors import ModelError
from tests.wagon_exudyn.wedges import equivalent_numpy as wen
from wagon_exudyn.wedges import equivalent as we
from wagon_exudyn.wedges.characterisation import Characterisation, EquivalentWedge, characterise, dissipated_energy
from wagon_exudyn.wedges.detailed import SLIP_NEG, SLIP_POS, STICK, DetailedWedge, simulate_detailed
from wagon_exudyn.wedges.parameters import barber_32_5t

DEFAULT = barber_32_5t()
ONE = dataclasses.replace(DEFAULT, n_wedges=1)
EXACT = dataclasses.replace(ONE, slope_relaxation_length=math.inf)  # plain Coulomb on the slope face
TH = DEFAULT.wedge_angle
T = math.tan(TH)
MU1, MU2 = DEFAULT.mu_column_dynamic, DEFAULT.mu_slope_dynamic
N_VEC = np.array([math.cos(TH), math.sin(TH)])  # slope face normal, out of the wedge into the bolster
T_VEC = np.array([math.sin(TH), -math.cos(TH)])  # slope face, down the slope


# --- hand-derived statics -------------------------------------------------------------------------------------
def free_body(P, F1_over_N1=None, F2_over_N2=None, F1=None):
    """Solve the wedge's two equilibrium equations for the unknown normal forces (N1, N2).

    Forces on the wedge: column (N1, F1); slope -N2 n + F2 t; spring push (0, P). With a ratio given for a
    sliding face, the equations are linear in (N1, N2):
        x:  N1 - N2 cos(th) + F2 sin(th) = 0
        z:  F1 - N2 sin(th) - F2 cos(th) + P = 0
    """
    c, s = math.cos(TH), math.sin(TH)
    r2 = F2_over_N2
    if F1 is None:  # column sliding: F1 = r1 N1
        r1 = F1_over_N1
        a = np.array([[1.0, -(c - r2 * s)], [r1, -(s + r2 * c)]])
        return np.linalg.solve(a, [0.0, -P])
    # column stuck with a known F1: N2 from z, N1 from x
    n2 = (F1 + P) / (s + r2 * c)
    return np.array([n2 * (c - r2 * s), n2])


def push(forces, params):
    return forces.spring - params.wedge_mass * params.gravity


def seated(params, quasi_static=True):
    w = DetailedWedge(params, quasi_static=quasi_static)
    w.assemble(0.0, 0.0)
    return w


def drive(w, z_from, z_to, n, x=0.0):
    for k in range(1, n + 1):
        w.step(x, z_from + (z_to - z_from) * k / n, 0.0)
    return w.forces


def condensed_stiffness(slope_matrix, params):
    """-dF/dz of the side frame's force for a wedge whose column face sticks: the wedge held by the column and
    spring (Kg) and pushed by the bolster through the slope (slope_matrix, force on the wedge = -S (u - u_b)).
    Wedge equilibrium Kg du = S (du_b - du); the side frame's force on the wedge changes by -(Kg du)_z."""
    kg = np.diag([params.column_normal_stiffness + params.spring_shear_stiffness,
                  params.column_tangential_stiffness + params.spring_stiffness])
    du = np.linalg.solve(kg + slope_matrix, slope_matrix @ np.array([0.0, 1.0]))
    return (kg @ du)[1]


# --- statics of the detailed model, face state by face state ----------------------------------------------------
def test_seating_slides_both_faces_closed_form():
    """Seating (preload ramped in): the wedge climbs the column (F1 = -mu1 N1) and the slope (F2 = +mu2 N2)."""
    w = seated(EXACT)
    f = w.forces
    assert (w.state.column, w.state.slope) == (SLIP_NEG, SLIP_POS)
    n1, n2 = free_body(push(f, EXACT), -MU1, +MU2)
    assert f.normal_column == pytest.approx(n1, rel=2e-4)
    assert f.normal_slope == pytest.approx(n2, rel=2e-4)
    assert f.friction_column == pytest.approx(-MU1 * f.normal_column, rel=1e-9)
    assert f.friction_slope == pytest.approx(MU2 * f.normal_slope, rel=1e-9)
    # the explicit formula N1 = P (1 - mu2 T) / (T + mu2 + mu1 (1 - mu2 T))
    P = push(f, EXACT)
    assert n1 == pytest.approx(P * (1 - MU2 * T) / (T + MU2 + MU1 * (1 - MU2 * T)), rel=1e-12)


def test_long_strokes_slide_both_faces_closed_form():
    """Plain Coulomb slope: a long compression slides both faces with s = sigma = +1, a long extension with -1."""
    w = seated(EXACT)
    f = drive(w, 0.0, -0.04, 800)
    assert (w.state.column, w.state.slope) == (SLIP_POS, SLIP_POS)
    P = push(f, EXACT)
    assert f.normal_column == pytest.approx(free_body(P, +MU1, +MU2)[0], rel=5e-4)
    assert f.normal_column == pytest.approx(P * (1 - MU2 * T) / (T + MU2 - MU1 * (1 - MU2 * T)), rel=5e-4)
    assert f.side_frame_vertical == pytest.approx(f.spring + MU1 * f.normal_column, rel=1e-12)
    f = drive(w, -0.04, 0.02, 1200)
    assert (w.state.column, w.state.slope) == (SLIP_NEG, SLIP_NEG)
    P = push(f, EXACT)
    assert f.normal_column == pytest.approx(free_body(P, -MU1, -MU2)[0], rel=5e-4)
    assert f.normal_column == pytest.approx(P * (1 + MU2 * T) / (T - MU2 + MU1 * (1 + MU2 * T)), rel=5e-4)


def test_longitudinal_squeeze_sticks_column_and_slides_slope():
    """Bolster pushed 0.5 mm towards the column at fixed height: the column face sticks and the bolster slides
    along the wedge's slope (F2 = -mu2 N2); statics then fixes F1 from N1."""
    w = seated(EXACT)
    f = drive(w, 0.0, 0.0, 200, x=0.0)
    for k in range(1, 201):
        w.step(-0.0005 * k / 200, 0.0, 0.0)
    f = w.forces
    assert (w.state.column, w.state.slope) == (STICK, SLIP_NEG)
    n1, n2 = free_body(push(f, EXACT), F2_over_N2=-MU2, F1=f.friction_column)
    assert f.normal_column == pytest.approx(n1, rel=1e-3)
    assert f.normal_slope == pytest.approx(n2, rel=1e-3)
    assert abs(f.friction_column) <= EXACT.mu_column_static * f.normal_column


def test_both_faces_stuck_stiffness_closed_form():
    """Right after a reversal of a long compression both faces stick: the wedge is an elastic link whose
    stiffness is the condensation of the faces' stiffness matrices."""
    w = seated(EXACT)
    f0 = drive(w, 0.0, -0.01, 400)
    for k in range(1, 6):
        w.step(0.0, -0.01 + 1e-6 * k, 0.0)
        assert (w.state.column, w.state.slope) == (STICK, STICK)
    k_detailed = -(w.forces.side_frame_vertical - f0.side_frame_vertical) / 5e-6
    ks = (EXACT.slope_normal_stiffness * np.outer(N_VEC, N_VEC)
          + EXACT.slope_tangential_stiffness * np.outer(T_VEC, T_VEC))
    assert k_detailed == pytest.approx(condensed_stiffness(ks, EXACT), rel=1e-6)


def test_column_stuck_slope_sliding_stiffness_closed_form():
    """Compressing a freshly seated wedge: the column sticks while the wedge keeps climbing the slope
    (F2 = +mu2 N2: slope force on the wedge -N2 (n - mu2 t), N2 = k_n2 n.(u - u_b))."""
    w = seated(EXACT)
    f0 = w.forces
    for k in range(1, 6):
        w.step(0.0, -1e-6 * k, 0.0)
        assert (w.state.column, w.state.slope) == (STICK, SLIP_POS)
    k_detailed = -(w.forces.side_frame_vertical - f0.side_frame_vertical) / -5e-6
    s = EXACT.slope_normal_stiffness * np.outer(N_VEC - MU2 * T_VEC, N_VEC)
    assert k_detailed == pytest.approx(condensed_stiffness(s, EXACT), rel=1e-6)


def test_relaxed_wedge_locked_stiffness_closed_form():
    """Default (relaxed) slope: a stuck wedge transmits the bolster's push through the slope's normal stiffness
    only: k = sin^2 / (1/k_n2 + cos^2/(k_n1 + k_sh) + sin^2/(k_t1 + k_s))."""
    w = seated(ONE)
    f0 = drive(w, 0.0, -0.002, 100)
    f1 = drive(w, -0.002, -0.002 + 0.1e-3, 10)  # 0.1 mm back: inside the stick range, 200 relaxation lengths
    assert w.state.column == STICK and w.state.slope == STICK
    k_detailed = -(f1.side_frame_vertical - f0.side_frame_vertical) / 0.1e-3
    s2, c2 = math.sin(TH) ** 2, math.cos(TH) ** 2
    k_hand = s2 / (1 / ONE.slope_normal_stiffness + c2 / (ONE.column_normal_stiffness + ONE.spring_shear_stiffness)
                   + s2 / (ONE.column_tangential_stiffness + ONE.spring_stiffness))
    assert k_detailed == pytest.approx(k_hand, rel=2e-3)
    ks = ONE.slope_normal_stiffness * np.outer(N_VEC, N_VEC)
    assert k_hand == pytest.approx(condensed_stiffness(ks, ONE), rel=1e-12)


def stroke(params, amplitude=0.01, n=4000, cycles=2):
    t = np.arange(cycles * n + 1) / n
    z = amplitude * np.sin(2 * np.pi * t)
    return simulate_detailed(params, t, z, quasi_static=True), slice((cycles - 1) * n, cycles * n)


def test_relaxed_wedge_friction_proportional_to_spring_and_asymmetric():
    """Default wedge (relaxed slope), strokes of +-20 mm: while the column slides the friction is mu1 P / (T - mu1)
    in compression and mu1 P / (T + mu1) in extension, for push P varying by about +-35 %."""
    r, last = stroke(ONE, amplitude=0.02)
    P = r.spring_wedge[last, 0] - ONE.wedge_mass * ONE.gravity
    f1 = r.friction_column[last, 0]
    comp = r.column_state[last, 0] == SLIP_POS
    ext = r.column_state[last, 0] == SLIP_NEG
    assert comp.sum() > 1000 and ext.sum() > 1000
    assert np.ptp(P[comp]) > 0.5 * P[comp].mean()  # the push really varies along a stroke
    c_comp = MU1 / (T - MU1)
    c_ext = MU1 / (T + MU1)
    np.testing.assert_allclose(f1[comp] / P[comp], c_comp, rtol=2e-3)
    np.testing.assert_allclose(-f1[ext] / P[ext], c_ext, rtol=2e-3)
    assert c_comp / c_ext == pytest.approx((T + MU1) / (T - MU1), rel=1e-12)
    assert c_comp > 2.5 * c_ext  # compression damps much more than extension
    assert np.max(np.abs(r.friction_slope[last, 0]) / r.normal_slope[last, 0]) < 0.02  # the slope is relaxed
    assert np.all(r.slope_state[last, 0] == STICK)
    # the parameter set's own figures agree
    assert ONE.friction_coefficients() == pytest.approx((c_comp, c_ext), rel=1e-12)


def test_exact_coulomb_slope_shakes_down_within_the_indeterminate_family():
    """Plain Coulomb slope: after seating the strokes shake down to a stuck slope whose locked-in force F2 statics
    cannot fix. Every sliding-column step then obeys N1 = (P - F2/cos th) / (T - sigma mu1) with |F2| <= mu2 N2,
    and the friction lies between the two sliding-slope closed forms."""
    r, last = stroke(EXACT, amplitude=0.01, cycles=4)
    col = r.column_state[last, 0]
    sliding = col != STICK
    assert np.all(r.slope_state[last, 0] == STICK)  # shaken down: the slope no longer slides
    P = r.spring_wedge[last, 0][sliding] - EXACT.wedge_mass * EXACT.gravity
    sigma = col[sliding].astype(float)
    f2 = r.friction_slope[last, 0][sliding]
    n1 = r.normal_column[last, 0][sliding]
    np.testing.assert_allclose(n1, (P - f2 / math.cos(TH)) / (T - sigma * MU1), rtol=2e-3)
    assert np.all(np.abs(f2) <= EXACT.mu_slope_static * r.normal_slope[last, 0][sliding] * (1 + 1e-9))
    def wedging(r, sg):  # N1 / P for a slope force F2 = r N2 (free body), inf past self-locking
        den = T + r - sg * MU1 * (1 - r * T)
        return (1 - r * T) / den if den > 0 else np.inf

    m2 = EXACT.mu_slope_static
    for sg in (+1, -1):
        ratio = n1[sigma == sg] / P[sigma == sg]
        assert np.all(ratio >= wedging(+m2, sg) * (1 - 1e-3)) and np.all(ratio <= wedging(-m2, sg) * (1 + 1e-3))
    # ... and, unlike the relaxed wedge, the friction hardly follows the spring: nearly constant over a stroke
    comp = sigma > 0
    assert np.ptp(n1[comp]) / n1[comp].mean() < 0.5 * np.ptp(P[comp]) / P[comp].mean()


# --- equivalent element against the detailed model ---------------------------------------------------------------
CASES = [(0.15e-3, "stick"), (0.5e-3, "mixed"), (3e-3, "slide"), (15e-3, "slide")]


@pytest.fixture(scope="module")
def loops():
    return {(a, f): characterise(DEFAULT, a, f) for a, _ in CASES for f in (1.0, 4.0)}


@pytest.mark.parametrize("amplitude,regime", CASES)
@pytest.mark.parametrize("frequency", [1.0, 4.0])
def test_equivalent_reproduces_detailed_loop(loops, amplitude, regime, frequency):
    """Friction wedge: the equivalent element reproduces the detailed wedge model's force-displacement loop."""
    c: Characterisation = loops[(amplitude, frequency)]
    stuck = np.mean(c.detailed.column_state[-len(c.z):, 0] == STICK)
    if regime == "stick":
        assert stuck > 0.5  # the case really is dominated by sticking
    elif regime == "slide":
        assert stuck < 0.2
    assert c.energy_detailed > 0 and c.energy_equivalent > 0
    assert c.energy_equivalent == pytest.approx(c.energy_detailed, rel=0.05)
    # As curves, within 6 % of the loop's ranges: the largest gap is the height of the break-away peak, which
    # the wedge's inertia and contact damping round off in the detailed model at 4 Hz.
    assert c.loop_deviation < 0.06
    rms = np.sqrt(np.mean((c.force_equivalent - c.force_detailed) ** 2))
    assert rms < 0.02 * c.force_range  # and at equal time, within 2 % r.m.s.


def test_equivalent_with_preload_offset_and_the_test_can_fail():
    """About a static compression of 30 mm the loops still agree; an element with the sliding-slope coefficients
    (s = sigma) instead of the relaxed ones misses the dissipated energy by far more than the tolerance."""
    c = characterise(DEFAULT, 5e-3, 2.0, preload_displacement=0.03)
    assert c.energy_equivalent == pytest.approx(c.energy_detailed, rel=0.05)
    assert c.loop_deviation < 0.05
    cc = MU1 * (1 - MU2 * T) / (T + MU2 - MU1 * (1 - MU2 * T))
    ce = MU1 * (1 + MU2 * T) / (T - MU2 + MU1 * (1 + MU2 * T))
    sliding = dataclasses.replace(EquivalentWedge.from_parameters(DEFAULT), friction_compression=cc,
                                  friction_extension=ce, friction_compression_static=cc, friction_extension_static=ce)
    wrong = characterise(DEFAULT, 5e-3, 2.0, preload_displacement=0.03, equivalent=sliding)
    assert abs(wrong.energy_equivalent / wrong.energy_detailed - 1) > 0.2
    assert wrong.loop_deviation > 0.1


def test_fully_stuck_wedge_dissipates_almost_nothing(loops):
    c = characterise(DEFAULT, 0.05e-3, 1.0)
    slide_energy = loops[(3e-3, 1.0)].energy_detailed / 3e-3 * 0.05e-3  # what sliding over 0.05 mm would dissipate
    assert abs(c.energy_equivalent) < 1e-3 * slide_energy
    assert abs(c.energy_detailed) < 0.02 * slide_energy
    assert c.loop_deviation < 0.05


def test_spring_stores_no_net_energy_and_friction_dissipates(loops):
    for c in loops.values():
        assert c.energy_detailed > 0 and c.energy_equivalent > 0
        assert abs(c.spring_energy_equivalent) < 1e-9 * c.energy_equivalent
        assert abs(c.spring_energy_detailed) < 1e-9 * max(c.energy_detailed, 1.0)
    # the friction part alone dissipates the whole energy of the equivalent loop
    c = loops[(15e-3, 1.0)]
    assert dissipated_energy(c.z, c.force_equivalent - c.spring_force_equivalent) == pytest.approx(
        c.energy_equivalent, rel=1e-9)


def test_equivalent_is_rate_independent():
    """The element has no velocity dependence: the loop is the same at 1 and 4 Hz sample for sample."""
    eq = EquivalentWedge.from_parameters(DEFAULT)
    z = 5e-3 * np.sin(np.linspace(0, 4 * np.pi, 4001))
    f = we.elastoplastic_history(z, eq.packed, 0.0, 0.0)
    for v in (0.0, 0.3, -2.0):
        forces = [we.elastoplastic_force(zk, v, 0.0, 0.0, eq.packed)[0] for zk in z[:50]]
        assert forces == [we.elastoplastic_force(zk, 0.0, 0.0, 0.0, eq.packed)[0] for zk in z[:50]]
    assert np.all(np.isfinite(f))


# --- the element: asymmetry, sticking, kernels -------------------------------------------------------------------
EQ = EquivalentWedge.from_parameters(DEFAULT)
PK = EQ.packed


def test_equivalent_coefficients_and_asymmetry():
    n, P = 2, DEFAULT.spring_preload - DEFAULT.wedge_mass * DEFAULT.gravity
    assert EQ.friction_compression == pytest.approx(MU1 / (T - MU1), rel=1e-12)
    assert EQ.friction_extension == pytest.approx(MU1 / (T + MU1), rel=1e-12)
    ms = DEFAULT.mu_column_static
    assert EQ.friction_compression_static == pytest.approx(ms / (T - ms), rel=1e-12)
    # sliding down (compression) at z = 0: spring + c_c n P; sliding up: spring - c_e n P
    anchor_down = 1.0  # far above: the trial force is far beyond the upper limit
    f_down, _, _ = we.elastoplastic_force(0.0, -0.1, anchor_down, 1.0, PK)
    f_up, _, _ = we.elastoplastic_force(0.0, 0.1, -1.0, -1.0, PK)
    spring = n * DEFAULT.spring_preload
    assert f_down - spring == pytest.approx(EQ.friction_compression * n * P, rel=1e-12)
    assert spring - f_up == pytest.approx(EQ.friction_extension * n * P, rel=1e-12)
    # proportional to the spring's push: double the push, double the friction
    z2 = -(2 * P + DEFAULT.wedge_mass * DEFAULT.gravity - DEFAULT.spring_preload) / DEFAULT.spring_stiffness
    f2, _, _ = we.elastoplastic_force(z2, -0.1, z2 + 1.0, 1.0, PK)
    assert f2 - n * (DEFAULT.spring_preload - DEFAULT.spring_stiffness * z2) == pytest.approx(
        2 * EQ.friction_compression * n * P, rel=1e-12)


def test_sticking_holds_statically_then_breaks_away_and_slides():
    anchor, slip = EQ.initial_state(0.0)
    # a static load inside the static limit: the state does not creep over many steps
    z = -0.05e-3
    f0 = we.elastoplastic_force(z, 0.0, anchor, slip, PK)[0]
    for _ in range(10000):
        anchor, slip = we.elastoplastic_update(z, anchor, slip, PK)
    assert we.elastoplastic_force(z, 0.0, anchor, slip, PK)[0] == f0 and slip == 0.0
    # push further down: break-away at the static limit, then sliding at the dynamic one
    P = DEFAULT.spring_preload - DEFAULT.wedge_mass * DEFAULT.gravity
    forces = []
    for zk in np.linspace(z, -1e-3, 200):
        f, _, _ = we.elastoplastic_force(zk, -0.01, anchor, slip, PK)
        forces.append(f - 2 * (DEFAULT.spring_preload - DEFAULT.spring_stiffness * zk))
        anchor, slip = we.elastoplastic_update(zk, anchor, slip, PK)
        Pk = DEFAULT.spring_preload - DEFAULT.spring_stiffness * zk - DEFAULT.wedge_mass * DEFAULT.gravity
    assert slip == 1.0
    assert max(forces) == pytest.approx(EQ.friction_compression_static * 2 * P, rel=0.01)
    assert forces[-1] == pytest.approx(EQ.friction_compression * 2 * Pk, rel=1e-3)


def _random_states(rng, n):
    z = rng.uniform(-0.08, 0.08, n)
    v = rng.uniform(-0.5, 0.5, n)
    # anchors spread over and beyond the stick range, so that every branch of the clip is visited
    band = 2 * DEFAULT.spring_preload * 1.5 / EQ.sticking_stiffness
    anchor = z + rng.uniform(-1.5 * band, 1.5 * band, n)
    slip = rng.choice([-1.0, 0.0, 1.0], n)
    return z, v, anchor, slip


def test_numba_kernels_equal_numpy_twins():
    rng = np.random.default_rng(20240605)
    z, v, anchor, slip = _random_states(rng, 5000)
    ref = wen.elastoplastic_force_numpy(z, v, anchor, slip, PK)
    got = np.array([we.elastoplastic_force(*a, PK) for a in zip(z, v, anchor, slip)]).T
    scale = np.array([1e5, 1e9, 1.0])
    for g, r, s in zip(got, ref, scale):
        np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12 * s)
    ua, us = wen.elastoplastic_update_numpy(z, anchor, slip, PK)
    got_u = np.array([we.elastoplastic_update(*a, PK) for a in zip(z, anchor, slip)]).T
    np.testing.assert_allclose(got_u[0], ua, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(got_u[1], us)
    ref = wen.regularised_force_numpy(z, v, PK)
    got = np.array([we.regularised_force(a, b, PK) for a, b in zip(z, v)]).T
    for g, r, s in zip(got, ref, np.array([1e5, 1e9, 1e9])):
        np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12 * s)
    # every branch was exercised: sliding both ways, both rounded corners, sticking, lifted springs
    P = np.maximum(0.0, DEFAULT.spring_preload - DEFAULT.spring_stiffness * z - DEFAULT.wedge_mass * DEFAULT.gravity)
    hi = 2 * P * np.where(slip > 0.5, EQ.friction_compression, EQ.friction_compression_static)
    lo = -2 * P * np.where(slip < -0.5, EQ.friction_extension, EQ.friction_extension_static)
    trial = -EQ.sticking_stiffness * (z - anchor)
    e = EQ.smoothing_force
    for branch in (trial > hi + e, abs(trial - hi) < e, (trial > lo + e) & (trial < hi - e), abs(trial - lo) < e,
                   trial < lo - e, P == 0.0):
        assert branch.sum() >= 10
    zh = 3e-3 * np.sin(np.linspace(0, 6 * np.pi, 3001))
    np.testing.assert_allclose(we.elastoplastic_history(zh, PK, 0.0, 0.0),
                               wen.elastoplastic_history_numpy(zh, PK, 0.0, 0.0), rtol=1e-12, atol=1e-7)


def test_friction_kernels_are_the_force_without_the_control_springs():
    """The friction-only kernels (the wagon's, whose nest holds the control springs) against their numpy twins,
    and force = n F_s + friction with n F_s = n max(0, F0 - k_s z) written out here."""
    rng = np.random.default_rng(11)
    z, v, anchor, slip = _random_states(rng, 2000)
    spring = DEFAULT.n_wedges * np.maximum(0.0, DEFAULT.spring_preload - DEFAULT.spring_stiffness * z)
    dspring = np.where(spring > 0.0, -DEFAULT.n_wedges * DEFAULT.spring_stiffness, 0.0)
    scale = np.array([1e5, 1e9, 1e9])
    for kernel, twin, force, args in (
            (we.elastoplastic_friction, wen.elastoplastic_friction_numpy, we.elastoplastic_force, (z, v, anchor, slip)),
            (we.regularised_friction, wen.regularised_friction_numpy, we.regularised_force, (z, v))):
        got = np.array([kernel(*a, PK) for a in zip(*args)]).T
        total = np.array([force(*a, PK) for a in zip(*args)]).T
        for g, r, s in zip(got, twin(*args, PK), scale):
            np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12 * s)
        np.testing.assert_allclose(total[0], spring + got[0], rtol=1e-12, atol=1e-7)
        np.testing.assert_allclose(total[1], dspring + got[1], rtol=1e-12, atol=1e-3)
        np.testing.assert_array_equal(total[2], got[2])
        assert np.ptp(got[0]) > 1e3            # the friction is not zero


def test_lateral_kernels_against_numpy_twins_statics_and_differences():
    """Lateral friction of the column faces: numba kernels equal their numpy twins; the limit is mu1 N1 with the
    column force N1 = (n P + F_f) / T of the statics, so with the wedges sliding down the column it equals the
    vertical friction c_c n P; the derivatives match central differences."""
    rng = np.random.default_rng(3)
    z, v, anchor, slip = _random_states(rng, 3000)
    y = rng.uniform(-0.02, 0.02, z.size)
    band = 2 * 0.4 * 2 * DEFAULT.spring_preload / T / EQ.lateral_sticking_stiffness
    anchor_y = y + rng.uniform(-1.5 * band, 1.5 * band, z.size)
    slip_y = rng.choice([-1.0, 0.0, 1.0], z.size)
    args = (y, z, anchor_y, slip_y, anchor, slip)
    got = np.array([we.lateral_friction(*a, PK) for a in zip(*args)]).T
    for g, r, sc in zip(got, wen.lateral_friction_numpy(*args, PK), (1e5, 1e9, 1e9)):
        np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12 * sc)
    got_u = np.array([we.lateral_update(*a, PK) for a in zip(*args)]).T
    ref_u = wen.lateral_update_numpy(*args, PK)
    np.testing.assert_allclose(got_u[0], ref_u[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(got_u[1], ref_u[1])
    vy = rng.uniform(-0.05, 0.05, z.size)
    got_r = np.array([we.regularised_lateral_friction(a, b, c, PK) for a, b, c in zip(z, v, vy)]).T
    for g, r, sc in zip(got_r, wen.regularised_lateral_friction_numpy(z, v, vy, PK), (1e5, 1e9, 1e9)):
        np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12 * sc)
    assert {-1.0, 0.0, 1.0} <= set(np.unique(ref_u[1])) and np.ptp(got[0]) > 1e4
    # statics: vertically stuck without friction, far beyond the lateral stick range
    zk = -0.01
    nP = DEFAULT.n_wedges * (DEFAULT.spring_preload - DEFAULT.spring_stiffness * zk - DEFAULT.wedge_mass * DEFAULT.gravity)
    assert we.lateral_friction(-1.0, zk, 0.0, 0.0, zk, 0.0, PK)[0] == pytest.approx(0.40 * nP / T, rel=1e-12)
    assert we.lateral_friction(1.0, zk, 0.0, 1.0, zk, 0.0, PK)[0] == pytest.approx(-0.35 * nP / T, rel=1e-12)
    # sliding down the column (compression, far past the limit): N1 = n P (1 + c_c) / T, mu1 N1 = c_c n P
    sliding = we.lateral_friction(-1.0, zk, 0.0, 1.0, zk + 1.0, 1.0, PK)[0]
    assert sliding == pytest.approx(EQ.friction_compression * nP, rel=1e-12)
    # derivatives (C1 law): central differences away from the kinks of the spring and the clip
    hz = 1e-10
    for a in list(zip(*args))[:600]:
        f, dy, dz = we.lateral_friction(*a, PK)
        fy = (we.lateral_friction(a[0] + hz, *a[1:], PK)[0] - we.lateral_friction(a[0] - hz, *a[1:], PK)[0]) / (2 * hz)
        fz = (we.lateral_friction(a[0], a[1] + hz, *a[2:], PK)[0]
              - we.lateral_friction(a[0], a[1] - hz, *a[2:], PK)[0]) / (2 * hz)
        assert fy == pytest.approx(dy, rel=1e-4, abs=2e-5 * EQ.lateral_sticking_stiffness)
        assert fz == pytest.approx(dz, rel=1e-4, abs=2e-5 * EQ.sticking_stiffness)


def test_kernel_derivatives_equal_finite_differences():
    rng = np.random.default_rng(7)
    z, v, anchor, slip = _random_states(rng, 3000)
    hz, hv = 1e-10, 1e-7
    for args in zip(z, v, anchor, slip):
        zk, vk, ak, sk = args
        f, dz, dv = we.elastoplastic_force(zk, vk, ak, sk, PK)
        fd = (we.elastoplastic_force(zk + hz, vk, ak, sk, PK)[0]
              - we.elastoplastic_force(zk - hz, vk, ak, sk, PK)[0]) / (2 * hz)
        # C1 law: the difference quotient matches except within hz of a kink of the spring (lift-off)
        assert fd == pytest.approx(dz, rel=1e-4, abs=2e-5 * EQ.sticking_stiffness)
        assert dv == 0.0
        f, dz, dv = we.regularised_force(zk, vk, PK)
        fdz = (we.regularised_force(zk + hz, vk, PK)[0] - we.regularised_force(zk - hz, vk, PK)[0]) / (2 * hz)
        fdv = (we.regularised_force(zk, vk + hv, PK)[0] - we.regularised_force(zk, vk - hv, PK)[0]) / (2 * hv)
        assert fdz == pytest.approx(dz, rel=1e-5, abs=1.0)
        assert fdv == pytest.approx(dv, rel=1e-5, abs=1e-3 * abs(dv) + 1.0)


def test_elastoplastic_force_is_c1_across_the_limits():
    """The tangent Newton sees is continuous: across the upper limit it turns smoothly from the sticking
    stiffness to the sliding slope."""
    z = np.linspace(-2e-6, 2e-6, 4001)  # about z = 0, where the trial force meets the static upper limit
    P = DEFAULT.spring_preload - DEFAULT.wedge_mass * DEFAULT.gravity
    anchor = EQ.friction_compression_static * 2 * P / EQ.sticking_stiffness
    d = np.array([we.elastoplastic_force(zk, 0.0, anchor, 0.0, PK)[1] for zk in z])
    assert d.max() - d.min() > 0.9 * EQ.sticking_stiffness  # both regimes are on the grid
    assert np.max(np.abs(np.diff(d))) < 0.01 * EQ.sticking_stiffness
    f = np.array([we.elastoplastic_force(zk, 0.0, anchor, 0.0, PK)[0] for zk in z])
    assert np.max(np.abs(np.diff(f))) < 1.01 * EQ.sticking_stiffness * (z[1] - z[0]) + 1e-6


def test_regularised_law_limits():
    P = DEFAULT.spring_preload - DEFAULT.wedge_mass * DEFAULT.gravity
    spring = 2 * DEFAULT.spring_preload
    assert we.regularised_force(0.0, -10.0, PK)[0] - spring == pytest.approx(2 * P * EQ.friction_compression, rel=1e-9)
    assert spring - we.regularised_force(0.0, 10.0, PK)[0] == pytest.approx(2 * P * EQ.friction_extension, rel=1e-9)
    assert we.regularised_force(0.0, 0.0, PK)[0] == spring


# --- parameters -------------------------------------------------------------------------------------------------
def test_default_parameter_set():
    p = barber_32_5t()
    assert math.degrees(p.wedge_angle) == pytest.approx(36.3)
    assert (p.wedge_mass, p.spring_stiffness, p.spring_shear_stiffness, p.n_wedges) == (12.0, 393e3, 119e3, 2)
    assert 0.3 <= p.mu_column_dynamic <= p.mu_column_static <= 0.4


@pytest.mark.parametrize("field,value", [
    ("wedge_angle", -0.1), ("wedge_angle", math.radians(20.0)),  # 20 deg self-locks with mu = 0.4
    ("mu_column_dynamic", -0.1), ("mu_column_static", 0.3), ("mu_slope_static", 0.2),
    ("spring_stiffness", 0.0), ("spring_preload", 50.0), ("wedge_mass", -1.0), ("n_wedges", 0),
    ("n_wedges", 2.0), ("column_normal_stiffness", 0.0), ("slope_tangential_stiffness", -1.0),
    ("slope_relaxation_length", 0.0), ("wedge_damping_ratio", -0.1), ("spring_shear_stiffness", float("nan")),
])
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(ModelError, match=field):
        dataclasses.replace(DEFAULT, **{field: value})


def test_bad_element_and_characterisation_inputs():
    with pytest.raises(ModelError, match="sticking_stiffness"):
        dataclasses.replace(EQ, sticking_stiffness=0.0)
    with pytest.raises(ModelError, match="friction_extension_static"):
        dataclasses.replace(EQ, friction_extension_static=0.1)
    with pytest.raises(ModelError, match="amplitude"):
        characterise(DEFAULT, 0.0, 1.0)
    with pytest.raises(ModelError, match="frequency"):
        characterise(DEFAULT, 1e-3, -1.0)
    with pytest.raises(ModelError, match="n_cycles"):
        characterise(DEFAULT, 1e-3, 1.0, n_cycles=1)
    with pytest.raises(ModelError, match="time"):
        simulate_detailed(DEFAULT, [0.0, 0.0], [0.0, 0.0])


@pytest.mark.parametrize("law", ["elastoplastic", "regularised"])
def test_newton_converges_with_the_kernel_tangent(law):
    """A 15 t bolster share on a 4.5 MN/m spring nest and the wedges, its side frame shaken at 2 Hz +-10 mm,
    backward Euler at h = 1 ms as in the wagon: Newton with the kernels' dF/dz and dF/dv converges to 1e-12 m in
    a few iterations every step, through sticking, break-away and sliding."""
    m, km, g, h = 15000.0, 4.5e6, 9.81, 1e-3
    preload = m * g - 2 * DEFAULT.spring_preload  # the main nest's share of the static load at z = 0
    zb = vb = 0.0
    anchor, slip = EQ.initial_state(0.0)
    iterations, slips = [], set()
    for k in range(1, 2001):
        zs = 0.01 * math.sin(2 * math.pi * 2.0 * k * h)
        vs = 0.01 * 2 * math.pi * 2.0 * math.cos(2 * math.pi * 2.0 * k * h)
        x = zb
        for it in range(1, 21):
            z, v = x - zs, (x - zb) / h - vs
            if law == "elastoplastic":
                f, dfdz, dfdv = we.elastoplastic_force(z, v, anchor, slip, PK)
            else:
                f, dfdz, dfdv = we.regularised_force(z, v, PK)
            residual = m * ((x - zb) / h - vb) / h - (f + preload - km * z - m * g)
            jacobian = m / h ** 2 - (dfdz - km) - dfdv / h
            dx = -residual / jacobian
            x += dx
            if abs(dx) < 1e-12:
                break
        iterations.append(it)
        vb, zb = (x - zb) / h, x
        anchor, slip = we.elastoplastic_update(zb - zs, anchor, slip, PK)
        slips.add(slip)
    assert slips == {-1.0, 0.0, 1.0}  # the run went through sticking and sliding both ways
    assert max(iterations) <= 8 and np.mean(iterations) < 5.0
