"""Contact tables kept on disk, so that a new process (a wagon process, a sweep worker, a command-line run) loads
its table in milliseconds instead of building it (about a second and a half for S1002 on UIC60; docs/design.md,
"Contact tables").

A table is stored under a key that hashes everything it is built from: both profiles' points and attributes,
the :class:`~wagon_exudyn.wheel_rail.contact.ContactTable` options, the source of the modules that compute it and the
numpy and scipy versions. A changed input or changed code gives a new key, so a stale table is never read. The
files are pickles written atomically (temporary name, then rename) in the cache directory: ``$LONGTRAIN_CACHE_DIR``
if set, else ``$XDG_CACHE_HOME/longtrain`` or ``~/.cache/longtrain``. A file that cannot be read is rebuilt; a
directory that cannot be written leaves the table uncached (built in every process, as without this module).
"""
from __future__ import annotations

import hashlib
import os
import pathlib
import pickle
import tempfile

import numpy as np
import scipy

from wagon_exudyn.wheel_rail import contact, contact_kernel, creep, geometry, hertz
from wagon_exudyn.wheel_rail.contact import ContactTable

#: Modules whose code decides a table's content: part of the key.
_SOURCES = (contact, contact_kernel, creep, geometry, hertz)
#: Tables of this process by key (a table is read-only once built).
_memory: dict = {}


def cache_dir() -> pathlib.Path:
    """The directory of the cached tables (see the module docstring)."""
    if os.environ.get("LONGTRAIN_CACHE_DIR"):
        return pathlib.Path(os.environ["LONGTRAIN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return pathlib.Path(base) / "longtrain"


def _profile_key(h, profile):
    for name in ("kind", "name", "flange_back_y", "inclination"):
        h.update(repr(getattr(profile, name)).encode())
    for name in ("y", "z"):
        h.update(np.ascontiguousarray(getattr(profile, name), dtype=float).tobytes())


def table_key(wheel, rail, **options) -> str:
    """Hex digest naming the table ``ContactTable(wheel, rail, **options)`` and the code that builds it."""
    h = hashlib.sha256()
    _profile_key(h, wheel)
    _profile_key(h, rail)
    h.update(repr(sorted(options.items())).encode())
    for module in _SOURCES:
        h.update(pathlib.Path(module.__file__).read_bytes())
    h.update(f"numpy {np.__version__} scipy {scipy.__version__}".encode())
    return h.hexdigest()[:32]


def cached_contact_table(wheel, rail, **options) -> ContactTable:
    """``ContactTable(wheel, rail, **options)``, from this process's memory or the disk cache when it was built
    before with the same inputs and code, else built and stored."""
    key = table_key(wheel, rail, **options)
    table = _memory.get(key)
    if table is not None:
        return table
    path = cache_dir() / f"contact_table_{key}.pkl"
    try:
        with open(path, "rb") as f:
            stored_key, table = pickle.load(f)
        if stored_key != key or not isinstance(table, ContactTable):
            table = None
    except Exception:           # missing, truncated or from an incompatible version: build it again
        table = None
    if table is None:
        table = ContactTable(wheel, rail, **options)
        _store(path, key, table)
    _memory[key] = table
    return table


def _store(path: pathlib.Path, key: str, table: ContactTable):
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".partial")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump((key, table), f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:             # a read-only or full disk: run without the cache
        pass


def default_table() -> ContactTable:
    """S1002 on UIC60 1:40, gauge 1435 mm (the detailed wagon's default table)."""
    from wagon_exudyn.wheel_rail.profiles import s1002, uic60
    return cached_contact_table(s1002(), uic60())
