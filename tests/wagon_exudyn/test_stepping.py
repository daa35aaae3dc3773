"""The continuous Exudyn solve paused at macro-step boundaries (wagon_exudyn.stepping)."""
import exudyn as exu
import numpy as np
from exudyn.itemInterface import MassPoint, NodePoint, ObjectGenericODE2

from wagon_exudyn.stepping import CoroutineSolver, quiet_settings

MASS, FORCE, H = 2.0, 3.0, 1e-3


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
