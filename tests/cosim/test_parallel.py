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
