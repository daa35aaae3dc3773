"""Calling a numba kernel past its type dispatch: for hot loops that call one kernel with the same argument
types at every step (the master's macro-step, the detailed wagon's force law)."""
from __future__ import annotations

import numba


def compiled_entry(dispatcher, args):
    """The compiled function of ``dispatcher`` for the types of ``args``, callable without numba's type
    dispatch (it costs microseconds a call for kernels of many arguments: docs/design.md, "Master macro-step");
    ``dispatcher`` itself where numba does not expose the entry point, or if it is a plain function (a test's
    Python twin). Call it only with arguments of exactly these types."""
    if not isinstance(dispatcher, numba.core.registry.CPUDispatcher):
        return dispatcher
    sig = tuple(numba.typeof(a) for a in args)
    dispatcher.compile(sig)
    return getattr(dispatcher.overloads.get(sig), "entry_point", None) or dispatcher
