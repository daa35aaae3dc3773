"""Read the results file of a run back (HDF5), and rewrite the file of an interrupted run as a clean one."""
from __future__ import annotations

import dataclasses
import json
import os
import pathlib
from typing import Any

import h5py
import numpy as np

from cosim.errors import CosimError
from cosim.results.datasets import FORMAT, RESERVED_ATTRS, is_series
from cosim.results.writer import ResultsWriter


@dataclasses.dataclass
class Results:
    """The content of a results file as plain numpy arrays (text as str arrays)."""

    path: pathlib.Path
    time: np.ndarray
    vehicles: dict[str, np.ndarray]
    connections: dict[str, np.ndarray]
    energy: dict[str, np.ndarray]
    track: dict[str, np.ndarray]
    groups: dict[str, dict[str, np.ndarray]]
    group_attrs: dict[str, dict[str, Any]]
    scenario: dict
    attrs: dict[str, Any]

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))


def _plain(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return np.array([v.decode() if isinstance(v, bytes) else v for v in value]) if value.dtype == object \
            else value
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read(ds: h5py.Dataset, n: int | None) -> np.ndarray:
    if h5py.check_string_dtype(ds.dtype) is not None:
        return np.array(ds.asstr()[()].tolist(), dtype=str)
    return ds[:n] if n is not None else ds[()]


def _open_h5(path: pathlib.Path) -> h5py.File:
    if not path.is_file():
        raise CosimError(f"results file {str(path)!r} does not exist")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        if "already open for write" in str(exc):
            # A writer died in SWMR mode (or is still writing): SWMR read mode reads its consistent state.
            return h5py.File(path, "r", swmr=True)
        raise CosimError(f"results file {str(path)!r} is not a readable HDF5 file ({exc})") from exc


def open_results(path) -> Results:
    """Read a results file back, every series cut to the rows that were safely flushed.

    Raises
    ------
    CosimError
        If the file is missing, not HDF5, or not a longtrain results file.
    """
    path = pathlib.Path(path)
    with _open_h5(path) as f:
        if _plain(f.attrs.get("format")) != FORMAT:
            raise CosimError(f"results file {str(path)!r} is not a longtrain results file (its root attribute "
                             f"'format' is {_plain(f.attrs.get('format'))!r}, expected {FORMAT!r})")
        if "rows_flushed" not in f or "time" not in f:
            raise CosimError(f"results file {str(path)!r} was interrupted before its layout was written")
        n = int(f["rows_flushed"][()])
        out: dict[str, dict[str, np.ndarray]] = {}
        group_attrs: dict[str, dict[str, Any]] = {}

        def visit(name: str, obj) -> None:
            if isinstance(obj, h5py.Group):
                if obj.attrs:
                    group_attrs[name] = {k: _plain(v) for k, v in obj.attrs.items()}
                return
            group, _, key = name.rpartition("/")
            if not group or (obj.is_scale and name != "track/s"):
                return  # root datasets and index scales are written by the writer itself
            is_series = len(obj.dims[0]) > 0 and obj.dims[0][0].name == "/time"
            out.setdefault(group, {})[key] = _read(obj, n if is_series else None)

        f.visititems(visit)
        attrs = {k: _plain(v) for k, v in f.attrs.items() if k != "scenario"}
        return Results(path=path, time=f["time"][:n], vehicles=out.pop("vehicles", {}),
                       connections=out.pop("connections", {}), energy=out.pop("energy", {}),
                       track=out.pop("track", {}), groups=out, group_attrs=group_attrs,
                       scenario=json.loads(_plain(f.attrs["scenario"])), attrs=attrs)


def recover_results(path, out=None) -> pathlib.Path:
    """Rewrite the file of an interrupted run as a clean file that any HDF5 reader (xarray too) opens.

    Only for a file whose writer is dead. The copy holds the flushed rows, is marked incomplete and its status
    message says it was recovered. ``out`` defaults to ``path`` (replaced atomically).
    """
    res = open_results(path)
    out = pathlib.Path(out) if out is not None else pathlib.Path(path)
    tmp = out.with_name(out.name + ".recovering")
    static: dict[str, dict] = {"vehicles": {}, "connections": {}}
    series: dict[str, dict] = {"vehicles": {}, "connections": {}, "energy": res.energy, **res.groups}
    for group in static:
        for key, value in getattr(res, group).items():
            (series if is_series(f"{group}/{key}") else static)[group][key] = value
    w = ResultsWriter(tmp, scenario=res.scenario, vehicles=static["vehicles"], connections=static["connections"],
                      track=res.track or None,
                      attrs={k: v for k, v in res.attrs.items() if k not in RESERVED_ATTRS},
                      group_attrs={g: a for g, a in res.group_attrs.items() if g in res.groups})
    try:
        if len(res.time):
            w.append(res.time, **series)
    finally:
        w.close(False, f"recovered {len(res.time)} rows after an interruption; last status: "
                       f"{res.attrs.get('status_message', '')}")
    os.replace(tmp, out)
    return out
