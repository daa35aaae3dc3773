"""Wagon units in their own processes, so that several detailed wagons (and the LTD core) step in parallel.

Exudyn holds the GIL while it solves, so threads cannot run two wagons at once; processes can. A
:class:`ProcessUnit` has the interface of a :class:`wagon_exudyn.unit.WagonUnit` and forwards every call over a
pipe to the real unit in a child process; :meth:`ProcessUnit.start_step` sends the step and returns at once,
:meth:`ProcessUnit.finish_step` waits for it, which lets the master overlap the units (a pipe round trip costs
about 0.1 ms, see reference/FACTS.md).
"""
from __future__ import annotations

import multiprocessing as mp
import traceback

from cosim.errors import CosimError


def _serve(conn, factory, index, scenario_data):
    """Child process: build the unit and answer calls until told to close."""
    from scenarios.loader import scenario_from_dict
    try:
        unit = factory(index, scenario_from_dict(scenario_data))
        conn.send(("ok", unit.step_size))
    except BaseException as exc:
        conn.send(("error", exc, traceback.format_exc()))
        return
    while True:
        method, args = conn.recv()
        try:
            if method == "do_step":               # loads and step in one message: one round trip a step
                h, front, rear = args
                if front is not None:
                    unit.set_coupler_loads(front, rear)
                unit.do_step(h)
                conn.send(("ok", unit.outputs()))
            else:
                result = getattr(unit, method)(*args)
                conn.send(("ok", None if result is unit else result))   # initialize returns the unit itself
            if method == "close":
                return
        except BaseException as exc:
            try:
                conn.send(("error", exc, traceback.format_exc()))
            except Exception:
                conn.send(("error", RuntimeError(repr(exc)), traceback.format_exc()))


class ProcessUnit:
    """A wagon unit running in a child process (``spawn``: no state inherited from the parent).

    Parameters
    ----------
    factory : callable(index, scenario) -> WagonUnit
        A module-level function (it is pickled to the child).
    index : int
        Vehicle index of the wagon.
    scenario : scenarios.loader.Scenario
        Sent to the child as its validated data.
    """

    def __init__(self, factory, index, scenario):
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, factory, index, scenario.data), daemon=True,
                                 name=f"wagon-{index}")
        self._proc.start()
        self.index = index
        self.step_size = self._reply("starting")
        self._outputs = None
        self._pending = False

    def _reply(self, what):
        msg = self._conn.recv()
        if msg[0] == "error":
            raise type(msg[1])(f"{msg[1]} (in the process of the wagon at vehicle {self.index}, during {what})") \
                if isinstance(msg[1], ValueError) else msg[1]
        return msg[1]

    def _call(self, method, *args):
        if self._pending:
            raise CosimError(f"wagon process {self.index}: {method} called while a step is under way")
        self._conn.send((method, args))
        return self._reply(method)

    def check_steps(self, h):
        return self._call("check_steps", h)

    def initialize(self, t0, s0, v0):
        self._call("initialize", t0, s0, v0)
        self._outputs = self._call("outputs")
        return self

    def set_coupler_loads(self, front, rear):
        """Kept here and sent with the next step."""
        self._loads = (front, rear)

    def start_step(self, h):
        front, rear = getattr(self, "_loads", (None, None))
        self._loads = (None, None)
        self._conn.send(("do_step", (h, front, rear)))
        self._pending = True

    def finish_step(self):
        self._pending = False
        self._outputs = self._reply("do_step")

    def do_step(self, h):
        self.start_step(h)
        self.finish_step()

    def outputs(self):
        return dict(self._outputs)

    def take_y_q_2m_peak(self):
        return self._call("take_y_q_2m_peak")

    def get_state(self):
        return self._call("get_state")

    def set_state(self, saved):
        self._call("set_state", saved)
        self._outputs = self._call("outputs")

    def close(self):
        if self._proc.is_alive():
            try:
                self._call("close")
            except Exception:
                pass
            self._proc.join(5.0)
            if self._proc.is_alive():
                self._proc.terminate()
