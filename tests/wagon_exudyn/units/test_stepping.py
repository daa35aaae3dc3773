"""Macro-steps from inside one continuous Exudyn solve: the state at each pause is the boundary's, and both
hand-off backends give the continuous run."""
import os

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import MassPoint, NodePoint, ObjectGenericODE2

from wagon_exudyn.units.solver import CoroutineSolver, quiet_settings

H = 1e-3


def _oscillator():
    """A 2 kg mass on a 800 N/m spring with light damping (20 rad/s), released from 0.1 m."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.CreateGround()
    mass = mbs.CreateMassPoint(mass=2.0, referencePosition=[0.1, 0.0, 0.0], gravity=[0.0, 0.0, 0.0])
    mbs.CreateSpringDamper(itemNumbers=[ground, mass], stiffness=800.0, damping=0.4, referenceLength=0.0)
    mbs.Assemble()
    return sc, mbs


def _position(mbs):
    """Coordinates of the mass [m] (its displacement from the reference point 0.1 m, plus that point)."""
    return 0.1 + np.array(mbs.systemData.GetODE2Coordinates())


def test_greenlet_and_thread_solvers_step_like_one_continuous_solve():
    """Two solvers driven from one thread: the first pauses in a greenlet, the second in a hand-off thread.
    Macro-steps of 5 steps give both the same trajectory, bit for bit, and it oscillates as it should."""
    systems = [_oscillator() for _ in range(2)]
    solvers = [CoroutineSolver(mbs, quiet_settings(H), H) for _, mbs in systems]
    for s in solvers:
        s.start(0.0)
    try:
        assert [s._backend for s in solvers] == ["greenlet", "thread"]
        if hasattr(os, "sched_getaffinity") and solvers[1]._pinned is not None:
            assert len(os.sched_getaffinity(0)) == 1          # the driver sits on its hand-off thread's CPU
        x = []
        for k in range(1, 101):
            for s in solvers:
                s.advance_to(5 * k * H)
            a, b = (_position(mbs) for _, mbs in systems)
            assert np.array_equal(a, b)
            x.append(a[0])
        x = np.array(x)
        crossings = np.count_nonzero(np.diff(np.sign(x)) != 0)
        assert crossings == 3                # 0.5 s at 20 rad/s: 1.6 periods, three zero crossings
        assert 0.08 < x.max() < 0.1
    finally:
        affinity = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
        for s in reversed(solvers):
            s.stop()
    if affinity is not None:
        assert os.sched_getaffinity(0) >= affinity       # the driver's CPU set is back once no thread needs it


def test_advance_before_start_is_refused():
    _, mbs = _oscillator()
    with pytest.raises(Exception, match="not running"):
        CoroutineSolver(mbs, quiet_settings(H), H).advance_to(H)


def test_pinned_hand_off_moves_with_its_driver(monkeypatch):
    """With a tiny re-pin interval the driver is let free and pinned again over and over: the hand-off
    thread always ends up on the driver's CPU, and the results stay those of the greenlet solver."""
    import wagon_exudyn.units.solver as stepping
    monkeypatch.setattr(stepping, "REPIN_INTERVAL", 0.0)
    systems = [_oscillator() for _ in range(2)]
    solvers = [CoroutineSolver(mbs, quiet_settings(H), H) for _, mbs in systems]
    for s in solvers:
        s.start(0.0)
    try:
        pin = solvers[1]._pinned
        if pin is None:
            pytest.skip("CPU sets cannot be set here")
        for k in range(1, 41):
            for s in solvers:
                s.advance_to(k * H)
            if not pin.free:
                assert os.sched_getaffinity(solvers[1]._native) == {pin.cpu} == os.sched_getaffinity(0)
        a, b = (_position(mbs) for _, mbs in systems)
        assert np.array_equal(a, b)
    finally:
        for s in reversed(solvers):
            s.stop()


MASS, FORCE = 2.0, 3.0


def _point_mass():
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    n = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, 0.0]))
    mbs.AddObject(MassPoint(mass=MASS, nodeNumber=n))
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n], forceUserFunction=lambda m, t, i, q, qt: [FORCE, 0.0, 0.0]))
    mbs.Assemble()
    return sc, mbs


def test_paused_state_is_the_state_at_the_boundary():
    """Under a constant force x = F t^2 / (2 m) (generalized-alpha is exact for it): after advance_to(T) the
    system stands at T, and every on_step(t) sees the state at its step's start t (a lag of one step, as when
    Exudyn's pre-step time, the step's end, was taken for its start, would be off by F T h / m)."""
    sc, mbs = _point_mass()
    seen = []

    def on_step(t):
        seen.append((t, mbs.systemData.GetODE2Coordinates()[0]))
    solver = CoroutineSolver(mbs, quiet_settings(H), H, on_step)
    solver.start(0.0)
    for k in range(1, 6):
        t_b = 0.01 * k
        solver.advance_to(t_b)
        x = mbs.systemData.GetODE2Coordinates()[0]
        assert abs(x - FORCE * t_b ** 2 / (2 * MASS)) < 1e-9 * max(1.0, x)
        assert abs(solver.time - t_b) < 1e-12
    solver.stop()
    t, x = np.array(seen).T
    assert np.allclose(np.diff(t), H)
    assert np.max(np.abs(x - FORCE * t ** 2 / (2 * MASS))) < 1e-9
