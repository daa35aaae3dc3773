"""The detailed wagon rolls freely: a constant pull accelerates it as F = m a (no spurious creep force)."""
import numpy as np
import pytest

from cosim.simulation import _detailed
from ltd_core.resistance import propulsion_resistance
from scenarios.loader import load_scenario


@pytest.mark.slow
def test_constant_pull_accelerates_like_its_mass():
    """20 kN at the front coupler for 3 s from rest on straight level track.

    The wheelsets' spin is tied to their speed; with the nominal radius instead of the tread contacts' own
    rolling radius every wheel carried the same small longitudinal creep, a tractive force of ~9 kN that made
    the wagon 40 % too quick. The expected travel integrates m a = F - resistance (eq. 2) in closed steps.
    """
    sc = load_scenario("benchmark-straight")
    wagon = _detailed(2, sc)
    assert wagon.p.total_mass == pytest.approx(sc.consist.vehicles[2].mass)
    wagon.initialize(0.0, 800.0, 0.0)
    wagon.set_coupler_loads([[2e4, 0.0]], [[0.0, 0.0]])
    s, v, dt = 0.0, 0.0, 1e-3
    for _ in range(3000):
        wagon.do_step(dt)
        f = 2e4 - float(propulsion_resistance(v, wagon.p.total_mass, 4, 1.0)) * np.tanh(v / 0.05)
        v += dt * f / wagon.p.total_mass
        s += dt * v
    o = wagon.outputs()
    wagon.close()
    assert o["s"] - 800.0 == pytest.approx(s, rel=0.015)
    assert np.all(np.abs(o["dQ_Q"]) < 0.02)
