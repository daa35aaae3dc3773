"""Wagon units in their own processes: start-up, and a process that dies."""
import os

import pytest

from cosim.master import shared_memory as exchange
from cosim.errors import CosimError
from cosim.master.processes import ProcessUnit
from cosim.simulation import WAGON_MODELS
from scenarios.loader import load_scenario


def test_fork_only_where_it_is_safe():
    """No suspended solve may be inherited: with one under way the wagon processes are spawned."""
    import threading
    import sys
    from cosim.master.processes import start_method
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


def _raises_at_third_step(index, scenario):
    """A stand-in whose third step fails with a model error (as a wagon that derails would)."""
    from ltd_core.errors import ModelError
    unit = WAGON_MODELS["standin"](index, scenario)
    step = unit.do_step

    def do_step(h):
        if unit.time > 1.5 * h:
            raise ModelError("wheel 3L: Y/Q 1.3 exceeds the Nadal limit 0.8")
        step(h)
    unit.do_step = do_step
    return unit


_LOADS = (((1e5, 0.0), (2e4, 0.0), (0.0, 0.0)), ((-5e4, 0.0), (0.0, 0.0), (0.0, 0.0)))


def test_a_step_that_fails_in_the_wagon_process_names_vehicle_time_and_message():
    """Steps posted in shared memory: the child's error comes back over the pipe with the wagon's vehicle and
    time, the process goes on answering, and nothing hangs."""
    from ltd_core.errors import ModelError
    sc = load_scenario("benchmark-curved")
    u = ProcessUnit(_raises_at_third_step, 3, sc)
    try:
        u.initialize(0.0, 3000.0, 2.0)
        for _ in range(2):
            u.set_coupler_loads(*_LOADS)
            u.do_step(2e-3)
        u.set_coupler_loads(*_LOADS)
        with pytest.raises(ModelError, match=r"Nadal limit 0\.8 \(in the process of the wagon at vehicle 3, "
                                             r"during do_step from t = 0\.0040 s\)"):
            u.do_step(2e-3)
        assert u.motion().time == pytest.approx(4e-3)        # the process still answers
    finally:
        u.close()
    assert not u._proc.is_alive()


def _dies_on_second_step(index, scenario):
    """A stand-in whose process ends without a word at its second step (a crash in compiled code)."""
    unit = WAGON_MODELS["standin"](index, scenario)
    step = unit.do_step
    unit.do_step = lambda h: os._exit(3) if unit.time > 0.5 * h else step(h)
    return unit


@pytest.mark.parametrize("shared", [False, True], ids=["pipe", "shared-memory"])
def test_a_wagon_process_that_dies_raises_with_its_time_instead_of_hanging(shared):
    """Steps with the master's loads go through shared memory, steps without loads over the pipe: either way
    the end of the process is reported with the step's start time."""
    sc = load_scenario("benchmark-curved")
    u = ProcessUnit(_dies_on_second_step, 3, sc)
    try:
        u.initialize(0.0, 3000.0, 2.0)
        assert u.motion().s == pytest.approx(3000.0)
        for k in range(2):
            if shared:
                u.set_coupler_loads(*_LOADS)
            if k == 0:
                u.do_step(2e-3)
        with pytest.raises(CosimError, match=r"vehicle 3 ended unexpectedly during do_step \(exit code 3\), "
                                             r"in the step from t = 0\.0020 s"):
            u.do_step(2e-3)
    finally:
        u.close()


def _hangs_on_second_step(index, scenario):
    """A stand-in whose process hangs at its second step (a deadlock in compiled code), and in outputs()."""
    import time
    unit = WAGON_MODELS["standin"](index, scenario)
    step = unit.do_step
    unit.do_step = lambda h: time.sleep(3600) if unit.time > 0.5 * h else step(h)
    unit.outputs = lambda: time.sleep(3600)
    return unit


