"""A small strict reader for scenario tables: every key is checked, unknown keys are errors.

Messages name the full key path, the value and what is allowed, e.g.
``vehicle_types.wagon.mass_t: -128.0 is not allowed; it must be > 0``.
"""
from __future__ import annotations

import math
from difflib import get_close_matches


class ScenarioError(ValueError):
    """A scenario file or value is not valid; the message names the field, the value and what is allowed."""


_REQUIRED = object()


class Table:
    """A view of one TOML table at ``path`` whose keys must all be read (see :meth:`done`)."""

    def __init__(self, data, path: str):
        if not isinstance(data, dict):
            raise ScenarioError(f"{path or 'scenario'}: {data!r} is not allowed; it must be a table")
        self.data, self.path, self._seen = data, path, set()

    def _name(self, key):
        return f"{self.path}.{key}" if self.path else key

    def has(self, key) -> bool:
        return key in self.data

    def raw(self, key, default=_REQUIRED):
        self._seen.add(key)
        if key not in self.data:
            if default is _REQUIRED:
                raise ScenarioError(f"{self._name(key)}: missing; this key is required")
            return default
        return self.data[key]

    def number(self, key, default=_REQUIRED, *, min=None, max=None, min_open=False, integer=False, allow_inf=False,
               why=""):
        """A finite number (or +inf with ``allow_inf``), optionally bounded (``min_open``: strictly above ``min``).

        ``why`` says, in the message of a value out of bounds, why the bounds are what they are.
        """
        val = self.raw(key, default)
        name = self._name(key)
        if val is default and default is not _REQUIRED:
            return val
        kind = "an integer" if integer else "a number"
        if isinstance(val, bool) or not isinstance(val, (int, float)) or (integer and not isinstance(val, int)):
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be {kind}")
        if not math.isfinite(val) and not (allow_inf and val == math.inf):
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be a finite number")
        low = min is not None and (val <= min if min_open else val < min)
        if low or (max is not None and val > max):
            if min is not None and max is not None:
                allowed = f"in {'(' if min_open else '['}{min:g}, {max:g}]"
            elif low:
                allowed = f"{'>' if min_open else '>='} {min:g}"
            else:
                allowed = f"<= {max:g}"
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be {allowed}" + (f" ({why})" if why else ""))
        return int(val) if integer else float(val)

    def string(self, key, default=_REQUIRED, *, allowed=None):
        val = self.raw(key, default)
        name = self._name(key)
        if val is default and default is not _REQUIRED:
            return val
        if not isinstance(val, str):
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be a string")
        if allowed is not None and val not in allowed:
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be one of {sorted(allowed)}")
        return val

    def boolean(self, key, default=_REQUIRED):
        val = self.raw(key, default)
        if not isinstance(val, bool):
            raise ScenarioError(f"{self._name(key)}: {val!r} is not allowed; it must be true or false")
        return val

    def table(self, key, default=_REQUIRED) -> "Table":
        val = self.raw(key, default)
        return Table({} if val is None else val, self._name(key))

    def tables(self, key, default=_REQUIRED) -> list["Table"]:
        val = self.raw(key, default)
        name = self._name(key)
        if not isinstance(val, list):
            raise ScenarioError(f"{name}: {val!r} is not allowed; it must be a list of tables")
        return [Table(item, f"{name}[{i}]") for i, item in enumerate(val)]

    def items(self):
        """All (key, Table) pairs of a table of tables."""
        out = []
        for key in self.data:
            out.append((key, self.table(key)))
        return out

    def done(self):
        """Raise on any key that was not read: a misspelt key must never be silently ignored."""
        unknown = [k for k in self.data if k not in self._seen]
        if unknown:
            k = unknown[0]
            hint = get_close_matches(k, [s for s in self._seen], n=1)
            known = sorted(self._seen)
            raise ScenarioError(f"{self._name(k)}: unknown key" + (f" (did you mean '{hint[0]}'?)" if hint else "")
                                + f"; allowed keys here are {known}")
