"""Wagon units in their own processes: start-up, and a process that dies."""
import os

import pytest

from cosim.errors import CosimError
from cosim.parallel import ProcessUnit
from cosim.simulation import WAGON_MODELS
from scenarios.loader import load_scenario


def _dies_on_step(index, scenario):
    """A stand-in whose process ends without a word at its first step (a crash in compiled code)."""
    unit = WAGON_MODELS["standin"](index, scenario)
    unit.do_step = lambda h: os._exit(3)
    return unit


def test_a_wagon_process_that_dies_raises_instead_of_hanging():
    sc = load_scenario("benchmark-curved")
    u = ProcessUnit(_dies_on_step, 3, sc)
    try:
        u.initialize(0.0, 3000.0, 0.0)
        assert u.motion().s == pytest.approx(3000.0)
        with pytest.raises(CosimError, match="vehicle 3 ended unexpectedly during do_step .exit code 3"):
            u.do_step(sc.dt)
    finally:
        u.close()


def test_fork_only_where_it_is_safe():
    """No suspended solve may be inherited: with one under way the wagon processes are spawned."""
    import threading
    import sys
    from cosim.parallel import start_method
    sc = load_scenario("benchmark-curved")
    plain = "fork" if sys.platform.startswith("linux") and threading.active_count() == 1 else "spawn"
    assert start_method() == plain
    u = WAGON_MODELS["standin"](3, sc)
    u.initialize(0.0, 3000.0, 0.0)
    try:
        assert start_method() == "spawn"
    finally:
        u.close()
    assert start_method() == plain


def test_process_unit_motion_outputs_and_state_agree_with_the_unit():
    """Per step only the motion crosses the pipe; outputs are fetched when asked; a restored state is read
    again. All as the same unit in this process gives them."""
    sc = load_scenario("benchmark-curved")
    local = WAGON_MODELS["standin"](3, sc)
    remote = ProcessUnit(WAGON_MODELS["standin"], 3, sc)
    try:
        for u in (local, remote):
            u.initialize(0.0, 3000.0, 2.0)
        loads = (((1e5, 0.0), (2e4, 0.0), (0.0, 0.0)), ((-5e4, 0.0), (0.0, 0.0), (0.0, 0.0)))
        saved = []
        for k in range(6):
            for u in (local, remote):
                if k == 3:
                    saved.append(u.get_state())
                u.set_coupler_loads(*loads)
                u.do_step(2e-3)
            assert remote.motion() == local.motion()
        assert remote.outputs() == local.outputs()
        for u, st in zip((local, remote), saved):
            u.set_state(st)
        assert remote.motion() == local.motion() and remote.motion().time == pytest.approx(6e-3)
    finally:
        local.close()
        remote.close()
