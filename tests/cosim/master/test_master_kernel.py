"""The compiled macro-step of the master against its plain-Python twin (tests.cosim.master.master_reference), bit for bit."""
import numpy as np
import pytest

import cosim
import cosim.master.master as master_module
from cosim.master import macro_step as mk
from ltd_core.compiled import compiled_entry
from ltd_core.train import LTDTrain
from scenarios.loader import load_scenario
from tests.cosim.master import master_reference as ref


@pytest.fixture(scope="module")
def curved():
    return load_scenario("benchmark-curved")


def _history(rng, nw, depth, width):
    return rng.normal(0.0, 1e5, (nw, depth, width))


@pytest.mark.parametrize("mode", [mk.GAUSS_SEIDEL, mk.JACOBI])
@pytest.mark.parametrize("extrapolation", [0, 1, 2])
@pytest.mark.parametrize("count", [1, 2, 3])
def test_prescription_and_extrapolation_match_python(mode, extrapolation, count):
    rng = np.random.default_rng(100 * mode + 10 * extrapolation + count)
    nw, n = 3, 12
    h = 2e-3
    powers = np.array([h, h**2, h**3])
    index = np.array([2, 5, 11], dtype=np.int64)
    motion = rng.normal(0.0, 1.0, (nw, 3, 3)) + np.array([500.0, 20.0, 0.0])
    compiled, python = np.zeros((4, n)), np.zeros((4, n))
    mk.prescribe(mode, extrapolation, index, motion, count, powers, compiled)
    ref.prescribe(mode, extrapolation, index, motion, count, powers, python)
    assert np.array_equal(compiled, python)
    assert np.any(compiled[:, index] != 0.0)
    forces = _history(rng, nw, 3, 4)
    compiled, python = np.zeros((nw, 2, 3, 2)), np.zeros((nw, 2, 3, 2))
    mk.extrapolate_loads(forces, count, extrapolation, powers, compiled)
    ref.extrapolate_loads(forces, count, extrapolation, powers, python)
    assert np.array_equal(compiled, python)
    # the extrapolated force at tau = h: the newest value continued with the promised order
    order = min(extrapolation, count - 1)
    at_h = compiled[:, :, 0] + h * compiled[:, :, 1] + 0.5 * h * h * compiled[:, :, 2]
    newest = forces[:, -1].reshape(nw, 2, 2)
    expected = {0: newest, 1: 2 * newest - forces[:, -2].reshape(nw, 2, 2),
                2: 3 * newest - 3 * forces[:, -2].reshape(nw, 2, 2) + forces[:, -3].reshape(nw, 2, 2)}[order]
    assert np.allclose(at_h, expected, rtol=1e-9, atol=1e-6)


def test_push_keeps_the_newest_last():
    hist = np.arange(2 * 3 * 4, dtype=float).reshape(2, 3, 4)
    new = -np.arange(8, dtype=float).reshape(2, 4)
    a, b = hist.copy(), hist.copy()
    mk.push(a, new)
    ref.push(b, new)
    assert np.array_equal(a, b)
    assert np.array_equal(a[:, :2], hist[:, 1:]) and np.array_equal(a[:, 2], new)


@pytest.mark.parametrize("planar", [True, False])
def test_interface_forces_match_python_on_curves(curved, planar):
    """Wagons placed all along the curved track (transitions and arcs): the same forces to the bit."""
    sc = curved if planar else load_scenario("benchmark-straight")
    tr = LTDTrain(sc.consist, sc.track, sc.driver, dt=sc.dt)
    tb = tr.trk
    rng = np.random.default_rng(7)
    n = sc.consist.n_vehicles
    s = np.sort(rng.uniform(50.0, sc.track.length - 50.0, n))[::-1].copy()
    force = rng.normal(0.0, 5e5, n - 1)
    angle = rng.normal(0.0, 0.05, n - 1)
    ex, ey = np.cos(angle), np.sin(angle)
    index = np.array([1, 2, 26, n - 1], dtype=np.int64)
    compiled, python = np.zeros((4, 4)), np.zeros((4, 4))
    mk.interface_forces(index, force, ex, ey, s, tb.planar, tb.ds, tb.x, tb.y, tb.tx, tb.ty, compiled)
    ref.interface_forces(index, force, ex, ey, s, sc.track.tables() if tb.planar else None, python)
    assert np.array_equal(compiled, python)
    # the last vehicle has no rear connection; a force along the track has no lateral part on straight track
    assert compiled[3, 2] == 0.0 and compiled[3, 3] == 0.0
    if not planar:
        assert np.array_equal(compiled[:, 0], np.array([force[0], force[1], force[25], force[n - 2]]) * ex[index - 1])


@pytest.mark.parametrize("order,extrapolation,iterations", [("gauss-seidel", 2, 0), ("jacobi", 2, 0),
                                                            ("gauss-seidel", 1, 2), ("jacobi", 0, 0)])
def test_mixed_run_with_the_python_twin_is_the_same_run(monkeypatch, order, extrapolation, iterations):
    """Stand-ins at vehicles 2 and 26 and at the last vehicle: the compiled macro-step and its Python twin give
    the same connection forces, interface energies and carbody positions, bit for bit."""
    kw = dict(t_end=3.0, detailed=[2, 26, 51], wagon="standin", macro_step=2e-3, order=order,
              extrapolation=extrapolation, iterations=iterations)
    compiled = cosim.run("benchmark-curved", **kw)
    monkeypatch.setattr(master_module.mk, "exchange_step", ref.exchange_step)
    python = cosim.run("benchmark-curved", **kw)
    assert np.abs(compiled.connections["force"]).max() > 1e4
    assert np.array_equal(compiled.connections["force"], python.connections["force"])
    for key in ("interface_work_ltd", "interface_work_detailed"):
        assert np.array_equal(compiled.groups["cosim"][key], python.groups["cosim"][key])
    assert np.array_equal(compiled.groups["detailed/vehicle_26"]["carbody_position"],
                          python.groups["detailed/vehicle_26"]["carbody_position"])


def test_compiled_entry_is_the_kernel_without_dispatch():
    step = np.array([7], dtype=np.int64)
    entry = compiled_entry(mk.start_time, (step, 0.25))
    assert entry is not mk.start_time and entry(step, 0.25) == mk.start_time(step, 0.25) == 1.75
    assert compiled_entry(ref.push, (np.zeros((1, 3, 3)), np.zeros((1, 3)))) is ref.push