@pytest.mark.parametrize("shared", [False, True], ids=["pipe", "shared-memory"])
def test_a_wagon_process_that_hangs_is_stopped_after_the_timeout_with_vehicle_and_time(shared):
    """A step that never answers, posted in shared memory or over the pipe, raises after the timeout with the
    wagon's vehicle and the step's start time, and the process is stopped; so is a hung call of another kind."""
    import signal
    import time

    units = []

    def hung(signum, frame):          # a hang of the test itself (the timeout broken) fails instead
        units[-1]._proc.kill()
        raise AssertionError("the hung wagon process hung the caller too")
    signal.signal(signal.SIGALRM, hung)
    signal.alarm(30)
    sc = load_scenario("benchmark-curved")
    for call in ("do_step", "outputs"):
        u = ProcessUnit(_hangs_on_second_step, 3, sc, timeout=0.5)
        units.append(u)
        try:
            u.initialize(0.0, 3000.0, 2.0)
            if shared:
                u.set_coupler_loads(*_LOADS)
            u.do_step(2e-3)
            assert u._shared_step is False and u.motion().time == pytest.approx(2e-3)
            if shared:
                u.set_coupler_loads(*_LOADS)
            t0 = time.perf_counter()
            with pytest.raises(CosimError, match=rf"no answer within 0\.5 s from the process of the wagon at "
                                                 rf"vehicle 3, during {call} from t = 0\.0020 s: it hung"):
                u.do_step(2e-3) if call == "do_step" else u.outputs()
            assert time.perf_counter() - t0 < 5.0
            assert not u._proc.is_alive()
        finally:
            u.close()
    signal.alarm(0)


def test_closing_a_wagon_process_hung_in_a_step_stops_it_without_waiting_for_the_step(monkeypatch):
    import time
    import cosim.master.processes as parallel
    monkeypatch.setattr(parallel, "CLOSE_TIMEOUT_S", 0.5)
    sc = load_scenario("benchmark-curved")
    u = ProcessUnit(_hangs_on_second_step, 3, sc)
    u.initialize(0.0, 3000.0, 2.0)
    u.do_step(2e-3)
    u.set_coupler_loads(*_LOADS)
    u.start_step(2e-3)                  # hangs in the process
    t0 = time.perf_counter()
    u.close()
    assert time.perf_counter() - t0 < 3.0 and not u._proc.is_alive()


def _hangs_in_its_process_after_0_2_s(index, scenario):
    """A stand-in that hangs from t = 0.2 s when it runs in a wagon process (in the main process it does not)."""
    import multiprocessing
    import time
    unit = WAGON_MODELS["standin"](index, scenario)
    step = unit.do_step
    child = multiprocessing.parent_process() is not None
    unit.do_step = lambda h: time.sleep(3600) if child and unit.time > 0.2 else step(h)
    return unit


def test_a_mixed_run_whose_wagon_process_hangs_stops_with_the_error_in_its_results_file(tmp_path, monkeypatch):
    import cosim
    import cosim.master.processes as parallel
    from cosim.results import open_results
    monkeypatch.setattr(parallel, "ANSWER_TIMEOUT_S", 1.0)
    out = tmp_path / "hung.h5"
    with pytest.raises(CosimError, match=r"no answer within 1 s from the process of the wagon at vehicle 26, "
                                         r"during do_step from t = 0\.20\d\d s: it hung"):
        cosim.run("benchmark-curved", t_end=1.0, detailed=[2, 26], wagon=_hangs_in_its_process_after_0_2_s,
                  order="jacobi", parallel=True, output=out)
    res = open_results(out)
    assert not res.complete and res.attrs["status_message"].startswith("CosimError: no answer within 1 s")
    assert res.time[0] == 0.0


def test_process_unit_timeout_must_be_positive():
    sc = load_scenario("benchmark-curved")
    with pytest.raises(CosimError, match=r"timeout: 0 s is not allowed; it must be > 0"):
        ProcessUnit(WAGON_MODELS["standin"], 3, sc, timeout=0)


def test_steps_go_through_shared_memory_in_a_forked_process_and_other_loads_over_the_pipe():
    """The master's loads (tuples of floats) are posted in shared memory, bit for bit; any other form (arrays,
    fewer rows) goes over the pipe; both give the in-process unit's motion."""
    from cosim.master.processes import start_method
    sc = load_scenario("benchmark-curved")
    local = WAGON_MODELS["standin"](3, sc)
    remote = ProcessUnit(WAGON_MODELS["standin"], 3, sc)
    other = ([[1e5, 0.0]], [[-5e4, 1e3]])
    try:
        for u in (local, remote):
            u.initialize(0.0, 3000.0, 2.0)
        for loads in (_LOADS, other, _LOADS):
            for u in (local, remote):
                u.set_coupler_loads(*loads)
                u.do_step(2e-3)
            assert remote.motion() == local.motion()
        if start_method() == "fork" and exchange.usable():
            assert remote._channel.sent == 2
    finally:
        local.close()
        remote.close()
