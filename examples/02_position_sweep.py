"""Sweep the detailed wagon's position along the train, one run per position, on local processes.

On a dask cluster pass ``executor=distributed.Client("tcp://host:8786").get_executor()`` instead of workers.
A stopped sweep resumes where it was when run again; the summary table is rebuilt from the case files.
Set LONGTRAIN_T_END (s) for short runs, LONGTRAIN_POSITIONS (e.g. "2,26") for fewer cases.
"""
import os

from cosim import sweep

t_end = float(os.environ.get("LONGTRAIN_T_END", "600"))
positions = os.environ.get("LONGTRAIN_POSITIONS", "2:52")       # every wagon of the benchmark train
wagon = os.environ.get("LONGTRAIN_WAGON", "detailed")
out = os.environ.get("LONGTRAIN_OUTPUT", "sweep")

rows = sweep("benchmark-curved", positions, output_dir=out, workers=2, t_end=t_end, wagon=wagon, progress=True)
for r in rows:
    print(f"{r['case']}: {r['status']:8s} peak tension {r.get('peak_tension_kN', float('nan')):8.1f} kN "
          f"at {r.get('peak_tension_connection', '-')}")
print(f"summary table: {out}/summary.csv")
