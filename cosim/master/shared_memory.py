"""The per-macro-step exchange with a wagon process through shared memory: a step request one way, the
carbody's motion the other, each published by a sequence counter.

A pipe round trip between processes on two CPUs costs about as much as a wagon's macro-step (measured in
docs/design.md, "Processes and shared memory"): the process blocked in its read is woken through the idle
state of its CPU.
Here the side that waits polls a counter in memory both processes map (an anonymous shared mapping made
before the fork), so the answer is seen within about a microsecond of being written. It polls only while
the other side is about to answer (:class:`Waiter`), then naps on the pipe: the pipe still carries every
other call, errors and the end of the other process (EOF), so a failure is seen at once and never hangs.

Ordering: a writer stores the payload, then the counter; a reader loads the counter, then the payload. Each
is one aligned 8-byte store or load made by C code; x86 keeps stores in order and loads in order, which is
all this needs (see :func:`usable`).

Layout (8-byte slots): 0 request counter (written by the master), 1 reply counter (written by the wagon),
2 macro-step [s], 3..14 the load polynomials (front c0 c1 c2, rear c0 c1 c2, each (longitudinal, lateral)),
16..19 the reply (time, s, v, a).
"""
from __future__ import annotations

import math
import mmap
import os
import platform
import struct
import time

#: How long [s] a waiting side polls shared memory without yielding the CPU (see :class:`Waiter`).
BUSY_TIME = 3e-4
#: Waits without that poll after one in which it ran out.
BUSY_BACKOFF = 200
#: How long [s] a waiting side polls shared memory in all before it naps on the pipe.
SPIN_TIME = 2e-3
#: Longest nap [s] on the pipe between two looks at shared memory (the latency after a long idle time).
MAX_NAP = 5e-3

_REQUEST = struct.Struct("13d")     # h, then the 12 load coefficients
_REPLY = struct.Struct("4d")        # time, s, v, a
_REQUEST_AT, _REPLY_AT = 16, 128
_SIZE = 256


def usable() -> bool:
    """Whether the counters may be polled without memory fences: on x86 (total store order) only."""
    return platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


def loads_as_floats(front, rear):
    """The 12 coefficients of load polynomials in the master's form (three (longitudinal, lateral) rows of
    floats per end), or None for any other form (which then goes over the pipe)."""
    if not (type(front) is tuple and type(rear) is tuple and len(front) == 3 == len(rear)):
        return None
    rows = front + rear
    if not all(type(r) is tuple and len(r) == 2 for r in rows):
        return None
    flat = rows[0] + rows[1] + rows[2] + rows[3] + rows[4] + rows[5]
    return flat if all(type(c) is float for c in flat) else None


def loads_from_floats(c):
    """Back to the master's form, the same floats."""
    return ((c[0], c[1]), (c[2], c[3]), (c[4], c[5])), ((c[6], c[7]), (c[8], c[9]), (c[10], c[11]))


class StepChannel:
    """The shared memory of one wagon process; make it before the fork, both sides use the same object."""

    def __init__(self):
        self._mem = mmap.mmap(-1, _SIZE)            # MAP_SHARED | MAP_ANONYMOUS: shared with a forked child
        self._count = memoryview(self._mem).cast("q")
        self.sent = 0               # requests posted (master) or served (wagon)

    def close(self):
        self._count.release()
        self._mem.close()

    # ---- the master's side ------------------------------------------------------------------------------
    def post(self, h: float, loads):
        """Publish a step request: ``loads`` is the 12 coefficients (see :func:`loads_as_floats`)."""
        _REQUEST.pack_into(self._mem, _REQUEST_AT, h, *loads)
        self.sent += 1
        self._count[0] = self.sent

    def answered(self) -> bool:
        return self._count[1] == self.sent

    def reply(self):
        """(time, s, v, a) of the answered request."""
        return _REPLY.unpack_from(self._mem, _REPLY_AT)

    # ---- the wagon's side -------------------------------------------------------------------------------
    def requested(self) -> bool:
        return self._count[0] != self.sent

    def request(self):
        """(h, the 12 load coefficients) of the pending request."""
        values = _REQUEST.unpack_from(self._mem, _REQUEST_AT)
        return values[0], values[1:]

    def answer(self, motion):
        _REPLY.pack_into(self._mem, _REPLY_AT, *motion)
        self.sent += 1
        self._count[1] = self.sent

    def skip(self):
        """The pending request is served without an answer (it failed: the error goes over the pipe)."""
        self.sent += 1


class Waiter:
    """How one side waits for the other: ``Waiter()(ready, conn)`` returns True once ``ready()``, False as soon
    as the pipe ``conn`` has something to read (a call, an error, or EOF).

    It polls first without yielding the CPU, for up to :data:`BUSY_TIME`: a yield hands the CPU to any
    runnable task, a niced batch job included, for its time slice, which delays the handover by far more than
    the poll costs. Should the other side share this CPU (the machine loaded), that poll only delays it: a poll
    that ran out is not tried again for the next :data:`BUSY_BACKOFF` waits. Then it polls yielding the CPU,
    up to :data:`SPIN_TIME` in all, then naps on the pipe, with timeouts growing to :data:`MAX_NAP`, until
    ``timeout``.
    """

    def __init__(self):
        self._skip = 0

    def __call__(self, ready, conn, timeout: float = math.inf) -> bool:
        """Raises TimeoutError when neither came within ``timeout`` [s]."""
        if ready():
            return True
        clock = time.perf_counter
        start = clock()
        turns = 0
        if self._skip:
            self._skip -= 1
        else:
            deadline = start + BUSY_TIME
            while True:
                if ready():
                    return True
                turns += 1
                if turns & 63 == 0:           # system calls, not at every turn
                    if conn.poll():
                        return ready()
                    if clock() > deadline:
                        self._skip = BUSY_BACKOFF
                        break
        deadline = start + SPIN_TIME
        while clock() < deadline:
            os.sched_yield()
            if ready():
                return True
            if conn.poll():
                return ready()
        nap = 5e-5
        while True:
            if conn.poll(nap):
                return ready()
            if ready():
                return True
            nap = min(2.0 * nap, MAX_NAP)
            if clock() - start > timeout:
                raise TimeoutError(f"no answer within {timeout} s")
