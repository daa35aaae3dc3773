"""Sweeps: many independent runs (e.g. the detailed wagon at every position of the train) on any executor.

Each case writes its own results file atomically (a temporary name, renamed when the run is complete), so a
sweep that is stopped resumes where it was: a case whose file exists is not run again. A case that fails
leaves ``<case>.error.txt`` with its error and the others go on. The summary table (one row per case) is
rebuilt from the files, never kept only in memory.

The executor is any :class:`concurrent.futures.Executor`: a local process pool by default, or on a cluster
``dask.distributed.Client(address).get_executor()``.
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import json
import math
import os
import pathlib
import time
import traceback

import numpy as np

from cosim.errors import CosimError
from cosim.results import open_results
from cosim.simulation import parse_index_part
from scenarios.loader import Scenario, load_scenario, scenario_from_dict

SUMMARY_FIELDS = ("case", "detailed", "status", "peak_tension_kN", "peak_tension_connection",
                  "peak_compression_kN", "peak_compression_connection", "wall_time_s", "error")


def case_name(detailed) -> str:
    """File stem of a case: ``pos_002`` or ``pos_002_026``."""
    return "pos_" + "_".join(f"{i:03d}" for i in detailed)


def parse_positions(spec, scenario: Scenario) -> list[tuple[int, ...]]:
    """Cases from ``"2:52"`` (every wagon from 2 to 51, one detailed wagon a case), ``"2,26"``, ``[2, 26]`` or
    ``[[2, 26], [3]]`` (several detailed wagons in one case). Locomotives in a range are left out."""
    consist = scenario.consist
    if isinstance(spec, str):
        n = consist.n_vehicles
        cases = []
        for part in spec.split(","):
            ranged = ":" in part
            for i in parse_index_part(part, "positions"):
                if not (ranged and 0 <= i < n and consist.vehicles[i].is_locomotive):   # ranges skip locomotives
                    cases.append((i,))
    else:
        cases = [tuple(c) if isinstance(c, (list, tuple)) else (int(c),) for c in spec]
    if not cases:
        raise CosimError(f"positions: {spec!r} gives no case")
    n = consist.n_vehicles
    for c in cases:
        for i in c:
            if not 0 <= i < n:
                raise CosimError(f"positions: vehicle {i} is outside the train (vehicles 0..{n - 1})")
            if consist.vehicles[i].is_locomotive:
                raise CosimError(f"positions: vehicle {i} is a locomotive; only wagons can be detailed")
    return cases


def run_case(scenario_data: dict, detailed, path: str, options: dict) -> dict:
    """Run one case and write ``path`` atomically; returns its summary row. Runs in a worker process."""
    from cosim.simulation import Simulation
    t0 = time.perf_counter()
    path = pathlib.Path(path)
    tmp = path.with_name(path.stem + ".partial.h5")
    error_file = path.with_suffix(".error.txt")
    try:
        sc = scenario_from_dict(scenario_data)
        opts = dict(options)
        t_end = opts.pop("t_end", None)
        Simulation(sc, detailed=list(detailed), **opts).run(tmp, t_end=t_end)
        os.replace(tmp, path)
        if error_file.exists():
            error_file.unlink()
    except Exception as exc:          # a failed case is recorded, the sweep goes on
        error_file.write_text(f"{type(exc).__name__}: {exc}\n\n{traceback.format_exc()}")
        if tmp.exists():
            tmp.unlink()
        return {"case": path.stem, "detailed": list(detailed), "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                "wall_time_s": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    with open(path.with_suffix(".wall.json"), "w") as f:
        json.dump({"wall_time_s": wall}, f)
    return {"case": path.stem, "detailed": list(detailed), "status": "done", "wall_time_s": wall}


def _peaks_per_curve(res, key):
    """Peak of a per-wheel index over each curve: {curve number: (value, wheel)} from a results file."""
    out = {}
    curves = res.track
    for g, data in res.groups.items():
        if not g.startswith("detailed/") or key not in data:
            continue
        pos = data.get("carbody_position")
        values = np.abs(np.nan_to_num(data[key], nan=0.0))       # NaN: no sample (a lifted wheel, t = 0)
        wheels = str(res.group_attrs.get(g, {}).get("wheels", "")).split() or [str(i) for i in range(values.shape[1])]
        for num, a, b in zip(curves["curve_number"], curves["curve_start"], curves["curve_end"]):
            sel = (pos >= a) & (pos <= b) if pos is not None else slice(None)
            if np.any(sel):
                v = values[sel]
                k = int(np.argmax(v.max(axis=0)))
                out[f"{g.split('/')[-1]}_curve{int(num)}"] = (float(v[:, k].max()), wheels[k])
    return out


def summary_row(path) -> dict:
    """The summary row of a finished case, read from its results file."""
    path = pathlib.Path(path)
    res = open_results(path)
    f = res.connections["force"]
    labels = list(res.connections["label"])
    jt = int(np.argmax(f.max(axis=0)))
    jc = int(np.argmin(f.min(axis=0)))
    wall = math.nan
    wf = path.with_suffix(".wall.json")
    if wf.exists():
        wall = json.loads(wf.read_text())["wall_time_s"]
    row = {"case": path.stem, "detailed": [int(i) for i in np.atleast_1d(res.attrs.get("detailed", []))],
           "status": "done" if res.complete else "incomplete", "peak_tension_kN": float(f.max()) / 1e3,
           "peak_tension_connection": labels[jt], "peak_compression_kN": float(f.min()) / 1e3,
           "peak_compression_connection": labels[jc], "wall_time_s": wall, "error": ""}
    for key, name in (("Y_Q", "Y_Q"), ("Y_Q_2m", "Y_Q_2m"), ("dQ_Q", "dQ_Q")):
        for where, (val, wheel) in _peaks_per_curve(res, key).items():
            row[f"peak_{name}_{where}"] = val
            row[f"peak_{name}_{where}_wheel"] = wheel
    return row


def summarise(output_dir) -> list[dict]:
    """Rebuild the summary table from the case files of a sweep directory and write ``summary.csv``."""
    d = pathlib.Path(output_dir)
    manifest = json.loads((d / "sweep.json").read_text()) if (d / "sweep.json").exists() else None
    names = [case_name(c) for c in manifest["cases"]] if manifest else \
        sorted({p.name.split(".")[0] for p in d.glob("pos_*") if ".partial" not in p.name})
    rows = []
    for stem in names:
        h5, err = d / f"{stem}.h5", d / f"{stem}.error.txt"
        if h5.exists():
            rows.append(summary_row(h5))
        elif err.exists():
            rows.append({"case": stem, "status": "failed", "error": err.read_text().splitlines()[0]})
        else:
            rows.append({"case": stem, "status": "pending"})
    fields = list(SUMMARY_FIELDS) + sorted({k for r in rows for k in r} - set(SUMMARY_FIELDS))
    with open(d / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: (" ".join(map(str, v)) if isinstance(v, list) else v) for k, v in r.items()})
    return rows


def sweep(scenario, positions, *, output_dir, executor: cf.Executor | None = None, workers: int | None = None,
          t_end: float | None = None, wagon: str = "detailed", macro_step: float | None = None,
          order: str = "gauss-seidel", extrapolation: int = 1, progress: bool = False) -> list[dict]:
    """Run one case per entry of ``positions`` and return the summary table (list of rows).

    Parameters
    ----------
    scenario : Scenario, name or TOML path
    positions : str or sequence
        See :func:`parse_positions` (``"2:52"``: the detailed wagon at every wagon position).
    output_dir : path
        One ``pos_<k>.h5`` per case, ``summary.csv`` and ``sweep.json`` (the cases) go here.
    executor : concurrent.futures.Executor or None
        Where the cases run; None: a local process pool of ``workers`` processes (default: the CPU count).
    t_end, wagon, macro_step, order, extrapolation
        Passed to every run (see :class:`cosim.simulation.Simulation`).
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    cases = parse_positions(positions, sc)
    d = pathlib.Path(output_dir)
    d.mkdir(parents=True, exist_ok=True)
    (d / "sweep.json").write_text(json.dumps({"scenario": sc.name, "cases": [list(c) for c in cases]}))
    todo = [c for c in cases if not (d / f"{case_name(c)}.h5").exists()]
    options = {"t_end": t_end, "wagon": wagon, "macro_step": macro_step, "order": order,
               "extrapolation": extrapolation}
    own = executor is None
    if own:
        executor = cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1)
    try:
        futures = [executor.submit(run_case, sc.data, c, str(d / f"{case_name(c)}.h5"), options) for c in todo]
        done = cf.as_completed(futures)
        if progress:
            from tqdm import tqdm
            done = tqdm(done, total=len(futures), desc="sweep", unit="case")
        for fut in done:
            fut.result()
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return summarise(d)
