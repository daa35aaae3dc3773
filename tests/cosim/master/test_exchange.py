"""The shared-memory step exchange: the load polynomials' form, and waiting that never hangs."""
import multiprocessing as mp
import time

import numpy as np
import pytest

from cosim.master import shared_memory as exchange


def test_loads_in_the_masters_form_round_trip_and_other_forms_are_refused():
    front = ((1.5e5, -2.0e3), (3.0e4, 0.1), (-0.0, 7e-310))
    rear = ((-1.0e5, 2.0), (float(np.nextafter(1.0, 2.0)), 0.0), (0.0, -1e300))
    flat = exchange.loads_as_floats(front, rear)
    assert len(flat) == 12
    assert exchange.loads_from_floats(flat) == (front, rear)
    assert np.signbit(exchange.loads_from_floats(flat)[0][2][0])       # the sign of a zero is kept too
    for f, r in ((front[:2], rear), (list(front), rear), ((front[0], front[1], (1.0, 2.0, 3.0)), rear),
                 (front, ((1, 2), rear[1], rear[2])), (np.zeros((3, 2)), rear)):
        assert exchange.loads_as_floats(f, r) is None


def test_a_request_and_its_answer_cross_the_channel_bit_for_bit():
    ch = exchange.StepChannel()
    try:
        assert not ch.answered() or ch.sent == 0
        flat = tuple(float(x) for x in np.random.default_rng(1).normal(size=12) * 1e5)
        ch.post(1e-3, flat)
        wagon = exchange.StepChannel.__new__(exchange.StepChannel)      # the child's view: its own counter
        wagon._mem, wagon._count, wagon.sent = ch._mem, ch._count, 0
        assert wagon.requested()
        assert wagon.request() == (1e-3, flat)
        assert not ch.answered()
        wagon.answer((0.001, 3000.0 + 1e-12, 2.0, -0.25))
        assert not wagon.requested() and ch.answered()
        assert ch.reply() == (0.001, 3000.0 + 1e-12, 2.0, -0.25)
    finally:
        ch.close()


def test_waiting_returns_when_the_other_end_closes_or_writes_and_never_hangs():
    a, b = mp.Pipe()
    wait = exchange.Waiter()
    t0 = time.perf_counter()
    b.send("call")
    assert wait(lambda: False, a) is False and a.recv() == "call"
    b.close()                                   # the other process ended: EOF
    assert wait(lambda: False, a) is False
    with pytest.raises(EOFError):
        a.recv()
    assert time.perf_counter() - t0 < 1.0
    c, d = mp.Pipe()
    deadline = time.perf_counter() + 3 * exchange.SPIN_TIME     # ready only after the spin: found after a nap
    assert wait(lambda: time.perf_counter() > deadline, c) is True
    assert time.perf_counter() - deadline < 0.05
