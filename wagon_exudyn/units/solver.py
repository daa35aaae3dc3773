"""Step an Exudyn system in macro-steps from inside one continuous solve.

Restarting ``SolveDynamic`` per macro-step, or stepping a persistent solver with ``SolveSteps``, rebuilds the
Jacobian and its factorisation on every call (about 1 ms for a wagon). Instead,
:class:`CoroutineSolver` runs a single ``exu.SolveDynamic`` over the whole simulation and hands control back
to the caller from the solver's pre-step user function whenever the solver reaches a macro-step boundary. The
solver keeps its Jacobian and its generalized-alpha history across macro-steps, so stepping in macro-steps
gives the same result as one continuous run.

Two ways of handing control back:

* a greenlet (about 1 us a switch). pybind11 keeps a per-thread stack of call frames that must unwind in
  order, so a thread can host only one suspended solve: the first live solver of a thread uses it;
* an OS thread per solver, handing a lock back and forth, for every further solver of the same thread.
  While such threads exist, they and the thread that drives them are kept on one CPU: a hand-off then is a
  switch on that CPU (about 8 us here) instead of waking a thread on the other CPU, which on a loaded
  (virtual) machine took 150 us and more per macro-step. The threads run one at a time anyway (the lock
  hands control back and forth), so nothing runs in parallel that could use the other CPU; the driving
  thread's CPU set is restored when its last hand-off thread ends.
"""
from __future__ import annotations

import math
import os
import threading
import time

import exudyn as exu
import greenlet

from ltd_core.errors import InstabilityError, ModelError

#: Most steps given to the continuous solve (Exudyn counts steps in a 32-bit integer); the caller stops it
#: long before it ends.
_MAX_STEPS = 1_000_000_000

# Threads that host a suspended greenlet solve (see the module docstring).
_greenlet_threads: set = set()
_greenlet_lock = threading.Lock()


