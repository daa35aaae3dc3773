"""Safety indices: Nadal's limit, the 2 m sliding mean, derailment checks."""
import math

import numpy as np
import pytest

from ltd_core.errors import InstabilityError, ModelError
from wagon_exudyn.wagon.indices import DerailmentMonitor, nadal_limit, sliding_mean


def test_nadal():
    assert nadal_limit(math.radians(70), 0.3) == pytest.approx((math.tan(math.radians(70)) - 0.3)
                                                              / (1 + 0.3 * math.tan(math.radians(70))))
    assert 1.1 < nadal_limit() < 1.5
    with pytest.raises(ModelError, match="flange_angle"):
        nadal_limit(2.0)


def test_sliding_mean_of_linear_signal():
    s = np.linspace(0, 10, 201)
    v = 3.0 * s
    m = sliding_mean(s, v, 2.0)
    assert m[-1] == pytest.approx(3.0 * 9.0)          # mean of 3 s over [8, 10]
    assert m[100] == pytest.approx(3.0 * 4.0)
    step = np.where(s > 5.0, 1.0, 0.0)
    assert sliding_mean(s, step, 2.0)[-1] == pytest.approx(1.0)


def test_monitor_stops_climb_and_lift():
    mon = DerailmentMonitor(["1R", "1L"], limit=0.8)
    flange = [1.0, 0.0]
    for s in np.arange(0, 1.9, 0.1):
        mon.check(s, s, [1e5, 1e5], [0.9e5, 0.1e5], flange, [0, 0])      # not yet 2 m
    with pytest.raises(InstabilityError, match="wheel 1R.*wheel climb"):
        for s in np.arange(1.9, 4.0, 0.1):
            mon.check(s, s, [1e5, 1e5], [0.9e5, 0.1e5], flange, [0, 0])
    with pytest.raises(InstabilityError, match="1L: wheel lift-off"):
        DerailmentMonitor(["1R", "1L"]).check(0, 0, [1e5, -1.0], [0, 0], [0, 1.0], [0, 0])
    with pytest.raises(InstabilityError, match="1L: wheel lift-off"):          # the flanging wheel is 1R
        DerailmentMonitor(["1R", "1L"]).check(0, 0, [2e5, 0.0], [1e5, 0], [1.0, 0.0], [0, 0])
    DerailmentMonitor(["1R", "1L"]).check(0, 0, [2e5, 0.0], [1e5, 0], [0.0, 0.0], [0, 0])   # no flange: fine
    with pytest.raises(InstabilityError, match="contact table"):
        DerailmentMonitor(["1R", "1L"]).check(0, 0, [1e5, 1e5], [0, 0], [0, 0], [0, 1])



def test_online_sliding_mean_equals_the_offline_one():
    from wagon_exudyn.wagon.indices import SlidingMean, sliding_mean
    rng = np.random.default_rng(3)
    s = np.cumsum(rng.uniform(0.005, 0.04, 800))
    v = np.stack([np.sin(s), np.cos(3 * s) + 0.1 * rng.normal(size=s.size)], axis=1)
    ref = sliding_mean(s, v, 2.0)
    sm = SlidingMean(2, 2.0)
    got = np.array([sm.push(a, b) for a, b in zip(s, v)])
    assert np.allclose(got, ref, rtol=1e-10, atol=1e-12)
    assert np.allclose(sm.take_peak(), ref.max(axis=0))
    sm.push(s[-1] + 0.01, v[-1])
    assert np.all(sm.take_peak() <= ref.max(axis=0) + 1e-9)      # a new interval starts after a take