def current_cpu() -> int | None:
    """The CPU the calling thread runs on now (Linux), or None."""
    try:
        with open("/proc/thread-self/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[36])     # field 39, 'processor'
    except (OSError, ValueError, IndexError):
        return None


class _Pin:
    """The CPU shared by a driving thread and its hand-off threads (see the module docstring).

    Every :data:`REPIN_INTERVAL` the driver is let free for one hand-off, so that the kernel may wake it on
    another CPU (two processes pinned to one CPU, say two sweep workers, would otherwise share it for good);
    at the next hand-off all are pinned to the CPU the driver then runs on. Where CPU sets cannot be read or
    set, nothing is pinned.
    """

    def __init__(self, driver: int, saved: set, cpu: int):
        self.driver, self.saved, self.cpu = driver, saved, cpu
        self.threads = set()             # native ids of the hand-off threads
        self.users = 0
        self.free = False
        self.next = time.monotonic() + REPIN_INTERVAL

    def join(self):
        """Called by a hand-off thread itself: run beside the driver."""
        self.threads.add(threading.get_native_id())
        try:
            os.sched_setaffinity(0, {self.cpu})
        except OSError:
            pass

    def tick(self):
        """Called by the driver at every hand-off."""
        if self.free:
            cpu = current_cpu()
            self.cpu = cpu if cpu in self.saved else self.cpu
            self.free = False
            self.next = time.monotonic() + REPIN_INTERVAL
            for tid in (self.driver, *self.threads):
                try:
                    os.sched_setaffinity(tid, {self.cpu})
                except OSError:
                    pass
        elif time.monotonic() >= self.next:
            try:
                os.sched_setaffinity(self.driver, self.saved)
                self.free = True
            except OSError:
                pass


#: Time [s] between chances for a pinned driver to move to another CPU.
REPIN_INTERVAL = 0.5
_pins: dict = {}                 # driving thread's native id -> _Pin
_pins_lock = threading.Lock()


def _pin_driver() -> _Pin | None:
    """Pin the calling (driving) thread to its CPU, or count one more user of its pin."""
    tid = threading.get_native_id()
    with _pins_lock:
        pin = _pins.get(tid)
        if pin is None:
            try:
                saved = os.sched_getaffinity(0)
                cpu = current_cpu()
                cpu = cpu if cpu in saved else min(saved)
                os.sched_setaffinity(0, {cpu})
            except (AttributeError, OSError, ValueError):
                return None
            pin = _pins[tid] = _Pin(tid, saved, cpu)
        pin.users += 1
        return pin


def _unpin(pin: _Pin | None, thread: int | None):
    """One user less (its hand-off thread ``thread`` has ended); the last one gives the driver its CPUs back."""
    if pin is None:
        return
    with _pins_lock:
        pin.threads.discard(thread)
        pin.users -= 1
        if pin.users == 0:
            _pins.pop(pin.driver, None)
            try:
                os.sched_setaffinity(pin.driver, pin.saved)
            except OSError:              # the driving thread has ended
                pass



# Solves under way in this process (started and not yet released), for callers that must know, e.g. before
# forking: a child would inherit them suspended.
_live: set = set()


def live_solvers() -> int:
    """How many continuous solves of this process are under way (suspended or running)."""
    return len(_live)


def _horizon(step_size: float) -> float:
    """Duration [s] of the continuous solve: as many steps as Exudyn can count, at most 1e6 s."""
    return min(1e6, _MAX_STEPS * step_size)


def quiet_settings(step_size: float) -> "exu.SimulationSettings":
    """Simulation settings for fixed-step stepping without console output or solution files, one thread."""
    ss = exu.SimulationSettings()
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.timeIntegration.stepInformation = 0
    ss.parallel.numberOfThreads = 1                          # more threads broke a wagon run
    ss.timeIntegration.automaticStepSize = False             # fixed steps: boundaries fall on steps
    ss.timeIntegration.endTime = _horizon(step_size)
    ss.timeIntegration.numberOfSteps = int(round(_horizon(step_size) / step_size))
    ss.timeIntegration.newton.relativeTolerance = 1e-6      # 1e-8 fails with friction elements
    return ss


def set_coordinates(mbs, q, qt, ae=None, qtt=None):
    """Set the system's coordinates, velocities (and algebraic coordinates, accelerations) while a solve is
    paused.

    Both the current and the start-of-step configurations are set: the paused solver takes the next step
    from its start-of-step state (measured on Exudyn 1.13: setting only the current configuration, a restored
    state was overwritten by the one the solve had reached)."""
    sd = mbs.systemData
    for conf in (exu.ConfigurationType.Current, exu.ConfigurationType.StartOfStep):
        sd.SetODE2Coordinates(q, conf)
        sd.SetODE2Coordinates_t(qt, conf)
        if ae is not None:
            sd.SetAECoordinates(ae, conf)
        if qtt is not None:
            sd.SetODE2Coordinates_tt(qtt, conf)


class CoroutineSolver:
    """One continuous dynamic solve of ``mbs``, advanced to macro-step boundaries on request.

    Parameters
    ----------
    mbs : exudyn MainSystem
        Assembled system. Its pre-step user function is taken over by this class; pass any per-step action
        as ``on_step(t)``.
    settings : exudyn SimulationSettings
        See :func:`quiet_settings`.
    step_size : float
        Solver step [s]; macro-step boundaries must be whole multiples of it.
    on_step : callable(t) or None
        Called at the start of every solver step with its start time [s], after any pause at a boundary.
    """

    def __init__(self, mbs, settings, step_size: float, on_step=None):
        if not step_size > 0:
            raise ModelError(f"step_size: {step_size} s is not allowed; it must be > 0")
        self.mbs, self.settings, self.h = mbs, settings, float(step_size)
        self.on_step = on_step
        self._boundary = -math.inf
        self._stop = False
        self._running = False
        self.time = None
        self.result = None
        self.error = None
        self._backend = None
        self._pinned = None              # the _Pin of a hand-off thread and its driver
        self._native = None              # the hand-off thread's native id
        mbs.SetPreStepUserFunction(self._pre_step)

    # ---- the solver side ---------------------------------------------------------------------------------
    def _pre_step(self, mbs, t_end):
        # Exudyn calls the pre-step function with the END time of the step about to be taken (measured on
        # Exudyn 1.13: the first call of a solve from t0 comes with t0 + h, and the force user functions of
        # that step are evaluated at t0 + h). The system's state is then the one at the step's start.
        t = t_end - self.h
        if t >= self._boundary - 0.5 * self.h:
            self.time = t
            self._pause()
            if self._stop:
                return False
        # after the pause: the step about to be taken runs under the inputs the caller has just set
        if self.on_step is not None:
            self.on_step(t)
        return True

    def _solve(self):
        try:
            if self._backend == "thread" and self._pinned is not None:
                self._native = threading.get_native_id()
                self._pinned.join()                      # this hand-off thread beside its driver
            self.result = exu.SolveDynamic(self.mbs, self.settings, updateInitialValues=False)
        except BaseException as exc:      # a user function raised: report it to the caller
            self.error = exc
        finally:
            self._running = False
            if self._backend == "thread":
                self._to_caller.release()

    def _pause(self):
        if self._backend == "greenlet":
            self._caller.switch()
        else:
            self._to_caller.release()
            self._to_solver.acquire()

    # ---- the caller side ---------------------------------------------------------------------------------
    def _resume(self):
        if self._backend == "greenlet":
            self._caller = greenlet.getcurrent()
            self._g.switch()
        else:
            if self._pinned is not None:
                self._pinned.tick()
            self._to_solver.release()
            self._to_caller.acquire()

    def start(self, t0: float = 0.0):
        """Start the solve at ``t0`` [s] and run it to its first pause (before the step at t0)."""
        self.settings.timeIntegration.startTime = t0
        self.settings.timeIntegration.endTime = t0 + _horizon(self.h)
        self._boundary = t0
        self._running = True
        _live.add(id(self))
        me = threading.get_ident()
        with _greenlet_lock:
            use_greenlet = me not in _greenlet_threads
            if use_greenlet:
                _greenlet_threads.add(me)
        if use_greenlet:
            self._backend, self._thread_id = "greenlet", me
            self._caller = greenlet.getcurrent()
            self._g = greenlet.greenlet(self._solve)
            self._g.switch()
        else:
            self._backend = "thread"
            self._pinned, self._native = _pin_driver(), None
            self._to_solver, self._to_caller = threading.Lock(), threading.Lock()
            self._to_solver.acquire()
            self._to_caller.acquire()
            self._thread = threading.Thread(target=self._solve, daemon=True, name="exudyn-solve")
            self._thread.start()
            self._to_caller.acquire()
        self._check(t0)

    def advance_to(self, t: float):
        """Run the solver until time ``t`` [s] (a whole number of steps ahead) and pause there."""
        if not self._running:
            raise ModelError("CoroutineSolver.advance_to: the solver is not running (call start first)")
        self._boundary = t
        self._resume()
        self._check(t)

    def _check(self, t):
        if self.error is not None:
            err, self.error = self.error, None
            self._release()
            raise err
        if not self._running:
            self._release()
            last = self.time if self.time is not None else float("nan")
            raise InstabilityError(f"t = {last:.4f} s: the Exudyn solver stopped before reaching {t:.4f} s "
                                   f"(Newton did not converge); the model went unstable or left its range")

    def _release(self):
        if self._backend == "greenlet":
            with _greenlet_lock:
                _greenlet_threads.discard(self._thread_id)
        _unpin(self._pinned, self._native)
        self._pinned = None
        self._backend = None
        _live.discard(id(self))

    def stop(self):
        """End the solve (the solver returns from its pre-step function with False)."""
        if self._running:
            self._stop = True
            self._resume()
        if self._backend == "thread":
            self._thread.join(5.0)
        self._release()
